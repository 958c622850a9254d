//! Figure 8: sensitivity to ρ0, the robotic half (final return) and the language half (win rate).

use super::*;

/// Figure 8 (robotic half): Ant's final return against ρ0.
pub fn figure8(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Outcome, FigureError> {
    let name = "Figure 8 (left): sensitivity to ρ0";
    let plot = SensitivityPlot {
        curves: &f.curves,
        sets: &[ExperimentSet::Seg1.as_str(), ExperimentSet::Rho0.as_str()],
        env,
        title: "Ada-Pref: sensitivity to ρ0",
    };
    let (ada, _) = if f.curves.height() > 0 { plot.points()? } else { (vec![], None) };
    if ada.len() < 2 {
        return Ok(Outcome::Missing {
            name,
            needs: missing_runs(
                out,
                ExperimentSet::Rho0.as_str(),
                &format!("ada-pref on {env} at two or more ρ0"),
            ),
        });
    }
    let files =
        render_png_svg(&out.figure_dir.join(format!("fig8_rho0_sensitivity_{env}")), (640, 460), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Figure 8 (right): Ada-DPO's win rate against ρ0.
pub fn figure8_language(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 8 (right): summarization win rate against ρ0";
    let plot = Rho0WinPlot { runs: &l.runs, title: "Ada-DPO: sensitivity to ρ0 (language)" };
    let (pts, _) =
        if has_method(&l.runs, DpoMethod::AdaDpo.as_str()) { plot.points()? } else { (vec![], None) };
    if pts.len() < 2 {
        return Ok(lang_missing(name, "Ada-DPO runs at two or more ρ0"));
    }
    let files = render_png_svg(&out.figure_dir.join("fig8_rho0_sensitivity_language"), (900, 420), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
