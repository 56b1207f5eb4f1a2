//! Errors in a case file: each names the file, the line where it can be found, the key and
//! what was expected.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    pub file: String,
    pub line: Option<usize>,
    /// Dotted key, e.g. `fluid.viscosity` or `walls[1].radius`; empty for a syntax error.
    pub key: String,
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.key.is_empty() {
            write!(f, ": key `{}`", self.key)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CaseError {}

/// Finds the line (1-based) of a dotted key in a TOML document written in the usual way
/// (`[table]`, `[[array]]`, `key = value`, inline tables on one line).
pub fn line_of(source: &str, key: &str) -> Option<usize> {
    let mut prefix = String::new();
    let mut array_counts: std::collections::HashMap<String, usize> = Default::default();
    // The header of the deepest table that holds the key: the answer when the key itself
    // is absent (a missing key).
    let mut best: Option<(usize, usize)> = None;
    for (n, raw) in source.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let header = if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]"))
        {
            let name = name.trim().to_string();
            let k = array_counts.entry(name.clone()).or_insert(0);
            let p = format!("{name}[{k}]");
            *k += 1;
            Some(p)
        } else {
            line.strip_prefix('[')
                .and_then(|l| l.strip_suffix(']'))
                .map(|name| name.trim().to_string())
        };
        if let Some(p) = header {
            if (key == p || key.starts_with(&format!("{p}.")))
                && best.is_none_or(|(len, _)| p.len() > len)
            {
                best = Some((p.len(), n + 1));
            }
            prefix = p;
        } else if let Some((lhs, rhs)) = line.split_once('=') {
            let lhs = lhs.trim().trim_matches('"');
            let full = if prefix.is_empty() {
                lhs.to_string()
            } else {
                format!("{prefix}.{lhs}")
            };
            if full == key {
                return Some(n + 1);
            }
            if let Some(rest) = key.strip_prefix(&format!("{full}."))
                && rhs.contains(rest.rsplit('.').next().unwrap_or(rest))
            {
                return Some(n + 1);
            }
        }
    }
    best.map(|(_, line)| line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_in_tables_arrays_and_inline_tables() {
        let doc = "name = \"x\"\n[fluid]\ndensity = 1\n[domain.sides]\ntop = { condition = \"no-slip\", velocity = [1, 0] }\n[[walls]]\nradius = 1\n[[walls]]\nradius = 2\n";
        assert_eq!(line_of(doc, "name"), Some(1));
        assert_eq!(line_of(doc, "fluid.density"), Some(3));
        assert_eq!(line_of(doc, "domain.sides.top.velocity"), Some(5));
        assert_eq!(line_of(doc, "walls[1].radius"), Some(9));
        assert_eq!(line_of(doc, "fluid"), Some(2));
    }
}
