//! One environment served over a line protocol (`adapref env-server`), so a learner in another
//! process — Stable-Baselines3 through `benches/pybullet/sb3_pybullet.py` with `ENGINE=adapref` —
//! trains on exactly these envs. That separates the simulator from the learner when comparing
//! with PyBullet.
//!
//! Requests, one per line: `reset [SEED]`, `step A1 A2 …` or `terms`. Replies, one line each:
//! the observation after a reset; `REWARD TERMINATED TRUNCATED OBS…` after a step (flags 0/1,
//! floats printed to round-trip exactly); `ALIVE PROGRESS ELECTRICITY JOINTS_AT_LIMIT`, the last
//! step's reward terms ([`super::RewardTerms`]; all 0 before the first step), after `terms`. An
//! empty line or the end of input ends the session.

use std::io::{BufRead, Write};

use super::{Env, EnvError, RewardTerms};

/// A request the server cannot answer.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// Reading a request or writing a reply failed.
    #[error("env-server: {0}")]
    Io(#[from] std::io::Error),
    /// The seed of `reset` is not an unsigned integer.
    #[error("env-server: seed {0:?} is not an integer")]
    Seed(String),
    /// An action value is not a number.
    #[error("env-server: action value {0:?} is not a number")]
    Action(String),
    /// The first word is none of `reset`, `step` and `terms`.
    #[error("env-server: unknown command {0:?}; expected reset, step or terms")]
    Command(String),
    /// The environment refused the step (wrong length, non-finite, episode over).
    #[error("env-server: {0}")]
    Env(#[from] EnvError),
}

/// Answers the requests on `input` with `env`, a reply line per request, flushed at once.
///
/// # Errors
/// [`ServeError`] for the first request that cannot be answered; the session ends there.
pub fn serve(env: &mut impl Env, input: impl BufRead, out: &mut impl Write) -> Result<(), ServeError> {
    let join = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(" ");
    let mut terms = RewardTerms::default();
    for line in input.lines() {
        let line = line?;
        let mut words = line.split_whitespace();
        let reply = match words.next() {
            None => break,
            Some("reset") => {
                let seed = words
                    .next()
                    .map(|w| w.parse::<u64>().map_err(|_| ServeError::Seed(w.into())))
                    .transpose()?;
                join(&env.reset(seed))
            }
            Some("step") => {
                let a = words
                    .map(|w| w.parse::<f64>().map_err(|_| ServeError::Action(w.into())))
                    .collect::<Result<Vec<f64>, _>>()?;
                let s = env.step(&a)?;
                terms = s.terms;
                format!("{} {} {} {}", s.reward, u8::from(s.terminated), u8::from(s.truncated), join(&s.obs))
            }
            Some("terms") => join(&[terms.alive, terms.progress, terms.electricity, terms.joints_at_limit]),
            Some(other) => return Err(ServeError::Command(other.into())),
        };
        writeln!(out, "{reply}")?;
        out.flush()?;
    }
    Ok(())
}
