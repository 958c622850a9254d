//! PPO's loss on one minibatch and its gradient with respect to the network outputs (the
//! action means, the log-std and the values), as Stable-Baselines3's `PPO.train` computes it:
//!
//! `L = L_clip + c_ent · L_ent + c_vf · L_vf`, with
//! - `L_clip = -mean_i min(r_i Â_i, clip(r_i, 1-ε, 1+ε) Â_i)` (Schulman et al. 2017, eq. 7),
//!   `r_i = exp(log π(a_i|s_i) - log π_old(a_i|s_i))`, `Â` the minibatch's advantages
//!   normalised to mean 0 and (unbiased) std 1 (`+1e-8`);
//! - `L_ent = -H(π) = -Σ_j (log σ_j + ½ log 2πe)` (the log-std is state-independent);
//! - `L_vf = mean_i (R_i - V(s_i))²` (no value clipping: SB3's `clip_range_vf = None`).
//!
//! `∂min(u, c)` splits ties evenly between `u` and `c`, as PyTorch's `torch.min` does; inside
//! the clip range `u = c`, so the tie gives `∂/∂r = Â`. Checked against burn's autodiff on
//! random batches, clipped region and ties included (`tests/ppo_loss_matches_burn.rs`).

use ndarray::{Array1, Array2, ArrayView1, ArrayView2};

use super::policy::gaussian_log_prob;

/// One minibatch's data (what the rollout fixed; nothing here is differentiated).
#[derive(Clone, Copy, Debug)]
pub struct LossBatch<'a> {
    /// Sampled (unclipped) actions, `b × act_dim`.
    pub actions: ArrayView2<'a, f32>,
    /// `log π_old(a_i | s_i)`, `b`.
    pub old_log_prob: ArrayView1<'a, f32>,
    /// GAE advantages before normalisation, `b`.
    pub advantages: ArrayView1<'a, f64>,
    /// Returns (value targets), `b`.
    pub returns: ArrayView1<'a, f64>,
}

/// The loss's coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossCoefficients {
    /// Clip range ε.
    pub clip_range: f32,
    /// `c_ent`.
    pub ent_coef: f32,
    /// `c_vf`.
    pub vf_coef: f32,
}

/// The loss's terms on a minibatch (for logging).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossTerms {
    /// `L_clip`.
    pub policy_loss: f64,
    /// `L_vf` (before `c_vf`).
    pub value_loss: f64,
    /// `mean_i (r_i - 1) - log r_i` (SB3's `approx_kl`).
    pub approx_kl: f64,
    /// Samples with `|r_i - 1| > ε`.
    pub clipped: usize,
}

/// `∂L` with respect to the network's outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct LossGradient {
    /// `∂L/∂μ`, `b × act_dim`.
    pub mean: Array2<f32>,
    /// `∂L/∂log σ`, `act_dim`.
    pub log_std: Array1<f32>,
    /// `∂L/∂V`, `b × 1`.
    pub value: Array2<f32>,
}

/// The minibatch's advantages normalised as SB3 does: `(Â - mean) / (std + 1e-8)`, `std` the
/// unbiased one (0 for a single sample).
pub fn normalise_advantages(adv: ArrayView1<'_, f64>) -> Array1<f32> {
    let b = adv.len();
    let mean = adv.sum() / b as f64;
    let sd = if b > 1 {
        (adv.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (b - 1) as f64).sqrt()
    } else {
        0.0
    };
    adv.mapv(|a| ((a - mean) / (sd + 1e-8)) as f32)
}

/// PPO's loss and its gradient for a minibatch whose action means are `mean` (`b × act_dim`)
/// and values `value` (`b × 1`) under log-std `log_std`.
pub fn ppo_loss(
    mean: ArrayView2<'_, f32>,
    log_std: ArrayView1<'_, f32>,
    value: ArrayView2<'_, f32>,
    batch: &LossBatch<'_>,
    k: LossCoefficients,
) -> (LossTerms, LossGradient) {
    let (b, act_dim) = mean.dim();
    assert_eq!(batch.actions.dim(), (b, act_dim), "actions are not b × act_dim");
    assert_eq!(value.dim(), (b, 1), "values are not b × 1");
    assert!(batch.old_log_prob.len() == b && batch.advantages.len() == b && batch.returns.len() == b);
    let eps = k.clip_range;
    let adv = normalise_advantages(batch.advantages);
    let log_std = log_std.as_standard_layout();
    let log_std = log_std.as_slice().expect("standard layout");
    let inv_var: Vec<f32> = log_std.iter().map(|&l| (-2.0 * l).exp()).collect();
    let mut g = LossGradient {
        mean: Array2::zeros((b, act_dim)),
        log_std: Array1::zeros(act_dim),
        value: Array2::zeros((b, 1)),
    };
    let mut t = LossTerms { policy_loss: 0.0, value_loss: 0.0, approx_kl: 0.0, clipped: 0 };
    for r in 0..b {
        let a = batch.actions.row(r);
        let a = a.as_slice().expect("actions in standard layout");
        let m = mean.row(r);
        let m = m.as_slice().expect("means in standard layout");
        let logp = gaussian_log_prob(a, m, log_std);
        let log_ratio = logp - batch.old_log_prob[r];
        let ratio = log_ratio.exp();
        let an = adv[r];
        let unclipped = ratio * an;
        let clipped_term = ratio.clamp(1.0 - eps, 1.0 + eps) * an;
        t.policy_loss -= unclipped.min(clipped_term) as f64;
        t.approx_kl += ((ratio - 1.0) - log_ratio) as f64;
        t.clipped += usize::from((ratio - 1.0).abs() > eps);
        let inside = ratio > 1.0 - eps && ratio < 1.0 + eps;
        // ∂min(u, c)/∂r (ties split evenly), times ∂r/∂log π = r.
        let dr = if unclipped < clipped_term {
            an
        } else if unclipped == clipped_term {
            an * if inside { 1.0 } else { 0.5 }
        } else {
            0.0
        };
        let dlogp = -dr * ratio / b as f32;
        for j in 0..act_dim {
            let diff = a[j] - m[j];
            g.mean[[r, j]] = dlogp * diff * inv_var[j];
            g.log_std[j] += dlogp * (diff * diff * inv_var[j] - 1.0);
        }
        let v = value[[r, 0]];
        let target = batch.returns[r] as f32;
        t.value_loss += ((target - v) as f64).powi(2);
        g.value[[r, 0]] = k.vf_coef * 2.0 * (v - target) / b as f32;
    }
    // ∂(c_ent · L_ent)/∂log σ_j = -c_ent.
    g.log_std.mapv_inplace(|d| d - k.ent_coef);
    let n = b as f64;
    (t.policy_loss, t.value_loss, t.approx_kl) = (t.policy_loss / n, t.value_loss / n, t.approx_kl / n);
    (t, g)
}
