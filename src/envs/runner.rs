//! Running an environment under a fixed policy and summarising what happened
//! (`adapref env`).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{Env, EnvName, RewardTerms, make};
use crate::rng::Rng;

/// The policy of a check run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CheckPolicy {
    /// Actions uniform in [-1, 1].
    Random,
    /// All-zero actions (no torque).
    Zero,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Task.
    pub env: EnvName,
    /// Observation length.
    pub obs_dim: usize,
    /// Action length.
    pub act_dim: usize,
    /// Steps run.
    pub steps: usize,
    /// Episodes completed (terminated or truncated).
    pub episodes: usize,
    /// Undiscounted true return of each completed episode.
    pub episode_returns: Vec<f64>,
    /// Length of each completed episode.
    pub episode_lengths: Vec<usize>,
    /// Episodes that ended by termination.
    pub terminated: usize,
    /// Episodes that ended by the time limit.
    pub truncated: usize,
    /// Mean of each reward term per step.
    pub reward_terms: RewardTerms,
    /// Environment steps per second (wall clock, this thread).
    pub steps_per_sec: f64,
}

/// Runs `steps` steps of `env` under `policy` from `seed`, resetting after each episode.
pub fn run_policy(env: EnvName, steps: usize, seed: u64, policy: CheckPolicy) -> RunReport {
    let mut e = make(env);
    let mut rng = Rng::new(seed ^ 0xA5A5);
    let act_dim = e.spec().act_dim;
    let mut action = vec![0.0; act_dim];
    e.reset(Some(seed));
    let (mut ret, mut len) = (0.0, 0usize);
    let mut report = RunReport {
        env,
        obs_dim: e.spec().obs_dim,
        act_dim,
        steps,
        episodes: 0,
        episode_returns: vec![],
        episode_lengths: vec![],
        terminated: 0,
        truncated: 0,
        reward_terms: RewardTerms::default(),
        steps_per_sec: 0.0,
    };
    let mut sum = RewardTerms::default();
    let start = Instant::now();
    for _ in 0..steps {
        if policy == CheckPolicy::Random {
            action.iter_mut().for_each(|a| *a = rng.uniform_in(-1.0, 1.0));
        }
        let s = e.step(&action).expect("valid action");
        sum.alive += s.terms.alive;
        sum.progress += s.terms.progress;
        sum.electricity += s.terms.electricity;
        sum.joints_at_limit += s.terms.joints_at_limit;
        ret += s.reward;
        len += 1;
        if s.terminated || s.truncated {
            report.episodes += 1;
            report.episode_returns.push(ret);
            report.episode_lengths.push(len);
            report.terminated += usize::from(s.terminated);
            report.truncated += usize::from(s.truncated);
            (ret, len) = (0.0, 0);
            e.reset(None);
        }
    }
    report.steps_per_sec = steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
    let n = steps.max(1) as f64;
    report.reward_terms = RewardTerms {
        alive: sum.alive / n,
        progress: sum.progress / n,
        electricity: sum.electricity / n,
        joints_at_limit: sum.joints_at_limit / n,
    };
    report
}
