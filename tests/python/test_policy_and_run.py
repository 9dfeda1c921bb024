"""col.Policy acts as col's actors do, and col.read_run reads a run folder: a
short col-train run (its own Actor and EnvironmentLoop evaluate the final
weights, which its end-of-run checkpoint holds) is the reference."""

import csv
import os
import re

import numpy as np
import pytest

import col
from conftest import SOURCE, run_bin


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("policy")
    demos = d / "demos.pb"
    run_bin("col-env", "record", "--env", "lunar-lander-continuous", "--expert", "heuristic",
            "--episodes", 3, "--seed", 0, "--out", demos)
    out = d / "run"
    run_bin("col-train", "--config", os.path.join(SOURCE, "tests/golden/golden_run.toml"),
            "--demos", demos, "--out", out, "--pretrain-steps", 200, "--env-steps", 600,
            "--eval-every", 600, "--eval-episodes", 2, "--batch-size", 64, "--actor-hidden",
            32, 32, "--critic-hidden", 32, 32, "--min-replay-size", 100, "--log-every", 200)
    return out


def _episode(policy, env, seed):
    obs, _ = env.reset(seed=seed)
    ret, length = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(policy.act(obs))
        ret += r
        length += 1
        if term or trunc:
            return ret, length, info["end_reason"]


def test_policy_matches_the_actors_final_evaluation(run_dir):
    policy = col.Policy.load(run_dir)
    rows = [r for r in csv.DictReader(open(run_dir / "episodes.csv")) if r["evaluation"] == "1"]
    final_step = max(int(r["learner_step"]) for r in rows)
    final = [r for r in rows if int(r["learner_step"]) == final_step]
    assert len(final) == 2 and policy.learner_step == final_step
    env = col.make("lunar-lander-continuous")
    for r in final:
        ret, length, end = _episode(policy, env, int(r["seed"]))
        assert length == int(r["length"])
        assert ret == pytest.approx(float(r["return"]), abs=1e-3)  # episodes.csv has 4 decimals
        assert end == r["end"]


def test_policy_matches_col_env_render(run_dir, tmp_path):
    out = run_bin("col-env", "render", "--env", "lunar-lander-continuous", "--policy",
                  f"checkpoint:{run_dir}", "--seed", 7, "--frame", 0, "--out", tmp_path / "f.png")
    m = re.search(r"return=(\S+) length=(\d+) end=(\S+)", out)
    assert m, out
    ret, length, end = _episode(col.Policy.load(run_dir), col.make("lunar-lander-continuous"), 7)
    assert ret == pytest.approx(float(m.group(1)), abs=1e-3)
    assert length == int(m.group(2)) and end == m.group(3)


def test_batched_act_equals_single_act(run_dir):
    by_dir = col.Policy.load(run_dir)
    by_file = col.Policy.load(run_dir / "checkpoints" / "learner.ckpt")
    obs = np.random.default_rng(0).normal(size=(16, 8)).astype(np.float32)
    batch = by_dir.act(obs)
    assert batch.shape == (16, 2) and batch.dtype == np.float32
    for i in range(16):
        assert np.array_equal(by_dir.act(obs[i]), batch[i])
        assert np.array_equal(by_file(obs[i]), batch[i])
    assert by_dir.spec["name"] == "lunar-lander-continuous"
    assert len(set(map(tuple, batch))) > 1  # a trained network, not zeros


def test_policy_bad_input(run_dir, tmp_path):
    policy = col.Policy.load(run_dir)
    with pytest.raises(ValueError, match=r"obs: shape \(7,\), expected \(8,\)"):
        policy.act(np.zeros(7, np.float32))
    with pytest.raises(ValueError, match=r"obs: shape \(2, 9\), expected \(n, 8\)"):
        policy.act(np.zeros((2, 9), np.float32))
    with pytest.raises(ValueError, match="nan"):
        policy.act(np.full(8, np.nan, np.float32))
    with pytest.raises(TypeError, match="dtype"):
        policy.act(np.array(["x"] * 8))
    with pytest.raises(FileNotFoundError, match="no learner checkpoint"):
        col.Policy.load(tmp_path)
    damaged = tmp_path / "learner.ckpt"
    data = (run_dir / "checkpoints" / "learner.ckpt").read_bytes()
    damaged.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="learner.ckpt"):
        col.Policy.load(damaged)


def test_read_run_gives_columns(run_dir, tmp_path):
    run = col.read_run(run_dir)
    header = open(run_dir / "metrics.csv").readline().strip().split(",")
    assert list(run.metrics) == header
    n = sum(1 for _ in open(run_dir / "metrics.csv")) - 1
    assert all(len(v) == n for v in run.metrics.values())
    assert run.metrics["updates"].dtype == np.float64
    assert run.metrics["phase"][0] == "pretrain"
    eps = run.episodes
    assert set(eps["evaluation"]) <= {0.0, 1.0}
    evals = eps["return"][eps["evaluation"] == 1]
    assert len(evals) == 4
    with pytest.raises(FileNotFoundError):
        col.read_run(tmp_path / "nothing")
    (tmp_path / "metrics.csv").write_text("a,b\n1,2\n3\n")
    with pytest.raises(ValueError, match="row 3 has 1 cells"):
        col.read_run(tmp_path)
