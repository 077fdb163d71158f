#!/usr/bin/env python3
"""Write residential_load.csv: a SYNTHETIC normalized 15-minute residential load shape.

This is our own shape, not measured data. It is the classic double-hump weekday profile
of a US single-family house without its space-conditioning load (the HVAC is modelled
separately by the house model): a base of always-on appliances (refrigerator, standby,
water-heater standby) of 0.30 p.u., a morning peak (breakfast, showers) centred at 07:30,
a broad midday level (occupancy, laundry) and the evening peak (cooking, lighting, TV)
centred at 19:30, the highest of the day. Each hump is a Gaussian in clock hours; the
sum is sampled at each interval's midpoint and scaled so that the maximum is exactly 1.
The house model multiplies it by the house's peak load (10-15 kW).
Usage: make_residential_load.py OUT_CSV
"""
import math
import sys


def shape(h):
    g = lambda c, s, a: a * math.exp(-0.5 * ((h - c) / s) ** 2)
    return 0.30 + g(7.5, 1.0, 0.35) + g(13.0, 3.0, 0.12) + g(19.5, 1.8, 0.62)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "residential_load.csv"
    vals = [shape(q * 0.25 + 0.125) for q in range(96)]
    peak = max(vals)
    with open(out, "w") as f:
        f.write("time_hhmm,load_pu\n")
        for q, v in enumerate(vals):
            f.write(f"{q // 4:02d}:{(q % 4) * 15:02d},{v / peak:.4f}\n")


if __name__ == "__main__":
    main()
