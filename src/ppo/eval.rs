//! PPO's deterministic evaluation (the paper's protocol: 20 episodes every 10k timesteps,
//! mean actions clipped to [-1, 1]), run inline or on a second thread beside training.
//!
//! The evaluated policy is the snapshot taken at the evaluation boundary, so where the
//! episodes run (inline, or on the evaluation thread while training goes on) changes the wall
//! clock only, never a number (tested: `tests/ppo.rs`).

use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::Instant;

use ndarray::Array2;
use serde::{Deserialize, Serialize};

use super::policy::ActorCritic;
use crate::envs::{Env, EnvName, Locomotion, Sim, make_on};
use crate::nn::Cache;

/// One deterministic evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalMetrics {
    /// Timesteps at evaluation.
    pub timesteps: usize,
    /// Mean true return over the episodes.
    #[serde(with = "crate::store::nan_as_null")]
    pub mean_return: f64,
    /// Its standard deviation.
    #[serde(with = "crate::store::nan_as_null")]
    pub std_return: f64,
    /// Mean episode length.
    #[serde(with = "crate::store::nan_as_null")]
    pub mean_length: f64,
    /// Wall-clock seconds the evaluation took.
    #[serde(with = "crate::store::nan_as_null")]
    pub seconds: f64,
}

/// Where evaluations run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EvalMode {
    /// In the training thread, between updates.
    #[default]
    Inline,
    /// On one evaluation thread, in order, while training goes on (for a run with a core to
    /// spare). The run waits for outstanding evaluations only at its end.
    Thread,
}

/// An evaluation not yet finished: the policy snapshot and when it was taken (part of a
/// checkpoint, so a resumed run evaluates it again and gets the same numbers).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PendingEval {
    /// Timesteps at the snapshot.
    pub timesteps: usize,
    /// The policy as it stood then.
    pub policy: ActorCritic,
}

/// Deterministic evaluation: `episodes` envs side by side, mean actions clipped to [-1, 1];
/// each episode's return and length.
pub fn evaluate(
    policy: &ActorCritic,
    name: EnvName,
    sim: Sim,
    episodes: usize,
    seed: u64,
) -> (Vec<f64>, Vec<usize>) {
    let mut envs: Vec<Locomotion> = (0..episodes).map(|_| make_on(name, sim)).collect();
    let mut obs: Vec<Vec<f64>> =
        envs.iter_mut().enumerate().map(|(i, e)| e.reset(Some(seed.wrapping_add(i as u64)))).collect();
    let mut live: Vec<bool> = vec![true; episodes];
    let (mut returns, mut lengths) = (vec![0.0; episodes], vec![0usize; episodes]);
    let obs_dim = policy.actor.input_dim();
    let mut cache = Cache::default();
    let mut action = vec![];
    while live.iter().any(|&l| l) {
        let idx: Vec<usize> = (0..episodes).filter(|&i| live[i]).collect();
        let batch = Array2::from_shape_fn((idx.len(), obs_dim), |(r, k)| obs[idx[r]][k] as f32);
        policy.actor.forward(batch.view(), &mut cache);
        for (mean, &i) in cache.output().rows().into_iter().zip(&idx) {
            action.clear();
            action.extend(mean.iter().map(|&m| (m as f64).clamp(-1.0, 1.0)));
            let s = envs[i].step(&action).expect("clipped mean action is valid");
            returns[i] += s.reward;
            lengths[i] += 1;
            obs[i] = s.obs;
            if s.terminated || s.truncated {
                live[i] = false;
            }
        }
    }
    (returns, lengths)
}

/// Mean and population standard deviation.
pub(crate) fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
}

/// What one evaluation job needs.
#[derive(Clone, Copy, Debug)]
struct Setting {
    env: EnvName,
    sim: Sim,
    episodes: usize,
    seed: u64,
}

fn run_one(s: Setting, timesteps: usize, policy: &ActorCritic) -> EvalMetrics {
    let t0 = Instant::now();
    let (r, l) = evaluate(policy, s.env, s.sim, s.episodes, s.seed);
    let (mean_return, std_return) = mean_std(&r);
    EvalMetrics {
        timesteps,
        mean_return,
        std_return,
        mean_length: l.iter().sum::<usize>() as f64 / l.len().max(1) as f64,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

struct Worker {
    jobs: Option<Sender<PendingEval>>,
    results: Receiver<EvalMetrics>,
    handle: Option<JoinHandle<()>>,
}

/// Runs a training run's evaluations, inline or on its own thread, and hands them back in
/// the order they were submitted.
pub struct Evaluator {
    setting: Setting,
    worker: Option<Worker>,
    pending: VecDeque<PendingEval>,
}

impl Evaluator {
    /// An evaluator of `episodes` episodes of `env` on the model `sim`, from reset seeds
    /// `seed, seed + 1, …`.
    pub fn new(env: EnvName, sim: Sim, episodes: usize, seed: u64, mode: EvalMode) -> Self {
        let setting = Setting { env, sim, episodes, seed };
        let worker = (mode == EvalMode::Thread).then(|| {
            let (jobs, inbox) = channel::<PendingEval>();
            let (outbox, results) = channel();
            let handle = std::thread::Builder::new()
                .name("adapref-eval".into())
                .spawn(move || {
                    for job in inbox {
                        if outbox.send(run_one(setting, job.timesteps, &job.policy)).is_err() {
                            break;
                        }
                    }
                })
                .expect("spawn the evaluation thread");
            Worker { jobs: Some(jobs), results, handle: Some(handle) }
        });
        Evaluator { setting, worker, pending: VecDeque::new() }
    }

    /// Evaluates `policy` as it stands at `timesteps`: now (inline; the metrics are returned)
    /// or on the evaluation thread (collect them with [`Evaluator::finished`]).
    pub fn submit(&mut self, timesteps: usize, policy: &ActorCritic) -> Option<EvalMetrics> {
        let w = match &self.worker {
            None => return Some(run_one(self.setting, timesteps, policy)),
            Some(w) => w,
        };
        let job = PendingEval { timesteps, policy: policy.clone() };
        w.jobs.as_ref().expect("open").send(job.clone()).expect("the evaluation thread is alive");
        self.pending.push_back(job);
        None
    }

    /// Evaluations finished since the last call, in submission order (`wait`: block until
    /// all submitted ones are done).
    pub fn finished(&mut self, wait: bool) -> Vec<EvalMetrics> {
        let mut out = vec![];
        if let Some(w) = &self.worker {
            while !self.pending.is_empty() {
                let got = if wait {
                    Some(w.results.recv().expect("the evaluation thread finished its jobs"))
                } else {
                    w.results.try_recv().ok()
                };
                match got {
                    Some(m) => {
                        let job = self.pending.pop_front().expect("a pending job");
                        debug_assert_eq!(job.timesteps, m.timesteps);
                        out.push(m);
                    }
                    None => break,
                }
            }
        }
        out
    }

    /// Submitted evaluations not yet collected (for a checkpoint).
    pub fn pending(&self) -> Vec<PendingEval> {
        self.pending.iter().cloned().collect()
    }
}

impl Drop for Evaluator {
    fn drop(&mut self) {
        if let Some(w) = &mut self.worker {
            w.jobs.take();
            if let Some(h) = w.handle.take() {
                let _ = h.join();
            }
        }
    }
}

/// The final policy's extra evaluation ([`super::PpoConfig::final_eval_episodes`]): every
/// episode's true return and length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FinalEval {
    /// Timesteps trained.
    pub timesteps: usize,
    /// Reset seeds `seed, seed + 1, …` of the episodes.
    pub seed: u64,
    /// Each episode's true return.
    pub returns: Vec<f64>,
    /// Each episode's length.
    pub lengths: Vec<usize>,
    /// Mean of `returns`.
    pub mean_return: f64,
}

/// Evaluates `policy` deterministically on `config.final_eval_episodes` episodes of
/// `config.env` after `timesteps`, from reset seeds derived from the run's seed and apart from
/// those of the periodic evaluations.
pub fn final_evaluation(config: &super::PpoConfig, policy: &ActorCritic, timesteps: usize) -> FinalEval {
    let seed = config.seed.wrapping_mul(0x9E37_79B9).wrapping_add(7_000_003);
    let (returns, lengths) = evaluate(policy, config.env, config.sim, config.final_eval_episodes, seed);
    let mean_return = mean_std(&returns).0;
    FinalEval { timesteps, seed, returns, lengths, mean_return }
}
