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

/// The line (1-based) that holds byte `offset` of `source`.
pub fn line_at(source: &str, offset: usize) -> usize {
    let end = offset.min(source.len());
    source.as_bytes()[..end]
        .iter()
        .filter(|b| **b == b'\n')
        .count()
        + 1
}

/// The dotted key that line `line` (1-based) of a TOML document sets or opens: `fluid`
/// for `[fluid]`, `walls[1]` for the second `[[walls]]`, `fluid.density` for
/// `density = ...` below `[fluid]`; empty where the line is neither.
pub fn key_at_line(source: &str, line: usize) -> String {
    let mut prefix = String::new();
    let mut array_counts: std::collections::HashMap<String, usize> = Default::default();
    for (n, raw) in source.lines().enumerate() {
        let text = raw.split('#').next().unwrap_or("").trim();
        let header = if let Some(name) = text.strip_prefix("[[").and_then(|l| l.strip_suffix("]]"))
        {
            let name = name.trim().to_string();
            let k = array_counts.entry(name.clone()).or_insert(0);
            let p = format!("{name}[{k}]");
            *k += 1;
            Some(p)
        } else {
            text.strip_prefix('[')
                .and_then(|l| l.strip_suffix(']'))
                .map(|name| name.trim().to_string())
        };
        let here = n + 1 == line;
        if let Some(p) = header {
            if here {
                return p;
            }
            prefix = p;
        } else if here {
            let Some((lhs, _)) = text.split_once('=') else {
                return String::new();
            };
            let lhs = lhs.trim().trim_matches('"');
            if lhs.is_empty() || lhs.contains(char::is_whitespace) {
                return String::new();
            }
            return if prefix.is_empty() {
                lhs.to_string()
            } else {
                format!("{prefix}.{lhs}")
            };
        }
    }
    String::new()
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

    #[test]
    fn names_the_key_a_line_sets() {
        let doc = "name = \"x\"\n[fluid]\ndensity = 1\n[[walls]]\n[[walls]]\nradius =\n[sph\n";
        assert_eq!(key_at_line(doc, 1), "name");
        assert_eq!(key_at_line(doc, 2), "fluid");
        assert_eq!(key_at_line(doc, 3), "fluid.density");
        assert_eq!(key_at_line(doc, 5), "walls[1]");
        assert_eq!(key_at_line(doc, 6), "walls[1].radius");
        assert_eq!(key_at_line(doc, 7), "");
        assert_eq!(line_at(doc, doc.find("radius").unwrap()), 6);
    }
}
