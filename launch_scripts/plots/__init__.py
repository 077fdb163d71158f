"""Figures and report of a run folder (plots.figures), of a sweep (plots.sweep_figures)."""
