//! The hop-rate comparison: does adapref's PPO learn to hop on Hopper as often as
//! Stable-Baselines3's on the same env? Hopper's seeds split into those that learn to hop and
//! those that collapse, so the quantity is the share of seeds that hop; a mean return mixes
//! the two clusters.
//!
//! The protocol was fixed before the runs (`benches/learning_parity.sh hop-rate`): PPO on the
//! true reward with SB3's defaults, 300k timesteps; 10 deterministic evaluation episodes every
//! 50k, and 20 more of the final policy at the end; a seed **hops** when the mean return of
//! those final 20 episodes is above [`HOPS_ABOVE`]. adapref's runs are
//! `<dir>/adapref-hopper-s<seed>/final_eval.json` (`adapref ppo --final-eval-episodes 20`); SB3's (2.3.2, through `adapref env-server`) are
//! `<dir>/sb3-adapref-hopper-s<seed>.json` with their `final` episodes.
//!
//! Per stack: the count and its Clopper–Pearson 95% interval; between the stacks: Fisher's
//! exact p, and the design's power ([`crate::stats::fisher_power`]) to tell a 50% rate from
//! 85% at the seed counts run.

use std::path::Path;

use polars::prelude::*;

use crate::stats::{Count, clopper_pearson, fisher_exact, fisher_power};
use crate::store::StoreError;

/// A seed hops when its final mean return is above this (fixed before the runs).
pub const HOPS_ABOVE: f64 = 1500.0;

/// The two rates the design's power is stated for (50% against 85%).
pub const POWER_RATES: (f64, f64) = (0.5, 0.85);

/// The stacks, in table order.
pub const STACKS: [&str; 2] = ["adapref", "sb3-adapref"];

/// One row per finished run under `dir`: `stack, seed, final_return, final_length, hops`
/// (`final_length` the mean episode length of the final episodes). A missing folder is no runs;
/// an SB3 file without its `final` episodes is refused by name.
///
/// # Errors
/// An unreadable or malformed run file.
pub fn hop_rate_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    let mut runs =
        super::final_evals::final_evals_frame(dir, "hopper", &STACKS, "benches/learning_parity.sh hop-rate")?;
    let pol = |source| StoreError::Polars { path: dir.to_path_buf(), source };
    let hops: Vec<bool> = crate::store::num_column(&runs, "final_return")
        .map_err(pol)?
        .iter()
        .map(|&x| x > HOPS_ABOVE)
        .collect();
    runs.with_column(Column::new("hops".into(), hops)).map_err(pol)?;
    Ok(runs)
}

/// The comparison: per stack its seeds, hopping seeds, rate and Clopper–Pearson 95% interval,
/// and the median final return; the Fisher p and the power of the design at [`POWER_RATES`]
/// (the same for both rows: they belong to the pair).
pub fn hop_rate_table_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let mut counts = vec![];
    let mut medians = vec![];
    for s in STACKS {
        let v = super::final_evals::finals_of(runs, s)?;
        let k = v.iter().filter(|r| **r > HOPS_ABOVE).count() as u64;
        counts.push(Count { k, n: v.len() as u64 });
        let mut sorted = v.clone();
        sorted.sort_by(f64::total_cmp);
        medians.push(if sorted.is_empty() {
            f64::NAN
        } else {
            let m = sorted.len() / 2;
            if sorted.len() % 2 == 1 { sorted[m] } else { 0.5 * (sorted[m - 1] + sorted[m]) }
        });
    }
    let both = counts.iter().all(|c| c.n > 0);
    let p = if both { fisher_exact(counts[0], counts[1]) } else { f64::NAN };
    let power = if both {
        fisher_power(counts[0].n, POWER_RATES.0, counts[1].n, POWER_RATES.1, crate::stats::ALPHA)
    } else {
        f64::NAN
    };
    let ci: Vec<(f64, f64)> = counts
        .iter()
        .map(|c| {
            if c.n == 0 {
                (f64::NAN, f64::NAN)
            } else {
                let i = clopper_pearson(*c, 0.95);
                (i.lo, i.hi)
            }
        })
        .collect();
    df!(
        "stack" => STACKS.to_vec(),
        "seeds" => counts.iter().map(|c| c.n).collect::<Vec<_>>(),
        "hops" => counts.iter().map(|c| c.k).collect::<Vec<_>>(),
        "rate" => counts.iter().map(|c| if c.n == 0 { f64::NAN } else { c.rate() }).collect::<Vec<_>>(),
        "ci_lo" => ci.iter().map(|c| c.0).collect::<Vec<_>>(),
        "ci_hi" => ci.iter().map(|c| c.1).collect::<Vec<_>>(),
        "median_return" => medians,
        "fisher_p" => vec![p; 2],
        "power" => vec![power; 2],
    )
}
