#!/usr/bin/python3
"""`xylo cut` against `xylo bake` of the same kind of voxels, in one run (issue 13's targets).

The part: a turned leg the benchmark generates itself (a solid of revolution, 180 mm long, 14-22 mm
in radius with beads and a taper; 250 steps around × 200 along: 100,500 triangles with its caps'
fans), written as OBJ. Each repeat, in fresh processes:
  cut   `xylo cut configs/default.toml --mesh leg.obj --voxel 0.5 --outputs vdb`: read, clean, check, place and
        bake the part (all default grids plus `surface`), written; its --report gives the part's
        field set-up, mask (level set and interior), field and write times;
  bake  `xylo bake` of the box of the log the part was placed in, at the same voxel and grids:
        its --report gives the field's time over its voxels.
Then the FE mesh of a 10k-triangle version of the leg (`--outputs tet`, 3 mm quadratic tetrahedra):
TetGen's, the material frames' and the writing's times.
The ratio is the part's field time per active voxel over the bake's, median of the repeats' ratios
(target <= 1.2: only the part's voxels are evaluated, each as fast as a bake's). The part's mask
(OpenVDB's level set of the mesh, which is also its `surface` grid, and its interior) costs in
proportion to the mesh's triangles, not to its voxels: it is shown apart, and in a second ratio
with it counted. The part's whole run is timed too (target: under a minute) with where the time
goes.

Usage: bench/bench_cut.py [--build build] [--config configs/default.toml] [--repeats 3] [--quick]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time


def turned_leg(path, around=250, along=200, length=180.0):
    """A turned leg as OBJ; returns its triangle count."""
    def radius(y):
        t = y / length
        bead = 3.0 * math.exp(-((t - 0.15) / 0.03) ** 2) + 2.5 * math.exp(-((t - 0.8) / 0.04) ** 2)
        return 20.0 - 6.0 * t + bead + 0.8 * math.sin(t * 40)
    with open(path, "w") as f:
        f.write("# a turned leg made by bench/bench_cut.py (mm, y along the leg)\n")
        for j in range(along + 1):
            y = length * j / along
            r = radius(y)
            for i in range(around):
                a = 2 * math.pi * i / around
                f.write("v %.5f %.5f %.5f\n" % (r * math.cos(a), y, r * math.sin(a)))
        f.write("v 0 0 0\nv 0 %.5f 0\n" % length)
        bottom, top = (along + 1) * around + 1, (along + 1) * around + 2
        n = 0
        for j in range(along):
            for i in range(around):
                k = i + 1 if i + 1 < around else 0
                a, b = j * around + i + 1, j * around + k + 1
                c, d = (j + 1) * around + k + 1, (j + 1) * around + i + 1
                f.write("f %d %d %d\nf %d %d %d\n" % (a, c, b, a, d, c))
                n += 2
        for i in range(around):
            k = i + 1 if i + 1 < around else 0
            f.write("f %d %d %d\n" % (bottom, i + 1, k + 1))
            f.write("f %d %d %d\n" % (top, along * around + k + 1, along * around + i + 1))
            n += 2
    return n


def run(cmd):
    start = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit("bench_cut: %s failed (%d):\n%s" % (" ".join(cmd), proc.returncode, proc.stderr.decode()))
    return wall, proc.stdout.decode()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--config", default="configs/default.toml")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--voxel", default="0.5")
    ap.add_argument("--quick", action="store_true", help="one repeat at 2 mm: proves the script works")
    a = ap.parse_args()
    if a.quick:
        a.repeats, a.voxel = 1, "2"
    xylo = os.path.join(a.build, "tools", "xylo")
    with tempfile.TemporaryDirectory(prefix="xylo_bench_cut_") as tmp:
        leg = os.path.join(tmp, "leg.obj")
        triangles = turned_leg(leg)
        ratios, walls, rows = [], [], []
        for rep in range(a.repeats):
            out, report = os.path.join(tmp, "cut%d" % rep), os.path.join(tmp, "cut%d.json" % rep)
            wall, _ = run([xylo, "cut", a.config, "--mesh", leg, "-o", out, "--voxel", a.voxel, "--outputs", "vdb",
                           "--report", report, "-q"])
            r = json.load(open(report))
            part = r["parts"][0]
            placed = json.load(open(os.path.join(out, "cutlist.json")))["parts"][0]
            # The box of the log the part sits in (its box's corners through the placement).
            m = placed["placement"]
            half = [s / 2 for s in placed["box_mm"]]
            lo, hi = [1e300] * 3, [-1e300] * 3
            # The leg's box is its mesh's own (axis-aligned): corners about the mesh's box centre.
            cx = [0.0, 90.0, 0.0]
            ext = [max(half[1], half[2]), half[0], max(half[1], half[2])]
            for c in range(8):
                p = [cx[k] + (ext[k] if (c >> k) & 1 else -ext[k]) for k in range(3)]
                q = [m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3] for i in range(3)]
                lo = [min(lo[k], q[k]) for k in range(3)]
                hi = [max(hi[k], q[k]) for k in range(3)]
            region = ",".join("%.3f" % v for v in lo + hi)
            bake_report = os.path.join(tmp, "bake%d.json" % rep)
            run([xylo, "bake", a.config, "--region", region, "--voxel", a.voxel, "-o", os.path.join(tmp, "b.vdb"),
                 "--report", bake_report, "-q"])
            b = json.load(open(bake_report))
            cut_ns = part["compute_seconds"] / part["active_voxels"] * 1e9
            mask_ns = (part["mask_seconds"] + part["compute_seconds"]) / part["active_voxels"] * 1e9
            bake_ns = b["compute_seconds"] / b["active_voxels"] * 1e9
            ratios.append(cut_ns / bake_ns)
            walls.append(wall)
            rows.append((wall, r["intake_seconds"], r["place_seconds"], part["setup_seconds"], part["mask_seconds"],
                         part["compute_seconds"], part["write_seconds"], part["active_voxels"], cut_ns,
                         b["active_voxels"], bake_ns, cut_ns / bake_ns, mask_ns / bake_ns))
        # TetGen on a 10k-triangle part (issue 14's target: seconds): the same leg, coarser.
        small = os.path.join(tmp, "leg10k.obj")
        tri10k = turned_leg(small, around=50, along=99)
        tet_rows = []
        tet_size = "8" if a.quick else "3"
        for rep in range(a.repeats):
            out, report = os.path.join(tmp, "tet%d" % rep), os.path.join(tmp, "tet%d.json" % rep)
            wall, _ = run([xylo, "cut", a.config, "--mesh", small, "-o", out, "--outputs", "tet", "--tet-size", tet_size,
                           "--report", report, "-q"])
            part = json.load(open(report))["parts"][0]
            fe = json.load(open(os.path.join(out, "cutlist.json")))["parts"][0]["fe"]
            tet_rows.append((wall, part["tetgen_seconds"], part["fe_frames_seconds"], part["fe_write_seconds"],
                             fe["elements"], fe["nodes"]))
        print("The part: a turned leg of %d triangles (generated), cut from %s at %s mm voxels; %d repeats." %
              (triangles, a.config, a.voxel, a.repeats))
        print()
        print("| run | cut wall s | intake s | place s | field set-up s | mask s | field s | write s | part voxels "
              "| part ns/voxel | bake voxels | bake ns/voxel | ratio | (with the mask) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for i, row in enumerate(rows):
            print("| %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d | %.0f | %d | %.0f | **%.3f** | (%.2f) |" %
                  ((i + 1,) + row))
        print()
        print("FE mesh of the same leg at %d triangles, %s mm C3D10 (`--outputs tet`):" % (tri10k, tet_size))
        print()
        print("| run | cut wall s | tetgen s | frames s | write s | elements | nodes |")
        print("|---|---|---|---|---|---|---|")
        for i, row in enumerate(tet_rows):
            print("| %d | %.2f | %.2f | %.2f | %.2f | %d | %d |" % ((i + 1,) + row))
        print()
        med = statistics.median(ratios)
        print("median ratio, the field per part voxel / per bake voxel: %.3f (target <= 1.2); with the part's mask: %.2f" %
              (med, statistics.median(r[-1] for r in rows)))
        print("median wall time of the whole cut: %.2f s (target < 60 s)" % statistics.median(walls))
        return 0 if a.quick or (med <= 1.2 and statistics.median(walls) < 60) else 1


if __name__ == "__main__":
    sys.exit(main())
