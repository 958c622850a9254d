//! Branch-free, vectorisable `exp` and `log1p` on the ranges the τ solver needs, and the
//! projected Newton step built on them.
//!
//! libm's `exp` and `log1p` are opaque calls that keep the compiler from vectorising a loop
//! over pairs. These kernels are plain arithmetic (Cody–Waite range reduction and Horner
//! polynomials, selects instead of branches), so a loop over pairs compiles to SIMD. They are
//! accurate to a few ulp (tested against libm), and every τ computation in the crate, per pair
//! or batched, goes through them, so the two paths agree bit for bit.

use std::f64::consts::{LN_2, LOG2_E};

/// `e^x` for `x ≤ 0` (and `x` not NaN); 0 below `-708` where `e^x` would be subnormal.
///
/// `x = n ln 2 + r`, `|r| ≤ ln 2 / 2`, `e^r` by its Taylor polynomial to degree 13 (truncation
/// < 4e-18 relative), then `2^n` put into the exponent bits.
#[inline(always)]
pub(crate) fn exp_nonpos(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: adding it rounds to an integer.
    const LN2_HI: f64 = 0.693_147_180_369_123_8; // fdlibm: 0x3fe62e42fee00000
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10; // fdlibm: 0x3dea39ef35793c76
    let xc = x.max(-708.0);
    let t = xc * LOG2_E + SHIFT;
    let n = t - SHIFT;
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    // Taylor coefficients 1/k!, k = 13 … 2.
    let mut p = 1.0 / 6_227_020_800.0;
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
    ] {
        p = p * r + c;
    }
    let er = (p * r + 1.0) * r + 1.0;
    let ni = (t.to_bits() as i64).wrapping_sub(SHIFT.to_bits() as i64);
    let scale = f64::from_bits((ni.wrapping_add(1023) as u64) << 52);
    if x < -708.0 { 0.0 } else { er * scale }
}

/// `log(1 + e)` for `e ∈ [0, 1]`.
///
/// `1 + e = 2^k m` with `m ∈ [1/√2, √2]`, `log m = 2 atanh(s)`, `s = (m-1)/(m+1)` computed
/// from `e` directly (`e/(2+e)` or `(e-1)/(e+3)`), so tiny `e` keeps full relative precision;
/// `|s| ≤ 0.1716` and the odd series to `s^23` truncates below 1e-18.
#[inline(always)]
pub(crate) fn log1p_unit(e: f64) -> f64 {
    const SQRT2_M1: f64 = std::f64::consts::SQRT_2 - 1.0;
    let big = e > SQRT2_M1;
    let num = if big { e - 1.0 } else { e };
    let den = if big { e + 3.0 } else { e + 2.0 };
    let s = num / den;
    let z = s * s;
    // 2 atanh(s) = 2 Σ s^(2j+1) / (2j+1), j = 0 … 11.
    let mut p = 1.0 / 23.0;
    for c in [
        1.0 / 21.0,
        1.0 / 19.0,
        1.0 / 17.0,
        1.0 / 15.0,
        1.0 / 13.0,
        1.0 / 11.0,
        1.0 / 9.0,
        1.0 / 7.0,
        1.0 / 5.0,
        1.0 / 3.0,
    ] {
        p = p * z + c;
    }
    let log_m = 2.0 * s + 2.0 * s * (z * p);
    if big { LN_2 + log_m } else { log_m }
}

/// `(H(σ(u)), σ(u)(1-σ(u)))` from `e = e^{-|u|}`: `H = log1p(e) + |u| e/(1+e)`,
/// variance `e/(1+e)²`.
#[inline(always)]
pub(crate) fn entropy_variance(u: f64) -> (f64, f64) {
    let a = u.abs();
    let e = exp_nonpos(-a);
    let q = 1.0 / (1.0 + e);
    let small = e * q;
    (log1p_unit(e) + a * small, small * q)
}

/// The parameters one projected Newton step needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepParams {
    pub tau0: f64,
    pub hi: f64,
    pub rho0: f64,
}

/// One projected Newton step (eq. 8–9). `QUAD` selects the quadratic regulariser.
#[inline(always)]
pub(crate) fn newton_step<const QUAD: bool>(p: StepParams, d: f64, tau: f64) -> f64 {
    let (g, h) = grad_hess::<QUAD>(p.rho0, d, tau);
    (tau - g / h).max(p.tau0).min(p.hi)
}

/// `(∂ℓ/∂τ, ∂²ℓ/∂τ²)` of the linear (`QUAD = false`) or quadratic form.
#[inline(always)]
pub(crate) fn grad_hess<const QUAD: bool>(rho0: f64, d: f64, tau: f64) -> (f64, f64) {
    let u = d / tau;
    let (entropy, variance) = entropy_variance(u);
    let curv = variance * u * u / tau;
    if QUAD { (entropy - LN_2 + 2.0 * rho0 * tau, curv + 2.0 * rho0) } else { (entropy - LN_2 + rho0, curv) }
}

/// Pairs per block of the batched Newton: d and τ of a block stay in L1 across the K steps.
const BLOCK: usize = 512;

#[inline(always)]
fn newton_batch_body<const QUAD: bool>(p: StepParams, iters: u32, start: f64, d: &[f64], tau: &mut [f64]) {
    for (db, tb) in d.chunks(BLOCK).zip(tau.chunks_mut(BLOCK)) {
        tb.fill(start);
        for _ in 0..iters {
            // Innermost loop over pairs: this is the loop that vectorises.
            for (t, &x) in tb.iter_mut().zip(db) {
                *t = newton_step::<QUAD>(p, x, *t);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn newton_batch_avx512<const QUAD: bool>(p: StepParams, iters: u32, start: f64, d: &[f64], tau: &mut [f64]) {
    newton_batch_body::<QUAD>(p, iters, start, d, tau)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn newton_batch_avx2<const QUAD: bool>(p: StepParams, iters: u32, start: f64, d: &[f64], tau: &mut [f64]) {
    newton_batch_body::<QUAD>(p, iters, start, d, tau)
}

/// K projected Newton steps from `start` for every pair. Uses AVX-512 (8 lanes) or AVX2
/// (4 lanes) when the CPU has them, SSE2 (2 lanes) otherwise. The kernels contain no fused
/// multiply-add, so every path performs the same IEEE operations and gives the same bits.
pub(crate) fn newton_batch<const QUAD: bool>(
    p: StepParams,
    iters: u32,
    start: f64,
    d: &[f64],
    tau: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU supports AVX-512F, checked just above.
        return unsafe { newton_batch_avx512::<QUAD>(p, iters, start, d, tau) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { newton_batch_avx2::<QUAD>(p, iters, start, d, tau) };
    }
    newton_batch_body::<QUAD>(p, iters, start, d, tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn exp_nonpos_is_within_two_ulp_of_libm() {
        let mut worst = 0;
        for i in 0..=2_000_000u32 {
            let x = -708.0 * (i as f64 / 2_000_000.0).powi(2);
            worst = worst.max(ulps(exp_nonpos(x), x.exp()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-800.0), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn log1p_unit_is_within_two_ulp_of_libm() {
        let mut worst = 0;
        for i in 0..=2_000_000u32 {
            let e = (i as f64 / 2_000_000.0).powi(3);
            worst = worst.max(ulps(log1p_unit(e), e.ln_1p()));
        }
        for e in [1e-300, 1e-100, 1e-20, 1e-12, 3e-8] {
            worst = worst.max(ulps(log1p_unit(e), e.ln_1p()));
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(log1p_unit(0.0), 0.0);
    }

    #[test]
    fn every_simd_path_equals_stepping_each_pair() {
        let d: Vec<f64> = (0..1500).map(|i| (i as f64 - 700.0) * 0.013).chain([0.0, 1e6, -1e6]).collect();
        for (quad, p) in [
            (false, StepParams { tau0: 0.1, hi: 5.0, rho0: 0.1 }),
            (true, StepParams { tau0: 0.1, hi: f64::INFINITY, rho0: 0.3 }),
        ] {
            let scalar: Vec<f64> = d
                .iter()
                .map(|&x| {
                    let mut s = 1.0;
                    for _ in 0..3 {
                        s = if quad { newton_step::<true>(p, x, s) } else { newton_step::<false>(p, x, s) };
                    }
                    s
                })
                .collect();
            let run = |f: &dyn Fn(&mut [f64])| {
                let mut tau = vec![0.0; d.len()];
                f(&mut tau);
                tau
            };
            let mut paths: Vec<(&str, Vec<f64>)> = vec![(
                "dispatch",
                run(&|t| {
                    if quad {
                        newton_batch::<true>(p, 3, 1.0, &d, t)
                    } else {
                        newton_batch::<false>(p, 3, 1.0, &d, t)
                    }
                }),
            )];
            paths.push((
                "baseline",
                run(&|t| {
                    if quad {
                        newton_batch_body::<true>(p, 3, 1.0, &d, t)
                    } else {
                        newton_batch_body::<false>(p, 3, 1.0, &d, t)
                    }
                }),
            ));
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: AVX2 is available.
                    paths.push((
                        "avx2",
                        run(&|t| unsafe {
                            if quad {
                                newton_batch_avx2::<true>(p, 3, 1.0, &d, t)
                            } else {
                                newton_batch_avx2::<false>(p, 3, 1.0, &d, t)
                            }
                        }),
                    ));
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: AVX-512F is available.
                    paths.push((
                        "avx512",
                        run(&|t| unsafe {
                            if quad {
                                newton_batch_avx512::<true>(p, 3, 1.0, &d, t)
                            } else {
                                newton_batch_avx512::<false>(p, 3, 1.0, &d, t)
                            }
                        }),
                    ));
                }
            }
            for (name, tau) in paths {
                for i in 0..d.len() {
                    assert_eq!(tau[i].to_bits(), scalar[i].to_bits(), "{name}, quad {quad}, d = {}", d[i]);
                }
            }
        }
    }
}
