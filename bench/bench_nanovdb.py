#!/usr/bin/python3
"""NanoVDB output against the bake of the same grids, in one run (issue 15's speed target).

Each repeat, in a fresh process: `xylo bake CONFIG --nanovdb --report R.json` (default: configs/
default.toml, every effect on, its seven grids). Its report gives the bake's own time (set-up,
compute and the .vdb's writing) and NanoVDB's: the conversion (nanovdb::openToNanoVDB, grid by
grid, every node's min/max, one reused block of memory) and the writing of the .nvdb. Reported per repeat and as the medians of the ratios
conversion / bake and (conversion + writing) / bake (target: conversion under 0.10).

Usage: bench/bench_nanovdb.py [--build build] [--config configs/default.toml] [--repeats 3] [--quick]
(--quick: a 10 mm slab of the log at 1 mm, once: that the command and its report work.)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--config", default=os.path.join(root, "configs", "default.toml"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    xylo = os.path.join(args.build, "tools", "xylo")
    extra = ["--region", "-200,0,-200,200,10,200", "--voxel", "1"] if args.quick else []
    repeats = 1 if args.quick else args.repeats
    ratios, with_write = [], []
    with tempfile.TemporaryDirectory(prefix="xylo_bench_nanovdb_") as tmp:
        out, report = os.path.join(tmp, "bake.vdb"), os.path.join(tmp, "report.json")
        print("| run | voxels | bake s (set-up + compute + .vdb write) | convert s | .nvdb write s | .nvdb GB | convert / bake | (with writing) |")
        print("|---|---|---|---|---|---|---|---|")
        for r in range(repeats):
            subprocess.run([xylo, "bake", args.config, "-o", out, "--nanovdb", "--report", report, "-q", *extra],
                           check=True)
            j = json.load(open(report))
            bake = j["setup_seconds"] + j["compute_seconds"] + j["write_seconds"]
            nano = j["nanovdb"]
            ratios.append(nano["convert_seconds"] / bake)
            with_write.append((nano["convert_seconds"] + nano["write_seconds"]) / bake)
            print("| %d | %s | %.2f | %.2f | %.2f | %.2f | **%.3f** | (%.3f) |" % (
                r + 1, format(j["active_voxels"], ","), bake, nano["convert_seconds"], nano["write_seconds"],
                nano["bytes"] / 1e9, ratios[-1], with_write[-1]))
            for f in (out, out[:-4] + ".nvdb"):
                os.remove(f)
    print("median conversion / bake %.3f (target < 0.10); with the .nvdb's writing %.3f" % (
        statistics.median(ratios), statistics.median(with_write)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
