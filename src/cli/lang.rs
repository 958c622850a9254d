//! The language commands: `adapref dpo` (one run), `adapref dpo-study` (the study's runs on
//! a local pool), `adapref synthetic-prefs` and `adapref check-prefs`.

use std::path::PathBuf;

use super::CliError;
use crate::store::file;

/// Options of `adapref dpo`.
#[derive(Debug, Clone, clap::Args)]
pub struct DpoArgs {
    /// A TOML config (`adapref dpo --print-config` shows every key with its default).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the effective config as TOML and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Run directory.
    #[arg(long, default_value = "runs/dpo")]
    pub out: PathBuf,
    /// Compute device: flex (CPU), ndarray (burn's ndarray CPU backend; needs `--features
    /// burn-ndarray`) or gpu (needs `--features wgpu` or `cuda` at build time).
    #[arg(long, default_value = "flex")]
    pub device: String,
    /// Loss (overrides the config).
    #[arg(long, value_parser = super::ident::<crate::dpo::DpoMethod>())]
    pub method: Option<crate::dpo::DpoMethod>,
    /// Seed (overrides the config).
    #[arg(long)]
    pub seed: Option<u64>,
    /// β of d = βh (overrides the config).
    #[arg(long)]
    pub beta: Option<f64>,
    /// ρ0 of Ada-DPO (overrides the config).
    #[arg(long)]
    pub rho0: Option<f64>,
    /// τmax of Ada-DPO (overrides the config).
    #[arg(long)]
    pub tau_max: Option<f64>,
    /// Preference-stage learning rate (overrides the config).
    #[arg(long)]
    pub lr: Option<f64>,
    /// Preference epochs (overrides the config).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// A preference file instead of the synthetic task: JSON lines (also `.jsonl.gz`) or
    /// parquet in TRL's standard layout (explicit or implicit prompt, HH-RLHF's raw dialogues),
    /// JSON lines in TRL's conversational layout or `openai/summarize_from_feedback`
    /// comparisons. The run then also writes `judge_requests.jsonl` for an external judge
    /// (`adapref judge-import`).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// The authors' optimiser setting (RMSprop, learning rate 5e-5, 150 warm-up steps),
    /// applied before `--lr`.
    #[arg(long)]
    pub authors_optimizer: bool,
}

/// A one-line progress display for the language study.
pub fn dpo_progress(p: crate::lang::Progress) {
    use crate::lang::Progress;
    match p {
        Progress::Sft { step, of, nll } => {
            if step % 10 == 0 || step == of {
                eprint!("\r  sft {step:>5}/{of}  nll/token {nll:.3}   ");
                if step == of {
                    eprintln!();
                }
            }
        }
        Progress::Pref { of, step } => eprint!(
            "\r  step {:>5}/{of}  loss {:.4}  batch acc {:.2}  mean τ {:.3}   ",
            step.step, step.loss, step.rewards_accuracies, step.tau_mean
        ),
        Progress::Eval(e) => {
            let win = if e.win_rate.is_nan() {
                String::new()
            } else {
                format!("  win rate {:.3} ({}/{}/{})", e.win_rate, e.wins, e.ties, e.losses)
            };
            let extra = if e.kl.is_nan() {
                String::new()
            } else {
                format!(
                    "\n      gold diff {:+.3} ± {:.3}  KL {:.2} ± {:.2}  valid words {:.1}% (SFT {:.1}%)  EOS {:.1}% (SFT {:.1}%)  repeats {:.1}% (SFT {:.1}%)",
                    e.gold_diff,
                    e.gold_diff_se,
                    e.kl,
                    e.kl_se,
                    100.0 * e.valid_words,
                    100.0 * e.sft_valid_words,
                    100.0 * e.eos_rate,
                    100.0 * e.sft_eos_rate,
                    100.0 * e.repeat_rate,
                    100.0 * e.sft_repeat_rate
                )
            };
            eprintln!(
                "\r  eval @ {:>5} ({}): acc {:.3} (gold {:.3}, Bayes ceiling {:.3})  margin {:+.3}{win}{extra}        ",
                e.step, e.split, e.accuracy, e.gold_accuracy, e.bayes_accuracy, e.margin
            );
        }
    }
}

/// The effective config of `adapref dpo`: the file (or defaults) with the flags applied.
pub fn dpo_config(a: &DpoArgs) -> Result<crate::lang::LangConfig, CliError> {
    let mut c = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::Input { path: p.clone(), message: e.to_string() })?;
            toml::from_str(&text).map_err(|e| CliError::Input { path: p.clone(), message: e.to_string() })?
        }
        None => crate::lang::LangConfig::default(),
    };
    if let Some(m) = a.method {
        c.loss = c.loss.with_method(m);
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    if let Some(b) = a.beta {
        c.loss.beta = b;
    }
    if let Some(r) = a.rho0 {
        c.loss.adaptive.rho0 = r;
    }
    if let Some(t) = a.tau_max {
        c.loss.adaptive.tau_max = t;
    }
    if a.authors_optimizer {
        c.train = crate::lang::PrefConfig { epochs: c.train.epochs, ..crate::lang::PrefConfig::authors() };
    }
    if let Some(lr) = a.lr {
        c.train.lr = lr;
    }
    if let Some(e) = a.epochs {
        c.train.epochs = e;
    }
    if let Some(d) = &a.data {
        c.data.path = Some(d.clone());
    }
    c.validate()?;
    Ok(c)
}

/// Runs `adapref dpo`.
pub fn run_dpo(a: &DpoArgs) -> Result<(), CliError> {
    let config = dpo_config(a)?;
    if a.print_config {
        print!("{}", toml::to_string(&config).expect("config serialises"));
        return Ok(());
    }
    train_dpo(&config, &a.out, &a.device)
}

/// Trains the language run of `config` into `out` on `device` (the run directory claimed while
/// it trains; it resumes from `<out>/checkpoint/`): what `adapref dpo` and a language job run.
pub(super) fn train_dpo(
    config: &crate::lang::LangConfig,
    out: &std::path::Path,
    device: &str,
) -> Result<(), CliError> {
    let device = crate::lang::device(device)?.autodiff();
    let _claim = crate::store::Claim::take(out)?;
    eprintln!("dpo: {:?} → {}", config.loss.method, out.display());
    let result = crate::lang::run(config, Some(out), &device, dpo_progress)?;
    if result.truncated > 0 || result.skipped > 0 {
        eprintln!(
            "data: {} pairs truncated to fit model.max_len = {} (TRL's rule), {} malformed records skipped",
            result.truncated, config.model.max_len, result.skipped
        );
    }
    for f in crate::lang::write_run(out, config, &result)? {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

/// Options of `adapref synthetic-prefs`.
#[derive(Debug, Clone, clap::Args)]
pub struct SyntheticPrefsArgs {
    /// Seed (default: [`crate::lang::SyntheticConfig`]'s, as every setting here).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Pairs.
    #[arg(long)]
    pub pairs: Option<usize>,
    /// Topic words per prompt.
    #[arg(long)]
    pub prompt_words: Option<usize>,
    /// The labellers' rationality β of p = σ(β (r_a − r_b)) (a labeller's β, not DPO's).
    #[arg(long)]
    pub rationality: Option<f64>,
    /// Renamed `--rationality` (refused, so that `--beta` means DPO's β only).
    #[arg(long = "beta", hide = true, allow_hyphen_values = true)]
    pub renamed_beta: Option<String>,
    /// The mis-specified condition instead of one β: half the pairs labelled with β = 10, half
    /// with β = 0.1 (each pair's β is written as `beta_true`).
    #[arg(long)]
    pub mixed_labellers: bool,
    /// Output file (JSON lines).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `adapref synthetic-prefs`.
pub fn run_synthetic_prefs(a: &SyntheticPrefsArgs) -> Result<(), CliError> {
    if a.renamed_beta.is_some() {
        return Err(CliError::Usage(
            "--beta was renamed so that no flag means two things: use --rationality (the labellers' β)"
                .into(),
        ));
    }
    let mut config = if a.mixed_labellers {
        crate::lang::SyntheticConfig::mixed_labellers()
    } else {
        crate::lang::SyntheticConfig::default()
    };
    config.seed = a.seed.unwrap_or(config.seed);
    config.pairs = a.pairs.unwrap_or(config.pairs);
    config.prompt_words = a.prompt_words.unwrap_or(config.prompt_words);
    config.beta = a.rationality.unwrap_or(config.beta);
    if !(config.beta > 0.0 && config.beta.is_finite()) {
        return Err(format!("--rationality = {} must be a finite number > 0", config.beta).into());
    }
    let records = crate::lang::generate(&config);
    crate::lang::write_jsonl(&a.out, &records)?;
    let cfg = a.out.with_extension(file::CONFIG);
    crate::store::write_atomic(&cfg, toml::to_string(&config).expect("config serialises").as_bytes())?;
    eprintln!(
        "wrote {} pairs to {} and the generator config to {}",
        records.len(),
        a.out.display(),
        cfg.display()
    );
    Ok(())
}

/// Options of `adapref check-prefs`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckPrefsArgs {
    /// A `.jsonl` or `.parquet` file.
    pub file: PathBuf,
    /// Skip malformed rows (and list them) instead of stopping at the first.
    #[arg(long)]
    pub skip_bad: bool,
}

/// Runs `adapref check-prefs`.
pub fn run_check_prefs(a: &CheckPrefsArgs) -> Result<(), CliError> {
    let r = crate::lang::read_records(&a.file, a.skip_bad)?;
    let mut by_conf = std::collections::BTreeMap::<(u8, u8), usize>::new();
    let mut none = 0;
    for rec in &r.records {
        match rec.confidence {
            Some(c) => *by_conf.entry((rec.confidence_scale.unwrap_or(4), c)).or_default() += 1,
            None => none += 1,
        }
    }
    println!("{}: {} records", a.file.display(), r.records.len());
    let levels: Vec<String> = by_conf.iter().map(|((s, c), n)| format!("{c}/{s}: {n}")).collect();
    println!("confidence {}, none: {none}", levels.join(", "));
    println!("with p_true: {}", r.records.iter().filter(|x| x.p_true.is_some()).count());
    if !r.skipped.is_empty() {
        println!("skipped {} malformed rows:", r.skipped.len());
        for s in &r.skipped {
            println!("  {s}");
        }
    }
    Ok(())
}

/// Options of `adapref judge-import`.
#[derive(Debug, Clone, clap::Args)]
pub struct JudgeImportArgs {
    /// The run directory of an `adapref dpo` run on a user's data (it holds
    /// `judge_requests.jsonl`).
    #[arg(long)]
    pub run: PathBuf,
    /// The judge's verdicts: JSON lines `{"id": …, "winner": "a" | "b" | "tie"}`, one per
    /// request.
    #[arg(long)]
    pub verdicts: PathBuf,
}

/// Runs `adapref judge-import`: the verdicts resolved to the policy's side into
/// `<run>/judgments.parquet`, and the win rate against SFT per split, with its 95% interval over
/// prompts, printed and written to `<run>/judge_table.md`.
pub fn run_judge_import(a: &JudgeImportArgs) -> Result<(), CliError> {
    let requests_path = a.run.join(file::JUDGE_REQUESTS);
    if !requests_path.exists() {
        return Err(format!(
            "{} does not exist: judge-import reads the requests an `adapref dpo` run on a user's data \
             (data.path set) writes",
            requests_path.display()
        )
        .into());
    }
    let requests = crate::lang::read_requests(&requests_path).map_err(|e| e.to_string())?;
    let verdicts = crate::lang::read_verdicts(&a.verdicts).map_err(|e| e.to_string())?;
    let judged = crate::lang::resolve(&requests, &verdicts)
        .map_err(|e| format!("{} against {}: {e}", a.verdicts.display(), requests_path.display()))?;
    let prov = serde_json::json!({ "command": "judge-import", "verdicts": a.verdicts.display().to_string() });
    let frame = a.run.join(file::JUDGMENTS);
    crate::store::write_parquet(&mut crate::lang::judgments_frame(&judged), &frame, &prov)?;
    let table = judge_table(&crate::lang::win_rates(&judged));
    let md = a.run.join(file::JUDGE_TABLE);
    crate::store::write_atomic(&md, table.as_bytes())?;
    print!("{table}");
    super::report_written([frame, md]);
    Ok(())
}

/// The external judge's win rates as a markdown table.
fn judge_table(rates: &[crate::lang::JudgeWinRate]) -> String {
    use crate::figures::table::{Align::Left as L, Align::Right as R, Table};
    let mut t = Table::new(&[
        ("split", L),
        ("prompts", R),
        ("comparisons", R),
        ("wins / ties / losses", R),
        ("win rate vs SFT", R),
        ("95% interval (over prompts)", R),
    ]);
    for r in rates {
        t.row(vec![
            r.split.clone(),
            r.prompts.to_string(),
            r.n.to_string(),
            format!("{} / {} / {}", r.wins, r.ties, r.losses),
            format!("{:.1}%", 100.0 * r.win_rate),
            if r.lo.is_nan() {
                "–".into()
            } else {
                format!("[{:.1}%, {:.1}%]", 100.0 * r.lo, 100.0 * r.hi)
            },
        ]);
    }
    t.markdown() + "\n"
}
