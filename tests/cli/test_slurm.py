"""xylo's Slurm scripts end to end, on a private single-node cluster (scripts/slurm_cluster.sh).

A 3-shard plan of the default log at 2 mm (~0.85 M voxels) is submitted with the submit.sh that
`xylo plan --slurm` writes, through a wrapper named by $XYLO: shard 1's first attempt
(SLURM_RESTART_COUNT unset) has its bake killed by SIGKILL as soon as the bake's temporary
appears (in its write), so that the attempt fails and leaves a temporary behind. Then:
- the failed shard requeues itself and its second attempt bakes it (two attempts in its log),
  and the merge (afterok on the array, --kill-on-invalid-dep=yes) still runs and succeeds;
- no temporary or partial file is left in the shard folder;
- the merged .vdb verifies, with the content hash of the single bake (`xylo bake --voxel 2`);
- submitting again, every shard task says its shard is complete and verified and skips it,
  and no shard file changes (mtimes).
The cluster's daemons are always stopped (and its jobs cancelled), also when the test fails.
Skipped only when the Slurm daemons and clients are not installed (scripts/deps.sh installs
them); starting the cluster needs root.

Run with Debian's interpreter:
  XYLO_BIN=$PWD/build/tools/xylo PYTHONPATH=tests/cli /usr/bin/python3 -m unittest -v test_slurm
"""

import json
import os
import re
import shutil
import socket
import stat
import subprocess
import tempfile
import time
import unittest
from pathlib import Path

from cli_util import run_xylo, xylo_binary

XYLO = None
CLUSTER = Path(__file__).resolve().parents[2] / "scripts" / "slurm_cluster.sh"
FAILING = 1  # the shard whose first attempt is killed
# Slurm states after which a job does not run again (a requeued task goes back to PENDING).
FINAL = {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL",
         "DEADLINE", "REVOKED", "SPECIAL_EXIT"}
SCALE = 3 if os.environ.get("XYLO_SANITIZED") else 1
TEMPORARY = ".xylo-tmp-"


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


def missing_slurm():
    """The Slurm and MUNGE programs that are not installed (daemons are in sbin)."""
    path = os.environ.get("PATH", "") + ":/usr/sbin:/sbin"
    return [b for b in ("sbatch", "squeue", "scontrol", "slurmctld", "slurmd", "munged") if not shutil.which(b, path=path)]


def free_ports(n):
    """n TCP ports free right now (the cluster's own, so that it does not clash with another)."""
    socks = []
    try:
        for _ in range(n):
            s = socket.socket()
            s.bind(("", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


WRAPPER = """\
#!/bin/bash
# Written by test_slurm.py: runs xylo, but shard {k}'s first Slurm attempt (SLURM_RESTART_COUNT
# unset) fails: its bake is killed (SIGKILL) as soon as its temporary appears, or, when the bake
# is done before the wrapper sees one, the attempt exits 1 all the same.
real={real}
if [ "${{1:-}}" = bake ] && [ "${{SLURM_ARRAY_TASK_ID:-}}" = {k} ] && [ -z "${{SLURM_RESTART_COUNT:-}}" ]; then
  "$real" "$@" &
  pid=$!
  start=$(date +%s%N)
  while kill -0 "$pid" 2>/dev/null; do
    for f in {folder}/.{name}{tmp}*; do
      [ -e "$f" ] || continue
      kill -KILL "$pid"
      ms=$(( ($(date +%s%N) - start) / 1000000 ))
      wait "$pid"
      if [ -e "$f" ]; then echo "wrapper: killed the bake (SIGKILL) in its write, $ms ms in: left $(basename "$f")" >&2
      else echo "wrapper: killed the bake (SIGKILL) $ms ms in, after its rename" >&2; fi
      exit 1
    done
    sleep 0.01
  done
  wait "$pid"
  echo "wrapper: the bake ended (exit $?) before its temporary was seen: failing the attempt without a kill" >&2
  exit 1
fi
exec "$real" "$@"
"""


class Slurm(unittest.TestCase):
    def setUp(self):
        missing = missing_slurm()
        if missing:
            self.skipTest("Slurm is not installed (missing " + ", ".join(missing) + "; scripts/deps.sh installs it)")
        self.tmp = Path(tempfile.mkdtemp(prefix="xylo-slurm-")).resolve()
        self.addCleanup(shutil.rmtree, self.tmp, ignore_errors=True)
        self.tmp.chmod(0o755)  # munged runs as the munge user and keeps its log and pid file in here
        self.cluster = self.tmp / "cluster"
        self.env = dict(os.environ)
        ctld, slurmd = free_ports(2)
        self.env.update(SLURM_CLUSTER_CTLD_PORT=str(ctld), SLURM_CLUSTER_SLURMD_PORT=str(slurmd))
        self.jobs = []
        # Cleanups run last first: the jobs are cancelled, then the daemons stopped, then the folder goes.
        self.addCleanup(self.stop_cluster)
        self.addCleanup(self.cancel_jobs)
        r = subprocess.run([str(CLUSTER), "start", str(self.cluster)], env=self.env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, "the cluster did not start:\n" + r.stderr)
        m = re.fullmatch(r"export SLURM_CONF=(\S+)\s*", r.stdout)
        self.assertTrue(m, r.stdout)
        self.env["SLURM_CONF"] = m.group(1)

    def stop_cluster(self):
        r = subprocess.run([str(CLUSTER), "stop", str(self.cluster)], env=self.env, stdin=subprocess.DEVNULL,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        if r.returncode != 0:
            print(f"\nslurm_cluster.sh stop: exit {r.returncode}: {r.stderr}")

    def cancel_jobs(self):
        """Cancels what is left of the jobs submitted (a failed test's), and waits for them to end."""
        if not self.jobs or "SLURM_CONF" not in self.env:
            return
        ids = ",".join(self.jobs)
        try:
            subprocess.run(["scancel", *self.jobs], env=self.env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=30)
            end = time.monotonic() + 20
            while time.monotonic() < end and not all(s in FINAL for s in self.states(ids).values()):
                time.sleep(0.5)
        except subprocess.TimeoutExpired:
            pass  # the controller does not answer: stopping the daemons is all that is left

    def run_xylo(self, *args, cwd):
        return run_xylo(*args, cwd=cwd, env=self.env, timeout=300 * SCALE, check=True).stdout

    def states(self, ids):
        """{job or task id: state} of the jobs ids (comma-separated) that Slurm still knows."""
        r = subprocess.run(["squeue", "-h", "-t", "all", "-j", ids, "-o", "%i %T"], env=self.env,
                           stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=30)
        return dict(line.split() for line in r.stdout.splitlines() if line.strip())

    def logs(self):
        """The Slurm jobs' logs and the controller's last lines, for a failure's message."""
        out = []
        for f in sorted((self.slurm / "logs").glob("*")):
            out.append(f"---- {f.name}\n{f.read_text(errors='replace')}")
        ctld = self.cluster / "slurmctld.log"
        if ctld.exists():
            out.append("---- slurmctld.log (last 40 lines)\n" + "\n".join(ctld.read_text(errors="replace").splitlines()[-40:]))
        return "\n".join(out)

    def submit(self, xylo):
        """Runs submit.sh with $XYLO=xylo; returns (array id, merge id) from its jobs file."""
        env = dict(self.env, XYLO=str(xylo))
        r = subprocess.run([str(self.slurm / "submit.sh")], env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        array, merge = (self.slurm / "jobs").read_text().split()
        self.jobs += [array, merge]
        self.assertIn(f"bake array {array} (3 shards), merge {merge}", r.stdout)
        return array, merge

    def wait(self, array, merge):
        """Polls until the merge has ended (it runs after every shard) and no task runs or waits;
        fails, with the logs, if that does not come by the deadline or anything did not complete."""
        seen = {}
        while True:
            now = self.states(f"{array},{merge}")
            seen.update(now)
            if seen.get(merge) in FINAL and all(s in FINAL for s in now.values()):
                break
            if time.monotonic() > self.deadline:
                self.fail(f"jobs {array} and {merge} not done by the deadline: {now}\n{self.logs()}")
            time.sleep(0.5)
        tasks = {k: v for k, v in seen.items() if k.startswith(f"{array}_") and "[" not in k}
        if seen[merge] != "COMPLETED" or any(s != "COMPLETED" for s in tasks.values()):
            self.fail(f"array {array} and merge {merge} ended {seen}\n{self.logs()}")
        return tasks

    def test_a_failed_shard_is_retried_and_the_merge_still_runs(self):
        start = time.monotonic()
        self.deadline = start + 240 * SCALE
        plan_dir = self.tmp / "P"
        plan_dir.mkdir()
        self.slurm = plan_dir / "slurm"
        self.run_xylo("plan", "--voxel", "2", "--shards", "3", "--no-calibrate", "-o", "P/plan.json",
                      "--slurm", "P/slurm", cwd=self.tmp)
        manifest = json.loads((plan_dir / "plan.json").read_text())
        self.assertEqual(len(manifest["shards"]), 3)
        shard_files = [plan_dir / s["file"] for s in manifest["shards"]]
        folder = shard_files[0].parent
        wrapper = self.tmp / "xylo-wrapper.sh"
        wrapper.write_text(WRAPPER.format(k=FAILING, real=XYLO, folder=folder, name=shard_files[FAILING].name,
                                          tmp=TEMPORARY))
        wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)

        array, merge = self.submit(wrapper)
        self.wait(array, merge)
        waited = time.monotonic() - start

        # The failed shard: two attempts in its log, the first failed and requeued, the second baked it.
        log = (self.slurm / "logs" / f"bake-{array}_{FAILING}.out").read_text()
        attempts = [int(a) for a in re.findall(rf"^shard {FAILING}, attempt (\d+) ", log, re.M)]
        self.assertEqual(attempts, [1, 2], log)
        self.assertIn(f"shard {FAILING} failed (exit 1) on attempt 1; requeueing it", log)
        self.assertRegex(log, r"wrapper: (killed the bake|the bake ended)")
        self.assertIn(f"wrote {shard_files[FAILING]}", log)
        how = re.search(r"^wrapper: (.*)$", log, re.M).group(1)
        for k in range(3):
            if k != FAILING:
                other = (self.slurm / "logs" / f"bake-{array}_{k}.out").read_text()
                self.assertEqual(re.findall(rf"^shard {k}, attempt (\d+) ", other, re.M), ["1"], other)

        # Nothing but the shards in their folder (the killed attempt's temporary removed), nothing
        # partial beside the merged file.
        self.assertEqual(sorted(p.name for p in folder.iterdir()), sorted(f.name for f in shard_files))
        self.assertEqual([p.name for p in plan_dir.iterdir() if TEMPORARY in p.name], [])

        # The merged file is the single bake's.
        merged = plan_dir / "plan.vdb"
        self.assertTrue(merged.is_file(), self.logs())
        self.run_xylo("bake", "--voxel", "2", "-o", "single.vdb", "-q", cwd=self.tmp)
        hashes = {}
        for f in (merged, self.tmp / "single.vdb"):
            out = self.run_xylo("verify", f, cwd=self.tmp)
            m = re.fullmatch(rf"{re.escape(str(f))}: verified \(7 grids, content hash ([0-9a-f]+)\)\n", out)
            self.assertTrue(m, out)
            hashes[f.name] = m.group(1)
        self.assertEqual(hashes["plan.vdb"], hashes["single.vdb"])
        merge_log = (self.slurm / "logs" / f"merge-{merge}.out").read_text()
        self.assertIn(f"{merged}: verified", merge_log)

        # Submitted again (the real xylo): every shard is skipped, not one rewritten.
        mtimes = [f.stat().st_mtime_ns for f in shard_files]
        array2, merge2 = self.submit(XYLO)
        self.wait(array2, merge2)
        for k, f in enumerate(shard_files):
            log = (self.slurm / "logs" / f"bake-{array2}_{k}.out").read_text()
            self.assertIn(f"{f} is complete and verified", log)
            self.assertIn("; skipped", log)
            self.assertNotIn("wrote ", log)
        self.assertEqual([f.stat().st_mtime_ns for f in shard_files], mtimes)
        self.assertEqual(sorted(p.name for p in folder.iterdir()), sorted(f.name for f in shard_files))
        print(f"\nshard {FAILING}'s first attempt: {how}; retried, merged in {waited:.1f} s "
              f"(content hash {hashes['plan.vdb']}, the single bake's); resubmitted: 3 shards skipped; "
              f"{time.monotonic() - start:.1f} s in all")


if __name__ == "__main__":
    unittest.main()
