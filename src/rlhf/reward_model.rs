//! The reward model of the online RLHF loop (Section 5.1): an MLP on `concat(obs, action)`,
//! two hidden layers of 64 with ReLU, Adam, trained once per PPO rollout on preferences over
//! segments with the Bradley–Terry or the adaptive loss (τ detached, solved per pair).

use ndarray::{Array2, ArrayView2, Axis};
use serde::{Deserialize, Serialize};

use super::config::RewardModelConfig;
use super::protocol::{ActionInput, LabelReward, OffsetFit, Relabel};
use super::teacher::{Label, Segment, label_pairs, segments, split_half};
use crate::loss::math::sigmoid;
use crate::loss::{AdaptiveLoss, ConfigError, bradley_terry, bradley_terry_grad};

use crate::nn::{Activation, Adam, Cache, Mlp};
use crate::ppo::{RewardSource, Rollout};
use crate::rng::Rng;

/// What one reward-learning stage measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageMetrics {
    /// Mean training loss over the last epoch's pairs. Every metric is NaN for a stage that had
    /// no pairs (episodes shorter than a segment).
    #[serde(with = "crate::store::nan_as_null")]
    pub train_loss: f64,
    /// Share of test pairs whose learned difference (winner - loser) is ≥ 0.
    #[serde(with = "crate::store::nan_as_null")]
    pub test_accuracy: f64,
    /// Expected calibration error (15 bins) of `σ(d/τ)` on the test pairs.
    #[serde(with = "crate::store::nan_as_null")]
    pub test_ece: f64,
    /// Mean τ over the last epoch's training pairs (1 for Pref).
    #[serde(with = "crate::store::nan_as_null")]
    pub tau_mean: f64,
    /// Share of those τ at τ0 (0 for Pref).
    #[serde(with = "crate::store::nan_as_null")]
    pub tau_at_min: f64,
    /// Share at τmax.
    #[serde(with = "crate::store::nan_as_null")]
    pub tau_at_max: f64,
    /// Test pairs evaluated.
    pub test_pairs: usize,
    /// The rewards PPO learned from this rollout (before any transform) against the true
    /// ones: `r̂ ≈ a·r + b` over live steps, the mean `r̂` on live and terminal steps.
    #[serde(default = "OffsetFit::missing")]
    pub offset: OffsetFit,
}

/// One test pair of a recorded stage, for the τ analysis of Figure 4.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairRecord {
    /// True return difference, winner minus loser (≥ 0): the preference strength.
    pub true_diff: f32,
    /// Learned difference, winner minus loser.
    pub learned_diff: f32,
    /// The pair's τ (1 for Pref).
    pub tau: f32,
}

/// The learned reward model and its optimiser.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RewardModel {
    config: RewardModelConfig,
    net: Mlp,
    adam: Adam,
    adaptive: Option<AdaptiveLoss>,
    obs_dim: usize,
    act_dim: usize,
}

/// Expected calibration error with `bins` equal-width bins of the predicted probability.
pub fn ece(probs: &[f64], labels: &[bool], bins: usize) -> f64 {
    let mut count = vec![0usize; bins];
    let (mut conf, mut acc) = (vec![0.0; bins], vec![0.0; bins]);
    for (&p, &y) in probs.iter().zip(labels) {
        let b = ((p * bins as f64) as usize).min(bins - 1);
        count[b] += 1;
        conf[b] += p;
        acc[b] += if y { 1.0 } else { 0.0 };
    }
    let n = probs.len().max(1) as f64;
    (0..bins).filter(|&b| count[b] > 0).map(|b| (acc[b] - conf[b]).abs() / n).sum()
}

impl RewardModel {
    /// A fresh model for `obs_dim + act_dim` inputs, PyTorch's default `Linear` init.
    ///
    /// # Errors
    /// An invalid adaptive configuration.
    pub fn new(
        config: RewardModelConfig,
        obs_dim: usize,
        act_dim: usize,
        rng: &mut Rng,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        let adaptive = config.adaptive_loss()?;
        let sizes = [obs_dim + act_dim, config.hidden, config.hidden, 1];
        let mut net = Mlp::orthogonal(&sizes, 1.0, 1.0, rng).with_activation(Activation::Relu);
        for s in net.layers.clone() {
            let bound = 1.0 / (s.fan_in as f64).sqrt();
            for p in &mut net.params[s.w..s.b + s.fan_out] {
                *p = rng.uniform_in(-bound, bound) as f32;
            }
        }
        let adam = Adam::new(net.params.len(), config.lr, 1e-8);
        Ok(RewardModel { config, net, adam, adaptive, obs_dim, act_dim })
    }

    /// The model's settings.
    pub fn config(&self) -> &RewardModelConfig {
        &self.config
    }

    /// Model inputs `concat(obs, action)` of every step of a rollout, the action sampled or
    /// clipped to [-1, 1] as `action_input` says.
    fn inputs(&self, ro: &Rollout) -> Array2<f32> {
        let clipped;
        let actions = match self.config.action_input {
            ActionInput::Clipped => {
                clipped = ro.actions.mapv(|a| a.clamp(-1.0, 1.0));
                clipped.view()
            }
            ActionInput::Sampled => ro.actions.view(),
        };
        ndarray::concatenate(Axis(1), &[ro.obs.view(), actions]).expect("obs and actions have n rows")
    }

    /// The per-step rewards the teacher labels from (`label_reward`).
    pub fn label_rewards(&self, ro: &Rollout) -> Vec<f64> {
        match self.config.label_reward {
            LabelReward::Env => ro.true_rewards.clone(),
            LabelReward::Buffer => ro.with_bootstrap(&ro.true_rewards),
        }
    }

    /// Predicted per-step rewards of a rollout.
    pub fn predict(&self, ro: &Rollout) -> Vec<f64> {
        let x = self.inputs(ro);
        let mut c = Cache::default();
        self.net.forward(x.view(), &mut c);
        c.output().iter().map(|&r| r as f64).collect()
    }

    /// τ of each pair's learned difference (1 for Pref).
    fn taus(&self, d: &[f64]) -> Vec<f64> {
        match &self.adaptive {
            None => vec![1.0; d.len()],
            Some(l) => {
                let mut t = vec![0.0; d.len()];
                l.solve_batch(d, &mut t);
                t
            }
        }
    }

    /// The mean loss over every labelled pair of a minibatch with learned segment returns
    /// `sums` and true returns `truth` (the perfect teacher), its gradient in each `sums[k]`
    /// with τ held fixed (`Σ ± (-σ(-d/τ)) / N`), and the pairs' τ.
    pub fn pair_loss(&self, sums: &[f64], truth: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
        let labels: Vec<Label> = label_pairs(truth)
            .into_iter()
            .map(|(winner, loser)| Label { winner, loser, weight: 1.0 })
            .collect();
        let n = labels.len();
        self.labelled_loss(sums, &labels, n)
    }

    /// [`RewardModel::pair_loss`] for any teacher's `labels`, normalised by `queries`:
    /// `Σ_k w_k ℓ(d_k, τ_k) / queries` with `d_k = sums[winner] − sums[loser]`.
    pub fn labelled_loss(&self, sums: &[f64], labels: &[Label], queries: usize) -> (f64, Vec<f64>, Vec<f64>) {
        let d: Vec<f64> = labels.iter().map(|l| sums[l.winner] - sums[l.loser]).collect();
        let tau = self.taus(&d);
        let n = queries.max(1) as f64;
        let (mut loss, mut dseg) = (0.0, vec![0.0; sums.len()]);
        for (l, (&dp, &t)) in labels.iter().zip(d.iter().zip(&tau)) {
            let (value, g) = match &self.adaptive {
                None => (bradley_terry(dp), bradley_terry_grad(dp)),
                Some(a) => (a.value(dp, t), a.grad_d(dp, t)),
            };
            loss += l.weight * value / n;
            dseg[l.winner] += l.weight * g / n;
            dseg[l.loser] -= l.weight * g / n;
        }
        (loss, dseg, tau)
    }

    /// The loss of [`RewardModel::pair_loss`] with every τ fixed to `tau` (for gradient checks).
    pub fn pair_loss_at(&self, sums: &[f64], truth: &[f64], tau: &[f64]) -> f64 {
        let pairs = label_pairs(truth);
        let n = pairs.len().max(1) as f64;
        pairs
            .iter()
            .zip(tau)
            .map(|(&(w, l), &t)| {
                let dp = sums[w] - sums[l];
                match &self.adaptive {
                    None => bradley_terry(dp),
                    Some(a) => a.value(dp, t),
                }
            })
            .sum::<f64>()
            / n
    }

    /// Forward pass over the steps of `segments` (rows of `x`, the rollout's inputs): each
    /// segment's learned return (sum over its steps) and the number of rows; the activations
    /// stay in `cache` for the backward pass.
    fn segment_sums(&self, x: &Array2<f32>, segments: &[Segment], cache: &mut Cache) -> (Vec<f64>, usize) {
        let rows: Vec<usize> = segments.iter().flat_map(|s| s.start..s.start + s.len).collect();
        self.net.forward(x.select(Axis(0), &rows).view(), cache);
        let out = cache.output();
        let out = out.as_slice().expect("standard layout");
        let mut sums = Vec::with_capacity(segments.len());
        let mut k = 0;
        for s in segments {
            sums.push(out[k..k + s.len].iter().map(|&r| r as f64).sum::<f64>());
            k += s.len;
        }
        (sums, rows.len())
    }

    /// One stage: split the rollout's segments 50/50, train `epochs` passes on the train half,
    /// measure the test half.
    pub fn train_stage(&mut self, ro: &Rollout, rng: &mut Rng) -> StageMetrics {
        self.train_stage_recording(ro, rng, false).0
    }

    /// [`RewardModel::train_stage`], also returning every test pair when `record` is set.
    pub fn train_stage_recording(
        &mut self,
        ro: &Rollout,
        rng: &mut Rng,
        record: bool,
    ) -> (StageMetrics, Vec<PairRecord>) {
        let mut records = vec![];
        let segs = segments(&ro.dones, self.config.segment_len, self.config.segment_cut);
        let (train, test) = split_half(&segs, rng);
        let x = self.inputs(ro);
        let truth = self.label_rewards(ro);
        let seg_true = |s: &Segment| truth[s.start..s.start + s.len].iter().sum::<f64>();
        let teacher = self.config.teacher.clone();
        let seg_teacher = |s: &Segment| teacher.segment_return(&truth[s.start..s.start + s.len]);
        let bs = self.config.batch_size.max(2);
        let (mut loss_sum, mut pairs_n, mut taus_last) = (0.0, 0usize, vec![]);
        let mut order = train.clone();
        let mut cache = Cache::default();
        let mut grad = vec![0.0f32; self.net.params.len()];
        for epoch in 0..self.config.epochs {
            for i in (1..order.len()).rev() {
                order.swap(i, rng.below(i + 1));
            }
            let last = epoch + 1 == self.config.epochs;
            if last {
                (loss_sum, pairs_n) = (0.0, 0);
            }
            for mb in order.chunks(bs).filter(|c| c.len() >= 2) {
                let (sums, steps) = self.segment_sums(&x, mb, &mut cache);
                let returns: Vec<f64> = mb.iter().map(seg_teacher).collect();
                let (labels, queries) = teacher.label(&returns, rng);
                if labels.is_empty() {
                    continue;
                }
                let (value, dseg, tau) = self.labelled_loss(&sums, &labels, queries);
                loss_sum += value * queries as f64;
                pairs_n += queries;
                if last {
                    taus_last.extend(&tau);
                }
                let mut dout = Vec::with_capacity(steps);
                for (s, &g) in mb.iter().zip(&dseg) {
                    dout.extend(std::iter::repeat_n(g as f32, s.len));
                }
                grad.iter_mut().for_each(|g| *g = 0.0);
                self.net.backward(
                    &cache,
                    ArrayView2::from_shape((steps, 1), &dout).expect("steps × 1"),
                    &mut grad,
                );
                self.adam.step(&mut self.net.params, &grad);
            }
        }
        // Test half.
        let (mut correct, mut total) = (0usize, 0usize);
        let (mut probs, mut labels) = (vec![], vec![]);
        for mb in test.chunks(bs).filter(|c| c.len() >= 2) {
            let (sums, _) = self.segment_sums(&x, mb, &mut cache);
            let truth: Vec<f64> = mb.iter().map(seg_true).collect();
            let pairs = label_pairs(&truth);
            let d: Vec<f64> = pairs.iter().map(|&(w, l)| sums[w] - sums[l]).collect();
            let tau = self.taus(&d);
            for (&(w, l), (&dp, &t)) in pairs.iter().zip(d.iter().zip(&tau)) {
                correct += usize::from(dp >= 0.0);
                total += 1;
                // Index order (i < j): p = σ((r̂_i - r̂_j)/τ), label "i wins".
                let (i, j, i_wins) = if w < l { (w, l, true) } else { (l, w, false) };
                probs.push(sigmoid((sums[i] - sums[j]) / t));
                labels.push(i_wins);
                if record {
                    records.push(PairRecord {
                        true_diff: (truth[w] - truth[l]) as f32,
                        learned_diff: dp as f32,
                        tau: t as f32,
                    });
                }
            }
        }
        // Pref has no τ domain: its shares at the bounds are 0.
        let (lo, hi) = self.adaptive.as_ref().map_or((f64::NEG_INFINITY, f64::INFINITY), |a| a.domain());
        // A stage without pairs (e.g. episodes shorter than a segment) has no metrics: NaN.
        let ratio = |a: f64, n: usize| if n == 0 { f64::NAN } else { a / n as f64 };
        let nt = taus_last.len();
        let metrics = StageMetrics {
            train_loss: ratio(loss_sum, pairs_n),
            test_accuracy: ratio(correct as f64, total),
            test_ece: if total == 0 { f64::NAN } else { ece(&probs, &labels, 15) },
            tau_mean: ratio(taus_last.iter().sum::<f64>(), nt),
            tau_at_min: ratio(taus_last.iter().filter(|&&t| t <= lo).count() as f64, nt),
            tau_at_max: ratio(taus_last.iter().filter(|&&t| t >= hi).count() as f64, nt),
            test_pairs: total,
            offset: OffsetFit::missing(),
        };
        (metrics, records)
    }
}

/// PPO's reward source in RLHF: trains the model on each rollout, then predicts its rewards.
/// The true reward is used only for the teacher's labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnedReward {
    /// The model.
    pub model: RewardModel,
    /// The teacher's and the split's random stream.
    pub rng: Rng,
    /// Metrics of every stage so far.
    pub stages: Vec<StageMetrics>,
    /// Stage indices (0-based) whose test pairs are kept in `pairs`.
    pub record_stages: Vec<usize>,
    /// `(stage, pair)` of the recorded stages.
    pub pairs: Vec<(usize, PairRecord)>,
}

impl LearnedReward {
    /// A source that records no pairs.
    pub fn new(model: RewardModel, rng: Rng) -> Self {
        LearnedReward { model, rng, stages: vec![], record_stages: vec![], pairs: vec![] }
    }
}

impl RewardSource for LearnedReward {
    fn save_state(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("the learned reward serialises")
    }

    /// Checks that the state's reward model has this one's settings, then restores it.
    fn load_state(&mut self, state: &serde_json::Value) -> Result<(), String> {
        let restored: LearnedReward =
            serde_json::from_value(state.clone()).map_err(|e| format!("not a learned-reward state: {e}"))?;
        let config = |m: &RewardModel| serde_json::to_value(&m.config).expect("config serialises");
        if config(&restored.model) != config(&self.model) {
            return Err(format!(
                "its reward model was made with other settings: {}",
                config(&restored.model)
            ));
        }
        let record_stages = std::mem::take(&mut self.record_stages);
        *self = restored;
        // Which stages to record follows the current run's budget, not the checkpoint's.
        self.pairs.retain(|(stage, _)| record_stages.contains(stage));
        self.record_stages = record_stages;
        Ok(())
    }

    /// Lagged: predict with the model as it stands, then train it on the rollout; fresh: train,
    /// then predict. Either way the stage's [`OffsetFit`] is measured on the predictions PPO
    /// receives, before `transform`.
    fn relabel(&mut self, rollout: &mut Rollout) {
        let stage = self.stages.len();
        let record = self.record_stages.contains(&stage);
        let lagged = (self.model.config.relabel == Relabel::Lagged).then(|| self.model.predict(rollout));
        let (mut m, pairs) = self.model.train_stage_recording(rollout, &mut self.rng, record);
        self.pairs.extend(pairs.into_iter().map(|p| (stage, p)));
        let mut rewards = lagged.unwrap_or_else(|| self.model.predict(rollout));
        let terminal = rollout.terminal();
        m.offset = OffsetFit::measure(&rewards, &rollout.true_rewards, &terminal);
        self.model.config.transform.apply(&mut rewards, &terminal);
        rollout.rewards = rewards;
        self.stages.push(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::loss::Regularizer;
    use crate::rlhf::Method;

    #[test]
    fn a_config_states_the_regulariser_its_method_trains() {
        let quad = RewardModelConfig::default().with_method(Method::AdaPrefQuad);
        assert_eq!(quad.adaptive.regularizer, Regularizer::Quadratic);
        assert!(quad.validate().is_ok());
        let wrong = RewardModelConfig { method: Method::AdaPrefQuad, ..RewardModelConfig::default() };
        let e = wrong.validate().unwrap_err().to_string();
        assert!(
            e.contains(
                "reward_model.adaptive.regularizer = \"linear\" contradicts method = \"ada-pref-quad\""
            ),
            "{e}"
        );
        // Pref has no τ: its adaptive block is not read.
        assert!(RewardModelConfig { method: Method::Pref, ..quad }.validate().is_ok());
    }

    #[test]
    fn ece_of_hand_made_cases() {
        // Perfectly calibrated: all p = 0.75 with 3 of 4 labels true.
        assert!(ece(&[0.75; 4], &[true, true, true, false], 15) < 1e-12);
        // Confident and wrong: p = 0.95, all false → ECE = 0.95.
        assert!((ece(&[0.95; 3], &[false; 3], 15) - 0.95).abs() < 1e-12);
        // Two bins: |1 - 0.9|/2 + |0 - 0.1|/2 = 0.1.
        assert!((ece(&[0.9, 0.1], &[true, false], 15) - 0.1).abs() < 1e-12);
    }
}
