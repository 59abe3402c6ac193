# Sourced by run.sh and convergence.sh: installs the PyPI `mujoco` into a
# virtual environment under target/ on first use, builds monodrive, and writes
# the generated URDF and its two-feet rest pose to $OUT. Sets VENV, OUT, BIN.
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
