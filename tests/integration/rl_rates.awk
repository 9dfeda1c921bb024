# The medians of updates_per_s and env_steps_per_s over the RL (train-phase) rows of a
# metrics.csv, skipping the first (warm-up): "rl_rows=N updates_per_s=U env_steps_per_s=E".
# Used by docker_test.sh and compose_host_bench.sh (awk -F, -f rl_rates.awk metrics.csv).
function median(a, n,    i, j, t) {
  for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
  return n == 0 ? 0 : (n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2)
}
NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
$col["phase"] == "train" && ++seen > 1 { n++; u[n] = $col["updates_per_s"] + 0; e[n] = $col["env_steps_per_s"] + 0 }
END { printf "rl_rows=%d updates_per_s=%.0f env_steps_per_s=%.0f\n", n, median(u, n), median(e, n) }
