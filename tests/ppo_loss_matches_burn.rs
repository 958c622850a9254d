//! PPO's hand-written loss gradient (`adapref::ppo::ppo_loss`) equals burn's autodiff of the
//! same loss written as tensors, on random minibatches: ratios near 1 (inside the clip
//! range, where the two arms of the `min` tie), ratios far from 1 (the clipped region), and
//! advantages exactly 0 (a tie outside the range). In burn `min(u, c)` is written
//! `(u + c)/2 - |u - c|/2`, whose gradient splits a tie evenly, as PyTorch's `torch.min` does.

use adapref::loss::to_host;
use adapref::ppo::{LossBatch, LossCoefficients, gaussian_log_prob, normalise_advantages, ppo_loss};
use adapref::rng::Rng;
use burn::tensor::{Device, Tensor, TensorData};
use ndarray::{Array1, Array2};

fn tensor2(values: Vec<f64>, shape: [usize; 2], device: &Device) -> Tensor<2> {
    let like = Tensor::<1>::zeros([1], device);
    Tensor::from_data(TensorData::new(values, shape), (&like.device(), like.dtype()))
}

fn flat(t: Tensor<2>) -> Vec<f64> {
    let n: usize = t.dims().iter().product();
    to_host(&t.reshape([n]))
}

struct Case {
    mean: Array2<f32>,
    log_std: Array1<f32>,
    value: Array2<f32>,
    actions: Array2<f32>,
    old: Array1<f32>,
    adv: Array1<f64>,
    ret: Array1<f64>,
}

/// A minibatch of `b` samples whose old log-probabilities are the current ones shifted by
/// up to `spread` (0: every ratio is exactly 1).
fn case(seed: u64, b: usize, act: usize, spread: f64, zero_advantages: bool) -> Case {
    let mut rng = Rng::new(seed);
    let mut n = |s: f64| (rng.normal() * s) as f32;
    let mean = Array2::from_shape_fn((b, act), |_| n(0.5));
    let log_std = Array1::from_shape_fn(act, |_| n(0.3));
    let value = Array2::from_shape_fn((b, 1), |_| n(1.0));
    let actions = Array2::from_shape_fn((b, act), |(i, j)| mean[[i, j]] + n(1.0) * log_std[j].exp());
    let mut r2 = Rng::new(seed ^ 0xABCD);
    let old = Array1::from_shape_fn(b, |i| {
        let lp = gaussian_log_prob(
            actions.row(i).as_slice().unwrap(),
            mean.row(i).as_slice().unwrap(),
            log_std.as_slice().unwrap(),
        );
        lp + (r2.uniform_in(-spread, spread)) as f32
    });
    // With zero_advantages, the pattern 1, 2, 3, 1, 2, 3, … puts every third sample exactly at
    // the mean (2), so its normalised advantage is exactly 0.
    let adv =
        Array1::from_shape_fn(
            b,
            |i| if zero_advantages { [1.0, 2.0, 3.0][i % 3] } else { r2.normal() * 2.0 },
        );
    let ret = Array1::from_shape_fn(b, |_| r2.normal() * 3.0);
    Case { mean, log_std, value, actions, old, adv, ret }
}

fn check(c: &Case, k: LossCoefficients) -> (usize, usize) {
    let batch = LossBatch {
        actions: c.actions.view(),
        old_log_prob: c.old.view(),
        advantages: c.adv.view(),
        returns: c.ret.view(),
    };
    let (terms, g) = ppo_loss(c.mean.view(), c.log_std.view(), c.value.view(), &batch, k);
    let (b, act) = c.mean.dim();

    let device = Device::flex().autodiff();
    let v64 = |a: &[f32]| a.iter().map(|&x| x as f64).collect::<Vec<_>>();
    let mean = tensor2(v64(c.mean.as_slice().unwrap()), [b, act], &device).require_grad();
    let log_std = tensor2(v64(c.log_std.as_slice().unwrap()), [1, act], &device).require_grad();
    let value = tensor2(v64(c.value.as_slice().unwrap()), [b, 1], &device).require_grad();
    let actions = tensor2(v64(c.actions.as_slice().unwrap()), [b, act], &device);
    let old = tensor2(v64(c.old.as_slice().unwrap()), [b, 1], &device);
    let adv_n = normalise_advantages(c.adv.view());
    let adv = tensor2(v64(adv_n.as_slice().unwrap()), [b, 1], &device);
    let ret = tensor2(c.ret.to_vec(), [b, 1], &device);
    let half_log_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    let z = actions.sub(mean.clone()).mul(log_std.clone().neg().exp());
    let logp = z.clone().mul(z).mul_scalar(-0.5).sub(log_std.clone()).sub_scalar(half_log_2pi).sum_dim(1);
    let ratio = logp.sub(old).exp();
    let eps = k.clip_range as f64;
    let u = ratio.clone().mul(adv.clone());
    let cl = ratio.clamp(1.0 - eps, 1.0 + eps).mul(adv);
    let min = u.clone().add(cl.clone()).mul_scalar(0.5).sub(u.sub(cl).abs().mul_scalar(0.5));
    let policy_loss = min.mean().neg();
    let entropy =
        log_std.clone().add_scalar(0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln()).sum();
    let diff = ret.sub(value.clone());
    let value_loss = diff.clone().mul(diff).mean();
    let loss = policy_loss
        .clone()
        .add(entropy.neg().mul_scalar(k.ent_coef as f64))
        .add(value_loss.clone().mul_scalar(k.vf_coef as f64));
    let grads = loss.backward();

    let close = |mine: f64, burn: f64, what: &str| {
        assert!((mine - burn).abs() < 1e-5 * (1.0 + burn.abs()), "{what}: {mine} vs burn {burn}");
    };
    close(terms.policy_loss, to_host(&policy_loss.reshape([1]))[0], "policy loss");
    close(terms.value_loss, to_host(&value_loss.reshape([1]))[0], "value loss");
    for (i, (m, want)) in g.mean.iter().zip(flat(mean.grad(&grads).unwrap())).enumerate() {
        close(*m as f64, want, &format!("∂μ[{i}]"));
    }
    for (j, (m, want)) in g.log_std.iter().zip(flat(log_std.grad(&grads).unwrap())).enumerate() {
        close(*m as f64, want, &format!("∂logσ[{j}]"));
    }
    for (i, (m, want)) in g.value.iter().zip(flat(value.grad(&grads).unwrap())).enumerate() {
        close(*m as f64, want, &format!("∂V[{i}]"));
    }
    (terms.clipped, b - terms.clipped)
}

const K: LossCoefficients = LossCoefficients { clip_range: 0.2, ent_coef: 0.01, vf_coef: 0.5 };

#[test]
fn gradient_equals_burn_inside_the_clip_range() {
    // Ratios within e^±0.05 of 1: nothing clipped, every min a tie.
    let (clipped, _) = check(&case(1, 64, 6, 0.05, false), K);
    assert_eq!(clipped, 0);
}

#[test]
fn gradient_equals_burn_in_the_clipped_region() {
    let (clipped, inside) = check(&case(2, 64, 3, 0.8, false), K);
    assert!(clipped > 10 && inside > 10, "both regions present: {clipped} clipped, {inside} inside");
}

#[test]
fn gradient_equals_burn_where_advantages_are_exactly_zero() {
    let c = case(3, 48, 6, 0.8, true);
    assert_eq!(normalise_advantages(c.adv.view()).iter().filter(|&&a| a == 0.0).count(), 16);
    check(&c, K);
}

#[test]
fn gradient_equals_burn_at_the_first_minibatch_of_an_update() {
    // Ratio exactly 1 (old = current), as at every update's first minibatch.
    check(&case(4, 64, 6, 0.0, false), LossCoefficients { ent_coef: 0.0, ..K });
}
