//! Numeric columns filled one row at a time: the shape every table frame of the study is built
//! in (a row per task and method, a column per statistic), owned once.

use polars::prelude::Column;

/// Named `f64` columns of equal length, filled one row at a time, in the order they were named.
#[derive(Clone, Debug, PartialEq)]
pub struct NumColumns {
    names: Vec<String>,
    values: Vec<Vec<f64>>,
}

impl NumColumns {
    /// Empty columns named `names`, in that order.
    pub fn new<S: AsRef<str>>(names: impl IntoIterator<Item = S>) -> Self {
        let names: Vec<String> = names.into_iter().map(|n| n.as_ref().to_string()).collect();
        let values = vec![vec![]; names.len()];
        NumColumns { names, values }
    }

    /// Appends a row: one value per column, in the columns' order.
    ///
    /// # Panics
    /// A row whose width is not the number of columns (a table built wrongly, not bad input).
    pub fn push(&mut self, row: impl IntoIterator<Item = f64>) {
        let mut width = 0;
        for (column, x) in self.values.iter_mut().zip(row) {
            column.push(x);
            width += 1;
        }
        assert_eq!(
            width,
            self.names.len(),
            "a row of {width} values for {} columns {:?}",
            self.names.len(),
            self.names
        );
    }

    /// Rows so far.
    pub fn rows(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }

    fn index(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name:?} in {:?}", self.names))
    }

    /// The values of column `name`, by row.
    ///
    /// # Panics
    /// A name that is not one of the columns.
    pub fn column(&self, name: &str) -> &[f64] {
        &self.values[self.index(name)]
    }

    /// Replaces column `name` (e.g. with Holm-adjusted p-values computed over the whole table).
    ///
    /// # Panics
    /// A name that is not one of the columns, or values of another length.
    pub fn set(&mut self, name: &str, values: Vec<f64>) {
        let i = self.index(name);
        assert_eq!(values.len(), self.values[i].len(), "column {name:?} replaced by one of another length");
        self.values[i] = values;
    }

    /// For a table's family of tests: `adjust` (e.g. Holm's) applied to every raw column of
    /// `pairs` at once, in their order, each result written into its pair's adjusted column.
    ///
    /// # Panics
    /// A name that is not one of the columns.
    pub fn adjust_family(&mut self, pairs: &[(&str, &str)], adjust: impl Fn(&[f64]) -> Vec<f64>) {
        let rows = self.rows();
        let family: Vec<f64> = pairs.iter().flat_map(|(raw, _)| self.column(raw).to_vec()).collect();
        let adjusted = adjust(&family);
        for (k, (_, out)) in pairs.iter().enumerate() {
            self.set(out, adjusted[k * rows..(k + 1) * rows].to_vec());
        }
    }

    /// The columns, as polars columns in their order.
    pub fn into_columns(self) -> Vec<Column> {
        self.names.into_iter().zip(self.values).map(|(n, v)| Column::new(n.into(), v)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_fill_named_columns_in_order_and_a_column_can_be_replaced() {
        let mut c = NumColumns::new(["a", "b"]);
        c.push([1.0, 2.0]);
        c.push([3.0, f64::NAN]);
        assert_eq!(c.rows(), 2);
        assert_eq!(c.column("a"), [1.0, 3.0]);
        c.set("b", vec![5.0, 6.0]);
        let cols = c.into_columns();
        assert_eq!(cols.iter().map(|c| c.name().to_string()).collect::<Vec<_>>(), ["a", "b"]);
        assert_eq!(cols[1].f64().unwrap().into_no_null_iter().collect::<Vec<_>>(), [5.0, 6.0]);
    }

    #[test]
    #[should_panic(expected = "a row of 1 values for 2 columns")]
    fn a_row_of_the_wrong_width_is_refused() {
        NumColumns::new(["a", "b"]).push([1.0]);
    }
}
