#!/usr/bin/env python3
"""Extract one day of a TMY3 file at 15-minute resolution (reproducible, stdlib only).

Usage: extract_tmy3_day.py TMY3_FILE MM/DD OUT_CSV

Each output row is the 15-minute interval [t, t + 15 min) and holds the value at the
interval's midpoint (t + 7.5 min), linearly interpolated from the hourly data:
- dry-bulb temperature is an instantaneous reading at the hour stamp (TMY3 user manual,
  NREL/TP-581-43156), so it is interpolated between hour stamps;
- GHI is the energy received in the hour ENDING at the stamp, so each hourly value is
  placed at the middle of its hour (stamp - 30 min) and interpolated; values are 0 at night.
The neighbouring days' hours are used at the day's edges (wrapping around the year).
"""
import csv
import sys


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    path, mmdd, out = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header1 = next(reader)
        next(reader)
        rows = list(reader)
    if len(rows) != 8760:
        sys.exit(f"{path}: expected 8760 hourly rows, found {len(rows)}")
    day_idx = [i for i, r in enumerate(rows) if r[0].startswith(mmdd + "/")]
    if len(day_idx) != 24:
        sys.exit(f"{path}: date {mmdd} not found (24 rows expected)")
    first = day_idx[0]  # the row stamped 01:00 of the day

    def hourly(h, col):
        # value of the row stamped h:00 of the day (h = 0 is 24:00 of the previous day)
        return float(rows[(first + h - 1) % 8760][col])

    T_COL, GHI_COL = 31, 4
    with open(out, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time_hhmm", "temp_out_c", "ghi_w_m2"])
        for q in range(96):
            t_h = q * 0.25 + 0.125  # interval midpoint, hours since midnight
            h0 = int(t_h)
            a = t_h - h0
            temp = (1 - a) * hourly(h0, T_COL) + a * hourly(h0 + 1, T_COL)
            # GHI hour ending at stamp s is centred at s - 0.5
            c = t_h + 0.5
            s0 = int(c)
            b = c - s0
            ghi = (1 - b) * hourly(s0, GHI_COL) + b * hourly(s0 + 1, GHI_COL)
            w.writerow([f"{q // 4:02d}:{(q % 4) * 15:02d}", f"{temp:.3f}", f"{max(ghi, 0.0):.1f}"])
    print(f"station {header1[0]} {header1[1]}, {mmdd} -> {out}")


if __name__ == "__main__":
    main()
