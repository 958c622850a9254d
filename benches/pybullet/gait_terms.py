"""Where a trained policy's return goes on each simulator: the per-step means of the reward terms
(alive, progress, electricity, joints at limit) and the torso's forward distance, from
deterministic episodes of each POLICY on one ENGINE. Run it once per engine (each in the venv that
has it) and compare the two outputs: a policy whose gait scores alike on both shows the same
terms; one that does not shows which term moves (cross_eval.py gives the returns alone). Optional.

    OMP_NUM_THREADS=1 python gait_terms.py pybullet TASK EPISODES OUT.json POLICY...   # PyBullet venv
    python gait_terms.py adapref TASK EPISODES OUT.json POLICY...     # a venv with `pip install ./python`

POLICY is an adapref run's `policy.json` (adapref's ActorCritic); its deterministic action is the
actor's mean clipped to [-1, 1], evaluated here in numpy (float32), so no learner is needed. The
episodes start from reset seed 3000 and continue that stream.

Writes OUT.json: {"engine", "task", "episodes", "rows": [{"policy", "returns", "lengths",
"terms": {name: mean per step}, "forward": [torso x at each episode's end]}]}.
"""

import json
import os
import sys

import numpy as np

TERMS = ("alive", "progress", "electricity", "joints_at_limit")
SEED = 3000


def actor(path):
    """The deterministic policy of an adapref `policy.json`: obs -> clipped mean action."""
    with open(path) as f:
        mlp = json.load(f)["actor"]
    p = np.asarray(mlp["params"], dtype=np.float32)
    layers = [(p[s["w"]:s["w"] + s["fan_in"] * s["fan_out"]].reshape(s["fan_in"], s["fan_out"]),
               p[s["b"]:s["b"] + s["fan_out"]]) for s in mlp["layers"]]

    def act(obs):
        x = np.asarray(obs, dtype=np.float32)
        for i, (w, b) in enumerate(layers):
            x = x @ w + b
            if i < len(layers) - 1:
                x = np.tanh(x)
        return np.clip(x, -1.0, 1.0)

    return act


class PyBullet:
    """PyBullet's env (old gym API) with its terms from `env.rewards` and the torso's x."""

    def __init__(self, task):
        import pyb

        self.env, self.limit = pyb.make(task, SEED), pyb.MAX_STEPS
        self.env.reset()  # the first reset loads the robot
        self.env.seed(SEED)

    def reset(self):
        self.t = 0
        return self.env.reset()

    def step(self, a):
        obs, r, done, _ = self.env.step(a)
        self.t += 1
        alive, progress, electricity, limits, _feet = self.env.rewards
        terms = dict(zip(TERMS, (alive, progress, electricity, limits)))
        return obs, r, done, self.t >= self.limit, terms

    def forward(self):
        return float(self.env.robot.body_xyz[0])


class Adapref:
    """adapref's env in process (the Python package), its terms from `info`."""

    def __init__(self, task):
        from adapref.envs import LocomotionEnv

        self.env, self.first = LocomotionEnv(task), True
        self.x = 0.0

    def reset(self):
        obs, _ = self.env.reset(seed=SEED if self.first else None)
        self.first = False
        return obs

    def step(self, a):
        obs, r, terminated, truncated, info = self.env.step(a)
        return obs, r, terminated, truncated, {k: float(info[k]) for k in TERMS}

    def forward(self):
        return float("nan")  # not exposed by the package; the progress term carries the speed


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    engine, task, episodes, out, paths = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5:]
    make = {"pybullet": PyBullet, "adapref": Adapref}.get(engine)
    if make is None:
        sys.exit(f"engine {engine!r}: expected pybullet or adapref")
    rows = []
    for path in paths:
        env, act = make(task), actor(path)
        returns, lengths, forward, sums, steps = [], [], [], dict.fromkeys(TERMS, 0.0), 0
        for _ in range(episodes):
            obs, ret, n, done = env.reset(), 0.0, 0, False
            while not done:
                obs, r, terminated, truncated, terms = env.step(act(obs))
                ret, n, done = ret + r, n + 1, terminated or truncated
                for k in TERMS:
                    sums[k] += terms[k]
            returns.append(float(ret))
            lengths.append(n)
            forward.append(env.forward())
            steps += n
        rows.append({"policy": path, "returns": returns, "lengths": lengths,
                     "terms": {k: v / steps for k, v in sums.items()}, "forward": forward})
        t = rows[-1]["terms"]
        print(f"{os.path.basename(os.path.dirname(path))} on {engine}: return {np.mean(returns):.0f}, "
              + ", ".join(f"{k} {v:+.3f}" for k, v in t.items()), flush=True)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"engine": engine, "task": task, "episodes": episodes, "rows": rows}, f, indent=1)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
