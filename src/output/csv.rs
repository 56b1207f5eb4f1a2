//! Tables as CSV: a `#` comment line saying what the table is, a header, then rows.

use super::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

pub fn write_table(
    path: &Path,
    comment: &str,
    columns: &[&str],
    rows: &[Vec<f64>],
) -> std::io::Result<()> {
    let mut s = String::new();
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(s, "{}", columns.join(","));
    for row in rows {
        // A value that does not apply (NaN) is an empty cell, never the text NaN.
        let cells: Vec<String> = row
            .iter()
            .map(|v| {
                if v.is_finite() {
                    format!("{v}")
                } else {
                    String::new()
                }
            })
            .collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    write_atomic(path, s.as_bytes())
}
