#!/usr/bin/python3
"""The bake against its limit (issue 2's speed targets), measured in one run.

For two sizes of one fixed config (every effect on), each side in a fresh process:
  bake      `xylo bake` of all default grids, written and fsync'd: its process's wall time, less
            that of an idle `xylo --version` run just after it (loading the program and its
            libraries, which the limit's own timer leaves out too);
  limit     copying the bake's own output grids (same topology and values) and writing them
            with the same compression, fsync'd (bench/copy_write; reading the input untimed).
Each repeat runs bake, limit and the 1-thread bake back to back (they share the machine's
noise of the moment); the ratios are the medians of the per-repeat ratios.
Also: the compute part's 2-thread speed-up (bake --threads 1 vs 2), cost per voxel at both
sizes (linearity), and the larger bake's peak RSS less an idle `xylo --version`, against the
grids' own in-memory size (OpenVDB memUsage). The compute part is the field plus the first
touch of the fresh leaf memory; each repeat also times the two apart, on one thread and on
two: the field alone over the same leaves (bench/field_speed, into per-thread scratch) and
the deep copy of the bake's grids without the write (bench/copy_write OUT "-"), whose time
is little but the first touch of as much fresh memory.

Usage: bench/bench_bake.py [--build build] [--config configs/default.toml] [--repeats 3]
                           [--quick] [--json out.json]
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd, env=None):
    """Runs cmd; returns (wall seconds, peak RSS in bytes, stdout)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    out = proc.stdout.read().decode()
    err = proc.stderr.read().decode()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit(f"bench: {' '.join(cmd)} failed ({proc.returncode}):\n{err}")
    return wall, usage.ru_maxrss * 1024, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--config", default="configs/default.toml")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="small sizes (for CI: checks that it runs)")
    ap.add_argument("--json", help="also write the figures as JSON here")
    ap.add_argument("--dir", help="folder for the .vdb files (default: a temporary folder)")
    a = ap.parse_args()

    xylo = os.path.join(a.build, "tools", "xylo")
    copy_write = os.path.join(a.build, "bench", "copy_write")
    field_speed = os.path.join(a.build, "bench", "field_speed")
    # Two sizes: slices of the log along its axis, the larger four times the smaller.
    sizes = {"small": 50.0, "large": 200.0} if not a.quick else {"small": 5.0, "large": 20.0}
    work = a.dir or tempfile.mkdtemp(prefix="xylo-bench-")
    os.makedirs(work, exist_ok=True)

    idle_wall, idle_rss, _ = run([xylo, "--version"])
    results = {"config": a.config, "repeats": a.repeats, "idle_rss_bytes": idle_rss, "sizes": {}}
    for name, height in sizes.items():
        out = os.path.join(work, f"{name}.vdb")
        copy = os.path.join(work, f"{name}-copy.vdb")
        report = os.path.join(work, f"{name}.json")
        region = f"-1000,0,-1000,1000,{height},1000"
        bake_cmd = [xylo, "bake", a.config, "-o", out, "--region", region, "--quiet", "--report", report]
        # Each repeat runs the bake, its limit and the one-thread bake back to back, so that
        # each pair shares the machine's conditions of the moment: the ratios are taken per
        # repeat (bake / its own limit, 1-thread / 2-thread compute), then their median. Every
        # other repeat runs the one-thread bake first, so that neither compute always follows
        # the same program (the bake and its limit stay side by side).
        bakes, gross, limits, computes, writes, copies, limit_writes, rss, one = [], [], [], [], [], [], [], [], []
        fields = {1: [], 2: []}
        copy_one = []

        def one_thread():
            run(bake_cmd + ["--threads", "1"])
            r1 = json.load(open(report))
            one.append(r1["setup_seconds"] + r1["compute_seconds"])

        def field_alone(threads):
            # "... ns/point inside (L leaves, P points inside, S s on N threads)"
            _, _, text = run([field_speed, a.config, "0.5", "1", str(height), str(threads)])
            fields[threads].append(float(text.rsplit(", ", 1)[1].split(" s on ")[0]))

        for i in range(a.repeats):
            if i % 2 == 1:
                one_thread()
            wall, peak, _ = run(bake_cmd)
            idle, _, _ = run([xylo, "--version"])
            r = json.load(open(report))
            gross.append(wall)
            bakes.append(wall - idle)
            computes.append(r["setup_seconds"] + r["compute_seconds"])
            writes.append(r["write_seconds"])
            rss.append(peak)
            _, _, text = run([copy_write, out, copy])
            lim = json.loads(text)
            limits.append(lim["total_seconds"])
            copies.append(lim["copy_seconds"])
            limit_writes.append(lim["write_seconds"])
            if i % 2 == 0:
                one_thread()
            # The compute part taken apart, in the same minutes: the field alone and the first
            # touch of fresh leaf memory (copy only), each on one thread and on two.
            for t in ((1, 2) if i % 2 == 0 else (2, 1)):
                field_alone(t)
            _, _, text = run([copy_write, out, "-", "1"])
            copy_one.append(json.loads(text)["copy_seconds"])
        r = json.load(open(report))
        s = {
            "voxels": r["active_voxels"],
            "grids": r["grids"],
            "grid_bytes": r["grid_bytes"],
            "file_bytes": r["file_bytes"],
            "bake_seconds": statistics.median(bakes),
            "bake_seconds_with_startup": statistics.median(gross),
            "bake_write_seconds": statistics.median(writes),
            "limit_seconds": statistics.median(limits),
            "limit_copy_seconds": statistics.median(copies),
            "limit_write_seconds": statistics.median(limit_writes),
            "compute_seconds_2_threads": statistics.median(computes),
            "compute_seconds_1_thread": statistics.median(one),
            "peak_rss_bytes": max(rss),
            "field_seconds_1_thread": statistics.median(fields[1]),
            "field_seconds_2_threads": statistics.median(fields[2]),
            "copy_seconds_1_thread": statistics.median(copy_one),
        }
        s["ratio"] = statistics.median(b / l for b, l in zip(bakes, limits))
        s["speedup"] = statistics.median(o / c for o, c in zip(one, computes))
        s["field_speedup"] = statistics.median(o / t for o, t in zip(fields[1], fields[2]))
        s["copy_speedup"] = statistics.median(o / t for o, t in zip(copy_one, copies))
        s["ratio_of_best"] = min(bakes) / min(limits)
        s["ratio_with_startup"] = statistics.median(g / l for g, l in zip(gross, limits))
        s["ratios"] = [b / l for b, l in zip(bakes, limits)]
        s["ns_per_voxel"] = 1e9 * s["bake_seconds"] / s["voxels"]
        s["memory_ratio"] = (s["peak_rss_bytes"] - idle_rss) / s["grid_bytes"]
        results["sizes"][name] = s
        for f in (out, copy):
            if os.path.exists(f):
                os.remove(f)

    small, large = results["sizes"]["small"], results["sizes"]["large"]
    results["linearity"] = large["ns_per_voxel"] / small["ns_per_voxel"]
    print(f"# xylo bake vs its limit ({a.config}, {a.repeats} repeats, {os.cpu_count()} cores)\n")
    print("Times are medians; ratio and speed-up are medians of the per-repeat ratios; best = ratio of the fastest runs;")
    print("the bake's time is less an idle `xylo --version` (in brackets: the ratio with it).\n")
    print("| size | voxels × grids | bake s | limit s | ratio | (best) | compute 1 → 2 threads | speed-up | ns/voxel | peak RSS / grids |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, s in results["sizes"].items():
        print(f"| {name} | {s['voxels'] / 1e6:.1f} M × {s['grids']} | {s['bake_seconds']:.2f} | {s['limit_seconds']:.2f} | "
              f"**{s['ratio']:.2f}** ({s['ratio_with_startup']:.2f}) | {s['ratio_of_best']:.2f} | {s['compute_seconds_1_thread']:.2f} → "
              f"{s['compute_seconds_2_threads']:.2f} s | {s['speedup']:.2f}× | {s['ns_per_voxel']:.0f} | "
              f"{s['memory_ratio']:.3f} |")
        print(f"<!-- {name}: per-repeat ratios " + ", ".join(f"{x:.2f}" for x in s["ratios"]) + " -->")
    print("\nWhere the time goes (medians, s): bake ≈ compute + write; limit = copy + write.\n")
    print("| size | bake compute | bake write | limit copy | limit write |")
    print("|---|---|---|---|---|")
    for name, s in results["sizes"].items():
        print(f"| {name} | {s['compute_seconds_2_threads']:.2f} | {s['bake_write_seconds']:.2f} | "
              f"{s['limit_copy_seconds']:.2f} | {s['limit_write_seconds']:.2f} |")
    print("\nThe compute part's speed-up taken apart (medians, s, 1 → 2 threads; per-repeat speed-ups' median):")
    print("the field alone over the same leaves (field_speed) and the first touch of as much fresh memory")
    print("(copy_write's deep copy of the bake's grids, no write).\n")
    print("| size | compute (bake) | speed-up | field alone | speed-up | deep copy | speed-up |")
    print("|---|---|---|---|---|---|---|")
    for name, s in results["sizes"].items():
        print(f"| {name} | {s['compute_seconds_1_thread']:.2f} → {s['compute_seconds_2_threads']:.2f} | {s['speedup']:.2f}× | "
              f"{s['field_seconds_1_thread']:.2f} → {s['field_seconds_2_threads']:.2f} | {s['field_speedup']:.2f}× | "
              f"{s['copy_seconds_1_thread']:.2f} → {s['limit_copy_seconds']:.2f} | {s['copy_speedup']:.2f}× |")
    print(f"\ncost per voxel, large / small: {results['linearity']:.2f} (1 = linear)")
    print("targets: ratio <= 1.5, speed-up >= 1.8, peak RSS / grids <= 1.25 (larger size), linear cost")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=2)
    if not a.dir:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
