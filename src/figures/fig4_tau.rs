//! Figure 4: what τ learns on Ant (histogram, strength vs τ, strength vs the learned gap).

use super::*;

/// Figure 4: Ant's τ histogram and preference strength against τ and the learned gap.
pub fn figure4(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Outcome, FigureError> {
    tau_figure(
        out,
        f,
        env,
        Method::AdaPref.as_str(),
        "Figure 4: τ analysis (histogram, strength vs τ, strength vs gap)",
        "fig4_tau_analysis",
    )
}

pub(super) fn tau_figure(
    out: &Outputs,
    f: &RlhfFrames,
    env: &str,
    adaptive: &str,
    name: &'static str,
    stem: &str,
) -> Result<Outcome, FigureError> {
    if !has_all(&f.pairs, ExperimentSet::Seg1.as_str(), env, &[Method::Pref.as_str(), adaptive]) {
        return Ok(Outcome::Missing {
            name,
            needs: missing_runs(
                out,
                ExperimentSet::Seg1.as_str(),
                &format!("pref and {adaptive} on {env}, with pairs.parquet"),
            ),
        });
    }
    let title = format!(
        "{env}: learned τ and preference strength, {} vs {}",
        method_label(Method::Pref.as_str()),
        method_label(adaptive)
    );
    let plot = TauAnalysisPlot {
        pairs: &f.pairs,
        set: ExperimentSet::Seg1.as_str(),
        env,
        adaptive,
        baseline: Method::Pref.as_str(),
        title: &title,
    };
    let files = render_png_svg(&out.figure_dir.join(format!("{stem}_{env}")), (1260, 440), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
