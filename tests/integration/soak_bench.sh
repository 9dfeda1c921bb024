#!/usr/bin/env bash
# Benchmark (not a ctest), issue 14's soak: col-launch with 4 actors and an evaluator for
# SECONDS (default 3600) on LunarLander, sampling every 10 s the resident memory (VmRSS) of
# col-launch and each of its children and the learner's rates (the newest metrics.csv row). At the end it prints, per process and for
# the rates, the least-squares slope after the warm-up (default the first 10 %):
#   process=col-replay rss_start_mb=A rss_end_mb=B slope_mb_per_h=S
#   rate=updates_per_s mean=M slope_per_h=S   (and env_steps_per_s)
# The target is no growth: |slope| small against the level. The samples stay in OUT/soak.csv.
# Usage: soak_bench.sh --bin-dir DIR --demos FILE [--out DIR] [--seconds S] [--warmup-fraction F]
#                      [-- extra col-launch flags]
set -euo pipefail
bin_dir= demos= out=/tmp/col-soak seconds=3600 warmup=0.1
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --demos) demos=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --warmup-fraction) warmup=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "soak_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir && -n $demos ]] || { echo "soak_bench: --bin-dir and --demos are required" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out"
mkdir -p "$out"
run=$out/run
samples=$out/soak.csv
echo "t_s,process,rss_kb,updates_per_s,env_steps_per_s" > "$samples"
# A budget the run never reaches: it ends by --max-seconds.
"$bin_dir/col-launch" --config "$src/deploy/configs/col-lunar-dense.toml" --demos "$demos" \
  --out "$run" --actors 4 --evaluators 1 --pretrain-steps 1000 --env-steps 1000000000 \
  --max-seconds "$seconds" \
  --no-plot --progress-seconds 30 "${extra[@]}" > "$out/launch.log" 2>&1 &
launch=$!
trap 'kill -TERM "$launch" 2>/dev/null; wait "$launch" 2>/dev/null' EXIT
start=$SECONDS
while kill -0 "$launch" 2>/dev/null; do
  sleep 10
  t=$((SECONDS - start))
  # The newest row's rates (columns updates_per_s, env_steps_per_s), none before the first row.
  rates=$(awk -F, 'NR == 1 {for (i = 1; i <= NF; i++) c[$i] = i; next}
                   {r = $c["updates_per_s"] "," $c["env_steps_per_s"]} END {print r}' \
          "$run/metrics.csv" 2>/dev/null || true)
  for pid in "$launch" $(pgrep -P "$launch" || true); do
    # A process may end between pgrep and here: then it is skipped.
    name=$({ tr '\0' ' ' < "/proc/$pid/cmdline"; } 2>/dev/null | awk '{n = $1; sub(".*/", "", n);
      for (i = 2; i <= NF; i++) if ($i == "--actor-id") n = n "-" $(i + 1); print n}' || true)
    rss=$({ awk '/^VmRSS/ {print $2}' "/proc/$pid/status"; } 2>/dev/null || true)
    [[ -n $name && -n $rss ]] && echo "$t,$name,$rss,${rates:-,}" >> "$samples"
  done
done
trap - EXIT
wait "$launch" || echo "soak_bench: col-launch exited with $?" >&2
python3 - "$samples" "$warmup" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
warm = float(sys.argv[2]) * max((float(r["t_s"]) for r in rows), default=0)
def slope(points):  # least squares, per hour
    n = len(points)
    if n < 2: return float("nan")
    mx = sum(x for x, _ in points) / n; my = sum(y for _, y in points) / n
    sxx = sum((x - mx) ** 2 for x, _ in points)
    return float("nan") if sxx == 0 else 3600 * sum((x - mx) * (y - my) for x, y in points) / sxx
by = {}
for r in rows:
    if float(r["t_s"]) >= warm:
        by.setdefault(r["process"], []).append((float(r["t_s"]), float(r["rss_kb"]) / 1024))
for p, pts in sorted(by.items()):
    print(f"process={p} rss_start_mb={pts[0][1]:.1f} rss_end_mb={pts[-1][1]:.1f} "
          f"slope_mb_per_h={slope(pts):.2f}")
for col in ("updates_per_s", "env_steps_per_s"):
    def num(v):
        try: return float(v)
        except (TypeError, ValueError): return None
    pts = sorted({(float(r["t_s"]), num(r[col])) for r in rows
                  if float(r["t_s"]) >= warm and num(r[col]) is not None})
    if pts:
        print(f"rate={col} mean={sum(y for _, y in pts) / len(pts):.1f} slope_per_h={slope(pts):.1f}")
PY
