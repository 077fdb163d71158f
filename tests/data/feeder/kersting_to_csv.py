#!/usr/bin/env python3
"""Converts Kersting's published IEEE 123 voltage profile (kersting_solution.txt,
IEEE PES Distribution Test Feeders, "IEEE 123 Node Test Feeder", solution by
W. H. Kersting, 6-24-2004) into kersting_ieee123_voltages.csv.
Rows RG1..RG4 and XF1 are the regulator / transformer outputs; they are named by
their OpenDSS buses (150r, 9r, 25r, 160r, 61s). Duplicate rows are dropped.
usage: kersting_to_csv.py kersting_solution.txt > kersting_ieee123_voltages.csv"""
import re
import sys

ALIAS = {"RG1": "150r", "RG2": "9r", "RG3": "25r", "RG4": "160r", "XF1": "61s"}
seen = set()
print("# Source: IEEE 123 Node Test Feeder, published voltage profile by W. H. Kersting")
print("# (file kersting_solution.txt, dated 6-24-2004; regulator taps as in kersting_taps.csv)")
print("bus,phase,v_pu,angle_deg")
for line in open(sys.argv[1]):
    cols = line.rstrip("\n").split("|")
    if len(cols) < 5:
        continue
    name = cols[0].strip()
    if not re.fullmatch(r"[0-9A-Z]+", name) or name == "NODE":
        continue
    bus = ALIAS.get(name, name.lower())
    for phase, cell in enumerate(cols[1:4], start=1):
        m = re.search(r"([0-9.]+)\s+at\s+(-?[0-9.]+)", cell)
        if not m or (bus, phase) in seen:
            continue
        seen.add((bus, phase))
        print(f"{bus},{phase},{float(m.group(1)):.4f},{float(m.group(2)):.2f}")
