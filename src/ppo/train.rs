//! The PPO training loop (CleanRL's structure, Stable-Baselines3's semantics): collect
//! `n_steps` transitions, relabel their rewards through a [`RewardSource`], bootstrap
//! time-limit truncations, compute GAE, then `n_epochs` passes of clipped-surrogate updates
//! over shuffled minibatches; evaluate deterministically every `eval_every` timesteps.

use std::time::Instant;

use ndarray::{Array1, Array2, ArrayView1, ArrayView2, Axis};

use super::buffer::gae;

use super::checkpoint::{Checkpoint, ResumeError};
use super::config::PpoConfig;
use super::state::RunState;

use super::eval::{EvalMetrics, EvalMode, Evaluator, FinalEval, final_evaluation, mean_std};

use super::loss::{LossBatch, LossCoefficients, ppo_loss};
use super::metrics::UpdateMetrics;

use super::policy::{ActorCritic, gaussian_entropy, gaussian_log_prob};

use crate::envs::{Env, Locomotion};

use crate::nn::{Cache, clip_grad_norm};

/// One rollout, as collected (rewards are the env's true ones until relabelled).
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    /// Observations, `n × obs_dim`.
    pub obs: Array2<f32>,
    /// Unclipped sampled actions, `n × act_dim`.
    pub actions: Array2<f32>,
    /// The environment's true reward of each step.
    pub true_rewards: Vec<f64>,
    /// The reward PPO learns from (a [`RewardSource`] writes it).
    pub rewards: Vec<f64>,
    /// The episode ended after this step (terminated or truncated).
    pub dones: Vec<bool>,
    /// `V(s_terminal)` for steps that hit the time limit (else `None`).
    pub truncation_values: Vec<Option<f64>>,
    /// Observation dimension.
    pub obs_dim: usize,
    /// Action dimension.
    pub act_dim: usize,
    /// PPO's discount γ (for the buffer's truncation bootstrap).
    pub gamma: f64,
    /// The observation after the last step (what GAE bootstraps from).
    pub last_obs: Array1<f32>,
}

impl Rollout {
    /// Steps that ended an episode by termination (not by the time limit).
    pub fn terminal(&self) -> Vec<bool> {
        self.dones.iter().zip(&self.truncation_values).map(|(&d, tv)| d && tv.is_none()).collect()
    }

    /// The rollout buffer's rewards of `per_step` (one per step): `r_t + γ·V(s_T)` on a
    /// time-limit truncation, `r_t` elsewhere (SB3's `collect_rollouts`).
    pub fn with_bootstrap(&self, per_step: &[f64]) -> Vec<f64> {
        per_step
            .iter()
            .zip(&self.truncation_values)
            .map(|(&r, tv)| tv.map_or(r, |v| super::buffer::bootstrap_truncation(r, self.gamma, v)))
            .collect()
    }
}

/// Where PPO's learning reward comes from: the env's true reward, or (RLHF) a learned model.
pub trait RewardSource {
    /// Writes `rollout.rewards` (it may first learn from the rollout).
    fn relabel(&mut self, rollout: &mut Rollout);
    /// The source's state for a [`Checkpoint`] (a stateless source returns `Null`).
    fn save_state(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    /// Restores what [`RewardSource::save_state`] returned, after checking that it was made
    /// by a source with this one's settings.
    ///
    /// The default, for a stateless source, accepts only a checkpoint without state, so that
    /// a PPO run cannot resume from an RLHF run's checkpoint.
    ///
    /// # Errors
    /// A description of why the state does not fit this source (other settings, another
    /// kind of source).
    fn load_state(&mut self, state: &serde_json::Value) -> Result<(), String> {
        if state.is_null() {
            Ok(())
        } else {
            Err("this reward source keeps no state, but the checkpoint holds one (another kind of run's?)"
                .into())
        }
    }
}

/// The environment's true reward.
pub struct TrueReward;

impl RewardSource for TrueReward {
    fn relabel(&mut self, rollout: &mut Rollout) {
        rollout.rewards.clone_from(&rollout.true_rewards);
    }
}

/// The environment's true reward, keeping a copy of the last rollout (to inspect one, or to
/// replay it in another learner).
#[derive(Default)]
pub struct RecordedTrueReward {
    /// The last rollout, relabelled with the true reward.
    pub last: Option<Rollout>,
}

impl RewardSource for RecordedTrueReward {
    fn relabel(&mut self, rollout: &mut Rollout) {
        TrueReward.relabel(rollout);
        self.last = Some(rollout.clone());
    }
}

/// A finished (or partial) training run.
#[derive(Clone, Debug)]
pub struct TrainResult {
    /// The final policy.
    pub policy: ActorCritic,
    /// One entry per update.
    pub updates: Vec<UpdateMetrics>,
    /// One entry per evaluation.
    pub evals: Vec<EvalMetrics>,
    /// The final policy's extra evaluation (`final_eval_episodes` > 0).
    pub final_eval: Option<FinalEval>,
}

fn to_f32(x: &[f64]) -> Vec<f32> {
    x.iter().map(|&v| v as f32).collect()
}

/// One observation as a `1 × obs_dim` batch.
fn one_row(x: &[f32]) -> ArrayView2<'_, f32> {
    ArrayView2::from_shape((1, x.len()), x).expect("1 × obs_dim")
}

/// The env PPO trains on: `config.env` on the model `config.sim`, without termination under
/// `fixed_horizon`.
pub fn training_env(config: &PpoConfig) -> Locomotion {
    let mut robot = config.env.robot();
    if config.fixed_horizon {
        robot.terminates = false;
    }
    Locomotion::with_physics(robot, config.sim.physics_for(config.env))
}

/// Trains PPO on `config.env` with rewards from `reward`; `on_update` sees every update's
/// metrics and the latest evaluation (for a progress display).
pub fn train(
    config: &PpoConfig,
    reward: &mut dyn RewardSource,
    on_update: impl FnMut(&UpdateMetrics, Option<&EvalMetrics>),
) -> TrainResult {
    train_resumable(config, reward, None, EvalMode::Inline, |_| {}, on_update)
        .expect("a run without a checkpoint has nothing to resume")
}

/// [`train`], starting from `resume` when given, evaluating as `eval_mode` says (the numbers
/// do not depend on it), and handing a [`Checkpoint`] to `checkpoint` after every update.
///
/// # Errors
/// `resume` was made with other settings than `config` (but for `total_timesteps`, which may
/// grow), or its reward-source state does not fit `reward` ([`Checkpoint::verify`],
/// [`RewardSource::load_state`]).
///
/// # Panics
/// On a config that [`PpoConfig::validate`] rejects (callers with user input validate first).
pub fn train_resumable(
    config: &PpoConfig,
    reward: &mut dyn RewardSource,
    resume: Option<Checkpoint>,
    eval_mode: EvalMode,
    mut checkpoint: impl FnMut(&Checkpoint),
    mut on_update: impl FnMut(&UpdateMetrics, Option<&EvalMetrics>),
) -> Result<TrainResult, ResumeError> {
    config.validate().unwrap_or_else(|e| panic!("invalid PPO configuration: {e}"));
    let mut t = match resume {
        Some(c) => Trainer::resume(config, c, reward, eval_mode)?,
        None => Trainer::fresh(config, eval_mode),
    };
    while t.state.timesteps < config.total_timesteps {
        let started = Instant::now();
        let mut rollout = t.collect_rollout();
        let (advantages, returns) = t.compute_advantages(&mut rollout, reward);
        let stats = t.update(&rollout, &advantages, &returns);
        t.state.train_seconds += started.elapsed().as_secs_f64();
        let metrics = t.metrics(&rollout, &returns, &stats);
        t.evaluate();
        on_update(&metrics, t.state.evals.last());
        t.state.updates.push(metrics);
        checkpoint(&Checkpoint::capture(config, &t.state, reward.save_state(), t.evaluator.pending()));
    }
    let mut state = t.state;
    state.evals.extend(t.evaluator.finished(true));
    let final_eval =
        (config.final_eval_episodes > 0).then(|| final_evaluation(config, &state.policy, state.timesteps));
    Ok(TrainResult { policy: state.policy, updates: state.updates, evals: state.evals, final_eval })
}

/// The training loop's working set: the run's state, the env it steps, the evaluator, and the
/// scratch space the updates reuse.
struct Trainer<'a> {
    config: &'a PpoConfig,
    env: Locomotion,
    /// The env's current observation.
    obs: Vec<f64>,
    evaluator: Evaluator,
    state: RunState,
    obs_dim: usize,
    act_dim: usize,
    /// The flat gradient, and the forward caches of actor and critic.
    grad: Vec<f32>,
    actor_cache: Cache,
    critic_cache: Cache,
}

/// One rollout as collected: the transitions, the value and log-probability of each action
/// under the policy that took it, and the episodes that finished in it.
struct Collected {
    rollout: Rollout,
    values: Vec<f64>,
    old_log_prob: Vec<f32>,
    finished_returns: Vec<f64>,
    finished_lengths: Vec<f64>,
}

/// Sums over one update's minibatches (SB3 logs the approximate KL of the last epoch only).
struct UpdateStats {
    policy_loss: f64,
    value_loss: f64,
    batches: usize,
    clipped: usize,
    seen: usize,
    last_epoch_kl: f64,
    last_epoch_batches: usize,
    first_kl: f64,
}

impl<'a> Trainer<'a> {
    /// The parts every run starts with, around `state`: the training env and the evaluator (its
    /// seed derived from the run's).
    fn around(config: &'a PpoConfig, env: Locomotion, state: RunState, eval_mode: EvalMode) -> Self {
        let (obs_dim, act_dim) = (env.spec().obs_dim, env.spec().act_dim);
        let eval_seed = config.seed.wrapping_mul(0x9E37_79B9).wrapping_add(1_000_003);
        let evaluator = Evaluator::new(config.env, config.sim, config.eval_episodes, eval_seed, eval_mode);
        let grad = vec![0.0f32; state.policy.num_params()];
        Trainer {
            config,
            env,
            obs: vec![],
            evaluator,
            state,
            obs_dim,
            act_dim,
            grad,
            actor_cache: Cache::default(),
            critic_cache: Cache::default(),
        }
    }

    /// A new run ([`RunState::fresh`]), its first episode reset.
    fn fresh(config: &'a PpoConfig, eval_mode: EvalMode) -> Self {
        let env = training_env(config);
        let state = RunState::fresh(config, env.spec().obs_dim, env.spec().act_dim);
        let mut t = Trainer::around(config, env, state, eval_mode);
        t.obs = t.env.reset(Some(t.state.episode.seed));
        t
    }

    /// The run `checkpoint` stopped: checked against `config`, the reward source's state
    /// restored, the env brought back by replaying the episode under way, and the evaluations
    /// pending at the checkpoint submitted again.
    fn resume(
        config: &'a PpoConfig,
        checkpoint: Checkpoint,
        reward: &mut dyn RewardSource,
        eval_mode: EvalMode,
    ) -> Result<Self, ResumeError> {
        checkpoint.verify(config)?;
        let (state, reward_state, pending) = checkpoint.into_state();
        reward.load_state(&reward_state).map_err(ResumeError::RewardSource)?;
        let mut t = Trainer::around(config, training_env(config), state, eval_mode);
        t.obs = t.env.reset(Some(t.state.episode.seed));
        for a in &t.state.episode.actions {
            t.obs = t.env.step(a).expect("replayed actions are valid").obs;
        }
        for job in pending {
            t.state.evals.extend(t.evaluator.submit(job.timesteps, &job.policy));
        }
        Ok(t)
    }

    /// Stage 1: `n_steps` transitions under the current policy (actions sampled from its
    /// Gaussian, clipped to [−1, 1] for the env; a time-limit truncation keeps the critic's
    /// value of the final observation for the bootstrap; a finished episode resets with a new
    /// seed from the run's stream).
    fn collect_rollout(&mut self) -> Collected {
        let (obs_dim, act_dim, n) = (self.obs_dim, self.act_dim, self.config.n_steps);
        let (mut obs_rows, mut action_rows) =
            (Vec::with_capacity(n * obs_dim), Vec::with_capacity(n * act_dim));
        let mut ro = Rollout { obs_dim, act_dim, gamma: self.config.gamma, ..Rollout::default() };
        let mut values = Vec::with_capacity(n);
        let mut old_log_prob = Vec::with_capacity(n);
        let (mut finished_returns, mut finished_lengths) = (vec![], vec![]);
        let (ac, cc) = (&mut self.actor_cache, &mut self.critic_cache);
        let (policy, rng, ep) = (&self.state.policy, &mut self.state.rng, &mut self.state.episode);
        let sigma: Vec<f32> = policy.log_std.iter().map(|l| l.exp()).collect();
        for _ in 0..n {
            let o = to_f32(&self.obs);
            policy.forward(one_row(&o), ac, cc);
            let mean = ac.output();
            let mean = mean.as_slice().expect("standard layout");
            let a: Vec<f32> = (0..act_dim).map(|j| mean[j] + sigma[j] * rng.normal() as f32).collect();
            old_log_prob.push(gaussian_log_prob(&a, mean, &policy.log_std));
            values.push(cc.output()[[0, 0]] as f64);
            let env_a: Vec<f64> = a.iter().map(|&x| (x as f64).clamp(-1.0, 1.0)).collect();
            let s = self.env.step(&env_a).expect("clipped action is valid");
            ep.actions.push(env_a);
            obs_rows.extend(o);
            action_rows.extend(&a);
            ro.true_rewards.push(s.reward);
            ro.dones.push(s.terminated || s.truncated);
            ep.ret += s.reward;
            ep.len += 1;
            if s.truncated {
                policy.critic.forward(one_row(&to_f32(&s.obs)), cc);
                ro.truncation_values.push(Some(cc.output()[[0, 0]] as f64));
            } else {
                ro.truncation_values.push(None);
            }
            if s.terminated || s.truncated {
                finished_returns.push(ep.ret);
                finished_lengths.push(ep.len as f64);
                (ep.ret, ep.len) = (0.0, 0);
                ep.seed = rng.next_u64();
                ep.actions.clear();
                self.obs = self.env.reset(Some(ep.seed));
            } else {
                self.obs = s.obs;
            }
        }
        self.state.timesteps += n;
        ro.obs = Array2::from_shape_vec((n, obs_dim), obs_rows).expect("n × obs_dim");
        ro.actions = Array2::from_shape_vec((n, act_dim), action_rows).expect("n × act_dim");
        ro.last_obs = Array1::from(to_f32(&self.obs));
        Collected { rollout: ro, values, old_log_prob, finished_returns, finished_lengths }
    }

    /// Stage 2: the learning rewards (the reward source relabels the rollout, less
    /// `reward_offset`), the time-limit bootstrap `r_t + γ V(s_{t+1})` on truncations, and GAE:
    /// `(advantages, returns)`.
    fn compute_advantages(
        &mut self,
        c: &mut Collected,
        reward: &mut dyn RewardSource,
    ) -> (Array1<f64>, Array1<f64>) {
        let config = self.config;
        let ro = &mut c.rollout;
        reward.relabel(ro);
        if config.reward_offset != 0.0 {
            ro.rewards.iter_mut().for_each(|r| *r -= config.reward_offset);
        }
        let rewards = ro.with_bootstrap(&ro.rewards);
        let cc = &mut self.critic_cache;
        self.state.policy.critic.forward(ro.last_obs.view().insert_axis(Axis(0)), cc);
        let last_value = cc.output()[[0, 0]] as f64;
        let (adv, ret) = gae(&rewards, &c.values, &ro.dones, last_value, config.gamma, config.gae_lambda);
        (Array1::from(adv), Array1::from(ret))
    }

    /// Stage 3: `n_epochs` passes over the rollout in shuffled minibatches of `batch_size`,
    /// each a clipped-surrogate step ([`ppo_loss`]): backward through actor, log-std and
    /// critic, the global gradient norm clipped, one Adam step.
    fn update(&mut self, c: &Collected, adv: &Array1<f64>, ret: &Array1<f64>) -> UpdateStats {
        let config = self.config;
        let coefficients = LossCoefficients {
            clip_range: config.clip_range,
            ent_coef: config.ent_coef,
            vf_coef: config.vf_coef,
        };
        let (ro, n) = (&c.rollout, config.n_steps);
        let old_logp = Array1::from(c.old_log_prob.clone());
        let (ac, cc, grad) = (&mut self.actor_cache, &mut self.critic_cache, &mut self.grad);
        let (policy, adam, rng) = (&mut self.state.policy, &mut self.state.adam, &mut self.state.rng);
        let (na, nl) = (policy.actor.params.len(), policy.log_std.len());
        let mut order: Vec<usize> = (0..n).collect();
        let mut st = UpdateStats {
            policy_loss: 0.0,
            value_loss: 0.0,
            batches: 0,
            clipped: 0,
            seen: 0,
            last_epoch_kl: 0.0,
            last_epoch_batches: 0,
            first_kl: f64::NAN,
        };
        let bs = config.batch_size.min(n);
        for _ in 0..config.n_epochs {
            (st.last_epoch_kl, st.last_epoch_batches) = (0.0, 0);
            super::buffer::shuffle_minibatches(&mut order, rng);
            for chunk in order.chunks(bs) {
                let mb_obs = ro.obs.select(Axis(0), chunk);
                let mb_actions = ro.actions.select(Axis(0), chunk);
                let (mb_adv, mb_ret, mb_old) =
                    (adv.select(Axis(0), chunk), ret.select(Axis(0), chunk), old_logp.select(Axis(0), chunk));
                policy.forward(mb_obs.view(), ac, cc);
                let batch = LossBatch {
                    actions: mb_actions.view(),
                    old_log_prob: mb_old.view(),
                    advantages: mb_adv.view(),
                    returns: mb_ret.view(),
                };
                let (terms, g) = ppo_loss(
                    ac.output(),
                    ArrayView1::from(&policy.log_std),
                    cc.output(),
                    &batch,
                    coefficients,
                );
                st.clipped += terms.clipped;
                st.seen += chunk.len();
                grad.iter_mut().for_each(|g| *g = 0.0);
                {
                    let (ga, rest) = grad.split_at_mut(na);
                    let (gl, gc) = rest.split_at_mut(nl);
                    policy.actor.backward(ac, g.mean.view(), ga);
                    gl.copy_from_slice(g.log_std.as_slice().expect("contiguous"));
                    policy.critic.backward(cc, g.value.view(), gc);
                    clip_grad_norm(&mut [ga, gl, gc], config.max_grad_norm);
                }
                adam.step_parts(
                    &mut [&mut policy.actor.params, &mut policy.log_std, &mut policy.critic.params],
                    grad,
                );
                if st.first_kl.is_nan() {
                    st.first_kl = terms.approx_kl;
                }
                st.policy_loss += terms.policy_loss;
                st.value_loss += terms.value_loss;
                st.last_epoch_kl += terms.approx_kl;
                st.last_epoch_batches += 1;
                st.batches += 1;
            }
        }
        st
    }

    /// What the update records ([`UpdateMetrics`], CleanRL / SB3 names).
    fn metrics(&self, c: &Collected, ret: &Array1<f64>, st: &UpdateStats) -> UpdateMetrics {
        let var = |x: &[f64]| mean_std(x).1.powi(2);
        let ret = ret.as_slice().expect("contiguous");
        let resid: Vec<f64> = ret.iter().zip(&c.values).map(|(r, v)| r - v).collect();
        let var_ret = var(ret);
        let mean_or_nan = |x: &[f64]| if x.is_empty() { f64::NAN } else { mean_std(x).0 };
        UpdateMetrics {
            timesteps: self.state.timesteps,
            episodic_return: mean_or_nan(&c.finished_returns),
            episodic_length: mean_or_nan(&c.finished_lengths),
            policy_loss: st.policy_loss / st.batches as f64,
            value_loss: st.value_loss / st.batches as f64,
            entropy: gaussian_entropy(&self.state.policy.log_std) as f64,
            approx_kl: st.last_epoch_kl / st.last_epoch_batches.max(1) as f64,
            clip_fraction: st.clipped as f64 / st.seen.max(1) as f64,
            explained_variance: if var_ret == 0.0 { f64::NAN } else { 1.0 - var(&resid) / var_ret },
            learning_rate: self.config.learning_rate as f64,
            sps: self.state.timesteps as f64 / self.state.train_seconds,
            first_minibatch_kl: st.first_kl,
        }
    }

    /// Stage 4: evaluate the policy as it stands at every `eval_every` boundary crossed (inline,
    /// or queued for the evaluation thread), and gather the evaluations that finished.
    fn evaluate(&mut self) {
        let s = &mut self.state;
        while s.timesteps >= s.next_eval {
            s.evals.extend(self.evaluator.submit(s.timesteps, &s.policy));
            s.next_eval += self.config.eval_every;
        }
        s.evals.extend(self.evaluator.finished(false));
    }
}
