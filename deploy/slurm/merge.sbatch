#!/usr/bin/env bash
# Merges the shards of validate.sbatch into OUT/merged: the report.md,
# report.json, plots and logs one run would give. Submit it after the array
# (submit.sh does): sbatch --dependency=afterok:<array job id> merge.sbatch
#
# Environment: MONODRIVE and OUT as for validate.sbatch.
#
#SBATCH --job-name=monodrive-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%j.out
set -euo pipefail
out="${OUT:-out-slurm}"
exec "${MONODRIVE:-monodrive}" merge "$out"/shard-* --out "$out/merged"
