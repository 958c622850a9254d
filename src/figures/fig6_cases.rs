//! Figure 6: the training pairs with the largest and smallest τ, with their margins.

use super::*;

/// Figure 6: the pairs with the largest and smallest τ, with their DPO and Ada-DPO margins.
pub fn figure6(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 6: case study of the largest and smallest τ";
    if l.cases.height() == 0 {
        return Ok(lang_missing(name, "the seed-0 runs ada-dpo-s0 and dpo-s0"));
    }
    let caption = "Training pairs of `ada-dpo-s0` with the largest and smallest τ (at each pair's last step), with \
         the implicit reward margin βh of the final policy under Ada-DPO and under DPO (`dpo-s0`, same \
         split).";
    let doc = TableDoc::captioned(caption, tables::lang::lang_cases_table(&l.cases)?);
    write_table(name, out.figure_dir.join("fig6_case_study_language.md"), &doc, None)
}
