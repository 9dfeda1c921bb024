"""col.make / make_vec / make_expert against col's own binaries, step for step."""

import csv

import numpy as np
import pytest

import col
from conftest import run_bin


def test_env_matches_col_env_record_step_for_step(lander_demos):
    # col-env record steps the C++ env with the C++ expert; the Python env, fed the
    # recorded actions from the same seeds, must produce the same floats exactly,
    # and the Python expert must choose the same actions.
    demos = col.read_demos(lander_demos)
    assert len(demos) == 3
    env = col.make("LunarLanderContinuous-v2")
    expert = col.make_expert(env)
    low, high = env.action_space.low, env.action_space.high
    steps = 0
    for ep in demos:
        obs, info = env.reset(seed=ep["seed"])
        expert.reset(ep["seed"])
        assert info["seed"] == ep["seed"]
        assert np.array_equal(obs, ep["obs"][0])
        for t in range(len(ep["reward"])):
            assert np.array_equal(obs, ep["obs"][t])
            assert np.array_equal(np.clip(expert(obs), low, high), ep["action"][t])
            obs, reward, terminated, truncated, info = env.step(ep["action"][t])
            assert obs.dtype == np.float32
            assert np.array_equal(obs, ep["next_obs"][t])
            assert reward == ep["reward"][t]
            assert terminated == ep["terminal"][t] and truncated == ep["truncated"][t]
            steps += 1
        assert terminated or truncated
        assert info["end_reason"] == ep["end"]
        assert info["episode_return"] == pytest.approx(ep["episode_return"], rel=1e-9)
    assert steps > 300


@pytest.mark.parametrize("name", ["lunar-lander-continuous", "quadrotor-landing"])
def test_expert_returns_match_col_env_rollout(tmp_path, name):
    out = tmp_path / "rollout.csv"
    run_bin("col-env", "rollout", "--env", name, "--policy", "heuristic", "--seeds", "0-2",
            "--out", out)
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 3
    env = col.make(name)
    expert = col.make_expert(name)
    for row in rows:
        seed = int(row["seed"])
        obs, _ = env.reset(seed=seed)
        expert.reset(seed)
        ret, length, done = 0.0, 0, False
        while not done:
            a = np.clip(expert(obs), env.action_space.low, env.action_space.high)
            obs, r, term, trunc, info = env.step(a)
            ret += r
            length += 1
            done = term or trunc
        assert length == int(row["length"])
        assert ret == pytest.approx(float(row["return"]), rel=1e-8, abs=1e-6)
        assert info["end_reason"] == row["end"]


def test_make_vec_steps_like_single_envs():
    n = 3
    vec = col.make_vec("lunar-lander-continuous", n)
    obs, _ = vec.reset(seed=10)
    assert obs.shape == (n, 8) and obs.dtype == np.float32
    singles = [col.make("lunar-lander-continuous") for _ in range(n)]
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=10 + i)
        assert np.array_equal(o, obs[i])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(400):
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, e in enumerate(singles):
            if e is None:
                continue
            o, r, term, trunc, _ = e.step(actions[i])
            assert rewards[i] == r
            assert terminated[i] == term and truncated[i] == trunc
            assert np.array_equal(infos["final_observation"][i], o)
            if term or trunc:
                # Same-step autoreset: the next seed of the stream (13, 14, ...).
                assert infos["reset"][i]
                assert infos["episode_seed"][i] == 10 + i
                fresh = col.make("lunar-lander-continuous")
                o2, _ = fresh.reset(seed=n + 10 + ended)
                assert np.array_equal(obs[i], o2)
                ended += 1
                singles[i] = None
            else:
                assert np.array_equal(obs[i], o)
    assert ended >= 1


def test_spaces_are_what_gymnasium_box_takes():
    env = col.make("lunar-lander-continuous")
    a = env.action_space
    assert a.shape == (2,) and a.dtype == np.float32
    assert np.array_equal(a.low, [-1, -1]) and np.array_equal(a.high, [1, 1])
    assert env.observation_space.shape == (8,)
    assert np.all(np.isinf(env.observation_space.low))
    assert a.contains(a.sample())
    assert env.max_episode_steps == 1000


def test_render_returns_an_rgb_array():
    env = col.make("lunar-lander-continuous", render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (400, 600, 3) and first.dtype == np.uint8
    assert first.std() > 5  # a picture, not a blank frame
    for _ in range(30):
        env.step(np.array([1.0, 0.0], np.float32))
    assert not np.array_equal(env.render(), first)


def test_bad_input_raises_clear_exceptions():
    env = col.make("lunar-lander-continuous")
    with pytest.raises(ValueError, match="before reset"):
        env.step(np.zeros(2, np.float32))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: shape \(3,\), expected \(2,\)"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match=r"action: shape \(1, 2\)"):
        env.step(np.zeros((1, 2), np.float32))
    with pytest.raises(ValueError, match="nan"):
        env.step(np.array([np.nan, 0], np.float32))
    with pytest.raises(ValueError, match="inf"):
        env.step(np.array([0, np.inf]))
    with pytest.raises(TypeError, match="dtype"):
        env.step(np.array(["a", "b"]))
    with pytest.raises(TypeError, match="dtype"):
        env.step(np.array([1 + 2j, 0]))
    with pytest.raises(TypeError):
        env.step(None)
    # float64 and lists of numbers are taken (as gymnasium's Box would).
    env.step([0.0, 0.0])
    env.step(np.zeros(2))
    # Step after the end of an episode.
    while True:
        _, _, term, trunc, _ = env.step(np.array([0.0, -1.0], np.float32))
        if term or trunc:
            break
    with pytest.raises(ValueError, match="after the episode ended"):
        env.step(np.zeros(2, np.float32))
    with pytest.raises(KeyError, match="unknown environment 'cartpole'"):
        col.make("cartpole")
    with pytest.raises(TypeError, match="unknown options"):
        col.make("lunar-lander-continuous", gravity=-3)
    with pytest.raises(ValueError, match="must be >= 1"):
        col.make_vec("lunar-lander-continuous", 0)
    vec = col.make_vec("lunar-lander-continuous", 2)
    with pytest.raises(ValueError, match=r"actions: shape \(2,\), expected \(2, 2\)"):
        vec.step(np.zeros(2, np.float32))
    with pytest.raises(ValueError, match="external"):
        col.make("external:pm:obs=4:act=2:low=-1:high=1:steps=40")
    with pytest.raises(KeyError, match="no expert 'pilot'"):
        col.make_expert("lunar-lander-continuous", "pilot")
    with pytest.raises(ValueError, match=r"obs: shape \(7,\)"):
        col.make_expert("lunar-lander-continuous")(np.zeros(7, np.float32))
