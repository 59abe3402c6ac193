#!/usr/bin/env bash
# Rapier (monodrive) and MuJoCo side by side on the same generated URDF, in one
# run: steps per second of each, their ratio, and how far the trajectories
# differ. Installs the PyPI `mujoco` into a virtual environment under target/.
#
#   benches/mujoco/run.sh [--d D] [--alpha-rate W] [--duration S] [--repeat N]
set -euo pipefail
cd "$(dirname "$0")/../.."
D=0.3 RATE=1.0 DURATION=3.0 REPEAT=3
while [ $# -gt 0 ]; do
  case "$1" in
    --d) D=$2; shift 2 ;;
    --alpha-rate) RATE=$2; shift 2 ;;
    --duration) DURATION=$2; shift 2 ;;
    --repeat) REPEAT=$2; shift 2 ;;
    *) echo "unknown argument $1 (expected --d, --alpha-rate, --duration, --repeat)" >&2; exit 2 ;;
  esac
done
# shellcheck source=benches/mujoco/setup.sh
source benches/mujoco/setup.sh
SECONDS_RAPIER=()
for _ in $(seq "$REPEAT"); do
  start=$(date +%s.%N)
  "$BIN" sim --urdf "$OUT/monodrive.urdf" --d "$D" --alpha-rate "$RATE" --duration "$DURATION" \
    --samples "$OUT/rapier.json" --json > "$OUT/rapier-summary.json"
  end=$(date +%s.%N)
  SECONDS_RAPIER+=("$(echo "$end - $start" | bc)")
done
"$VENV/bin/python" benches/mujoco/side_by_side.py --urdf "$OUT/monodrive.urdf" --rest "$OUT/rest.json" \
  --rapier-samples "$OUT/rapier.json" --rapier-seconds "${SECONDS_RAPIER[@]}" \
  --repeat "$REPEAT" --json "$OUT/side-by-side.json"
echo "numbers: $OUT/side-by-side.json"
