#!/bin/bash
# Submits xylo plan @PLAN_ID@: the bake array, then the merge after it (afterok).
set -euo pipefail
cd @DIR_QUOTED@
array=$(sbatch --parsable bake.sbatch)
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:$array --kill-on-invalid-dep=yes merge.sbatch)
merge=${merge%%;*}
echo "submitted: bake array $array (@SHARDS@ shards), merge $merge"
echo "$array $merge" > jobs
