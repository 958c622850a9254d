"""Run the authors' unchanged robotic-control code as a peer and convert each finished run into
small frames under data/authors/ (optional; never needed by tests).

The authors' files stay outside the repository: mirror `IlgeeHong/Adaptive-Preference-Scaling`
and point --code at its `robotic_control/` folder (recipe and venv:
`../shared/peers/authors-robotic-code.md`). A run is `TASK:METHOD:SEED:STEPS` with TASK one of
half-cheetah, ant, hopper and METHOD pref or ada-pref; its settings are the paper's Table 5 (the
same as `adapref::rlhf::presets::paper`, criterion 1). Each run trains in its own scratch folder
under --work, one thread (OMP_NUM_THREADS=1), niced (--nice); when it finishes, its EvalCallback
`evaluations.npz` and `log_metrics/*/metrics.json` become

    data/authors/rlhf/<set>/<task>-<method>-s<seed>/evals.parquet   timesteps, eval/mean_return,
                                                                     eval/std_return, eval/mean_length
    data/authors/rlhf/<set>/<task>-<method>-s<seed>/stages.parquet  timesteps, rm_accuracy, rm_ece,
                                                                     tau_mean, tau_at_min, tau_at_max

(per reward-model iteration: the test accuracy and ECE the authors' code logs, and the mean of the
τ it logs for the iteration's training pairs with the shares within 0.1% of τmax − τ0 of each
bound; NaN for Pref)

(`<set>` names the budget, e.g. `1m`, `300k`), each written atomically and carrying, under the
parquet key `adapref`, the command, the settings, the package versions and the authors' commit.
The authors' code does not checkpoint: a run killed midway leaves nothing under data/, and a
finished one is skipped when the script runs again. A run whose training finished but whose
conversion failed keeps its scratch folder (marked by `finished.json`, which holds its run time):
the next launch converts it without training it again. pyarrow is imported at launch, so a venv
whose pyarrow cannot load (pyarrow 20 and later need NumPy 2; the authors' stack pins NumPy
1.26.1, so install `pyarrow<20`) stops before any run starts.

With `--env adapref` the same unchanged script trains on adapref's robot instead of PyBullet's
(`on_adapref_env.py` rebinds the Bullet env id to `adapref env-server`; the binary is --adapref,
the model --sim), and the frames go to data/authors/rlhf-on-adapref/<set>/: the swap that tells
the simulator from the learner and loop when the two stacks differ.

    ~/.venvs/authors/bin/python benches/authors/run_authors.py --code /work/peers/authors/robotic_control \\
        --work /work/peers/authors/runs --jobs 2 half-cheetah:pref:0:1000000 half-cheetah:ada-pref:0:1000000
"""
import argparse
import glob
import importlib.metadata as md
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

ENV_IDS = {"half-cheetah": "HalfCheetahBulletEnv-v0", "ant": "AntBulletEnv-v0", "hopper": "HopperBulletEnv-v0"}

# Table 5 (criterion 1): reward-model epochs, learning rate, and for Ada-Pref τmax and ρ0; minibatch
# 64 (Hopper 4); τ0 0.1, 3 Newton steps from τ = 1. The same numbers as `rlhf::presets::table`.
TABLE5 = {
    ("half-cheetah", "pref"): (5, 5e-3, None, None),
    ("half-cheetah", "ada-pref"): (3, 1e-3, 3.0, 0.5),
    ("ant", "pref"): (1, 5e-4, None, None),
    ("ant", "ada-pref"): (5, 1e-4, 1.0, 0.1),
    ("hopper", "pref"): (5, 1e-2, None, None),
    ("hopper", "ada-pref"): (5, 1e-2, 1.0, 0.1),
}

PACKAGES = ["numpy", "torch", "stable-baselines3", "gymnasium", "gym", "pybullet", "rl-zoo3", "shimmy", "torchmetrics"]


def budget_name(steps):
    if steps % 1_000_000 == 0:
        return f"{steps // 1_000_000}m"
    return f"{steps // 1000}k" if steps % 1000 == 0 else str(steps)


def parse_run(spec):
    try:
        task, method, seed, steps = spec.split(":")
        seed, steps = int(seed), int(steps)
    except ValueError:
        sys.exit(f"run {spec!r}: expected TASK:METHOD:SEED:STEPS, e.g. half-cheetah:pref:0:1000000")
    if (task, method) not in TABLE5:
        sys.exit(f"run {spec!r}: task must be one of {sorted(ENV_IDS)} and method pref or ada-pref")
    if seed < 0 or steps <= 0:
        sys.exit(f"run {spec!r}: seed must be >= 0 and steps > 0")
    return task, method, seed, steps


SHIM = os.path.join(os.path.dirname(os.path.abspath(__file__)), "on_adapref_env.py")


def command(code, task, method, seed, steps, out, env="pybullet"):
    epochs, lr, tau_max, rho = TABLE5[(task, method)]
    script = [SHIM] if env == "adapref" else []
    cmd = [sys.executable, *script, os.path.join(code, "train_rlhf.py"), "--output_path", out, "--env_id", ENV_IDS[task],
           "--rl_steps", str(steps), "--n_rm_epochs", str(epochs), "--rm_lr", str(lr),
           "--rm_batch_size", "4" if task == "hopper" else "64", "--seed", str(seed)]
    if method == "ada-pref":
        cmd += ["--enable_individualized_tau", "--n_tau_iters", "3", "--tau_init", "1.0", "--tau_min", "0.1",
                "--tau_max", str(tau_max), "--rho", str(rho)]
    return cmd


def versions():
    out = {"python": sys.version.split()[0]}
    for p in PACKAGES:
        try:
            out[p] = md.version(p)
        except md.PackageNotFoundError:
            out[p] = None
    return out


def code_commit(code, given):
    if given:
        return given
    try:
        return subprocess.run(["git", "-C", code, "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (subprocess.CalledProcessError, FileNotFoundError):
        return None


def result_set(env):
    """The folder under --out for runs on `env`: PyBullet's runs are `rlhf/`, the swap's its own."""
    return "rlhf" if env == "pybullet" else "rlhf-on-adapref"


def adapref_version(exe):
    """The binary's `--version` line and the project's commit it was built from (when known)."""
    try:
        line = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True).stdout.strip()
    except (subprocess.CalledProcessError, FileNotFoundError) as e:
        sys.exit(f"--adapref {exe}: cannot run it ({e}); build it with `cargo build --release`")
    here = os.path.dirname(os.path.abspath(__file__))
    commit = subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    return {"version": line, "project_commit": commit or None}


def write_frame(table, path, provenance):
    import pyarrow as pa
    import pyarrow.parquet as pq
    meta = dict(table.schema.metadata or {})
    meta[b"adapref"] = json.dumps(provenance).encode()
    tmp = path + ".tmp"
    pq.write_table(table.replace_schema_metadata(meta), tmp)
    os.replace(tmp, path)


def convert(run_dir, dest, provenance):
    """The finished run in `run_dir` as the two frames under `dest`."""
    import numpy as np
    import pyarrow as pa
    npz = glob.glob(os.path.join(run_dir, "**", "evaluations.npz"), recursive=True)
    metrics = glob.glob(os.path.join(run_dir, "**", "metrics.json"), recursive=True)
    if len(npz) != 1 or len(metrics) != 1:
        raise RuntimeError(f"{run_dir}: expected one evaluations.npz and one metrics.json, found {npz} {metrics}")
    e = np.load(npz[0])
    results, lengths = e["results"], e["ep_lengths"]
    evals = pa.table({
        "timesteps": pa.array(e["timesteps"].astype(np.uint64)),
        "eval/mean_return": pa.array(results.mean(axis=1).astype(np.float64)),
        "eval/std_return": pa.array(results.std(axis=1).astype(np.float64)),
        "eval/mean_length": pa.array(lengths.mean(axis=1).astype(np.float64)),
    })
    m = json.load(open(metrics[0]))
    steps = sorted({int(k.rsplit("-", 1)[1]) for k in m})
    tau_min, tau_max = provenance["settings"].get("tau_min"), provenance["settings"].get("tau_max")

    def share(t, bound):
        return float(np.mean(np.abs(t - bound) <= 1e-3 * (tau_max - tau_min))) if len(t) else float("nan")

    rows = {"timesteps": [], "rm_accuracy": [], "rm_ece": [], "tau_mean": [], "tau_at_min": [], "tau_at_max": []}
    for s in steps:
        tau = np.asarray(m.get(f"tau-{s}", []), dtype=np.float64).ravel()
        rows["timesteps"].append(s)
        rows["rm_accuracy"].append(float(m[f"rm_accuracy-{s}"]))
        rows["rm_ece"].append(float(m[f"rm_ece-{s}"]))
        rows["tau_mean"].append(float(tau.mean()) if len(tau) else float("nan"))
        rows["tau_at_min"].append(share(tau, tau_min) if tau_max else float("nan"))
        rows["tau_at_max"].append(share(tau, tau_max) if tau_max else float("nan"))
    stages = pa.table({k: pa.array(v, type=pa.uint64() if k == "timesteps" else pa.float64()) for k, v in rows.items()})
    os.makedirs(dest, exist_ok=True)
    write_frame(stages, os.path.join(dest, "stages.parquet"), provenance)
    # The evaluations last: their presence marks the run as converted.
    write_frame(evals, os.path.join(dest, "evals.parquet"), provenance)


def latest_start_at(hhmm, now):
    """The moment (Unix seconds) HH:MM UTC names, resolved once at launch: the occurrence within 12
    hours of `now`, so that a session running past midnight can say 01:20 at 23:50 (tomorrow's) and
    a time just gone (01:20 at 01:25) is still past."""
    h, m = int(hhmm[:2]), int(hhmm[3:])
    day = now - now % 86400
    at = day + h * 3600 + m * 60
    if at < now - 12 * 3600:
        at += 86400
    elif at > now + 12 * 3600:
        at -= 86400
    return at


def run_one(args, spec):
    task, method, seed, steps = spec
    name = f"{task}-{method}-s{seed}"
    dest = os.path.join(args.out, result_set(args.env), budget_name(steps), name)
    if os.path.exists(os.path.join(dest, "evals.parquet")):
        print(f"{name} ({budget_name(steps)}): already converted, skipped", flush=True)
        return dest
    if args.latest_start_at is not None and time.time() > args.latest_start_at:
        print(f"{name} ({budget_name(steps)}): not started, past --latest-start {args.latest_start} UTC", flush=True)
        return dest
    scratch = os.path.join(args.work, *([] if args.env == "pybullet" else [result_set(args.env)]), budget_name(steps), name)
    cmd = command(args.code, task, method, seed, steps, scratch, args.env)
    marker = os.path.join(scratch, "finished.json")
    epochs, lr, tau_max, rho = TABLE5[(task, method)]
    settings = {"env_id": ENV_IDS[task], "rl_steps": steps, "n_rm_epochs": epochs, "rm_lr": lr,
                "rm_batch_size": 4 if task == "hopper" else 64, "seed": seed,
                "enable_individualized_tau": method == "ada-pref"}
    if method == "ada-pref":
        settings.update({"n_tau_iters": 3, "tau_init": 1.0, "tau_min": 0.1, "tau_max": tau_max, "rho": rho})
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    if args.env == "adapref":
        env.update(ADAPREF=args.adapref, ADAPREF_SIM=args.sim)
    if os.path.exists(marker):  # trained before, its conversion failed: convert it now
        finished = json.load(open(marker))
        print(f"{name} ({budget_name(steps)}): trained at {finished['finished']}, converting", flush=True)
    else:
        subprocess.run(["rm", "-rf", scratch], check=True)
        os.makedirs(scratch)
        print(f"{name} ({budget_name(steps)}): started {time.strftime('%H:%M:%S')}", flush=True)
        start = time.time()
        with open(os.path.join(scratch, "train.log"), "w") as log:
            rc = subprocess.run(["nice", "-n", str(args.nice)] + cmd, cwd=args.code, env=env, stdout=log, stderr=subprocess.STDOUT).returncode
        if rc != 0:
            print(f"{name}: the authors' code exited {rc}; see {scratch}/train.log", flush=True)
            return None
        finished = {"seconds": round(time.time() - start, 1), "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        with open(marker + ".tmp", "w") as f:
            json.dump(finished, f)
        os.replace(marker + ".tmp", marker)
    provenance = {
        "result": "authors' robotic-control code, unchanged (peer run)" if args.env == "pybullet" else
                  "authors' robotic-control code, unchanged, on adapref's robot through env-server (swap run)",
        "simulator": {"pybullet": md.version("pybullet")} if args.env == "pybullet" else
                     {"adapref": adapref_version(args.adapref), "sim": args.sim},
        "task": task, "method": method, "seed": seed, "settings": settings,
        "command": [os.path.basename(c) if i == 0 else "benches/authors/on_adapref_env.py" if c == SHIM else c
                    for i, c in enumerate(cmd)],
        "code": {"repo": "IlgeeHong/Adaptive-Preference-Scaling", "path": "robotic_control", "commit": code_commit(args.code, args.commit)},
        "versions": versions(), "seconds": finished["seconds"], "threads": 1, "finished": finished["finished"],
    }
    try:
        convert(scratch, dest, provenance)
    except Exception as e:  # the run is kept: the next launch converts it
        print(f"{name}: trained, but its conversion failed ({type(e).__name__}: {e}); {scratch} is kept and the next "
              "launch converts it", flush=True)
        return None
    print(f"{name} ({budget_name(steps)}): finished in {finished['seconds'] / 60:.1f} min → {dest}", flush=True)
    return dest


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="TASK:METHOD:SEED:STEPS, e.g. hopper:ada-pref:3:300000")
    p.add_argument("--code", required=True, help="the authors' robotic_control/ folder (outside this repository)")
    p.add_argument("--work", required=True, help="scratch folder for the runs' own outputs (outside this repository)")
    p.add_argument("--out", default="data/authors", help="where the converted frames go (default data/authors)")
    p.add_argument("--jobs", type=int, default=1, help="runs at a time (at most 2 on this machine)")
    p.add_argument("--nice", type=int, default=int(os.environ.get("NICE", "10")), choices=range(0, 20), metavar="0-19",
                   help="niceness of each run (default $NICE or 10; 0 when nothing else shares the machine)")
    p.add_argument("--commit", help="the authors' commit the --code folder was taken from (when it is not a git checkout)")
    p.add_argument("--latest-start", metavar="HH:MM", help="start no run after this UTC time (a run cannot checkpoint: "
                   "set it to the session's end minus a run's duration)")
    p.add_argument("--env", choices=["pybullet", "adapref"], default="pybullet",
                   help="the robot the authors' code trains on: PyBullet's (default) or adapref's through "
                        "`adapref env-server` (the swap; frames under OUT/rlhf-on-adapref/)")
    p.add_argument("--adapref", default=os.environ.get("ADAPREF", "adapref"),
                   help="the adapref binary for --env adapref (default $ADAPREF, else adapref on PATH)")
    p.add_argument("--sim", default="bullet-ankles",
                   help="adapref's simulator model for --env adapref (default bullet-ankles, the current one)")
    args = p.parse_args()
    if not os.path.exists(os.path.join(args.code, "train_rlhf.py")):
        sys.exit(f"--code {args.code}: no train_rlhf.py there; expected the authors' robotic_control/ folder")
    if args.latest_start and not (len(args.latest_start) == 5 and args.latest_start[2] == ":"
                                  and args.latest_start.replace(":", "").isdigit()):
        sys.exit(f"--latest-start {args.latest_start!r}: expected HH:MM (UTC, zero-padded), e.g. 09:30")
    args.latest_start_at = latest_start_at(args.latest_start, time.time()) if args.latest_start else None
    if not 1 <= args.jobs <= 2:
        sys.exit(f"--jobs {args.jobs}: expected 1 or 2 (two cores)")
    runs = [parse_run(r) for r in args.runs]
    try:  # the conversion needs it: fail before hours of training, not after
        import pyarrow  # noqa: F401
    except ImportError as e:
        sys.exit(f"pyarrow cannot be imported ({e}); in the authors' venv (NumPy 1.26.1) install pyarrow<20")
    args.code, args.work, args.out = (os.path.abspath(x) for x in (args.code, args.work, args.out))
    if args.env == "adapref":
        args.adapref = os.path.abspath(args.adapref) if os.sep in args.adapref else args.adapref
        adapref_version(args.adapref)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        done = list(pool.map(lambda r: run_one(args, r), runs))
    failed = sum(d is None for d in done)  # runs not started for --latest-start are not failures
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
