#!/usr/bin/env bash
# Benchmark (not a ctest): the distributed topology on one machine (col-launch with
# 1, 2 and 4 actors, no evaluator) against col-train with the same config, run
# alternately in one session. Per run it prints one line:
#   run=R kind=launch|train actors=N updates_per_s=U env_steps_per_s=E updates_per_step=X
#   weights_p50_ms=P50 weights_p90_ms=P90 write_retries=W credit_wait_s=S
# (rates over the RL rows of the run's metrics.csv; latency and pacing are what each
# actor reports in ActorStats at the end, printed by col-launch: the median over
# actors of their p50 and p90, the sum of their write retries and seconds paused),
# then the medians per configuration and the ratio of each col-launch median to
# col-train's.
# Usage: topology_bench.sh --bin-dir DIR --demos FILE [--out DIR] [--seconds S] [--runs R]
#                          [--actors "1 2 4"] [--domain D] [-- extra col-launch flags]
set -euo pipefail

bin_dir= demos= out=/tmp/col-topology-bench seconds=75 runs=3 actor_counts="1 2 4" domain=
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --demos) demos=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --actors) actor_counts=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "topology_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir && -n $demos ]] || { echo "topology_bench: --bin-dir and --demos are required" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
config=$src/deploy/configs/col-lunar-dense.toml
common=(--config "$config" --demos "$demos" --pretrain-steps 500 --env-steps 1000000
        --eval-every 1000000)
mkdir -p "$out"
results=$out/results.txt
: > "$results"

# Prints the result line of one run folder.
summarize() {  # kind actors run_dir log
  python3 - "$@" <<'PY'
import csv, re, statistics, sys
kind, actors, run_dir, log = sys.argv[1:5]
rows = [r for r in csv.DictReader(open(run_dir + "/metrics.csv")) if r["phase"] == "train"]
u = e = x = float("nan")
if len(rows) >= 2:
    a, b = rows[0], rows[-1]
    dt = float(b["wall_s"]) - float(a["wall_s"])
    du = int(b["updates"]) - int(a["updates"])
    de = int(b["env_steps"]) - int(a["env_steps"])
    u, e, x = du / dt, de / dt, du / de if de else float("nan")
text = open(log, errors="replace").read()
lat = re.findall(r"latency p50 ([0-9.]+) ms, p90 ([0-9.]+) ms", text)
pace = re.findall(r"credit pauses \(([0-9.]+) s paused\), ([0-9]+) write retries", text)
p50 = statistics.median(float(a) for a, _ in lat) if lat else float("nan")
p90 = statistics.median(float(b) for _, b in lat) if lat else float("nan")
print(f"kind={kind} actors={actors} updates_per_s={u:.1f} env_steps_per_s={e:.1f} "
      f"updates_per_step={x:.3f} weights_p50_ms={p50:.2f} weights_p90_ms={p90:.2f} "
      f"write_retries={sum(int(r) for _, r in pace)} "
      f"credit_wait_s={sum(float(s) for s, _ in pace):.1f}")
PY
}

for ((r = 1; r <= runs; ++r)); do
  for n in $actor_counts; do
    dir=$out/launch-$n-r$r
    rm -rf "$dir"
    dom=()
    [[ -n $domain ]] && dom=(--dds-domain "$domain")
    "$bin_dir/col-launch" "${common[@]}" --out "$dir" --actors "$n" --evaluators 0 \
        --max-seconds "$seconds" --no-plot --progress-seconds 5 "${dom[@]}" "${extra[@]}" \
        > "$dir.log" 2>&1 || echo "topology_bench: col-launch exited with $?" >&2
    echo "run=$r $(summarize launch "$n" "$dir" "$dir.log")" | tee -a "$results"
  done
  dir=$out/train-r$r
  rm -rf "$dir"
  timeout -s INT "$seconds" "$bin_dir/col-train" "${common[@]}" --out "$dir" --progress-seconds 5 \
      > "$dir.log" 2>&1 || true
  echo "run=$r $(summarize train 0 "$dir" "$dir.log")" | tee -a "$results"
done

python3 - "$results" <<'PY'
import collections, statistics, sys
groups = collections.defaultdict(list)
for line in open(sys.argv[1]):
    f = dict(kv.split("=", 1) for kv in line.split())
    groups[(f["kind"], int(f["actors"]))].append(f)
med = {}
for key in sorted(groups):
    runs = groups[key]
    m = {k: statistics.median(float(r[k]) for r in runs)
         for k in ("updates_per_s", "env_steps_per_s", "updates_per_step", "weights_p50_ms",
                   "weights_p90_ms", "write_retries", "credit_wait_s")}
    med[key] = m
    print(f"median kind={key[0]} actors={key[1]} runs={len(runs)} " +
          " ".join(f"{k}={v:.3f}" if k == "updates_per_step" else f"{k}={v:.1f}"
                   for k, v in m.items()))
train = med.get(("train", 0))
if train:
    for key, m in sorted(med.items()):
        if key[0] == "launch":
            print(f"ratio actors={key[1]} launch/train updates_per_s="
                  f"{m['updates_per_s'] / train['updates_per_s']:.2f}")
PY
