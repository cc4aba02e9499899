#!/bin/bash
# xylo plan @PLAN_ID@: one array task per shard (@SHARDS@), written by xylo plan --slurm.
# A task that fails requeues itself up to @RETRIES@ times; a shard already complete and verified is skipped.
#SBATCH --job-name=xylo-bake-@TAG@
#SBATCH --array=0-@LAST_SHARD@
#SBATCH --requeue
#SBATCH --cpus-per-task=@THREADS@
#SBATCH --mem=@MEMORY_MB@M
#SBATCH --time=@TIME@
#SBATCH --output="@DIR@/logs/bake-%A_%a.out"
#SBATCH --open-mode=append
@PARTITION@
#
# Why the retry is a self-requeue, and why it is done before this script ends:
# - Slurm does not requeue a task that fails by itself (--requeue covers node failures and
#   preemption only), and RequeueExit is the cluster's setting, not a job's: the task asks.
# - The merge waits with afterok on the whole array and --kill-on-invalid-dep=yes: a task that
#   ends FAILED, even for a moment, cancels the merge for good (within seconds, under
#   DependencyParameters=kill_invalid_depend). So the task requeues itself while it still runs:
#   it then never ends FAILED, only goes back to PENDING, and the merge keeps waiting. Only the
#   last allowed attempt's failure is final (and then cancels the merge, as it should).
# - scontrol requeue ends this script (SIGTERM) once Slurm has accepted it: nothing after it
#   runs then. The next attempt (SLURM_RESTART_COUNT=1, 2, ...) appends to the same log.
# - Slurm holds a requeued job for the cluster's credential lifetime (AuthInfo cred_expire,
#   120 s by default) after it has finished ending. `scontrol update StartTime=now` cannot
#   shorten that from here: it would have to run after this script has ended (run inside the
#   job it is accepted but overwritten when the requeue takes effect). Expect that wait per retry.
# - Each attempt bakes the shard into a temporary and renames it whole, and removes a killed
#   attempt's temporary; an attempt finding the shard complete and verified skips it.
if [ -z "${XYLO:-}" ]; then XYLO=@XYLO@; fi
attempt=$(( ${SLURM_RESTART_COUNT:-0} + 1 ))
echo "shard $SLURM_ARRAY_TASK_ID, attempt $attempt of at most @ATTEMPTS@, on $(hostname), $(date '+%F %T')"
"$XYLO" bake --manifest @MANIFEST@ --shard "$SLURM_ARRAY_TASK_ID" --threads "${SLURM_CPUS_PER_TASK:-@THREADS@}"
status=$?
if [ "$status" -ne 0 ] && [ "$attempt" -le @RETRIES@ ]; then
  echo "shard $SLURM_ARRAY_TASK_ID failed (exit $status) on attempt $attempt; requeueing it" >&2
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}" ||
    echo "shard $SLURM_ARRAY_TASK_ID: scontrol requeue failed; the task fails" >&2
elif [ "$status" -ne 0 ]; then
  echo "shard $SLURM_ARRAY_TASK_ID failed (exit $status) on attempt $attempt, the last allowed" >&2
fi
exit "$status"
