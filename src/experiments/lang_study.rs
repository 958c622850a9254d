//! The runs behind the language figures (Figures 3, 5, 6 and 8 right), flat under one folder so
//! that runs of one seed share their SFT reference (`<root>/sft-<key>/`):
//!
//! - every loss (DPO, IPO, SLiC-HF, Ada-DPO, Ada-DPO-Quad) at the defaults, on several seeds,
//!   and the headline pair (DPO, Ada-DPO) on [`HEADLINE_SEEDS`] seeds at the reduced scale;
//! - a one-seed sweep for the selection criteria: DPO over β and Ada-DPO over ρ0 (which is
//!   also Figure 8's right panel).
//!
//! Names are `<method>[-b<β>][-r<ρ0>]-s<seed>`.

use super::Scale;
use crate::dpo::DpoMethod;
use crate::lang::train::LangConfig;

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
/// Seeds of DPO and Ada-DPO at the reduced scale (the other losses get 3).
pub const HEADLINE_SEEDS: u64 = 5;
/// DPO's β sweep (β = 0.1 is the default run).
pub const BETAS: [f64; 3] = [0.05, 0.2, 0.4];
/// Ada-DPO's ρ0 sweep (ρ0 = 0.1 is the default run).
pub const RHO0S: [f64; 3] = [0.05, 0.2, 0.4];

/// A config small enough for CI: 300 pairs, a 1-block model of width 32, 30 SFT steps and one
/// epoch of 8-pair batches.
pub fn tiny(method: DpoMethod, seed: u64) -> LangConfig {
    let mut c = LangConfig { seed, checkpoint_every: 10, ..LangConfig::default() };
    c.data.synthetic.pairs = 300;
    c.model = crate::lang::model::LmConfig { d_model: 32, n_heads: 2, n_layers: 1, d_ff: 64, max_len: 128 };
    c.sft.steps = 30;
    c.sft.batch_size = 16;
    c.train.epochs = 1;
    c.train.batch_size = 8;
    c.eval.every = 10;
    c.eval.win_prompts = 16;
    c.eval.max_new_tokens = 48;
    c.loss.method = method;
    c
}

/// Every run of the language figures at `scale`: `Quick` is [`tiny`] on 2 seeds (minutes);
/// `Reduced` the defaults on 3 seeds (DPO and Ada-DPO on [`HEADLINE_SEEDS`]) with a one-seed
/// sweep (the committed runs, about two and a half minutes each on 2 cores); `Paper` the same on 10 seeds (the paper's Llama-2 7B runs are out
/// of reach on a CPU).
pub fn study_runs(scale: Scale) -> Vec<LangRun> {
    let seeds: Vec<u64> = match scale {
        Scale::Quick => vec![0, 1],
        Scale::Reduced => vec![0, 1, 2],
        Scale::Paper => (0..10).collect(),
    };
    let base = |m: DpoMethod, seed| match scale {
        Scale::Quick => tiny(m, seed),
        _ => LangConfig {
            seed,
            loss: crate::dpo::DpoConfig { method: m, ..Default::default() },
            ..Default::default()
        },
    };
    let mut v = vec![];
    for &seed in &seeds {
        for m in METHODS {
            v.push(LangRun { name: format!("{}-s{seed}", m.as_str()), config: base(m, seed) });
        }
    }
    if scale == Scale::Reduced {
        for seed in seeds.len() as u64..HEADLINE_SEEDS {
            for m in [DpoMethod::Dpo, DpoMethod::AdaDpo] {
                v.push(LangRun { name: format!("{}-s{seed}", m.as_str()), config: base(m, seed) });
            }
        }
    }
    for b in BETAS {
        let mut c = base(DpoMethod::Dpo, 0);
        c.loss.beta = b;
        v.push(LangRun { name: format!("dpo-b{b}-s0"), config: c });
    }
    for r in RHO0S {
        let mut c = base(DpoMethod::AdaDpo, 0);
        c.loss.adaptive.rho0 = r;
        v.push(LangRun { name: format!("ada-dpo-r{r}-s0"), config: c });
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
