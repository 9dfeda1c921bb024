"""col.RemoteActor: a pure-Python environment (point_mass.PointMass) trained
through col-launch (col-replay, col-learner; --actors 0 --evaluators 0) with one
Python training actor and one Python evaluator over real Fast DDS on this
machine's loopback profile. The evaluation return must rise; a failing Python
environment must raise out of run()."""

import os
import subprocess
import threading
import time

import numpy as np
import pytest

import col
import point_mass
from conftest import BIN, random_domain

SEED = int(os.environ.get("COL_PY_SEED", "0"))
ENV_STEPS = 3000
EVAL_EVERY = 500        # env steps; the evaluator runs every EVAL_EVERY * 0.5 updates
EVAL_EPISODES = 5
MARGIN = 25.0           # return units: the gain was 38.9-40.3 over seeds 0-4 (docs/python.md)


class Exploding(point_mass.PointMass):
    """Raises inside step() after a few steps."""

    def __init__(self):
        super().__init__()
        self.steps = 0

    def step(self, action):
        self.steps += 1
        if self.steps > 5:
            raise ArithmeticError("the Python environment failed")
        return super().step(action)


def _config(tmp_path, env_name, demos):
    path = tmp_path / "point-mass.toml"
    path.write_text(f"""variant = "col-pt"
env = "{env_name}"
demos = "{demos}"
seed = {SEED}
env_steps = {ENV_STEPS}
eval_every = {EVAL_EVERY}
eval_episodes = {EVAL_EPISODES}
eval_seed = 1000000
log_every = 250
checkpoint_every = 0
min_replay_size = 200
batch_size = 64
actor_hidden = [64, 64]
critic_hidden = [64, 64]
reward_scale = 0.1
progress_seconds = 1000000
""")
    return path


def _run(actor, errors):
    try:
        actor.run()
    except BaseException as e:  # noqa: B902 - reported to the test thread
        errors.append(e)


def test_python_actor_trains_through_col_launch(tmp_path):
    env = point_mass.PointMass()
    name = col.external_env_name(env)
    demos = tmp_path / "pm-demos.pb"
    col.write_demos(demos, point_mass.record(env, range(10)), env=name, expert="python")
    out = tmp_path / "run"
    domain = random_domain()
    start = time.monotonic()
    launch = subprocess.Popen(
        [os.path.join(BIN, "col-launch"), "--config", _config(tmp_path, name, demos), "--out", out,
         "--actors", "0", "--evaluators", "0", "--dds-domain", str(domain), "--no-plot",
         "--max-seconds", "150", "--stats-seconds", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    actors = [
        col.RemoteActor(point_mass.PointMass(), name, actor_id=0, seed=SEED, dds_domain=domain,
                        stats_seconds=1.0),
        col.RemoteActor(point_mass.PointMass(), name, actor_id=1000, evaluator=True,
                        eval_episodes=EVAL_EPISODES, eval_seed=1000000,
                        eval_every_updates=EVAL_EVERY // 2, dds_domain=domain),
        col.RemoteActor(Exploding(), name, actor_id=7, seed=SEED + 7, dds_domain=domain),
    ]
    errors = [[], [], []]
    threads = [threading.Thread(target=_run, args=(a, e), daemon=True)
               for a, e in zip(actors, errors)]
    for t in threads:
        t.start()
    try:
        log, _ = launch.communicate(timeout=200)
    finally:
        if launch.poll() is None:
            launch.kill()
            launch.wait()
        for a in actors:
            a.stop()
        for t in threads:
            t.join(timeout=20)
    wall = time.monotonic() - start
    assert launch.returncode == 0, log
    assert "learner finished its budget" in log, log
    assert not any(t.is_alive() for t in threads), "a RemoteActor did not stop on the shutdown"
    assert errors[0] == [] and errors[1] == [], errors
    # The failing environment's exception came out of run(), unchanged.
    assert len(errors[2]) == 1 and isinstance(errors[2][0], ArithmeticError), errors[2]

    run = col.read_run(out)
    evals = run.metrics["eval_return_mean"]
    evals = evals[~np.isnan(evals)]
    eps = run.episodes
    train = eps["evaluation"] == 0
    assert np.all(eps["actor_id"][train] != 1000)
    assert eps["actor_env_steps"][train].max() >= ENV_STEPS * 0.9
    print(f"seed {SEED}: evaluations {np.round(evals, 2).tolist()} in {wall:.0f} s")
    assert len(evals) >= 4, evals
    first, last = evals[0], np.mean(evals[-2:])
    assert last > first + MARGIN, f"evaluation return {first:.1f} -> {last:.1f}"


def test_remote_actor_refuses_bad_setup():
    with pytest.raises(ValueError, match="no time limit"):
        col.external_env_name(type("E", (), {"observation_space": col.Box(-1, 1, (2,)),
                                              "action_space": col.Box(-1, 1, (1,))})())
    with pytest.raises(ValueError, match="not a finite number"):
        col.RemoteActor(point_mass.PointMass(), "external:pm:obs=4:act=2:low=x:high=1:steps=4")
    with pytest.raises(KeyError, match="unknown environment"):
        col.RemoteActor(point_mass.PointMass(), "no-such-env")
    with pytest.raises(ValueError, match="chunk_steps"):
        col.RemoteActor(point_mass.PointMass(), chunk_steps=0)


def test_a_bad_log_level_leaves_the_actor_runnable():
    actor = col.RemoteActor(point_mass.PointMass(), log_level="loud")
    for _ in range(2):  # the second call must fail the same way, not with "already running"
        with pytest.raises(ValueError) as e:
            actor.run()
        assert "already running" not in str(e.value)
