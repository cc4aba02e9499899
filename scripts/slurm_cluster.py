"""A private single-node Slurm cluster for xylo's Slurm test and benchmark (slurm_cluster.sh).

    with Cluster(folder) as cluster:      # started on free ports, SLURM_CONF in cluster.env
        ... sbatch with env=cluster.env; cluster.jobs.append(job_id); cluster.states(ids) ...
                                          # on exit its jobs are cancelled, its daemons stopped

Starting it needs root (munged and slurmd run as their users); `missing_slurm()` names the
programs that are not installed (scripts/deps.sh installs them).
"""

import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "slurm_cluster.sh"
# Slurm states after which a job does not run again (a requeued task goes back to PENDING).
FINAL = {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL",
         "DEADLINE", "REVOKED", "SPECIAL_EXIT"}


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


class Cluster:
    """The cluster in `folder` (its configuration, spool, logs): `env` is what its clients need."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.env = dict(os.environ)
        ctld, slurmd = free_ports(2)
        self.env.update(SLURM_CLUSTER_CTLD_PORT=str(ctld), SLURM_CLUSTER_SLURMD_PORT=str(slurmd))
        self.jobs = []  # ids of the jobs submitted, cancelled when it stops

    def _script(self, verb):
        return subprocess.run([str(SCRIPT), verb, str(self.folder)], env=self.env, stdin=subprocess.DEVNULL,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)

    def start(self):
        """Starts the daemons; raises RuntimeError with the script's messages when they do not."""
        r = self._script("start")
        m = re.fullmatch(r"export SLURM_CONF=(\S+)\s*", r.stdout)
        if r.returncode != 0 or not m:
            raise RuntimeError(f"the Slurm cluster did not start (exit {r.returncode}):\n{r.stdout}{r.stderr}")
        self.env["SLURM_CONF"] = m.group(1)
        return self

    def states(self, ids):
        """{job or task id: state} of the jobs `ids` (a list, or comma-separated) Slurm still knows."""
        ids = ids if isinstance(ids, str) else ",".join(ids)
        r = subprocess.run(["squeue", "-h", "-t", "all", "-j", ids, "-o", "%i %T"], env=self.env,
                           stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=30)
        return dict(line.split() for line in r.stdout.splitlines() if line.strip())

    def cancel(self):
        """Cancels what is left of the jobs submitted, and waits (20 s at most) for them to end."""
        if not self.jobs or "SLURM_CONF" not in self.env:
            return
        try:
            subprocess.run(["scancel", *self.jobs], env=self.env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=30)
            end = time.monotonic() + 20
            while time.monotonic() < end and not all(s in FINAL for s in self.states(self.jobs).values()):
                time.sleep(0.5)
        except subprocess.TimeoutExpired:
            pass  # the controller does not answer: stopping the daemons is all that is left

    def stop(self):
        """Stops the daemons; a failure is printed, not raised (it runs while cleaning up)."""
        r = self._script("stop")
        if r.returncode != 0:
            print(f"slurm_cluster.sh stop: exit {r.returncode}: {r.stderr}", file=sys.stderr)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        try:
            self.cancel()
        finally:
            self.stop()
        return False
