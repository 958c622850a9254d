"""An SB3 MlpPolicy's weights (the `.policy.pt` state dict that benches/pybullet/sb3_pybullet.py
writes) in adapref's `policy.json` layout, so adapref's own tools can run it, e.g.
`cargo run --release --example physics_sensitivity -- ant OUT.json 5`. TEMPLATE is any adapref
`policy.json` of the same task and widths (it gives the layout's offsets). Optional.

    python policy_to_adapref.py IN.policy.pt TEMPLATE.json OUT.json
"""
import json
import os
import sys

import torch as th
from stable_baselines3 import PPO

from ppo_update_check import Dummy, to_adapref


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    weights, template_path, out = sys.argv[1:]
    with open(template_path) as f:
        template = json.load(f)
    first = template["actor"]["layers"][0]
    obs_dim, act_dim = first["fan_in"], template["actor"]["layers"][-1]["fan_out"]
    model = PPO("MlpPolicy", Dummy(obs_dim, act_dim), device="cpu", seed=0, verbose=0)
    model.policy.load_state_dict(th.load(weights))
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(to_adapref(model.policy, template), f)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
