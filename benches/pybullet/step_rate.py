"""PyBullet 3.2.7 env steps per second under uniform random actions (resets included), one
process, for the side-by-side step-rate benchmark (`benches/parity_side_by_side.sh`). Optional.

    /tmp/pyb/bin/python step_rate.py hopper 20000
"""

import sys
import time

import numpy as np

import pyb

name, steps = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20000
env = pyb.make(name, 0)
env.reset()
rng = np.random.default_rng(0)
n = env.robot.action_space.shape[0]
t, length = time.perf_counter(), 0
for _ in range(steps):
    _, _, done, _ = env.step(rng.uniform(-1, 1, n))
    length += 1
    if done or length >= pyb.MAX_STEPS:
        env.reset()
        length = 0
dt = time.perf_counter() - t
print(f"pybullet {name}: {steps / dt:.0f} steps/s")
