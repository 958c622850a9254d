//! Figure 2 (and Appendix D's segment length 25): learning curves and percentile plots of Pref
//! and Ada-Pref on every task.

use super::*;

/// Figure 2 for one set (`seg1`: the main tables' segment length 1; `seg25`: Appendix D).
pub fn figure2(out: &Outputs, f: &RlhfFrames, set: &str) -> Result<Outcome, FigureError> {
    let name = if set == ExperimentSet::Seg25.as_str() {
        "Figure 2 (segment length 25): learning curves and percentile plots"
    } else {
        "Figure 2: learning curves and percentile plots, Pref vs Ada-Pref"
    };
    if !has_all(&f.curves, set, "", &[Method::Pref.as_str(), Method::AdaPref.as_str()]) {
        return Ok(Outcome::Missing { name, needs: missing_runs(out, set, "pref and ada-pref") });
    }
    let title = format!("Pref vs Ada-Pref, online RLHF ({set})");
    let plot = LearningCurvesPlot {
        curves: &f.curves,
        set,
        methods: &[Method::Pref.as_str(), Method::AdaPref.as_str()],
        envs: &[],
        title: &title,
    };
    let cols = plot.envs().len().max(1) as u32;
    let files = render_png_svg(
        &out.figure_dir.join(format!("fig2_learning_curves_{set}")),
        (420 * cols, 700),
        &plot,
    )?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
