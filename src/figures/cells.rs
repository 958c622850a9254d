//! A frame's numbers as table cells: fixed decimals, signed differences with their interval, and
//! a dash wherever a number is missing (NaN).

use polars::prelude::*;

use crate::store::num_column;

/// `x` with `digits` decimals, or a dash.
pub fn fixed(x: f64, digits: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:.digits$}") }
}

/// `x [lo, hi]` with a sign and `digits` decimals, or a dash. An unbounded interval (an exact
/// test with too few seeds to reject anywhere) is said as such rather than printed as `[-inf, +inf]`.
pub fn signed_ci(x: f64, lo: f64, hi: f64, digits: usize) -> String {
    if x.is_nan() {
        "–".into()
    } else if !(lo.is_finite() && hi.is_finite()) {
        format!("{x:+.digits$} (no finite interval at this n)")
    } else {
        format!("{x:+.digits$} [{lo:+.digits$}, {hi:+.digits$}]")
    }
}

/// Row `i` of a frame, read by column name.
pub struct FrameRow<'a> {
    /// The frame.
    pub frame: &'a DataFrame,
    /// The row.
    pub i: usize,
}

impl FrameRow<'_> {
    /// The number in column `c`.
    ///
    /// # Errors
    /// No numeric column `c`.
    pub fn get(&self, c: &str) -> PolarsResult<f64> {
        Ok(num_column(self.frame, c)?[self.i])
    }

    /// [`signed_ci`] of columns `m`, `lo` and `hi`, each times `scale`.
    ///
    /// # Errors
    /// A missing column.
    pub fn ci(&self, m: &str, lo: &str, hi: &str, scale: f64, digits: usize) -> PolarsResult<String> {
        Ok(signed_ci(scale * self.get(m)?, scale * self.get(lo)?, scale * self.get(hi)?, digits))
    }

    /// [`FrameRow::ci`] followed by the two-sided p of column `p`: `x [lo, hi], p 0.012`.
    ///
    /// # Errors
    /// A missing column.
    pub fn ci_p(
        &self,
        m: &str,
        lo: &str,
        hi: &str,
        p: &str,
        scale: f64,
        digits: usize,
    ) -> PolarsResult<String> {
        let ci = self.ci(m, lo, hi, scale, digits)?;
        let p = self.get(p)?;
        Ok(if p.is_nan() { ci } else { format!("{ci}, p {}", crate::stats::p_value(p)) })
    }
}
