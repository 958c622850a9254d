"""The gymnasium envs: gymnasium's own checker, the same episodes as `adapref env` under one
action file, the vector env against single envs, rendering, and clear errors on bad input."""

import json

import gymnasium as gym
import numpy as np
import pytest

import adapref
from adapref.envs import ENV_IDS, TERMS, LocomotionEnv, LocomotionVectorEnv, _GYMNASIUM_1

TASKS = list(ENV_IDS.values())
DIMS = {"half-cheetah": (26, 6), "ant": (28, 8), "hopper": (15, 3)}


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_check_env_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    assert env.spec.max_episode_steps == 1000


@pytest.mark.parametrize("task", TASKS)
def test_spaces_are_pybullets(task):
    env = LocomotionEnv(task)
    obs_dim, act_dim = DIMS[task]
    assert env.observation_space == gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (obs_dim,) and np.all(np.abs(obs) <= 5)


def replay(task, actions, seed, sim=None):
    """The CLI's report of `adapref env --actions`: reset(seed), then reset() after every episode."""
    env = LocomotionEnv(task, sim=sim)
    env.reset(seed=seed)
    returns, lengths, ret, n, ends = [], [], 0.0, 0, {"terminated": 0, "truncated": 0}
    sums = dict.fromkeys(TERMS, 0.0)
    for a in actions:
        _, r, terminated, truncated, info = env.step(a)
        for k in TERMS:
            sums[k] += info[k]
        ret += r
        n += 1
        if terminated or truncated:
            returns.append(ret)
            lengths.append(n)
            ends["terminated" if terminated else "truncated"] += 1
            ret, n = 0.0, 0
            env.reset()
    means = {k: v / len(actions) for k, v in sums.items()}
    return returns, lengths, ends, means


@pytest.mark.parametrize("task", TASKS)
def test_an_action_file_gives_the_clis_episodes_exactly(task, cli, tmp_path):
    rng = np.random.default_rng(11)
    act_dim = DIMS[task][1]
    # Large actions make Ant and Hopper fall (terminations); 2,300 steps cross HalfCheetah's
    # time limit twice (truncations).
    actions = rng.uniform(-1.5, 1.5, size=(2300, act_dim))
    path = tmp_path / "actions.csv"
    path.write_text("\n".join(",".join(repr(float(x)) for x in row) for row in actions) + "\n")
    report = json.loads(cli("env", "--name", task, "--actions", str(path), "--format", "json", "--seed", "7"))
    returns, lengths, ends, means = replay(task, actions, seed=7)
    assert report["episodes"] == len(returns) >= 2
    assert report["episode_returns"] == returns
    assert report["episode_lengths"] == lengths
    assert (report["terminated"], report["truncated"]) == (ends["terminated"], ends["truncated"])
    assert report["reward_terms"] == means


def test_the_first_simulator_model_gives_the_clis_first_model_episodes_and_differs_on_the_ant(cli, tmp_path):
    # Large actions make the Ant fall within a few hundred steps, so several episodes are compared.
    actions = np.random.default_rng(3).uniform(-1.5, 1.5, size=(1500, 8))
    path = tmp_path / "actions.csv"
    path.write_text("\n".join(",".join(repr(float(x)) for x in row) for row in actions) + "\n")
    first = "motor-only-ankles"
    report = json.loads(cli("env", "--name", "ant", "--sim", first, "--actions", str(path), "--format", "json",
                            "--seed", "0"))
    returns, lengths, _, _ = replay("ant", actions, seed=0, sim=first)
    assert LocomotionEnv("ant").sim == "bullet-ankles"
    assert gym.make("adapref/Ant-v0", sim=first).unwrapped.sim == first
    if _GYMNASIUM_1:
        # The vector env on the first model steps as single envs on it do.
        vec, one = LocomotionVectorEnv("ant", 1, sim=first), LocomotionEnv("ant", sim=first)
        vec.reset(seed=0), one.reset(seed=0)
        for a in actions[:100]:
            v_obs, v_r, v_term, _, _ = vec.step(a[None, :])
            o_obs, o_r, o_term, _, _ = one.step(a)
            assert np.array_equal(v_obs[0], o_obs) and v_r[0] == o_r
            if o_term:
                break
    assert (report["episode_returns"], report["episode_lengths"]) == (returns, lengths)
    assert replay("ant", actions, seed=0)[0] != returns, "the two models must differ on the Ant"


def test_an_unknown_simulator_model_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match="bullet-ankle.*motor-only-ankles"):
        LocomotionEnv("ant", sim="bullet-ankle")


def test_float32_actions_give_the_float64_episode():
    a64 = np.random.default_rng(0).uniform(-1, 1, size=(300, 3)).astype(np.float32).astype(np.float64)
    assert replay("hopper", a64, 1) == replay("hopper", a64.astype(np.float32), 1)


def test_reset_seeds_and_continues_the_stream():
    env = LocomotionEnv("ant")
    a, _ = env.reset(seed=5)
    b, _ = env.reset()
    c, _ = env.reset(seed=5)
    assert np.array_equal(a, c) and not np.array_equal(a, b)
    fresh = LocomotionEnv("ant")
    assert np.array_equal(fresh.reset()[0], LocomotionEnv("ant").reset(seed=0)[0])


def test_render_draws_the_robot():
    env = LocomotionEnv("hopper", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (320, 480, 3) and frame.dtype == np.uint8
    assert (frame == 255).all(axis=2).mean() > 0.5  # white background
    assert ((frame[..., 0] > 200) & (frame[..., 1] < 120)).sum() > 200  # the red robot


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(4), r"shape \(4,\); hopper expects \(3,\)"),
        (np.zeros((1, 3)), r"shape \(1, 3\)"),
        (np.array([0.0, np.nan, 0.0]), r"action\[1\] = NaN is not finite"),
        (np.array([0.0, np.inf, 0.0]), r"action\[1\] = inf is not finite"),
    ],
)
def test_bad_actions_raise_value_errors_naming_them(action, message):
    env = LocomotionEnv("hopper")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    env.step(np.zeros(3))  # the env is still usable


def test_step_after_the_episode_ends_needs_a_reset():
    env = LocomotionEnv("half-cheetah")
    env.reset(seed=0)
    for t in range(1000):
        *_, terminated, truncated, _ = env.step(np.zeros(6))
    assert truncated and not terminated
    with pytest.raises(gym.error.ResetNeeded, match="call reset before step"):
        env.step(np.zeros(6))
    env.reset()
    env.step(np.zeros(6))


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "3", True])
def test_bad_seeds_raise_value_errors(seed):
    with pytest.raises(ValueError, match=r"seed = .*expected None or an integer"):
        LocomotionEnv("hopper").reset(seed=seed)


def test_unknown_task_and_options_are_refused():
    with pytest.raises(ValueError, match="'walker' is not a task: expected one of half-cheetah, ant, hopper"):
        LocomotionEnv("walker")
    with pytest.raises(ValueError, match=r"reset options \['x'\]"):
        LocomotionEnv("ant").reset(options={"x": 1})


needs_gymnasium_1 = pytest.mark.skipif(not _GYMNASIUM_1, reason="the vector env needs gymnasium >= 1.0")


def single_env_steps(task, seeds, actions):
    """What N single envs do under gymnasium's next-step auto-reset."""
    envs = [LocomotionEnv(task) for _ in seeds]
    obs = [e.reset(seed=s)[0] for e, s in zip(envs, seeds)]
    ended = [False] * len(seeds)
    out = []
    for a in actions:
        row = []
        for i, e in enumerate(envs):
            if ended[i]:
                o, _ = e.reset()
                row.append((o, 0.0, False, False))
                ended[i] = False
            else:
                o, r, te, tr, _ = e.step(a[i])
                row.append((o, r, te, tr))
                ended[i] = te or tr
        out.append(row)
    return obs, out


@needs_gymnasium_1
@pytest.mark.parametrize("threads", [1, 2])
def test_vector_env_equals_single_envs_with_next_step_autoreset(threads):
    n, steps = 3, 400
    actions = np.random.default_rng(2).uniform(-1.5, 1.5, size=(steps, n, 3))
    first, expected = single_env_steps("hopper", [10, 11, 12], actions)
    vec = LocomotionVectorEnv("hopper", n, threads=threads)
    assert vec.threads == threads
    obs, _ = vec.reset(seed=10)
    assert np.array_equal(obs, np.stack(first))
    resets = 0
    for t in range(steps):
        obs, rewards, terminated, truncated, info = vec.step(actions[t])
        for i in range(n):
            o, r, te, tr = expected[t][i]
            assert np.array_equal(obs[i], o) and rewards[i] == r
            assert (terminated[i], truncated[i]) == (te, tr)
        assert np.allclose(sum(info[k] for k in TERMS), rewards, rtol=0, atol=1e-12)
        resets += int(terminated.sum())
    assert resets >= n  # the auto-reset path ran


@needs_gymnasium_1
def test_vector_env_refuses_bad_actions_without_stepping():
    vec = LocomotionVectorEnv("ant", 2)
    obs0, _ = vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions have shape \(2, 7\); expected \(2, 8\)"):
        vec.step(np.zeros((2, 7)))
    bad = np.zeros((2, 8))
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"actions\[1, 3\] = NaN is not finite"):
        vec.step(bad)
    with pytest.raises(ValueError, match="num_envs = 0"):
        LocomotionVectorEnv("ant", 0)
    with pytest.raises(ValueError, match="3 seeds for 2 sub-envs"):
        vec.reset(seed=[1, 2, 3])


def test_package_imports_register_the_envs():
    assert adapref.__version__
    for env_id, task in ENV_IDS.items():
        assert gym.make(env_id).unwrapped.task == task


def test_env_server_steps_equal_the_in_process_env(cli):
    """`adapref env-server` (what the SB3 runs through the pipe use) and the package step the same
    dynamics: the same rewards, flags and observations for the same actions and seed."""
    import subprocess

    actions = np.random.default_rng(5).uniform(-1.5, 1.5, size=(600, 3))
    env = LocomotionEnv("hopper")
    obs, _ = env.reset(seed=4)
    lines = ["reset 4"]
    expected = [obs.astype(np.float64)]
    for a in actions:
        lines.append("step " + " ".join(repr(float(x)) for x in a))
        o, r, te, tr, _ = env.step(a)
        expected.append((o, r, te, tr))
        if te or tr:
            lines.append("reset")
            expected.append(env.reset()[0].astype(np.float64))
    done = subprocess.run([str(cli.exe), "env-server", "--name", "hopper"], input="\n".join(lines) + "\n",
                          capture_output=True, text=True, check=True)
    replies = done.stdout.splitlines()
    assert len(replies) == len(expected)
    ends = 0
    for reply, want in zip(replies, expected):
        v = np.array(reply.split(), dtype=np.float64)
        if isinstance(want, tuple):
            o, r, te, tr = want
            assert v[0] == r and (bool(v[1]), bool(v[2])) == (te, tr)
            assert np.array_equal(v[3:].astype(np.float32), o)
            ends += te or tr
        else:
            assert np.array_equal(v.astype(np.float32), want.astype(np.float32))
    assert ends >= 2
