"""The vector env's step rate against one env, in-process (the Python package, gymnasium >= 1.0),
random actions, 20,000 steps each: one env, 8 sub-envs on 1 and 2 threads, 32 on 2. Optional;
BENCHMARKS.md, "Python".

    python python_vector_rate.py
"""

import time, numpy as np
from adapref.envs import LocomotionEnv, LocomotionVectorEnv
for task in ["hopper", "half-cheetah", "ant"]:
    res = {}
    env = LocomotionEnv(task); env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, size=(20000,) + env.action_space.shape)
    t = time.perf_counter()
    for a in acts:
        _, _, te, tr, _ = env.step(a)
        if te or tr: env.reset()
    res["single"] = 20000 / (time.perf_counter() - t)
    for n, th in [(8, 1), (8, 2), (32, 2)]:
        vec = LocomotionVectorEnv(task, n, threads=th); vec.reset(seed=0)
        a = np.random.default_rng(0).uniform(-1, 1, size=(20000 // n,) + vec.action_space.shape)
        t = time.perf_counter()
        for x in a: vec.step(x)
        res[f"x{n} {th}t"] = len(a) * n / (time.perf_counter() - t)
    print(task, {k: round(v) for k, v in res.items()}, flush=True)
