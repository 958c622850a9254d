//! What a reader opens: `REPORT.md`, the reproduction report generated from the committed
//! frames ([`reproduction`]), and the static HTML report CI renders around it, with every
//! notebook, figure and table ([`index`]). A floor above the figures: it presents what they drew.

mod index;
pub mod reproduction;

pub use index::{escape, inline, write_index};
pub use reproduction::{
    REPORT_FILE, reproduction_report, reproduction_section, reproduction_summary, write_reproduction_report,
};
