//! The two text forms every workflow result takes at the edge: numeric CSV
//! tables (one typed row struct per table, one formatter) and the rounding of
//! JSON summaries to ten significant digits.

/// A row of a numeric CSV table: its cells in the order of the table's header.
pub trait CsvRow {
    /// The cells, in header order.
    fn cells(&self) -> Vec<f64>;
}

impl CsvRow for Vec<f64> {
    fn cells(&self) -> Vec<f64> {
        self.clone()
    }
}

/// A CSV text from a header and typed rows; every cell printed as `{:.10e}`
/// (eleven significant digits, enough to round-trip the summaries' values).
pub fn csv<R: CsvRow>(header: &[String], rows: &[R]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        let cells: Vec<String> = r.cells().iter().map(|v| format!("{v:.10e}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// Rounds a value for a JSON summary to ten significant digits (zero and
/// non-finite values are returned unchanged).
pub fn sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let d = 10f64.powi(9 - v.abs().log10().floor() as i32);
    (v * d).round() / d
}

/// Header cells from string literals.
pub(crate) fn header(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// A name reduced to letters, digits, `-` and `_` (a file-name part; the
/// candidate's images are named after it).
pub fn file_safe(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "design".into()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_formats_every_cell_alike() {
        let t = csv(&header(&["a", "b"]), &[vec![1.0, 0.5]]);
        assert_eq!(t, "a,b\n1.0000000000e0,5.0000000000e-1\n");
    }

    #[test]
    fn sig_keeps_ten_digits() {
        assert_eq!(sig(0.123456789012), 0.123456789);
        assert_eq!(sig(0.0), 0.0);
        assert!(sig(f64::INFINITY).is_infinite());
    }
}
