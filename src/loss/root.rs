//! A safeguarded Newton/bisection root-finder for increasing scalar functions.

/// A root and the iterations it took.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Root {
    pub x: f64,
    pub iterations: u32,
}

/// Finds `x ∈ [lo, hi]` with `f(x) = 0` for an increasing `f` with `f(lo) ≤ 0 ≤ f(hi)`.
///
/// `fdf(x)` returns `(f(x), f'(x))`. Newton steps are taken from the bracket's midpoint and
/// kept while they stay strictly inside the shrinking bracket; otherwise the step bisects
/// (Numerical Recipes' `rtsafe`). Stops when the step or the bracket is at the resolution of
/// f64 around x, or `f(x) = 0`.
pub(crate) fn safeguarded_root(fdf: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64) -> Root {
    const MAX_ITERS: u32 = 200;
    let mut x = 0.5 * (lo + hi);
    for k in 1..=MAX_ITERS {
        let (f, df) = fdf(x);
        if f == 0.0 {
            return Root { x, iterations: k };
        }
        if f < 0.0 {
            lo = x
        } else {
            hi = x
        }
        let newton = x - f / df;
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        let tol = 2.0 * f64::EPSILON * next.abs().max(f64::MIN_POSITIVE);
        if (next - x).abs() <= tol || hi - lo <= tol {
            return Root { x: next, iterations: k };
        }
        x = next;
    }
    Root { x, iterations: MAX_ITERS }
}
