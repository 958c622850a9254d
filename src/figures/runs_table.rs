//! The runs table of an RLHF set: per task, method, ρ0 and loop, both kinds of return
//! statistics ([`crate::stats`]), the reward model's test accuracy and the last stage's τ.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::rlhf::{distinct, env_order, select, summarise_curves};
use super::stats::mean_se;
use super::style::method_label;
use super::table::{Align, Table};
use crate::rlhf::Method;
use crate::store::{num_column, num_columns, str_column};

/// Per set, task, method, ρ0 and loop ([`super::rlhf::loop_label`]): both kinds of statistics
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
#[derive(Default)]
struct TableColumns {
    env: Vec<String>,
    method: Vec<String>,
    lp: Vec<String>,
    rho: Vec<f64>,
    seeds: Vec<u32>,
    num: BTreeMap<&'static str, Vec<f64>>,
}

/// The numeric columns of a runs table, in order.
const RUNS_NUMERIC: [&str; 15] = [
    "paper_return",
    "paper_return_std",
    "paper_return_at",
    "final_return",
    "final_ci_lo",
    "final_ci_hi",
    "final_iqm",
    "poi_vs_pref",
    "poi_ci_lo",
    "poi_ci_hi",
    "welch_t",
    "welch_p",
    "test_accuracy",
    "last_tau_mean",
    "last_tau_at_max",
];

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
        let (p, v) = (s.paper, s.versus);
        let values = [
            p.map_or(nan, |p| p.best),
            p.map_or(nan, |p| p.std),
            p.map_or(nan, |p| p.at),
            s.final_mean,
            s.final_ci.lo,
            s.final_ci.hi,
            s.final_iqm,
            v.map_or(nan, |v| v.poi),
            v.map_or(nan, |v| v.poi_ci.lo),
            v.map_or(nan, |v| v.poi_ci.hi),
            v.map_or(nan, |v| v.welch.t),
            v.map_or(nan, |v| v.welch.p),
            mean_se(&acc).0,
            if method != Method::Pref.as_str() { at_last("tau_mean")? } else { nan },
            // The quadratic form has no τmax (τ ≥ τ0 only).
            if method == Method::AdaPref.as_str() { at_last("tau_at_max")? } else { nan },
        ];
        for (name, x) in RUNS_NUMERIC.iter().zip(values) {
            self.num.entry(name).or_default().push(x);
        }
        self.env.push(env.into());
        self.method.push(method.into());
        self.lp.push(lp.into());
        self.rho.push(rho);
        self.seeds.push(s.seeds as u32);
        Ok(())
    }

    fn frame(mut self) -> PolarsResult<DataFrame> {
        let mut cols = vec![
            Column::new("env".into(), self.env),
            Column::new("method".into(), self.method),
            Column::new("loop".into(), self.lp),
            Column::new("rho0".into(), self.rho),
            Column::new("seeds".into(), self.seeds),
        ];
        for name in RUNS_NUMERIC {
            cols.push(Column::new(name.into(), self.num.remove(name).unwrap_or_default()));
        }
        DataFrame::new_infer_height(cols)
    }
}

/// [`runs_table_frame`] as a markdown table.
pub fn runs_table(curves: &DataFrame, stages: &DataFrame, set: &str) -> PolarsResult<String> {
    runs_table_markdown(&runs_table_frame(curves, stages, set)?)
}

/// [`runs_table_table`] as markdown.
pub fn runs_table_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(runs_table_table(f)?.markdown() + "\n")
}

/// A [`runs_table_frame`] as a [`Table`] (both kinds of statistics; see
/// [`crate::stats::CAPTION`]).
pub fn runs_table_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let stats = crate::stats::summary_header("Pref");
    let mut columns: Vec<(&str, Align)> =
        vec![("task", L), ("method", L), ("loop", L), ("ρ0", R), ("seeds", R)];
    columns.extend(stats.iter().map(|h| (h.as_str(), R)));
    columns.extend([("test accuracy", R), ("τ mean (last)", R), ("at τmax (last)", R)]);
    let mut out = Table::new(&columns);
    let (env, method, lp) = (str_column(f, "env")?, str_column(f, "method")?, str_column(f, "loop")?);
    let (seeds, rho) = (num_column(f, "seeds")?, num_column(f, "rho0")?);
    let c: Vec<Vec<f64>> = num_columns(f, &RUNS_NUMERIC)?;
    let col = |name: &str| RUNS_NUMERIC.iter().position(|n| *n == name).expect("a runs-table column");
    for i in 0..f.height() {
        let get = |name: &str| c[col(name)][i];
        let summary = crate::stats::Summary {
            seeds: seeds[i] as usize,
            paper: (!get("paper_return").is_nan()).then(|| crate::stats::PaperReturn {
                best: get("paper_return"),
                at: get("paper_return_at"),
                std: get("paper_return_std"),
            }),
            final_mean: get("final_return"),
            final_ci: crate::stats::Interval { lo: get("final_ci_lo"), hi: get("final_ci_hi") },
            final_iqm: get("final_iqm"),
            versus: (!get("poi_vs_pref").is_nan()).then(|| crate::stats::Versus {
                poi: get("poi_vs_pref"),
                poi_ci: crate::stats::Interval { lo: get("poi_ci_lo"), hi: get("poi_ci_hi") },
                welch: crate::stats::Welch { t: get("welch_t"), df: f64::NAN, p: get("welch_p") },
            }),
        };
        let (tau, at_max) = (get("last_tau_mean"), get("last_tau_at_max"));
        let mut row = vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            lp[i].clone(),
            if rho[i].is_nan() { "–".into() } else { format!("{}", rho[i]) },
            format!("{}", seeds[i]),
        ];
        row.extend(crate::stats::summary_cells(&summary));
        row.extend([
            format!("{:.2}%", 100.0 * get("test_accuracy")),
            if tau.is_nan() { "–".into() } else { format!("{tau:.3}") },
            if at_max.is_nan() { "–".into() } else { format!("{:.1}%", 100.0 * at_max) },
        ]);
        out.row(row);
    }
    Ok(out)
}
