#!/usr/bin/python3
"""Draws the paper's kind of figure from col run folders and prints a Table-1 summary.

Each run folder holds a metrics.csv written by col-train / col-learner (one row per log
interval; eval_return_mean is empty on rows without an evaluation). Runs are grouped into
methods by --group NAME=DIR[,DIR...] or, by default, by folder name with a trailing
"-seedN" / "_sN" removed.

    deploy/plot.py runs/col-s0 runs/col-s1 runs/ddpg-s0 --bc runs/bc-s0 --out fig.png

Figure: mean evaluation return against env steps across seeds, shaded standard error; the
BC level (mean +- stderr of the BC runs' final evaluations) as a horizontal band.
Summary: average evaluation return after pre-training (mean over every evaluation in the RL
phase, then mean +- stderr over seeds), as in the paper's Table 1.
"""
import argparse
import csv
import math
import os
import re
import sys
from collections import OrderedDict


def read_metrics(run_dir, column="eval_return_mean"):
    """(env steps, value, phase) of the rows where `column` has a value."""
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.exists(path):
        sys.exit(f"plot.py: {path} does not exist (is {run_dir} a col run folder?)")
    rows = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if (row.get(column) or "") in ("", "nan"):
                continue
            rows.append((int(float(row["env_steps"])), float(row[column]), row.get("phase", "")))
    return rows


def method_name(run_dir):
    base = os.path.basename(os.path.normpath(run_dir))
    return re.sub(r"([-_](seed|s)\d+)$", "", base)


def mean_stderr(values):
    n = len(values)
    if n == 0:
        return float("nan"), float("nan")
    m = sum(values) / n
    if n == 1:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (n - 1)
    return m, math.sqrt(var / n)


def snapped(rows, grid):
    """rows with env steps rounded to the nearest multiple of grid (several evaluations
    landing on one point are averaged)."""
    by_step = OrderedDict()
    for s, r, phase in rows:
        by_step.setdefault(int(round(s / grid)) * grid, []).append((r, phase))
    return [(s, sum(r for r, _ in v) / len(v), v[-1][1]) for s, v in by_step.items()]


def eval_spacing(rows):
    """Median gap between consecutive evaluations (env steps), 0 if it cannot be told."""
    steps = sorted({s for s, _, _ in rows})
    gaps = sorted(b - a for a, b in zip(steps, steps[1:]) if b > a)
    return gaps[len(gaps) // 2] if gaps else 0


def aligned_curve(runs):
    """Mean and stderr across runs at the env steps every run has evaluated at.

    Runs whose evaluations fall on different env steps (col-launch evaluates every N
    learner updates, so the env step of an evaluation differs a little from run to run)
    are snapped to a grid of their median evaluation spacing first."""
    def common_steps(rs):
        common = None
        for rows in rs:
            steps = {s for s, _, _ in rows}
            common = steps if common is None else common & steps
        return sorted(common or [])

    xs = common_steps(runs)
    shortest = min((len(rows) for rows in runs), default=0)
    if len(runs) > 1 and len(xs) < shortest // 2:
        grid = max((eval_spacing(rows) for rows in runs), default=0)
        if grid > 0:
            runs = [snapped(rows, grid) for rows in runs]
            xs = common_steps(runs)
    means, errs = [], []
    for x in xs:
        vals = [r for rows in runs for s, r, _ in rows if s == x]
        m, e = mean_stderr(vals)
        means.append(m)
        errs.append(e)
    return xs, means, errs


def after_pretraining(rows):
    rl = [r for _, r, phase in rows if phase == "train"]
    return sum(rl) / len(rl) if rl else float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="*", help="run folders")
    p.add_argument("--group", action="append", default=[], help="NAME=DIR[,DIR...]")
    p.add_argument("--bc", action="append", default=[], help="BC run folder(s) for the band")
    p.add_argument("--out", default="figure.png", help="output image")
    p.add_argument("--title", default="")
    p.add_argument("--value", action="store_true",
                   help="draw the critic's estimate Q(s0, pi(s0)) (dashed, eval_initial_value) "
                        "against the evaluations' discounted return (solid, "
                        "eval_discounted_return) instead of the return: overestimation")
    a = p.parse_args()

    groups = OrderedDict()
    for g in a.group:
        name, _, dirs = g.partition("=")
        groups[name] = [d for d in dirs.split(",") if d]
    for d in a.runs:
        groups.setdefault(method_name(d), []).append(d)
    if not groups and not a.bc:
        p.error("give at least one run folder")

    data = OrderedDict((name, [read_metrics(d) for d in dirs]) for name, dirs in groups.items())
    bc_final = [rows[-1][1] for rows in (read_metrics(d) for d in a.bc) if rows]

    print(f"{'method':<24} {'seeds':>5} {'avg eval return after pre-training':>38}")
    for name, runs in data.items():
        m, e = mean_stderr([after_pretraining(r) for r in runs if r])
        print(f"{name:<24} {len(runs):>5} {m:>30.2f} +- {e:.2f}")
    if bc_final:
        m, e = mean_stderr(bc_final)
        print(f"{'BC':<24} {len(bc_final):>5} {m:>30.2f} +- {e:.2f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    if a.value:
        for name, dirs in groups.items():
            for column, style, what in (("eval_discounted_return", "-", "discounted return"),
                                        ("eval_initial_value", "--", "Q(s0, pi(s0))")):
                xs, ms, _ = aligned_curve([r for r in (read_metrics(d, column) for d in dirs) if r])
                if xs:
                    ax.plot(xs, ms, style, label=f"{name}: {what}")
        data = OrderedDict()  # the return curves are not drawn
        bc_final = []
    for name, runs in data.items():
        xs, ms, es = aligned_curve([r for r in runs if r])
        if not xs:
            continue
        line, = ax.plot(xs, ms, label=f"{name} ({len(runs)} seeds)")
        ax.fill_between(xs, [m - e for m, e in zip(ms, es)], [m + e for m, e in zip(ms, es)],
                        color=line.get_color(), alpha=0.25)
    if bc_final:
        m, e = mean_stderr(bc_final)
        ax.axhspan(m - e, m + e, color="gray", alpha=0.3, label=f"BC ({len(bc_final)} seeds)")
        ax.axhline(m, color="gray", lw=1)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("discounted return from s0" if a.value else "evaluation return")
    if a.title:
        ax.set_title(a.title)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower right")
    else:
        ax.text(0.5, 0.5, "no evaluations yet", transform=ax.transAxes, ha="center")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"plot.py: wrote {a.out}")


if __name__ == "__main__":
    main()
