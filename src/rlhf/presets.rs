//! Run presets: `paper`, the reward-model hyperparameters the paper chose per task and method
//! (Tables 5 and 6, segment length 1; 3M timesteps, τ0 0.1, Newton K = 3), and `quick`, a
//! budget small enough for CI and a first look.

use crate::ident::identity;

use super::{Method, RewardModelConfig, RlhfConfig};
use crate::envs::EnvName;
use crate::loss::AdaptiveConfig;
use crate::ppo::PpoConfig;

identity! {
    /// Which of the paper's two tuning criteria chose the hyperparameters.
    pub enum Criterion: "criterion" {
        /// Table 5: the run with the best return.
        BestReturn = "best-return",
        /// Table 6: the run with the best reward-model accuracy.
        BestAccuracy = "best-accuracy",
    }
}

/// `(epochs, lr, τmax, ρ0)` of Tables 5–6 (`τmax`, `ρ0` unused by Pref).
fn table(env: EnvName, method: Method, criterion: Criterion) -> (usize, f32, f64, f64) {
    use Criterion::*;
    use EnvName::*;
    let ada = method != Method::Pref;
    match (criterion, env, ada) {
        (BestReturn, HalfCheetah, false) => (5, 5e-3, 1.0, 0.1),
        (BestReturn, HalfCheetah, true) => (3, 1e-3, 3.0, 0.5),
        (BestReturn, Ant, false) => (1, 5e-4, 1.0, 0.1),
        (BestReturn, Ant, true) => (5, 1e-4, 1.0, 0.1),
        (BestReturn, Hopper, false) => (5, 1e-2, 1.0, 0.1),
        (BestReturn, Hopper, true) => (5, 1e-2, 1.0, 0.1),
        (BestAccuracy, HalfCheetah, false) => (3, 5e-3, 1.0, 0.1),
        (BestAccuracy, HalfCheetah, true) => (5, 1e-3, 3.0, 0.5),
        (BestAccuracy, Ant, false) => (5, 5e-4, 1.0, 0.1),
        (BestAccuracy, Ant, true) => (5, 1e-3, 1.0, 0.5),
        (BestAccuracy, Hopper, false) => (3, 1e-2, 1.0, 0.1),
        (BestAccuracy, Hopper, true) => (3, 1e-2, 3.0, 0.3),
    }
}

/// The paper's setting for `env` and `method`: PPO with SB3 defaults for 3M timesteps, the
/// reward model of Table 5 or 6, minibatch 64 (Hopper 4), segment length 1, and the authors'
/// loop ([`super::protocol`]: lagged relabelling, sampled action input, buffer labels).
pub fn paper(env: EnvName, method: Method, criterion: Criterion, seed: u64) -> RlhfConfig {
    let (epochs, lr, tau_max, rho0) = table(env, method, criterion);
    RlhfConfig {
        ppo: PpoConfig { env, seed, total_timesteps: 3_000_000, ..PpoConfig::default() },
        reward_model: {
            // Table 5's choices on top of the defaults (τ0 0.1, Newton K = 3 from τ = 1, width
            // 64, one-step segments: the paper's robotic-control setting).
            let defaults = RewardModelConfig::default();
            RewardModelConfig {
                method,
                adaptive: AdaptiveConfig { tau_max, rho0, ..defaults.adaptive },
                epochs,
                lr,
                batch_size: if env == EnvName::Hopper { 4 } else { defaults.batch_size },
                ..defaults
            }
            .with_method(method)
        },
        record_pairs_every: 0,
    }
}

/// [`paper`]'s hyperparameters on a 20,480-timestep budget with 2 evaluation episodes every
/// 10,240 steps: for CI and a first look, not for conclusions.
pub fn quick(env: EnvName, method: Method, seed: u64) -> RlhfConfig {
    let mut c = paper(env, method, Criterion::BestReturn, seed);
    c.ppo.total_timesteps = 20_480;
    c.ppo.eval_every = 10_240;
    c.ppo.eval_episodes = 2;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_presets_are_tables_5_and_6() {
        let c = paper(EnvName::HalfCheetah, Method::AdaPref, Criterion::BestReturn, 0);
        assert_eq!((c.reward_model.epochs, c.reward_model.lr), (3, 1e-3));
        assert_eq!(
            (c.reward_model.adaptive.tau_max, c.reward_model.adaptive.rho0, c.reward_model.adaptive.tau0),
            (3.0, 0.5, 0.1)
        );
        assert_eq!(c.ppo.total_timesteps, 3_000_000);
        let h = paper(EnvName::Hopper, Method::AdaPref, Criterion::BestAccuracy, 0);
        assert_eq!((h.reward_model.epochs, h.reward_model.lr, h.reward_model.batch_size), (3, 1e-2, 4));
        assert_eq!((h.reward_model.adaptive.tau_max, h.reward_model.adaptive.rho0), (3.0, 0.3));
        let a = paper(EnvName::Ant, Method::Pref, Criterion::BestReturn, 0);
        assert_eq!((a.reward_model.epochs, a.reward_model.lr), (1, 5e-4));
        for env in EnvName::ALL {
            for m in [Method::Pref, Method::AdaPref, Method::AdaPrefQuad] {
                for cr in [Criterion::BestReturn, Criterion::BestAccuracy] {
                    let c = paper(env, m, cr, 1);
                    assert!(c.reward_model.validate().is_ok(), "{env:?} {m:?} {cr:?}");
                    // The config states the regulariser the method trains.
                    if let Some(r) = m.regularizer() {
                        assert_eq!(c.reward_model.adaptive.regularizer, r);
                    }
                }
            }
        }
        assert_eq!(quick(EnvName::Ant, Method::Pref, 0).ppo.total_timesteps, 20_480);
    }
}
