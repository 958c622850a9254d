//! The paper's statistic scored on seeds that did not choose it.
//!
//! `max_t mean_s R_s(t)` picks the evaluation time on the same seeds it then averages, so it
//! rewards noise: a maximum over ~300 noisy means is optimistic. The **held-out-time estimate**
//! splits the seeds into a selection half `A` (`⌊n/2⌋` seeds) and a scoring half `B`, picks
//! `t* = argmax_t mean_{s∈A} R_s(t)` (the first on ties) and scores `mean_{s∈B} R_s(t*)`;
//! averaged over every split (`C(n, ⌊n/2⌋)`: 252 for 10 seeds). Its expectation is the true
//! mean return at a time chosen from `⌊n/2⌋` seeds, with no selection bias. The **optimism** is
//! the paper's statistic minus this estimate.

/// The held-out-time estimate of `rows` (one row of values at common times per seed; module
/// doc). NaN with fewer than two seeds.
///
/// # Panics
/// If rows differ in length.
pub fn held_out_max_mean(rows: &[&[f64]]) -> f64 {
    let n = rows.len();
    if n < 2 {
        return f64::NAN;
    }
    let t = rows[0].len();
    assert!(rows.iter().all(|r| r.len() == t), "every seed needs the same evaluation times");
    let k = n / 2;
    let total: Vec<f64> = (0..t).map(|j| rows.iter().map(|r| r[j]).sum()).collect();
    let (mut sum, mut splits) = (0.0, 0usize);
    let mut chosen: Vec<usize> = (0..k).collect();
    loop {
        let sel: Vec<f64> = (0..t).map(|j| chosen.iter().map(|&i| rows[i][j]).sum()).collect();
        let best = (0..t).fold(0, |b, j| if sel[j] > sel[b] { j } else { b });
        sum += (total[best] - sel[best]) / (n - k) as f64;
        splits += 1;
        // The next k-combination in lexicographic order.
        let Some(i) = (0..k).rev().find(|&i| chosen[i] < n - k + i) else { break };
        chosen[i] += 1;
        for j in i + 1..k {
            chosen[j] = chosen[j - 1] + 1;
        }
    }
    sum / splits as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_out_estimate_by_hand_and_its_optimism_under_noise() {
        // Two seeds: each picks its own best time, the other scores it.
        // a = (1, 5), b = (3, 2): a picks t=1 → b scores 2; b picks t=0 → a scores 1. Mean 1.5,
        // against the paper's statistic max(2, 3.5) = 3.5.
        let (a, b) = ([1.0, 5.0], [3.0, 2.0]);
        assert_eq!(held_out_max_mean(&[&a, &b]), 1.5);
        // Flat true curves with pure noise: the paper's statistic is biased up, the held-out
        // estimate is not (its mean is 0 up to sampling error).
        let mut rng = crate::rng::Rng::new(3);
        let (mut paper, mut held) = (0.0, 0.0);
        for _ in 0..400 {
            let rows: Vec<Vec<f64>> = (0..6).map(|_| (0..30).map(|_| rng.normal()).collect()).collect();
            let r: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
            held += held_out_max_mean(&r) / 400.0;
            let means: Vec<f64> = (0..30).map(|j| r.iter().map(|x| x[j]).sum::<f64>() / 6.0).collect();
            paper += means.iter().copied().fold(f64::MIN, f64::max) / 400.0;
        }
        assert!(held.abs() < 0.08, "held-out mean {held}");
        // E max of 30 N(0, 1/6) ≈ 2.04/√6 ≈ 0.83.
        assert!(paper > 0.7, "paper's statistic {paper}");
    }
}
