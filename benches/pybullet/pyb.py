"""Shared set-up of the PyBullet reference harness: imports `pybullet_envs` (PyBullet 3.2.7) under
gym 0.26.2 and builds the paper's three locomotion envs directly from their classes.

gym 0.26's registry is a plain dict, while `pybullet_envs/__init__.py` asks for
`registry.env_specs`; the shim below gives the dict that attribute before the import.
"""

import warnings

warnings.filterwarnings("ignore")

import gym.envs.registration as _reg  # noqa: E402


class _Registry(dict):
    @property
    def env_specs(self):
        return self


if not hasattr(_reg.registry, "env_specs"):
    _reg.registry = _Registry(_reg.registry)
    import gym.envs

    gym.envs.registry = _reg.registry

import pybullet  # noqa: E402,F401
from pybullet_envs import gym_locomotion_envs as _envs  # noqa: E402

CLASSES = {
    "half-cheetah": _envs.HalfCheetahBulletEnv,
    "ant": _envs.AntBulletEnv,
    "hopper": _envs.HopperBulletEnv,
}
MAX_STEPS = 1000


def make(name, seed=0):
    """A fresh PyBullet env of the named task, seeded (old gym API: reset() -> obs)."""
    env = CLASSES[name]()
    env.seed(seed)
    return env
