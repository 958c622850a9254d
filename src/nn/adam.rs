//! Adam (Kingma & Ba 2015) on a flat parameter vector, as PyTorch implements it, and global
//! gradient-norm clipping (`clip_grad_norm_`).

use serde::{Deserialize, Serialize};

/// Adam's state and hyperparameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// β1. Default 0.9.
    pub beta1: f32,
    /// β2. Default 0.999.
    pub beta2: f32,
    /// ε. PPO (SB3) uses 1e-5.
    pub eps: f32,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u32,
}

impl Adam {
    /// Adam for `n` parameters.
    pub fn new(n: usize, lr: f32, eps: f32) -> Self {
        Adam { lr, beta1: 0.9, beta2: 0.999, eps, m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    /// One step: `p ← p - lr · m̂ / (√v̂ + ε)`.
    pub fn step(&mut self, params: &mut [f32], grad: &[f32]) {
        self.step_parts(&mut [params], grad);
    }

    /// [`Adam::step`] on parameters held in several buffers (e.g. actor, log-std, critic),
    /// laid end to end in the order given; `grad` is their concatenation. The same numbers as
    /// one flat buffer, without copying the parameters in and out.
    pub fn step_parts(&mut self, parts: &mut [&mut [f32]], grad: &[f32]) {
        let n: usize = parts.iter().map(|p| p.len()).sum();
        assert!(
            n == self.m.len() && grad.len() == n,
            "Adam holds {} parameters, got {n} (grad {})",
            self.m.len(),
            grad.len()
        );
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let bc1 = 1.0 - b1.powi(self.t as i32);
        let bc2 = 1.0 - b2.powi(self.t as i32);
        let k = Coefficients { b1, b2, step: self.lr / bc1, bc2_sqrt: bc2.sqrt(), eps: self.eps };
        let mut at = 0;
        for params in parts.iter_mut() {
            let r = at..at + params.len();
            at = r.end;
            let (g, m, v) = (&grad[r.clone()], &mut self.m[r.clone()], &mut self.v[r]);
            match super::kernels::Simd::detect() {
                // SAFETY: the CPU supports AVX-512F (detected).
                #[cfg(target_arch = "x86_64")]
                super::kernels::Simd::Avx512 => unsafe { update_avx512(k, params, g, m, v) },
                // SAFETY: the CPU supports AVX2 (detected with FMA, which this path does not use).
                #[cfg(target_arch = "x86_64")]
                super::kernels::Simd::Avx2Fma => unsafe { update_avx2(k, params, g, m, v) },
                _ => update(k, params, g, m, v),
            }
        }
    }
}

/// One step's scalars.
#[derive(Clone, Copy)]
struct Coefficients {
    b1: f32,
    b2: f32,
    step: f32,
    bc2_sqrt: f32,
    eps: f32,
}

/// The element-wise update. Multiplies, adds, `sqrt` and divisions are each correctly
/// rounded (no fused multiply-add), so the SIMD builds below give the same bits as this one.
#[inline(always)]
fn update(k: Coefficients, params: &mut [f32], grad: &[f32], m: &mut [f32], v: &mut [f32]) {
    for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(m).zip(v) {
        *m = k.b1 * *m + (1.0 - k.b1) * g;
        *v = k.b2 * *v + (1.0 - k.b2) * g * g;
        *p -= k.step * *m / ((*v).sqrt() / k.bc2_sqrt + k.eps);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn update_avx512(k: Coefficients, params: &mut [f32], grad: &[f32], m: &mut [f32], v: &mut [f32]) {
    update(k, params, grad, m, v);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_avx2(k: Coefficients, params: &mut [f32], grad: &[f32], m: &mut [f32], v: &mut [f32]) {
    update(k, params, grad, m, v);
}

/// Scales `grads` (all parameter groups together) so their global L2 norm is at most
/// `max_norm`; returns the norm before clipping.
///
/// The sum of squares runs in f64 over 8 interleaved partial sums (element `j` of each group
/// into lane `j mod 8`), combined in a fixed tree: a fixed order, so the same bits on every
/// CPU, and 8 independent chains instead of one (the sequential sum was latency-bound: ~4
/// cycles per element over PPO's 12k parameters, every minibatch).
pub fn clip_grad_norm(grads: &mut [&mut [f32]], max_norm: f32) -> f32 {
    let mut lanes = [0.0f64; 8];
    for g in grads.iter() {
        let chunks = g.chunks_exact(8);
        let rest = chunks.remainder();
        for c in chunks {
            for (l, &x) in lanes.iter_mut().zip(c) {
                *l += (x as f64) * (x as f64);
            }
        }
        for (l, &x) in lanes.iter_mut().zip(rest) {
            *l += (x as f64) * (x as f64);
        }
    }
    let total = (((lanes[0] + lanes[4]) + (lanes[2] + lanes[6]))
        + ((lanes[1] + lanes[5]) + (lanes[3] + lanes[7])))
        .sqrt() as f32;
    let coef = max_norm / (total + 1e-6);
    if coef < 1.0 {
        for g in grads.iter_mut() {
            g.iter_mut().for_each(|x| *x *= coef);
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_step_moves_each_parameter_by_lr() {
        // With bias correction, step 1 is lr · g / (|g| + ε') ≈ lr · sign(g).
        let mut p = vec![1.0f32, -2.0, 0.5];
        let mut adam = Adam::new(3, 0.1, 1e-8);
        adam.step(&mut p, &[3.0, -0.5, 1e-3]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] + 1.9).abs() < 1e-6 && (p[2] - 0.4).abs() < 1e-4, "{p:?}");
    }

    /// PyTorch's `Adam` written out by hand, step by step, in f64 (bias corrections
    /// `1 - β^t`, `ε` added to `√v̂`): five steps on three parameters with changing gradients.
    #[test]
    fn adam_matches_a_hand_computation_over_several_steps() {
        let grads = [
            [0.3f32, -1.2, 4e-3],
            [0.1, -0.8, -2e-3],
            [-0.4, 0.5, 1e-3],
            [0.2, 0.0, 5e-3],
            [0.9, -0.1, -1e-3],
        ];
        let (lr, eps, b1, b2) = (0.01f64, 1e-5f64, 0.9f64, 0.999f64);
        let mut p = vec![0.5f32, -1.0, 2.0];
        let mut adam = Adam::new(3, lr as f32, eps as f32);
        let (mut hp, mut hm, mut hv) = ([0.5f64, -1.0, 2.0], [0.0f64; 3], [0.0f64; 3]);
        for (t, g) in grads.iter().enumerate() {
            adam.step(&mut p, g);
            let t = (t + 1) as i32;
            for i in 0..3 {
                let gi = g[i] as f64;
                hm[i] = b1 * hm[i] + (1.0 - b1) * gi;
                hv[i] = b2 * hv[i] + (1.0 - b2) * gi * gi;
                let (mh, vh) = (hm[i] / (1.0 - b1.powi(t)), hv[i] / (1.0 - b2.powi(t)));
                hp[i] -= lr * mh / (vh.sqrt() + eps);
            }
            for i in 0..3 {
                assert!((p[i] as f64 - hp[i]).abs() < 1e-6, "step {t}, param {i}: {} vs {}", p[i], hp[i]);
            }
        }
        // The third parameter's tiny gradients still move it by ~lr a step (Adam's scale
        // invariance), which a wrong bias correction or ε placement would break.
        assert!((hp[2] - 2.0).abs() > 1e-3);
    }

    #[test]
    fn every_simd_path_gives_the_same_step() {
        let n = 1037;
        let mut r = crate::rng::Rng::new(4);
        let g: Vec<f32> = (0..n).map(|_| r.normal() as f32).collect();
        let p0: Vec<f32> = (0..n).map(|_| r.normal() as f32).collect();
        let k = Coefficients { b1: 0.9, b2: 0.999, step: 3e-4 / 0.1, bc2_sqrt: 0.001f32.sqrt(), eps: 1e-5 };
        type Update<'a> = &'a dyn Fn(&mut [f32], &mut [f32], &mut [f32]);
        let run = |f: Update| {
            let (mut p, mut m, mut v) = (p0.clone(), vec![0.1f32; n], vec![0.2f32; n]);
            f(&mut p, &mut m, &mut v);
            (p, m, v)
        };
        let base = run(&|p, m, v| update(k, p, &g, m, v));
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 is present.
                assert_eq!(run(&|p, m, v| unsafe { update_avx2(k, p, &g, m, v) }), base);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: AVX-512F is present.
                assert_eq!(run(&|p, m, v| unsafe { update_avx512(k, p, &g, m, v) }), base);
            }
        }
    }

    #[test]
    fn clipping_caps_the_global_norm() {
        let (mut a, mut b) = (vec![3.0f32, 0.0], vec![4.0f32]);
        let n = clip_grad_norm(&mut [&mut a, &mut b], 0.5);
        assert!((n - 5.0).abs() < 1e-6);
        let after = (a[0] * a[0] + b[0] * b[0]).sqrt();
        assert!((after - 0.5).abs() < 1e-5);
        let mut c = vec![0.1f32];
        clip_grad_norm(&mut [&mut c], 0.5);
        assert_eq!(c, vec![0.1]);
    }
}
