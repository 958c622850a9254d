"""HalfCheetah, Ant and Hopper as gymnasium environments.

The robots are PyBullet 3.2.7's ``HalfCheetahBulletEnv-v0``, ``AntBulletEnv-v0`` and
``HopperBulletEnv-v0`` rebuilt on rapier3d (what makes them PyBullet's, each checked against
PyBullet's recorded runs: ``src/envs/locomotion.rs`` and ``tests/pybullet_parity.rs`` in the
repository). Importing ``adapref`` registers them::

    import gymnasium as gym, adapref
    env = gym.make("adapref/Hopper-v0")          # also HalfCheetah-v0, Ant-v0
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Spaces are PyBullet's: observations ``Box(-inf, inf, (obs_dim,), float32)`` (every entry is
clipped to +-5 by the env), actions ``Box(-1, 1, (act_dim,), float32)``. An action beyond +-1 is
clipped to the joint's torque limit but counts, unclipped, in the electricity cost, as in
PyBullet. Episodes end by ``terminated`` (Ant and Hopper falling, or a non-finite state) or
``truncated`` at 1000 steps. ``info`` holds the four reward terms (``alive``, ``progress``,
``electricity``, ``joints_at_limit``; the reward is their sum) and ``diverged``.

Seeding: ``reset(seed=s)`` reseeds the reset noise (joint angles uniform in +-0.1 rad);
``reset()`` continues that stream; a new env starts from seed 0, so runs are reproducible
without a seed too. Actions are float64 inside; float32 actions convert exactly.
"""

import numpy as np
import gymnasium as gym
from gymnasium import spaces

from . import _native

__all__ = ["LocomotionEnv", "LocomotionVectorEnv", "ENV_IDS", "TERMS"]

#: The registered ids and the task each names.
ENV_IDS = {"adapref/HalfCheetah-v0": "half-cheetah", "adapref/Ant-v0": "ant", "adapref/Hopper-v0": "hopper"}
#: The reward terms in ``info``, in order.
TERMS = ("alive", "progress", "electricity", "joints_at_limit")


def _seed(seed):
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed!r}: expected None or an integer in [0, 2**64)")
    return int(seed)


def _spaces(obs_dim, act_dim):
    return (
        spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32),
        spaces.Box(-1.0, 1.0, (act_dim,), np.float32),
    )


def _no_options(options):
    if options:
        raise ValueError(f"reset options {sorted(options)}: these envs take no reset options")


class LocomotionEnv(gym.Env):
    """One robot: ``task`` is ``"half-cheetah"``, ``"ant"`` or ``"hopper"``. ``sim`` names the
    simulator model, as a run's ``ppo.sim`` does (``"bullet-ankles"``, the default and current one,
    or ``"motor-only-ankles"``, the first; only the Ant differs between them)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / _native.DT)}

    def __init__(self, task, render_mode=None, sim=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r}; expected None or 'rgb_array'")
        self._env = _native.Env(task, sim)
        self.task, self.sim = self._env.task, self._env.sim
        self.observation_space, self.action_space = _spaces(self._env.obs_dim, self._env.act_dim)
        self.render_mode = render_mode

    def reset(self, *, seed=None, options=None):
        _no_options(options)
        seed = _seed(seed)
        super().reset(seed=seed)
        return self._env.reset(seed), {}

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action has shape {a.shape}; {self.task} expects {self.action_space.shape}")
        try:
            obs, reward, terminated, truncated, terms, diverged = self._env.step(a)
        except RuntimeError as e:
            raise gym.error.ResetNeeded(str(e)) from None
        info = dict(zip(TERMS, terms))
        info["diverged"] = diverged
        return obs, reward, terminated, truncated, info

    def render(self):
        """The side view, ``(320, 480, 3)`` uint8, with ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            gym.logger.warn("render() without render_mode: make the env with render_mode='rgb_array'")
            return None
        return self._env.render()


# gymnasium 1.x's VectorEnv has no step_async/step_wait and takes no constructor arguments.
_GYMNASIUM_1 = not hasattr(gym.vector.VectorEnv, "step_async")


class LocomotionVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` robots of one task stepped together inside Rust, the GIL released, on
    ``threads`` threads (default: the smaller of ``num_envs`` and the cores). Needs gymnasium
    1.x's vector API.

    Auto-reset is gymnasium's default, "next step": the step after a sub-env's episode ends
    resets it (continuing its seed stream) and ignores its action, returning the new episode's
    first observation with reward 0, ``terminated`` and ``truncated`` false. ``info`` holds each
    reward term as an array (with gymnasium's ``_name`` masks, all true).

    ``sim`` names the simulator model, as for :class:`LocomotionEnv`.

    ``reset(seed=s)`` seeds sub-env i with ``s + i``; a list seeds each one; ``None`` continues
    every stream. Results do not depend on ``threads``. Each step waits for every thread, so on a
    machine whose cores are busy with other work ``threads=1`` is faster (BENCHMARKS.md, "Python").
    """

    metadata = {"render_modes": [], "autoreset_mode": getattr(getattr(gym.vector, "AutoresetMode", None), "NEXT_STEP", "next_step")}

    def __init__(self, task, num_envs, threads=None, sim=None):
        if not _GYMNASIUM_1:
            raise RuntimeError(
                f"LocomotionVectorEnv needs gymnasium >= 1.0's vector API; installed: {gym.__version__}"
            )
        self._vec = _native.VecEnv(task, int(num_envs), threads, sim)
        self.task = self._vec.task
        self.num_envs = self._vec.num_envs
        self.single_observation_space, self.single_action_space = _spaces(self._vec.obs_dim, self._vec.act_dim)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)

    @property
    def threads(self):
        """Threads stepping the sub-envs."""
        return self._vec.threads

    def reset(self, *, seed=None, options=None):
        _no_options(options)
        if seed is None or isinstance(seed, (int, np.integer)):
            first = _seed(seed)
            seeds = [None if first is None else first + i for i in range(self.num_envs)]
        else:
            seeds = [_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} sub-envs; expected one per sub-env")
        if seeds[0] is not None:
            super().reset(seed=seeds[0])
        return self._vec.reset(seeds), {}

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions have shape {a.shape}; expected {self.action_space.shape}")
        obs, rewards, terminated, truncated, terms = self._vec.step(a)
        info = {}
        for i, name in enumerate(TERMS):
            info[name] = terms[:, i]
            info["_" + name] = np.ones(self.num_envs, dtype=bool)
        return obs, rewards, terminated, truncated, info


for _id, _task in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(
            id=_id,
            entry_point="adapref.envs:LocomotionEnv",
            kwargs={"task": _task},
            max_episode_steps=_native.MAX_EPISODE_STEPS,
        )
