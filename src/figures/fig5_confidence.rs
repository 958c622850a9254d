//! Figure 5: Ada-DPO's τ histogram and mean τ per labeller confidence.

use super::*;

/// Figure 5: Ada-DPO's τ histogram and mean τ per confidence level.
pub fn figure5(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 5: summarization τ histogram and confidence vs τ";
    if !has_method(&l.runs, DpoMethod::AdaDpo.as_str()) {
        return Ok(lang_missing(name, "Ada-DPO runs"));
    }
    let plot = ConfidencePlot {
        pairs: &l.pairs,
        method: DpoMethod::AdaDpo.as_str(),
        title: "Ada-DPO: τ and the labellers' confidence",
    };
    let files = render_png_svg(&out.figure_dir.join("fig5_tau_confidence_language"), (980, 440), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
