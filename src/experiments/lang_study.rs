//! The runs behind the language figures (Figures 3, 5, 6 and 8 right, the methods tables and the
//! reward–KL frontier), flat under one folder so that runs of one seed and data condition share
//! their SFT reference (`<root>/sft-<key>/`). Two data conditions:
//!
//! - **one rationality** (every pair labelled with β = 1; DPO is correctly specified): every loss
//!   (DPO, IPO, SLiC-HF, Ada-DPO, Ada-DPO-Quad) at the defaults on the scale's seeds, and the
//!   sweeps of the selection criteria, DPO over β and Ada-DPO over ρ0 (also Figure 8's right
//!   panel), on the sweep seeds;
//! - **mixed labellers** (half the pairs near-deterministic, β = 10, half near-random, β = 0.1;
//!   the mismatch the paper targets): DPO and Ada-DPO at the defaults on the scale's seeds, and
//!   the same two sweeps on the sweep seeds.
//!
//! Four arms beyond these, on the sweep seeds at the `Reduced` and `Paper` scales,
//! each named with its arm after the condition's prefix ([`arm_of`]):
//!
//! - **baselines** (one rationality): DPO, IPO and SLiC-HF over the rest of the paper's β grid
//!   {0.01, 0.1, 0.3, 0.5} ([`BASELINE_BETAS`]; β = 0.1 is the default run);
//! - **lr** (both conditions): DPO and Ada-DPO at learning rates around the default
//!   ([`LRS`]), to be chosen on validation;
//! - **noise** (mixed labellers): cDPO (DPO with label smoothing ε) and robust DPO, the losses
//!   made for noisy labels, over ε ([`EPSILONS`]);
//! - **taumax** (both conditions): DPO and Ada-DPO at β = 1 ([`TAU_MAX_BETA`]), where Ada-DPO's
//!   margins are large enough for τ to reach τmax (at β = 0.1 it never does).
//!
//! Names are `[mix-][<arm>-]<method>[-b<β>][-r<ρ0>][-lr<lr>][-e<ε>]-s<seed>`.

use super::Scale;
use crate::dpo::DpoMethod;
use crate::lang::LangConfig;

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct LangRun {
    /// Directory name.
    pub name: String,
    /// Its configuration.
    pub config: LangConfig,
}

/// The compared losses, baseline first.
pub const METHODS: [DpoMethod; 5] =
    [DpoMethod::Dpo, DpoMethod::Ipo, DpoMethod::Slic, DpoMethod::AdaDpo, DpoMethod::AdaDpoQuad];
/// DPO's β sweep (β = 0.1 is the default run).
pub const BETAS: [f64; 3] = [0.05, 0.2, 0.4];
/// Ada-DPO's ρ0 sweep (ρ0 = 0.1 is the default run).
pub const RHO0S: [f64; 3] = [0.05, 0.2, 0.4];

/// The baselines arm's β: the paper's grid {0.01, 0.1, 0.3, 0.5} (Appendix C.2) but the default.
pub const BASELINE_BETAS: [f64; 3] = [0.01, 0.3, 0.5];
/// The lr arm's learning rates, about a third and three times the default 3e-4.
pub const LRS: [f64; 2] = [1e-4, 1e-3];
/// The noise arm's label-flip rates ε of cDPO and robust DPO.
pub const EPSILONS: [f64; 3] = [0.1, 0.2, 0.3];
/// The taumax arm's β.
pub const TAU_MAX_BETA: f64 = 1.0;
/// The arms beyond the study's main runs, as named ([`arm_of`]).
pub const ARMS: [&str; 4] = ["baselines", "lr", "noise", "taumax"];

/// The arm a run's name puts it in: one of [`ARMS`] after the condition's `mix-`, or `"main"`
/// (the defaults and the β and ρ0 sweeps).
pub fn arm_of(name: &str) -> &'static str {
    let rest = name.strip_prefix("mix-").unwrap_or(name);
    ARMS.into_iter().find(|a| rest.strip_prefix(a).is_some_and(|r| r.starts_with('-'))).unwrap_or("main")
}

/// A config small enough for CI: 300 pairs, a 1-block model of width 32, 30 SFT steps and one
/// epoch of 8-pair batches.
pub fn tiny(method: DpoMethod, seed: u64) -> LangConfig {
    let mut c = LangConfig { seed, checkpoint_every: 10, ..LangConfig::default() };
    c.data.synthetic.pairs = 300;
    c.model = crate::lang::LmConfig { d_model: 32, n_heads: 2, n_layers: 1, d_ff: 64, ..Default::default() };
    c.sft.steps = 30;
    c.sft.batch_size = 16;
    c.train.epochs = 1;
    c.train.batch_size = 8;
    c.eval.every = 10;
    c.eval.win_prompts = 16;
    c.eval.max_new_tokens = 48;
    c.loss = c.loss.with_method(method);
    c
}

/// The scale's seeds for the defaults and for the sweeps: `Quick` 2 and 1 ([`tiny`] configs,
/// minutes), `Reduced` 5 and 3, `Paper` 10 and 5 (the paper's seed count; its Llama-2 7B runs
/// are out of reach on a CPU, so the model is the small one either way: about 25 s a run).
pub fn study_seeds(scale: Scale) -> (Vec<u64>, Vec<u64>) {
    match scale {
        Scale::Quick => (vec![0, 1], vec![0]),
        Scale::Reduced => ((0..5).collect(), (0..3).collect()),
        Scale::Paper => ((0..10).collect(), (0..5).collect()),
    }
}

/// The language study's settings (`adapref dpo-study --print-config`): only its scale; every
/// run's own config is planned from it ([`study_runs`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StudyConfig {
    /// How much to run. Default paper (10 seeds, 5-seed sweeps, both data conditions: the
    /// committed runs).
    pub scale: super::Scale,
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig { scale: super::Scale::Paper }
    }
}

/// Every run of the language figures at `scale`.
pub fn study_runs(scale: Scale) -> Vec<LangRun> {
    let (seeds, sweep_seeds) = study_seeds(scale);
    let base = |m: DpoMethod, seed, mixed: bool| {
        let mut c = match scale {
            Scale::Quick => tiny(m, seed),
            _ => LangConfig {
                seed,
                loss: crate::dpo::DpoConfig::default().with_method(m),
                ..Default::default()
            },
        };
        if mixed {
            let pairs = c.data.synthetic.pairs;
            c.data.synthetic =
                crate::lang::SyntheticConfig { pairs, ..crate::lang::SyntheticConfig::mixed_labellers() };
        }
        c
    };
    let mut v = vec![];
    for (mixed, prefix, methods) in
        [(false, "", &METHODS[..]), (true, "mix-", &[DpoMethod::Dpo, DpoMethod::AdaDpo][..])]
    {
        for &seed in &seeds {
            for &m in methods {
                v.push(LangRun {
                    name: format!("{prefix}{}-s{seed}", m.as_str()),
                    config: base(m, seed, mixed),
                });
            }
        }
        for &seed in &sweep_seeds {
            for b in BETAS {
                let mut c = base(DpoMethod::Dpo, seed, mixed);
                c.loss.beta = b;
                v.push(LangRun { name: format!("{prefix}dpo-b{b}-s{seed}"), config: c });
            }
            for r in RHO0S {
                let mut c = base(DpoMethod::AdaDpo, seed, mixed);
                c.loss.adaptive.rho0 = r;
                v.push(LangRun { name: format!("{prefix}ada-dpo-r{r}-s{seed}"), config: c });
            }
        }
    }
    if scale != Scale::Quick {
        v.extend(arm_runs(&sweep_seeds, base));
    }
    v
}

/// The four arms (see the module's doc) on `seeds`, from `base(method, seed, mixed)`.
fn arm_runs(seeds: &[u64], base: impl Fn(DpoMethod, u64, bool) -> LangConfig) -> Vec<LangRun> {
    let mut v = vec![];
    let prefix = |mixed: bool| if mixed { "mix-" } else { "" };
    for &seed in seeds {
        for m in [DpoMethod::Dpo, DpoMethod::Ipo, DpoMethod::Slic] {
            for b in BASELINE_BETAS {
                let mut c = base(m, seed, false);
                c.loss.beta = b;
                v.push(LangRun { name: format!("baselines-{}-b{b}-s{seed}", m.as_str()), config: c });
            }
        }
        for mixed in [false, true] {
            for m in [DpoMethod::Dpo, DpoMethod::AdaDpo] {
                for lr in LRS {
                    let mut c = base(m, seed, mixed);
                    c.train.lr = lr;
                    v.push(LangRun {
                        name: format!("{}lr-{}-lr{lr}-s{seed}", prefix(mixed), m.as_str()),
                        config: c,
                    });
                }
                let mut c = base(m, seed, mixed);
                c.loss.beta = TAU_MAX_BETA;
                v.push(LangRun {
                    name: format!("{}taumax-{}-b{TAU_MAX_BETA}-s{seed}", prefix(mixed), m.as_str()),
                    config: c,
                });
            }
        }
        for (label, m) in [("cdpo", DpoMethod::Dpo), ("robust", DpoMethod::Robust)] {
            for e in EPSILONS {
                let mut c = base(m, seed, true);
                c.loss.label_smoothing = e;
                v.push(LangRun { name: format!("mix-noise-{label}-e{e}-s{seed}"), config: c });
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arms: counted per arm, each run in the arm its name says, the main runs
    /// untouched (the same 130 at paper scale, none in an arm), and each arm differing from its
    /// base config only where it says.
    #[test]
    fn the_arms_are_planned_beside_the_main_runs() {
        let runs = study_runs(Scale::Paper);
        let count = |arm: &str| runs.iter().filter(|r| arm_of(&r.name) == arm).count();
        assert_eq!(count("main"), 130);
        assert_eq!([count("baselines"), count("lr"), count("noise"), count("taumax")], [45, 40, 30, 20]);
        assert!(study_runs(Scale::Quick).iter().all(|r| arm_of(&r.name) == "main"));
        let get = |n: &str| &runs.iter().find(|r| r.name == n).unwrap_or_else(|| panic!("{n}")).config;
        assert_eq!(get("baselines-ipo-b0.3-s2").loss.beta, 0.3);
        assert_eq!(get("baselines-ipo-b0.3-s2").loss.method, DpoMethod::Ipo);
        assert_eq!(get("mix-lr-ada-dpo-lr0.001-s4").train.lr, 1e-3);
        assert!(!get("mix-lr-ada-dpo-lr0.001-s4").data.synthetic.labellers.is_empty());
        let noisy = get("mix-noise-cdpo-e0.2-s0");
        assert_eq!((noisy.loss.method, noisy.loss.label_smoothing), (DpoMethod::Dpo, 0.2));
        assert_eq!(get("mix-noise-robust-e0.3-s1").loss.method, DpoMethod::Robust);
        assert_eq!(get("taumax-ada-dpo-b1-s3").loss.beta, 1.0);
        // The same SFT reference as the main runs of the seed and condition.
        assert_eq!(get("taumax-ada-dpo-b1-s3").sft_key(), get("ada-dpo-s3").sft_key());
        assert_eq!(get("mix-noise-cdpo-e0.2-s0").sft_key(), get("mix-dpo-s0").sft_key());
        assert_eq!(arm_of("mix-dpo-b0.2-s0"), "main");
        assert_eq!(arm_of("lrx-dpo-s0"), "main");
    }

    #[test]
    fn every_planned_run_is_valid_and_named_uniquely() {
        for scale in [Scale::Quick, Scale::Reduced, Scale::Paper] {
            let runs = study_runs(scale);
            let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), runs.len());
            for r in &runs {
                r.config.validate().unwrap_or_else(|e| panic!("{}: {e}", r.name));
            }
        }
    }
}
