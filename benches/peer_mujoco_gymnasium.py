"""Side-by-side peer for `cargo bench --bench env_step`: MuJoCo through gymnasium
(HalfCheetah-v5, Ant-v5, Hopper-v5), random actions, one process, auto-reset included; and the
raw `mj_step` rate of the same models (frame_skip physics steps per env step, no Python env
logic). Optional; never needed by the tests.

    python3 -m venv /tmp/peer && /tmp/peer/bin/pip install "gymnasium[mujoco]"
    /tmp/peer/bin/python benches/peer_mujoco_gymnasium.py
"""

import time

import gymnasium as gym
import mujoco
import numpy as np

STEPS = 20_000

for name in ("HalfCheetah-v5", "Ant-v5", "Hopper-v5"):
    env = gym.make(name)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(STEPS)]
    t = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    gym_rate = STEPS / (time.perf_counter() - t)
    raw = env.unwrapped
    model, data, skip = raw.model, raw.data, raw.frame_skip
    t = time.perf_counter()
    for a in actions:
        data.ctrl[:] = a
        mujoco.mj_step(model, data, nstep=skip)
    raw_rate = STEPS / (time.perf_counter() - t)
    print(f"{name:16s} gymnasium {gym_rate:9.0f} env steps/s   raw mj_step {raw_rate:9.0f} env steps/s (frame_skip {skip})")
