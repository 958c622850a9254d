//! The training commands: `adapref ppo` and `adapref rlhf` (with the reward-model overrides
//! and presets), their checkpointing and progress display.

use super::CliError;
use std::path::PathBuf;

use crate::store::file;
use clap::ValueEnum;

/// Options of `adapref ppo`.
#[derive(Debug, Clone, clap::Args)]
pub struct PpoArgs {
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>(), default_value = "hopper")]
    pub env: crate::envs::EnvName,
    /// Training timesteps.
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: usize,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Evaluate every this many timesteps (0: never).
    #[arg(long, default_value_t = 10_000)]
    pub eval_every: usize,
    /// Deterministic evaluation episodes.
    #[arg(long, default_value_t = 20)]
    pub eval_episodes: usize,
    /// Run directory (config.toml, updates.parquet, evals.parquet, policy.json, checkpoint.json).
    #[arg(long)]
    pub out: PathBuf,
    /// Beyond the paper: subtract this constant from every step's reward PPO learns from
    /// (evaluation still reports the true return).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub reward_offset: f64,
    /// Beyond the paper: train without early termination (a fixed 1000-step horizon).
    #[arg(long)]
    pub fixed_horizon: bool,
    /// Checkpointing.
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// How `adapref ppo` and `adapref rlhf` execute (never what they compute): checkpoints and
/// the evaluation thread.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckpointArgs {
    /// Run the evaluations on a second thread beside training (for a run with a core to
    /// spare; the numbers are the same either way).
    #[arg(long)]
    pub eval_thread: bool,
    /// Write `checkpoint.json` every this many updates (0: never).
    #[arg(long, default_value_t = 10)]
    pub checkpoint_every: usize,
    /// Continue from `<out>/checkpoint.json` (same settings; `--steps` may grow).
    #[arg(long)]
    pub resume: bool,
}

fn eval_mode(args: &CheckpointArgs) -> crate::ppo::EvalMode {
    if args.eval_thread { crate::ppo::EvalMode::Thread } else { crate::ppo::EvalMode::Inline }
}

/// Reads the checkpoint of `dir` (it is checked against the run's settings when training starts).
fn read_checkpoint(dir: &std::path::Path) -> Result<crate::ppo::Checkpoint, CliError> {
    let c = crate::ppo::Checkpoint::read(dir)?;
    eprintln!("resuming at {} timesteps", c.timesteps);
    Ok(c)
}

/// Runs `adapref ppo`.
pub fn run_ppo(args: &PpoArgs) -> Result<(), CliError> {
    if args.steps == 0 {
        return Err("--steps must be > 0".into());
    }
    let config = crate::ppo::PpoConfig {
        env: args.env,
        total_timesteps: args.steps,
        seed: args.seed,
        eval_every: args.eval_every,
        eval_episodes: args.eval_episodes,
        reward_offset: args.reward_offset,
        fixed_horizon: args.fixed_horizon,
        ..Default::default()
    };
    config.validate().map_err(|e| format!("invalid PPO configuration: {e}"))?;
    let total = args.steps;
    let resume = if args.checkpoint.resume { Some(read_checkpoint(&args.out)?) } else { None };
    let mut writer = crate::store::CheckpointWriter::new(&args.out, args.checkpoint.checkpoint_every);
    let save = |c: &crate::ppo::Checkpoint| writer.save(c);
    let mode = eval_mode(&args.checkpoint);
    let result =
        crate::ppo::train_resumable(&config, &mut crate::ppo::TrueReward, resume, mode, save, |m, e| {
            progress_line(m, e, total)
        })
        .map_err(|e| format!("{}: {e}", args.out.join(file::CHECKPOINT).display()))?;
    eprintln!();
    writer.finish().map_err(|e| format!("checkpoint failed: {e}"))?;
    super::report_written(crate::ppo::write_run(&args.out, &config, &result)?);
    Ok(())
}

/// The progress display of a training run: a bar, timesteps, SPS, the rollout's true return
/// and the latest evaluation.
fn progress_line(m: &crate::ppo::UpdateMetrics, e: Option<&crate::ppo::EvalMetrics>, total: usize) {
    let eval = e.map_or("-".to_string(), |e| format!("{:.1}", e.mean_return));
    let done = (40 * m.timesteps.min(total) / total.max(1)).min(40);
    eprint!(
        "\r[{}{}] {}/{} timesteps  {:.0} SPS  train return {:.1}  eval {}   ",
        "#".repeat(done),
        " ".repeat(40 - done),
        m.timesteps,
        total,
        m.sps,
        m.episodic_return,
        eval
    );
}

/// Options of `adapref rlhf`.
#[derive(Debug, Clone, clap::Args)]
pub struct RlhfArgs {
    /// A TOML config (`[ppo]`, `[reward_model]` tables); flags below override it.
    #[arg(long, conflicts_with = "preset")]
    pub config: Option<PathBuf>,
    /// Start from a preset: `paper` (Table 5 hyperparameters for --env and --method, 3M
    /// timesteps) or `quick` (the same on 20,480 timesteps).
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub env: Option<crate::envs::EnvName>,
    /// Reward-learning loss.
    #[arg(long, value_parser = super::ident::<crate::rlhf::Method>())]
    pub method: Option<crate::rlhf::Method>,
    /// Training timesteps.
    #[arg(long)]
    pub steps: Option<usize>,
    /// Seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory (required unless --print-config).
    #[arg(long, required_unless_present = "print_config")]
    pub out: Option<PathBuf>,
    /// Print the whole resolved config as TOML (it round-trips through --config) and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Reward-model and teacher overrides.
    #[command(flatten)]
    pub overrides: RmOverrides,
    /// Checkpointing.
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// Reward-model, τ and teacher settings of `adapref rlhf` that override the config or preset.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RmOverrides {
    /// Reward-model epochs per stage (the paper: 1, 3, 5).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Reward-model Adam learning rate.
    #[arg(long)]
    pub lr: Option<f32>,
    /// τmax of the adaptive loss (the paper: 1, 3).
    #[arg(long)]
    pub tau_max: Option<f64>,
    /// ρ0 of the adaptive loss (the paper: 0.1, 0.3, 0.5).
    #[arg(long)]
    pub rho0: Option<f64>,
    /// Segments per reward-model minibatch (all pairs are labelled).
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// Steps per segment (1 as in the main tables, 25 as in Appendix D).
    #[arg(long)]
    pub segment_len: Option<usize>,
    /// How rollouts are cut into segments: `episode` (inside episodes, the default) or
    /// `rollout` (across episode boundaries; the segment-25 sets' choice, so that short Hopper
    /// episodes still give segments).
    #[arg(long, value_parser = super::ident::<crate::rlhf::SegmentCut>())]
    pub segment_cut: Option<crate::rlhf::SegmentCut>,
    /// Noisy teacher: rationality β of Bradley–Terry label sampling (absent: deterministic).
    #[arg(long)]
    pub teacher_beta: Option<f64>,
    /// Noisy teacher: probability of flipping a label.
    #[arg(long)]
    pub teacher_mistake: Option<f64>,
    /// Noisy teacher: skip queries whose two returns are both below this.
    #[arg(long, allow_hyphen_values = true)]
    pub teacher_skip: Option<f64>,
    /// Noisy teacher: label queries with |return difference| below this as equal.
    #[arg(long)]
    pub teacher_equal: Option<f64>,
    /// Noisy teacher: myopic discount γ of segment returns.
    #[arg(long)]
    pub teacher_gamma: Option<f64>,
    /// Keep the test pairs of every this-many-th stage (and the last) in pairs.parquet.
    #[arg(long)]
    pub record_pairs_every: Option<usize>,
    /// When PPO's rewards are predicted: `lagged` (the authors' loop, the default: by the
    /// model before this rollout's stage) or `fresh` (after training on this rollout).
    #[arg(long, value_parser = super::ident::<crate::rlhf::Relabel>())]
    pub relabel: Option<crate::rlhf::Relabel>,
    /// The reward model's action input: `sampled` (the authors', unclipped) or `clipped`.
    #[arg(long, value_parser = super::ident::<crate::rlhf::ActionInput>())]
    pub action_input: Option<crate::rlhf::ActionInput>,
    /// The labels' per-step reward: `buffer` (the authors': + γ·V(s_T) on truncations) or `env`.
    #[arg(long, value_parser = super::ident::<crate::rlhf::LabelReward>())]
    pub label_reward: Option<crate::rlhf::LabelReward>,
    /// Beyond the paper: transform r̂ before PPO (`standardize`, `shift-live-nonnegative`).
    #[arg(long, value_parser = super::ident::<crate::rlhf::RewardTransform>())]
    pub transform: Option<crate::rlhf::RewardTransform>,
    /// Beyond the paper: train without early termination (a fixed 1000-step horizon).
    #[arg(long)]
    pub fixed_horizon: bool,
}

impl RmOverrides {
    /// Writes the given values into `config`.
    pub fn apply(&self, config: &mut crate::rlhf::RlhfConfig) {
        let rm = &mut config.reward_model;
        fn set<T>(dst: &mut T, v: Option<T>) {
            if let Some(v) = v {
                *dst = v;
            }
        }
        set(&mut rm.epochs, self.epochs);
        set(&mut rm.lr, self.lr);
        set(&mut rm.adaptive.tau_max, self.tau_max);
        set(&mut rm.adaptive.rho0, self.rho0);
        set(&mut rm.batch_size, self.batch_size);
        set(&mut rm.segment_len, self.segment_len);
        set(&mut rm.segment_cut, self.segment_cut);
        if self.teacher_beta.is_some() {
            rm.teacher.beta = self.teacher_beta;
        }
        set(&mut rm.teacher.mistake, self.teacher_mistake);
        if self.teacher_skip.is_some() {
            rm.teacher.skip_threshold = self.teacher_skip;
        }
        set(&mut rm.teacher.equal_threshold, self.teacher_equal);
        set(&mut rm.teacher.gamma, self.teacher_gamma);
        set(&mut config.record_pairs_every, self.record_pairs_every);
        let rm = &mut config.reward_model;
        set(&mut rm.relabel, self.relabel);
        set(&mut rm.action_input, self.action_input);
        set(&mut rm.label_reward, self.label_reward);
        set(&mut rm.transform, self.transform);
        if self.fixed_horizon {
            config.ppo.fixed_horizon = true;
        }
    }
}

/// Presets of `adapref rlhf`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Preset {
    /// The paper's chosen hyperparameters (Table 5), 3M timesteps.
    Paper,
    /// The same hyperparameters on 20,480 timesteps.
    Quick,
}

/// Runs `adapref rlhf`.
pub fn run_rlhf(args: &RlhfArgs) -> Result<(), CliError> {
    let mut config = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            toml::from_str::<crate::rlhf::RlhfConfig>(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => {
            let env = args.env.unwrap_or(crate::envs::EnvName::Hopper);
            let method = args.method.unwrap_or(crate::rlhf::Method::AdaPref);
            let seed = args.seed.unwrap_or(0);
            match args.preset {
                Some(Preset::Paper) => crate::rlhf::presets::paper(
                    env,
                    method,
                    crate::rlhf::presets::Criterion::BestReturn,
                    seed,
                ),
                Some(Preset::Quick) => crate::rlhf::presets::quick(env, method, seed),
                None => crate::rlhf::RlhfConfig::default(),
            }
        }
    };
    if let Some(e) = args.env {
        config.ppo.env = e;
    }
    if let Some(m) = args.method {
        config.reward_model = config.reward_model.with_method(m);
    }
    if let Some(s) = args.steps {
        config.ppo.total_timesteps = s;
    }
    if let Some(s) = args.seed {
        config.ppo.seed = s;
    }
    args.overrides.apply(&mut config);
    if args.print_config {
        print!("{}", toml::to_string(&config).map_err(|e| format!("config does not serialise: {e}"))?);
        return Ok(());
    }
    let out = args.out.as_ref().ok_or("--out is required")?;
    config.ppo.validate().map_err(|e| format!("invalid PPO configuration: {e}"))?;
    config.reward_model.validate().map_err(|e| format!("invalid reward-model configuration: {e}"))?;
    let _claim = crate::store::Claim::take(out)?;
    let total = config.ppo.total_timesteps;
    let resume = if args.checkpoint.resume { Some(read_checkpoint(out)?) } else { None };
    let mut writer = crate::store::CheckpointWriter::new(out, args.checkpoint.checkpoint_every);
    let save = |c: &crate::ppo::Checkpoint| writer.save(c);
    let mode = eval_mode(&args.checkpoint);
    let result = crate::rlhf::run_resumable(&config, resume, mode, save, |m, e| progress_line(m, e, total))
        .map_err(|e| match e {
        crate::rlhf::RlhfError::Resume(e) => format!("{}: {e}", out.join(file::CHECKPOINT).display()),
        e => e.to_string(),
    })?;
    eprintln!();
    writer.finish().map_err(|e| format!("checkpoint failed: {e}"))?;
    super::report_written(crate::rlhf::write_run(out, &config, &result)?);
    Ok(())
}
