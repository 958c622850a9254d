//! The PPO training loop (CleanRL's structure, Stable-Baselines3's semantics): collect
//! `n_steps` transitions, relabel their rewards through a [`RewardSource`], bootstrap
//! time-limit truncations, compute GAE, then `n_epochs` passes of clipped-surrogate updates
//! over shuffled minibatches; evaluate deterministically every `eval_every` timesteps.

use std::time::Instant;

use ndarray::{Array1, Array2, ArrayView1, ArrayView2, Axis};

use super::buffer::gae;

use super::checkpoint::{Checkpoint, ResumeError};
use super::config::PpoConfig;

use super::eval::{EvalMetrics, EvalMode, Evaluator, mean_std};

use super::loss::{LossBatch, LossCoefficients, ppo_loss};
use super::metrics::UpdateMetrics;

use super::policy::{ActorCritic, gaussian_entropy, gaussian_log_prob};

use crate::envs::{Env, Locomotion};

use crate::nn::{Adam, Cache, clip_grad_norm};

use crate::rng::Rng;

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
}

fn to_f32(x: &[f64]) -> Vec<f32> {
    x.iter().map(|&v| v as f32).collect()
}

/// One observation as a `1 × obs_dim` batch.
fn one_row(x: &[f32]) -> ArrayView2<'_, f32> {
    ArrayView2::from_shape((1, x.len()), x).expect("1 × obs_dim")
}

/// The env PPO trains on: `config.env`, without termination under `fixed_horizon`.
pub fn training_env(config: &PpoConfig) -> Locomotion {
    let mut robot = config.env.robot();
    if config.fixed_horizon {
        robot.terminates = false;
    }
    Locomotion::new(robot)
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
    if let Some(c) = &resume {
        c.verify(config)?;
    }
    let mut env = training_env(config);
    let (obs_dim, act_dim) = (env.spec().obs_dim, env.spec().act_dim);
    let eval_seed = config.seed.wrapping_mul(0x9E37_79B9).wrapping_add(1_000_003);
    let mut evaluator = Evaluator::new(config.env, config.eval_episodes, eval_seed, eval_mode);
    let mut pending_on_resume = vec![];
    let (mut rng, mut policy, mut adam, mut timesteps, mut next_eval, mut train_seconds);
    let (mut episode_seed, mut episode_actions, mut ep_ret, mut ep_len, mut updates, mut evals);
    let mut obs;
    match resume {
        Some(c) => {
            reward.load_state(&c.reward_source).map_err(ResumeError::RewardSource)?;
            rng = c.rng;
            policy = c.policy;
            adam = c.adam;
            timesteps = c.timesteps;
            next_eval = c.next_eval;
            train_seconds = c.train_seconds;
            episode_seed = c.episode_seed;
            (ep_ret, ep_len, updates, evals) = (c.episode_return, c.episode_length, c.updates, c.evals);
            obs = env.reset(Some(episode_seed));
            for a in &c.episode_actions {
                obs = env.step(a).expect("replayed actions are valid").obs;
            }
            episode_actions = c.episode_actions;
            pending_on_resume = c.pending_evals;
        }
        None => {
            rng = Rng::new(config.seed);
            policy = ActorCritic::new(obs_dim, act_dim, config.hidden, &mut rng);
            adam = Adam::new(policy.num_params(), config.learning_rate, config.adam_eps);
            (timesteps, train_seconds) = (0, 0.0);
            next_eval = if config.eval_every > 0 { config.eval_every } else { usize::MAX };
            episode_seed = rng.next_u64();
            obs = env.reset(Some(episode_seed));
            (episode_actions, ep_ret, ep_len, updates, evals) = (vec![], 0.0, 0, vec![], vec![]);
        }
    }
    for job in pending_on_resume {
        evals.extend(evaluator.submit(job.timesteps, &job.policy));
    }
    let mut grad = vec![0.0f32; policy.num_params()];
    let (na, nl) = (policy.actor.params.len(), policy.log_std.len());
    let (mut ac, mut cc) = (Cache::default(), Cache::default());
    let coefficients = LossCoefficients {
        clip_range: config.clip_range,
        ent_coef: config.ent_coef,
        vf_coef: config.vf_coef,
    };
    while timesteps < config.total_timesteps {
        let started = Instant::now();
        // 1. Collect a rollout.
        let n = config.n_steps;
        let (mut obs_rows, mut action_rows) =
            (Vec::with_capacity(n * obs_dim), Vec::with_capacity(n * act_dim));
        let mut ro = Rollout { obs_dim, act_dim, gamma: config.gamma, ..Rollout::default() };
        let mut values = Vec::with_capacity(n);
        let mut old_logp = Vec::with_capacity(n);
        let (mut finished_returns, mut finished_lengths) = (vec![], vec![]);
        let sigma: Vec<f32> = policy.log_std.iter().map(|l| l.exp()).collect();
        for _ in 0..n {
            let o = to_f32(&obs);
            policy.forward(one_row(&o), &mut ac, &mut cc);
            let mean = ac.output();
            let mean = mean.as_slice().expect("standard layout");
            let a: Vec<f32> = (0..act_dim).map(|j| mean[j] + sigma[j] * rng.normal() as f32).collect();
            old_logp.push(gaussian_log_prob(&a, mean, &policy.log_std));
            values.push(cc.output()[[0, 0]] as f64);
            let env_a: Vec<f64> = a.iter().map(|&x| (x as f64).clamp(-1.0, 1.0)).collect();
            let s = env.step(&env_a).expect("clipped action is valid");
            episode_actions.push(env_a);
            obs_rows.extend(o);
            action_rows.extend(&a);
            ro.true_rewards.push(s.reward);
            ro.dones.push(s.terminated || s.truncated);
            ep_ret += s.reward;
            ep_len += 1;
            if s.truncated {
                policy.critic.forward(one_row(&to_f32(&s.obs)), &mut cc);
                ro.truncation_values.push(Some(cc.output()[[0, 0]] as f64));
            } else {
                ro.truncation_values.push(None);
            }
            if s.terminated || s.truncated {
                finished_returns.push(ep_ret);
                finished_lengths.push(ep_len as f64);
                (ep_ret, ep_len) = (0.0, 0);
                episode_seed = rng.next_u64();
                episode_actions.clear();
                obs = env.reset(Some(episode_seed));
            } else {
                obs = s.obs;
            }
        }
        timesteps += n;
        ro.obs = Array2::from_shape_vec((n, obs_dim), obs_rows).expect("n × obs_dim");
        ro.actions = Array2::from_shape_vec((n, act_dim), action_rows).expect("n × act_dim");
        ro.last_obs = Array1::from(to_f32(&obs));
        // 2. Rewards, truncation bootstrap, GAE.
        reward.relabel(&mut ro);
        if config.reward_offset != 0.0 {
            ro.rewards.iter_mut().for_each(|r| *r -= config.reward_offset);
        }
        let rewards = ro.with_bootstrap(&ro.rewards);
        policy.critic.forward(ro.last_obs.view().insert_axis(Axis(0)), &mut cc);
        let last_value = cc.output()[[0, 0]] as f64;
        let (adv, ret) = gae(&rewards, &values, &ro.dones, last_value, config.gamma, config.gae_lambda);
        let (adv_a, ret_a, old_logp_a) = (Array1::from(adv), Array1::from(ret), Array1::from(old_logp));
        // 3. Update.
        let mut order: Vec<usize> = (0..n).collect();
        let (mut pl_sum, mut vl_sum, mut batches, mut clipped, mut seen) = (0.0, 0.0, 0usize, 0usize, 0usize);
        // SB3 logs the approximate KL of the last epoch only.
        let (mut kl_epoch, mut epoch_batches, mut first_kl) = (0.0, 0usize, f64::NAN);
        let bs = config.batch_size.min(n);
        for _ in 0..config.n_epochs {
            (kl_epoch, epoch_batches) = (0.0, 0);
            super::buffer::shuffle_minibatches(&mut order, &mut rng);
            for chunk in order.chunks(bs) {
                let mb_obs = ro.obs.select(Axis(0), chunk);
                let mb_actions = ro.actions.select(Axis(0), chunk);
                let (mb_adv, mb_ret, mb_old) = (
                    adv_a.select(Axis(0), chunk),
                    ret_a.select(Axis(0), chunk),
                    old_logp_a.select(Axis(0), chunk),
                );
                policy.forward(mb_obs.view(), &mut ac, &mut cc);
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
                clipped += terms.clipped;
                seen += chunk.len();
                grad.iter_mut().for_each(|g| *g = 0.0);
                {
                    let (ga, rest) = grad.split_at_mut(na);
                    let (gl, gc) = rest.split_at_mut(nl);
                    policy.actor.backward(&ac, g.mean.view(), ga);
                    gl.copy_from_slice(g.log_std.as_slice().expect("contiguous"));
                    policy.critic.backward(&cc, g.value.view(), gc);
                    clip_grad_norm(&mut [ga, gl, gc], config.max_grad_norm);
                }
                adam.step_parts(
                    &mut [&mut policy.actor.params, &mut policy.log_std, &mut policy.critic.params],
                    &grad,
                );
                if first_kl.is_nan() {
                    first_kl = terms.approx_kl;
                }
                pl_sum += terms.policy_loss;
                vl_sum += terms.value_loss;
                kl_epoch += terms.approx_kl;
                epoch_batches += 1;
                batches += 1;
            }
        }
        let var = |x: &[f64]| mean_std(x).1.powi(2);
        let ret = ret_a.as_slice().expect("contiguous");
        let resid: Vec<f64> = ret.iter().zip(&values).map(|(r, v)| r - v).collect();
        let var_ret = var(ret);
        train_seconds += started.elapsed().as_secs_f64();
        let m = UpdateMetrics {
            timesteps,
            episodic_return: if finished_returns.is_empty() {
                f64::NAN
            } else {
                mean_std(&finished_returns).0
            },
            episodic_length: if finished_lengths.is_empty() {
                f64::NAN
            } else {
                mean_std(&finished_lengths).0
            },
            policy_loss: pl_sum / batches as f64,
            value_loss: vl_sum / batches as f64,
            entropy: gaussian_entropy(&policy.log_std) as f64,
            approx_kl: kl_epoch / epoch_batches.max(1) as f64,
            clip_fraction: clipped as f64 / seen.max(1) as f64,
            explained_variance: if var_ret == 0.0 { f64::NAN } else { 1.0 - var(&resid) / var_ret },
            learning_rate: config.learning_rate as f64,
            sps: timesteps as f64 / train_seconds,
            first_minibatch_kl: first_kl,
        };
        // 4. Evaluate the policy as it stands at the boundary (inline, or queued).
        while timesteps >= next_eval {
            evals.extend(evaluator.submit(timesteps, &policy));
            next_eval += config.eval_every;
        }
        evals.extend(evaluator.finished(false));
        on_update(&m, evals.last());
        updates.push(m);
        checkpoint(&Checkpoint {
            config: config.clone(),
            timesteps,
            next_eval,
            train_seconds,
            policy: policy.clone(),
            adam: adam.clone(),
            rng: rng.clone(),
            episode_seed,
            episode_actions: episode_actions.clone(),
            episode_return: ep_ret,
            episode_length: ep_len,
            updates: updates.clone(),
            evals: evals.clone(),
            reward_source: reward.save_state(),
            pending_evals: evaluator.pending(),
        });
    }
    evals.extend(evaluator.finished(true));
    Ok(TrainResult { policy, updates, evals })
}
