"""Stable-Baselines3 PPO (defaults: the paper's Table 7) on PyBullet's own env, evaluated as the
paper does (20 deterministic episodes every 10,000 timesteps, on a separate env object), for
learning on the true reward side by side with `adapref ppo` (issue 12). Optional.

    /tmp/pyb/bin/pip install "stable-baselines3==2.3.2" "gymnasium==0.29.1" "numpy<2" torch
    OMP_NUM_THREADS=1 /tmp/pyb/bin/python sb3_pybullet.py hopper 0 300000 OUT.json [EVAL_EVERY [EPISODES [FINAL]]]

EVAL_EVERY (default 10000; 0: no evaluation, for throughput) sets the evaluation period and
EPISODES (default 20) its episodes; FINAL (default 0) more episodes of the final policy after
training, on an env of their own (issue 31's hop-rate protocol: 50000 10 20, as `adapref ppo
--eval-every 50000 --eval-episodes 10 --final-eval-episodes 20`).
ENGINE=adapref in the environment trains SB3 on adapref's env instead (through `adapref
env-server`; ADAPREF=path/to/adapref, SIM its simulator model, default bullet-ankles, the current
one, written into OUT.json as "sim"), which separates the simulator from the learner;
ENGINE=inprocess trains it on the same env in-process, from the Python package
(`pip install ./python`: `adapref.envs.LocomotionEnv`).

Writes OUT.json: {"env", "seed", "timesteps", "evaluations": [{"timesteps", "mean_return",
"std_return", "mean_length"}], "rollouts": [{"timesteps", "std", "ep_len_mean"}] (every rollout:
the policy's mean action std and the mean length of the last 100 training episodes, SB3's
`train/std` and `rollout/ep_len_mean`), "final": {"returns", "lengths", "mean_return"} (with
FINAL), "seconds", "timesteps_per_second" (training incl. evaluation)}. Beside it, OUT without
".json" plus ".policy.pt": the final policy's weights (SB3's `policy.state_dict()`), which
`cross_eval.py` evaluates on either simulator.
"""

import json
import os
import sys
import time

import gymnasium
import numpy as np
import torch

import pyb

import stable_baselines3 as sb3
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.evaluation import evaluate_policy


class Adapter(gymnasium.Env):
    """The old-gym PyBullet class as a gymnasium env with the 1000-step time limit."""

    def __init__(self, name, seed):
        self.env = pyb.make(name, seed)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, self.env.action_space.shape, np.float32)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, self.env.observation_space.shape, np.float32)
        self.t = 0

    def reset(self, seed=None, options=None):
        if seed is not None:
            self.env.seed(seed)
        self.t = 0
        return np.asarray(self.env.reset(), np.float32), {}

    def step(self, action):
        obs, r, done, info = self.env.step(action)
        self.t += 1
        truncated = not done and self.t >= pyb.MAX_STEPS
        return np.asarray(obs, np.float32), float(r), bool(done), truncated, info


def sim():
    """The simulator model adapref's env runs (`adapref env-server --sim`): SIM, or the current one."""
    return os.environ.get("SIM", "bullet-ankles")


class AdaprefAdapter(gymnasium.Env):
    """adapref's env through `adapref env-server` (one subprocess, a line per call)."""

    def __init__(self, name, seed):
        import subprocess

        exe = os.environ.get("ADAPREF", "adapref")
        self.proc = subprocess.Popen([exe, "env-server", "--name", name, "--sim", sim()], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, bufsize=1)
        self.seed_next = seed
        obs = self._call("reset %d" % seed)
        dims = {"half-cheetah": 6, "ant": 8, "hopper": 3}
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (dims[name],), np.float32)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (len(obs),), np.float32)

    def _call(self, line):
        self.proc.stdin.write(line + "\n")
        return [float(x) for x in self.proc.stdout.readline().split()]

    def reset(self, seed=None, options=None):
        o = self._call("reset %d" % seed if seed is not None else "reset")
        return np.asarray(o, np.float32), {}

    def step(self, action):
        v = self._call("step " + " ".join(repr(float(a)) for a in action))
        return np.asarray(v[3:], np.float32), v[0], bool(v[1]), bool(v[2]), {}


def InProcess(name, seed):
    """adapref's env in this process (the Python package), as SB3 gets any gymnasium env."""
    from adapref.envs import LocomotionEnv

    env = LocomotionEnv(name)
    env.reset(seed=seed)
    return env


class Evaluate(BaseCallback):
    def __init__(self, env, every, episodes):
        super().__init__()
        self.env, self.every, self.episodes, self.rows = env, every, episodes, []

    def _on_step(self):
        if self.every and self.num_timesteps % self.every == 0:
            r, l = evaluate_policy(self.model, self.env, n_eval_episodes=self.episodes, deterministic=True,
                                   return_episode_rewards=True)
            self.rows.append({"timesteps": self.num_timesteps, "mean_return": float(np.mean(r)),
                              "std_return": float(np.std(r)), "mean_length": float(np.mean(l))})
            print(self.rows[-1], flush=True)
        return True


class Rollouts(BaseCallback):
    """The policy's action std and the training episodes' mean length after every rollout."""

    def __init__(self):
        super().__init__()
        self.rows = []

    def _on_step(self):
        return True

    def _on_rollout_end(self):
        lens = [e["l"] for e in self.model.ep_info_buffer]
        self.rows.append({"timesteps": self.num_timesteps,
                          "std": float(torch.exp(self.model.policy.log_std).mean()),
                          "ep_len_mean": float(np.mean(lens)) if lens else float("nan")})


def main():
    name, seed, steps, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    every = int(sys.argv[5]) if len(sys.argv) > 5 else 10_000
    episodes = int(sys.argv[6]) if len(sys.argv) > 6 else 20
    final = int(sys.argv[7]) if len(sys.argv) > 7 else 0
    torch.set_num_threads(1)
    engines = {"adapref": AdaprefAdapter, "inprocess": InProcess, "pybullet": Adapter}
    engine = os.environ.get("ENGINE", "pybullet")
    if engine not in engines:
        sys.exit(f"ENGINE={engine!r}: expected one of {', '.join(engines)}")
    make = engines[engine]
    env, eval_env = make(name, seed), make(name, seed + 1000)
    model = PPO("MlpPolicy", env, device="cpu", seed=seed, verbose=0)
    cb, rollouts = Evaluate(eval_env, every, episodes), Rollouts()
    t = time.perf_counter()
    model.learn(total_timesteps=steps, callback=[cb, rollouts])
    dt = time.perf_counter() - t
    engine = {"adapref": "adapref env-server", "inprocess": "adapref in-process (Python package)",
              "pybullet": "pybullet 3.2.7"}[engine]
    res = {"env": name, "seed": seed, "timesteps": steps, "evaluations": cb.rows, "seconds": dt,
           "timesteps_per_second": steps / dt, "stack": f"SB3 {sb3.__version__}, gymnasium {gymnasium.__version__}, " + engine,
           "torch": torch.__version__, "rollouts": rollouts.rows}
    if make is AdaprefAdapter:
        res["sim"] = sim()
    if final:
        r, l = evaluate_policy(model, make(name, seed + 2000), n_eval_episodes=final, deterministic=True,
                               return_episode_rewards=True)
        res["final"] = {"returns": [float(x) for x in r], "lengths": [int(x) for x in l],
                        "mean_return": float(np.mean(r))}
    weights = out.removesuffix(".json") + ".policy.pt"
    torch.save(model.policy.state_dict(), weights + ".tmp")
    os.replace(weights + ".tmp", weights)
    write_json(out, res)


def write_json(path, value):
    """Writes `value` to `path` atomically: a half-written file never takes the name."""
    with open(path + ".tmp", "w") as f:
        json.dump(value, f, indent=1)
    os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
