//! N environments stepped together, with auto-reset that keeps the terminal observation
//! (Stable-Baselines3's `VecEnv` semantics).

use super::{Env, EnvError, EnvName, EnvSpec, Locomotion, RewardTerms, make};
use crate::rng::Rng;

/// The result of stepping every environment once.
#[derive(Clone, Debug, PartialEq)]
pub struct VecStep {
    /// Per env: the observation to act on next (after an auto-reset, the new episode's first).
    pub obs: Vec<Vec<f64>>,
    /// Per env reward.
    pub rewards: Vec<f64>,
    /// Per env reward terms.
    pub terms: Vec<RewardTerms>,
    /// Per env: the episode reached a terminal state.
    pub terminated: Vec<bool>,
    /// Per env: the episode hit the time limit.
    pub truncated: Vec<bool>,
    /// Per env: the last observation of an episode that just ended (`None` otherwise); PPO
    /// bootstraps truncated episodes from it.
    pub terminal_obs: Vec<Option<Vec<f64>>>,
}

/// A vector of environments of one task.
pub struct VecEnv {
    envs: Vec<Locomotion>,
    obs: Vec<Vec<f64>>,
}

impl VecEnv {
    /// `n` environments of `name`; `reset(seed)` seeds them with distinct sub-streams.
    pub fn new(name: EnvName, n: usize) -> Self {
        VecEnv { envs: (0..n).map(|_| make(name)).collect(), obs: vec![] }
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The shared spec.
    pub fn spec(&self) -> &EnvSpec {
        self.envs[0].spec()
    }

    /// The environments, e.g. for rendering.
    pub fn envs(&self) -> &[Locomotion] {
        &self.envs
    }

    /// Resets every environment; env i is seeded with the i-th number of `Rng::new(seed)`.
    pub fn reset(&mut self, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = Rng::new(seed);
        self.obs = self.envs.iter_mut().map(|e| e.reset(Some(rng.next_u64()))).collect();
        self.obs.clone()
    }

    /// Steps every environment with its action; ended episodes reset at once.
    ///
    /// # Errors
    /// The first env's [`EnvError`], if an action is invalid; no env is stepped then.
    pub fn step(&mut self, actions: &[Vec<f64>]) -> Result<VecStep, EnvError> {
        if actions.len() != self.envs.len() {
            return Err(EnvError::ActionLength {
                env: format!("{} envs", self.envs.len()),
                expected: self.envs.len(),
                got: actions.len(),
            });
        }
        let act_dim = self.spec().act_dim;
        for a in actions {
            if a.len() != act_dim {
                return Err(EnvError::ActionLength {
                    env: self.spec().name.clone(),
                    expected: act_dim,
                    got: a.len(),
                });
            }
            if let Some((index, &value)) = a.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(EnvError::ActionNotFinite { index, value });
            }
        }
        let n = self.envs.len();
        let mut out = VecStep {
            obs: Vec::with_capacity(n),
            rewards: Vec::with_capacity(n),
            terms: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            terminal_obs: Vec::with_capacity(n),
        };
        for (env, a) in self.envs.iter_mut().zip(actions) {
            let s = env.step(a)?;
            out.rewards.push(s.reward);
            out.terms.push(s.terms);
            out.terminated.push(s.terminated);
            out.truncated.push(s.truncated);
            if s.terminated || s.truncated {
                out.terminal_obs.push(Some(s.obs));
                out.obs.push(env.reset(None));
            } else {
                out.terminal_obs.push(None);
                out.obs.push(s.obs);
            }
        }
        self.obs = out.obs.clone();
        Ok(out)
    }
}
