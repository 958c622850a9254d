//! The authors' code on our robot ([`crate::analysis::peer_swap`]) as a document.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::peer_authors::OURS_SET;
use crate::analysis::peer_swap::{ESCAPE_TAU, ON_ADAPREF};
use crate::figures::cells::{fixed, signed_ci};
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table, TableDoc};
use crate::stats::p_value;
use crate::store::{num_column, str_column};

/// A [`crate::analysis::peer_swap::swap_frame`] as a captioned table.
///
/// # Errors
/// A frame without the expected columns.
pub fn swap_doc(f: &DataFrame, set: &str, authors_dir: &Path, ours_dir: &Path) -> PolarsResult<TableDoc> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("task", L),
        ("method", L),
        ("seeds: authors on PyBullet, on ours; ours", R),
        ("final: authors' code on PyBullet [95% t CI]", R),
        ("final: authors' code on our robot [95% t CI]", R),
        ("final: ours [95% t CI]", R),
        ("simulator: on ours − on PyBullet [95% CI], p", R),
        ("verdict", L),
        ("learner and loop: ours − authors' on ours [95% CI], p", R),
        ("verdict", L),
        ("pairs at τ0, last quarter: PyBullet / on ours / ours", R),
        ("τ leaves τ0, step (seeds): PyBullet / on ours / ours", R),
        ("τ leaves τ0: simulator, p; learner and loop, p", R),
        ("Ada-Pref − Pref, authors' code on our robot [95% CI], p", R),
        ("verdict", L),
    ]);
    let (env, method) = (str_column(f, "env")?, str_column(f, "method")?);
    let (sim_v, loop_v) = (str_column(f, "sim_verdict")?, str_column(f, "loop_verdict")?);
    let gap_v = str_column(f, "swap_gap_verdict")?;
    let g = |c: &str, i: usize| -> PolarsResult<f64> { Ok(num_column(f, c)?[i]) };
    for i in 0..f.height() {
        let fin = |m: &str| -> PolarsResult<String> {
            let x = g(&format!("{m}_final"), i)?;
            Ok(if x.is_nan() {
                "–".into()
            } else {
                let (lo, hi) = (g(&format!("{m}_lo"), i)?, g(&format!("{m}_hi"), i)?);
                if lo.is_finite() {
                    format!("{} [{}, {}]", fixed(x, 0), fixed(lo, 0), fixed(hi, 0))
                } else {
                    fixed(x, 0)
                }
            })
        };
        let diff = |m: &str| -> PolarsResult<String> {
            let x = g(&format!("{m}_diff"), i)?;
            Ok(if x.is_nan() {
                "–".into()
            } else {
                let (lo, hi, p) =
                    (g(&format!("{m}_lo"), i)?, g(&format!("{m}_hi"), i)?, g(&format!("{m}_p"), i)?);
                format!("{}, p {}", signed_ci(x, lo, hi, 0), p_value(p))
            })
        };
        let share = |c: &str| -> PolarsResult<String> {
            let x = g(c, i)?;
            Ok(if x.is_nan() { "–".into() } else { format!("{:.0}%", 100.0 * x) })
        };
        let escape = |m: &str| -> PolarsResult<String> {
            let x = g(&format!("{m}_escape"), i)?;
            Ok(if x.is_nan() {
                "–".into()
            } else {
                format!("{}k ({})", fixed(x / 1e3, 0), g(&format!("{m}_escaped"), i)?)
            })
        };
        let escape_diff = |m: &str| -> PolarsResult<String> {
            let x = g(&format!("{m}_escape_diff"), i)?;
            Ok(if x.is_nan() {
                "–".into()
            } else {
                format!("{:+.0}k, p {}", x / 1e3, p_value(g(&format!("{m}_escape_p"), i)?))
            })
        };
        t.row(vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}, {}; {}", g("pybullet_seeds", i)?, g("swap_seeds", i)?, g("ours_seeds", i)?),
            fin("pybullet")?,
            fin("swap")?,
            fin("ours")?,
            diff("sim")?,
            sim_v[i].clone(),
            diff("loop")?,
            loop_v[i].clone(),
            format!("{} / {} / {}", share("pybullet_tau0")?, share("swap_tau0")?, share("ours_tau0")?),
            format!("{} / {} / {}", escape("pybullet")?, escape("swap")?, escape("ours")?),
            format!("{}; {}", escape_diff("sim")?, escape_diff("loop")?),
            diff("swap_gap")?,
            gap_v[i].clone(),
        ]);
    }
    let caption = format!(
        "The swap at {set}: the authors' unchanged robotic-control code trained on our robot (`{}/{ON_ADAPREF}/{set}/`; \
         `benches/authors/run_authors.py --env adapref`, their Bullet env id bound to `adapref env-server`) beside \
         the same code on PyBullet 3.2.7 (`{}/rlhf/{set}/`) and our port (`{}/rlhf/{OURS_SET}/`), Table 5's settings \
         in all three. Final: each seed's mean of its last 5 evaluations within the budget; mean with its 95% \
         Student-t interval. Simulator: the authors' code on our robot minus on PyBullet (the learner and loop \
         held); learner and loop: ours minus the authors' code on our robot (the simulator held); each with the \
         95% interval of the inverted label-permutation test and its two-sided p; `differs` where p < 0.05, else \
         `undecided at this n` (not agreement). Pairs at τ0: per seed the mean share of reward-model training \
         pairs whose τ sits at τ0 over the last quarter of the budget, then the mean over seeds (Ada-Pref only). \
         τ leaves τ0: per seed the first reward-model stage whose training pairs' mean τ exceeds {ESCAPE_TAU} (τ's \
         starting value), the budget for a seed that never gets there; the mean over seeds, how many got there, \
         and the two parts' differences with their permutation p (a measure chosen after the swap's first seed). \
         Ada-Pref − Pref: the swap's own gain, tested the same way (the other two stacks' gains are in \
         `table_peer_authors_{set}`).",
        authors_dir.display(),
        authors_dir.display(),
        ours_dir.display(),
    );
    Ok(TableDoc::captioned(caption, t))
}
