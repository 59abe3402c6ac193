#!/usr/bin/env bash
# Installs the PyPI `mujoco` into a virtual environment under target/ on first
# use (the second engine of `validate --engines rapier,mujoco` finds it there),
# builds monodrive, and writes the generated URDF and its two-feet rest pose to
# $OUT. Run it once, or source it (run.sh and convergence.sh do): sets VENV,
# OUT, BIN.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
VENV=target/mujoco-venv
OUT=target/mujoco
MUJOCO_VERSION=4.0.1
if ! "$VENV/bin/python" -c "import mujoco" 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet "mujoco==$MUJOCO_VERSION"
fi
cargo build --release --quiet
mkdir -p "$OUT"
BIN=target/release/monodrive
"$BIN" urdf > "$OUT/monodrive.urdf"
"$BIN" kinetostatic --d 0 --variant two-feet --json > "$OUT/rest.json"
