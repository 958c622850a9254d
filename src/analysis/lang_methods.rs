//! The language methods table's statistics: every loss at its defaults, over seeds, in one data
//! condition.

use polars::prelude::*;

use super::lang_runs::{is_default, select_in};
use crate::stats::mean_se;
use crate::store::{num_columns, str_column};

/// The methods table's statistics, each a mean over seeds of the run's final test evaluation
/// (`_se`: standard error over seeds).
pub const TABLE_STATS: [&str; 11] = [
    "accuracy",
    "gold_accuracy",
    "bayes_accuracy",
    "win_rate",
    "gold_diff",
    "kl",
    "valid_words",
    "eos_rate",
    "repeat_rate",
    "sft_valid_words",
    "sft_repeat_rate",
];

/// Per loss at the default hyperparameters in `condition`: seeds, and on the test split the
/// label accuracy, gold accuracy, Bayes ceiling, win rate against SFT, mean paired gold-reward
/// difference against SFT, KL(π‖πref), valid-word share, EOS rate, repeat rate (share of
/// samples repeating a word) and SFT's valid-word share and repeat rate
/// (each the mean over seeds, `_se` its standard error over seeds), pooled wins/ties/losses and
/// the mean training τ.
pub fn lang_methods_table_frame(runs: &DataFrame, condition: &str) -> PolarsResult<DataFrame> {
    let rows = select_in(runs, condition, is_default)?;
    let m = str_column(runs, "method")?;
    let keys: Vec<String> = TABLE_STATS.iter().map(|k| format!("test_{k}")).collect();
    let key_refs: Vec<&str> = keys.iter().map(String::as_str).collect();
    let stats = num_columns(runs, &key_refs)?;
    let counts = num_columns(runs, &["test_wins", "test_ties", "test_losses", "train_tau_mean"])?;
    let mut name = vec![];
    let mut seeds = vec![];
    let mut cols: Vec<(Vec<f64>, Vec<f64>)> = vec![(vec![], vec![]); TABLE_STATS.len()];
    let mut wtl: Vec<Vec<f64>> = vec![vec![]; 3];
    let mut tau = vec![];
    for method in crate::experiments::METHODS.map(crate::dpo::DpoMethod::as_str) {
        let r: Vec<usize> = rows.iter().copied().filter(|&i| m[i] == method).collect();
        if r.is_empty() {
            continue;
        }
        name.push(method.to_string());
        seeds.push(r.len() as u32);
        for (k, c) in cols.iter_mut().enumerate() {
            let (mean, se) = mean_se(&r.iter().map(|&i| stats[k][i]).collect::<Vec<_>>());
            c.0.push(mean);
            c.1.push(se);
        }
        for (k, c) in wtl.iter_mut().enumerate() {
            c.push(r.iter().map(|&i| counts[k][i]).sum());
        }
        let t = mean_se(&r.iter().map(|&i| counts[3][i]).collect::<Vec<_>>()).0;
        tau.push(if method.starts_with("ada") { t } else { f64::NAN });
    }
    let mut columns = vec![Column::new("method".into(), name), Column::new("seeds".into(), seeds)];
    for (k, (mean, se)) in TABLE_STATS.iter().zip(cols) {
        columns.push(Column::new((*k).into(), mean));
        columns.push(Column::new(format!("{k}_se").into(), se));
    }
    for (k, c) in ["wins", "ties", "losses"].iter().zip(wtl) {
        columns.push(Column::new((*k).into(), c));
    }
    columns.push(Column::new("train_tau_mean".into(), tau));
    DataFrame::new_infer_height(columns)
}
