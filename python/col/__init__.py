"""col from Python: col's environments, scripted experts, demonstration files,
trained policies and run folders with numpy in and out (float32), in gymnasium's
conventions, and RemoteActor, which runs a Python environment as an actor of a
running col-launch topology. See docs/python.md."""

import random
import warnings

import numpy as np

from . import _col
from ._col import DataLossError
from .runs import Run, read_run
from .spaces import Box

__all__ = [
    "Box", "DataLossError", "Env", "Expert", "Policy", "RemoteActor", "Run", "VecEnv",
    "external_env_name", "list_envs", "make", "make_expert", "make_vec", "read_demos",
    "read_run", "spec_of", "write_demos",
]

list_envs = _col.list_envs
spec_of = _col.spec_of


def _spaces(spec):
    obs = Box(-np.inf, np.inf, (spec["obs_dim"],), np.float32)
    act = Box(spec["action_low"], spec["action_high"], (spec["action_dim"],), np.float32)
    return obs, act


class Env:
    """One col environment with gymnasium's API. Not thread-safe: one owner.

    reset(seed=None) -> (obs, info); step(action) -> (obs, reward, terminated,
    truncated, info); render() -> (H, W, 3) uint8 RGB. A reset without a seed
    continues from the previous episode's seed + 1 (the first one draws a seed)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, name, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: col renders 'rgb_array' only")
        self._env = _col.Env(name)
        self.spec = self._env.spec
        self.name = self.spec["name"]
        self.render_mode = render_mode
        self.observation_space, self.action_space = _spaces(self.spec)
        self.max_episode_steps = self.spec["max_episode_steps"]
        self._next_seed = None

    def reset(self, seed=None, options=None):
        if seed is None:
            seed = self._next_seed if self._next_seed is not None else random.randrange(2**31)
        seed = int(seed)
        if seed < 0:
            raise ValueError(f"seed {seed}: must be >= 0")
        self._next_seed = seed + 1
        obs = self._env.reset(seed)
        return obs, {"seed": seed}

    def step(self, action):
        obs, reward, terminated, truncated, end = self._env.step(action)
        info = {"episode_step": self._env.episode_step}
        if terminated or truncated:
            info["end_reason"] = end
            info["episode_return"] = self._env.episode_return
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        return self._env.render()

    def close(self):
        pass

    def __repr__(self):
        return f"col.Env({self.name!r})"


class VecEnv:
    """n environments of one kind stepped in one call (gymnasium's vector API with
    same-step autoreset: an episode that ends is reset at once with the next seed,
    the returned obs is the new episode's first and infos["final_observation"]
    holds every env's last observation of the step). Not thread-safe."""

    def __init__(self, name, n):
        self._env = _col.VecEnv(name, int(n))
        self.spec = self._env.spec
        self.num_envs = self._env.num_envs
        self.single_observation_space, self.single_action_space = _spaces(self.spec)
        self.observation_space = Box(-np.inf, np.inf, (self.num_envs, self.spec["obs_dim"]))
        self.action_space = Box(np.broadcast_to(self.spec["action_low"], (self.num_envs, self.spec["action_dim"])),
                                np.broadcast_to(self.spec["action_high"], (self.num_envs, self.spec["action_dim"])))

    def reset(self, seed=None, options=None):
        """Episodes take seeds seed, seed + 1, ... in start order (None: 0)."""
        seed = 0 if seed is None else int(seed)
        if seed < 0:
            raise ValueError(f"seed {seed}: must be >= 0")
        return self._env.reset(seed), {"first_seed": seed}

    def step(self, actions):
        return self._env.step(actions)

    def close(self):
        pass


def make(name_or_gym_id, **options):
    """A col environment by registry name or gym id ("LunarLanderContinuous-v2").
    Options: render_mode (None or "rgb_array"). Unknown options raise TypeError."""
    render_mode = options.pop("render_mode", None)
    if options:
        raise TypeError(f"make: unknown options {sorted(options)} (known: render_mode)")
    return Env(name_or_gym_id, render_mode=render_mode)


def make_vec(name, n):
    """n environments stepped in one call (see VecEnv)."""
    return VecEnv(name, n)


class Expert:
    """A scripted expert as a callable: expert(obs) -> action. Call reset(seed)
    after each env reset with the episode's seed (noise streams). One owner."""

    def __init__(self, env, name="heuristic", noise=0.0, sluggish=0.0):
        env_name = env.name if isinstance(env, Env) else str(env)
        self._expert = _col.Expert(env_name, name, float(noise), float(sluggish))

    def reset(self, seed):
        self._expert.reset(int(seed))

    def __call__(self, obs):
        return self._expert(obs)


def make_expert(env, name="heuristic", noise=0.0, sluggish=0.0):
    """The named scripted expert of an environment (name or Env), optionally
    degraded (action noise std, probability of repeating the last action)."""
    return Expert(env, name, noise, sluggish)


def _env_name(env):
    if isinstance(env, str):
        return env
    if isinstance(env, (Env, VecEnv)):
        return env.spec["name"]
    if isinstance(env, dict) and "name" in env:
        return env["name"]
    name = getattr(env, "col_env_name", None)
    if name:
        return name
    raise TypeError("env: expected an environment name, a col.Env, or a spec dict")


class Demos(list):
    """The episodes of a demonstration file (a list of dicts of numpy arrays:
    obs (T, obs_dim), action (T, action_dim), reward (T,), next_obs, terminal and
    truncated (T,) bool; seed, episode_return, end) and its header (a dict)."""

    def __init__(self, episodes, header):
        super().__init__(episodes)
        self.header = header


def read_demos(path):
    """Reads and validates a demonstration file exactly as col-replay does. A
    damaged file raises ValueError (col.DataLossError for a corrupt or truncated
    one, or a record whose checksum does not match) naming the file, the episode
    and the field; a file cut short after complete episodes returns those with a
    RuntimeWarning, as the C++ loader does, and so does an old col.demos.v1 file
    (its records carry no checksum)."""
    episodes, header, _truncated, warning = _col.read_demos(str(path))
    if warning:
        warnings.warn(warning, RuntimeWarning, stacklevel=2)
    return Demos(episodes, header)


def write_demos(path, episodes, env, source="scripted", expert="", note=""):
    """Writes episodes (dicts as read_demos returns; seed, episode_return and end
    optional) for `env` (a name, external name, col.Env or spec dict), validated
    as col's writer does; the file appears whole or not at all."""
    _col.write_demos(str(path), list(episodes), _env_name(env), source, expert, note)


class Policy:
    """A trained actor network, loaded from a run folder or a learner checkpoint,
    acting exactly as col-actor does. act(obs) takes (obs_dim,) or (B, obs_dim)."""

    def __init__(self, impl):
        self._policy = impl
        self.spec = impl.spec
        self.learner_step = impl.learner_step
        self.path = impl.path

    @classmethod
    def load(cls, run_dir_or_checkpoint):
        return cls(_col.Policy.load(str(run_dir_or_checkpoint)))

    def act(self, obs):
        return self._policy.act(obs)

    __call__ = act


def external_env_name(env, label=None, max_episode_steps=None):
    """The external environment name col-launch, col-replay and col-learner know a
    Python environment by (--env): its observation and action shapes, action bounds
    and time limit, e.g. "external:point-mass:obs=4:act=2:low=-1:high=1:steps=50".
    The time limit is max_episode_steps, else env.max_episode_steps, else
    env.spec.max_episode_steps (gymnasium)."""
    obs_space, act_space = env.observation_space, env.action_space
    if len(obs_space.shape) != 1 or len(act_space.shape) != 1:
        raise ValueError("external environments need 1-D observation and action spaces")
    if max_episode_steps is None:
        max_episode_steps = getattr(env, "max_episode_steps", None)
    if max_episode_steps is None and getattr(env, "spec", None) is not None:
        max_episode_steps = getattr(env.spec, "max_episode_steps", None)
    if not max_episode_steps:
        raise ValueError("external_env_name: the env has no time limit; pass max_episode_steps")
    if label is None:
        label = getattr(env, "col_label", None) or type(env).__name__
    return _col.external_env_name(
        str(label), int(obs_space.shape[0]), int(act_space.shape[0]),
        [float(v) for v in np.broadcast_to(act_space.low, act_space.shape)],
        [float(v) for v in np.broadcast_to(act_space.high, act_space.shape)],
        int(max_episode_steps))


class RemoteActor:
    """Runs a Python environment (anything with gymnasium's reset/step API) as an
    actor of a running col-launch topology over DDS: col-actor's own C++ loop,
    adder, pacing and clients, stepping the object. run() blocks until the
    launcher's shutdown, stop() (from another thread), max_env_steps, or an
    exception in the environment (re-raised). `env` may be a list of objects
    stepped together. evaluator=True makes it an evaluator (deterministic policy
    on fixed seeds every eval_every_updates learner steps)."""

    def __init__(self, env, env_name=None, *, actor_id=0, seed=0, evaluator=False,
                 eval_episodes=10, eval_seed=1000000, eval_every_updates=5000,
                 eval_every_seconds=0.0, noise="gaussian", noise_sigma=0.25, chunk_steps=64,
                 pace_by_credit=True, max_env_steps=0, stats_seconds=2.0, dds_domain=-1,
                 dds_profile="local", dds_profile_file="", control_from=(), log_level="info"):
        envs = list(env) if isinstance(env, (list, tuple)) else [env]
        if env_name is None:
            env_name = external_env_name(envs[0])
        self.env_name = env_name
        self._actor = _col.RemoteActor(
            envs, env_name, int(actor_id), int(seed), bool(evaluator), int(eval_episodes),
            int(eval_seed), int(eval_every_updates), float(eval_every_seconds),
            "none" if evaluator else str(noise), float(noise_sigma), int(chunk_steps),
            bool(pace_by_credit), int(max_env_steps), float(stats_seconds), int(dds_domain),
            str(dds_profile), str(dds_profile_file), list(control_from), str(log_level))

    def run(self):
        self._actor.run()

    def stop(self):
        self._actor.stop()
