"""One trained policy's rollouts on PyBullet's robot and on adapref's, recorded step by step.

    python same_policy_rollouts.py --policy best_model.zip --engine pybullet|adapref \
        --task half-cheetah --steps 102400 --seed 0 --out ROLLOUTS.parquet

The swap (`run_authors.py --env adapref`) found the authors' reward model less accurate on our
robot than on PyBullet, with the learner and the loop the same. But there each simulator also
trained its own policy, so the data differed twice: in the simulator, and in the gait PPO found
on it. This records the data with the policy held fixed: one saved policy (the `best_model.zip`
the authors' `EvalCallback` keeps, from either simulator) acting on both robots, its actions
sampled from its Gaussian as PPO collects them (the reward model's input is the sampled,
unclipped action; the env gets it clipped to [-1, 1]). `adapref rm-probe` then trains the reward
model on each recording (`adapref::experiments::same_policy`).

Both robots go through the authors' own env stack: `gym.make(ID, apply_api_compatibility=True)`
as `train_rlhf.py` calls it, PyBullet's envs registered by `pybullet_envs`, adapref's by
`on_adapref_env.rebind` (`adapref env-server`: binary $ADAPREF, model $ADAPREF_SIM). Episodes
reset with seeds SEED, SEED + 1, ... The reward terms are PyBullet's `env.rewards` and
env-server's `terms` reply.

Writes OUT (parquet, atomically): per step `obs_i`, `act_i`, `reward`, `terminated`, `truncated`,
`alive`, `progress`, `electricity`, `joints_at_limit`; the file's metadata key `adapref` holds the
policy, engine, task, seed, command and package versions. Runs in the authors' venv
(`../shared/peers/authors-robotic-code.md`); optional, never needed by the tests.
"""
import argparse
import json
import os
import sys
from importlib.metadata import version

import gym
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import rl_zoo3.gym_patches  # noqa: F401  (before pybullet_envs, as train_rlhf.py imports them)
import pybullet_envs  # noqa: F401
import torch
from stable_baselines3 import PPO

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from on_adapref_env import TASKS, rebind  # noqa: E402

IDS = {task: env_id for env_id, (task, _) in TASKS.items()}


def terms(env, engine):
    """The last step's (alive, progress, electricity, joints_at_limit)."""
    inner = env.unwrapped.env  # gym's EnvCompatibility around the old-API env
    if engine == "adapref":
        return inner._call("terms")
    return [float(x) for x in inner.rewards[:4]]


def record(policy, env, engine, steps, seed):
    obs, _ = env.reset(seed=seed)
    episode = 0
    cols = {k: [] for k in ("obs", "act", "reward", "terminated", "truncated", "terms")}
    for t in range(steps):
        if t % 2048 == 0:
            print(f"\r{engine}: {t}/{steps} steps", end="", file=sys.stderr, flush=True)
        with torch.no_grad():
            a = policy.get_distribution(torch.as_tensor(obs[None], dtype=torch.float32)).sample()[0].numpy()
        nxt, r, terminated, truncated, _ = env.step(np.clip(a, -1.0, 1.0))
        cols["obs"].append(np.asarray(obs, np.float32))
        cols["act"].append(a.astype(np.float32))
        cols["reward"].append(float(r))
        cols["terminated"].append(bool(terminated))
        cols["truncated"].append(bool(truncated))
        cols["terms"].append(terms(env, engine))
        obs = nxt
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    print(file=sys.stderr)
    return cols


def write(cols, path, meta):
    obs, act, t = np.stack(cols["obs"]), np.stack(cols["act"]), np.asarray(cols["terms"])
    table = {f"obs_{i}": obs[:, i] for i in range(obs.shape[1])}
    table.update({f"act_{i}": act[:, i] for i in range(act.shape[1])})
    table.update(reward=np.asarray(cols["reward"]), terminated=np.asarray(cols["terminated"]),
                 truncated=np.asarray(cols["truncated"]))
    table.update({name: t[:, i] for i, name in enumerate(("alive", "progress", "electricity", "joints_at_limit"))})
    tab = pa.table(table)
    tab = tab.replace_schema_metadata({b"adapref": json.dumps(meta).encode()})
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    pq.write_table(tab, path + ".tmp")
    os.replace(path + ".tmp", path)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", required=True,
                   help="a saved SB3 PPO policy (the authors' best_model.zip), or init:N for an untrained one: "
                        "SB3's PPO MlpPolicy as initialised with seed N (the gait of a run's first rollout)")
    p.add_argument("--engine", required=True, choices=["pybullet", "adapref"], help="the robot it acts on")
    p.add_argument("--task", default="half-cheetah", choices=sorted(IDS))
    p.add_argument("--steps", type=int, default=102400, help="steps to record (default 50 rollouts of 2048)")
    p.add_argument("--seed", type=int, default=0, help="torch's sampling seed and the first reset seed")
    p.add_argument("--out", required=True, help="the parquet file to write")
    args = p.parse_args()
    if args.steps <= 0:
        sys.exit(f"--steps {args.steps}: expected a positive number of steps")
    init_seed = None
    if args.policy.startswith("init:"):
        try:
            init_seed = int(args.policy[len("init:"):])
        except ValueError:
            sys.exit(f"--policy {args.policy}: expected init:N with N an integer seed")
    elif not os.path.isfile(args.policy):
        sys.exit(f"--policy {args.policy}: no such file")
    env_id = IDS[args.task]
    if args.engine == "adapref":
        rebind(env_id)
    torch.manual_seed(args.seed)
    env = gym.make(env_id, apply_api_compatibility=True)
    # The saved algorithm pickles the authors' own classes (rollout buffer, reward model); only the
    # policy is needed.
    skip = {k: None for k in ("rollout_buffer_class", "reward_model", "rm_optimizer", "tau")}
    if init_seed is None:
        policy = PPO.load(args.policy, device="cpu", custom_objects=skip).policy
    else:
        policy = PPO("MlpPolicy", env, seed=init_seed, device="cpu").policy
        torch.manual_seed(args.seed)  # sampling as for a loaded policy, whatever the init consumed
    cols = record(policy, env, args.engine, args.steps, args.seed)
    env.close()
    meta = {
        "what": "one saved policy's rollouts (sampled actions) on one robot, for adapref rm-probe",
        "policy": args.policy if init_seed is not None else os.path.abspath(args.policy), "engine": args.engine, "task": args.task,
        "env_id": env_id, "steps": args.steps, "seed": args.seed,
        "sim": os.environ.get("ADAPREF_SIM", "bullet-ankles") if args.engine == "adapref" else None,
        "command": ["same_policy_rollouts.py"] + sys.argv[1:],
        "versions": {k: version(k) for k in ("pybullet", "stable-baselines3", "torch", "gym", "numpy")},
    }
    write(cols, args.out, meta)
    r = np.asarray(cols["reward"])
    alive = np.asarray(cols["terms"])[:, 0]
    print(f"{args.engine}: {args.steps} steps, mean reward {r.mean():+.3f}, alive share {np.mean(alive > 0):.3f}")


if __name__ == "__main__":
    main()
