//! Figure 7: the quadratic regulariser (Ada-Pref-Quad) on Ant, curves and τ analysis.

use super::fig4_tau::tau_figure;
use super::*;

/// Figure 7: the quadratic variant on Ant, learning curves and τ analysis.
pub fn figure7(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Vec<Outcome>, FigureError> {
    let name = "Figure 7 (left): Ada-Pref-Quad learning curve and percentile plot";
    let curves = if has_all(
        &f.curves,
        ExperimentSet::Seg1.as_str(),
        env,
        &[Method::Pref.as_str(), Method::AdaPrefQuad.as_str()],
    ) {
        let title = format!("{env}: Pref vs Ada-Pref-Quad");
        let envs = [env];
        let plot = LearningCurvesPlot {
            curves: &f.curves,
            set: ExperimentSet::Seg1.as_str(),
            methods: &[Method::Pref.as_str(), Method::AdaPrefQuad.as_str()],
            envs: &envs,
            title: &title,
        };
        let files =
            render_png_svg(&out.figure_dir.join(format!("fig7_quadratic_curves_{env}")), (620, 700), &plot)?;
        Outcome::Wrote(FigureReport { name, files })
    } else {
        Outcome::Missing {
            name,
            needs: missing_runs(
                out,
                ExperimentSet::Seg1.as_str(),
                &format!("pref and ada-pref-quad on {env}"),
            ),
        }
    };
    let tau = tau_figure(
        out,
        f,
        env,
        Method::AdaPrefQuad.as_str(),
        "Figure 7 (right): Ada-Pref-Quad τ analysis",
        "fig7_quadratic_tau",
    )?;
    Ok(vec![curves, tau])
}
