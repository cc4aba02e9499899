#!/usr/bin/env python3
"""Leave one face out: for each face X of a block's folder, fit the other five with
`xylo fit --block --faces ...` (and the null model likewise) and report how well X is predicted
(its ring distance to X's ring map, mm and rings; colour dE). Prints a Markdown table; writes each
fit's JSON report, the picture of the six-face fit and that of the fit without the first face into
--out.

  scripts/block_loo.py --xylo build/tools/xylo --block DIR --size-mm 50 --out OUT [--faces ABCDEF]
                       [--rings auto|maps|detect]

With --rings detect the fits read the lines found in the photos (the maps only score them).
"""
import argparse
import json
import os
import subprocess
import sys


def fit(xylo, block, size, faces, report, rings, null=False, plot=None):
    cmd = [xylo, "fit", "--block", block, "--size-mm", size, "--faces", faces, "--rings", rings, "--report", report, "-q"]
    if null:
        cmd.append("--null")
    if plot:
        cmd += ["--plot", plot]
    subprocess.run(cmd, check=True)
    with open(report) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--xylo", required=True)
    ap.add_argument("--block", required=True)
    ap.add_argument("--size-mm", default="50")
    ap.add_argument("--out", required=True)
    ap.add_argument("--faces", default="ABCDEF")
    ap.add_argument("--rings", default="auto", choices=("auto", "maps", "detect"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    name = os.path.basename(os.path.normpath(a.block))
    # Rings are counted in the all-face fit's mean ring width (each fit's own width would flatter a
    # fit that doubled the rings).
    whole = fit(a.xylo, a.block, a.size_mm, a.faces, os.path.join(a.out, f"{name}-all.json"), a.rings,
                plot=os.path.join(a.out, f"{name}-all.png"))
    width = whole["mean_ring_width_mm"]
    rows = []
    for x in a.faces:
        rest = "".join(f for f in a.faces if f != x)
        r = fit(a.xylo, a.block, a.size_mm, rest, os.path.join(a.out, f"{name}-without-{x}.json"), a.rings,
                plot=os.path.join(a.out, f"{name}-without-{x}.png") if x == a.faces[0] else None)
        n = fit(a.xylo, a.block, a.size_mm, rest, os.path.join(a.out, f"{name}-without-{x}-null.json"), a.rings,
                null=True)
        s = next(f for f in r["faces"] if f["face"] == x)
        t = next(f for f in n["faces"] if f["face"] == x)
        rows.append((x, s, t, r["seconds"]))
    print(f"{name}: the six faces' fit: {whole['rings_seen']} rings seen, {width:.2f} mm wide on average, "
          f"{whole['seconds']:.0f} s")
    print()
    print(f"| {name}: face predicted | rings RMS, mm | in rings | null model, mm | in rings | colour ΔE | fit, s |")
    print("|---|---|---|---|---|---|---|")
    for x, s, t, sec in rows:
        fmt = lambda v, d=2: "—" if v is None else f"{v:.{d}f}"
        rings = lambda v: None if v is None else v / width
        print(f"| {x} | {fmt(s['ring_rms_mm'])} | {fmt(rings(s['ring_rms_mm']))} | {fmt(t['ring_rms_mm'])} | "
              f"{fmt(rings(t['ring_rms_mm']))} | {fmt(s['color_delta_e'], 1)} | {sec:.0f} |")
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
