//! Plans the paper-scale Ant runs again on the current simulator model, beside the committed ones
//! (`adapref::experiments::model_rerun`): every planned run whose committed run under
//! `<data>/rlhf/<set>/<name>` was made on another model gets its job in `<staging>/<set>/<name>`,
//! run by `adapref job` (`bash benches/sim_rerun.sh plan`, `run`, `swap`).
//!
//!     cargo run --release --example plan_sim_rerun -- data/paper data/paper/rerun

use adapref::envs::{EnvName, Sim};
use adapref::experiments::model_rerun::stage_model_rerun;
use adapref::experiments::{Scale, figure_runs};
use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(data), Some(staging)) = (args.next().map(PathBuf::from), args.next().map(PathBuf::from)) else {
        eprintln!("usage: plan_sim_rerun DATA STAGING   (e.g. data/paper data/paper/rerun)");
        std::process::exit(2);
    };
    let ant: Vec<_> =
        figure_runs(Scale::Paper).into_iter().filter(|r| r.config.ppo.env == EnvName::Ant).collect();
    match stage_model_rerun(&ant, &data, &staging) {
        Ok(s) => eprintln!(
            "{} Ant runs staged under {} (on {}); {} already on it, {} not committed",
            s.staged,
            staging.display(),
            Sim::default(),
            s.current,
            s.absent
        ),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1)
        }
    }
}
