#!/usr/bin/env bash
# Benchmark (not a ctest): where the CPU of a distributed run goes. Runs col-launch (2 actors, no
# evaluator, the topology_bench.sh config) for --seconds, and over a window in its RL phase reads
# each child's CPU time (/proc/PID/stat) and its main thread's schedstat (on CPU, waiting to run,
# blocked), and records col-learner with `perf record -g` (software clock: no hardware counters
# needed). Prints one line per process kind:
#   KIND cpu_frac=C ms_cpu_per_update=M main_thread: on_cpu=O runq=Q blocked=B
# after a first line with the run's RL updates/s and env steps/s. A learner main thread with
# blocked ~ 0 is CPU-bound: the run's speed is its CPU per update, whatever the transport does.
# The per-update CPU is a better A/B figure on a loaded machine than updates/s (run-queue waits
# drop out). `perf report -i OUT/learner.perf --no-children -g none --sort dso,sym` shows the
# learner's profile.
# Usage: topology_cpu.sh --bin-dir DIR --demos FILE [--out DIR] [--seconds S] [--window S]
#                        [--src CHECKOUT]   (the checkout whose deploy/configs to use)
set -euo pipefail

bin_dir= demos= out=/tmp/col-topology-cpu seconds=55 window=25
src=$(cd "$(dirname "$0")/../.." && pwd)
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --demos) demos=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --window) window=$2; shift 2 ;;
    --src) src=$2; shift 2 ;;
    *) echo "topology_cpu: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir && -n $demos ]] || { echo "topology_cpu: --bin-dir and --demos are required" >&2; exit 2; }
command -v perf > /dev/null || { echo "topology_cpu: needs perf (Debian: linux-perf)" >&2; exit 2; }
(( seconds >= window + 25 )) || { echo "topology_cpu: --seconds must be >= --window + 25" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
"$bin_dir/col-launch" --config "$src/deploy/configs/col-lunar-dense.toml" --demos "$demos" \
    --pretrain-steps 500 --env-steps 1000000 --eval-every 1000000 --out "$out/run" --actors 2 \
    --evaluators 0 --max-seconds "$seconds" --no-plot --progress-seconds 5 > "$out/launch.log" 2>&1 &
launch=$!
trap 'kill -INT $launch 2> /dev/null || true' EXIT
sleep 20  # start-up and 500 pre-training updates
snap() {  # comm, utime+stime (ticks), main thread's schedstat (ns on CPU, ns waiting, slices)
  for p in $(pgrep -P "$launch"); do
    echo "$(cat /proc/"$p"/comm) $(awk '{print $14 + $15}' /proc/"$p"/stat) $(cat /proc/"$p"/task/"$p"/schedstat)"
  done
}
snap > "$out/cpu0.txt"
t0=$(date +%s.%N)
learner=$(pgrep -P "$launch" col-learner)
perf record -g -e cpu-clock -F 499 -p "$learner" -o "$out/learner.perf" -- sleep "$window" \
    > /dev/null 2>&1
snap > "$out/cpu1.txt"
t1=$(date +%s.%N)
wait "$launch" || true
trap - EXIT
python3 - "$out" "$t0" "$t1" <<'PY' | tee "$out/summary.txt"
import csv, os, sys
out, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
hz = os.sysconf("SC_CLK_TCK")
def read(path):
    d = {}
    for line in open(path):
        comm, ticks, on, wait, _ = line.split()
        d.setdefault(comm, []).append((int(ticks), int(on), int(wait)))
    return d
a, b = read(out + "/cpu0.txt"), read(out + "/cpu1.txt")
rows = [r for r in csv.DictReader(open(out + "/run/metrics.csv")) if r["phase"] == "train"]
r0, r1 = rows[0], rows[-1]
dt = float(r1["wall_s"]) - float(r0["wall_s"])
ups = (int(r1["updates"]) - int(r0["updates"])) / dt
print(f"updates_per_s={ups:.1f} env_steps_per_s={(int(r1['env_steps']) - int(r0['env_steps'])) / dt:.1f}")
w = t1 - t0
for comm in sorted(a):
    if comm not in b or len(a[comm]) != len(b[comm]):
        continue
    n = len(a[comm])
    delta = [sum(x[k] for x in b[comm]) - sum(x[k] for x in a[comm]) for k in range(3)]
    cpu = delta[0] / hz / w
    on, wait = delta[1] / 1e9 / w / n, delta[2] / 1e9 / w / n
    print(f"{comm} cpu_frac={cpu:.3f} ms_cpu_per_update={1000 * cpu / ups:.3f} "
          f"main_thread: on_cpu={on:.3f} runq={wait:.3f} blocked={max(0.0, 1 - on - wait):.3f}")
PY
