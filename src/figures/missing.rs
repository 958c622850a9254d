//! What a figure or table lacks when its runs are absent, and the command that makes them.

use super::{Outcome, Outputs};

/// What a robotic figure lacks: the runs of `set` under the data folder it was asked to read,
/// and the command that makes them there.
pub(super) fn missing_runs(out: &Outputs, set: &str, what: &str) -> String {
    let data = out.data_dir.display();
    format!(
        "RLHF runs under {data}/rlhf/{set}/ ({what}); make them with `adapref figures --rerun quick|reduced|paper \
         --data-dir {data}`"
    )
}

pub(super) fn lang_missing(name: &'static str, what: &str) -> Outcome {
    Outcome::Missing {
        name,
        needs: format!("{what} under data/lang/runs/ (`adapref dpo-study`, then `adapref figures`)"),
    }
}
