#!/usr/bin/env bash
# One shard of a monodrive validation per array task; submit.sh submits it
# with the merge after it. The array size is the shard count:
#   sbatch --array=0-7 validate.sbatch
#
# Environment (exported by sbatch from the submitting shell):
#   MONODRIVE  the binary (default: monodrive on PATH)
#   SCENARIOS  a --scenarios glob (default: the whole embedded catalog)
#   OUT        the sweep's directory (default: out-slurm); shard K writes OUT/shard-K
#
#SBATCH --job-name=monodrive-validate
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
out="${OUT:-out-slurm}"
args=(validate --quiet
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
    --out "$out/shard-$SLURM_ARRAY_TASK_ID"
    --jobs "${SLURM_CPUS_PER_TASK:-1}")
if [[ -n "${SCENARIOS:-}" ]]; then
    args+=(--scenarios "$SCENARIOS")
fi
status=0
"${MONODRIVE:-monodrive}" "${args[@]}" || status=$?
# 3 (a verdict not as expected) and 4 (a metric moved) are results, not
# failures: the shard is complete, and the merge reports them with its exit code.
case $status in
    3 | 4) exit 0 ;;
    *) exit "$status" ;;
esac
