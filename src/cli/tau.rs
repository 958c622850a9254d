//! `adapref tau`: the τ explorer. Reward differences in, τ, the loss and its gradient out
//! (eq. 6 and 12), as a table or CSV.

use super::CliError;
use std::io::{BufRead, Write};

use clap::ValueEnum;

use crate::loss::{AdaptiveConfig, PairEval, Regularizer, TauSolver};

/// Regulariser choice on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RegularizerArg {
    /// `(ρ0 - ln 2) τ` on `[τ0, τmax]` (Ada-Pref).
    Linear,
    /// `ρ0 τ² - (ln 2) τ` on `τ ≥ τ0` (Ada-Pref-Quad).
    Quadratic,
}

/// Solver choice on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SolverArg {
    /// The exact minimiser (closed form or root to full precision).
    Exact,
    /// The paper's projected Newton, `--newton-iters` steps from `--tau-init`.
    Newton,
}

/// Output format of `adapref tau`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Format {
    /// Aligned columns for reading.
    Table,
    /// `reward_diff,tau,loss,grad`, full f64 precision.
    Csv,
}

/// Options of `adapref tau`.
#[derive(Debug, Clone, clap::Args)]
pub struct TauArgs {
    /// Regulariser on τ.
    #[arg(long, value_enum, default_value = "linear")]
    pub regularizer: RegularizerArg,
    /// τ solver.
    #[arg(long, value_enum, default_value = "exact")]
    pub solver: SolverArg,
    /// K, projected Newton steps (with `--solver newton`).
    #[arg(long, default_value_t = 3)]
    pub newton_iters: u32,
    /// Newton's starting τ (with `--solver newton`).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub tau_init: f64,
    /// τ0, the lower bound of τ.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub tau0: f64,
    /// τmax, the upper bound of τ (linear regulariser only).
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub tau_max: f64,
    /// ρ0, the KL budget: in (0, ln 2) for linear, > 0 for quadratic.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub rho0: f64,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Reward differences d = r(z_w) - r(z_l); read from stdin (one per line) when absent.
    #[arg(allow_negative_numbers = true)]
    pub reward_diffs: Vec<String>,
}

impl TauArgs {
    /// The loss configuration these options describe.
    pub fn config(&self) -> AdaptiveConfig {
        AdaptiveConfig {
            regularizer: match self.regularizer {
                RegularizerArg::Linear => Regularizer::Linear,
                RegularizerArg::Quadratic => Regularizer::Quadratic,
            },
            tau0: self.tau0,
            tau_max: self.tau_max,
            rho0: self.rho0,
            solver: match self.solver {
                SolverArg::Exact => TauSolver::Exact,
                SolverArg::Newton => TauSolver::Newton { iters: self.newton_iters, tau_init: self.tau_init },
            },
        }
    }
}

/// Parses one reward difference, naming the token and where it came from on failure.
pub fn parse_reward_diff(token: &str, origin: &str) -> Result<f64, CliError> {
    let t = token.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{origin}: reward difference '{t}' is {v}; expected a finite number").into()),
        Err(_) => {
            Err(format!("{origin}: invalid reward difference '{t}'; expected a number such as 0.5 or -2")
                .into())
        }
    }
}

/// Reads reward differences, one per line; blank lines and lines starting with `#` are skipped.
pub fn read_reward_diffs(input: impl BufRead) -> Result<Vec<f64>, CliError> {
    let mut out = Vec::new();
    for (i, line) in input.lines().enumerate() {
        let line = line.map_err(|e| format!("stdin line {}: {e}", i + 1))?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        out.push(parse_reward_diff(t, &format!("stdin line {}", i + 1))?);
    }
    Ok(out)
}

/// `reward_diff,tau,loss,grad` then one row per pair, full (round-trip) f64 precision.
pub fn format_csv(rows: &[PairEval]) -> String {
    let mut s = String::from("reward_diff,tau,loss,grad\n");
    for r in rows {
        s.push_str(&format!("{},{},{},{}\n", r.reward_diff, r.tau, r.loss, r.grad));
    }
    s
}

/// Aligned columns, headed by the configuration.
pub fn format_table(config: &AdaptiveConfig, rows: &[PairEval]) -> String {
    let mut s = format!("# {}\n", serde_json::to_string(config).expect("config serialises"));
    s.push_str(&format!("{:>14} {:>14} {:>14} {:>14}\n", "reward_diff", "tau", "loss", "grad"));
    for r in rows {
        let [d, t, l, g] = [r.reward_diff, r.tau, r.loss, r.grad].map(significant);
        s.push_str(&format!("{d:>14} {t:>14} {l:>14} {g:>14}\n"));
    }
    s
}

/// Seven significant digits: fixed notation for moderate magnitudes, scientific otherwise.
fn significant(x: f64) -> String {
    if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        let digits = if x == 0.0 { 6 } else { (6 - x.abs().log10().floor() as i32).max(0) as usize };
        format!("{x:.digits$}")
    } else {
        format!("{x:.6e}")
    }
}

/// Runs `adapref tau`, writing to `out`.
pub fn run_tau(args: &TauArgs, stdin: impl BufRead, out: &mut impl Write) -> Result<(), CliError> {
    let config = args.config();
    let loss = config.build().map_err(|e| format!("invalid configuration: {e}"))?;
    let ds = if args.reward_diffs.is_empty() {
        read_reward_diffs(stdin)?
    } else {
        args.reward_diffs
            .iter()
            .enumerate()
            .map(|(i, t)| parse_reward_diff(t, &format!("argument {}", i + 1)))
            .collect::<Result<_, _>>()?
    };
    let rows: Vec<PairEval> = ds.iter().map(|&d| loss.eval(d)).collect();
    let text = match args.format {
        Format::Csv => format_csv(&rows),
        Format::Table => format_table(&config, &rows),
    };
    out.write_all(text.as_bytes()).map_err(CliError::Io)
}
