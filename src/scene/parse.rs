//! Case text -> [`CaseFile`]. A refusal names the file, the line and the dotted key, says
//! what the key is (from [`super::keys`]) and what was found there.

use super::case::CaseFile;
use super::error::{CaseError, key_at_line, line_at, line_or_end};
use super::keys::{self, Kind};
use serde_path_to_error::Segment;

/// One step of a path into a case document.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// `walls[0].points[2][1]`.
fn dotted(steps: &[Step]) -> String {
    let mut out = String::new();
    for s in steps {
        match s {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

fn steps_of(path: &serde_path_to_error::Path) -> Vec<Step> {
    path.iter()
        .filter_map(|s| match s {
            Segment::Map { key } => Some(Step::Key(key.clone())),
            Segment::Enum { variant } => Some(Step::Key(variant.clone())),
            Segment::Seq { index } => Some(Step::Index(*index)),
            Segment::Unknown => None,
        })
        .collect()
}

/// How many leading steps make the key: the rest index into the key's value
/// (`domain.max` and `[1]` for `domain.max[1]`).
fn key_len(steps: &[Step]) -> usize {
    for n in 1..=steps.len() {
        let here = dotted(&steps[..n]);
        if keys::lookup(&here).is_some() {
            return n;
        }
        if let Some(Step::Index(_)) = steps.get(n)
            && !keys::is_table(&dotted(&steps[..=n]))
        {
            return n;
        }
    }
    steps.len()
}

fn value_at<'a>(doc: &'a toml::Table, steps: &[Step]) -> Option<&'a toml::Value> {
    let (Step::Key(first), rest) = steps.split_first()? else {
        return None;
    };
    let mut v = doc.get(first)?;
    for s in rest {
        v = match (s, v) {
            (Step::Key(k), toml::Value::Table(t)) => t.get(k)?,
            (Step::Index(i), toml::Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

fn clip(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        format!("{}...", s.chars().take(MAX).collect::<String>())
    }
}

/// "the string \"thick\"", "an array of 3 values": what a message says was found.
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the string {:?}", clip(s)),
        toml::Value::Integer(i) => format!("the integer {i}"),
        toml::Value::Float(f) => format!("the number {f}"),
        toml::Value::Boolean(b) => format!("the boolean {b}"),
        toml::Value::Datetime(d) => format!("the date-time {d}"),
        toml::Value::Array(a) if !a.is_empty() && a.iter().all(toml::Value::is_table) => {
            format!("an array of {} table{}", a.len(), plural(a.len()))
        }
        toml::Value::Array(a) => format!("an array of {} value{}", a.len(), plural(a.len())),
        toml::Value::Table(_) => "a table".into(),
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// The text between the first pair of backticks.
fn ticked(message: &str) -> Option<&str> {
    let start = message.find('`')? + 1;
    let len = message[start..].find('`')?;
    Some(&message[start..start + len])
}

/// "`density`, `viscosity`, `body_force`".
fn listed(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("`{w}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// What a table-valued key expects: "the table [fluid] with keys `density`, ...".
fn expected_table(key: &str) -> String {
    if keys::is_array(key) {
        let entry = format!("{key}[0]");
        format!(
            "an array of tables {} with keys {}",
            keys::table_label(&entry),
            listed(&keys::children(&entry))
        )
    } else {
        format!(
            "the table {} with keys {}",
            keys::table_label(key),
            listed(&keys::children(key))
        )
    }
}

/// Where a document comes from: the case file itself (spans are offsets into `source`),
/// or the case with `--set` overrides applied (no line is the override's).
struct Origin<'a> {
    file: &'a str,
    source: Option<&'a str>,
    doc: Option<&'a toml::Table>,
}

impl Origin<'_> {
    fn line(&self, span: Option<std::ops::Range<usize>>, key: &str) -> Option<usize> {
        let source = self.source?;
        Some(span.map_or_else(|| line_or_end(source, key), |s| line_at(source, s.start)))
    }

    fn error(&self, line: Option<usize>, key: String, message: String) -> CaseError {
        CaseError {
            file: self.file.to_string(),
            line,
            key,
            message,
        }
    }

    /// A refusal from serde, rewritten in the registry's words.
    fn refusal(&self, err: serde_path_to_error::Error<toml::de::Error>) -> CaseError {
        let steps = steps_of(err.path());
        let inner = err.inner();
        let said = inner.message();
        let span = inner.span();
        if said.starts_with("missing field `") {
            let field = ticked(said).unwrap_or_default();
            let key = join(&dotted(&steps), field);
            let message = match keys::lookup(&key) {
                Some(k) => format!(
                    "missing field `{field}`: expected {} ({})",
                    k.kind.expected(),
                    k.what()
                ),
                None if keys::is_table(&key) => {
                    format!("missing field `{field}`: expected {}", expected_table(&key))
                }
                None => said.to_string(),
            };
            return self.error(self.line(span, &key), key, message);
        }
        if said.starts_with("unknown field `") {
            let key = dotted(&steps);
            let field = ticked(said).unwrap_or_default();
            let table = dotted(&steps[..steps.len().saturating_sub(1)]);
            let allowed = keys::children(&table);
            let message = if allowed.is_empty() {
                said.to_string()
            } else if table.is_empty() {
                format!(
                    "unknown field `{field}`; the keys allowed at the top level are {}",
                    listed(&allowed)
                )
            } else {
                format!(
                    "unknown field `{field}`; the keys allowed in {} are {}",
                    keys::table_label(&table),
                    listed(&allowed)
                )
            };
            return self.error(self.line(span, &key), key, message);
        }
        let n = key_len(&steps);
        let key = dotted(&steps[..n]);
        let elements = &steps[n..];
        let entry = keys::lookup(&key);
        let found_at = if entry.is_some() {
            &steps[..]
        } else {
            &steps[..n]
        };
        let found = self
            .doc
            .and_then(|d| value_at(d, found_at))
            .map(describe)
            .or_else(|| {
                let source = self.source?;
                let s = span.clone()?;
                Some(format!("`{}`", clip(source.get(s)?)))
            });
        let plain = [
            "invalid type",
            "invalid value",
            "invalid length",
            "unknown variant",
            "wanted string or table",
        ]
        .iter()
        .any(|p| said.starts_with(p));
        let found = match (found, plain) {
            (Some(f), true) => format!(", found {f}"),
            (Some(f), false) => format!(", found {f} ({said})"),
            (None, _) => format!(": {said}"),
        };
        let at = if elements.is_empty() || entry.is_none() {
            String::new()
        } else {
            format!(" at {}", dotted(&steps))
        };
        let message = match entry {
            Some(k) => format!("expected {} ({}){found}{at}", k.kind.expected(), k.what()),
            None if keys::is_table(&key) => format!("expected {}{found}", expected_table(&key)),
            None => said.to_string(),
        };
        self.error(self.line(span, &key), key, message)
    }

    /// Arrays longer than their key takes, which serde reads only the start of.
    fn check_lengths(&self, doc: &toml::Table, table: &str) -> Result<(), CaseError> {
        for (k, v) in doc {
            let name = join(table, k);
            match v {
                toml::Value::Table(t) => self.check_lengths(t, &name)?,
                toml::Value::Array(a) if keys::is_array(&name) => {
                    for (i, item) in a.iter().enumerate() {
                        if let toml::Value::Table(t) = item {
                            self.check_lengths(t, &format!("{name}[{i}]"))?;
                        }
                    }
                }
                toml::Value::Array(a) => {
                    let Some(entry) = keys::lookup(&name) else {
                        continue;
                    };
                    let wrong = match (entry.kind, entry.kind.width()) {
                        (Kind::Pair, _) => (a.len() != 2).then(|| (v, String::new())),
                        (_, Some(width)) => a.iter().enumerate().find_map(|(i, p)| {
                            p.as_array()
                                .is_some_and(|p| p.len() != width)
                                .then(|| (p, format!(" at {name}[{i}]")))
                        }),
                        _ => None,
                    };
                    if let Some((value, at)) = wrong {
                        return Err(self.error(
                            self.line(None, &name),
                            name.clone(),
                            format!(
                                "expected {} ({}), found {}{at}",
                                entry.kind.expected(),
                                entry.what(),
                                describe(value)
                            ),
                        ));
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// The text of a case file; non-UTF-8 bytes are refused with their line.
pub fn text_of<'a>(file: &str, bytes: &'a [u8]) -> Result<&'a str, CaseError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let before = &bytes[..at];
        let line = before.iter().filter(|b| **b == b'\n').count() + 1;
        let column = at
            - before
                .iter()
                .rposition(|b| *b == b'\n')
                .map_or(0, |p| p + 1)
            + 1;
        CaseError {
            file: file.to_string(),
            line: Some(line),
            key: key_at_line(&String::from_utf8_lossy(bytes), line),
            message: format!(
                "not UTF-8 text: byte 0x{:02X} at column {column} (a case file is UTF-8)",
                bytes[at]
            ),
        }
    })
}

/// A document the TOML parser itself refuses: its line, and the key of that line where
/// it has one.
fn syntax_error(file: &str, source: &str, e: &toml::de::Error) -> CaseError {
    let line = e.span().map(|s| line_at(source, s.start));
    let mut key = line.map_or_else(String::new, |l| key_at_line(source, l));
    let said = e.message();
    let message = if said == "duplicate key" {
        // Inside an inline table the line's key is the table's: name the repeated key.
        if let Some(dup) = e.span().and_then(|s| source.get(s))
            && !dup.is_empty()
            && dup
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && !key.is_empty()
            && !key.ends_with(dup)
        {
            key = format!("{key}.{dup}");
        }
        "not valid TOML: duplicate key (a key may be set once in its table)".to_string()
    } else {
        format!("not valid TOML: {said}")
    };
    CaseError {
        file: file.to_string(),
        line,
        key,
        message,
    }
}

/// Parses the text of a case file.
pub fn case_from_source(file: &str, source: &str) -> Result<CaseFile, CaseError> {
    let de = toml::Deserializer::parse(source).map_err(|e| syntax_error(file, source, &e))?;
    let parsed: Result<CaseFile, _> = serde_path_to_error::deserialize(de);
    // The document as plain values: what a message describes as found, and the array
    // lengths serde does not check.
    let doc: Option<toml::Table> = toml::from_str(source).ok();
    let origin = Origin {
        file,
        source: Some(source),
        doc: doc.as_ref(),
    };
    let case = parsed.map_err(|e| origin.refusal(e))?;
    if let Some(d) = &doc {
        origin.check_lengths(d, "")?;
    }
    Ok(case)
}

/// A dotted key as written in `--set` (`walls.0.radius` or `walls[0].radius`), in the
/// form errors use (`walls[0].radius`).
pub fn canonical_key(key: &str) -> String {
    let mut out = String::new();
    for part in key.split(['.', '[', ']']).filter(|p| !p.is_empty()) {
        if part.parse::<usize>().is_ok() {
            out.push_str(&format!("[{part}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part.trim());
        }
    }
    out
}

/// Whether one of two canonical keys is, or lies inside, the other.
fn related(a: &str, b: &str) -> bool {
    let inside = |x: &str, y: &str| {
        x.strip_prefix(y)
            .is_some_and(|r| r.is_empty() || r.starts_with('.') || r.starts_with('['))
    };
    inside(a, b) || inside(b, a)
}

/// The `--set` text behind an error at `key`, if one set it or a table around it.
pub fn override_of<'a>(overrides: &'a [String], key: &str) -> Option<&'a str> {
    overrides.iter().rev().map(String::as_str).find(|o| {
        let set = o.split_once('=').map_or(*o, |(k, _)| k);
        related(&canonical_key(set), key)
    })
}

/// Names the `--set` text in an error the overrides caused; its line is not the file's.
pub fn blame_override(mut err: CaseError, overrides: &[String]) -> CaseError {
    if let Some(o) = override_of(overrides, &err.key) {
        err.line = None;
        err.message = format!("--set {o}: {}", err.message);
    }
    err
}

/// The case with `--set KEY=VALUE` overrides applied to its text.
pub fn case_with_overrides(
    file: &str,
    source: &str,
    overrides: &[String],
) -> Result<CaseFile, CaseError> {
    let mut doc: toml::Table =
        toml::from_str(source).map_err(|e| syntax_error(file, source, &e))?;
    for o in overrides {
        super::apply_override(&mut doc, o).map_err(|message| CaseError {
            file: file.to_string(),
            line: None,
            key: canonical_key(o.split_once('=').map_or(o.as_str(), |(k, _)| k)),
            message: format!("--set {o}: {message}"),
        })?;
    }
    let origin = Origin {
        file,
        source: None,
        doc: Some(&doc),
    };
    let tagged = |err: CaseError| {
        if override_of(overrides, &err.key).is_some() {
            blame_override(err, overrides)
        } else {
            CaseError {
                message: format!("after --set {}: {}", overrides.join(" "), err.message),
                ..err
            }
        }
    };
    let case = serde_path_to_error::deserialize(toml::Value::Table(doc.clone()))
        .map_err(|e| tagged(origin.refusal(e)))?;
    origin.check_lengths(&doc, "").map_err(tagged)?;
    Ok(case)
}
