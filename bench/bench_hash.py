#!/usr/bin/python3
"""The integrity records' cost (issue 17: under 5 % of a bake), measured in one run.

Each repeat bakes the config with `xylo bake --report`; the report times the content hashes of
the grids and the digest of the written file (hash_seconds, inside write_seconds) and the whole
bake (set-up + compute + write). Reported per repeat and as the median of the ratios.

Usage: bench/bench_hash.py [--build build] [--config configs/default.toml] [--repeats 3] [--quick]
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
    ap.add_argument("--quick", action="store_true", help="one small bake: proves the script works")
    args = ap.parse_args()
    xylo = os.path.join(args.build, "tools", "xylo")
    extra = ["--region", "-200,0,-200,200,10,200", "--voxel", "1"] if args.quick else []
    repeats = 1 if args.quick else args.repeats
    ratios = []
    with tempfile.TemporaryDirectory(prefix="xylo_bench_hash_") as tmp:
        out, report = os.path.join(tmp, "bake.vdb"), os.path.join(tmp, "report.json")
        print("| run | voxels | file GB | bake s (set-up + compute + write) | hashes + digest s | hash / bake |")
        print("|---|---|---|---|---|---|")
        for r in range(repeats):
            subprocess.run([xylo, "bake", args.config, "-o", out, "--report", report, "-q", *extra], check=True)
            j = json.load(open(report))
            bake = j["setup_seconds"] + j["compute_seconds"] + j["write_seconds"]
            ratios.append(j["hash_seconds"] / bake)
            print("| %d | %s | %.2f | %.2f | %.3f | **%.3f** |" % (
                r + 1, format(j["active_voxels"], ","), j["file_bytes"] / 1e9, bake, j["hash_seconds"], ratios[-1]))
            os.remove(out)
    print("median hashes / bake %.3f (target < 0.05)" % statistics.median(ratios))
    return 0


if __name__ == "__main__":
    sys.exit(main())
