#!/usr/bin/env bash
# Submits a sharded validation: an array of N shard tasks, then the merge,
# which starts once every task succeeded (afterok). Prints both job ids.
#
#   deploy/slurm/submit.sh N        (MONODRIVE, SCENARIOS, OUT as in validate.sbatch)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
shards="${1:?usage: submit.sh N (the number of shards)}"
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
    echo "submit.sh: N = '$shards': expected a positive whole number of shards" >&2
    exit 2
fi
out="${OUT:-out-slurm}"
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((shards - 1))" --chdir="$PWD" \
    --output="$out/%x-%A_%a.out" --export=ALL "$here/validate.sbatch")
array="${array%%;*}"
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --chdir="$PWD" --output="$out/%x-%j.out" --export=ALL "$here/merge.sbatch")
merge="${merge%%;*}"
echo "array $array ($shards shards), merge $merge -> $out/merged"
