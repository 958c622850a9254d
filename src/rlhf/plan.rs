//! The runs behind the robotic-control figures (Figures 2, 4, 7, 8) at three scales, laid out
//! as `<root>/<set>/<run>/` for the robotic-control figures (`figures::rlhf`, a floor above):
//!
//! - `seg1`: Pref and Ada-Pref on every task, Ada-Pref-Quad on Ant (segment length 1);
//! - `rho0`: Ada-Pref on Ant at ρ0 = 0.3 and 0.5 (ρ0 = 0.1 is in `seg1`), for Figure 8;
//! - `seg25`: Pref and Ada-Pref on every task with segments of 25 steps (Appendix D).
//!
//! Every run uses the paper's Table 5 hyperparameters ([`super::presets::paper`]).

use serde::{Deserialize, Serialize};

use super::presets::{Criterion, paper};
use super::{Method, RlhfConfig};
use crate::envs::EnvName;

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// 20,480 timesteps, 2 seeds (2 evaluation episodes): minutes, for a first look and CI.
    Quick,
    /// 1M timesteps, 3 seeds (2 for `rho0` and `seg25`): the runs committed under `data/rlhf/`.
    Reduced,
    /// The paper's protocol: 3M timesteps, 10 seeds everywhere.
    Paper,
}

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Its set (`seg1`, `rho0`, `seg25`).
    pub set: &'static str,
    /// Its directory name: `<env>-<method>[-r<ρ0>]-s<seed>`.
    pub name: String,
    /// Its configuration.
    pub config: RlhfConfig,
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Pref => "pref",
        Method::AdaPref => "ada-pref",
        Method::AdaPrefQuad => "ada-pref-quad",
    }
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
    let run = |set, env: EnvName, m, seed, segment_len, rho0: Option<f64>| {
        let name = match rho0 {
            Some(r) => format!("{}-{}-r{r}-s{seed}", env.as_str(), method_name(m)),
            None => format!("{}-{}-s{seed}", env.as_str(), method_name(m)),
        };
        PlannedRun { set, name, config: make(env, m, seed, segment_len, rho0) }
    };
    let both = [Method::Pref, Method::AdaPref];
    let mut out = vec![];
    for env in EnvName::ALL {
        for &seed in &seeds {
            out.extend(both.map(|m| run("seg1", env, m, seed, 1, None)));
        }
    }
    out.extend(seeds.iter().map(|&seed| run("seg1", EnvName::Ant, Method::AdaPrefQuad, seed, 1, None)));
    for rho0 in [0.3, 0.5] {
        out.extend(
            side_seeds.iter().map(|&seed| run("rho0", EnvName::Ant, Method::AdaPref, seed, 1, Some(rho0))),
        );
    }
    for env in EnvName::ALL {
        for &seed in &side_seeds {
            out.extend(both.map(|m| run("seg25", env, m, seed, 25, None)));
        }
    }
    out
}
