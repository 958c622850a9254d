//! The report's building blocks: a saved frame read by name ([`Frame`]) and the cells every
//! section writes (task and method names, numbers, intervals, p-values, verdicts, run counts).

use super::*;

/// A frame read from disk, or none; cells read by column name, NaN or "" where a column or the
/// frame is missing.
pub(super) struct Frame(pub(super) Option<DataFrame>);

impl Frame {
    pub(super) fn read(path: &Path) -> Result<Self, FigureError> {
        Ok(Frame(if path.exists() { Some(read_parquet(path)?.0) } else { None }))
    }

    pub(super) fn len(&self) -> usize {
        self.0.as_ref().map_or(0, DataFrame::height)
    }

    pub(super) fn num(&self, i: usize, c: &str) -> f64 {
        self.0
            .as_ref()
            .and_then(|d| num_column(d, c).ok())
            .and_then(|v| v.get(i).copied())
            .unwrap_or(f64::NAN)
    }

    pub(super) fn text(&self, i: usize, c: &str) -> String {
        self.0
            .as_ref()
            .and_then(|d| str_column(d, c).ok())
            .and_then(|v| v.get(i).cloned())
            .unwrap_or_default()
    }

    /// The first row whose string columns hold these values.
    pub(super) fn find(&self, keys: &[(&str, &str)]) -> Option<usize> {
        (0..self.len()).find(|&i| keys.iter().all(|(c, v)| self.text(i, c) == *v))
    }
}

/// A task's name as the paper writes it.
pub(super) fn task(env: &str) -> &str {
    match env {
        "half-cheetah" => "HalfCheetah",
        "ant" => "Ant",
        "hopper" => "Hopper",
        other => other,
    }
}

/// A method's name as the paper writes it.
pub(super) fn method(m: &str) -> &str {
    match m {
        "pref" => "Pref",
        "ada-pref" => "Ada-Pref",
        "ada-pref-quad" => "Ada-Pref-Quad",
        other => other,
    }
}

pub(super) fn num(x: f64, d: usize) -> String {
    crate::figures::cells::fixed(x, d)
}

pub(super) fn signed(x: f64, d: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:+.d$}") }
}

/// `x [lo, hi]`, signed.
pub(super) fn ci(x: f64, lo: f64, hi: f64, d: usize) -> String {
    crate::figures::cells::signed_ci(x, lo, hi, d)
}

/// `p` and, when given, its Holm adjustment: `0.015 (Holm 0.118)`.
pub(super) fn p_holm(p: f64, holm: f64) -> String {
    if holm.is_nan() { p_value(p) } else { format!("{} (Holm {})", p_value(p), p_value(holm)) }
}

/// A verdict in bold, as every table writes it.
pub(super) fn bold(v: &str) -> String {
    if v.is_empty() { "–".into() } else { format!("**{v}**") }
}

/// `seeds × steps` of a set, e.g. `10 × 3M`.
pub(super) fn runs_label(seeds: f64, budget: f64) -> String {
    if seeds.is_nan() {
        return "–".into();
    }
    let b = if budget.is_nan() {
        "?".to_string()
    } else if budget >= 1e6 && (budget / 1e6).fract() == 0.0 {
        format!("{}M", budget / 1e6)
    } else {
        format!("{}k", (budget / 1e3).round())
    };
    format!("{seeds:.0} seeds × {b}")
}

/// The verdict of a difference about a claim, by the house rule.
pub(super) fn verdict(diff: f64, p: f64, lo: f64, hi: f64, claim: Claim) -> &'static str {
    if diff.is_nan() { "" } else { Verdict::of(diff, p, Interval { lo, hi }, claim).as_str() }
}
