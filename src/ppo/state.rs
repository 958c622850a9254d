//! A PPO run between two updates: everything the training loop carries from one rollout to the
//! next ([`RunState`]), apart from the environment, which a checkpoint restores by replaying
//! the current episode ([`Episode`]).

use super::config::PpoConfig;
use super::eval::EvalMetrics;
use super::metrics::UpdateMetrics;
use super::policy::ActorCritic;
use crate::nn::Adam;
use crate::rng::Rng;

/// The episode under way: its reset seed, the actions since (clipped, as given to the env),
/// and its return and length so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Episode {
    /// Reset seed.
    pub seed: u64,
    /// Actions since the reset.
    pub actions: Vec<Vec<f64>>,
    /// True return so far.
    pub ret: f64,
    /// Steps so far.
    pub len: usize,
}

/// What the training loop carries between updates.
#[derive(Clone, Debug, PartialEq)]
pub struct RunState {
    /// The trainer's random stream (actions, minibatch shuffles, reset seeds).
    pub rng: Rng,
    /// Policy and value function.
    pub policy: ActorCritic,
    /// The optimiser's state.
    pub adam: Adam,
    /// Timesteps done.
    pub timesteps: usize,
    /// The next evaluation's timestep (`usize::MAX`: never).
    pub next_eval: usize,
    /// Training wall-clock seconds so far (for SPS).
    pub train_seconds: f64,
    /// The episode under way.
    pub episode: Episode,
    /// One entry per update so far.
    pub updates: Vec<UpdateMetrics>,
    /// One entry per finished evaluation so far.
    pub evals: Vec<EvalMetrics>,
}

impl RunState {
    /// A new run of `config` on an env of these dimensions: the policy initialised from the
    /// seed's stream (orthogonal init), then the first episode's reset seed drawn from it.
    pub fn fresh(config: &PpoConfig, obs_dim: usize, act_dim: usize) -> Self {
        let mut rng = Rng::new(config.seed);
        let policy = ActorCritic::new(obs_dim, act_dim, config.hidden, &mut rng);
        let adam = Adam::new(policy.num_params(), config.learning_rate, config.adam_eps);
        let next_eval = if config.eval_every > 0 { config.eval_every } else { usize::MAX };
        let episode = Episode { seed: rng.next_u64(), ..Episode::default() };
        RunState {
            rng,
            policy,
            adam,
            timesteps: 0,
            next_eval,
            train_seconds: 0.0,
            episode,
            updates: vec![],
            evals: vec![],
        }
    }
}
