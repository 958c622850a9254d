//! The RLHF loop's settings, one home: the run ([`RlhfConfig`]: PPO's settings and the reward
//! model's), the reward model ([`RewardModelConfig`], with its loss [`Method`]), the synthetic
//! teacher ([`TeacherConfig`]) and how rollouts are cut into segments ([`SegmentCut`]). Each
//! default is written once, in its field's doc; the named presets of the paper's tables are
//! [`super::presets`].

use serde::{Deserialize, Serialize};

use super::protocol::{ActionInput, LabelReward, Relabel, RewardTransform};
use crate::ident::identity;
use crate::loss::{AdaptiveConfig, AdaptiveLoss, ConfigError, Regularizer, TauSolver};
use crate::ppo::PpoConfig;

/// One RLHF run: PPO's settings and the reward model's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RlhfConfig {
    /// PPO (SB3 defaults); `ppo.env`, `ppo.seed`, `ppo.total_timesteps` pick the run.
    pub ppo: PpoConfig,
    /// Reward model and its loss.
    pub reward_model: RewardModelConfig,
    /// Keep the test pairs (`pairs.parquet`) of every this-many-th stage, counting from the
    /// first; the last stage's are always kept. Default 0: the last stage only.
    pub record_pairs_every: usize,
}

impl RlhfConfig {
    /// The 0-based stages whose test pairs are kept (see `record_pairs_every`).
    pub fn recorded_stages(&self) -> Vec<usize> {
        let stages = self.ppo.total_timesteps.div_ceil(self.ppo.n_steps.max(1));
        let last = stages.saturating_sub(1);
        let mut v: Vec<usize> = match self.record_pairs_every {
            0 => vec![],
            k => (0..stages).step_by(k).collect(),
        };
        if v.last() != Some(&last) {
            v.push(last);
        }
        v
    }
}

identity! {
    /// The reward-learning loss.
    pub enum Method: "method" {
        /// Bradley–Terry cross-entropy (eq. 2).
        Pref = "pref",
        /// The adaptive loss, linear regulariser (eq. 6).
        AdaPref = "ada-pref",
        /// The adaptive loss, quadratic regulariser (eq. 12).
        AdaPrefQuad = "ada-pref-quad",
    }
}

/// Reward-model hyperparameters (Tables 5–6 tune `epochs`, `lr`, `tau_max`, `rho0`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardModelConfig {
    /// Loss. Default Ada-Pref.
    pub method: Method,
    /// τ0, τmax, ρ0, the τ solver and the regulariser, which must be the method's
    /// ([`RewardModelConfig::with_method`] sets both). Default τ0 0.1, τmax 1,
    /// ρ0 0.1, Newton K = 3 from τ = 1 (the paper's robotic-control setting).
    pub adaptive: AdaptiveConfig,
    /// Passes over the rollout's train half per stage. Default 5.
    pub epochs: usize,
    /// Adam learning rate. Default 1e-3.
    pub lr: f32,
    /// Segments per minibatch (all C(n, 2) pairs are labelled). Default 64 (Hopper: 4).
    pub batch_size: usize,
    /// Steps per segment. Default 1.
    pub segment_len: usize,
    /// How the rollout is cut into segments: `episode` (inside episodes, the default) or
    /// `rollout` (across episode boundaries, the segment-25 sets' choice; see [`SegmentCut`]).
    pub segment_cut: SegmentCut,
    /// Hidden width. Default 64.
    pub hidden: usize,
    /// The synthetic teacher of the training labels. Default: the paper's perfect teacher.
    /// (Test accuracy and ECE are always measured against the true preference order.)
    pub teacher: TeacherConfig,
    /// When PPO's rewards are predicted: `lagged` (the authors': by the model before this
    /// rollout's stage) or `fresh` (after it). Default lagged.
    pub relabel: Relabel,
    /// The model's action input: `sampled` (the authors': unclipped) or `clipped`. Default sampled.
    pub action_input: ActionInput,
    /// The per-step reward behind the labels and the test order: `buffer` (the authors':
    /// `+ γ·V(s_T)` on truncations) or `env`. Default buffer.
    pub label_reward: LabelReward,
    /// Beyond the paper: a transform of `r̂` before PPO sees it (`none`, `standardize`,
    /// `shift-live-nonnegative`). Default none.
    pub transform: RewardTransform,
}

impl Method {
    /// The regulariser this method trains with (`None` for Pref, which has no τ).
    pub fn regularizer(self) -> Option<Regularizer> {
        match self {
            Method::Pref => None,
            Method::AdaPref => Some(Regularizer::Linear),
            Method::AdaPrefQuad => Some(Regularizer::Quadratic),
        }
    }
}

impl RewardModelConfig {
    /// This config with `method`, and `adaptive.regularizer` the method's own, so the config
    /// states what the run trains (a config that contradicts its method fails
    /// [`RewardModelConfig::validate`]).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        if let Some(r) = method.regularizer() {
            self.adaptive = self.adaptive.with_regularizer(r);
        }
        self
    }

    /// Checks every setting, naming the first bad one (the adaptive loss's own bounds included).
    ///
    /// # Errors
    /// The offending key, its value and what was expected.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.teacher.validate()?;
        let positive = |name, v: usize| {
            if v == 0 {
                Err(ConfigError::OutOfRange { name, value: 0.0, expected: "an integer >= 1" })
            } else {
                Ok(())
            }
        };
        positive("reward_model.segment_len", self.segment_len)?;
        positive("reward_model.hidden", self.hidden)?;
        if self.batch_size < 2 {
            return Err(ConfigError::OutOfRange {
                name: "reward_model.batch_size",
                value: self.batch_size as f64,
                expected: "an integer >= 2 (a minibatch needs a pair)",
            });
        }
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return Err(ConfigError::OutOfRange {
                name: "reward_model.lr",
                value: self.lr as f64,
                expected: "a finite number > 0",
            });
        }
        self.adaptive_loss().map(|_| ())
    }

    /// The adaptive loss this method trains with (`adaptive`, whose regulariser must be the
    /// method's), or `None` for Pref.
    ///
    /// # Errors
    /// An invalid adaptive configuration, or one whose regulariser contradicts the method.
    pub fn adaptive_loss(&self) -> Result<Option<AdaptiveLoss>, ConfigError> {
        self.method
            .regularizer()
            .map(|r| self.adaptive.build_for("reward_model.adaptive.regularizer", self.method.as_str(), r))
            .transpose()
    }
}

impl Default for RewardModelConfig {
    fn default() -> Self {
        RewardModelConfig {
            method: Method::AdaPref,
            adaptive: AdaptiveConfig { tau_max: 1.0, ..AdaptiveConfig::default() }
                .with_solver(TauSolver::Newton { iters: 3, tau_init: 1.0 }),
            epochs: 5,
            lr: 1e-3,
            batch_size: 64,
            segment_len: 1,
            segment_cut: SegmentCut::default(),
            hidden: 64,
            teacher: TeacherConfig::default(),
            relabel: Relabel::default(),
            action_input: ActionInput::default(),
            label_reward: LabelReward::default(),
            transform: RewardTransform::default(),
        }
    }
}

/// How the teacher labels a query `(i, j)` with segment returns `R_i`, `R_j` (B-Pref's order):
/// skip it if `max(R_i, R_j) < skip_threshold`; label it equal (½ each way) if
/// `|R_i − R_j| < equal_threshold`; otherwise `i` wins with probability `σ(β (R_i − R_j))`
/// (β = ∞: the larger wins, a tie to `i`), and the label is flipped with probability `mistake`.
/// Returns are myopic, `R = Σ_t γ^(H−1−t) r_t` over a segment of `H` steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeacherConfig {
    /// Rationality β > 0; absent (default): deterministic, the paper's teacher.
    pub beta: Option<f64>,
    /// Probability in [0, 1] that a label is flipped. Default 0.
    pub mistake: f64,
    /// Queries whose two returns are both below this are skipped; absent (default): none.
    pub skip_threshold: Option<f64>,
    /// Queries with `|R_i − R_j|` below this (≥ 0) are labelled equal. Default 0: none.
    pub equal_threshold: f64,
    /// Myopic discount γ ∈ (0, 1]. Default 1 (plain sums).
    pub gamma: f64,
}

impl Default for TeacherConfig {
    fn default() -> Self {
        TeacherConfig { beta: None, mistake: 0.0, skip_threshold: None, equal_threshold: 0.0, gamma: 1.0 }
    }
}

impl TeacherConfig {
    /// A noisy B-Pref teacher (Lee et al., 2021): Bradley–Terry labels of rationality β = 1,
    /// `P(i ≻ j) = σ(R_i − R_j)`, each then flipped with probability 0.1 (their "stoc" and
    /// "mistake" teachers combined).
    pub fn noisy() -> Self {
        TeacherConfig { beta: Some(1.0), mistake: 0.1, ..TeacherConfig::default() }
    }
}

impl TeacherConfig {
    /// Whether this is the paper's perfect teacher.
    pub fn is_perfect(&self) -> bool {
        *self == TeacherConfig::default()
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] naming the first offending key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |name, value, expected| Err(ConfigError::OutOfRange { name, value, expected });
        if let Some(b) = self.beta
            && !(b > 0.0 && b.is_finite())
        {
            return bad("teacher.beta", b, "a finite number > 0 (omit it for a deterministic teacher)");
        }
        if !(0.0..=1.0).contains(&self.mistake) {
            return bad("teacher.mistake", self.mistake, "a probability in [0, 1]");
        }
        if let Some(t) = self.skip_threshold
            && !t.is_finite()
        {
            return bad("teacher.skip_threshold", t, "a finite number (omit it to skip nothing)");
        }
        if !(self.equal_threshold >= 0.0 && self.equal_threshold.is_finite()) {
            return bad("teacher.equal_threshold", self.equal_threshold, "a finite number >= 0");
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return bad("teacher.gamma", self.gamma, "a discount in (0, 1]");
        }
        Ok(())
    }
}

identity! {
    /// How a rollout is cut into segments of `segment_len` steps. The two agree for segments of
    /// one step; for longer ones they differ only where an episode ends inside the rollout.
    ///
    /// The paper does not say (Appendix D: "we split the segments … into a training set and a
    /// testing set"), and the authors' published code has segments of one step only. On Hopper
    /// the choice decides the experiment: random Hopper episodes last about 12 steps in PyBullet
    /// (SPEC §4), so a cut inside episodes leaves the first rollouts with no 25-step segment and
    /// the reward model untrained; PPO then learns on that model, and in 8 of 10 such runs here
    /// (`seg25-episode`, 1M steps) the policy falls within 5–18 steps to the end. The paper's
    /// Table 3 Hopper returns (883, 1026) need pairs from the start, so the segment-25 sets use
    /// [`SegmentCut::Rollout`].
    #[derive(Default)]
    pub enum SegmentCut: "segment cut" {
        /// Segments inside one episode each: an episode's tail shorter than a segment is dropped
        /// (every run made before this option existed).
        #[default]
        Episode = "episode",
        /// The rollout's steps in consecutive blocks, across episode boundaries
        /// (`⌊2048 / 25⌋ = 81` segments per rollout, the last 23 steps dropped).
        Rollout = "rollout",
    }
}
