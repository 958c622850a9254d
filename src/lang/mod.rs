//! The language study (Section 5.2, Appendix C.2) at a scale a CPU runs:
//!
//! - [`data`]: preference files in the TRL / HH-RLHF layout, and [`summarize`]'s
//!   `openai/summarize_from_feedback` comparisons; [`synthetic`]: a summarisation task
//!   with a known gold reward and true preference probability;
//! - [`tokenize`]: the word, byte and `tokenizer.json` vocabularies, TRL's truncation and the
//!   response-only loss mask; [`dataset`]: the records split into training, validation and test
//!   pairs and encoded;
//! - [`model`]: a small causal transformer in burn, or a pretrained GPT-2-layout model
//!   ([`gpt2`]: `config.json`, `model.safetensors`, `tokenizer.json`), and their sequence
//!   log-probabilities;
//! - [`config`]: the study's settings; [`sft`]: the SFT reference and its cache; [`optim`]: the
//!   optimiser, its schedule, accumulation and global-norm clipping;
//! - [`train`]: the DPO family's resumable training loop from the reference;
//! - [`eval`]: held-out accuracy from the implicit reward margins, sampling, and the gold
//!   reward's judgement of responses; the run directory's frames (`run_dir`, re-exported by
//!   [`train`]).
//!
//! The study's runs are planned a floor above, in `experiments`.

pub mod config;
pub mod data;
pub mod dataset;
pub mod eval;
pub mod gpt2;
pub mod model;
pub mod optim;
mod record;
mod result;
mod run_dir;
pub mod sft;
pub mod summarize;
pub mod synthetic;
pub mod tokenize;
pub mod train;
