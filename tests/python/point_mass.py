"""PointMass: a pure-Python, numpy environment with gymnasium's API, for
col.RemoteActor's test and docs/python.md. A point in the square [-1, 1]^2 moves
by 0.1 * action (action in [-1, 1]^2) toward a target drawn per episode; the
reward is minus the distance after the move, and the episode ends (terminated)
when the point is within 0.05 of the target, or after 40 steps (truncated)."""

import numpy as np

import col


class PointMass:
    max_episode_steps = 40
    col_label = "point-mass"

    def __init__(self):
        self.observation_space = col.Box(-1.0, 1.0, (4,), np.float32)
        self.action_space = col.Box(-1.0, 1.0, (2,), np.float32)
        self._rng = np.random.default_rng(0)
        self._pos = np.zeros(2)
        self._target = np.zeros(2)
        self._t = 0

    def _obs(self):
        return np.concatenate([self._pos, self._target]).astype(np.float32)

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._pos = self._rng.uniform(-1.0, 1.0, 2)
        self._target = self._rng.uniform(-1.0, 1.0, 2)
        self._t = 0
        return self._obs(), {}

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        self._pos = np.clip(self._pos + 0.1 * a, -1.0, 1.0)
        self._t += 1
        d = float(np.linalg.norm(self._pos - self._target))
        terminated = d < 0.05
        truncated = not terminated and self._t >= self.max_episode_steps
        return self._obs(), -d, terminated, truncated, {}


def expert(obs):
    """Full speed toward the target."""
    delta = (obs[2:] - obs[:2]) / 0.1
    return np.clip(delta, -1.0, 1.0).astype(np.float32)


def record(env, seeds):
    """One expert episode per seed, as col.write_demos takes them."""
    episodes = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        ep = {k: [] for k in ("obs", "action", "reward", "next_obs", "terminal", "truncated")}
        while True:
            a = expert(obs)
            nxt, r, term, trunc, _ = env.step(a)
            for k, v in zip(ep, (obs, a, r, nxt, term, trunc)):
                ep[k].append(v)
            obs = nxt
            if term or trunc:
                break
        out = {k: np.array(v) for k, v in ep.items()}
        out["seed"] = seed
        out["end"] = "time_limit" if trunc else "unspecified"
        episodes.append(out)
    return episodes
