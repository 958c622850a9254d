//! The runs table of an RLHF set: per task, method, ρ0 and loop, both kinds of return
//! statistics ([`crate::stats`]), the reward model's test accuracy and the last stage's τ.

use polars::prelude::*;

use super::{distinct, env_order, select, summarise_curves};
use crate::rlhf::Method;
use crate::stats::mean_se;
use crate::store::{NumColumns, num_column};

/// Per set, task, method, ρ0 and loop ([`super::loop_label`]): both kinds of statistics
/// ([`crate::stats::summarise`]: the paper's headline, and the final return with its Student-t
/// interval and IQM; an adaptive row also against the Pref row of the same task and loop:
/// probability of improvement and Welch's p), the mean reward-model test accuracy, and the
/// last stage's mean τ and share at τmax (NaN for Pref): one row per group, in the paper's order.
pub fn runs_table_frame(curves: &DataFrame, stages: &DataFrame, set: &str) -> PolarsResult<DataFrame> {
    let mut t = TableColumns::default();
    let d = select(curves, set, "", "")?;
    let mut loops = distinct(&d, "loop");
    loops.sort_by_key(|l| (l != "authors", l != "port", l.clone()));
    for env in env_order(distinct(&d, "env")) {
        for lp in &loops {
            let by_loop = |df: &DataFrame| -> PolarsResult<DataFrame> {
                let d = select(df, set, &env, "")?;
                let mask = d.column("loop")?.str()?.equal(lp.as_str());
                d.filter(&mask)
            };
            let (cl, sl) = (by_loop(curves)?, by_loop(stages)?);
            let pref = summarise_curves(&cl, set, &env, Method::Pref.as_str())?;
            for m in [Method::Pref.as_str(), Method::AdaPref.as_str(), Method::AdaPrefQuad.as_str()] {
                let dm = select(&cl, set, &env, m)?;
                let mut rhos = if dm.height() > 0 { num_column(&dm, "rho0")? } else { vec![] };
                rhos.sort_by(f64::total_cmp);
                rhos.dedup();
                for rho in rhos {
                    let by_rho = |df: &DataFrame| -> PolarsResult<DataFrame> {
                        let d = select(df, set, &env, m)?;
                        let mask = d.column("rho0")?.f64()?.equal(rho);
                        d.filter(&mask)
                    };
                    let Some(s) = summarise_curves(&by_rho(&cl)?, set, &env, m)? else { continue };
                    let st = by_rho(&sl)?;
                    let ada = m != Method::Pref.as_str();
                    let base: Option<Vec<&[(f64, f64)]>> =
                        pref.as_ref().filter(|_| ada).map(|p| p.curves.iter().map(Vec::as_slice).collect());
                    let own: Vec<&[(f64, f64)]> = s.curves.iter().map(Vec::as_slice).collect();
                    let sum = crate::stats::summarise(&own, base.as_deref());
                    t.push(&env, m, lp, if ada { rho } else { f64::NAN }, &sum, &st)?;
                }
            }
        }
    }
    t.frame()
}

/// The columns of [`runs_table_frame`], filled row by row.
struct TableColumns {
    env: Vec<String>,
    method: Vec<String>,
    lp: Vec<String>,
    rho: Vec<f64>,
    seeds: Vec<u32>,
    num: NumColumns,
}

impl Default for TableColumns {
    fn default() -> Self {
        TableColumns {
            env: vec![],
            method: vec![],
            lp: vec![],
            rho: vec![],
            seeds: vec![],
            num: NumColumns::new(runs_numeric()),
        }
    }
}

/// The numeric columns of a runs table after a [`crate::stats::Summary`]'s
/// ([`crate::stats::SUMMARY_COLUMNS`]): the comparison with Pref, accuracy and τ.
const RUNS_EXTRA: [&str; 8] = [
    "poi_vs_pref",
    "poi_ci_lo",
    "poi_ci_hi",
    "welch_t",
    "welch_p",
    "test_accuracy",
    "last_tau_mean",
    "last_tau_at_max",
];

/// The numeric columns of a runs table, in order.
pub fn runs_numeric() -> Vec<&'static str> {
    crate::stats::SUMMARY_COLUMNS.iter().chain(&RUNS_EXTRA).copied().collect()
}

impl TableColumns {
    fn push(
        &mut self,
        env: &str,
        method: &str,
        lp: &str,
        rho: f64,
        s: &crate::stats::Summary,
        st: &DataFrame,
    ) -> PolarsResult<()> {
        let acc: Vec<f64> = num_column(st, "test_accuracy")?.into_iter().filter(|a| !a.is_nan()).collect();
        let t = num_column(st, "timesteps")?;
        let last = t.iter().copied().fold(f64::MIN, f64::max);
        let at_last = |col: &str| -> PolarsResult<f64> {
            let v = num_column(st, col)?;
            let l: Vec<f64> = v.iter().zip(&t).filter(|(_, t)| **t == last).map(|(v, _)| *v).collect();
            Ok(mean_se(&l).0)
        };
        let nan = f64::NAN;
        let v = s.versus;
        let versus = [
            v.map_or(nan, |v| v.poi),
            v.map_or(nan, |v| v.poi_ci.lo),
            v.map_or(nan, |v| v.poi_ci.hi),
            v.map_or(nan, |v| v.welch.t),
            v.map_or(nan, |v| v.welch.p),
        ];
        let rest = [
            mean_se(&acc).0,
            if method != Method::Pref.as_str() { at_last("tau_mean")? } else { nan },
            // The quadratic form has no τmax (τ ≥ τ0 only).
            if method == Method::AdaPref.as_str() { at_last("tau_at_max")? } else { nan },
        ];
        self.num.push(s.values().into_iter().chain(versus).chain(rest));
        self.env.push(env.into());
        self.method.push(method.into());
        self.lp.push(lp.into());
        self.rho.push(rho);
        self.seeds.push(s.seeds as u32);
        Ok(())
    }

    fn frame(self) -> PolarsResult<DataFrame> {
        let mut cols = vec![
            Column::new("env".into(), self.env),
            Column::new("method".into(), self.method),
            Column::new("loop".into(), self.lp),
            Column::new("rho0".into(), self.rho),
            Column::new("seeds".into(), self.seeds),
        ];
        cols.extend(self.num.into_columns());
        DataFrame::new_infer_height(cols)
    }
}
