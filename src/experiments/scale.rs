//! How much of a study to run: the same runs at three budgets.

use crate::ident::identity;

identity! {
    /// How much to run.
    pub enum Scale: "scale" {
        /// 20,480 timesteps, 2 seeds (2 evaluation episodes): minutes, for a first look and CI.
        Quick = "quick",
        /// 1M timesteps, 3 seeds (2 for `rho0` and `seg25`): a third of the paper's budget, for a
        /// study in hours. (The port's first committed runs had this scale; the paper-scale
        /// study superseded them, and git history keeps them up to commit 908e7a8.)
        Reduced = "reduced",
        /// The paper's protocol: 3M timesteps and 10 seeds for `seg1` and `seg1-acc` (Tables 1–2,
        /// the quadratic table); 5 seeds for `rho0`, `remedy`, `noisy` and `noisy-rho0` (3M),
        /// for `seg25`, `seg25-acc` and `seg25-episode` (1M, Tables 3–4), and for the HalfCheetah
        /// diagnostics `matched` and `standardize` (3M). Only this scale plans `seg1-acc`,
        /// `seg25-acc`, `seg25-episode`, `remedy`, `noisy`, `noisy-rho0`, `matched` and
        /// `standardize`.
        Paper = "paper",
    }
}

identity! {
    /// A set of the robotic-control runs behind the figures (`<data>/rlhf/<set>/`).
    pub enum ExperimentSet: "experiment set" {
        /// Pref and Ada-Pref on every task, Ada-Pref-Quad on Ant; segments of 1 step, the
        /// Table 5 hyperparameters (criterion 1: chosen by return). Figures 2 top, 4, 7; Table 1.
        Seg1 = "seg1",
        /// The same runs with the Table 6 hyperparameters (criterion 2: chosen by accuracy):
        /// Table 2. Paper scale only.
        Seg1Accuracy = "seg1-acc",
        /// Ada-Pref on Ant at other ρ0 (ρ0 = 0.1 is in `seg1`): Figure 8.
        Rho0 = "rho0",
        /// Pref and Ada-Pref on every task with segments of 25 steps cut across episode
        /// boundaries, the Table 5 hyperparameters (Appendix D: Figure 2 bottom, Table 3).
        Seg25 = "seg25",
        /// The same with the Table 6 hyperparameters: Table 4. Paper scale only.
        Seg25Accuracy = "seg25-acc",
        /// Beyond the paper: `seg25` with segments cut inside episodes, the other reading of
        /// Appendix D (see [`crate::rlhf::SegmentCut`]); on Hopper its reward model sees almost
        /// no pair. Paper scale only.
        Seg25Episode = "seg25-episode",
        /// Beyond the paper: Hopper with the loop study's remedy (predicted rewards shifted so
        /// that live steps are non-negative), Table 5 settings. Paper scale only.
        Remedy = "remedy",
        /// Beyond the paper: HalfCheetah with a noisy teacher (B-Pref: rationality β = 1,
        /// mistake rate 0.1), Table 5 settings. Paper scale only.
        Noisy = "noisy",
        /// Beyond the paper: `noisy` with Ada-Pref at ρ0 = 0.1 (Pref as in `noisy`). At `noisy`'s
        /// ρ0 = 0.5, τ can leave τ0 only at logits above c(0.5) = 2.98, beyond any the noisy
        /// teacher's labels support (ln 9 = 2.20), so τ stays at τ0; c(0.1) = 0.94 lets it move.
        /// Paper scale only.
        NoisyRho0 = "noisy-rho0",
        /// A diagnostic of HalfCheetah's Table 1 row: Ada-Pref with Pref's reward-model optimiser
        /// (Table 5's Pref epochs and learning rate, its own τmax and ρ0), beside Pref, so the
        /// loss is compared without the paper's per-method tuning. Paper scale only.
        Matched = "matched",
        /// A diagnostic of HalfCheetah's Table 1 row: both losses with r̂ standardised per
        /// rollout before PPO, so the two reward models' scales cannot differ, Table 5
        /// settings. Paper scale only.
        Standardize = "standardize",
    }
}
