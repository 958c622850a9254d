"""Trained policies on both simulators: each POLICY evaluated deterministically on PyBullet 3.2.7's
env and on adapref's (through `adapref env-server`), to tell a simulator difference that shows at
the learned gait (a policy scores differently on the two) from one in what PPO learns on each (it
scores alike). Used to place Ant's plateau (benches/learning_parity.sh ant-placement). Optional.

    ADAPREF=path/to/adapref python cross_eval.py TASK EPISODES OUT.json POLICY...

POLICY is an adapref run's `policy.json` (adapref's ActorCritic, from `adapref ppo --out DIR`) or
the `.policy.pt` that sb3_pybullet.py writes beside its result. Both go into SB3's MlpPolicy (the
same 64-64 tanh networks), whose deterministic action is the Gaussian's mean clipped to [-1, 1],
as both learners evaluate. Each env is made with reset seed 3000, so every policy meets the same
episodes on a given simulator.

ENGINES (default "pybullet,adapref") picks the simulators; "pybullet-N" is PyBullet integrating
each env step in N substeps instead of its 4 (the same 0.0165 s step, `numSubSteps` N), the
control for how much of a policy's return rests on the integration itself (adapref's side of that
control is `cargo run --release --example physics_sensitivity`). "pybullet-unit-ankles" (Ant only)
is PyBullet's Ant with its ankle axes `(±1, 1, 0)` normalised in a copy of `ant.xml` and the ankle
torques halved: the same motor response on consistent kinematics, which is what adapref's first
model (`motor-only-ankles`) simulated; a gait that loses its return there rests on Bullet's
unnormalised axes.

Writes OUT.json: {"task", "episodes", "seed", "rows": [{"policy", "engine", "returns",
"lengths", "mean_return"}], "sim" (adapref's simulator model, SIM or the current one),
"versions"}.
"""

import json
import os
import sys
from importlib.metadata import version

import gymnasium
import stable_baselines3 as sb3
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.evaluation import evaluate_policy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "sb3"))
from ppo_update_check import load  # noqa: E402  (adapref's layout into SB3's policy)
from sb3_pybullet import Adapter, AdaprefAdapter, sim, write_json  # noqa: E402

SEED = 3000


def unit_ankles_xml():
    """A copy of PyBullet's ant.xml with the ankle axes normalised (in a temporary folder)."""
    import tempfile

    import pybullet_data

    with open(os.path.join(pybullet_data.getDataPath(), "mjcf", "ant.xml")) as f:
        text = f.read()
    r = "0.7071067811865476"
    text = text.replace('axis="-1 1 0"', f'axis="-{r} {r} 0"').replace('axis="1 1 0"', f'axis="{r} {r} 0"')
    path = os.path.join(tempfile.mkdtemp(), "ant_unit_ankles.xml")
    with open(path, "w") as f:
        f.write(text)
    return path


def make_env(engine, task):
    """The named simulator's env ("pybullet", "pybullet-N", "pybullet-unit-ankles" or "adapref")."""
    if engine == "adapref":
        return AdaprefAdapter(task, SEED)
    if engine == "pybullet-unit-ankles":
        if task != "ant":
            sys.exit(f"engine {engine!r} is the Ant's only, not {task!r}'s")
        env = Adapter(task, SEED)
        env.env.robot.model_xml = unit_ankles_xml()  # an absolute path: loadMJCF joins it as is
        env.env.reset()  # loads the model and builds the joints
        for j in env.env.robot.ordered_joints:
            if j.joint_name.startswith("ankle"):
                j.power_coef /= 2.0  # |axis|² = 2: the motor response of the unnormalised axis
        env.env.seed(SEED)
        return env
    name, _, substeps = engine.partition("-")
    if name != "pybullet" or (substeps and not substeps.isdigit()):
        sys.exit(f"engine {engine!r}: expected pybullet, pybullet-N, pybullet-unit-ankles or adapref")
    env = Adapter(task, SEED)
    if substeps:
        env.env.reset()  # builds the scene, whose world every reset re-applies
        world = env.env.scene.cpp_world
        world.timestep, world.frame_skip = world.timestep * world.frame_skip / int(substeps), int(substeps)
        world.clean_everything()
        env.env.seed(SEED)
    return env


def model_for(path, env):
    """SB3's PPO on `env` holding the weights at `path`."""
    model = PPO("MlpPolicy", env, device="cpu", seed=0, verbose=0)
    if path.endswith(".json"):
        with open(path) as f:
            load(model.policy, json.load(f))
    else:
        model.policy.load_state_dict(torch.load(path))
    return model


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    task, episodes, out, paths = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
    torch.set_num_threads(1)
    engines = os.environ.get("ENGINES", "pybullet,adapref").split(",")
    rows = []
    for path in paths:
        for engine in engines:
            env = make_env(engine, task)
            r, l = evaluate_policy(model_for(path, env), env, n_eval_episodes=episodes, deterministic=True,
                                   return_episode_rewards=True)
            rows.append({"policy": path, "engine": engine, "returns": [float(x) for x in r],
                         "lengths": [int(x) for x in l], "mean_return": sum(r) / len(r)})
            print(f"{path} on {engine}: {rows[-1]['mean_return']:.0f}", flush=True)
            if engine == "adapref":
                env.proc.stdin.close()
                env.proc.wait()
    res = {"task": task, "episodes": episodes, "seed": SEED, "rows": rows, "sim": sim(),
           "versions": {"stable-baselines3": sb3.__version__, "gymnasium": gymnasium.__version__,
                        "pybullet": version("pybullet"), "torch": torch.__version__}}
    write_json(out, res)


if __name__ == "__main__":
    main()
