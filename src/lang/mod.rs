//! The language study (Section 5.2, Appendix C.2), in progress (issue 7): preference data in
//! the TRL / HH-RLHF layout ([`data`]), a synthetic summarisation task with a known gold
//! reward ([`synthetic`]), byte-level encoding with the response-only loss mask
//! ([`tokenize`]), and a small causal transformer in burn with the response log-probability DPO
//! needs ([`model`]). SFT, the DPO-family training loop and the evaluation (win rate, τ against
//! confidence) are still to come.

pub mod data;
pub mod model;
pub mod synthetic;
pub mod tokenize;
