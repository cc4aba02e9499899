#!/usr/bin/python3
"""A sharded bake through Slurm against the same bake run directly, measured in one run.

A private single-node Slurm cluster (scripts/slurm_cluster.sh, on free ports, in the work
folder; needs root) runs `xylo plan --shards N --threads-per-shard 1 --slurm` plans of one log
(the default config at 0.9 mm: ~9 M voxels, ~6 s on one core) for N = 1, 2 and 4, each
submitted with its submit.sh and timed from the submit to the merge job's end. For reference
the same bake runs directly: `xylo bake --threads 1` and `--threads 2` (process wall time).

The jobs run xylo through a timing wrapper ($XYLO, which submit.sh passes on): it logs each
xylo process's start and end (wall clock), so that
  wall       = the merge job's last xylo process's end (its `xylo verify` of the merged file)
               less the moment submit.sh was started;
  shard s    = each shard's own bake seconds, from its log line "wrote ...: ..., X s (...)";
  merge s    = the merge job's xylo processes (xylo merge, then xylo verify of the result);
  ideal      = Σ shard s / min(N, cores) + merge s: the shards packed on the cores without a
               gap, then the merge, nothing else;
  overhead   = (wall − ideal) / N per shard: Slurm's scheduling (submit → first start,
               a freed core → the next task, last shard → merge through afterok), each
               process's start (program, manifest), and what the shards lose to each other;
  start lag  = submit → the first shard's xylo start; merge lag = the last shard's xylo end →
               the merge's xylo start (Slurm's dependency release and scheduling).
Every merged file's content hash is checked against the direct bake's (column "same").
Times are medians over the repeats; the cluster is always stopped, and the work folder removed
unless given with --dir.

Usage: bench/bench_slurm.py [--build build] [--config CONFIG.toml] [--voxel 0.9] [--shards 1,2,4]
                            [--repeats 3] [--quick] [--json] [--dir DIR]
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from slurm_cluster import FINAL, Cluster  # noqa: E402 (scripts/ is not a package)

# What the jobs run as $XYLO: the real xylo, its start and end (s since the epoch) logged to stderr.
TIMER = """\
#!/bin/bash
start=$(date +%s.%N)
{xylo} "$@"
status=$?
echo "xylo-time: ${{1:-}} $start $(date +%s.%N) exit $status" >&2
exit $status
"""
WROTE = re.compile(r"^wrote (\S+): .*?, ([\d.]+) s \(", re.M)
TIMED = re.compile(r"^xylo-time: (\S+) ([\d.]+) ([\d.]+) exit (\d+)$", re.M)
HASH = re.compile(r"^(\S+): verified \(\d+ grids, content hash ([0-9a-f]+)\)$", re.M)


def log(*args):
    print(*args, file=sys.stderr, flush=True)


def run(cmd, env=None, cwd=None):
    """Runs cmd; returns (wall seconds, stdout); exits with its stderr when it fails."""
    start = time.perf_counter()
    r = subprocess.run(cmd, env=env, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if r.returncode != 0:
        raise SystemExit(f"bench: {' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    return wall, r.stdout


def logs_text(slurm):
    return "\n".join(f"---- {f.name}\n{f.read_text(errors='replace')}" for f in sorted((slurm / "logs").glob("*")))


def slurm_run(cluster, work, xylo, timer, config, voxel, n, timeout):
    """Plans n shards, submits them, waits for the merge; returns the figures of the run."""
    folder = work / f"shards-{n}"
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir()
    config_arg = [config] if config else []
    run([xylo, "plan", *config_arg, "--voxel", str(voxel), "--shards", str(n), "--threads-per-shard", "1",
         "--no-calibrate", "-o", folder / "plan.json", "--slurm", folder / "slurm"], env=cluster.env)
    plan = json.loads((folder / "plan.json").read_text())
    if len(plan["shards"]) != n:
        raise SystemExit(f"bench: --shards {n} planned {len(plan['shards'])} shards")
    slurm = folder / "slurm"
    env = dict(cluster.env, XYLO=str(timer))
    submitted = time.time()
    _, out = run([slurm / "submit.sh"], env=env)
    array, merge = (slurm / "jobs").read_text().split()
    cluster.jobs += [array, merge]
    deadline = time.monotonic() + timeout
    seen = {}
    while True:
        now = cluster.states([array, merge])
        seen.update(now)
        if seen.get(merge) in FINAL and all(s in FINAL for s in now.values()):
            break
        if time.monotonic() > deadline:
            raise SystemExit(f"bench: {n} shards not merged after {timeout} s: {now}\n{logs_text(slurm)}")
        time.sleep(0.25)
    if seen[merge] != "COMPLETED":
        raise SystemExit(f"bench: {n} shards: the jobs ended {seen}\n{logs_text(slurm)}")
    detected = time.time()

    shard_own, bake_starts, bake_ends = [], [], []
    for k in range(n):
        text = (slurm / "logs" / f"bake-{array}_{k}.out").read_text()
        wrote = WROTE.findall(text)
        timed = [t for t in TIMED.findall(text) if t[0] == "bake"]
        if len(wrote) != 1 or len(timed) != 1:
            raise SystemExit(f"bench: shard {k}'s log is not one bake:\n{text}")
        shard_own.append(float(wrote[0][1]))
        bake_starts.append(float(timed[0][1]))
        bake_ends.append(float(timed[0][2]))
    text = (slurm / "logs" / f"merge-{merge}.out").read_text()
    timed = {t[0]: (float(t[1]), float(t[2])) for t in TIMED.findall(text)}
    merged_hash = HASH.findall(text)
    if set(timed) != {"merge", "verify"} or len(merged_hash) != 1:
        raise SystemExit(f"bench: the merge's log is not a merge and a verify:\n{text}")
    merge_own = float(WROTE.findall(text)[0][1])
    merge_start, merge_end = timed["merge"][0], timed["verify"][1]
    result = {
        "shards": n,
        "wall_seconds": merge_end - submitted,
        "detected_seconds": detected - submitted,
        "shard_seconds": shard_own,
        "shard_seconds_sum": sum(shard_own),
        "shard_process_seconds_sum": sum(e - s for s, e in zip(bake_starts, bake_ends)),
        "merge_seconds": sum(e - s for s, e in timed.values()),
        "merge_own_seconds": merge_own,
        "start_lag_seconds": min(bake_starts) - submitted,
        "merge_lag_seconds": merge_start - max(bake_ends),
        "content_hash": merged_hash[0][1],
    }
    cores = os.cpu_count() or 1
    result["ideal_seconds"] = result["shard_seconds_sum"] / min(n, cores) + result["merge_seconds"]
    result["overhead_per_shard_seconds"] = (result["wall_seconds"] - result["ideal_seconds"]) / n
    shutil.rmtree(folder)  # a few hundred MB of shards and the merged file
    return result


def direct_run(work, xylo, config, voxel, threads):
    out = work / "direct.vdb"
    config_arg = [config] if config else []
    wall, text = run([xylo, "bake", *config_arg, "--voxel", str(voxel), "--threads", str(threads), "-o", out])
    _, check = run([xylo, "verify", out])
    out.unlink()
    return {"threads": threads, "wall_seconds": wall, "bake_seconds": float(WROTE.findall(text)[0][1]),
            "content_hash": HASH.findall(check)[0][1]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--config", help="log config (default: xylo's embedded configs/default.toml)")
    ap.add_argument("--voxel", type=float, help="voxel size, mm (default 0.9; 2 with --quick)")
    ap.add_argument("--shards", help="comma-separated shard counts (default 1,2,4; 1,2 with --quick)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="the smallest log (2 mm), 1 and 2 shards (checks that it runs)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON instead of the table")
    ap.add_argument("--dir", help="work folder (default: a temporary folder, removed); no spaces")
    ap.add_argument("--timeout", type=float, default=600, help="seconds one submission may take (default 600)")
    a = ap.parse_args()

    xylo = os.path.abspath(os.path.join(a.build, "tools", "xylo"))
    if not os.access(xylo, os.X_OK):
        sys.exit(f"bench: {xylo} is not an executable: --build names the build folder")
    voxel = a.voxel or (2.0 if a.quick else 0.9)
    counts = [int(x) for x in (a.shards or ("1,2" if a.quick else "1,2,4")).split(",")]
    config = os.path.abspath(a.config) if a.config else None
    work = Path(a.dir).resolve() if a.dir else Path(tempfile.mkdtemp(prefix="xylo-bench-slurm-")).resolve()
    work.mkdir(parents=True, exist_ok=True)
    work.chmod(0o755)  # munged runs as the munge user and keeps its log in the cluster's folder
    timer = work / "xylo-timer.sh"
    timer.write_text(TIMER.format(xylo=xylo))
    timer.chmod(0o755)
    cores = os.cpu_count() or 1

    runs = {n: [] for n in counts}
    direct = {1: [], 2: []}
    try:
        with Cluster(work / "cluster") as cluster:
            for i in range(a.repeats):
                # Every other repeat the other way round, so that no run always follows the same one.
                order = [("slurm", n) for n in counts] + [("direct", 1), ("direct", 2)]
                for kind, n in (order if i % 2 == 0 else order[::-1]):
                    if kind == "slurm":
                        r = slurm_run(cluster, work, xylo, timer, config, voxel, n, a.timeout)
                        runs[n].append(r)
                        log(f"repeat {i + 1}: {n} shards: wall {r['wall_seconds']:.2f} s, shards "
                            f"{r['shard_seconds_sum']:.2f} s, merge {r['merge_seconds']:.2f} s")
                    else:
                        r = direct_run(work, xylo, config, voxel, n)
                        direct[n].append(r)
                        log(f"repeat {i + 1}: direct, {n} thread(s): wall {r['wall_seconds']:.2f} s")
    except RuntimeError as e:  # the cluster did not start
        raise SystemExit(f"bench: {e}")
    finally:
        if not a.dir:
            shutil.rmtree(work, ignore_errors=True)

    med = statistics.median
    reference = direct[1][0]["content_hash"]
    results = {"config": a.config or "default (embedded)", "voxel_mm": voxel, "repeats": a.repeats, "cores": cores,
               "slurm": [], "direct": []}
    for n, rs in runs.items():
        row = {"shards": n, "same_content_hash": all(r["content_hash"] == reference for r in rs), "runs": rs}
        for key in ("wall_seconds", "detected_seconds", "shard_seconds_sum", "shard_process_seconds_sum",
                    "merge_seconds", "merge_own_seconds", "ideal_seconds", "overhead_per_shard_seconds",
                    "start_lag_seconds", "merge_lag_seconds"):
            row[key] = med(r[key] for r in rs)
        results["slurm"].append(row)
    for t, rs in direct.items():
        results["direct"].append({"threads": t, "wall_seconds": med(r["wall_seconds"] for r in rs),
                                  "bake_seconds": med(r["bake_seconds"] for r in rs),
                                  "same_content_hash": all(r["content_hash"] == reference for r in rs)})
    if a.json:
        print(json.dumps(results, indent=2))
        return
    print(f"# xylo through Slurm ({results['config']} at {voxel:g} mm, {a.repeats} repeats, {cores} cores, "
          f"single-node private cluster)\n")
    print("Medians. wall: submit.sh → the merge job's last xylo process done; shard s: Σ of the shards' own bake")
    print("seconds (their log lines); merge s: the merge job's xylo merge + xylo verify; ideal = Σ shard s / "
          f"min(N, {cores}) + merge s;")
    print("overhead = (wall − ideal) / N; start lag: submit → first shard's xylo start; merge lag: last shard's")
    print("xylo end → the merge's xylo start.\n")
    print("| run | wall s | Σ shard s | merge s | ideal s | overhead / shard s | start lag s | merge lag s | same |")
    print("|---|---|---|---|---|---|---|---|---|")
    for row in results["slurm"]:
        print(f"| Slurm, {row['shards']} shard{'s' if row['shards'] > 1 else ''} | {row['wall_seconds']:.2f} | "
              f"{row['shard_seconds_sum']:.2f} | {row['merge_seconds']:.2f} | {row['ideal_seconds']:.2f} | "
              f"**{row['overhead_per_shard_seconds']:.2f}** | {row['start_lag_seconds']:.2f} | "
              f"{row['merge_lag_seconds']:.2f} | {'yes' if row['same_content_hash'] else 'NO'} |")
    for row in results["direct"]:
        print(f"| direct, --threads {row['threads']} | {row['wall_seconds']:.2f} | {row['bake_seconds']:.2f} | – | – | – "
              f"| – | – | {'yes' if row['same_content_hash'] else 'NO'} |")
    print("\n(direct: wall is the process's; Σ shard s is the bake's own seconds from its line. The merge's own")
    print("seconds, without its process start and the verify: " +
          ", ".join(f"{r['shards']} shards {r['merge_own_seconds']:.2f} s" for r in results["slurm"]) + ".)")


if __name__ == "__main__":
    main()
