"""Side-by-side peer for PPO training throughput (`adapref ppo`): Stable-Baselines3 PPO with
its defaults (MlpPolicy, 2048 steps, batch 64, 10 epochs) on gymnasium's MuJoCo
HalfCheetah-v5, CPU, one torch thread, evaluation off. Prints timesteps per second.
Optional; never needed by the tests.

    python3 -m venv /tmp/peer && /tmp/peer/bin/pip install "gymnasium[mujoco]" torch stable-baselines3
    /tmp/peer/bin/python benches/peer_sb3_ppo.py [timesteps]
"""

import sys
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO

torch.set_num_threads(1)
steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20480
# HalfCheetah-v5 where gymnasium has it (1.x), else v4 (0.29): the same MuJoCo model and frame skip.
name = "HalfCheetah-v5" if "HalfCheetah-v5" in gym.registry else "HalfCheetah-v4"
model = PPO("MlpPolicy", gym.make(name), device="cpu", seed=0, verbose=0)
t = time.perf_counter()
model.learn(total_timesteps=steps)
dt = time.perf_counter() - t
print(f"SB3 PPO {name}: {steps} timesteps in {dt:.1f} s = {steps / dt:.0f} timesteps/s")
