"""Raw env steps per second from Python under uniform random actions (resets included), one
process: adapref's env in-process (the Python package: the bare env, and behind `gym.make`'s
wrappers), the vector env (gymnasium >= 1.0), and the same env through `adapref env-server`.
For the Python benchmark (`benches/python_side_by_side.sh`); PyBullet's own rate comes from
`step_rate.py`. Optional.

    ADAPREF=path/to/adapref python python_step_rate.py hopper 20000
"""

import os
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

import adapref
from adapref.envs import LocomotionEnv

name, steps = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20000
ids = {"half-cheetah": "adapref/HalfCheetah-v0", "ant": "adapref/Ant-v0", "hopper": "adapref/Hopper-v0"}


def rate(env, n):
    rng = np.random.default_rng(0)
    act = rng.uniform(-1, 1, size=(n,) + env.action_space.shape)
    env.reset(seed=0)
    t = time.perf_counter()
    for a in act:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return n / (time.perf_counter() - t)


print(f"in-process {name} (LocomotionEnv): {rate(LocomotionEnv(name), steps):.0f} steps/s", flush=True)
print(f"in-process {name} (gym.make, with its wrappers): {rate(gym.make(ids[name]), steps):.0f} steps/s", flush=True)

try:
    from adapref.envs import LocomotionVectorEnv

    for n_envs in (2, 8):
        vec = LocomotionVectorEnv(name, n_envs)
        act = np.random.default_rng(0).uniform(-1, 1, size=(steps // n_envs,) + vec.action_space.shape)
        vec.reset(seed=0)
        t = time.perf_counter()
        for a in act:
            vec.step(a)
        dt = time.perf_counter() - t
        print(f"vector {name} x{n_envs} ({vec.threads} threads): {len(act) * n_envs / dt:.0f} steps/s", flush=True)
except RuntimeError as e:  # gymnasium 0.29
    print(f"vector env skipped: {e}")

exe = os.environ.get("ADAPREF", "adapref")
proc = subprocess.Popen([exe, "env-server", "--name", name], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                        text=True, bufsize=1)
dim = LocomotionEnv(name).action_space.shape[0]
act = np.random.default_rng(0).uniform(-1, 1, size=(steps, dim))
proc.stdin.write("reset 0\n")
proc.stdout.readline()
t = time.perf_counter()
for a in act:
    proc.stdin.write("step " + " ".join(repr(float(x)) for x in a) + "\n")
    v = proc.stdout.readline().split()
    if v[1] == "1" or v[2] == "1":
        proc.stdin.write("reset\n")
        proc.stdout.readline()
dt = time.perf_counter() - t
proc.stdin.write("\n")
proc.wait()
print(f"env-server {name}: {steps / dt:.0f} steps/s")
