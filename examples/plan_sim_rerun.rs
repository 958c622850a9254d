//! Plans the paper-scale Ant runs again on the current simulator model, beside the committed ones:
//! for every planned Ant run (`adapref::experiments::figure_runs`, paper scale) whose committed
//! run under `<data>/rlhf/<set>/<name>` was made on another model, writes its job into
//! `<staging>/<set>/<name>` (config and `job.toml`, run by `adapref job`). Each planned config must
//! equal the committed run's in everything but `ppo.sim`, so the rerun is the same run on the
//! new model. A staged set moves into `<data>/rlhf/<set>/` once every one of its runs is done,
//! replacing the old ones in the same change (`bash benches/sim_rerun.sh plan`, `run`, `swap`).
//!
//!     cargo run --release --example plan_sim_rerun -- data/paper data/paper/rerun

use adapref::envs::EnvName;
use adapref::experiments::{Job, JobKind, Scale, figure_runs};
use adapref::rlhf::RlhfConfig;
use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(data), Some(staging)) = (args.next().map(PathBuf::from), args.next().map(PathBuf::from)) else {
        eprintln!("usage: plan_sim_rerun DATA STAGING   (e.g. data/paper data/paper/rerun)");
        std::process::exit(2);
    };
    let (mut planned, mut current) = (0, 0);
    for run in figure_runs(Scale::Paper).into_iter().filter(|r| r.config.ppo.env == EnvName::Ant) {
        let committed = data.join("rlhf").join(run.set.as_str()).join(&run.name).join("config.toml");
        let Ok(text) = std::fs::read_to_string(&committed) else { continue };
        let held: RlhfConfig = toml::from_str(&text).unwrap_or_else(|e| {
            eprintln!("{}: {e}", committed.display());
            std::process::exit(1)
        });
        if held.ppo.sim == run.config.ppo.sim {
            current += 1;
            continue;
        }
        let mut same = held.clone();
        same.ppo.sim = run.config.ppo.sim;
        if same != run.config {
            eprintln!("{}: differs from the plan in more than ppo.sim; not staged", committed.display());
            std::process::exit(1);
        }
        let dir = staging.join(run.set.as_str()).join(&run.name);
        if !dir.join("job.toml").exists() {
            Job::prepare(format!("{}/{}", run.set, run.name), JobKind::Rlhf, &dir, &run.config)
                .unwrap_or_else(|e| {
                    eprintln!("{e}");
                    std::process::exit(1)
                });
        }
        planned += 1;
    }
    eprintln!(
        "{planned} Ant runs staged under {} (on {}); {current} already on it",
        staging.display(),
        adapref::envs::Sim::default()
    );
}
