//! The training commands: `adapref ppo` and `adapref rlhf` (with the reward-model overrides
//! and presets), their checkpointing and progress display.

use super::CliError;
use std::path::PathBuf;

use crate::store::file;
use clap::ValueEnum;

/// What every training command's `--help` says about which setting wins.
pub const PRECEDENCE: &str = "Which setting wins: a flag given here, else the --config file, else the --preset \
(where the command has presets), else the built-in default (flag > config > preset > default). \
--print-config prints the resolved settings as TOML, which --config reads back unchanged.";

/// What every training command takes besides its settings: a config file, the run directory,
/// and `--print-config`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// A TOML file of the command's settings (`--print-config` writes one); flags override it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run directory (config.toml, its frames, policy.json, checkpoint.json; required unless
    /// --print-config).
    #[arg(long, required_unless_present = "print_config")]
    pub out: Option<PathBuf>,
    /// Print the whole resolved config as TOML (it round-trips through --config) and exit.
    #[arg(long)]
    pub print_config: bool,
}

/// Options of `adapref ppo`.
#[derive(Debug, Clone, clap::Args)]
pub struct PpoArgs {
    /// Config file, run directory, --print-config.
    #[command(flatten)]
    pub run: RunArgs,
    /// PPO's settings.
    #[command(flatten)]
    pub ppo: PpoOverrides,
    /// Checkpointing.
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// PPO's settings as flags (`adapref ppo` and `adapref rlhf`): each overrides the config, and
/// an absent flag leaves the config's value (the defaults are [`crate::ppo::PpoConfig`]'s,
/// Stable-Baselines3's, written there once).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PpoOverrides {
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub env: Option<crate::envs::EnvName>,
    /// Version of the rapier model (`ppo.sim`): `motor-only-ankles` is the first one, which
    /// the runs committed before it was replaced were made on.
    #[arg(long, value_parser = super::ident::<crate::envs::Sim>())]
    pub sim: Option<crate::envs::Sim>,
    /// Training timesteps (`total_timesteps`).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluate every this many timesteps (0: never).
    #[arg(long)]
    pub eval_every: Option<usize>,
    /// Deterministic evaluation episodes.
    #[arg(long)]
    pub eval_episodes: Option<usize>,
    /// Beyond the paper: after training, evaluate the final policy on this many more episodes
    /// (reset seeds of their own) into `final_eval.json` (0: none).
    #[arg(long)]
    pub final_eval_episodes: Option<usize>,
    /// PPO: steps per rollout (SB3's `n_steps`).
    #[arg(long)]
    pub n_steps: Option<usize>,
    /// PPO: minibatch size (SB3's `batch_size`).
    #[arg(long)]
    pub minibatch_size: Option<usize>,
    /// PPO: passes over each rollout (SB3's `n_epochs`).
    #[arg(long)]
    pub n_epochs: Option<usize>,
    /// PPO: Adam learning rate of the policy and value function.
    #[arg(long)]
    pub learning_rate: Option<f32>,
    /// PPO: discount γ.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// PPO: GAE λ.
    #[arg(long)]
    pub gae_lambda: Option<f64>,
    /// PPO: clip range ε of the surrogate.
    #[arg(long)]
    pub clip_range: Option<f32>,
    /// PPO: entropy coefficient.
    #[arg(long)]
    pub ent_coef: Option<f32>,
    /// PPO: value-loss coefficient.
    #[arg(long)]
    pub vf_coef: Option<f32>,
    /// PPO: global gradient-norm clip.
    #[arg(long)]
    pub max_grad_norm: Option<f32>,
    /// Beyond the paper: subtract this constant from every step's reward PPO learns from
    /// (evaluation still reports the true return).
    #[arg(long, allow_hyphen_values = true)]
    pub reward_offset: Option<f64>,
    /// Beyond the paper: train without early termination (a fixed 1000-step horizon).
    #[arg(long)]
    pub fixed_horizon: bool,
}

/// Writes `v`, when given, into `dst`.
fn set<T>(dst: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *dst = v;
    }
}

impl PpoOverrides {
    /// Writes the given values into `config`.
    pub fn apply(&self, config: &mut crate::ppo::PpoConfig) {
        set(&mut config.env, self.env);
        set(&mut config.sim, self.sim);
        set(&mut config.total_timesteps, self.steps);
        set(&mut config.seed, self.seed);
        set(&mut config.eval_every, self.eval_every);
        set(&mut config.eval_episodes, self.eval_episodes);
        set(&mut config.final_eval_episodes, self.final_eval_episodes);
        set(&mut config.n_steps, self.n_steps);
        set(&mut config.batch_size, self.minibatch_size);
        set(&mut config.n_epochs, self.n_epochs);
        set(&mut config.learning_rate, self.learning_rate);
        set(&mut config.gamma, self.gamma);
        set(&mut config.gae_lambda, self.gae_lambda);
        set(&mut config.clip_range, self.clip_range);
        set(&mut config.ent_coef, self.ent_coef);
        set(&mut config.vf_coef, self.vf_coef);
        set(&mut config.max_grad_norm, self.max_grad_norm);
        set(&mut config.reward_offset, self.reward_offset);
        if self.fixed_horizon {
            config.fixed_horizon = true;
        }
    }
}

/// A TOML config file of type `T`, naming the file in its error.
pub(super) fn read_config<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(toml::from_str::<T>(&text).map_err(|e| format!("{}: {e}", path.display()))?)
}

/// Prints `config` as TOML (what `--config` reads back).
pub(super) fn print_config<T: serde::Serialize>(config: &T) -> Result<(), CliError> {
    print!("{}", toml::to_string(config).map_err(|e| format!("config does not serialise: {e}"))?);
    Ok(())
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
    #[arg(long, default_value_t = CHECKPOINT_EVERY)]
    pub checkpoint_every: usize,
    /// Continue from `<out>/checkpoint.json` (same settings; `--steps` may grow).
    #[arg(long)]
    pub resume: bool,
}

/// How often a training run writes its checkpoint by default: every 10 updates.
pub const CHECKPOINT_EVERY: usize = 10;

impl Default for CheckpointArgs {
    /// Inline evaluation, a checkpoint every [`CHECKPOINT_EVERY`] updates, no resume.
    fn default() -> Self {
        CheckpointArgs { eval_thread: false, checkpoint_every: CHECKPOINT_EVERY, resume: false }
    }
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
    let mut config: crate::ppo::PpoConfig = match &args.run.config {
        Some(p) => read_config(p)?,
        None => crate::ppo::PpoConfig::default(),
    };
    args.ppo.apply(&mut config);
    if args.run.print_config {
        return print_config(&config);
    }
    let out = args.run.out.as_ref().ok_or("--out is required")?;
    if config.total_timesteps == 0 {
        return Err("--steps (total_timesteps) must be > 0".into());
    }
    config.validate().map_err(|e| format!("invalid PPO configuration: {e}"))?;
    let total = config.total_timesteps;
    let resume = if args.checkpoint.resume { Some(read_checkpoint(out)?) } else { None };
    let mut writer = crate::store::CheckpointWriter::new(out, args.checkpoint.checkpoint_every);
    let save = |c: &crate::ppo::Checkpoint| writer.save(c);
    let mode = eval_mode(&args.checkpoint);
    let result =
        crate::ppo::train_resumable(&config, &mut crate::ppo::TrueReward, resume, mode, save, |m, e| {
            progress_line(m, e, total)
        })
        .map_err(|e| format!("{}: {e}", out.join(file::CHECKPOINT).display()))?;
    eprintln!();
    writer.finish().map_err(|e| format!("checkpoint failed: {e}"))?;
    super::report_written(crate::ppo::write_run(out, &config, &result)?);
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
    /// Config file (`[ppo]`, `[reward_model]` tables), run directory, --print-config.
    #[command(flatten)]
    pub run: RunArgs,
    /// Start from a preset instead of a config file: `paper` (Table 5 hyperparameters for --env
    /// and --method, 3M timesteps) or `quick` (the same on 20,480 timesteps).
    #[arg(long, value_enum, conflicts_with = "config")]
    pub preset: Option<Preset>,
    /// Reward-learning loss.
    #[arg(long, value_parser = super::ident::<crate::rlhf::Method>())]
    pub method: Option<crate::rlhf::Method>,
    /// PPO's settings.
    #[command(flatten)]
    pub ppo: PpoOverrides,
    /// Reward-model and teacher overrides.
    #[command(flatten)]
    pub overrides: RmOverrides,
    /// Spellings that were renamed, refused with the new name.
    #[command(flatten)]
    pub renamed: RenamedRlhfFlags,
    /// Checkpointing.
    #[command(flatten)]
    pub checkpoint: CheckpointArgs,
}

/// Reward-model, τ and teacher settings of `adapref rlhf` that override the config or preset
/// (absent: the config's value; the defaults are [`crate::rlhf::RewardModelConfig`]'s).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RmOverrides {
    /// Reward model: epochs per stage (the paper: 1, 3, 5).
    #[arg(long)]
    pub rm_epochs: Option<usize>,
    /// Reward model: Adam learning rate (the paper: 5e-3 … 1e-4; Hopper 1e-2).
    #[arg(long)]
    pub rm_lr: Option<f32>,
    /// Reward model: segments per minibatch (all pairs are labelled).
    #[arg(long)]
    pub rm_batch_size: Option<usize>,
    /// τmax of the adaptive loss (the paper: 1, 3).
    #[arg(long)]
    pub tau_max: Option<f64>,
    /// ρ0 of the adaptive loss (the paper: 0.1, 0.3, 0.5).
    #[arg(long)]
    pub rho0: Option<f64>,
    /// Steps per segment (1 as in the main tables, 25 as in Appendix D).
    #[arg(long)]
    pub segment_len: Option<usize>,
    /// How rollouts are cut into segments: `episode` (inside episodes, the default) or
    /// `rollout` (across episode boundaries; the segment-25 sets' choice, so that short Hopper
    /// episodes still give segments).
    #[arg(long, value_parser = super::ident::<crate::rlhf::SegmentCut>())]
    pub segment_cut: Option<crate::rlhf::SegmentCut>,
    /// Noisy teacher: rationality β of its Bradley–Terry label sampling (absent: deterministic;
    /// a labeller's β, not DPO's).
    #[arg(long)]
    pub teacher_rationality: Option<f64>,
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
}

impl RmOverrides {
    /// Writes the given values into `config`.
    pub fn apply(&self, config: &mut crate::rlhf::RlhfConfig) {
        let rm = &mut config.reward_model;
        set(&mut rm.epochs, self.rm_epochs);
        set(&mut rm.lr, self.rm_lr);
        set(&mut rm.batch_size, self.rm_batch_size);
        set(&mut rm.adaptive.tau_max, self.tau_max);
        set(&mut rm.adaptive.rho0, self.rho0);
        set(&mut rm.segment_len, self.segment_len);
        set(&mut rm.segment_cut, self.segment_cut);
        if self.teacher_rationality.is_some() {
            rm.teacher.beta = self.teacher_rationality;
        }
        set(&mut rm.teacher.mistake, self.teacher_mistake);
        if self.teacher_skip.is_some() {
            rm.teacher.skip_threshold = self.teacher_skip;
        }
        set(&mut rm.teacher.equal_threshold, self.teacher_equal);
        set(&mut rm.teacher.gamma, self.teacher_gamma);
        set(&mut rm.relabel, self.relabel);
        set(&mut rm.action_input, self.action_input);
        set(&mut rm.label_reward, self.label_reward);
        set(&mut rm.transform, self.transform);
        set(&mut config.record_pairs_every, self.record_pairs_every);
    }
}

/// The spellings of `adapref rlhf` that were renamed so that no flag means two things (hidden;
/// given, they are refused with the new name rather than read in their old meaning).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RenamedRlhfFlags {
    #[arg(long = "lr", hide = true, allow_hyphen_values = true)]
    lr: Option<String>,
    #[arg(long = "epochs", hide = true, allow_hyphen_values = true)]
    epochs: Option<String>,
    #[arg(long = "batch-size", hide = true, allow_hyphen_values = true)]
    batch_size: Option<String>,
    #[arg(long = "teacher-beta", hide = true, allow_hyphen_values = true)]
    teacher_beta: Option<String>,
}

impl RenamedRlhfFlags {
    /// An error naming the new spelling of the first renamed flag given.
    pub fn refuse(&self) -> Result<(), CliError> {
        let renamed = [
            (&self.lr, "--lr", "--rm-lr (the reward model's learning rate) or --learning-rate (PPO's)"),
            (
                &self.epochs,
                "--epochs",
                "--rm-epochs (the reward model's epochs per stage) or --n-epochs (PPO's)",
            ),
            (
                &self.batch_size,
                "--batch-size",
                "--rm-batch-size (the reward model's segments per minibatch) or --minibatch-size (PPO's)",
            ),
            (&self.teacher_beta, "--teacher-beta", "--teacher-rationality (the teacher's rationality β)"),
        ];
        match renamed.iter().find(|(v, _, _)| v.is_some()) {
            Some((_, old, new)) => {
                Err(CliError::Usage(format!("{old} was renamed so that no flag means two things: use {new}")))
            }
            None => Ok(()),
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
    args.renamed.refuse()?;
    let mut config = match &args.run.config {
        Some(p) => read_config::<crate::rlhf::RlhfConfig>(p)?,
        None => {
            let env = args.ppo.env.unwrap_or(crate::ppo::PpoConfig::default().env);
            let method = args.method.unwrap_or(crate::rlhf::RewardModelConfig::default().method);
            let seed = args.ppo.seed.unwrap_or(crate::ppo::PpoConfig::default().seed);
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
    if let Some(m) = args.method {
        config.reward_model = config.reward_model.with_method(m);
    }
    args.ppo.apply(&mut config.ppo);
    args.overrides.apply(&mut config);
    if args.run.print_config {
        return print_config(&config);
    }
    let out = args.run.out.as_ref().ok_or("--out is required")?;
    train_rlhf(&config, out, &args.checkpoint)
}

/// Trains the RLHF run of `config` into `out` (validated first, and the run directory claimed
/// while it trains), as `checkpoint` says: what `adapref rlhf` and an RLHF job run.
pub(super) fn train_rlhf(
    config: &crate::rlhf::RlhfConfig,
    out: &std::path::Path,
    checkpoint: &CheckpointArgs,
) -> Result<(), CliError> {
    config.ppo.validate().map_err(|e| format!("invalid PPO configuration: {e}"))?;
    config.reward_model.validate().map_err(|e| format!("invalid reward-model configuration: {e}"))?;
    let _claim = crate::store::Claim::take(out)?;
    let total = config.ppo.total_timesteps;
    let resume = if checkpoint.resume { Some(read_checkpoint(out)?) } else { None };
    let mut writer = crate::store::CheckpointWriter::new(out, checkpoint.checkpoint_every);
    let save = |c: &crate::ppo::Checkpoint| writer.save(c);
    let mode = eval_mode(checkpoint);
    let result = crate::rlhf::run_resumable(config, resume, mode, save, |m, e| progress_line(m, e, total))
        .map_err(|e| match e {
            crate::rlhf::RlhfError::Resume(e) => format!("{}: {e}", out.join(file::CHECKPOINT).display()),
            e => e.to_string(),
        })?;
    eprintln!();
    writer.finish().map_err(|e| format!("checkpoint failed: {e}"))?;
    super::report_written(crate::rlhf::write_run(out, config, &result)?);
    Ok(())
}

/// Options of `adapref rm-probe`.
#[derive(Debug, Clone, clap::Args)]
pub struct RmProbeArgs {
    /// A recording of one policy on one robot (`benches/authors/same_policy_rollouts.py`).
    #[arg(long)]
    pub recording: PathBuf,
    /// Task of the recording: the paper's reward-model settings (Table 5) for it.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub env: crate::envs::EnvName,
    /// Reward-model seeds 0..N for each loss.
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Steps per rollout, as the recording is cut (PPO's `n_steps`).
    #[arg(long, default_value_t = 2048)]
    pub n_steps: usize,
    /// The frame to write (parquet): one row per loss, seed and stage.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `adapref rm-probe`: Pref's and Ada-Pref's reward models (Table 5) trained from scratch
/// on one recording, a stage per rollout ([`crate::rlhf::recorded`]).
pub fn run_rm_probe(args: &RmProbeArgs) -> Result<(), CliError> {
    if args.seeds == 0 {
        return Err("--seeds 0: expected at least one seed".into());
    }
    let rec = crate::rlhf::recorded::read_recording(&args.recording, args.n_steps)?;
    eprintln!(
        "{}: {} rollouts; Pref and Ada-Pref, {} seeds each",
        args.recording.display(),
        rec.rollouts.len(),
        args.seeds
    );
    let (mut df, configs) = crate::rlhf::recorded::probe(&rec, args.env, args.seeds)
        .map_err(|e| format!("invalid reward-model configuration: {e}"))?;
    let name = args.recording.file_name().map(|n| n.to_string_lossy().into_owned());
    let prov = crate::store::provenance(
        "rm-probe: Pref's and Ada-Pref's reward models trained on one recorded policy's rollouts",
        &serde_json::json!({
            "recording": name,
            "recorded": rec.provenance,
            "n_steps": args.n_steps,
            "seeds": args.seeds,
            "reward_models": configs,
        }),
    );
    crate::store::write_parquet(&mut df, &args.out, &prov)?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}
