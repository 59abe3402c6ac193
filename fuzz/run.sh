#!/usr/bin/env bash
# Fuzzes each target for SECONDS (default 600), seeded from the fixtures:
#   fuzz/run.sh [SECONDS] [TARGET...]      (targets: urdf scenario inspect merge)
# Needs a nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`).
# Crashes land in fuzz/artifacts/<target>/; the corpus grows in fuzz/corpus/.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-600}
shift || true
TARGETS=${*:-urdf scenario inspect merge}
SEEDS=target/fuzz-seeds
mkdir -p "$SEEDS/urdf" "$SEEDS/scenario" "$SEEDS/inspect" "$SEEDS/merge"
cp robot/*.urdf tests/data/bad/*.urdf "$SEEDS/urdf/"
find tests/data/others -name '*.urdf' -exec cp {} "$SEEDS/urdf/" \;
cp scenarios/*.toml "$SEEDS/scenario/"
for d in good bad; do
  for f in tests/data/scenarios/$d/*.toml; do cp "$f" "$SEEDS/scenario/$d-$(basename "$f")"; done
done
if [ -z "$(ls "$SEEDS/inspect")" ]; then
  cargo run --release --quiet -- validate --scenarios fig-3.4 --quiet --out "$SEEDS/run"
  cp "$SEEDS"/run/logs/*.mcap "$SEEDS/inspect/"
fi
if [ -z "$(ls "$SEEDS/merge")" ]; then
  cargo run --release --quiet -- validate --scenarios tests/data/scenarios/good/small.toml --shard 0/1 --quiet --out "$SEEDS/shard"
  cp "$SEEDS/shard/shard.cbor" "$SEEDS/merge/"
  # The body alone: the target also tries each input sealed (magic and checksum put right).
  python3 -c 'import sys; b = open(sys.argv[1], "rb").read(); open(sys.argv[2], "wb").write(b[8:-4])' \
    "$SEEDS/shard/shard.cbor" "$SEEDS/merge/body.cbor"
fi
for t in $TARGETS; do
  mkdir -p "fuzz/corpus/$t"
  (cd fuzz && cargo +nightly fuzz run "$t" "corpus/$t" "../$SEEDS/$t" -- \
      -max_total_time="$SECONDS_EACH" -rss_limit_mb=4096 -timeout=10 -print_final_stats=1)
done
