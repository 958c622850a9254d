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
//! Names are `[mix-]<method>[-b<β>][-r<ρ0>]-s<seed>`.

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
    v
}

#[cfg(test)]
mod tests {
    use super::*;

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
