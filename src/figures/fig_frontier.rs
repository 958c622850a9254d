//! Beyond the paper: the reward–KL frontier of the language sweeps (figure and table).

use super::*;

/// The reward–KL frontier of DPO's β sweep and Ada-DPO's ρ0 sweep, both data conditions.
pub fn figure_frontier(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Reward–KL frontier of the language sweeps";
    let mut frame =
        if l.runs.height() > 0 { crate::analysis::lang_frontier_frame(&l.runs)? } else { DataFrame::empty() };
    if frame.height() < 2 {
        return Ok(lang_missing(name, "DPO β and Ada-DPO ρ0 sweeps"));
    }
    let plot = FrontierPlot {
        frontier: &frame,
        title: "Gold reward against KL(π‖πref): DPO over β, Ada-DPO over ρ0",
    };
    let mut files = render_png_svg(&out.figure_dir.join("fig_frontier_language"), (1100, 480), &plot)?;
    let caption = "The reward–KL frontier on the test prompts: per setting of the sweeps, the mean over seeds of the \
         sequence KL(π‖πref) estimated on the policy's samples and of the paired gold-reward difference against \
         the SFT model (± s.e. over seeds), with the win rate.";
    let doc = TableDoc::captioned(caption, tables::lang::lang_frontier_table(&frame)?);
    files.extend(table_files(
        out.figure_dir.join("table_frontier_language.md"),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join("table_frontier_language.parquet"),
            provenance("language frontier", &"sweeps"),
        )),
    )?);
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
