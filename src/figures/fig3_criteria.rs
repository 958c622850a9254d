//! Figure 3: DPO and Ada-DPO under the paper's two selection criteria (also as a table).

use super::*;

/// Figure 3: DPO and Ada-DPO under the two selection criteria (also as a table).
pub fn figure3(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 3: DPO vs Ada-DPO, win rate and accuracy under both criteria";
    if !(has_method(&l.runs, DpoMethod::Dpo.as_str()) && has_method(&l.runs, DpoMethod::AdaDpo.as_str())) {
        return Ok(lang_missing(name, "DPO and Ada-DPO runs"));
    }
    let mut frame = crate::analysis::lang_criteria_frame(&l.runs)?;
    let plot = CriteriaPlot {
        criteria: &frame,
        title: "Language: the two selection criteria (synthetic summarisation)",
    };
    let mut files = render_png_svg(&out.figure_dir.join("fig3_criteria_language"), (980, 460), &plot)?;
    let caption = "The paper's two selection criteria over the sweeps of `data/lang/runs/` (one-β condition; DPO \
         over β, Ada-DPO over ρ0 at β = 0.1): each setting is scored by its mean over the sweep's seeds on the \
         **validation** split, and the chosen setting is reported on the **test** split (mean ± s.e. over the same \
         seeds): the best win rate against SFT with its accuracy, and the best accuracy with its win rate.";
    let doc = TableDoc::captioned(caption, tables::lang::lang_criteria_table(&frame)?);
    files.extend(table_files(
        out.figure_dir.join("table_criteria_language.md"),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join("table_criteria_language.parquet"),
            provenance("language criteria", &"validation → test"),
        )),
    )?);
    Ok(Outcome::Wrote(FigureReport { name, files }))
}
