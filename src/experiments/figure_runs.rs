//! The runs behind the robotic-control figures (Figures 2, 4, 7, 8) at three scales, laid out
//! as `<root>/<set>/<run>/`, where the robotic-control figures read them:
//!
//! - `seg1`: Pref and Ada-Pref on every task, Ada-Pref-Quad on Ant (segment length 1);
//! - `rho0`: Ada-Pref on Ant at ρ0 = 0.3 and 0.5 (ρ0 = 0.1 is in `seg1`), for Figure 8;
//! - `seg25`: Pref and Ada-Pref on every task with segments of 25 steps (Appendix D).
//!
//! Every run uses the paper's Table 5 hyperparameters ([`crate::rlhf::presets::paper`]).

use super::{ExperimentSet, Scale};
use crate::envs::EnvName;
use crate::rlhf::presets::{Criterion, paper};
use crate::rlhf::{Method, RlhfConfig};

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Its set.
    pub set: ExperimentSet,
    /// Its directory name: `<env>-<method>[-r<ρ0>]-s<seed>`.
    pub name: String,
    /// Its configuration.
    pub config: RlhfConfig,
}

/// Every run of the figures at `scale`.
pub fn figure_runs(scale: Scale) -> Vec<PlannedRun> {
    let (steps, seeds, side_seeds): (usize, Vec<u64>, Vec<u64>) = match scale {
        Scale::Quick => (20_480, vec![0, 1], vec![0, 1]),
        Scale::Reduced => (1_000_000, vec![0, 1, 2], vec![0, 1]),
        Scale::Paper => (3_000_000, (0..10).collect(), (0..10).collect()),
    };
    let make = |env, method, seed, segment_len: usize, rho0: Option<f64>| {
        let mut c = paper(env, method, Criterion::BestReturn, seed);
        c.ppo.total_timesteps = steps;
        if scale == Scale::Quick {
            c.ppo.eval_every = 10_240;
            c.ppo.eval_episodes = 2;
        }
        c.reward_model.segment_len = segment_len;
        if let Some(r) = rho0 {
            c.reward_model.adaptive.rho0 = r;
        }
        c
    };
    let run = |set, env: EnvName, m: Method, seed, segment_len, rho0: Option<f64>| {
        let name = match rho0 {
            Some(r) => format!("{}-{}-r{r}-s{seed}", env.as_str(), m.as_str()),
            None => format!("{}-{}-s{seed}", env.as_str(), m.as_str()),
        };
        PlannedRun { set, name, config: make(env, m, seed, segment_len, rho0) }
    };
    let both = [Method::Pref, Method::AdaPref];
    let mut out = vec![];
    for env in EnvName::ALL {
        for &seed in &seeds {
            out.extend(both.map(|m| run(ExperimentSet::Seg1, env, m, seed, 1, None)));
        }
    }
    out.extend(
        seeds.iter().map(|&seed| run(ExperimentSet::Seg1, EnvName::Ant, Method::AdaPrefQuad, seed, 1, None)),
    );
    for rho0 in [0.3, 0.5] {
        out.extend(
            side_seeds
                .iter()
                .map(|&seed| run(ExperimentSet::Rho0, EnvName::Ant, Method::AdaPref, seed, 1, Some(rho0))),
        );
    }
    for env in EnvName::ALL {
        for &seed in &side_seeds {
            out.extend(both.map(|m| run(ExperimentSet::Seg25, env, m, seed, 25, None)));
        }
    }
    out
}
