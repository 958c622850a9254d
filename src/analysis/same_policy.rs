//! One policy's data on both robots: is our robot's data harder for the reward model when the
//! gait is held fixed?
//!
//! The swap ([`super::peer_swap`], [`super::peer_accuracy`]) ran the authors' code on our robot,
//! and its reward model was less accurate there. But each simulator also trained its own policy,
//! so the rollouts differed twice: in the simulator and in the gait. Here a saved policy (the
//! authors' `best_model.zip`, trained on PyBullet or on our robot) acts on both robots
//! (`benches/authors/same_policy_rollouts.py`), and Pref's and Ada-Pref's reward models (Table 5)
//! train from scratch on each recording, a stage per 2048-step rollout (`adapref rm-probe`,
//! [`crate::rlhf::recorded`]). Fixed on 24 December 2026 after a look at one recording's learning
//! curve (`pybullet-pref-s2` on our robot: the accuracy settles by stage 20 of 50) and before
//! any comparison between the robots:
//!
//! - a recording's **level** of a quantity is the mean over the last half of its stages
//!   ([`late_stages`]), where a fresh reward model has settled, averaged over reward-model seeds;
//! - a policy is the unit: each is recorded on both robots, and a comparison is the paired
//!   sign-flip test over policies of `level(ours) − level(PyBullet)` (exact, `2^n` flips), with
//!   the interval found by inverting it; `differs` where p < 0.05, else `undecided at this n`;
//! - the quantities: each loss's test accuracy, Ada-Pref − Pref (the gap the swap found
//!   closed on our robot), Ada-Pref's mean τ, and the share of steps whose alive term is +1.
//!
//! The first six policies were the runs' best models over 1M steps, and the robots did not
//! differ on them. But the swap's accuracy gap was found early (100k–200k steps), on gaits far
//! from those. Fixed on 24 December 2026 before any early gait was recorded: policies are also
//! probed at two earlier ages ([`gait`]), each age compared on its own with the same test —
//! the best model of a 150k-step run of the authors' code (`…-150k`, trained on either robot)
//! and SB3's untrained policy (`init-…`, the gait of a run's first rollout) — and two more
//! quantities describe the data itself: how often the alive term flips between consecutive
//! steps, and the spread of the step reward (both NaN in probes written before them, which are
//! left out of those rows). The question asked of the early gaits: is Ada-Pref − Pref lower on
//! our robot, as the swap found at 100k–200k (−0.038 in the difference of differences)?
//!
//! Files: `<dir>/<task>/<policy>.on-<engine>.parquet`, engine `pybullet` or `adapref`; a
//! policy without both files is left out.

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;

use crate::stats::{LEVEL, paired_means};
use crate::store::{StoreError, num_column, read_parquet, str_column};

/// The folder under the authors' data (`data/authors/`) that holds the probes.
pub const DIR: &str = "same-policy";

/// The robots a policy is recorded on: PyBullet's and ours.
pub const ENGINES: [&str; 2] = ["pybullet", "adapref"];

/// The stages a recording's level is taken over: the last half of `n` (the stage index runs
/// from 0).
pub fn late_stages(n: usize) -> std::ops::Range<usize> {
    n / 2..n
}

/// How far a policy had trained, from its name: `init-…` untrained, `…-150k` the best model of a
/// 150k-step run, any other the best model of a 1M-step run (module doc). In the table's order.
pub const GAITS: [&str; 3] = ["trained (best of 1M)", "early (best of 150k)", "untrained"];

/// The [`GAITS`] entry of policy `name`.
pub fn gait(name: &str) -> &'static str {
    if name.starts_with("init-") {
        GAITS[2]
    } else if name.ends_with("-150k") {
        GAITS[1]
    } else {
        GAITS[0]
    }
}

/// Every probe's levels: task → policy → robot → [`Levels`].
pub type Probes = BTreeMap<String, BTreeMap<String, BTreeMap<String, Levels>>>;

/// A recording's levels (module doc), NaN where a quantity is missing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Levels {
    /// Pref's test accuracy.
    pub pref: f64,
    /// Ada-Pref's test accuracy.
    pub ada: f64,
    /// Ada-Pref's mean τ over its training pairs.
    pub tau: f64,
    /// The share of steps with the alive term at +1.
    pub alive: f64,
    /// The share of steps whose alive term flipped from the step before.
    pub alive_flips: f64,
    /// The step reward's standard deviation within a rollout.
    pub reward_sd: f64,
}

/// The levels of one `adapref rm-probe` frame (columns `method`, `seed`, `stage`,
/// `test_accuracy`, `tau_mean`, `alive_share`; `alive_flips` and `reward_sd` where the probe
/// wrote them, else NaN).
///
/// # Errors
/// A frame without those columns.
pub fn levels(f: &DataFrame) -> PolarsResult<Levels> {
    let (method, seed, stage) = (str_column(f, "method")?, num_column(f, "seed")?, num_column(f, "stage")?);
    let (acc, tau, alive) =
        (num_column(f, "test_accuracy")?, num_column(f, "tau_mean")?, num_column(f, "alive_share")?);
    let n = stage.iter().fold(0.0f64, |a, &s| a.max(s + 1.0)) as usize;
    let late = late_stages(n);
    let in_late = |i: usize| late.contains(&(stage[i] as usize));
    // Per method: seed → (sum, count) over the late stages; the level is the mean over seeds.
    let level = |m: &str, v: &[f64]| {
        let mut per_seed: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
        for i in (0..f.height()).filter(|&i| method[i] == m && in_late(i) && v[i].is_finite()) {
            let e = per_seed.entry(seed[i] as u64).or_default();
            *e = (e.0 + v[i], e.1 + 1.0);
        }
        let means: Vec<f64> = per_seed.values().map(|(s, c)| s / c).collect();
        if means.is_empty() { f64::NAN } else { means.iter().sum::<f64>() / means.len() as f64 }
    };
    // The rollout statistics are the recording's, the same in every method's and seed's rows.
    let recorded = |v: &[f64]| {
        let late: Vec<f64> = (0..f.height()).filter(|&i| in_late(i)).map(|i| v[i]).collect();
        if late.is_empty() { f64::NAN } else { late.iter().sum::<f64>() / late.len() as f64 }
    };
    let optional = |name: &str| -> PolarsResult<f64> {
        Ok(if f.column(name).is_ok() { recorded(&num_column(f, name)?) } else { f64::NAN })
    };
    Ok(Levels {
        pref: level("pref", &acc),
        ada: level("ada-pref", &acc),
        tau: level("ada-pref", &tau),
        alive: recorded(&alive),
        alive_flips: optional("alive_flips")?,
        reward_sd: optional("reward_sd")?,
    })
}

/// Every probe under `dir` (`<task>/<policy>.on-<engine>.parquet`): task → policy → engine →
/// levels. Nothing when `dir` does not exist.
///
/// # Errors
/// A file that cannot be read or lacks the columns.
pub fn read_probes(dir: &Path) -> Result<Probes, StoreError> {
    let mut out = Probes::new();
    if !dir.is_dir() {
        return Ok(out);
    }
    for task_dir in crate::store::entries(dir)?.into_iter().filter(|p| p.is_dir()) {
        let task = task_dir.file_name().unwrap_or_default().to_string_lossy().into_owned();
        for file in crate::store::entries(&task_dir)? {
            let name = file.file_name().unwrap_or_default().to_string_lossy().into_owned();
            let Some(stem) = name.strip_suffix(".parquet") else { continue };
            let Some((policy, engine)) = stem.rsplit_once(".on-") else {
                return Err(StoreError::Invalid {
                    path: file.clone(),
                    message: "expected a name <policy>.on-<engine>.parquet".into(),
                });
            };
            if !ENGINES.contains(&engine) {
                return Err(StoreError::Invalid {
                    path: file.clone(),
                    message: format!("engine {engine:?}: expected one of {ENGINES:?}"),
                });
            }
            let (df, _) = read_parquet(&file)?;
            let lv = levels(&df).map_err(|source| StoreError::Polars { path: file.clone(), source })?;
            out.entry(task.clone()).or_default().entry(policy.into()).or_default().insert(engine.into(), lv);
        }
    }
    Ok(out)
}

/// The quantities compared, in the table's order: name and how a recording's levels give it.
pub const QUANTITIES: [(&str, fn(&Levels) -> f64); 7] = [
    ("accuracy, Pref", |l| l.pref),
    ("accuracy, Ada-Pref", |l| l.ada),
    ("accuracy, Ada-Pref − Pref", |l| l.ada - l.pref),
    ("mean τ, Ada-Pref", |l| l.tau),
    ("alive share", |l| l.alive),
    ("alive flips per step", |l| l.alive_flips),
    ("step reward's SD", |l| l.reward_sd),
];

/// One row per task, gait ([`GAITS`]) and quantity: the policies of that gait recorded on both
/// robots with the quantity finite on both, the mean level on PyBullet and on ours, and ours −
/// PyBullet with its paired sign-flip interval, p and verdict (module doc). A quantity no
/// policy has is left out.
///
/// # Errors
/// Never for well-formed levels; the frame's construction.
pub fn same_policy_frame(probes: &Probes) -> PolarsResult<DataFrame> {
    let (mut task, mut gaits, mut quantity, mut policies) = (vec![], vec![], vec![], vec![]);
    let (mut pyb, mut ours, mut diff, mut lo, mut hi, mut p, mut verdict) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for ((t, by_policy), g) in probes.iter().flat_map(|tp| GAITS.iter().map(move |g| (tp, *g))) {
        let both: Vec<(&Levels, &Levels)> = by_policy
            .iter()
            .filter(|(name, _)| gait(name) == g)
            .filter_map(|(_, e)| Some((e.get(ENGINES[0])?, e.get(ENGINES[1])?)))
            .collect();
        for (name, of) in QUANTITIES {
            let (x, y): (Vec<f64>, Vec<f64>) = both
                .iter()
                .map(|(b, a)| (of(a), of(b)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .unzip();
            if x.is_empty() {
                continue;
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let test = paired_means(&x, &y, 0x5A3E);
            let ci = test.interval(LEVEL);
            let pv = test.p();
            task.push(t.clone());
            gaits.push(g);
            quantity.push(name);
            policies.push(x.len() as u32);
            pyb.push(mean(&y));
            ours.push(mean(&x));
            diff.push(test.observed);
            lo.push(ci.lo);
            hi.push(ci.hi);
            p.push(pv);
            verdict.push(if pv < crate::stats::ALPHA {
                if test.observed > 0.0 { "differs (higher)" } else { "differs (lower)" }
            } else {
                "undecided at this n"
            });
        }
    }
    df!(
        "task" => task, "gait" => gaits, "quantity" => quantity, "policies" => policies, "pybullet" => pyb, "adapref" => ours,
        "diff" => diff, "diff_lo" => lo, "diff_hi" => hi, "p" => p, "verdict" => verdict,
    )
}

/// One row per task, policy and robot: the recording's levels (for the table's second part).
///
/// # Errors
/// The frame's construction.
pub fn per_policy_frame(probes: &Probes) -> PolarsResult<DataFrame> {
    let rows: Vec<(&String, &String, &String, &Levels)> = probes
        .iter()
        .flat_map(|(t, ps)| ps.iter().flat_map(move |(p, es)| es.iter().map(move |(e, l)| (t, p, e, l))))
        .collect();
    let s = |f: fn(&(&String, &String, &String, &Levels)) -> String| rows.iter().map(f).collect::<Vec<_>>();
    let v = |f: fn(&Levels) -> f64| rows.iter().map(|r| f(r.3)).collect::<Vec<_>>();
    df!(
        "task" => s(|r| r.0.clone()), "gait" => s(|r| gait(r.1).to_string()), "policy" => s(|r| r.1.clone()),
        "engine" => s(|r| r.2.clone()), "pref" => v(|l| l.pref), "ada" => v(|l| l.ada), "tau" => v(|l| l.tau),
        "alive" => v(|l| l.alive), "alive_flips" => v(|l| l.alive_flips), "reward_sd" => v(|l| l.reward_sd),
    )
}
