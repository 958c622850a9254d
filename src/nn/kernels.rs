//! The dense-layer kernels of [`super::Mlp`]: one register-blocked matrix product
//! `C += A · B` and a vectorised `tanh`.
//!
//! Every layer's forward pass (`Y = b + X W`), weight gradient (`∂W += Xᵀ Δ`) and input
//! gradient (`∂X = Δ Wᵀ`) is this one product, on row-major contiguous buffers. Each element
//! of `C` is accumulated over `k` in ascending order, one fused multiply-add per term
//! (`c ← fma(a, b, c)`, rounded once, as IEEE 754 defines it). The result is therefore the same
//! bits whatever the tile shape or the SIMD width: the AVX-512F and AVX2+FMA builds, chosen at
//! run time, and the portable build (which calls libm's exact `fmaf`, correct but slow, on a
//! CPU without FMA) agree exactly (tested). The bits differ from the pre-issue-14 kernels,
//! which rounded the product and the sum separately.
//!
//! At PPO's sizes (batch 64, width 64) this measures faster than ndarray's `dot`
//! (`matrixmultiply`, which packs its operands first): `cargo bench --bench mlp`, BENCHMARKS.md.

/// Rows of `C` held in registers at once.
const MR: usize = 4;

/// The SIMD level the `nn` kernels are compiled for and dispatched to at run time (the same
/// bits on every level).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Simd {
    /// AVX-512F (which implies FMA).
    Avx512,
    /// AVX2 with FMA.
    Avx2Fma,
    /// Baseline x86-64 or another architecture.
    Portable,
}

impl Simd {
    /// This CPU's level (`is_x86_feature_detected!` caches its answer).
    #[inline]
    pub(crate) fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                return Simd::Avx2Fma;
            }
        }
        Simd::Portable
    }
}

/// `c[m × n] += a[m × k] · b[k × n]`, all row-major and contiguous; every `c[i, j]` is
/// `c[i, j] + a[i, 0] b[0, j] + a[i, 1] b[1, j] + …` evaluated left to right.
pub fn gemm_acc(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n, "gemm_acc: buffers too small");
    if n < 16 && m >= 8 {
        padded::<false>(m, k, n, a, b, c);
        return;
    }
    gemm_dispatch::<false>(m, k, n, a, b, c);
}

/// `c[m × n] += xᵀ · b[k × n]` for `x` stored `k × m` (row-major): the weight gradient
/// `∂W += Xᵀ Δ` without transposing the activations. Same order of sums as [`gemm_acc`]
/// on the transposed matrix, so the same bits.
pub fn gemm_tn_acc(m: usize, k: usize, n: usize, x: &[f32], b: &[f32], c: &mut [f32]) {
    assert!(x.len() >= m * k && b.len() >= k * n && c.len() >= m * n, "gemm_tn_acc: buffers too small");
    if n < 16 && m >= 8 {
        padded::<true>(m, k, n, x, b, c);
        return;
    }
    gemm_dispatch::<true>(m, k, n, x, b, c);
}

/// A product too narrow for SIMD across its columns (an output layer of 6 actions or 1
/// value): `B` and `C` padded with zero columns to 16, multiplied, and the `n` real columns
/// copied back. Each column of `C` is computed independently, so its bits are unchanged.
fn padded<const TA: bool>(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    const P: usize = 16;
    let mut bp = vec![0.0f32; k * P];
    for (dst, src) in bp.chunks_exact_mut(P).zip(b.chunks_exact(n)) {
        dst[..n].copy_from_slice(src);
    }
    let mut cp = vec![0.0f32; m * P];
    for (dst, src) in cp.chunks_exact_mut(P).zip(c.chunks_exact(n)) {
        dst[..n].copy_from_slice(src);
    }
    gemm_dispatch::<TA>(m, k, P, a, &bp, &mut cp);
    for (dst, src) in c.chunks_exact_mut(n).zip(cp.chunks_exact(P)) {
        dst.copy_from_slice(&src[..n]);
    }
}

fn gemm_dispatch<const TA: bool>(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    match Simd::detect() {
        // SAFETY: the CPU supports AVX-512F (detected).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { gemm_avx512::<TA>(m, k, n, a, b, c) },
        // SAFETY: the CPU supports AVX2 and FMA (detected).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2Fma => unsafe { gemm_avx2::<TA>(m, k, n, a, b, c) },
        _ => gemm_body::<16, TA>(m, k, n, a, b, c),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn gemm_avx512<const TA: bool>(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    gemm_body::<64, TA>(m, k, n, a, b, c);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gemm_avx2<const TA: bool>(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
    gemm_body::<32, TA>(m, k, n, a, b, c);
}

/// The product in column panels `NR` wide (then 16, 8 and single columns for the rest), each
/// panel in blocks of [`MR`] rows whose accumulators stay in registers over the whole `k` loop.
/// `TA`: `a` is stored transposed (`k × m`).
#[inline(always)]
fn gemm_body<const NR: usize, const TA: bool>(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
) {
    let mut j = 0;
    while j + NR <= n {
        panel::<NR, TA>(m, k, n, j, a, b, c);
        j += NR;
    }
    while j + 16 <= n {
        panel::<16, TA>(m, k, n, j, a, b, c);
        j += 16;
    }
    while j + 8 <= n {
        panel::<8, TA>(m, k, n, j, a, b, c);
        j += 8;
    }
    while j < n {
        panel::<1, TA>(m, k, n, j, a, b, c);
        j += 1;
    }
}

#[inline(always)]
fn panel<const W: usize, const TA: bool>(
    m: usize,
    k: usize,
    n: usize,
    j: usize,
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
) {
    let mut i = 0;
    while i + MR <= m {
        tile::<MR, W, TA>(m, k, n, i, j, a, b, c);
        i += MR;
    }
    while i < m {
        tile::<1, W, TA>(m, k, n, i, j, a, b, c);
        i += 1;
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tile<const R: usize, const W: usize, const TA: bool>(
    m: usize,
    k: usize,
    n: usize,
    i: usize,
    j: usize,
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
) {
    let mut acc = [[0.0f32; W]; R];
    for (r, row) in acc.iter_mut().enumerate() {
        row.copy_from_slice(&c[(i + r) * n + j..(i + r) * n + j + W]);
    }
    for kk in 0..k {
        let brow: &[f32; W] = b[kk * n + j..kk * n + j + W].try_into().expect("W columns");
        let xs: [f32; R] = if TA {
            a[kk * m + i..kk * m + i + R].try_into().expect("R rows")
        } else {
            std::array::from_fn(|r| a[(i + r) * k + kk])
        };
        for r in 0..R {
            for (acc, &bv) in acc[r].iter_mut().zip(brow) {
                *acc = xs[r].mul_add(bv, *acc);
            }
        }
    }
    for (r, row) in acc.iter().enumerate() {
        c[(i + r) * n + j..(i + r) * n + j + W].copy_from_slice(row);
    }
}

/// `dst = srcᵀ` for a row-major `rows × cols` `src` (`dst` is `cols × rows`).
pub fn transpose(rows: usize, cols: usize, src: &[f32], dst: &mut Vec<f32>) {
    const B: usize = 8;
    assert!(src.len() >= rows * cols, "transpose: source too small");
    dst.clear();
    dst.resize(rows * cols, 0.0);
    let (rb, cb) = (rows / B * B, cols / B * B);
    // Whole 8 × 8 blocks through a register-sized buffer, then the ragged edges.
    for r0 in (0..rb).step_by(B) {
        for c0 in (0..cb).step_by(B) {
            let blk: [[f32; B]; B] = std::array::from_fn(|i| {
                src[(r0 + i) * cols + c0..(r0 + i) * cols + c0 + B].try_into().expect("8")
            });
            for jj in 0..B {
                let d: &mut [f32; B] =
                    (&mut dst[(c0 + jj) * rows + r0..(c0 + jj) * rows + r0 + B]).try_into().expect("8");
                for ii in 0..B {
                    d[ii] = blk[ii][jj];
                }
            }
        }
    }
    for r in 0..rows {
        let cstart = if r < rb { cb } else { 0 };
        for cix in cstart..cols {
            dst[cix * rows + r] = src[r * cols + cix];
        }
    }
}

/// `tanh` of every element, in place, to within [`TANH_MAX_ULP`] ulp of libm's `tanhf`.
///
/// A [13/6] rational minimax approximation in f32, `x P(x²) / Q(x²)` on `|x| ≤ 7.905`
/// (beyond which `tanh` rounds to ±1), `x` itself for `|x| < 4·10⁻⁴` (the coefficients are
/// the ones Eigen and XLA use for `tanh`; evaluated here by fused Horner steps). Plain
/// arithmetic, so a loop over a layer's activations compiles to 16-lane SIMD, unlike libm's
/// `tanhf`, which was a third of PPO's time before this kernel. Same bits on every path.
pub fn tanh_in_place(v: &mut [f32]) {
    match Simd::detect() {
        // SAFETY: the CPU supports AVX-512F (detected).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { tanh_avx512(v) },
        // SAFETY: the CPU supports AVX2 and FMA (detected).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2Fma => unsafe { tanh_avx2(v) },
        _ => v.iter_mut().for_each(|x| *x = tanh1(*x)),
    }
}

/// The largest distance of [`tanh_in_place`] from libm's `tanhf`, in units in the last place,
/// over the test's 3·10⁵ arguments (`tanh_stays_within_its_stated_ulp_of_libm`).
pub const TANH_MAX_ULP: i64 = 5;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn tanh_avx512(v: &mut [f32]) {
    v.iter_mut().for_each(|x| *x = tanh1(*x));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn tanh_avx2(v: &mut [f32]) {
    v.iter_mut().for_each(|x| *x = tanh1(*x));
}

/// One element of [`tanh_in_place`].
#[inline(always)]
pub fn tanh1(x: f32) -> f32 {
    const A: [f32; 7] = [
        -2.760_768_5e-16,
        2.000_188e-13,
        -8.604_672e-11,
        5.122_297e-8,
        1.485_722_4e-5,
        6.372_619_3e-4,
        4.893_524_6e-3,
    ];
    const B: [f32; 4] = [1.198_258_4e-6, 1.185_347_1e-4, 2.268_434_6e-3, 4.893_525e-3];
    let xc = x.clamp(-7.905_311, 7.905_311);
    let x2 = xc * xc;
    let p = A[0].mul_add(x2, A[1]);
    let p = p.mul_add(x2, A[2]);
    let p = p.mul_add(x2, A[3]);
    let p = p.mul_add(x2, A[4]);
    let p = p.mul_add(x2, A[5]);
    let p = p.mul_add(x2, A[6]) * xc;
    let q = B[0].mul_add(x2, B[1]);
    let q = q.mul_add(x2, B[2]);
    let q = q.mul_add(x2, B[3]);
    if x.abs() < 4e-4 { x } else { p / q }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn naive(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32]) {
        for i in 0..m {
            for j in 0..n {
                let mut s = c[i * n + j];
                for kk in 0..k {
                    s = a[i * k + kk].mul_add(b[kk * n + j], s);
                }
                c[i * n + j] = s;
            }
        }
    }

    #[test]
    fn every_simd_path_equals_the_naive_product_bit_for_bit() {
        let mut rng = Rng::new(3);
        for &(m, k, n) in &[
            (64, 64, 64),
            (64, 26, 64),
            (1, 26, 64),
            (7, 64, 6),
            (5, 64, 1),
            (64, 64, 6),
            (64, 64, 1),
            (64, 6, 64),
            (9, 3, 23),
            (64, 64, 26),
        ] {
            let a: Vec<f32> = (0..m * k).map(|_| rng.normal() as f32).collect();
            let b: Vec<f32> = (0..k * n).map(|_| rng.normal() as f32).collect();
            let c0: Vec<f32> = (0..m * n).map(|_| rng.normal() as f32).collect();
            let mut want = c0.clone();
            naive(m, k, n, &a, &b, &mut want);
            let mut got = c0.clone();
            gemm_acc(m, k, n, &a, &b, &mut got);
            assert_eq!(got, want, "dispatched {m}×{k}×{n}");
            let mut direct = c0.clone();
            gemm_dispatch::<false>(m, k, n, &a, &b, &mut direct);
            assert_eq!(direct, want, "untransposed {m}×{k}×{n}");
            let mut at = vec![];
            transpose(m, k, &a, &mut at);
            let mut tn = c0.clone();
            gemm_tn_acc(m, k, n, &at, &b, &mut tn);
            assert_eq!(tn, want, "transposed-A {m}×{k}×{n}");
            let mut base = c0.clone();
            gemm_body::<16, false>(m, k, n, &a, &b, &mut base);
            assert_eq!(base, want, "baseline {m}×{k}×{n}");
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                    let mut v = c0.clone();
                    // SAFETY: AVX2 and FMA are present.
                    unsafe { gemm_avx2::<false>(m, k, n, &a, &b, &mut v) };
                    assert_eq!(v, want, "avx2 {m}×{k}×{n}");
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    let mut v = c0.clone();
                    // SAFETY: AVX-512F is present.
                    unsafe { gemm_avx512::<false>(m, k, n, &a, &b, &mut v) };
                    assert_eq!(v, want, "avx512 {m}×{k}×{n}");
                }
            }
        }
    }

    #[test]
    fn tanh_stays_within_its_stated_ulp_of_libm_and_simd_paths_agree() {
        let mut xs: Vec<f32> =
            vec![0.0, -0.0, 1e-30, -1e-8, 2.4e-4, 2.5e-4, 0.5, -1.0, 3.0, 9.0, 9.1, -50.0, f32::INFINITY];
        let mut rng = Rng::new(5);
        xs.extend((0..200_000).map(|_| (rng.normal() * 3.0) as f32));
        xs.extend((0..20_000).map(|_| (rng.normal() * 1e-3) as f32));
        xs.extend((0..80_000).map(|i| -8.0 + 16.0 * i as f32 / 80_000.0));
        let mut got = xs.clone();
        tanh_in_place(&mut got);
        let mut worst = 0;
        for (&x, &y) in xs.iter().zip(&got) {
            let want = x.tanh();
            let ulps = (y.to_bits() as i64 - want.to_bits() as i64).abs();
            worst = worst.max(ulps);
            assert!(ulps <= TANH_MAX_ULP, "tanh({x:e}) = {y:e}, libm {want:e}: {ulps} ulp");
        }
        // The stated bound is the measured one, not a loose ceiling.
        assert_eq!(worst, TANH_MAX_ULP, "update TANH_MAX_ULP to the measured {worst}");
        let scalar: Vec<f32> = xs.iter().map(|&x| tanh1(x)).collect();
        assert_eq!(scalar, got);
        let mut nan = [f32::NAN];
        tanh_in_place(&mut nan);
        assert!(nan[0].is_nan());
    }
}
