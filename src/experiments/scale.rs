//! How much of a study to run: the same runs at three budgets.

use crate::ident::identity;

identity! {
    /// How much to run.
    pub enum Scale: "scale" {
        /// 20,480 timesteps, 2 seeds (2 evaluation episodes): minutes, for a first look and CI.
        Quick = "quick",
        /// 1M timesteps, 3 seeds (2 for `rho0` and `seg25`): the runs committed under `data/rlhf/`.
        Reduced = "reduced",
        /// The paper's protocol: 3M timesteps, 10 seeds everywhere.
        Paper = "paper",
    }
}

identity! {
    /// A set of the robotic-control runs behind the figures (`<data>/rlhf/<set>/`).
    pub enum ExperimentSet: "experiment set" {
        /// Pref and Ada-Pref on every task, Ada-Pref-Quad on Ant; segments of 1 step (Figures 2
        /// top, 4, 7; Table 1).
        Seg1 = "seg1",
        /// Ada-Pref on Ant at other ρ0 (ρ0 = 0.1 is in `seg1`): Figure 8.
        Rho0 = "rho0",
        /// Pref and Ada-Pref on every task with segments of 25 steps (Appendix D, Figure 2 bottom).
        Seg25 = "seg25",
    }
}
