#!/usr/bin/python3
"""A six-face block fit (issue 31's speed target: 256² photos in under 60 s on 2 cores).

`xylo fit --block` on the real cubes of tests/data/mokume (CN03, H11: six 256² faces each), with
their ring maps and with the rings found in the photos (--rings detect); the fit's own seconds
(its --report), median of --repeats. Beside each, measured in the same run, the six faces sliced
from the fitted config at 256² (`xylo slice FIT.toml --frame block --preset X`): the fit in units
of what rendering its faces once costs, a figure the machine's load changes less than seconds.

Usage: bench/bench_block_fit.py [--build build] [--repeats 3] [--quick]
  --quick: CN03 with the rings found in its photos, one run (the CTest form: proves the script and the fit run).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

TARGET_S = 60.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--data", default="tests/data/mokume")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    xylo = os.path.join(a.build, "tools", "xylo")
    work = tempfile.mkdtemp(prefix="xylo-bench-block-")
    cases = [("CN03", "detect")] if a.quick else [(c, r) for c in ("CN03", "H11") for r in ("maps", "detect")]
    repeats = 1 if a.quick else a.repeats
    rows = []
    for cube, rings in cases:
        fits = []
        for k in range(repeats):
            report, toml = os.path.join(work, f"{cube}-{rings}.json"), os.path.join(work, f"{cube}-{rings}.toml")
            subprocess.run([xylo, "fit", "--block", os.path.join(a.data, cube), "--size-mm", "50", "--rings", rings,
                            "-o", toml, "--report", report, "-q"], check=True)
            fits.append(json.load(open(report))["seconds"])
        t0 = time.perf_counter()
        for face in "ABCDEF":
            subprocess.run([xylo, "slice", toml, "--frame", "block", "--preset", face, "--px", "256",
                            "--png", os.path.join(work, f"{cube}-{face}.png"), "-q"], check=True)
        slices = time.perf_counter() - t0
        rows.append((cube, rings, statistics.median(fits), slices))
    print(f"# xylo fit --block, six 256² faces, median of {repeats}, {os.cpu_count()} cores\n")
    print("| cube | rings from | fit, s | of the 60 s target | six faces sliced, s | fit / six slices |")
    print("|---|---|---|---|---|---|")
    for cube, rings, fit, slices in rows:
        print(f"| {cube} | {rings} | {fit:.1f} | {fit / TARGET_S:.2f} | {slices:.2f} | {fit / slices:.0f} |")
    worst = max(r[2] for r in rows)
    print(f"\nslowest fit / target: {worst / TARGET_S:.2f} (target < 1)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
