//! The reward model on one policy's data from both robots ([`crate::analysis::same_policy`])
//! as a document: the paired comparisons, then every recording's levels.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::same_policy::late_stages;
use crate::figures::cells::{FrameRow, fixed};
use crate::figures::table::{Align, Block, Table, TableDoc};
use crate::store::str_column;

/// A [`crate::analysis::same_policy::same_policy_frame`] and its
/// [`crate::analysis::same_policy::per_policy_frame`] as one captioned document.
///
/// # Errors
/// A frame without the expected columns.
pub fn same_policy_doc(f: &DataFrame, per_policy: &DataFrame, dir: &Path) -> PolarsResult<TableDoc> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("task", L),
        ("gait", L),
        ("quantity", L),
        ("policies", R),
        ("on PyBullet", R),
        ("on ours", R),
        ("ours − PyBullet [95% CI], p", R),
        ("verdict", L),
    ]);
    let (task, gait, quantity, verdict) = (
        str_column(f, "task")?,
        str_column(f, "gait")?,
        str_column(f, "quantity")?,
        str_column(f, "verdict")?,
    );
    for i in 0..f.height() {
        let r = FrameRow { frame: f, i };
        t.row(vec![
            task[i].clone(),
            gait[i].clone(),
            quantity[i].clone(),
            format!("{}", r.get("policies")?),
            fixed(r.get("pybullet")?, 3),
            fixed(r.get("adapref")?, 3),
            r.ci_p("diff", "diff_lo", "diff_hi", "p", 1.0, 3)?,
            verdict[i].clone(),
        ]);
    }
    let mut levels = Table::new(&[
        ("task", L),
        ("policy", L),
        ("robot", L),
        ("accuracy, Pref", R),
        ("accuracy, Ada-Pref", R),
        ("mean τ, Ada-Pref", R),
        ("alive share", R),
        ("alive flips per step", R),
        ("step reward's SD", R),
    ]);
    let (task, policy, engine) = (
        str_column(per_policy, "task")?,
        str_column(per_policy, "policy")?,
        str_column(per_policy, "engine")?,
    );
    for i in 0..per_policy.height() {
        let r = FrameRow { frame: per_policy, i };
        levels.row(vec![
            task[i].clone(),
            policy[i].clone(),
            engine[i].clone(),
            fixed(r.get("pref")?, 3),
            fixed(r.get("ada")?, 3),
            fixed(r.get("tau")?, 3),
            fixed(r.get("alive")?, 3),
            fixed(r.get("alive_flips")?, 3),
            fixed(r.get("reward_sd")?, 3),
        ]);
    }
    let example = late_stages(50);
    let caption = format!(
        "Is our robot's data harder for the reward model when the gait is held fixed? Saved policies (the \
         authors' `best_model.zip`: `pybullet-…` trained by their code on PyBullet 3.2.7, `adapref-…` by the same \
         code on our robot) act on both robots, their actions sampled as PPO collects them \
         (`benches/authors/same_policy_rollouts.py`); Pref's and Ada-Pref's reward models (Table 5) train from \
         scratch on each recording, one stage per 2048-step rollout (`adapref rm-probe`; `{}/`). A recording's \
         level: the mean over the last half of its stages (stages {}–{} of 50), then over reward-model seeds. \
         Ours − PyBullet: the mean over policies of each policy's difference, with the 95% interval of the \
         inverted paired sign-flip test and its exact two-sided p; `differs` where p < 0.05, else `undecided at \
         this n`, which is not agreement. Fixed after a look at one recording's learning curve (`pybullet-pref-s2` \
         on ours: the accuracy settles by stage 20) and before any comparison between the robots. The alive share is the share of steps \
         whose alive term is +1 (the cheetah's thighs and shins off the floor): a step that flips it moves the \
         true reward by 2, far more than the other terms do. Each gait is compared on its own (fixed before the \
         early ones were recorded): `trained` the best model of a 1M-step run, `early` of a 150k-step run \
         (`…-150k`), `untrained` SB3's policy at initialisation (`init-…`). An alive flip is a step whose alive \
         term differs from the step before it in the same episode; the step reward's SD is taken within each \
         rollout. Probes recorded before those two were added show – there and are left out of their rows.",
        dir.display(),
        example.start,
        example.end - 1,
    );
    let mut doc = TableDoc::captioned(caption, t);
    doc.0.push(Block::Text("Each recording's levels:".into()));
    doc.0.push(Block::Table(levels));
    Ok(doc)
}
