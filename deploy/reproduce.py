#!/usr/bin/python3
"""Reproduces the paper's results with col-train: demonstrations, the grid of methods x
seeds, then the tables and figures.

    deploy/reproduce.sh table1|ablations|buffers|sparse|quadrotor|all [--seeds 0-2]
        [--env-steps N] [--jobs J] [--out DIR] [--sluggish P] [--set [VARIANT,...:]KEY=VALUE]
        [--report-only] [--bin DIR]

What each experiment runs (one col-train run per method, env and seed, from the shipped
deploy/configs/<variant>-<env>.toml):
  table1     dense LunarLander: CoL, CoL-PT, CoL+PER, DAPG, DDPG, BC, BC+DDPG, CoL-BC
             (Table 1, and the Figure 2 kind for dense: CoL, DDPG, DAPG, the BC band)
  sparse     sparse LunarLander: CoL, DDPG, DAPG, BC (Figure 2 kind)
  quadrotor  the quadrotor landing task: CoL, DDPG, DAPG, BC (Figure 2 kind)
  ablations  dense and sparse: CoL, CoL-PT, CoL-BC, BC+DDPG (Figure 3 kind)
  buffers    dense and sparse: CoL, CoL+PER (Figure 4 kind)
  all        every one of them (a run two experiments share is made once)

The grid is resumable: a finished run is skipped, an interrupted one continues from its
checkpoint (col-train --resume), and a run folder made by a different command is refused
rather than mixed. At most J runs at once. OUT/results.md gets the tables (every number
with its seeds), OUT/figures/ the figures (deploy/plot.py), OUT/reproduce.log what ran.
"""
import argparse
import ctypes
import fcntl
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from collections import OrderedDict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "deploy"))
import plot  # noqa: E402  (deploy/plot.py: metrics reading, Table-1 average, figures)

# name -> (registry env, config suffix, default env steps, demonstrations)
ENVS = OrderedDict([
    ("dense", ("lunar-lander-continuous", "lunar-dense", 300_000)),
    ("sparse", ("lunar-lander-continuous-sparse", "lunar-sparse", 300_000)),
    ("quadrotor", ("quadrotor-landing", "quadrotor", 200_000)),
])
# the paper's names -> col-train variants
METHODS = OrderedDict([
    ("CoL", "col"), ("CoL-PT", "col-pt"), ("CoL+PER", "col-per"), ("DAPG", "dapg"),
    ("DDPG", "ddpg"), ("BC", "bc"), ("BC+DDPG", "bc-ddpg"), ("CoL-BC", "col-bc"),
])
# The paper's Table 1 (dense LunarLanderContinuous-v2, average reward after pre-training,
# 3 seeds; BC over 100 evaluation episodes): ../shared/notes/col-facts.md.
PAPER_TABLE1 = OrderedDict([
    ("CoL", (261.80, 22.53)), ("CoL-PT", (253.24, 46.50)), ("CoL+PER", (245.24, 37.66)),
    ("DAPG", (127.99, 37.28)), ("DDPG", (152.98, 69.45)), ("BC", (-48.83, 27.68)),
    ("BC+DDPG", (-57.38, 50.11)), ("CoL-BC", (-105.65, 196.85)),
])
# experiment -> list of (figure name, env, methods in the figure, methods drawn as a band)
FIGURES = OrderedDict([
    ("table1", [("fig2-dense", "dense", ["CoL", "DDPG", "DAPG"], ["BC"])]),
    ("sparse", [("fig2-sparse", "sparse", ["CoL", "DDPG", "DAPG"], ["BC"])]),
    ("quadrotor", [("fig2-quadrotor", "quadrotor", ["CoL", "DDPG", "DAPG"], ["BC"])]),
    ("ablations", [("fig3-dense", "dense", ["CoL", "CoL-PT", "CoL-BC", "BC+DDPG"], []),
                   ("fig3-sparse", "sparse", ["CoL", "CoL-PT", "CoL-BC", "BC+DDPG"], [])]),
    ("buffers", [("fig4-dense", "dense", ["CoL", "CoL+PER"], []),
                 ("fig4-sparse", "sparse", ["CoL", "CoL+PER"], [])]),
])
GRIDS = OrderedDict([
    ("table1", [("dense", m) for m in METHODS]),
    ("sparse", [("sparse", m) for m in ("CoL", "DDPG", "DAPG", "BC")]),
    ("quadrotor", [("quadrotor", m) for m in ("CoL", "DDPG", "DAPG", "BC")]),
    ("ablations", [(e, m) for e in ("dense", "sparse") for m in ("CoL", "CoL-PT", "CoL-BC", "BC+DDPG")]),
    ("buffers", [(e, m) for e in ("dense", "sparse") for m in ("CoL", "CoL+PER")]),
])
NO_DEMOS = {"DDPG"}  # methods that learn without demonstrations
BC_EVAL_EPISODES = 100  # the paper evaluated BC over 100 episodes


def fail(message):
    sys.exit(f"reproduce: {message}")


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        lo, sep, hi = part.partition("-")
        try:
            a = int(lo)
            b = int(hi) if sep else a
        except ValueError:
            fail(f"--seeds {text!r}: expected a list like 0-2 or 0,3,5")
        if a < 0 or b < a:
            fail(f"--seeds {text!r}: {part!r} is not an increasing range of seeds >= 0")
        seeds.extend(range(a, b + 1))
    return sorted(set(seeds))


def parse_sets(items):
    """--set [VARIANT[,VARIANT...]:]KEY=VALUE -> list of (variants or None, key, value)."""
    out = []
    for item in items:
        lhs, eq, value = item.partition("=")
        variants, colon, key = lhs.rpartition(":")
        only = variants.split(",") if colon else None
        if not eq or not key or (only and any(v not in METHODS.values() for v in only)):
            fail(f"--set {item!r}: expected KEY=VALUE or VARIANT[,VARIANT...]:KEY=VALUE with "
                 "VARIANT one of " + ", ".join(METHODS.values()))
        out.append((only, key, value))
    return out


class Run:
    """One col-train run: a method on an env with a seed, in OUT/runs/<env>/<method>-s<seed>."""

    def __init__(self, a, env, method, seed, demos):
        self.env, self.method, self.seed = env, method, seed
        variant = METHODS[method]
        _, suffix, default_steps = ENVS[env]
        self.dir = os.path.join(a.out, "runs", env, f"{variant}-s{seed}")
        self.steps = a.env_steps if a.env_steps is not None else default_steps
        config = os.path.join(ROOT, "deploy", "configs", f"{variant}-{suffix}.toml")
        if not os.path.exists(config):
            fail(f"{config} is missing (every method has a config per env)")
        flags = OrderedDict([("--config", config), ("--seed", str(seed)), ("--out", self.dir),
                             ("--progress-seconds", "30")])
        if method not in NO_DEMOS:
            flags["--demos"] = demos[env]
        if variant == "bc":
            flags["--eval-episodes"] = str(BC_EVAL_EPISODES)  # evaluated once, as the paper did
        else:
            flags["--env-steps"] = str(self.steps)
        for only, key, value in a.sets:
            if only is None or variant in only:
                flags[f"--{key.replace('_', '-')}"] = value
        cmd = [os.path.join(a.bin, "col-train")] + [x for kv in flags.items() for x in kv]
        self.cmd = cmd
        self.proc = None
        self.started = 0.0

    @property
    def name(self):
        return f"{self.method} {self.env} seed {self.seed}"

    def marker(self, what):
        return os.path.join(self.dir, f"reproduce.{what}")

    def finished(self):
        return os.path.exists(self.marker("done"))

    def check_command(self):
        """A folder made by another command is not this run: refuse to mix them."""
        path = self.marker("cmd")
        if os.path.exists(path):
            with open(path) as f:
                before = f.read().strip()
            if before != shlex.join(self.cmd):
                fail(f"{self.dir} was made by another command:\n  {before}\nnot\n  "
                     f"{shlex.join(self.cmd)}\n(use another --out, or delete that folder)")

    def start(self):
        resume = os.path.exists(os.path.join(self.dir, "checkpoints", "learner.ckpt"))
        os.makedirs(self.dir, exist_ok=True)
        with open(self.marker("cmd"), "w") as f:
            f.write(shlex.join(self.cmd) + "\n")
        log = open(os.path.join(self.dir, "train.log"), "a")
        # Its own session, so a terminal's Ctrl-C reaches only this script (which passes it
        # on once: a second SIGINT makes col-train exit without its checkpoint); and a
        # SIGINT when this script dies, however it dies, so no run goes on unwatched.
        self.proc = subprocess.Popen(self.cmd + (["--resume"] if resume else []), stdout=log,
                                     stderr=subprocess.STDOUT, cwd=ROOT, start_new_session=True,
                                     preexec_fn=stop_with_parent)
        log.close()
        self.started = time.monotonic()
        return resume

    def progress(self):
        rows = read_rows(self.dir)
        return rows[-1][0] if rows else 0

    def add_seconds(self, seconds):
        total = seconds + self.seconds()
        with open(self.marker("seconds"), "w") as f:
            f.write(f"{total:.1f}\n")

    def seconds(self):
        try:
            with open(self.marker("seconds")) as f:
                return float(f.read())
        except (OSError, ValueError):
            return 0.0


def stop_with_parent():
    """In the child before exec: SIGINT when the parent dies (Linux prctl PR_SET_PDEATHSIG)."""
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGINT, 0, 0, 0)


def read_rows(run_dir):
    """(env step, eval return, phase) of every evaluation so far; [] before the first."""
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.exists(path):
        return []
    try:
        return plot.read_metrics(run_dir)
    except (ValueError, KeyError):
        return []  # a row being written


def record_demos(a, envs, log):
    """The demonstrations each env needs, recorded once into OUT/demos."""
    demos = {}
    os.makedirs(os.path.join(a.out, "demos"), exist_ok=True)
    for env in envs:
        gym_env = ENVS[env][0]
        if env == "quadrotor":
            # the quadrotor's scripted expert, as deploy/configs/col-quadrotor.toml expects
            path = os.path.join(a.out, "demos", f"{gym_env}-heuristic-5.pb")
            cmd = ["record", "--env", gym_env, "--expert", "heuristic", "--episodes", "5",
                   "--seed", "100"]
        else:
            path = os.path.join(a.out, "demos", f"{gym_env}-heuristic-sluggish{a.sluggish:g}-20.pb")
            cmd = ["record", "--env", gym_env, "--expert", "heuristic", "--sluggish",
                   f"{a.sluggish:g}", "--episodes", "20", "--seed", "100"]
        demos[env] = path
        if os.path.exists(path):
            continue
        full = [os.path.join(a.bin, "col-env")] + cmd + ["--out", path + ".part"]
        log(f"recording demonstrations: {shlex.join(full)}")
        done = subprocess.run(full, capture_output=True, text=True)
        if done.returncode != 0:
            fail(f"recording {path} failed:\n{done.stdout}{done.stderr}")
        os.replace(path + ".part", path)
        log("  " + (done.stdout.strip().splitlines() or [""])[-1])
    return demos


def run_grid(a, runs, log):
    """Runs what is not finished, at most a.jobs at once; returns the runs that failed."""
    todo = [r for r in runs if not r.finished()]
    skipped = len(runs) - len(todo)
    log(f"{len(runs)} runs: {skipped} finished before (skipped), {len(todo)} to run, "
        f"at most {a.jobs} at once")
    running, failed = [], []
    stop = {"asked": False}

    def ask_stop(signum, frame):
        if stop["asked"]:
            return  # once: a second SIGINT would make col-train exit without its checkpoint
        log("stopping: every running col-train writes its checkpoint; run the same command "
            "again to continue")
        stop["asked"] = True
        for r in running:
            r.proc.send_signal(signal.SIGINT)

    previous = signal.signal(signal.SIGINT, ask_stop)
    signal.signal(signal.SIGTERM, ask_stop)
    last_status = time.monotonic()
    finished = skipped
    started = skipped
    try:
        while (todo and not stop["asked"]) or running:
            while todo and len(running) < a.jobs and not stop["asked"]:
                r = todo.pop(0)
                resumed = r.start()
                running.append(r)
                started += 1
                log(f"[{started}/{len(runs)}] {'resumed' if resumed else 'started'} "
                    f"{r.name}: {r.dir}")
            time.sleep(0.5)
            for r in list(running):
                rc = r.proc.poll()
                if rc is None:
                    continue
                running.remove(r)
                r.add_seconds(time.monotonic() - r.started)
                rows = read_rows(r.dir)
                last = f", last evaluation {rows[-1][1]:.1f} at env step {rows[-1][0]}" if rows else ""
                if rc == 0:
                    open(r.marker("done"), "w").close()
                    finished += 1
                    log(f"finished {r.name} in {r.seconds() / 60:.1f} min{last}")
                elif stop["asked"]:
                    log(f"stopped {r.name} (exit {rc}){last}; it resumes from its checkpoint")
                else:
                    failed.append(r)
                    log(f"FAILED {r.name} (exit {rc}); its log: {os.path.join(r.dir, 'train.log')}")
            if running and time.monotonic() - last_status >= a.status_seconds:
                last_status = time.monotonic()
                log("running: " + "; ".join(f"{r.name} at env step {r.progress()}/{r.steps}"
                                           for r in running)
                    + f" | {finished} finished, {len(todo)} waiting")
    finally:
        signal.signal(signal.SIGINT, previous)
    if stop["asked"]:
        sys.exit(130)
    return failed


def summary(run_dirs, method):
    """Table-1 number of a method over its finished runs: the average evaluation return in the
    RL phase per run (BC: its one evaluation), then mean +- stderr over runs."""
    values, first, last = [], [], []
    for d in run_dirs:
        rows = read_rows(d)
        if not rows:
            continue
        values.append(rows[-1][1] if method == "BC" else plot.after_pretraining(rows))
        first.append(rows[0][1])
        last.append(rows[-1][1])
    return values, first, last


def fmt(m, e):
    return "-" if math.isnan(m) else f"{m:.1f} +- {e:.1f}"


def report(a, experiments, runs_by_key, seeds, log):
    """OUT/results.md with a table per experiment and the figures in OUT/figures/."""
    os.makedirs(os.path.join(a.out, "figures"), exist_ok=True)
    lines = ["# col: the paper's results, reproduced", "",
             f"Made by `deploy/reproduce.sh {' '.join(experiments)}` on {time.strftime('%Y-%m-%d %H:%M')}; "
             f"seeds {', '.join(map(str, seeds))}; LunarLander demonstrations from the heuristic "
             f"pilot made sluggish (repeats its previous action with probability {a.sluggish:g}, "
             "20 episodes, seed 100), quadrotor from its scripted expert (5 episodes). "
             "Table-1 number: the average evaluation return over the RL phase of each run "
             "(BC: its one evaluation, over 100 episodes), mean +- standard error over seeds.", ""]
    curves = {}
    for env in ENVS:
        rows = [(m, runs_by_key.get((env, m), [])) for m in METHODS]
        rows = [(m, rs) for m, rs in rows if rs]
        if not rows:
            continue
        head = "| method | seeds finished | Table-1 average | right after pre-training | last evaluation | minutes per run |"
        if env == "dense":
            head += " paper (Table 1) |"
        lines += [f"## {env} ({ENVS[env][0]})", "", head,
                  "|" + "---|" * (head.count("|") - 1)]
        for m, rs in rows:
            done = [r for r in rs if r.finished()]
            values, first, last = summary([r.dir for r in done], m)
            minutes = [r.seconds() / 60 for r in done]
            line = (f"| {m} | {len(done)} of {len(rs)} | {fmt(*plot.mean_stderr(values))} | "
                    f"{fmt(*plot.mean_stderr(first))} | {fmt(*plot.mean_stderr(last))} | "
                    + (f"{min(minutes):.1f}-{max(minutes):.1f}" if minutes else "-") + " |")
            if env == "dense":
                pm, pe = PAPER_TABLE1[m]
                line += f" {pm:.1f} +- {pe:.1f} |"
            lines.append(line)
            curves[(env, m)] = [read_rows(r.dir) for r in done]
        lines.append("")
    lines += claims(curves, runs_by_key)
    for exp in experiments:
        for fig, env, methods, bands in FIGURES[exp]:
            groups = [f"{m}={','.join(r.dir for r in runs_by_key.get((env, m), []) if r.finished())}"
                      for m in methods]
            groups = [g for g in groups if not g.endswith("=")]
            bc = [r.dir for m in bands for r in runs_by_key.get((env, m), []) if r.finished()]
            if not groups:
                continue
            out = os.path.join(a.out, "figures", f"{fig}.png")
            cmd = [sys.executable, os.path.join(ROOT, "deploy", "plot.py"), "--out", out,
                   "--title", f"{fig}: {ENVS[env][0]}"]
            for g in groups:
                cmd += ["--group", g]
            for d in bc:
                cmd += ["--bc", d]
            done = subprocess.run(cmd, capture_output=True, text=True)
            if done.returncode != 0:
                log(f"plot.py failed for {fig}:\n{done.stdout}{done.stderr}")
            else:
                lines += [f"![{fig}](figures/{fig}.png)", ""]
    path = os.path.join(a.out, "results.md")
    with open(path + ".part", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".part", path)
    log(f"wrote {path} and {os.path.join(a.out, 'figures')}/")


def mean_curve(runs):
    xs, ms, _ = plot.aligned_curve([r for r in runs if r])
    return xs, ms


def claims(curves, runs_by_key):
    """The paper's claims, checked on the finished runs (skipped where runs are missing)."""
    out = ["## The paper's claims, checked", ""]

    def avg(env, m):
        rs = curves.get((env, m))
        if not rs:
            return float("nan")
        vals = [r[-1][1] if m == "BC" else plot.after_pretraining(r) for r in rs if r]
        return plot.mean_stderr(vals)[0]

    dense = [(m, avg("dense", m)) for m in METHODS]
    if all(not math.isnan(v) for _, v in dense):
        ours = [m for m, _ in sorted(dense, key=lambda mv: -mv[1])]
        paper = [m for m, _ in sorted(PAPER_TABLE1.items(), key=lambda kv: -kv[1][0])]
        pairs = agree = 0
        for i in range(len(ours)):
            for j in range(i + 1, len(ours)):
                pairs += 1
                agree += paper.index(ours[i]) < paper.index(ours[j])
        out.append(f"- Table 1's ordering: here {' > '.join(ours)}; the paper "
                   f"{' > '.join(paper)}; {agree} of {pairs} pairs in the paper's order.")
    d, b = avg("sparse", "DDPG"), avg("sparse", "BC")
    if not math.isnan(d) and not math.isnan(b):
        out.append(f"- DDPG fails on sparse: its average {d:.1f} against BC's {b:.1f} "
                       f"({'holds' if d < b else 'does not hold'}).")
    q = {m: curves.get(("quadrotor", m)) for m in ("CoL", "DDPG", "DAPG")}
    if all(q.values()):
        early = {}
        for m, rs in q.items():
            xs, ms = mean_curve(rs)
            pts = [v for x, v in zip(xs, ms) if 0 < x <= 50_000]
            early[m] = sum(pts) / len(pts) if pts else float("nan")
        holds = early["CoL"] > early["DDPG"] and early["CoL"] > early["DAPG"]
        out.append("- CoL above DDPG and DAPG early on the quadrotor (mean evaluation up to 50k env "
                   f"steps): CoL {early['CoL']:.3f}, DDPG {early['DDPG']:.3f}, DAPG {early['DAPG']:.3f} "
                   f"({'holds' if holds else 'does not hold'}).")
    for env in ENVS:
        rs = curves.get((env, "CoL"))
        if not rs:
            continue
        xs, ms = mean_curve(rs)
        if len(ms) < 2:
            continue
        drop = ms[0] - min(ms[1:])
        fall = "never falls below it" if drop <= 0 else f"falls {drop:.1f} below it"
        out.append(f"- No drop from pre-training to RL, CoL on {env}: the mean curve over seeds "
                   f"starts at {ms[0]:.1f} right after pre-training and its lowest later point is "
                   f"{min(ms[1:]):.1f}: it {fall} ({'holds' if drop <= 50 else 'does not hold'} "
                   "with a margin of 50).")
    return out + [""]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("experiment", choices=list(GRIDS) + ["all"], nargs="+")
    p.add_argument("--seeds", default="0-2", help="seeds, e.g. 0-2 or 0,3 (default 0-2)")
    p.add_argument("--env-steps", type=int, default=None,
                   help="RL-phase env steps of every run (default 300k LunarLander, 200k quadrotor)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="runs at once (default: 2, or 1 on one core)")
    p.add_argument("--out", default="repro", help="folder of everything made (default ./repro)")
    p.add_argument("--sluggish", type=float, default=0.9,
                   help="LunarLander demonstrations: the heuristic repeats its previous action "
                        "with this probability (0.9: BC near the paper's -48.8; 0.8: BC about 85)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="[VARIANT,...:]KEY=VALUE",
                   help="a col-train flag for every run (or only VARIANT's), e.g. "
                        "--set eval_every=10000 --set dapg:dapg_trajectories_per_iteration=50")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "bin"),
                   help="folder with col-train and col-env (default build/release/bin)")
    p.add_argument("--report-only", action="store_true", help="write the tables and figures from "
                   "the runs finished so far, run nothing")
    p.add_argument("--status-seconds", type=float, default=60, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.jobs < 1:
        fail(f"--jobs {a.jobs}: at least 1")
    if a.env_steps is not None and a.env_steps < 0:
        fail(f"--env-steps {a.env_steps}: at least 0")
    if not 0 <= a.sluggish < 1:
        fail(f"--sluggish {a.sluggish}: a probability in [0, 1)")
    for tool in ("col-train", "col-env"):
        if not os.access(os.path.join(a.bin, tool), os.X_OK):
            fail(f"{os.path.join(a.bin, tool)} not found: build first (deploy/quickstart.sh, or "
                 "cmake --preset release && cmake --build --preset release), or pass --bin")
    seeds = parse_seeds(a.seeds)
    a.sets = parse_sets(a.sets)
    a.out = os.path.abspath(a.out)
    a.bin = os.path.abspath(a.bin)
    experiments = list(GRIDS) if "all" in a.experiment else list(OrderedDict.fromkeys(a.experiment))
    os.makedirs(a.out, exist_ok=True)
    lock = open(os.path.join(a.out, "reproduce.lock"), "a+")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.seek(0)
        fail(f"another reproduce.sh works in {a.out} (pid {lock.read().strip() or '?'}); "
             "wait for it, or stop it with Ctrl-C (its runs resume)")
    lock.truncate(0)
    lock.write(f"{os.getpid()}\n")
    lock.flush()
    logf = open(os.path.join(a.out, "reproduce.log"), "a")

    def log(message):
        line = f"[{time.strftime('%H:%M:%S')}] {message}"
        print(line, flush=True)
        logf.write(line + "\n")
        logf.flush()

    cells = list(OrderedDict.fromkeys(cell for e in experiments for cell in GRIDS[e]))
    log(f"reproduce {' '.join(experiments)}: {len(cells)} method-env cells x {len(seeds)} seeds "
        f"into {a.out}")
    demos = record_demos(a, OrderedDict.fromkeys(env for env, _ in cells), log)
    runs_by_key = OrderedDict()
    runs = []
    for env, m in cells:
        for s in seeds:
            r = Run(a, env, m, s, demos)
            r.check_command()
            runs_by_key.setdefault((env, m), []).append(r)
            runs.append(r)
    t0 = time.monotonic()
    failed = [] if a.report_only else run_grid(a, runs, log)
    if not a.report_only:
        log(f"grid wall clock this invocation: {(time.monotonic() - t0) / 60:.1f} min; "
            f"sum of run times {sum(r.seconds() for r in runs) / 60:.1f} min")
    report(a, experiments, runs_by_key, seeds, log)
    if failed:
        fail(f"{len(failed)} runs failed: " + ", ".join(r.name for r in failed))


if __name__ == "__main__":
    main()
