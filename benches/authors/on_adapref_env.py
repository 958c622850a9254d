"""Run the authors' unchanged `train_rlhf.py` with its Bullet env id bound to adapref's robot.

    python on_adapref_env.py CODE/train_rlhf.py --env_id HalfCheetahBulletEnv-v0 ...

`run_authors.py --env adapref` calls this instead of `train_rlhf.py`; nothing else changes. The
authors' script calls `gym.make(env_id, apply_api_compatibility=True)` on a PyBullet env, which
speaks gym's old API (`reset() -> obs`, `step() -> (obs, reward, done, info)`) and is wrapped by
gym in `EnvCompatibility` and a `TimeLimit` of the registered length. Here the same id is
registered again, after `pybullet_envs` has registered it, to `AdaprefEnv`: the same old API over
one `adapref env-server` subprocess (the binary in $ADAPREF, the model in $ADAPREF_SIM), with the
same episode length. So the learner, the reward model, the shared evaluation env and every
wrapper are the authors'; only the simulator is ours. That is the swap which tells a difference
of simulator from a difference of learner and loop.
"""
import os
import runpy
import subprocess
import sys

import gym
import numpy as np
import rl_zoo3.gym_patches  # noqa: F401  (imported before pybullet_envs, as train_rlhf.py does)
import pybullet_envs  # noqa: F401  (registers the Bullet ids, rebound below)

TASKS = {"HalfCheetahBulletEnv-v0": ("half-cheetah", 6), "AntBulletEnv-v0": ("ant", 8),
         "HopperBulletEnv-v0": ("hopper", 3)}


class AdaprefEnv(gym.Env):
    """adapref's robot behind gym's old API, as the PyBullet envs present themselves."""

    metadata = {"render.modes": []}

    def __init__(self, task, act_dim):
        exe = os.environ.get("ADAPREF", "adapref")
        cmd = [exe, "env-server", "--name", task]
        if os.environ.get("ADAPREF_SIM"):
            cmd += ["--sim", os.environ["ADAPREF_SIM"]]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        self.next_seed = None
        obs = self._call("reset 0")
        self.action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (len(obs),), np.float32)

    def _call(self, line):
        self.proc.stdin.write(line + "\n")
        reply = self.proc.stdout.readline()
        if not reply:
            raise RuntimeError(f"adapref env-server ended on {line.split()[0]!r} (exit {self.proc.poll()})")
        return [float(x) for x in reply.split()]

    def seed(self, seed=None):
        self.next_seed = seed
        return [seed]

    def reset(self):
        line = "reset" if self.next_seed is None else "reset %d" % self.next_seed
        self.next_seed = None
        return np.asarray(self._call(line), np.float32)

    def step(self, action):
        v = self._call("step " + " ".join(repr(float(a)) for a in np.asarray(action).ravel()))
        # A truncation is the TimeLimit's to report, as for the Bullet envs (same length).
        return np.asarray(v[3:], np.float32), v[0], bool(v[1]), {}

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait()


def rebind(env_id):
    spec = gym.envs.registry[env_id]
    task, act_dim = TASKS[env_id]
    del gym.envs.registry[env_id]
    gym.register(id=env_id, entry_point=AdaprefEnv, max_episode_steps=spec.max_episode_steps,
                 kwargs={"task": task, "act_dim": act_dim})


def main():
    if len(sys.argv) < 2 or not sys.argv[1].endswith("train_rlhf.py"):
        sys.exit("usage: on_adapref_env.py CODE/train_rlhf.py --env_id ID [the script's arguments]")
    script, args = sys.argv[1], sys.argv[2:]
    env_id = args[args.index("--env_id") + 1] if "--env_id" in args else "AntBulletEnv-v0"
    if env_id not in TASKS:
        sys.exit(f"--env_id {env_id!r}: expected one of {sorted(TASKS)}")
    rebind(env_id)
    sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
    sys.argv = [script] + args
    runpy.run_path(script, run_name="__main__")


if __name__ == "__main__":
    main()
