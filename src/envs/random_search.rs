//! Augmented Random Search over linear policies (Mania, Guy, Recht 2018, "ARS V2-t"): the
//! simple optimiser of the learnability check. It needs nothing but the true reward, so it
//! shows that an environment can be learned before PPO enters.
//!
//! Policy `a = clip(M (o - μ) / σ, -1, 1)` with running observation statistics (μ, σ). Each
//! iteration draws `directions` Gaussian perturbations δ, runs `M ± ν δ` for one episode each,
//! keeps the `top` directions by `max(r+, r-)` and steps
//! `M += α / (top · σ_R) Σ (r+ - r-) δ`, σ_R the standard deviation of the kept returns.

use ndarray::{Array1, Array2, ArrayView1};
use ndarray_rand::RandomExt;
use ndarray_rand::rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::{Env, EnvName, Locomotion, make};
use crate::rng::Rng;

/// ARS hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArsConfig {
    /// Iterations. Default 40.
    pub iterations: usize,
    /// N, perturbation directions per iteration. Default 8.
    pub directions: usize,
    /// b, directions kept for the update. Default 4.
    pub top: usize,
    /// α, step size. Default 0.02.
    pub step_size: f64,
    /// ν, exploration noise. Default 0.03.
    pub noise: f64,
    /// Seed of the perturbations and of the episodes' reset noise. Default 0.
    pub seed: u64,
    /// Evaluation episodes of the final policy and of each baseline. Default 3.
    pub eval_episodes: usize,
}

impl Default for ArsConfig {
    fn default() -> Self {
        ArsConfig {
            iterations: 40,
            directions: 8,
            top: 4,
            step_size: 0.02,
            noise: 0.03,
            seed: 0,
            eval_episodes: 3,
        }
    }
}

/// What the learnability check found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnabilityReport {
    /// Task.
    pub env: EnvName,
    /// The search's configuration.
    pub config: ArsConfig,
    /// Mean return of the zero-torque policy.
    pub zero_return: f64,
    /// Mean return of the uniform random policy.
    pub random_return: f64,
    /// Mean return of the learned linear policy (deterministic, no perturbation).
    pub learned_return: f64,
    /// Mean return of the unperturbed policy at each iteration (one episode).
    pub curve: Vec<f64>,
    /// Environment steps used by the search.
    pub env_steps: usize,
}

/// Running mean and variance (Welford), merged in a fixed order for determinism.
#[derive(Clone, Debug)]
struct ObsStats {
    n: f64,
    mean: Array1<f64>,
    m2: Array1<f64>,
}

impl ObsStats {
    fn new(dim: usize) -> Self {
        ObsStats { n: 0.0, mean: Array1::zeros(dim), m2: Array1::zeros(dim) }
    }

    fn push(&mut self, x: &[f64]) {
        self.n += 1.0;
        for ((m, s), &v) in self.mean.iter_mut().zip(&mut self.m2).zip(x) {
            let d = v - *m;
            *m += d / self.n;
            *s += d * (v - *m);
        }
    }

    fn merge(&mut self, o: &ObsStats) {
        if o.n == 0.0 {
            return;
        }
        let n = self.n + o.n;
        let d = &o.mean - &self.mean;
        self.m2 += &(&o.m2 + &(&d * &d * (self.n * o.n / n)));
        self.mean.scaled_add(o.n / n, &d);
        self.n = n;
    }

    fn std(&self) -> Array1<f64> {
        self.m2.mapv(|s| if self.n > 1.0 { (s / self.n).sqrt().max(1e-2) } else { 1.0 })
    }
}

/// A linear policy `clip(M (o - μ) / σ, -1, 1)` with frozen normalisation; `M` is
/// `act_dim × obs_dim`.
#[derive(Clone, Debug)]
struct Linear<'a> {
    m: &'a Array2<f64>,
    mean: &'a Array1<f64>,
    std: &'a Array1<f64>,
}

impl Linear<'_> {
    fn act(&self, obs: &[f64], out: &mut [f64]) {
        let z = (&ArrayView1::from(obs) - self.mean) / self.std;
        for (a, v) in out.iter_mut().zip(self.m.dot(&z)) {
            *a = v.clamp(-1.0, 1.0);
        }
    }
}

/// One episode: return, steps, and the observation statistics it saw.
fn episode(env: &mut Locomotion, policy: &Linear, seed: u64) -> (f64, usize, ObsStats) {
    let mut obs = env.reset(Some(seed));
    let mut stats = ObsStats::new(obs.len());
    let mut a = vec![0.0; env.spec().act_dim];
    let (mut ret, mut steps) = (0.0, 0);
    loop {
        stats.push(&obs);
        policy.act(&obs, &mut a);
        let s = env.step(&a).expect("finite clipped action");
        ret += s.reward;
        steps += 1;
        obs = s.obs;
        if s.terminated || s.truncated {
            return (ret, steps, stats);
        }
    }
}

/// Mean return of a fixed action rule over `episodes` episodes.
fn baseline(name: EnvName, episodes: usize, seed: u64, random: bool) -> f64 {
    let mut env = make(name);
    let mut rng = Rng::new(seed);
    let n = env.spec().act_dim;
    let mut total = 0.0;
    for e in 0..episodes {
        env.reset(Some(seed + 1000 + e as u64));
        loop {
            let a: Vec<f64> = (0..n).map(|_| if random { rng.uniform_in(-1.0, 1.0) } else { 0.0 }).collect();
            let s = env.step(&a).expect("valid action");
            total += s.reward;
            if s.terminated || s.truncated {
                break;
            }
        }
    }
    total / episodes as f64
}

/// Runs ARS on `name` and compares the learned policy with the zero and random baselines.
/// Rollouts run on two threads; results do not depend on the scheduling.
pub fn learnability(
    name: EnvName,
    config: ArsConfig,
    mut progress: impl FnMut(usize, f64),
) -> LearnabilityReport {
    let probe = make(name);
    let (obs_dim, act_dim) = (probe.spec().obs_dim, probe.spec().act_dim);
    let mut rng = Rng::new(config.seed);
    let mut m = Array2::<f64>::zeros((act_dim, obs_dim));
    let mut stats = ObsStats::new(obs_dim);
    let mut curve = vec![];
    let mut env_steps = 0;
    let mut envs: Vec<Locomotion> = (0..2).map(|_| make(name)).collect();
    for it in 0..config.iterations {
        let (mean, std) = (stats.mean.clone(), stats.std());
        // The perturbations δ, standard Gaussian matrices drawn by ndarray-rand from `rng`.
        let deltas: Vec<Array2<f64>> =
            (0..config.directions).map(|_| Array2::random_using(m.dim(), StandardNormal, &mut rng)).collect();
        let episode_seed = rng.next_u64();
        // Job k: direction k/2, sign + (even) or - (odd); all on the same reset seed.
        let jobs: Vec<(usize, f64)> =
            (0..2 * config.directions).map(|k| (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 })).collect();
        let mut results: Vec<(f64, usize, ObsStats)> = Vec::with_capacity(jobs.len());
        let chunks: Vec<&[(usize, f64)]> = jobs.chunks(jobs.len().div_ceil(2)).collect();
        let run = |env: &mut Locomotion, chunk: &[(usize, f64)]| {
            chunk
                .iter()
                .map(|&(k, sign)| {
                    let w = &m + &(&deltas[k] * (sign * config.noise));
                    episode(env, &Linear { m: &w, mean: &mean, std: &std }, episode_seed)
                })
                .collect::<Vec<_>>()
        };
        let (left, right) = envs.split_at_mut(1);
        std::thread::scope(|scope| {
            let a = scope.spawn(|| run(&mut left[0], chunks[0]));
            let b = chunks.get(1).map(|c| run(&mut right[0], c)).unwrap_or_default();
            results.extend(a.join().expect("rollout thread"));
            results.extend(b);
        });
        let mut scored: Vec<(f64, f64, usize)> =
            (0..config.directions).map(|k| (results[2 * k].0, results[2 * k + 1].0, k)).collect();
        for r in &results {
            env_steps += r.1;
            stats.merge(&r.2);
        }
        scored.sort_by(|x, y| y.0.max(y.1).total_cmp(&x.0.max(x.1)).then(x.2.cmp(&y.2)));
        let kept = &scored[..config.top.min(scored.len())];
        let all: Vec<f64> = kept.iter().flat_map(|s| [s.0, s.1]).collect();
        let mu = all.iter().sum::<f64>() / all.len() as f64;
        let sd = (all.iter().map(|r| (r - mu).powi(2)).sum::<f64>() / all.len() as f64).sqrt().max(1e-8);
        for &(rp, rm, k) in kept {
            let c = config.step_size / (kept.len() as f64 * sd) * (rp - rm);
            m.scaled_add(c, &deltas[k]);
        }
        let (mean, std) = (stats.mean.clone(), stats.std());
        let (r, steps, _) = episode(&mut envs[0], &Linear { m: &m, mean: &mean, std: &std }, episode_seed);
        env_steps += steps;
        curve.push(r);
        progress(it, r);
    }
    let (mean, std) = (stats.mean.clone(), stats.std());
    let policy = Linear { m: &m, mean: &mean, std: &std };
    let learned_return = (0..config.eval_episodes)
        .map(|e| episode(&mut envs[0], &policy, config.seed + 1000 + e as u64).0)
        .sum::<f64>()
        / config.eval_episodes as f64;
    LearnabilityReport {
        env: name,
        config,
        zero_return: baseline(name, config.eval_episodes, config.seed, false),
        random_return: baseline(name, config.eval_episodes, config.seed, true),
        learned_return,
        curve,
        env_steps,
    }
}
