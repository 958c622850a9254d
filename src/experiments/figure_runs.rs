//! The runs behind the robotic-control figures and tables (Figures 2, 4, 7, 8; Tables 1–4 and
//! the quadratic table) at three scales, laid out as `<root>/<set>/<run>/`
//! ([`ExperimentSet`]), in the order they matter:
//!
//! 1. `seg1`: Pref and Ada-Pref on every task, Table 5 hyperparameters (Table 1, Figure 2);
//! 2. `seg1-acc`: the same with the Table 6 hyperparameters (Table 2; paper scale);
//! 3. Ada-Pref-Quad on Ant in `seg1` (Figure 7, the quadratic table), and `rho0`: Ada-Pref on
//!    Ant at ρ0 = 0.3 and 0.5 (ρ0 = 0.1 is in `seg1`) for Figure 8;
//! 4. `standardize` and `matched`: two diagnostics of HalfCheetah's reversed Table 1 row, beyond
//!    the paper (paper scale): both losses with r̂ standardised before PPO, and Ada-Pref with
//!    Pref's reward-model optimiser. They come before the other tables' replicates because they
//!    decide what the main result means;
//! 5. `seg25` and `seg25-acc`: segments of 25 steps cut across episode boundaries (Appendix D,
//!    Tables 3–4), then `seg25-episode`, the same as `seg25` with segments cut inside episodes
//!    (beyond the paper; [`SegmentCut`] says why the cut matters);
//! 6. `remedy`: Hopper with the loop study's remedy, a labelled ablation (paper scale);
//! 7. `noisy`: HalfCheetah with a B-Pref noisy teacher, beyond the paper (paper scale), then
//!    `noisy-rho0`: the same with Ada-Pref at ρ0 = 0.1, where its τ can leave τ0 under that
//!    teacher (see [`ExperimentSet::NoisyRho0`]).
//!
//! Every run uses the paper's Table 5 hyperparameters ([`crate::rlhf::presets::paper`]) except
//! the `-acc` sets, which use Table 6's.

use super::{ExperimentSet, Scale};
use crate::envs::EnvName;
use crate::rlhf::TeacherConfig;
use crate::rlhf::presets::{Criterion, paper};
use crate::rlhf::{Method, RewardTransform, RlhfConfig, SegmentCut};

/// Ada-Pref's ρ0 in `noisy-rho0`: c(0.1) = 0.94 lies below ln 9 = 2.20, the largest logit a
/// teacher that flips 10% of its labels supports, so τ can leave τ0.
pub const NOISY_RHO0: f64 = 0.1;

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Its set.
    pub set: ExperimentSet,
    /// Its directory name: `<env>-<method>[-r<ρ0>]-s<seed>`.
    pub name: String,
    /// Its configuration.
    pub config: RlhfConfig,
}

/// The budgets and seeds of a scale.
struct Budget {
    /// Timesteps of the main runs (`seg1`, `seg1-acc`, `rho0`, `remedy`, `noisy`, `noisy-rho0`,
    /// `matched`, `standardize`).
    steps: usize,
    /// Seeds of `seg1` and `seg1-acc`.
    seeds: Vec<u64>,
    /// Seeds of the side studies (`rho0`, `seg25`, `seg25-acc`, `remedy`, `noisy`, `noisy-rho0`,
    /// `matched`, `standardize`).
    side_seeds: Vec<u64>,
    /// Timesteps of `seg25` and `seg25-acc`.
    seg25_steps: usize,
    /// Whether the paper-scale sets (`seg1-acc`, `seg25-acc` and those beyond the paper) are
    /// planned.
    extended: bool,
}

impl Budget {
    fn of(scale: Scale) -> Self {
        match scale {
            Scale::Quick => Budget {
                steps: 20_480,
                seeds: vec![0, 1],
                side_seeds: vec![0, 1],
                seg25_steps: 20_480,
                extended: false,
            },
            Scale::Reduced => Budget {
                steps: 1_000_000,
                seeds: vec![0, 1, 2],
                side_seeds: vec![0, 1],
                seg25_steps: 1_000_000,
                extended: false,
            },
            Scale::Paper => Budget {
                steps: 3_000_000,
                seeds: (0..10).collect(),
                side_seeds: (0..5).collect(),
                seg25_steps: 1_000_000,
                extended: true,
            },
        }
    }
}

/// One run's settings beyond its task, method and seed.
#[derive(Clone, Copy)]
struct Variant {
    criterion: Criterion,
    steps: usize,
    segment_len: usize,
    segment_cut: SegmentCut,
    rho0: Option<f64>,
}

/// Every run of the figures at `scale`, in priority order.
pub fn figure_runs(scale: Scale) -> Vec<PlannedRun> {
    let b = Budget::of(scale);
    let make = |env, method, seed, v: Variant| {
        let mut c = paper(env, method, v.criterion, seed);
        c.ppo.total_timesteps = v.steps;
        if scale == Scale::Quick {
            c.ppo.eval_every = 10_240;
            c.ppo.eval_episodes = 2;
        }
        c.reward_model.segment_len = v.segment_len;
        c.reward_model.segment_cut = v.segment_cut;
        if let Some(r) = v.rho0 {
            c.reward_model.adaptive.rho0 = r;
        }
        c
    };
    let run = |set, env: EnvName, m: Method, seed, v: Variant| {
        let name = match v.rho0 {
            Some(r) => format!("{}-{}-r{r}-s{seed}", env.as_str(), m.as_str()),
            None => format!("{}-{}-s{seed}", env.as_str(), m.as_str()),
        };
        PlannedRun { set, name, config: make(env, m, seed, v) }
    };
    let main = |criterion| Variant {
        criterion,
        steps: b.steps,
        segment_len: 1,
        segment_cut: SegmentCut::Episode,
        rho0: None,
    };
    let seg25 = |criterion, segment_cut| Variant {
        criterion,
        steps: b.seg25_steps,
        segment_len: 25,
        segment_cut,
        rho0: None,
    };
    let both = [Method::Pref, Method::AdaPref];
    let every_task = |set, seeds: &[u64], v: Variant| {
        let mut out = vec![];
        for env in EnvName::ALL {
            for &seed in seeds {
                out.extend(both.map(|m| run(set, env, m, seed, v)));
            }
        }
        out
    };
    let mut out = every_task(ExperimentSet::Seg1, &b.seeds, main(Criterion::BestReturn));
    if b.extended {
        out.extend(every_task(ExperimentSet::Seg1Accuracy, &b.seeds, main(Criterion::BestAccuracy)));
    }
    out.extend(b.seeds.iter().map(|&seed| {
        run(ExperimentSet::Seg1, EnvName::Ant, Method::AdaPrefQuad, seed, main(Criterion::BestReturn))
    }));
    for rho0 in [0.3, 0.5] {
        let v = Variant { rho0: Some(rho0), ..main(Criterion::BestReturn) };
        out.extend(
            b.side_seeds.iter().map(|&seed| run(ExperimentSet::Rho0, EnvName::Ant, Method::AdaPref, seed, v)),
        );
    }
    let beyond = |set, env, change: fn(&mut RlhfConfig)| {
        let mut runs = vec![];
        for &seed in &b.side_seeds {
            for m in both {
                let mut r = run(set, env, m, seed, main(Criterion::BestReturn));
                change(&mut r.config);
                runs.push(r);
            }
        }
        runs
    };
    if b.extended {
        // The diagnostics of Table 1's reversed HalfCheetah row come before the other tables'
        // replicates: they decide what the main result means.
        out.extend(beyond(ExperimentSet::Standardize, EnvName::HalfCheetah, |c| {
            c.reward_model.transform = RewardTransform::Standardize;
        }));
        out.extend(beyond(ExperimentSet::Matched, EnvName::HalfCheetah, |c| {
            let pref = paper(c.ppo.env, Method::Pref, Criterion::BestReturn, c.ppo.seed).reward_model;
            (c.reward_model.epochs, c.reward_model.lr) = (pref.epochs, pref.lr);
        }));
    }
    // Tables 3–4 cut segments across episode boundaries; `seg25-episode` is the other reading.
    let (table3, table4, inside) = (
        seg25(Criterion::BestReturn, SegmentCut::Rollout),
        seg25(Criterion::BestAccuracy, SegmentCut::Rollout),
        seg25(Criterion::BestReturn, SegmentCut::Episode),
    );
    out.extend(every_task(ExperimentSet::Seg25, &b.side_seeds, table3));
    if b.extended {
        out.extend(every_task(ExperimentSet::Seg25Accuracy, &b.side_seeds, table4));
        out.extend(every_task(ExperimentSet::Seg25Episode, &b.side_seeds, inside));
        out.extend(beyond(ExperimentSet::Remedy, EnvName::Hopper, |c| {
            c.reward_model.transform = RewardTransform::ShiftLiveNonnegative;
        }));
        out.extend(beyond(ExperimentSet::Noisy, EnvName::HalfCheetah, |c| {
            c.reward_model.teacher = TeacherConfig::noisy();
        }));
        out.extend(beyond(ExperimentSet::NoisyRho0, EnvName::HalfCheetah, |c| {
            c.reward_model.teacher = TeacherConfig::noisy();
            if c.reward_model.method != Method::Pref {
                c.reward_model.adaptive.rho0 = NOISY_RHO0;
            }
        }));
    }
    out
}
