//! Side-by-side measurement of our robots against PyBullet 3.2.7 (issue 12): the reference
//! rollouts that `benches/pybullet/reference.py rollouts` records (zero torque, uniform random
//! actions, a replayed action file from PyBullet's own reset states) and the same runs here.
//!
//! The reference is data (`tests/fixtures/pybullet_<env>_rollouts.json`); nothing here runs
//! Python. [`measure`] returns both sides, which the parity tests, `adapref parity` and the
//! parity figure read.

use serde::{Deserialize, Serialize};

use super::{CheckPolicy, Env, EnvName, RewardTerms, Sim, make_on, run_policy};

/// Mean reward terms per step, as PyBullet's `env.rewards` (feet-collision term left out: 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeanTerms {
    /// Alive bonus.
    pub alive: f64,
    /// Progress toward the target.
    pub progress: f64,
    /// Electricity cost.
    pub electricity: f64,
    /// Joints-at-limit cost.
    pub joints_at_limit: f64,
}

impl From<RewardTerms> for MeanTerms {
    fn from(t: RewardTerms) -> Self {
        MeanTerms {
            alive: t.alive,
            progress: t.progress,
            electricity: t.electricity,
            joints_at_limit: t.joints_at_limit,
        }
    }
}

/// One zero-torque episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ZeroEpisode {
    /// Reset seed.
    pub seed: u64,
    /// Steps until termination or the time limit.
    pub length: usize,
    /// Undiscounted return.
    #[serde(rename = "return")]
    pub ret: f64,
    /// Torso x displacement, m.
    pub dx: f64,
    /// Torso z at the last step, m.
    pub final_torso_z: f64,
}

/// Episodes of one policy.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Episodes {
    /// Length of each completed episode.
    pub episode_lengths: Vec<usize>,
    /// Return of each completed episode.
    pub episode_returns: Vec<f64>,
    /// Torso x displacement of each completed episode, m.
    pub episode_dx: Vec<f64>,
    /// Steps run.
    pub steps: usize,
    /// Mean reward terms per step.
    pub mean_terms: MeanTerms,
}

impl Episodes {
    /// Mean episode length.
    pub fn mean_length(&self) -> f64 {
        mean(self.episode_lengths.iter().map(|&l| l as f64))
    }

    /// The `q` quantile of the episode lengths (nearest rank).
    pub fn length_quantile(&self, q: f64) -> f64 {
        let mut v: Vec<usize> = self.episode_lengths.clone();
        v.sort_unstable();
        if v.is_empty() {
            return f64::NAN;
        }
        let i = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
        v[i] as f64
    }

    /// Mean episode return.
    pub fn mean_return(&self) -> f64 {
        mean(self.episode_returns.iter().copied())
    }
}

/// The replayed action file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// Its episodes.
    #[serde(flatten)]
    pub episodes: Episodes,
    /// The joint angles PyBullet drew at each reset, in order.
    pub reset_angles: Vec<Vec<f64>>,
    /// The first observations of the first episode (reset, then one per step).
    pub first_observations: Vec<Vec<f64>>,
    /// The reward terms [alive, progress, electricity, joints_at_limit] of those steps.
    pub first_terms: Vec<[f64; 4]>,
}

/// What PyBullet did (one fixture file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Zero torque, one episode per seed 0..9.
    pub zero: Vec<ZeroEpisode>,
    /// Uniform random actions.
    pub random: Episodes,
    /// The replayed action file.
    pub replay: Replay,
}

/// Both sides of every comparison for one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parity {
    /// Task.
    pub env: EnvName,
    /// Version of the rapier model measured.
    #[serde(default)]
    pub sim: Sim,
    /// PyBullet's runs.
    pub pybullet: Reference,
    /// The same runs here: zero torque from the same seeds, random actions for as many steps,
    /// the action file from PyBullet's reset angles at every reset.
    pub adapref: Reference,
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// Runs our side of `reference` for `env`, replaying `actions` (the fixture's action file).
pub fn measure(env: EnvName, sim: Sim, reference: &Reference, actions: &[Vec<f64>]) -> Parity {
    let zero = reference
        .zero
        .iter()
        .map(|z| {
            let r = run_policy_episode(env, sim, z.seed);
            ZeroEpisode { seed: z.seed, ..r }
        })
        .collect();
    let r = run_policy(env, sim, reference.random.steps.max(1), 0, CheckPolicy::Random);
    let random = Episodes {
        episode_lengths: r.episode_lengths,
        episode_returns: r.episode_returns,
        episode_dx: r.episode_dx,
        steps: r.steps,
        mean_terms: r.reward_terms.into(),
    };
    let replay = replay(env, sim, &reference.replay, actions);
    Parity { env, sim, pybullet: reference.clone(), adapref: Reference { zero, random, replay } }
}

fn run_policy_episode(env: EnvName, sim: Sim, seed: u64) -> ZeroEpisode {
    let mut e = make_on(env, sim);
    e.reset(Some(seed));
    let x0 = e.torso_x();
    let zeros = vec![0.0; e.spec().act_dim];
    let (mut ret, mut length) = (0.0, 0);
    let z = loop {
        let s = e.step(&zeros).expect("zero action is valid");
        ret += s.reward;
        length += 1;
        if s.terminated || s.truncated {
            break s.obs[0];
        }
    };
    let z0 = env.robot().bodies[0].pos[2];
    ZeroEpisode { seed, length, ret, dx: e.torso_x() - x0, final_torso_z: z + z0 }
}

/// The action file from PyBullet's reset angles (the last one repeats if we need more resets).
fn replay(env: EnvName, sim: Sim, reference: &Replay, actions: &[Vec<f64>]) -> Replay {
    let mut e = make_on(env, sim);
    let angle = |k: usize| reference.reset_angles.get(k).or(reference.reset_angles.last()).cloned();
    let start = angle(0).unwrap_or_else(|| vec![0.0; e.spec().act_dim]);
    let mut out = Replay { reset_angles: vec![start.clone()], ..Replay::default() };
    out.first_observations.push(e.reset_to(&start));
    let keep = reference.first_observations.len().saturating_sub(1);
    let (mut ret, mut len, mut x0) = (0.0, 0usize, e.torso_x());
    let mut sum = RewardTerms::default();
    for a in actions {
        let s = e.step(a).expect("the action file has act_dim finite values per row");
        if out.episodes.episode_lengths.is_empty() && out.first_terms.len() < keep {
            out.first_observations.push(s.obs.clone());
            let t = s.terms;
            out.first_terms.push([t.alive, t.progress, t.electricity, t.joints_at_limit]);
        }
        sum += s.terms;
        out.episodes.steps += 1;
        ret += s.reward;
        len += 1;
        if s.terminated || s.truncated {
            out.episodes.episode_lengths.push(len);
            out.episodes.episode_returns.push(ret);
            out.episodes.episode_dx.push(e.torso_x() - x0);
            let q = angle(out.episodes.episode_lengths.len()).expect("a reset state");
            e.reset_to(&q);
            out.reset_angles.push(q);
            (ret, len, x0) = (0.0, 0, e.torso_x());
        }
    }
    out.episodes.mean_terms = sum.per_step(out.episodes.steps).into();
    out
}

/// One line of the parity table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Task.
    pub env: EnvName,
    /// What is compared.
    pub quantity: String,
    /// PyBullet's value.
    pub pybullet: f64,
    /// Ours.
    pub adapref: f64,
}

impl Parity {
    /// The headline comparisons: zero-torque and random-policy length and return, the random
    /// policy's reward terms, and the replayed file's episodes.
    pub fn rows(&self) -> Vec<Row> {
        let (p, a) = (&self.pybullet, &self.adapref);
        let zl = |r: &Reference| mean(r.zero.iter().map(|z| z.length as f64));
        let zr = |r: &Reference| mean(r.zero.iter().map(|z| z.ret));
        let zz = |r: &Reference| mean(r.zero.iter().map(|z| z.final_torso_z));
        let mut rows = vec![];
        let mut push = |q: &str, x: f64, y: f64| {
            rows.push(Row { env: self.env, quantity: q.to_string(), pybullet: x, adapref: y })
        };
        push("zero torque: mean length", zl(p), zl(a));
        push("zero torque: mean return", zr(p), zr(a));
        push("zero torque: final torso z", zz(p), zz(a));
        push("random: mean length", p.random.mean_length(), a.random.mean_length());
        push(
            "random: 25th percentile length",
            p.random.length_quantile(0.25),
            a.random.length_quantile(0.25),
        );
        push("random: median length", p.random.length_quantile(0.5), a.random.length_quantile(0.5));
        push("random: mean return", p.random.mean_return(), a.random.mean_return());
        push(
            "random: mean torso dx",
            mean(p.random.episode_dx.iter().copied()),
            mean(a.random.episode_dx.iter().copied()),
        );
        let (pt, at) = (p.random.mean_terms, a.random.mean_terms);
        push("random: alive / step", pt.alive, at.alive);
        push("random: progress / step", pt.progress, at.progress);
        push("random: electricity / step", pt.electricity, at.electricity);
        push("random: joints_at_limit / step", pt.joints_at_limit, at.joints_at_limit);
        push("replay: mean length", p.replay.episodes.mean_length(), a.replay.episodes.mean_length());
        push("replay: mean return", p.replay.episodes.mean_return(), a.replay.episodes.mean_return());
        rows
    }

    /// Largest absolute difference of the continuous observation entries (every entry but the
    /// trailing foot-contact flags) at each replayed step (0 = the reset state), over the first
    /// `steps` steps of the first episode.
    pub fn replay_obs_error(&self, steps: usize) -> Vec<f64> {
        let feet = self.env.robot().feet.len();
        let (p, a) = (&self.pybullet.replay.first_observations, &self.adapref.replay.first_observations);
        p.iter()
            .zip(a)
            .take(steps + 1)
            .map(|(x, y)| {
                let n = x.len() - feet;
                x[..n].iter().zip(&y[..n]).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max)
            })
            .collect()
    }

    /// Share of foot-contact flags that agree over the first `steps` replayed steps.
    pub fn replay_contact_agreement(&self, steps: usize) -> f64 {
        let feet = self.env.robot().feet.len();
        let (p, a) = (&self.pybullet.replay.first_observations, &self.adapref.replay.first_observations);
        let (mut same, mut all) = (0usize, 0usize);
        for (x, y) in p.iter().zip(a).take(steps + 1) {
            for (u, v) in x[x.len() - feet..].iter().zip(&y[y.len() - feet..]) {
                same += usize::from(u == v);
                all += 1;
            }
        }
        same as f64 / all.max(1) as f64
    }
}

/// A fixture that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ParityError {
    /// The file cannot be read.
    #[error("reading {path}: {source}")]
    Io { path: std::path::PathBuf, source: std::io::Error },
    /// The file is not the reference JSON `reference.py rollouts` writes.
    #[error("{path} is not a PyBullet reference (benches/pybullet/reference.py rollouts): {source}")]
    Json { path: std::path::PathBuf, source: serde_json::Error },
    /// The action file is malformed.
    #[error("{path}: {source}")]
    Actions { path: std::path::PathBuf, source: super::ActionsError },
}

/// Reads `<dir>/pybullet_<env>_rollouts.json` and its action file `<dir>/actions_<env>.csv`.
///
/// # Errors
/// [`ParityError`] naming the file that is missing or malformed.
pub fn load_reference(
    dir: &std::path::Path,
    env: EnvName,
) -> Result<(Reference, Vec<Vec<f64>>), ParityError> {
    let read = |path: std::path::PathBuf| {
        std::fs::read_to_string(&path)
            .map_err(|source| ParityError::Io { path: path.clone(), source })
            .map(|t| (t, path))
    };
    let (text, path) = read(dir.join(format!("pybullet_{}_rollouts.json", env.as_str())))?;
    let reference = serde_json::from_str(&text).map_err(|source| ParityError::Json { path, source })?;
    let (text, path) = read(dir.join(format!("actions_{}.csv", env.as_str())))?;
    let actions = super::parse_actions(&text).map_err(|source| ParityError::Actions { path, source })?;
    Ok((reference, actions))
}
