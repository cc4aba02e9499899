#!/usr/bin/env bash
# Private single-node Slurm cluster on this machine, for tests and benchmarks of the
# Slurm-facing parts of xylo. Needs root (Debian 12 packages, Slurm 22.05).
#   scripts/slurm_cluster.sh install      apt-get the daemons and clients if missing
#   scripts/slurm_cluster.sh start DIR    config + state + logs in DIR; prints "export SLURM_CONF=..."
#   scripts/slurm_cluster.sh stop DIR     stops what `start DIR` started (pid files in DIR)
# Use: conf=$(scripts/slurm_cluster.sh start /tmp/s) || exit 1; eval "$conf"; ...; scripts/slurm_cluster.sh stop /tmp/s
# Ports: SLURM_CLUSTER_CTLD_PORT (default 16817), SLURM_CLUSTER_SLURMD_PORT (default 16818).
# No accounting (no sacct): use squeue -t all / scontrol show job; a finished job stays known
# for at least MinJobAge=10 s (purged by a periodic sweep, so often up to a minute).
set -euo pipefail

die() { echo "slurm_cluster: $*" >&2; exit 1; }
usage() { die "usage: $0 install | start DIR | stop DIR"; }

# stop_pid NAME PIDFILE: TERM the process if it is still NAME, wait up to 10 s, then KILL.
stop_pid() {
  local name=$1 file=$2 pid i
  [[ -f "$file" ]] || return 0
  pid=$(cat "$file" 2>/dev/null || true)
  if [[ "$pid" =~ ^[0-9]+$ && "$(cat /proc/"$pid"/comm 2>/dev/null)" == "$name" ]] &&
     kill -TERM "$pid" 2>/dev/null; then
    for ((i = 0; i < 100; i++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm_cluster: $name ($pid) still running after 10 s, killing" >&2
      kill -KILL "$pid" 2>/dev/null || true; sleep 0.2
    fi
  fi
  rm -f "$file"
}

do_stop() {
  stop_pid slurmd "$1/slurmd.pid"
  stop_pid slurmctld "$1/slurmctld.pid"
  # munged only if this script started it (start then writes munged.ours).
  if [[ -f "$1/munged.ours" ]]; then stop_pid munged "$1/munge/munged.pid"; rm -f "$1/munged.ours"; fi
}

fail_start() {   # log tails to stderr, stop what was started, exit 1
  local f
  echo "slurm_cluster: start failed: $*" >&2
  for f in "$DIR/slurmctld.log" "$DIR/slurmd.log" "$DIR/munge/munged.log"; do
    if [[ -f "$f" ]]; then echo "---- tail of $f" >&2; tail -n 25 "$f" >&2; fi
  done
  do_stop "$DIR"
  exit 1
}

start_munge() {
  local dir=$1 i
  munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return 0
  mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge "$dir/munge"
  [[ -s /etc/munge/munge.key ]] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  chown munge:munge /etc/munge /etc/munge/munge.key /run/munge /var/lib/munge /var/log/munge "$dir/munge"
  chmod 400 /etc/munge/munge.key; chmod 700 /etc/munge "$dir/munge"; chmod 755 /run/munge
  runuser -u munge -- munged --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" >&2 || fail_start "munged did not start"
  touch "$dir/munged.ours"
  for ((i = 0; i < 50; i++)); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return 0; sleep 0.1; done
  fail_start "munged is not answering"
}

write_conf() {
  local dir=$1 host=$2 cpus mem
  cpus=$(nproc)
  # RealMemory above what slurmd measures drains the node: keep a 5% margin.
  mem=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.95 }' /proc/meminfo)
  cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm_cluster.sh: private single-node cluster, everything in $dir
ClusterName=xylotest
SlurmctldHost=$host
SlurmctldPort=${SLURM_CLUSTER_CTLD_PORT:-16817}
SlurmdPort=${SLURM_CLUSTER_SLURMD_PORT:-16818}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
# A requeued job waits cred_expire seconds before it may start again (default 120).
AuthInfo=cred_expire=10
MailProg=/bin/true
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# Without a default, a job with no --mem would take the whole node's memory.
DefMemPerCPU=$((mem / cpus))
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobRequeue=1
ReturnToService=2
SlurmdTimeout=30
MinJobAge=10
# Backfill every second: requeued jobs past their begin time start within ~1 s, not 30.
SchedulerParameters=bf_interval=1
# An afterok job whose dependency failed is cancelled instead of pending forever.
DependencyParameters=kill_invalid_depend
KillWait=5
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

do_start() {
  local dir=$1 host state="" deadline d pid
  [[ $EUID -eq 0 ]] || die "start needs root"
  for b in sinfo slurmctld slurmd munged munge; do command -v "$b" >/dev/null || die "$b missing: run '$0 install'"; done
  do_stop "$dir"   # leftovers of an earlier start in this DIR
  rm -rf "$dir/state" "$dir/spool" "$dir"/slurm*.log "$dir/munge/munged.log"
  mkdir -p "$dir/state" "$dir/spool"
  host=$(hostname -s)
  getent hosts "$host" >/dev/null || die "hostname '$host' does not resolve (add it to /etc/hosts)"
  write_conf "$dir" "$host"
  export SLURM_CONF="$dir/slurm.conf"
  start_munge "$dir"
  slurmctld -f "$SLURM_CONF" >&2 || fail_start "slurmctld exited with $?"
  slurmd -f "$SLURM_CONF" >&2 || fail_start "slurmd exited with $?"
  deadline=$((SECONDS + 30))
  while ((SECONDS < deadline)); do
    for d in slurmctld slurmd; do   # fail fast if a daemon died (e.g. its port is taken)
      pid=$(cat "$dir/$d.pid" 2>/dev/null || true)
      [[ -z "$pid" && $SECONDS -lt $((deadline - 25)) ]] && continue
      [[ "$(cat /proc/"$pid"/comm 2>/dev/null)" == "$d" ]] || fail_start "$d is not running"
    done
    state=$(timeout 5 sinfo -h -N -n "$host" -o %t 2>/dev/null || true)
    [[ "$state" == idle ]] && { echo "export SLURM_CONF=$SLURM_CONF"; return 0; }
    sleep 0.1
  done
  fail_start "node '$host' not idle after 30 s (state '${state:-unknown}')"
}

case "${1:-}" in
  install)
    for b in sbatch slurmd slurmctld munged; do command -v "$b" >/dev/null || missing=1; done
    [[ -n "${missing:-}" ]] || exit 0
    export DEBIAN_FRONTEND=noninteractive; pkgs=(slurmd slurmctld slurm-client munge)
    apt-get install -y -qq --no-install-recommends "${pkgs[@]}" >/dev/null 2>&1 ||
      { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${pkgs[@]}" >/dev/null; } ;;
  start) [[ -n "${2:-}" ]] || usage
         mkdir -p "$2"; DIR=$(cd "$2" && pwd -P)
         [[ "$DIR" != *[[:space:]]* ]] || die "DIR must not contain spaces (slurm.conf paths)"
         do_start "$DIR" ;;
  stop) [[ -n "${2:-}" ]] || usage
        [[ -d "$2" ]] || exit 0
        DIR=$(cd "$2" && pwd -P); do_stop "$DIR" ;;
  *) usage ;;
esac
