//! The language commands: `adapref dpo` (one run), `adapref dpo-study` (the study's runs on
//! a local pool), `adapref synthetic-prefs` and `adapref check-prefs`.

use std::path::PathBuf;

use clap::ValueEnum;

use super::run_pool_of;
use crate::store::file;

/// Options of `adapref dpo-study`.
#[derive(Debug, Clone, clap::Args)]
pub struct DpoStudyArgs {
    /// quick (tiny model, minutes), reduced (the committed runs) or paper (10 seeds).
    #[arg(long, value_enum, default_value = "reduced")]
    pub scale: crate::rlhf::plan::Scale,
    /// Runs folder.
    #[arg(long, default_value = "data/lang/runs")]
    pub out: PathBuf,
    /// Runs at a time.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Print the runs and exit.
    #[arg(long)]
    pub plan: bool,
}

/// Runs `adapref dpo-study`.
pub fn run_dpo_study(a: &DpoStudyArgs) -> Result<(), String> {
    dpo_study(a.scale, &a.out, a.jobs, a.plan)
}

/// The language study's runs at `scale` under `out`, `jobs` at a time (or only listed, `plan`).
pub(super) fn dpo_study(
    scale: crate::rlhf::plan::Scale,
    out: &std::path::Path,
    jobs: usize,
    plan: bool,
) -> Result<(), String> {
    let runs = crate::lang::plan::study_runs(scale);
    let mut pending = vec![];
    for r in &runs {
        let dir = out.join(&r.name);
        if plan {
            println!("{}", dir.display());
            continue;
        }
        if crate::store::is_done(&dir) {
            continue;
        }
        let text = toml::to_string(&r.config).expect("config serialises");
        crate::store::write_atomic(&dir.join(file::CONFIG), text.as_bytes()).map_err(|e| e.to_string())?;
        pending.push((r.name.clone(), dir, r.config.seed));
    }
    if plan {
        return Ok(());
    }
    eprintln!("language study: {} of {} runs to do under {}", pending.len(), runs.len(), out.display());
    // Runs of one seed share the SFT reference: train those first, one per seed, so that the
    // rest load it instead of training it again in parallel.
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut seeds = std::collections::HashSet::new();
    let (mut first, mut rest) = (vec![], vec![]);
    for (name, dir, seed) in pending {
        if seeds.insert(seed) { first.push((name, dir)) } else { rest.push((name, dir)) }
    }
    run_pool_of(&exe, "dpo", first, jobs)?;
    run_pool_of(&exe, "dpo", rest, jobs)
}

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
    #[arg(long, value_enum)]
    pub method: Option<DpoMethodArg>,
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
    /// A preference file instead of the synthetic task (JSON lines or parquet).
    #[arg(long)]
    pub data: Option<PathBuf>,
}

/// The DPO family on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DpoMethodArg {
    /// DPO.
    Dpo,
    /// IPO.
    Ipo,
    /// SLiC-HF.
    Slic,
    /// Robust DPO.
    Robust,
    /// Ada-DPO.
    AdaDpo,
    /// Ada-DPO-Quad.
    AdaDpoQuad,
}

impl From<DpoMethodArg> for crate::dpo::DpoMethod {
    fn from(m: DpoMethodArg) -> Self {
        use crate::dpo::DpoMethod as M;
        match m {
            DpoMethodArg::Dpo => M::Dpo,
            DpoMethodArg::Ipo => M::Ipo,
            DpoMethodArg::Slic => M::Slic,
            DpoMethodArg::Robust => M::Robust,
            DpoMethodArg::AdaDpo => M::AdaDpo,
            DpoMethodArg::AdaDpoQuad => M::AdaDpoQuad,
        }
    }
}

/// The effective config of `adapref dpo`: the file (or defaults) with the flags applied.
pub fn dpo_config(a: &DpoArgs) -> Result<crate::lang::train::LangConfig, String> {
    let mut c = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            toml::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => crate::lang::train::LangConfig::default(),
    };
    if let Some(m) = a.method {
        c.loss.method = m.into();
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
    if let Some(lr) = a.lr {
        c.train.lr = lr;
    }
    if let Some(e) = a.epochs {
        c.train.epochs = e;
    }
    if let Some(d) = &a.data {
        c.data.path = Some(d.clone());
    }
    c.validate().map_err(|e| e.to_string())?;
    Ok(c)
}

/// A one-line progress display for the language study.
pub fn dpo_progress(p: crate::lang::train::Progress) {
    use crate::lang::train::Progress;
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
            eprintln!(
                "\r  eval @ {:>5}: held-out acc {:.3}  margin {:+.3}{win}        ",
                e.step, e.test_accuracy, e.test_margin
            );
        }
    }
}

/// Runs `adapref dpo`.
pub fn run_dpo(a: &DpoArgs) -> Result<(), String> {
    let config = dpo_config(a)?;
    if a.print_config {
        print!("{}", toml::to_string(&config).expect("config serialises"));
        return Ok(());
    }
    let device = crate::lang::train::device(&a.device).map_err(|e| e.to_string())?.autodiff();
    eprintln!("dpo: {:?} → {}", config.loss.method, a.out.display());
    let result =
        crate::lang::train::run(&config, Some(&a.out), &device, dpo_progress).map_err(|e| e.to_string())?;
    for f in crate::lang::train::write_run(&a.out, &config, &result).map_err(|e| e.to_string())? {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

/// Options of `adapref synthetic-prefs`.
#[derive(Debug, Clone, clap::Args)]
pub struct SyntheticPrefsArgs {
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Pairs.
    #[arg(long, default_value_t = 4000)]
    pub pairs: usize,
    /// Topic words per prompt.
    #[arg(long, default_value_t = 5)]
    pub prompt_words: usize,
    /// Gold rationality β of p = σ(β (r_a − r_b)).
    #[arg(long, default_value_t = 1.0)]
    pub beta: f64,
    /// Output file (JSON lines).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `adapref synthetic-prefs`.
pub fn run_synthetic_prefs(a: &SyntheticPrefsArgs) -> Result<(), String> {
    if !(a.beta > 0.0 && a.beta.is_finite()) {
        return Err(format!("--beta = {} must be a finite number > 0", a.beta));
    }
    let config = crate::lang::synthetic::SyntheticConfig {
        seed: a.seed,
        pairs: a.pairs,
        prompt_words: a.prompt_words,
        beta: a.beta,
    };
    let records = crate::lang::synthetic::generate(&config);
    crate::lang::data::write_jsonl(&a.out, &records).map_err(|e| e.to_string())?;
    let cfg = a.out.with_extension(file::CONFIG);
    crate::store::write_atomic(&cfg, toml::to_string(&config).expect("config serialises").as_bytes())
        .map_err(|e| e.to_string())?;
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
pub fn run_check_prefs(a: &CheckPrefsArgs) -> Result<(), String> {
    let parquet = a.file.extension().is_some_and(|e| e == "parquet");
    let r = if parquet {
        crate::lang::data::read_parquet_records(&a.file, a.skip_bad)
    } else {
        crate::lang::data::read_jsonl(&a.file, a.skip_bad)
    }
    .map_err(|e| e.to_string())?;
    let mut by_conf = [0usize; 5];
    for rec in &r.records {
        by_conf[rec.confidence.map_or(0, usize::from)] += 1;
    }
    println!("{}: {} records", a.file.display(), r.records.len());
    println!(
        "confidence 1/2/3/4: {}/{}/{}/{}, none: {}",
        by_conf[1], by_conf[2], by_conf[3], by_conf[4], by_conf[0]
    );
    println!("with p_true: {}", r.records.iter().filter(|x| x.p_true.is_some()).count());
    if !r.skipped.is_empty() {
        println!("skipped {} malformed rows:", r.skipped.len());
        for s in &r.skipped {
            println!("  {s}");
        }
    }
    Ok(())
}
