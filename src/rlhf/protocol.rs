//! How the online loop feeds the reward model and PPO (SPEC §5): the three choices where the
//! authors' `OnPolicyAlgorithm.py` and a natural port differ, and the learned-reward remedies
//! that go beyond the paper.
//!
//! The authors' loop, per PPO iteration: collect 2048 steps, predicting each step's reward
//! `r̂_t = f(o_t, a_t)` with the model as it stood *before* this rollout ([`Relabel::Lagged`];
//! the first update uses the untrained model), on the sampled, unclipped action
//! ([`ActionInput::Sampled`]); update PPO on those rewards; then train the model on the
//! rollout's train half, labelled by the buffer's rewards, which carry `γ·V(s_T)` on time-limit
//! truncations ([`LabelReward::Buffer`]).

use crate::ident::identity;
use serde::{Deserialize, Serialize};

identity! {
    /// When the rollout's rewards are predicted, relative to this rollout's reward-model stage.
    #[derive(Default)]
    pub enum Relabel: "relabel order" {
        /// The authors' order: by the model as it stood before this rollout (trained on earlier
        /// rollouts only), as at collection time; the model then trains on this rollout.
        #[default]
        Lagged = "lagged",
        /// Train on this rollout first, then predict its rewards with the fresh model (PPO sees
        /// rewards fitted to half of the transitions it learns from).
        Fresh = "fresh",
    }
}

identity! {
    /// Which action the reward model reads beside the observation.
    #[derive(Default)]
    pub enum ActionInput: "action input" {
        /// The authors': the Gaussian sample, unclipped (`rm_input = cat(obs, actions)`).
        #[default]
        Sampled = "sampled",
        /// The action the env received, clipped to [-1, 1].
        Clipped = "clipped",
    }
}

identity! {
    /// Which per-step reward the teacher's labels (and the test accuracy) are computed from.
    #[derive(Default)]
    pub enum LabelReward: "label reward" {
        /// The authors': the rollout buffer's reward, `r_t + γ·V(s_T)` on a time-limit truncation.
        #[default]
        Buffer = "buffer",
        /// The env's reward `r_t`.
        Env = "env",
    }
}

identity! {
    /// A transform of the predicted rewards before PPO sees them. Beyond the paper (its default is
    /// [`RewardTransform::None`]): remedies for a learned reward's free additive constant.
    #[derive(Default)]
    pub enum RewardTransform: "reward transform" {
        /// The model's predictions as they are (the paper).
        #[default]
        None = "none",
        /// `(r̂ − mean) / std` over the rollout's steps (std floored at 1e-8).
        Standardize = "standardize",
        /// `r̂ − min(0, min over live steps of r̂)`: every live step's reward becomes ≥ 0, so dying
        /// early never pays.
        ShiftLiveNonnegative = "shift-live-nonnegative",
    }
}

impl RewardTransform {
    /// Applies the transform to one rollout's rewards; `terminal[t]` marks the steps that ended
    /// an episode by termination (the others are live).
    pub fn apply(self, rewards: &mut [f64], terminal: &[bool]) {
        match self {
            RewardTransform::None => {}
            RewardTransform::Standardize => {
                let n = rewards.len().max(1) as f64;
                let mean = rewards.iter().sum::<f64>() / n;
                let std = (rewards.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt().max(1e-8);
                rewards.iter_mut().for_each(|r| *r = (*r - mean) / std);
            }
            RewardTransform::ShiftLiveNonnegative => {
                let min_live = rewards
                    .iter()
                    .zip(terminal)
                    .filter(|(_, t)| !**t)
                    .map(|(r, _)| *r)
                    .fold(f64::INFINITY, f64::min);
                let shift = if min_live.is_finite() { min_live.min(0.0) } else { 0.0 };
                rewards.iter_mut().for_each(|r| *r -= shift);
            }
        }
    }
}

/// How the learned reward sits against the true one over a rollout: the least-squares line
/// `r̂ ≈ a·r + b` over live steps, the mean `r̂` on live and on terminal steps, and the offset
/// `b / a`, in true-reward units: the constant the model adds to every step.
///
/// A negative offset below the true live reward turns living into a cost: under a reward
/// fixed only up to a constant, an episode that ends on a fall pays the agent to fall.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffsetFit {
    /// Slope `a` (NaN with fewer than two distinct live true rewards).
    #[serde(with = "crate::store::nan_as_null")]
    pub slope: f64,
    /// Intercept `b`.
    #[serde(with = "crate::store::nan_as_null")]
    pub intercept: f64,
    /// `b / a`.
    #[serde(with = "crate::store::nan_as_null")]
    pub offset: f64,
    /// Mean `r̂` over live steps (NaN if none).
    #[serde(with = "crate::store::nan_as_null")]
    pub live_mean: f64,
    /// Mean `r̂` over terminal steps (NaN if none).
    #[serde(with = "crate::store::nan_as_null")]
    pub terminal_mean: f64,
    /// Mean true reward over live steps.
    #[serde(with = "crate::store::nan_as_null")]
    pub live_true_mean: f64,
    /// Terminal steps in the rollout.
    pub terminal_steps: usize,
}

impl OffsetFit {
    /// All NaN: a stage recorded before this fit existed, or with no steps.
    pub fn missing() -> Self {
        OffsetFit {
            slope: f64::NAN,
            intercept: f64::NAN,
            offset: f64::NAN,
            live_mean: f64::NAN,
            terminal_mean: f64::NAN,
            live_true_mean: f64::NAN,
            terminal_steps: 0,
        }
    }

    /// The fit of predictions `learned` against `truth`, with `terminal` marking terminations.
    pub fn measure(learned: &[f64], truth: &[f64], terminal: &[bool]) -> Self {
        let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
        let (mut x, mut y, mut yt) = (vec![], vec![], vec![]);
        for ((&l, &r), &t) in learned.iter().zip(truth).zip(terminal) {
            if t {
                yt.push(l);
            } else {
                x.push(r);
                y.push(l);
            }
        }
        let (mx, my) = (mean(&x), mean(&y));
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let slope = if x.len() >= 2 && sxx > 0.0 { sxy / sxx } else { f64::NAN };
        let intercept = my - slope * mx;
        OffsetFit {
            slope,
            intercept,
            offset: intercept / slope,
            live_mean: my,
            terminal_mean: mean(&yt),
            live_true_mean: mx,
            terminal_steps: yt.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_fit_recovers_an_exact_affine_map_on_live_steps() {
        let truth = [1.0, 2.0, 3.0, 4.0, -1.0];
        let learned: Vec<f64> = truth.iter().map(|r| 0.5 * r - 2.0).collect();
        let terminal = [false, false, false, false, true];
        let f = OffsetFit::measure(&learned, &truth, &terminal);
        assert!((f.slope - 0.5).abs() < 1e-12 && (f.intercept + 2.0).abs() < 1e-12);
        assert!((f.offset + 4.0).abs() < 1e-12);
        assert!((f.live_mean - (0.5 * 2.5 - 2.0)).abs() < 1e-12);
        assert_eq!((f.terminal_mean, f.terminal_steps), (-2.5, 1));
    }

    #[test]
    fn shift_makes_every_live_reward_nonnegative_and_keeps_differences() {
        let mut r = vec![-3.0, -1.0, 2.0, -9.0];
        let terminal = [false, false, false, true];
        RewardTransform::ShiftLiveNonnegative.apply(&mut r, &terminal);
        assert_eq!(r, vec![0.0, 2.0, 5.0, -6.0]);
        let mut positive = vec![1.0, 2.0];
        RewardTransform::ShiftLiveNonnegative.apply(&mut positive, &[false, false]);
        assert_eq!(positive, vec![1.0, 2.0]);
    }

    #[test]
    fn standardize_gives_zero_mean_unit_variance() {
        let mut r = vec![1.0, 2.0, 3.0, 6.0];
        RewardTransform::Standardize.apply(&mut r, &[false; 4]);
        let m = r.iter().sum::<f64>() / 4.0;
        let v = r.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 4.0;
        assert!(m.abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
    }
}
