//! The language study (Section 5.2, Appendix C.2) at a scale a CPU runs:
//!
//! - preference files in the TRL / HH-RLHF layout ([`read_records`], [`write_jsonl`],
//!   [`PreferenceRecord`]), TRL's conversational format ([`conversational_texts`]),
//!   `openai/summarize_from_feedback` comparisons ([`summarize_record`]),
//!   and a summarisation task with a known gold reward and true preference probability
//!   ([`SyntheticConfig`], [`generate`], [`gold_reward`]);
//! - the word, byte and `tokenizer.json` vocabularies, TRL's truncation and the response-only
//!   loss mask ([`Tokenizer`], [`batch`]); the records split into training, validation and test
//!   pairs and encoded ([`Dataset`], [`load_dataset`]);
//! - a small causal transformer in burn, or a pretrained GPT-2-layout model ([`Lm`],
//!   [`load_gpt2`]: `config.json`, `model.safetensors`, `tokenizer.json`), and their sequence
//!   log-probabilities ([`logprobs`]);
//! - the study's settings ([`LangConfig`]); the SFT reference and its cache ([`reference`]);
//!   the optimiser, its schedule, accumulation and global-norm clipping ([`Optimizer`]);
//! - the DPO family's resumable training loop from the reference ([`run`]), what a run records
//!   ([`LangResult`]) and its run directory ([`write_run`]);
//! - held-out accuracy from the implicit reward margins, sampling, and the gold reward's
//!   judgement of responses ([`held_out`], [`sample`], [`judge`]); for a user's data, the
//!   samples as pairwise requests for an external judge and its verdicts as a win rate
//!   ([`judge_requests`], [`resolve`], [`win_rates`]).
//!
//! Every module is private: this list is the one front.
//!
//! The study's runs are planned a floor above, in `experiments`.

mod checkpoint;
mod config;
mod conversation;
mod data;
mod dataset;
mod eval;
mod external_judge;
mod gpt2;
mod model;
mod optim;
mod record;
mod result;
mod run_dir;
mod sft;
mod summarize;
mod synthetic;
mod tokenize;
mod train;

pub use config::{
    DataConfig, EvalConfig, LangConfig, LangError, Optimizer, PrefConfig, Schedule, SftConfig, device,
};
pub use conversation::{
    Message, conversational_texts, is_conversational, messages, render_prompt, render_response,
};
pub use data::{
    DataError, ReadReport, read_jsonl, read_parquet_records, read_records, records_frame, split_hh,
    split_implicit, write_jsonl,
};
pub use dataset::{Dataset, EncodedPair, Split, load_dataset};
pub use eval::{
    Fluency, HeldOut, Judgement, Sample, fluency, held_out, judge, kl_on_samples, sample, side_logprobs,
};
pub use external_judge::{
    JudgeError, JudgeRequest, JudgeWinRate, Judged, Verdict, judge_requests, judgments_frame, read_requests,
    read_verdicts, resolve, win_rates,
};
pub use gpt2::{Gpt2, Gpt2Config, PretrainedError, load_gpt2};
pub use model::{Lm, LmConfig, SmallLm, host_logprobs, logprobs, tokens};
pub use optim::clip_global_norm;
pub use record::{PreferenceRecord, RecordError};
pub use result::{LangResult, PairOutcome, PrefEval, PrefStep, SampledPair};
pub use run_dir::{evals_frame, pairs_frame, samples_frame, steps_frame, write_run};
pub use sft::{SftStep, fnv1a, reference, sft, sft_frame};
pub use summarize::{CONFIDENCE_SCALE, is_summarize, summarize_record};
pub use synthetic::{
    FILLER, FILLER_COST, INVALID_WORD_PENALTY, Labeller, NO_EOS_PENALTY, PROMPT_PREFIX, REPEAT_PENALTY,
    SyntheticConfig, TOPICS, confidence, generate, gold_reward, repeats, word_validity,
};
pub use tokenize::{
    Batch, Encoded, EncodedSides, Tokenizer, TokenizerKind, Truncation, TruncationMode, WORD_SPECIALS, batch,
};
pub use train::{MicroBatch, Progress, preference_step, run};
