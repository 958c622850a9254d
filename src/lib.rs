//! # adapref
//!
//! Reference implementation of *Adaptive Preference Scaling for Reinforcement Learning with
//! Human Feedback* (Hong, Li, Bukharin, Li, Jiang, Yang, Zhao, 2024): Ada-Pref and Ada-DPO.
//!
//! Each pair of a preference data set gets its own scaling factor τ, the Lagrange multiplier
//! of a KL-constrained DRO problem (eq. 3–4). For a learned reward difference
//! `d = r(z_w) - r(z_l)` the per-pair loss is `-τ log σ(d/τ) + (ρ0 - ln 2) τ`, minimised over
//! `τ ∈ [τ0, τmax]` before every model update; τ is then held fixed, so the model sees the
//! gradient `-σ(-d/τ) ∇d`.
//!
//! ## Architecture (see `ARCHITECTURE.md`)
//!
//! | module | what | paper |
//! |---|---|---|
//! | [`store`] | the on-disk format, owned once: file and column names, atomic writes, parquet with provenance, the completion marker, checkpoints | — |
//! | [`rng`] | a reproducible random stream per seed | — |
//! | [`ident`] | identities: enums whose every variant has one name (serde, `as_str`, `Display`, `FromStr`) | — |
//! | [`loss`] | Bradley–Terry, the adaptive loss (linear, quadratic), τ solvers, batch and tensor forms | §3.2–3.4, §3.6, App. A |
//! | [`stats`] | the paper's statistics (max of the seed-mean curve, best per seed, its held-out-time estimate), the tests that decide verdicts (exact permutation and sign-flip tests, inverted intervals, Holm, Clopper–Pearson, Fisher, t intervals) and robust summaries (final return, IQM, probability of improvement) | §5.1 |
//! | [`dpo`] | DPO, cDPO, robust DPO, IPO, SLiC-HF, Ada-DPO, Ada-DPO-Quad on log-probabilities | §3.5 |
//! | [`envs`] | HalfCheetah, Ant, Hopper on rapier3d to PyBullet's definitions; ARS check | §5.1, App. C.1 |
//! | [`nn`] | hand-written MLP (forward, backward, orthogonal init), Adam, grad clipping | — |
//! | [`ppo`] | PPO with SB3 defaults: GAE, actor-critic, loss, training loop, evaluation, checkpoints, run directory | §5.1, Table 7 |
//! | [`rlhf`] | teachers (perfect, B-Pref noisy), reward model, the online loop, presets | §5.1, App. C.1, D |
//! | [`lang`] | preference data (TRL / HH-RLHF layout, JSON lines, parquet), a synthetic task with known strength, a burn transformer, SFT, the DPO family's training, held-out accuracy, win rate and τ | §5.2, App. C.2 |
//! | [`experiments`] | the runs behind every table and figure at three scales, sweeps and the two criteria, a typed job and its process pool | §5.1–5.2 |
//! | [`analysis`] | the study's frames, loaded one way for every consumer, and the statistics, claims and verdicts computed from them (Tables 1–4, the τ claims, the reward signal, the authors' code beside ours, the language comparisons) | §5, Tables 1–4 |
//! | [`figures`] | one function per paper figure (plotters), tables as markdown and HTML, inline notebook display | Figures 1–8 |
//! | [`report`] | the HTML report CI renders from the notebooks, figures and tables | — |
//! | [`cli`] | the `adapref` command (`figures`, `report`, `tau`, `env`, `learnability`, `ppo`, `rlhf`, `sweep`, `table`, `dpo`, `dpo-study`, …) | — |
//!
//! Layers point down only (`tests/layers.rs`): store, rng, ident → loss, stats → dpo, envs,
//! nn → ppo → rlhf, lang → experiments → figures → report → cli.

pub mod analysis;
pub mod cli;
pub mod dpo;
pub mod envs;
pub mod experiments;
pub mod figures;
pub mod ident;
pub mod lang;
pub mod loss;
pub mod nn;
pub mod ppo;
pub mod report;
pub mod rlhf;
pub mod rng;
pub mod stats;
pub mod store;

/// The polars this crate's frames are made with, for notebooks and downstream code that name
/// frame types (`adapref::polars::prelude::DataFrame`).
pub use polars;

/// The burn this crate's language models are made with (`adapref::burn::prelude::Device`).
pub use burn;
