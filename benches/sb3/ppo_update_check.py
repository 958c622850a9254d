"""One PPO update side by side with Stable-Baselines3.

Loads what `cargo run --release --example ppo_update_dump -- ENV EPOCHS BATCH SEED OUT.json`
wrote (adapref's initial policy, one rollout of it, the policy after adapref's update), puts the
same weights and rollout into SB3's PPO (same hyperparameters), runs SB3's `train()` once, and
prints how far the two updated policies are apart, next to how far each moved.

The dump carries adapref's minibatch order for every epoch; SB3's `RolloutBuffer.get` is patched
to yield its minibatches in that order instead of `np.random.permutation`'s, so with any batch
size (the default 64: 32 minibatches × 10 epochs = 320 Adam steps) the two must agree to float
rounding. A HalfCheetah rollout (1000-step episodes, never terminated) holds two time-limit
truncations, whose bootstrap `γ V(s_T)` then enters the comparison.

    cargo run --release --example ppo_update_dump -- hopper 10 64 0 /tmp/hopper64.json
    python benches/sb3/ppo_update_check.py /tmp/hopper64.json [FIXTURE.json]

With FIXTURE.json, SB3's updated policy is also written in adapref's layout, for
`tests/ppo_matches_sb3.rs`.
"""
import json
import sys

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.logger import configure


def replay_orders(buffer, orders):
    """Makes `buffer.get` yield its minibatches in `orders` (one index list per epoch), as
    SB3 2.3.2's `RolloutBuffer.get` does with its own `np.random.permutation`."""
    pending = [np.asarray(o, dtype=np.int64) for o in orders]

    def get(batch_size=None):
        assert buffer.full
        indices = pending.pop(0)
        if not buffer.generator_ready:
            for name in ["observations", "actions", "values", "log_probs", "advantages", "returns"]:
                buffer.__dict__[name] = buffer.swap_and_flatten(buffer.__dict__[name])
            buffer.generator_ready = True
        size = buffer.buffer_size * buffer.n_envs
        batch_size = size if batch_size is None else batch_size
        for start in range(0, size, batch_size):
            yield buffer._get_samples(indices[start:start + batch_size])

    buffer.get = get
    return pending


def mlp_layers(mlp):
    """adapref's Mlp as [(W[out, in], b[out])] (it stores W input-major)."""
    p = np.asarray(mlp["params"], dtype=np.float32)
    out = []
    for s in mlp["layers"]:
        w = p[s["w"]:s["w"] + s["fan_in"] * s["fan_out"]].reshape(s["fan_in"], s["fan_out"]).T
        b = p[s["b"]:s["b"] + s["fan_out"]]
        out.append((w, b))
    return out


def load(policy, ac):
    a, c = mlp_layers(ac["actor"]), mlp_layers(ac["critic"])
    pi, vf = policy.mlp_extractor.policy_net, policy.mlp_extractor.value_net
    with th.no_grad():
        for mod, (w, b) in zip([pi[0], pi[2], policy.action_net], a):
            mod.weight.copy_(th.tensor(w)); mod.bias.copy_(th.tensor(b))
        for mod, (w, b) in zip([vf[0], vf[2], policy.value_net], c):
            mod.weight.copy_(th.tensor(w)); mod.bias.copy_(th.tensor(b))
        policy.log_std.copy_(th.tensor(ac["log_std"], dtype=th.float32))


def to_adapref(policy, template):
    """SB3's weights in adapref's ActorCritic layout (`template` gives the offsets)."""
    out = json.loads(json.dumps(template))
    pi, vf = policy.mlp_extractor.policy_net, policy.mlp_extractor.value_net
    for key, mods in (("actor", [pi[0], pi[2], policy.action_net]), ("critic", [vf[0], vf[2], policy.value_net])):
        p = out[key]["params"]
        for s, m in zip(out[key]["layers"], mods):
            w = m.weight.detach().numpy().T.ravel()  # input-major
            p[s["w"]:s["w"] + w.size] = [float(x) for x in w]
            p[s["b"]:s["b"] + s["fan_out"]] = [float(x) for x in m.bias.detach().numpy()]
    out["log_std"] = [float(x) for x in policy.log_std.detach().numpy()]
    return out


def flat(policy):
    pi, vf = policy.mlp_extractor.policy_net, policy.mlp_extractor.value_net
    mods = [pi[0], pi[2], policy.action_net, vf[0], vf[2], policy.value_net]
    parts = [m.weight.detach().numpy().ravel() for m in mods] + [m.bias.detach().numpy().ravel() for m in mods]
    return np.concatenate(parts + [policy.log_std.detach().numpy()])


class Dummy(gym.Env):
    def __init__(self, obs_dim, act_dim):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)

    def reset(self, seed=None, options=None):
        return np.zeros(self.observation_space.shape, np.float32), {}

    def step(self, a):
        return np.zeros(self.observation_space.shape, np.float32), 0.0, False, False, {}


def main(path, fixture=None):
    d = json.load(open(path))
    cfg, od, ad = d["config"], d["obs_dim"], d["act_dim"]
    model = PPO("MlpPolicy", Dummy(od, ad), n_steps=2048, batch_size=cfg["batch_size"], n_epochs=cfg["n_epochs"],
                learning_rate=cfg["learning_rate"], gamma=cfg["gamma"], gae_lambda=cfg["gae_lambda"], seed=0,
                device="cpu")
    model.set_logger(configure(None, []))
    load(model.policy, d["init"])
    before = flat(model.policy)
    obs = np.asarray(d["obs"], np.float32).reshape(-1, od)
    act = np.asarray(d["actions"], np.float32).reshape(-1, ad)
    rew = np.asarray(d["rewards"], np.float64)
    dones = np.asarray(d["dones"], bool)
    trunc = d["truncation_values"]
    buf = model.rollout_buffer
    buf.reset()
    with th.no_grad():
        values, log_prob, _ = model.policy.evaluate_actions(th.tensor(obs), th.tensor(act))
        last_value = model.policy.predict_values(th.tensor(np.asarray(d["last_obs"], np.float32)[None]))
    for t in range(len(rew)):
        r = rew[t] + (cfg["gamma"] * trunc[t] if trunc[t] is not None else 0.0)
        start = True if t == 0 else bool(dones[t - 1])
        buf.add(obs[t][None], act[t][None], np.array([r]), np.array([start]), values[t:t + 1], log_prob[t:t + 1])
    buf.compute_returns_and_advantage(last_values=last_value, dones=np.array([dones[-1]]))
    left = replay_orders(buf, d["orders"])
    model.train()
    assert not left, f"SB3 ran {cfg['n_epochs'] - len(left)} epochs, adapref {cfg['n_epochs']}"
    after = flat(model.policy)
    sb3_final = to_adapref(model.policy, d["init"])
    # adapref's updated policy in SB3's layout.
    load(model.policy, d["final"])
    ours = flat(model.policy)
    moved_sb3, moved_ours = np.linalg.norm(after - before), np.linalg.norm(ours - before)
    gap = np.linalg.norm(after - ours)
    n_ls = ad
    print(json.dumps({
        "env": cfg["env"], "epochs": cfg["n_epochs"], "batch": cfg["batch_size"],
        "adam_steps": cfg["n_epochs"] * -(-len(rew) // cfg["batch_size"]),
        "truncations": sum(t is not None for t in trunc),
        "sb3_step_norm": float(moved_sb3), "adapref_step_norm": float(moved_ours),
        "gap_norm": float(gap), "gap_over_step": float(gap / max(moved_sb3, 1e-12)),
        "sb3_value_loss": float(model.logger.name_to_value.get("train/value_loss")), "adapref_value_loss": d["update"]["value_loss"],
        "sb3_policy_loss": float(model.logger.name_to_value.get("train/policy_gradient_loss")), "adapref_policy_loss": d["update"]["policy_loss"],
        "log_std_sb3": [float(x) for x in after[-n_ls:]], "log_std_adapref": [float(x) for x in ours[-n_ls:]],
        "sb3_approx_kl": float(model.logger.name_to_value.get("train/approx_kl")),
        "adapref_approx_kl": d["update"]["approx_kl"],
        "sb3_clip_fraction": float(model.logger.name_to_value.get("train/clip_fraction")),
        "adapref_clip_fraction": d["update"]["clip_fraction"],
    }, indent=1))
    if fixture:
        json.dump({
            "about": "SB3 2.3.2's PPO update of adapref's initial policy on adapref's first rollout, "
                     "minibatches in adapref's order (benches/sb3/ppo_update_check.py); tests/ppo_matches_sb3.rs",
            "config": cfg,
            "rewards_sum": float(rew.sum()),
            "first_obs": d["obs"][:od],
            "step_norm": float(moved_sb3),
            "sb3_final": sb3_final,
        }, open(fixture, "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
