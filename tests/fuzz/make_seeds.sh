#!/usr/bin/env bash
# Makes the fuzz targets' seed corpora from real files: a demonstration file (col-env record),
# the checkpoints of a short col-train run (hidden widths 16, 16, as learner_checkpoint_fuzz
# expects), the configs of deploy/configs; fuzz_seed_maker turns them into each target's input
# format. Nothing is committed: the seeds live in the build tree.
# Usage: tests/fuzz/make_seeds.sh BIN_DIR SOURCE_DIR SEED_DIR
set -euo pipefail
bin=$1 src=$2 seeds=$3
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rm -rf "$seeds"
mkdir -p "$seeds/toml_config"

"$bin/col-env" record --env lunar-lander-continuous --episodes 2 --seed 7 --out "$tmp/demos.pb"
"$bin/col-train" --env lunar-lander-continuous --demos "$tmp/demos.pb" --out "$tmp/run" \
  --pretrain-steps 20 --env-steps 300 --batch-size 32 --actor-hidden 16 16 --critic-hidden 16 16 \
  --min-replay-size 64 --agent-capacity 1000 --eval-every 300 --eval-episodes 1 \
  --checkpoint-every 0 --log-every 100 --log-level warn
"$bin/fuzz_seed_maker" "$tmp/demos.pb" "$tmp/run/checkpoints" "$seeds"
cp "$src"/deploy/configs/*.toml "$seeds/toml_config/"
cp "$tmp/run/config.toml" "$seeds/toml_config/resolved.toml" 2>/dev/null || true
# Inputs that found a bug, kept in the source tree: every fuzz ctest replays them first.
for d in "$src"/tests/fuzz/regressions/*/; do
  mkdir -p "$seeds/$(basename "$d")"
  cp "$d"* "$seeds/$(basename "$d")/"
done
for d in "$seeds"/*; do echo "make_seeds: $(basename "$d"): $(ls "$d" | wc -l) files"; done
