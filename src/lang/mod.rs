//! The language study (Section 5.2, Appendix C.2), in progress (issue 7): preference data in
//! the TRL / HH-RLHF layout ([`data`]) and a synthetic summarisation task with a known gold
//! reward ([`synthetic`]). The small burn transformer, SFT, the DPO-family training loop and the
//! evaluation (win rate, τ against confidence) are still to come.

pub mod data;
pub mod synthetic;
