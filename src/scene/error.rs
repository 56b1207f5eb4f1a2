//! Errors in a case file: each names the file, the line where it can be found, the key and
//! what was expected.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    pub file: String,
    /// The line in the file; none only where a `--set` override, not the file, holds the
    /// value refused.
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
            if name == key && best.is_none() {
                // The array of tables itself: its first entry.
                best = Some((0, n + 1));
            }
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

/// The line of a key or of the nearest table around it ([`line_of`]); where the file has
/// neither, its last line, after which the key would be written.
pub fn line_or_end(source: &str, key: &str) -> usize {
    line_of(source, key).unwrap_or_else(|| source.lines().count().max(1))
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
    // None below a header that is not a key: the table, and so the key, is unknown.
    let mut prefix = Some(String::new());
    let mut array_counts: std::collections::HashMap<String, usize> = Default::default();
    for (n, raw) in source.lines().enumerate() {
        let text = raw.split('#').next().unwrap_or("").trim();
        let here = n + 1 == line;
        let header = if let Some(name) = text.strip_prefix("[[").and_then(|l| l.strip_suffix("]]"))
        {
            Some(dotted_key(name).map(|name| {
                let k = array_counts.entry(name.clone()).or_insert(0);
                let p = format!("{name}[{k}]");
                *k += 1;
                p
            }))
        } else {
            text.strip_prefix('[')
                .map(|rest| rest.strip_suffix(']').and_then(dotted_key))
        };
        if let Some(p) = header {
            if here {
                return p.unwrap_or_default();
            }
            prefix = p;
        } else if here {
            let key = text.split_once('=').and_then(|(lhs, _)| dotted_key(lhs));
            return match (prefix, key) {
                (Some(p), Some(k)) if p.is_empty() => k,
                (Some(p), Some(k)) => format!("{p}.{k}"),
                _ => String::new(),
            };
        }
    }
    String::new()
}

/// A TOML key as written (`a.b`, `"a".b`), dotted without quotes or spaces; none where it
/// is not a key.
fn dotted_key(written: &str) -> Option<String> {
    let parts: Vec<&str> = written
        .split('.')
        .map(|p| p.trim().trim_matches('"'))
        .collect();
    let bare = |p: &str| {
        !p.is_empty()
            && p.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    parts.iter().all(|p| bare(p)).then(|| parts.join("."))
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
        assert_eq!(line_of(doc, "walls"), Some(6));
        assert_eq!(line_of(doc, "scales.speed"), None);
        assert_eq!(line_or_end(doc, "scales.speed"), 9);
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
        let broken = "[domain][min = 1\nmax = 2\n[fluid]\n\"density\" = 3\nvis cosity = 4\n";
        assert_eq!(key_at_line(broken, 1), "");
        assert_eq!(key_at_line(broken, 2), "");
        assert_eq!(key_at_line(broken, 4), "fluid.density");
        assert_eq!(key_at_line(broken, 5), "");
        assert_eq!(line_at(doc, doc.find("radius").unwrap()), 6);
    }
}
