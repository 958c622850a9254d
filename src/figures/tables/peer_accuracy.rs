//! The three stacks' reward-model accuracy ([`crate::analysis::peer_accuracy`]) as a document.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::peer_accuracy::EARLY;
use crate::analysis::peer_authors::OURS_SET;
use crate::analysis::peer_swap::ON_ADAPREF;
use crate::figures::cells::{FrameRow, fixed};
use crate::figures::table::{Align, Table, TableDoc};
use crate::stats::p_value;
use crate::store::str_column;

/// A [`crate::analysis::peer_accuracy::accuracy_frame`] as a captioned table.
///
/// # Errors
/// A frame without the expected columns.
pub fn accuracy_doc(f: &DataFrame, set: &str, authors_dir: &Path, ours_dir: &Path) -> PolarsResult<TableDoc> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("task", L),
        ("timesteps", L),
        ("seeds, Pref / Ada-Pref: PyBullet; on ours; ours", R),
        ("accuracy, Pref / Ada-Pref: authors' code on PyBullet", R),
        ("on our robot", R),
        ("ours", R),
        ("Ada-Pref − Pref: authors' code on PyBullet [95% CI], p", R),
        ("verdict", L),
        ("on our robot [95% CI], p", R),
        ("verdict", L),
        ("ours [95% CI], p", R),
        ("verdict", L),
        ("the gap's change, simulator [95% t CI]", R),
        ("verdict", L),
        ("the gap's change, learner and loop [95% t CI]", R),
        ("verdict", L),
        ("accuracy, simulator part: Pref, p; Ada-Pref, p", R),
    ]);
    let (env, window) = (str_column(f, "env")?, str_column(f, "window")?);
    let verdict = |c: &str| str_column(f, &format!("{c}_verdict"));
    let (vp, vw, vo, vs, vl) = (
        verdict("pybullet_gap")?,
        verdict("swap_gap")?,
        verdict("ours_gap")?,
        verdict("sim_did")?,
        verdict("loop_did")?,
    );
    for i in 0..f.height() {
        let r = FrameRow { frame: f, i };
        let pair = |s: &str| -> PolarsResult<String> {
            Ok(format!(
                "{} / {}",
                fixed(r.get(&format!("{s}_pref"))?, 3),
                fixed(r.get(&format!("{s}_ada"))?, 3)
            ))
        };
        let seeds = |s: &str| -> PolarsResult<String> {
            Ok(format!("{} / {}", r.get(&format!("{s}_pref_seeds"))?, r.get(&format!("{s}_ada_seeds"))?))
        };
        let gap = |s: &str| {
            r.ci_p(
                &format!("{s}_gap"),
                &format!("{s}_gap_lo"),
                &format!("{s}_gap_hi"),
                &format!("{s}_gap_p"),
                1.0,
                3,
            )
        };
        let did = |s: &str| r.ci(&format!("{s}_did"), &format!("{s}_did_lo"), &format!("{s}_did_hi"), 1.0, 3);
        let part = |m: &str| -> PolarsResult<String> {
            let x = r.get(&format!("sim_{m}_diff"))?;
            Ok(if x.is_nan() {
                "–".into()
            } else {
                format!("{x:+.3}, p {}", p_value(r.get(&format!("sim_{m}_p"))?))
            })
        };
        let k = |x: f64| format!("{}k", fixed(x / 1e3, 0));
        t.row(vec![
            env[i].clone(),
            format!("{} ({}–{}]", window[i], k(r.get("from")?), k(r.get("to")?)),
            format!("{}; {}; {}", seeds("pybullet")?, seeds("swap")?, seeds("ours")?),
            pair("pybullet")?,
            pair("swap")?,
            pair("ours")?,
            gap("pybullet")?,
            vp[i].clone(),
            gap("swap")?,
            vw[i].clone(),
            gap("ours")?,
            vo[i].clone(),
            did("sim")?,
            vs[i].clone(),
            did("loop")?,
            vl[i].clone(),
            format!("{}; {}", part("pref")?, part("ada")?),
        ]);
    }
    let caption = format!(
        "Does Ada-Pref's reward model learn faster than Pref's, and on which simulator? The reward model's test \
         accuracy (the share of held-out pairs from the current rollout whose better transition by the true \
         reward it scores at least as high) in the swap's three stacks at {set}: the authors' unchanged code on \
         PyBullet 3.2.7 (`{a}/rlhf/{set}/`), the same code on our robot (`{a}/{ON_ADAPREF}/{set}/`) and our port \
         (`{o}/rlhf/{OURS_SET}/`), Table 5's settings in all three. Per seed the mean over its reward-model stages \
         in the window, then the mean over seeds. Windows, fixed on 24 December 2026 after a look at the first \
         seeds (on PyBullet 0–5, the swap's Ada-Pref 0–3 and Pref 0–2, ours 0–9; later seeds test them): early \
         ({}k, {}k], where the accuracy climbs fastest, and late, the budget's last half (ours to the first \
         rollout boundary past it). Ada-Pref − Pref per stack: the 95% interval of the inverted label-permutation \
         test and its two-sided p, `differs` where p < 0.05. The gap's change: the simulator's (the gap of the \
         authors' code on our robot minus on PyBullet) and the learner and loop's (ours minus the authors' code on \
         our robot), each a difference in differences with its Welch–Satterthwaite 95% t interval, `differs` where \
         it excludes 0; `undecided at this n` is not agreement. The simulator part of each method's accuracy: on \
         our robot minus on PyBullet, permutation p. Accuracy depends on the rollout it is tested on as well as on \
         the reward model: a simulator whose rollouts spread the true reward more makes its pairs easier.",
        EARLY.0 / 1e3,
        EARLY.1 / 1e3,
        a = authors_dir.display(),
        o = ours_dir.display(),
    );
    Ok(TableDoc::captioned(caption, t))
}
