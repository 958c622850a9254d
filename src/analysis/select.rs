//! Selecting rows of the study's long frames by set, task and method, and listing what a frame
//! holds in the paper's order.

use polars::prelude::*;

use crate::store::str_column;

/// Rows of a frame matching `set`, `env` (either may be empty: any) and `method`.
pub fn select(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<DataFrame> {
    let mut mask = BooleanChunked::full("m".into(), true, df.height());
    for (col, want) in [("set", set), ("env", env), ("method", method)] {
        if !want.is_empty() {
            mask = &mask & &df.column(col)?.str()?.equal(want);
        }
    }
    df.filter(&mask)
}

/// Whether a frame has rows of `method` on `env` in `set` (empty `env`: any task).
pub fn has_rows(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<bool> {
    if df.height() == 0 {
        return Ok(false);
    }
    Ok(select(df, set, env, method)?.height() > 0)
}

pub fn distinct(df: &DataFrame, col: &str) -> Vec<String> {
    let mut v = str_column(df, col).unwrap_or_default();
    v.sort();
    v.dedup();
    v
}

/// Tasks in the paper's order.
pub fn env_order(mut envs: Vec<String>) -> Vec<String> {
    let rank = |e: &String| ["half-cheetah", "ant", "hopper"].iter().position(|n| n == e).unwrap_or(9);
    envs.sort_by_key(|e| (rank(e), e.clone()));
    envs
}
