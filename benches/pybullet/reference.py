"""PyBullet 3.2.7 as the reference for adapref's robots (issue 12). Optional: never needed by
`cargo test`, which reads only the fixtures this script writes.

    python3 -m venv /tmp/pyb && /tmp/pyb/bin/pip install "pybullet==3.2.7" "gym==0.26.2" "numpy<2"
    cd benches/pybullet
    /tmp/pyb/bin/python reference.py facts      # tests/fixtures/pybullet_<env>.json
    /tmp/pyb/bin/python reference.py rollouts   # tests/fixtures/pybullet_<env>_rollouts.json
                                                # + tests/fixtures/actions_<env>.csv

`facts`: every link's mass, inertia diagonal, centre-of-mass offset (getDynamicsInfo), friction and
restitution, every joint's axis, limits and torque, every entry of `robot.parts` with its world
position when all actuated joints are at 0, the floor, the initial torso z and the engine settings.

`rollouts` (one env object per policy, continuing across resets as gym does):
  zero    - zero torque, one episode for each of the seeds 0..9
  random  - uniform actions in [-1, 1] (numpy default_rng(0)) until >= 200 episodes and >= 20k
            steps; per-episode length, return and torso x displacement, mean reward terms
  replay  - the committed action file actions_<env>.csv (uniform, default_rng(12345), 3000 rows)
            from seed 0: the joint angles drawn at each reset, the first 50 observations and
            reward terms of the first episode, per-episode length, return and displacement
"""

import json
import os
import sys

import numpy as np

import pyb

FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "fixtures")
ENVS = ["half-cheetah", "ant", "hopper"]
# btMultiBody.cpp: every multibody starts with m_linearDamping = m_angularDamping = 0.04, applied
# as m*v*(k + k*|v|) and I*w*(k + k*|w|); pybullet exposes no getter for it.
BULLET_DAMPING = 0.04


def write(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def facts(name):
    env = pyb.make(name, 0)
    env.reset()
    robot, p = env.robot, env.robot._p
    body = robot.objects[0]
    links = []
    for j in range(-1, p.getNumJoints(body)):
        d = p.getDynamicsInfo(body, j)
        entry = {
            "index": j,
            "mass": d[0],
            "lateral_friction": d[1],
            "inertia_diagonal": list(d[2]),
            "com_offset": list(d[3]),
            "inertia_orientation": list(d[4]),
            "restitution": d[5],
        }
        if j >= 0:
            info = p.getJointInfo(body, j)
            entry.update(
                {
                    "link": info[12].decode(),
                    "joint": info[1].decode(),
                    "joint_type": {0: "revolute", 1: "prismatic", 4: "fixed"}[info[2]],
                    "joint_limits": [info[8], info[9]],
                    "joint_axis": list(info[13]),
                    "parent_frame_pos": list(info[14]),
                    "parent_index": info[16],
                }
            )
        else:
            entry["link"] = "base"
        links.append(entry)
    joints = [
        {
            "name": j.joint_name,
            "lower": j.lowerLimit,
            "upper": j.upperLimit,
            "power_coef": j.power_coef,
            "max_torque": robot.power * j.power_coef,
        }
        for j in robot.ordered_joints
    ]
    initial_z = float(robot.body_xyz[2])
    for j in robot.ordered_joints:
        j.reset_current_position(0.0, 0.0)
    parts = [{"name": k, "link": v.bodyPartIndex, "position": [float(x) for x in v.current_position()]}
             for k, v in robot.parts.items()]
    floor = env.stadium_scene.ground_plane_mjcf[0]
    fd = p.getDynamicsInfo(floor, -1)
    out = {
        "env": name,
        "pybullet": "3.2.7",
        "class": type(env).__name__,
        "links": links,
        "joints": joints,
        "parts_at_zero_angles": parts,
        "floor": {"lateral_friction": fd[1], "restitution": fd[5]},
        "friction_combine": "multiply",
        "total_mass": sum(l["mass"] for l in links),
        "initial_torso_z": initial_z,
        "power": robot.power,
        "foot_list": list(robot.foot_list),
        "engine": p.getPhysicsEngineParameters(),
        "damping": {"linear": BULLET_DAMPING, "angular": BULLET_DAMPING, "source": "btMultiBody.cpp defaults"},
    }
    write(os.path.join(FIXTURES, f"pybullet_{name}.json"), out)
    print(name, "parts", len(parts), "total mass %.4f" % out["total_mass"])


def torso_x(env):
    return float(env.robot.body_real_xyz[0])


class Episodes:
    """Per-episode length, return, torso x displacement and reward-term sums."""

    def __init__(self):
        self.lengths, self.returns, self.dx = [], [], []
        self.terms = np.zeros(5)
        self.steps = 0
        self.ret, self.len = 0.0, 0

    def start(self, env):
        self.x0 = torso_x(env)

    def add(self, env, reward, done):
        self.terms += np.array(env.rewards)
        self.steps += 1
        self.ret += reward
        self.len += 1
        if done or self.len >= pyb.MAX_STEPS:
            self.lengths.append(self.len)
            self.returns.append(self.ret)
            self.dx.append(torso_x(env) - self.x0)
            self.ret, self.len = 0.0, 0
            return True
        return False

    def summary(self):
        t = self.terms / max(self.steps, 1)
        return {
            "episode_lengths": self.lengths,
            "episode_returns": self.returns,
            "episode_dx": self.dx,
            "steps": self.steps,
            "mean_terms": {"alive": t[0], "progress": t[1], "electricity": t[2], "joints_at_limit": t[3]},
        }


def reset_angles(env):
    return [float(j.get_position()) for j in env.robot.ordered_joints]


def rollouts(name):
    act_dim = pyb.make(name).robot.action_space.shape[0]
    zero = []
    for seed in range(10):
        env = pyb.make(name, seed)
        env.reset()
        ep = Episodes()
        ep.start(env)
        z = []
        while True:
            _, r, d, _ = env.step(np.zeros(act_dim))
            z.append(float(env.robot.body_xyz[2]))
            if ep.add(env, r, d):
                break
        s = ep.summary()
        zero.append({"seed": seed, "length": s["episode_lengths"][0], "return": s["episode_returns"][0],
                     "dx": s["episode_dx"][0], "final_torso_z": z[-1], "mean_terms": s["mean_terms"]})
    env = pyb.make(name, 0)
    env.reset()
    rng = np.random.default_rng(0)
    ep = Episodes()
    ep.start(env)
    while len(ep.lengths) < 200 or ep.steps < 20000:
        _, r, d, _ = env.step(rng.uniform(-1, 1, act_dim))
        if ep.add(env, r, d):
            env.reset()
            ep.start(env)
    random = ep.summary()
    acts = np.random.default_rng(12345).uniform(-1, 1, (3000, act_dim))
    np.savetxt(os.path.join(FIXTURES, f"actions_{name}.csv"), acts, delimiter=",", fmt="%.9f")
    acts = np.loadtxt(os.path.join(FIXTURES, f"actions_{name}.csv"), delimiter=",", ndmin=2)
    env = pyb.make(name, 0)
    obs = [env.reset().tolist()]
    angles = [reset_angles(env)]
    ep = Episodes()
    ep.start(env)
    terms = []
    for a in acts:
        o, r, d, _ = env.step(a)
        if len(ep.lengths) == 0 and len(obs) <= 50:
            obs.append(o.tolist())
            terms.append(list(env.rewards[:4]))
        if ep.add(env, r, d):
            env.reset()
            angles.append(reset_angles(env))
            ep.start(env)
    replay = ep.summary()
    replay.update({"reset_angles": angles, "first_observations": obs, "first_terms": terms,
                   "actions": f"actions_{name}.csv"})
    out = {"env": name, "pybullet": "3.2.7", "zero": zero, "random": random, "replay": replay}
    write(os.path.join(FIXTURES, f"pybullet_{name}_rollouts.json"), out)
    lens = random["episode_lengths"]
    print(name, "zero len", [z["length"] for z in zero], "random: %d episodes, mean length %.1f, return %.1f"
          % (len(lens), np.mean(lens), np.mean(random["episode_returns"])), random["mean_terms"])


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "facts"
    names = sys.argv[2:] or ENVS
    for n in names:
        {"facts": facts, "rollouts": rollouts}[what](n)
