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
import stat
import subprocess
import sys
import tempfile
import time
import unittest
from pathlib import Path

from cli_util import run_xylo, xylo_binary

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
from slurm_cluster import FINAL, Cluster, missing_slurm  # noqa: E402 (scripts/ is not a package)

XYLO = None
FAILING = 1  # the shard whose first attempt is killed
SCALE = 3 if os.environ.get("XYLO_SANITIZED") else 1
TEMPORARY = ".xylo-tmp-"


def setUpModule():
    global XYLO
    XYLO = xylo_binary()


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
        self.slurm_cluster = Cluster(self.tmp / "cluster")
        self.cluster = self.slurm_cluster.folder
        self.env = self.slurm_cluster.env  # SLURM_CONF joins it when the cluster starts
        self.jobs = self.slurm_cluster.jobs
        # Cleanups run last first: the jobs are cancelled, then the daemons stopped, then the folder goes.
        self.addCleanup(self.slurm_cluster.stop)
        self.addCleanup(self.slurm_cluster.cancel)
        try:
            self.slurm_cluster.start()
        except RuntimeError as e:
            self.fail(str(e))

    def run_xylo(self, *args, cwd):
        return run_xylo(*args, cwd=cwd, env=self.env, timeout=300 * SCALE, check=True).stdout

    def states(self, ids):
        return self.slurm_cluster.states(ids)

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
