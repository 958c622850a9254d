//! Pictures of trained policies (an animated side view per robot) and inline display of any
//! figure in an evcxr notebook.

use std::path::Path;

use super::style::{Plot, register_fonts};
use super::{FigureError, FigureReport, Outcome, Outputs};
use crate::envs::{EnvName, Sim, make_on};
use crate::experiments::ExperimentSet;
use crate::ppo::ActorCritic;
use crate::rlhf::Method;
use crate::store::{StoreError, file};

/// Steps of a trajectory GIF (of the 1000-step episode) and the frame stride.
pub const GIF_STEPS: usize = 300;
/// Every how many steps a frame is drawn.
pub const GIF_EVERY: usize = 3;

/// Draws the first `GIF_STEPS` steps of the deterministic policy saved at `policy` (JSON of
/// an [`ActorCritic`]) on `env`, on the model `sim` it was trained on, from reset seed 0 as an
/// animated GIF at `gif`.
pub fn trajectory_gif(env: EnvName, sim: Sim, policy: &Path, gif: &Path) -> Result<usize, StoreError> {
    let text =
        std::fs::read_to_string(policy).map_err(|source| StoreError::Io { path: policy.into(), source })?;
    let p: ActorCritic = serde_json::from_str(&text)
        .map_err(|e| StoreError::Invalid { path: policy.into(), message: format!("not a policy: {e}") })?;
    let mut e = make_on(env, sim);
    let spec = crate::envs::Env::spec(&e);
    if p.log_std.len() != spec.act_dim {
        return Err(StoreError::Invalid {
            path: policy.into(),
            message: format!(
                "a policy for {} actions, but {} has {}",
                p.log_std.len(),
                env.as_str(),
                spec.act_dim
            ),
        });
    }
    super::render_gif(&mut e, 0, GIF_STEPS, GIF_EVERY, |obs| p.act_deterministic(obs), gif)
}

/// A figure rendered for a notebook: evcxr shows it inline through [`Inline::evcxr_display`].
#[derive(Clone, Debug)]
pub struct Inline(pub String);

impl Inline {
    /// Prints the SVG in evcxr's display protocol.
    pub fn evcxr_display(&self) {
        println!("EVCXR_BEGIN_CONTENT image/svg+xml\n{}\nEVCXR_END_CONTENT", self.0);
    }
}

/// Renders `plot` to an in-memory SVG of `size` pixels (the same drawing as the files).
pub fn inline_svg(size: (u32, u32), plot: &impl Plot) -> Result<Inline, String> {
    register_fonts();
    let mut text = String::new();
    {
        use plotters::prelude::*;
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        plot.draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(Inline(text))
}

/// Trajectory GIFs of the policy saved as `<data>/policies/<env>.json`, or else of the final
/// policy of the `seg1` Ada-Pref run of seed 0 on the task (found by its config, not its name).
pub fn trajectories(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let mut v = vec![];
    let root = out.data_dir.join("rlhf");
    let runs = if root.is_dir() { crate::analysis::rlhf_runs(&root)? } else { vec![] };
    for env in crate::envs::EnvName::ALL {
        let name = "Trajectory of a trained policy (GIF)";
        let saved = out.data_dir.join("policies").join(format!("{}.json", env.as_str()));
        let run = runs
            .iter()
            .find(|r| {
                r.set == ExperimentSet::Seg1.as_str()
                    && r.config.ppo.env == env
                    && r.config.reward_model.method == Method::AdaPref
                    && r.config.ppo.seed == 0
            })
            .map(|r| (r.dir.join(file::POLICY), r.config.ppo.sim));
        // The saved policies were trained on the current model (data/policies/README.md).
        let Some((policy, sim)) =
            std::iter::once((saved.clone(), Sim::default())).chain(run).find(|(p, _)| p.exists())
        else {
            v.push(Outcome::Missing {
                name,
                needs: format!(
                    "{} (see data/policies/README.md) or the seed-0 Ada-Pref run's policy.json under {}/seg1/ \
                     (`adapref figures --rerun quick|reduced|paper --data-dir {}`)",
                    saved.display(),
                    root.display(),
                    out.data_dir.display()
                ),
            });
            continue;
        };
        let gif = out.figure_dir.join(format!("trajectory_{}.gif", env.as_str()));
        trajectory_gif(env, sim, &policy, &gif)?;
        v.push(Outcome::Wrote(FigureReport { name, files: vec![gif] }));
    }
    Ok(v)
}
