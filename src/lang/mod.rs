//! The language study (Section 5.2, Appendix C.2) at a scale a CPU runs: preference data in
//! the TRL / HH-RLHF layout ([`data`]), a synthetic summarisation task with a known gold reward
//! and true preference probability ([`synthetic`]), byte-level encoding with the response-only
//! loss mask ([`tokenize`]), a small causal transformer in burn ([`model`]), the study's
//! settings ([`config`]), SFT and the DPO-family training with held-out accuracy and per-pair τ
//! ([`train`]), and sampling and the gold reward's judgement of responses ([`sample`]). The
//! study's runs are planned a floor above, in [`crate::experiments`].

pub mod config;
pub mod data;
pub mod model;
pub mod sample;
pub mod synthetic;
pub mod tokenize;
pub mod train;
