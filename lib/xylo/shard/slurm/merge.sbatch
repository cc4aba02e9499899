#!/bin/bash
# xylo plan @PLAN_ID@: after every shard (afterok), @MERGE_WHAT@.
#SBATCH --job-name=xylo-merge-@TAG@
#SBATCH --cpus-per-task=1
#SBATCH --mem=@MEMORY_MB@M
#SBATCH --time=@TIME@
#SBATCH --output="@DIR@/logs/merge-%j.out"
@PARTITION@
if [ -z "${XYLO:-}" ]; then XYLO=@XYLO@; fi
set -e
@COMMANDS@
