"""The cheetah holding a pose under a constant action, on PyBullet's robot and on adapref's.

    ~/.venvs/authors/bin/python benches/authors/hold_pose.py [--steps 300] [--seeds 5] \
        [--action NAME=a1,...,a6 ...]

`contact_shares.py` found gaits learned on our robot that fold the front leg back and, at nearly
the same joint angles, sit lower on PyBullet with the front shin on the floor. This asks the same
without a policy: from each reset (seeds 0..SEEDS-1) the robot gets one constant action (order
bthigh, bshin, bfoot, fthigh, fshin, ffoot, in [-1, 1]) for STEPS steps, and over the last third
of them it reports the median torso height (observation entry 0, z − z0), the median front shin
and foot angles, the share of steps each part touches the floor, and the alive term's +1 share,
for each robot, and ours − PyBullet. The robots go through the authors' env stack as in
`same_policy_rollouts.py` (adapref's through `adapref env-server`: binary $ADAPREF, model
$ADAPREF_SIM), each engine in its own process. Deterministic; optional, never needed by tests.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from contact_shares import JOINTS, levels  # noqa: E402

POSES = {
    "rest": [0, 0, 0, 0, 0, 0],
    "front shin folded": [0, 0, 0, 0, -1, 0],
    "front leg folded": [0, 0, 0, 0, -1, -1],
    "front leg folded, thigh forward": [0, 0, 0, 1, -1, -1],
    "front leg folded, back leg pushing": [-1, 1, 1, 0, -1, -1],
}


def hold(engine, poses, steps, seeds):
    """Per pose: the levels over the last third of `steps`, pooled over the seeds."""
    import gym
    import rl_zoo3.gym_patches  # noqa: F401
    import pybullet_envs  # noqa: F401
    from on_adapref_env import rebind
    from same_policy_rollouts import terms
    env_id = "HalfCheetahBulletEnv-v0"
    if engine == "adapref":
        rebind(env_id)
    env = gym.make(env_id, apply_api_compatibility=True)
    out = {}
    for name, a in poses.items():
        obs_kept, alive = [], []
        for seed in range(seeds):
            obs, _ = env.reset(seed=seed)
            for t in range(steps):
                obs, _, _, _, _ = env.step(np.asarray(a, np.float32))
                if t >= steps - steps // 3:
                    obs_kept.append(obs)
                    alive.append(terms(env, engine)[0])
        out[name] = levels(obs_kept, alive)
    env.close()
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--steps", type=int, default=300, help="steps each pose is held (default 300)")
    p.add_argument("--seeds", type=int, default=5, help="resets per pose, seeds 0..N-1 (default 5)")
    p.add_argument("--action", action="append", default=[], metavar="NAME=a1,...,a6",
                   help="a further pose: six actions in [-1, 1]")
    p.add_argument("--engine", choices=["pybullet", "adapref"], help=argparse.SUPPRESS)  # the child process
    p.add_argument("--json", help=argparse.SUPPRESS)  # where the child writes (PyBullet prints to stdout)
    args = p.parse_args()
    if args.steps < 3 or args.seeds < 1:
        sys.exit(f"--steps {args.steps} / --seeds {args.seeds}: expected at least 3 steps and 1 seed")
    poses = dict(POSES)
    for spec in args.action:
        name, _, vals = spec.partition("=")
        try:
            a = [float(x) for x in vals.split(",")]
        except ValueError:
            a = []
        if not name or len(a) != 6 or any(abs(x) > 1 for x in a):
            sys.exit(f"--action {spec!r}: expected NAME=a1,...,a6 with six numbers in [-1, 1]")
        poses[name] = a
    if args.engine:
        with open(args.json, "w") as f:
            json.dump(hold(args.engine, poses, args.steps, args.seeds), f)
        return
    got = {}
    with tempfile.TemporaryDirectory() as tmp:
        for engine in ("pybullet", "adapref"):
            path = os.path.join(tmp, engine + ".json")
            cmd = [sys.executable, os.path.abspath(__file__), "--engine", engine, "--json", path, "--steps",
                   str(args.steps), "--seeds", str(args.seeds)] + [x for s in args.action for x in ("--action", s)]
            run = subprocess.run(cmd, capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"{engine}: the pose run failed:\n{run.stderr[-2000:]}")
            got[engine] = json.load(open(path))
    cols = ["torso z"] + list(JOINTS) + ["ffoot", "fshin", "thigh or shin", "alive +1"]
    print(f"Held {args.steps} steps from {args.seeds} resets; levels over the last {args.steps // 3} steps "
          "(PyBullet / ours, ours − PyBullet):\n")
    print("| pose | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for name in poses:
        b, a = got["pybullet"][name], got["adapref"][name]
        print(f"| {name} | " + " | ".join(f"{b[c]:+.3f} / {a[c]:+.3f} ({a[c] - b[c]:+.3f})" for c in cols) + " |")


if __name__ == "__main__":
    main()
