#!/usr/bin/python3
"""Writes configs/rings/demo-oak.rwl: a synthetic oak core in the Tucson format, 1981-2020 (40
rings, 0.01 mm), its total widths (core DEMO1A) and its earlywood and latewood (DEMO1AEW,
DEMO1ALW). Earlywood stays about constant (ring-porous oak's earlywood varies little; its
latewood carries the year's growth); latewood follows a declining juvenile trend times a
year-to-year factor. Not a real site: for configs/measured-rings.toml and the benchmark."""
import math
import os

years = list(range(1981, 2021))
ew, lw = [], []
for i, y in enumerate(years):
    trend = 2.2 * math.exp(-i / 12.0) + 1.3
    climate = 1 + 0.35 * math.sin(1.9 * i + 0.3) * math.cos(0.7 * i) + 0.15 * math.sin(5.3 * i)
    ew.append(round(90 + 12 * math.sin(2.3 * i)))
    lw.append(max(5, round(100 * trend * climate - 90)))


def lines(core, values):
    """Tucson lines: ID in columns 1-8, the year in 9-12, ten widths of 6 characters a decade."""
    out = []
    for k, y in enumerate(years):
        if k == 0 or y % 10 == 0:
            out.append("%-8s%4d" % (core, y))
        out[-1] += "%6d" % values[k]
    if len(out[-1]) >= 72:
        out.append("%-8s%4d" % (core, years[-1] + 1))
    out[-1] += "%6d" % 999  # the stop marker of 0.01 mm files
    return out


header = ["DEMO01 1 " + "%-52s" % "xylo demo core (synthetic: not a real site)" + "QURO",
          "DEMO01 2 for configs/measured-rings.toml and bench/bench_bake.py",
          "DEMO01 3 xylo, scripts/make_demo_rings.py"]
body = header + lines("DEMO1A", [e + l for e, l in zip(ew, lw)]) + lines("DEMO1AEW", ew) + lines("DEMO1ALW", lw)
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
with open(os.path.join(root, "configs", "rings", "demo-oak.rwl"), "w") as f:
    f.write("\n".join(body) + "\n")
