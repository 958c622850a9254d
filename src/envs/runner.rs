//! Running an environment under a fixed policy and summarising what happened
//! (`adapref env`).

use crate::ident::identity;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{Env, EnvName, RewardTerms, Sim, make_on};
use crate::rng::Rng;

identity! {
    /// The policy of a check run.
    pub enum CheckPolicy: "policy" {
        /// Actions uniform in [-1, 1].
        Random = "random",
        /// All-zero actions (no torque).
        Zero = "zero",
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Task.
    pub env: EnvName,
    /// Version of the rapier model the run was made on.
    #[serde(default)]
    pub sim: Sim,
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
    /// Torso x displacement (COM, m) of each completed episode: end minus start.
    pub episode_dx: Vec<f64>,
    /// Episodes that ended by termination.
    pub terminated: usize,
    /// Episodes that ended by the time limit.
    pub truncated: usize,
    /// Mean of each reward term per step.
    pub reward_terms: RewardTerms,
    /// Environment steps per second (wall clock, this thread).
    pub steps_per_sec: f64,
}

/// Runs `steps` steps of `env` (on model `sim`) under `policy` from `seed`, resetting after each
/// episode.
pub fn run_policy(env: EnvName, sim: Sim, steps: usize, seed: u64, policy: CheckPolicy) -> RunReport {
    let mut rng = Rng::new(seed ^ 0xA5A5);
    run(env, sim, steps, seed, |_, action| {
        if policy == CheckPolicy::Random {
            action.iter_mut().for_each(|a| *a = rng.uniform_in(-1.0, 1.0));
        }
    })
}

/// Replays `actions` (one row of `act_dim` values per step, continuing across resets) on `env`
/// (model `sim`) from `seed`: the same action file can be run on PyBullet
/// (`benches/pybullet/reference.py`).
///
/// # Errors
/// [`ActionsError::Width`] when a row does not hold `act_dim` values.
pub fn run_actions(
    env: EnvName,
    sim: Sim,
    actions: &[Vec<f64>],
    seed: u64,
) -> Result<RunReport, ActionsError> {
    let act_dim = env.robot().act_dim();
    if let Some((row, a)) = actions.iter().enumerate().find(|(_, a)| a.len() != act_dim) {
        return Err(ActionsError::Width { row: row + 1, got: a.len(), env, expected: act_dim });
    }
    Ok(run(env, sim, actions.len(), seed, |t, action| action.copy_from_slice(&actions[t])))
}

/// A bad action file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ActionsError {
    /// A row has the wrong number of values.
    #[error("row {row} has {got} values; {} expects {expected} (one per joint)", env.as_str())]
    Width { row: usize, got: usize, env: EnvName, expected: usize },
    /// A value is not a finite number.
    #[error("row {row}, column {column}: {text:?} is not a finite number")]
    Value { row: usize, column: usize, text: String },
    /// The file holds no rows.
    #[error("the action file has no rows")]
    Empty,
}

/// Parses an action file: comma-separated numbers, one row per step; blank lines and lines
/// starting with `#` are skipped.
///
/// # Errors
/// [`ActionsError::Value`] naming the first bad entry, [`ActionsError::Empty`] for no rows.
pub fn parse_actions(text: &str) -> Result<Vec<Vec<f64>>, ActionsError> {
    let mut rows = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let row =
            line.split(',')
                .enumerate()
                .map(|(j, s)| {
                    s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                        ActionsError::Value { row: i + 1, column: j + 1, text: s.trim().to_string() }
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(ActionsError::Empty);
    }
    Ok(rows)
}

/// Runs `steps` steps, `policy(t, action)` writing the action of step t.
fn run(
    env: EnvName,
    sim: Sim,
    steps: usize,
    seed: u64,
    mut policy: impl FnMut(usize, &mut [f64]),
) -> RunReport {
    let mut e = make_on(env, sim);
    let act_dim = e.spec().act_dim;
    let mut action = vec![0.0; act_dim];
    e.reset(Some(seed));
    let mut x0 = e.torso_x();
    let (mut ret, mut len) = (0.0, 0usize);
    let mut report = RunReport {
        env,
        sim,
        obs_dim: e.spec().obs_dim,
        act_dim,
        steps,
        episodes: 0,
        episode_returns: vec![],
        episode_lengths: vec![],
        episode_dx: vec![],
        terminated: 0,
        truncated: 0,
        reward_terms: RewardTerms::default(),
        steps_per_sec: 0.0,
    };
    let mut sum = RewardTerms::default();
    let start = Instant::now();
    for t in 0..steps {
        policy(t, &mut action);
        let s = e.step(&action).expect("valid action");
        sum += s.terms;
        ret += s.reward;
        len += 1;
        if s.terminated || s.truncated {
            report.episodes += 1;
            report.episode_returns.push(ret);
            report.episode_lengths.push(len);
            report.episode_dx.push(e.torso_x() - x0);
            report.terminated += usize::from(s.terminated);
            report.truncated += usize::from(s.truncated);
            (ret, len) = (0.0, 0);
            e.reset(None);
            x0 = e.torso_x();
        }
    }
    report.steps_per_sec = steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
    report.reward_terms = sum.per_step(steps);
    report
}
