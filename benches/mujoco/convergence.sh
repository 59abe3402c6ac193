#!/usr/bin/env bash
# The convergence study: Rapier and MuJoCo on the same URDF and
# drive (d = 0.3 m, alpha_d = 0.5 t, 30 s), each at a ladder of settings; writes
# target/mujoco/convergence.{json,md}, the table docs/convergence.md quotes.
# Installs the PyPI `mujoco` into a virtual environment under target/ (as run.sh).
#
#   benches/mujoco/convergence.sh [--d D] [--alpha-rate W] [--duration S]
set -euo pipefail
cd "$(dirname "$0")/../.."
D=0.3 RATE=0.5 DURATION=30
while [ $# -gt 0 ]; do
  case "$1" in
    --d) D=$2; shift 2 ;;
    --alpha-rate) RATE=$2; shift 2 ;;
    --duration) DURATION=$2; shift 2 ;;
    *) echo "unknown argument $1 (expected --d, --alpha-rate, --duration)" >&2; exit 2 ;;
  esac
done
# shellcheck source=benches/mujoco/setup.sh
source benches/mujoco/setup.sh
RUNS=()
for setting in "1e-3 2" "5e-4 2" "2.5e-4 2" "2.5e-4 4" "1.25e-4 4"; do
  read -r dt substeps <<< "$setting"
  label="dt $(awk "BEGIN { print $dt * 1000 }") ms, $substeps substeps"
  file="$OUT/rapier-$dt-$substeps.json"
  "$BIN" sim --urdf "$OUT/monodrive.urdf" --d "$D" --alpha-rate "$RATE" --duration "$DURATION" \
    --dt "$dt" --substeps "$substeps" --samples "$file" --json > /dev/null
  RUNS+=("$label=$file")
done
# One MuJoCo table: table NAME URDF RAPIER_LABEL=FILE... [-- convergence.py options]
# writes $OUT/NAME.json and $OUT/NAME.md.
table() {
  local name=$1 urdf=$2; shift 2
  local rapier=() options=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do rapier+=("$1"); shift; done
  [ $# -gt 0 ] && { shift; options=("$@"); }
  "$VENV/bin/python" benches/mujoco/convergence.py --urdf "$urdf" --rest "$OUT/rest.json" \
    --rapier "${rapier[@]}" "${options[@]}" --json "$OUT/$name.json" --markdown "$OUT/$name.md"
}
table convergence "$OUT/monodrive.urdf" "${RUNS[@]}"
finest="dt 0.25 ms, 2 substeps=$OUT/rapier-2.5e-4-2.json"
# MuJoCo's no-slip friction solver on the finest rolling run's settings.
table roll-noslip "$OUT/monodrive.urdf" "$finest" -- --one --noslip 10
# From MuJoCo's soft friction to the hard friction the second engine uses.
table roll-friction "$OUT/monodrive.urdf" "$finest" -- --one --friction
echo "table: $OUT/convergence.md"

# The stance at rest (the motor holding alpha = 0, the carriage at d), with
# friction and without: which engine's feet the friction props.
for mu in 1 0; do
  "$BIN" urdf --set "friction=$mu" > "$OUT/monodrive-mu$mu.urdf"
  file="$OUT/rapier-rest-mu$mu.json"
  "$BIN" sim --urdf "$OUT/monodrive-mu$mu.urdf" --d "$D" --alpha-rate 0 --duration 3 \
    --dt 2.5e-4 --substeps 2 --samples "$file" --json > /dev/null
  table "rest-mu$mu" "$OUT/monodrive-mu$mu.urdf" "dt 0.25 ms, 2 substeps, friction $mu=$file" -- --one
done
stuck="dt 0.25 ms, 2 substeps, friction 1=$OUT/rapier-rest-mu1.json"
table rest-mu1-noslip "$OUT/monodrive-mu1.urdf" "$stuck" -- --one --noslip 10
table rest-mu1-friction "$OUT/monodrive-mu1.urdf" "$stuck" -- --one --friction
# The slow walk (alpha_d = 0.3 t), where the maps' engines part most: steering against timing.
for d in 0.075 0.15 0.3; do
  "$BIN" sim --urdf "$OUT/monodrive.urdf" --d "$d" --alpha-rate 0.3 --duration 8 \
    --dt 2.5e-4 --substeps 2 --samples "$OUT/rapier-walk-$d.json" --json > /dev/null
  "$VENV/bin/python" benches/mujoco/walk.py --urdf "$OUT/monodrive.urdf" --rest "$OUT/rest.json" \
    --rapier "$OUT/rapier-walk-$d.json" --markdown "$OUT/walk-$d.md" > /dev/null
done
cat "$OUT"/roll-noslip.md "$OUT"/roll-friction.md "$OUT"/rest-mu*.md "$OUT"/walk-*.md
