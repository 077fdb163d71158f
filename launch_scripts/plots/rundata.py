"""Reading a run folder: the recorder's CSVs, summary.json, the scenario and the feeder map.

Every reader returns None for a file that is not there, so that a figure can say what is
missing instead of failing. Times are clock strings "HH:MM" in the CSVs; here they become
hours of the day (9.25 = 09:15) for plotting.
"""
import csv
import json
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def clock_to_h(text):
    """ "09:15" -> 9.25; None for an empty or null time."""
    if text is None or text == "" or text == "null":
        return None
    hh, mm = text.split(":")[:2]
    return int(hh) + int(mm) / 60.0


def h_to_clock(h):
    if h is None:
        return None
    m = int(round(h * 60))
    return f"{m // 60:02d}:{m % 60:02d}"


def fnum(text, default=float("nan")):
    try:
        return float(text)
    except (TypeError, ValueError):
        return default


def find_scenario(summary, run_dir):
    """The scenario file of a run: RUN_DIR/scenario.yaml (sweeps put their variant there),
    else the file named after summary['scenario'] under data/scenarios or tests/data/scenarios."""
    own = run_dir / "scenario.yaml"
    if own.exists():
        return own
    name = (summary or {}).get("scenario")
    if name:
        for d in (ROOT / "data/scenarios", ROOT / "tests/data/scenarios"):
            p = d / f"{name}.yaml"
            if p.exists():
                return p
    return None


def load_scenario(path):
    import yaml  # Debian python3-yaml
    with open(path) as f:
        return yaml.safe_load(f)


def read_buscoords(path):
    coords = {}
    for line in pathlib.Path(path).read_text().splitlines():
        parts = line.replace(",", " ").split()
        if len(parts) >= 3 and not parts[0].startswith(("!", "//", "#")):
            try:
                coords[parts[0].lower()] = (float(parts[1]), float(parts[2]))
            except ValueError:
                pass
    return coords


def read_dss_edges(path):
    """(bus_a, bus_b, kind) for every Line and two-winding Transformer of an OpenDSS file."""
    edges = []
    text = pathlib.Path(path).read_text().splitlines()
    pending_xfm = None
    for line in text:
        low = line.strip().lower()
        if low.startswith("new line."):
            b1 = re.search(r"bus1=([^\s.]+)", low)
            b2 = re.search(r"bus2=([^\s.]+)", low)
            enabled = "enabled=no" not in low
            if b1 and b2 and enabled:
                kind = "switch" if "switch=yes" in low else "line"
                edges.append((b1.group(1), b2.group(1), kind))
            pending_xfm = None
        elif low.startswith("new transformer."):
            pending_xfm = []
        elif pending_xfm is not None and low.startswith("~") and "bus=" in low:
            m = re.search(r"bus=([^\s.]+)", low)
            if m:
                pending_xfm.append(m.group(1))
            if len(pending_xfm) == 2:
                edges.append((pending_xfm[0], pending_xfm[1], "transformer"))
                pending_xfm = None
    return edges


class Run:
    """A run folder with lazily read tables."""

    def __init__(self, run_dir, scenario_path=None):
        self.dir = pathlib.Path(run_dir)
        self._cache = {}
        self.summary = self._json("summary.json")
        self.scenario_path = pathlib.Path(scenario_path) if scenario_path else find_scenario(self.summary, self.dir)
        self.scenario = load_scenario(self.scenario_path) if self.scenario_path and self.scenario_path.exists() else None

    def _json(self, name):
        p = self.dir / name
        if not p.exists():
            return None
        try:
            return json.loads(p.read_text())
        except json.JSONDecodeError:
            return None

    def table(self, name):
        """Rows of RUN_DIR/name as dicts; None when the file does not exist."""
        if name not in self._cache:
            p = self.dir / name
            if not p.exists():
                self._cache[name] = None
            else:
                with open(p, newline="") as f:
                    self._cache[name] = list(csv.DictReader(f))
        return self._cache[name]

    def has_rows(self, name):
        t = self.table(name)
        return bool(t)

    # --- scenario facts, with fallbacks when the scenario file is not found ---
    @property
    def dt_s(self):
        if self.scenario and "dt_s" in self.scenario:
            return float(self.scenario["dt_s"])
        clock = self.table("SimClock.csv")
        if clock:
            return fnum(clock[0].get("dt_s"), 900.0)
        return 900.0

    @property
    def dt_h(self):
        return self.dt_s / 3600.0

    def limits(self):
        lim = dict((self.scenario or {}).get("limits") or {})
        lim.update((self.summary or {}).get("limits") or {})
        return lim

    def tg_return_h(self):
        grid = self.table("GridState.csv")
        if grid:
            for r in grid:
                if r.get("tg_available") == "1":
                    return clock_to_h(r["time"])
        if self.scenario:
            t = (self.scenario.get("transmission_grid") or {}).get("returns_at")
            return clock_to_h(t)
        return None

    def house_bus(self):
        """house id -> bus name (the scenario's houses; id = bus number otherwise)."""
        if self.scenario and self.scenario.get("houses"):
            return {int(h["id"]): str(h["bus"]) for h in self.scenario["houses"]}
        rows = self.table("houses.csv") or []
        return {int(r["house"]): r["house"] for r in rows}

    def blocks(self):
        """block name -> list of bus names, from the scenario; {} without it."""
        if not self.scenario:
            return {}
        return {b["name"]: [str(x) for x in b["buses"]] for b in self.scenario.get("blocks") or []}

    def bus_block(self):
        return {bus.lower(): name for name, buses in self.blocks().items() for bus in buses}

    def switches(self):
        """name -> (from_bus, to_bus, type), from the scenario or summary switch_blocks/types."""
        out = {}
        if self.scenario:
            for s in self.scenario.get("switches") or []:
                out[s["name"]] = (str(s["from"]), str(s["to"]), s.get("type", "ESW"))
        return out

    def feeder_path(self):
        if not self.scenario or not self.scenario.get("feeder"):
            return None
        p = pathlib.Path(self.scenario["feeder"])
        if not p.is_absolute():
            p = (self.scenario_path.parent / p).resolve()
        return p

    def buscoords_path(self):
        feeder = self.feeder_path()
        if feeder is None:
            return None
        for cand in (feeder.with_name(feeder.stem + "_buscoords.dat"), feeder.with_name("buscoords.dat"),
                     feeder.with_name("BusCoords.dat")):
            if cand.exists():
                return cand
        return None

    def block_energized_h(self):
        """block -> first energization time (hours) or None: summary first, blocks.csv else."""
        s = (self.summary or {}).get("block_energized_at")
        if s:
            return {b: clock_to_h(t) for b, t in s.items()}
        rows = self.table("blocks.csv")
        if not rows:
            return {}
        out = {}
        for r in rows:
            out.setdefault(r["block"], None)
            if r["energized"] == "1" and out[r["block"]] is None:
                out[r["block"]] = clock_to_h(r["time"])
        return out

    def switch_closed_h(self):
        s = (self.summary or {}).get("switch_closed_at")
        if s:
            return {k: clock_to_h(t) for k, t in s.items()}
        rows = self.table("switches.csv")
        if not rows:
            return {}
        out = {}
        for r in rows:
            out.setdefault(r["switch"], None)
            if r["closed"] == "1" and out[r["switch"]] is None:
                out[r["switch"]] = clock_to_h(r["time"])
        return out

    def step_times_h(self):
        for name in ("GridState.csv", "houses.csv", "gfm.csv", "blocks.csv"):
            rows = self.table(name)
            if rows:
                return sorted({clock_to_h(r["time"]) for r in rows})
        return []


def restored_energy(run):
    """Energy delivered to served houses (houses.csv), kWh, as grid_sim's summary counts it:
    {"total", "before_tg"}: sum of max(0, meter_kw) * dt (an exporting house receives none),
    {"net_total", "net_before_tg"}: the signed sum of meter_kw * dt. "before_tg": the steps
    that start before the TG returns. None when houses.csv is missing."""
    rows = run.table("houses.csv")
    if rows is None:
        return None
    tg = run.tg_return_h()
    out = {"total": 0.0, "before_tg": 0.0, "net_total": 0.0, "net_before_tg": 0.0}
    for r in rows:
        if r["served"] != "1":
            continue
        p = fnum(r["meter_kw"], 0.0)
        before = tg is None or clock_to_h(r["time"]) < tg - 1e-9
        out["total"] += max(0.0, p) * run.dt_h
        out["net_total"] += p * run.dt_h
        if before:
            out["before_tg"] += max(0.0, p) * run.dt_h
            out["net_before_tg"] += p * run.dt_h
    return out


def served_demand(run):
    """Demand (load + HVAC) of the houses while served, from their own logs
    (houses/house_<id>/log.csv), kWh: {"total", "before_tg", "houses_with_log"}; None without logs.
    Closer to the paper's restored demand P^D than the meter readings."""
    rows = run.table("houses.csv") or []
    ids = sorted({int(r["house"]) for r in rows}) or sorted(run.house_bus())
    tg = run.tg_return_h()
    out = {"total": 0.0, "before_tg": 0.0, "houses_with_log": 0}
    for h in ids:
        log = run.table(f"houses/house_{h}/log.csv")
        if not log:
            continue
        out["houses_with_log"] += 1
        for r in log:
            if r.get("served") != "1":
                continue
            e = (fnum(r.get("load_kw"), 0.0) + fnum(r.get("hvac_kw"), 0.0)) * run.dt_h
            out["total"] += e
            if tg is None or clock_to_h(r["time"]) < tg - 1e-9:
                out["before_tg"] += e
    return out if out["houses_with_log"] else None


def houses_restored_per_step(run):
    s = (run.summary or {}).get("houses_restored")
    if s is not None:
        return list(s)
    rows = run.table("houses.csv") or []
    by = {}
    for r in rows:
        by.setdefault(int(r["step"]), 0)
        by[int(r["step"])] += r["served"] == "1"
    return [by[k] for k in sorted(by)]
