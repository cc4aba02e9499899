#!/usr/bin/env python3
"""Do two builds of xylo make the same outputs? The check that a change keeps every voxel and pixel.

Runs one list of jobs — every species preset baked and sliced, the paper's figures, the chair of
configs/furniture cut into every output (.vdb, .glb, .obj + .mtl + .png, maps .exr, .vtu, .inp,
cutlist.json, layout), a fit of a face and of its profile (TOML, PNG and SVG plots, the measured
CSV), a plan (manifest, Slurm scripts) with one shard baked and merged — with build A and with
build B, each in a folder of its own, and compares what they wrote file by file:

- .vdb and .exr by contents with bench/same_outputs (OpenVDB writes a random UUID into each
  file, so the bytes of two identical bakes differ);
- every other file byte for byte, except what holds wall-clock times: JSON files are compared
  with the keys of times dropped (timing_key), text with the lines of TIMING_LINES dropped and
  the two programs' paths (a plan's Slurm scripts name the program) read as one.

Build A runs every job in WORK/run, which then becomes WORK/A; build B then runs them in the same
WORK/run, which becomes WORK/B: both see the same paths, so paths written into outputs (a plan's
scripts) compare equal.

  python3 bench/same_outputs.py --a OLD/xylo --b build/tools/xylo --same build/bench/same_outputs
  exit 0: every output the same; 1: some differ (listed); 2: a job failed or bad usage.
"""
import argparse
import filecmp
import json
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CFG = os.path.join(ROOT, "configs")
# Values that are times (or follow from them), not outputs: keys of the JSON files that hold them
# (--report files, a plan's calibration and shard estimates), and the lines of the Slurm scripts
# and printed outputs that carry them or OpenVDB's random UUIDs.
def timing_key(k):
    return ("seconds" in k or "hours" in k or k.endswith("_per_voxel") or k.endswith("per_second")
            or k == "threads")


TIMING_LINES = ("#SBATCH --time=", "xylo:file_digest")


def species():
    return sorted(f[:-5] for f in os.listdir(os.path.join(CFG, "species")) if f.endswith(".toml"))


def jobs(quick):
    """(name, argv) in order; argv may refer to files an earlier job wrote (cwd: the output folder)."""
    out = []
    region = "-30,0,-30,30,40,30"  # a 60 x 40 x 60 mm block across the pith
    for s in species():
        out.append((f"bake-{s}", ["bake", "--species", s, "--voxel", "1", "--region", region, "-q",
                                  "-o", f"bake-{s}.vdb"]))
        if not quick:
            out.append((f"slice-{s}", ["slice", "--species", s, "--preset", "tangential", "--distance", "60",
                                       "--px", "256", "-q", "-o", f"slice-{s}.exr", "--png", f"slice-{s}.png"]))
    fig = os.path.join(CFG, "kawai2000")
    for f in sorted(os.listdir(fig)):
        if f.endswith(".toml") and (not quick or "fig9-moku.toml" == f):
            n = f[:-5]
            out.append((f"paper-{n}", ["slice", os.path.join(fig, f), "--preset", "radial", "--px", "256", "-q",
                                       "-o", f"paper-{n}.exr", "--png", f"paper-{n}.png", "--lic", f"paper-{n}-lic.png"]))
    out += [
        ("default-bake", ["bake", "--voxel", "2", "-q", "--nanovdb", "-o", "default.vdb",
                          "--report", "default-report.json"]),
        ("default-info", ["info", "default.vdb"]),
        ("vdb-slice", ["slice", "default.vdb", "--preset", "end", "--height", "150", "--px", "200", "-q",
                       "-o", "vdb-end.exr", "--png", "vdb-end.png"]),
        ("marschner", ["slice", os.path.join(fig, "fig9-moku.toml"), "--preset", "radial", "--model", "marschner",
                       "--px", "192", "-q", "--sweep", "-10,10,3", "--png", "sweep.png", "-o", "sweep.exr"]),
        ("sample", ["sample", "--species", "white-oak", "--at", "10,50,0", "--at", "0,100,80", "--voxel", "0.5", "--at", "-40,20,5"]),
        ("knots", ["knots", os.path.join(CFG, "knots.toml")]),
        ("knots-bake", ["bake", os.path.join(CFG, "knots.toml"), "--voxel", "2", "-q", "-o", "knots.vdb"]),
        ("fit-face", ["slice", os.path.join(fig, "fig5-wavy.toml"), "--preset", "tangential", "--px", "384", "-q",
                      "-o", "face.exr"]),
        ("fit-image", ["fit", "--image", "face.exr", "-q", "-o", "fit-image.toml", "--plot", "fit-image.png",
                       "--save-profile", "profile.csv"]),
        ("fit-profile", ["fit", "profile.csv", "-q", "-o", "fit-profile.toml", "--plot", "fit-profile.svg"]),
        ("fit-spiral", ["fit", "profile.csv", "--model", "spiral", "--loss", "cauchy", "-q", "-o", "fit-spiral.toml",
                        "--plot", "fit-spiral.png"]),
        ("plan", ["plan", "--voxel", "2", "--max-memory", "0.05", "-o", "plan.json", "--slurm", "jobs"]),
        ("plan-shard0", ["bake", "--manifest", "plan.json", "--shard", "0", "-q"]),
        ("plan-shard1", ["bake", "--manifest", "plan.json", "--shard", "1", "-q"]),
        ("cut-chair", ["cut", os.path.join(CFG, "furniture", "oak-log.toml"), "--cutlist",
                       os.path.join(CFG, "furniture", "chair.toml"), "-q", "-o", "chair",
                       "--layout", "chair-layout.png"] + (["--part", "seat", "--part", "legs-2"] if quick else [])),
        ("cut-leg", ["cut", os.path.join(CFG, "furniture", "oak-log.toml"), "--mesh", os.path.join(CFG, "furniture", "legs.obj"), "--part", "legs", "--sawing", "quarter",
                     "--repair", "--up", "z", "--tet-linear", "--outputs", "vdb,glb,tet", "-q", "-o", "leg",
                     "--layout", "leg-layout.svg"]),
    ]
    return out


def run(xylo, argv, cwd, log):
    t = time.time()
    p = subprocess.run([xylo] + argv, cwd=cwd, capture_output=True, text=True)
    with open(log, "a") as f:
        f.write(f"$ xylo {' '.join(argv)}\n{p.stdout}{p.stderr}exit {p.returncode} ({time.time() - t:.1f} s)\n")
    return p


def stripped(path):
    def drop(v):
        if isinstance(v, dict):
            return {k: drop(x) for k, x in v.items() if not timing_key(k)}
        if isinstance(v, list):
            return [drop(x) for x in v]
        return v
    with open(path) as f:
        return drop(json.load(f))


def same(a, b, same_bin, programs=()):
    """'' when a and b hold the same output, else what differs."""
    if a.endswith((".vdb", ".exr")):
        p = subprocess.run([same_bin, a, b], capture_output=True, text=True)
        return "" if p.returncode == 0 else (p.stdout + p.stderr).strip()
    if filecmp.cmp(a, b, shallow=False):
        return ""
    if a.endswith(".json"):
        return "" if stripped(a) == stripped(b) else "the values (times left out) differ"
    if a.endswith((".sbatch", ".sh", ".stdout")):
        def lines(p):
            with open(p) as f:
                text = f.read()
            for prog in programs:  # a plan's scripts name the program that wrote them
                text = text.replace(prog, "XYLO_PROGRAM")
            return [l for l in text.splitlines() if not any(t in l for t in TIMING_LINES)]
        return "" if lines(a) == lines(b) else "the lines (times and digests left out) differ"
    return "the bytes differ"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--a", required=True, help="the xylo program of build A (e.g. the commit before)")
    ap.add_argument("--b", required=True, help="the xylo program of build B")
    ap.add_argument("--same", required=True, help="bench/same_outputs (compares .vdb and .exr contents)")
    ap.add_argument("--work", default="same-outputs", help="folder for both builds' outputs (emptied first)")
    ap.add_argument("--quick", action="store_true", help="the bakes, one paper figure and two chair parts only")
    ap.add_argument("--only", help="run only the jobs whose name contains this")
    args = ap.parse_args()
    if os.path.exists(args.work):
        shutil.rmtree(args.work)
    sides = {"A": os.path.abspath(args.a), "B": os.path.abspath(args.b)}
    dirs = {k: os.path.join(args.work, k) for k in sides}
    run_dir = os.path.join(args.work, "run")
    t0 = time.time()
    for k, xylo in sides.items():
        os.makedirs(run_dir)
        for name, argv in jobs(args.quick):
            if args.only and args.only not in name:
                continue
            p = run(xylo, argv, run_dir, os.path.join(args.work, f"{k}.log"))
            if p.returncode != 0:
                print(f"{name}: build {k} failed (exit {p.returncode}):\n{p.stderr.strip()}", file=sys.stderr)
                return 2
            # Printed outputs (info, sample, knots) are outputs too; summaries with times are not.
            if argv[0] in ("info", "sample", "knots"):
                with open(os.path.join(run_dir, f"{name}.stdout"), "w") as f:
                    f.write(p.stdout)
            print(f"  {k} {name}  ({time.time() - t0:.0f} s)", flush=True)
        os.rename(run_dir, dirs[k])
    differ = 0
    files = 0
    for dirpath, _, names in os.walk(dirs["A"]):
        for n in sorted(names):
            a = os.path.join(dirpath, n)
            rel = os.path.relpath(a, dirs["A"])
            b = os.path.join(dirs["B"], rel)
            files += 1
            if not os.path.exists(b):
                print(f"DIFFERS {rel}: only in A")
                differ += 1
                continue
            why = same(a, b, args.same, tuple(sides.values()))
            if why:
                print(f"DIFFERS {rel}: {why}")
                differ += 1
    for dirpath, _, names in os.walk(dirs["B"]):
        for n in names:
            rel = os.path.relpath(os.path.join(dirpath, n), dirs["B"])
            if not os.path.exists(os.path.join(dirs["A"], rel)):
                print(f"DIFFERS {rel}: only in B")
                differ += 1
    print(f"{files} files compared, {differ} differ ({time.time() - t0:.0f} s)")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
