#!/usr/bin/env bash
# The main job on this one machine: installs what is missing, builds Release,
# records 20 heuristic LunarLander demonstrations if none exist, and trains CoL
# over DDS with col-launch (col-replay + col-learner + 2 actors + 1 evaluator)
# for a bounded time, then says where the metrics, checkpoints and figure are.
#
# Usage: deploy/quickstart.sh [extra col-launch flags]
#   COL_QUICKSTART_SECONDS  how long to train (default 600)
#   COL_RUNS                where run folders go (default ./runs)
set -euo pipefail
cd "$(dirname "$0")/.."

deploy/install-deps.sh
echo "quickstart: building Release"
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
bin=build/release/bin

runs=${COL_RUNS:-runs}
demos=demos/lunar-lander-continuous-heuristic-20.pb
mkdir -p "$runs" "$(dirname "$demos")"
if [[ ! -f "$demos" ]]; then
  echo "quickstart: recording 20 heuristic demonstrations into $demos"
  "$bin/col-env" record --env lunar-lander-continuous --expert heuristic --episodes 20 \
    --seed 0 --out "$demos"
fi
"$bin/col-env" inspect "$demos" | tail -1

out="$runs/quickstart-$(date +%Y%m%d-%H%M%S)"
seconds=${COL_QUICKSTART_SECONDS:-600}
echo "quickstart: training CoL on LunarLanderContinuous over DDS for ${seconds} s into $out"
echo "quickstart: (Ctrl-C stops it in order: final checkpoints, no processes left behind)"
"$bin/col-launch" --config deploy/configs/col-lunar-dense.toml --demos "$demos" \
  --actors 2 --evaluators 1 --out "$out" --max-seconds "$seconds" "$@"
echo "quickstart: resume this run with: $bin/col-launch --config $out/config.toml --out $out --resume --actors 2"
