//! Several comparisons in one table: Holm's step-down adjustment (Holm 1979), which keeps the
//! chance of any false rejection in the family at most α without assuming independence.
//!
//! With the `m` p-values sorted, `p_(1) ≤ … ≤ p_(m)`, the adjusted
//! `p̃_(i) = max_{j ≤ i} min(1, (m − j + 1) p_(j))`; a hypothesis is rejected at α when its
//! `p̃ < α`. NaN p-values (comparisons that could not be made) are not in the family.

/// Holm-adjusted p-values, in the order given (NaN stays NaN).
pub fn holm(p: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let m = idx.len();
    let mut out = vec![f64::NAN; p.len()];
    let mut running = 0.0f64;
    for (rank, &i) in idx.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holm_matches_statsmodels() {
        // statsmodels.stats.multitest.multipletests([0.01, 0.04, 0.03, 0.005], method='holm')[1]
        //   = [0.03, 0.06, 0.06, 0.02]
        let h = holm(&[0.01, 0.04, 0.03, 0.005]);
        for (a, b) in h.iter().zip([0.03, 0.06, 0.06, 0.02]) {
            assert!((a - b).abs() < 1e-12, "{h:?}");
        }
        // NaN is outside the family: two p-values, not three.
        let h = holm(&[0.02, f64::NAN, 0.5]);
        assert!((h[0] - 0.04).abs() < 1e-12 && h[1].is_nan() && (h[2] - 0.5).abs() < 1e-12);
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
    }
}
