"""Are adapref's rollout actions draws of SB3's policy distribution? (issue 31: the collection
loop beyond the update.) Loads a dump of `cargo run --release --example ppo_update_dump` (the
initial policy and one rollout of it), puts the initial weights into SB3 2.3.2's MlpPolicy, and
standardises each action by SB3's mean and std for its observation: the z-scores of a correct
sampler are N(0, 1) per action dimension (mean within ~3/sqrt(n), variance within
~3*sqrt(2/n) of 1). Also prints, at each time-limit truncation, adapref's bootstrap value
V(s_T) beside SB3's values of the last two observations, for scale.

    cargo run --release --example ppo_update_dump -- half-cheetah 10 64 0 /tmp/hc64.json
    python benches/sb3/sampler_check.py /tmp/hc64.json
"""
import json
import sys

import numpy as np
import torch as th
from stable_baselines3 import PPO

import ppo_update_check as check


def main(path):
    d = json.load(open(path))
    od, ad = d["obs_dim"], d["act_dim"]
    model = PPO("MlpPolicy", check.Dummy(od, ad), device="cpu", seed=0)
    check.load(model.policy, d["init"])
    obs = th.tensor(np.asarray(d["obs"], np.float32).reshape(-1, od))
    act = np.asarray(d["actions"], np.float64).reshape(-1, ad)
    with th.no_grad():
        dist = model.policy.get_distribution(obs).distribution
        mu, sd = dist.mean.numpy(), dist.stddev.numpy()
        v = model.policy.predict_values(obs).numpy().ravel()
    z = (act - mu) / sd
    n = len(z)
    print(json.dumps({
        "env": d["config"]["env"], "n": n,
        "z_mean": z.mean(0).round(4).tolist(), "z_var": z.var(0).round(4).tolist(),
        "mean_bound": round(3 / np.sqrt(n), 4), "var_bound": round(3 * np.sqrt(2 / n), 4),
        "ok": bool(np.all(np.abs(z.mean(0)) < 3 / np.sqrt(n)) and np.all(np.abs(z.var(0) - 1) < 3 * np.sqrt(2 / n))),
        "truncations": [{"t": i, "adapref_v_sT": round(t, 4), "sb3_v_t": round(float(v[i]), 4),
                         "sb3_v_t_minus_1": round(float(v[i - 1]), 4)}
                        for i, t in enumerate(d["truncation_values"]) if t is not None],
    }, indent=1))


if __name__ == "__main__":
    main(sys.argv[1])
