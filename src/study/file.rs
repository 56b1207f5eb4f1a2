//! Study text -> [`Study`]. A refusal is a [`CaseError`], as a case file's is: the file,
//! the line, the dotted key and what was expected there.

use crate::scene::error::{CaseError, key_at_line, line_at, line_or_end};
use crate::scene::keys::{self, Kind};
use crate::scene::shipped::{self, CaseText};
use std::path::Path;

/// One key of a study file: its dotted name, what it takes, its default and meaning
/// (docs/studies.md lists the same keys; a test holds them together).
#[derive(Clone, Copy, Debug)]
pub struct StudyKey {
    /// Dotted, with `axis[]` for the keys of every `[[axis]]` entry.
    pub name: &'static str,
    pub kind: &'static str,
    pub default: &'static str,
    pub meaning: &'static str,
}

/// Every key a study file may hold. `set` and each `[[point]]` hold case keys instead.
pub const KEYS: &[StudyKey] = &[
    StudyKey {
        name: "name",
        kind: "string",
        default: "the file's name without .toml",
        meaning: "the study's short name; the default output folder is `out/study-<name>`",
    },
    StudyKey {
        name: "description",
        kind: "string",
        default: "\"\"",
        meaning: "a line about the study, echoed into study.json and study.md",
    },
    StudyKey {
        name: "case",
        kind: "string",
        default: "required",
        meaning: "the base case: a case file relative to the study file, or a shipped case's name (`tangent cases`)",
    },
    StudyKey {
        name: "set",
        kind: "table of case keys",
        default: "none",
        meaning: "overrides of the base case applied to every point, as `--set KEY=VALUE` is",
    },
    StudyKey {
        name: "axis[].key",
        kind: "string",
        default: "required",
        meaning: "a case key (docs/cases.md), or `resolution` for the particles across as `tangent run --resolution N` sets them",
    },
    StudyKey {
        name: "axis[].values",
        kind: "array",
        default: "required",
        meaning: "the values the key takes, one or more, each of the key's kind",
    },
    StudyKey {
        name: "point[]",
        kind: "table of case keys",
        default: "none",
        meaning: "one point: the case keys it overrides (and `resolution`), instead of axes",
    },
    StudyKey {
        name: "metrics.error",
        kind: "string",
        default: "required",
        meaning: "the summary.json key of the error: keys joined by dots, a number indexing an array (`errors.u_centerline_linf`)",
    },
    StudyKey {
        name: "metrics.reference",
        kind: "number",
        default: "none: the value is the error",
        meaning: "a reference value of `metrics.error`'s key, where that key is a result rather than an error: the error is then |value - reference| / |reference|",
    },
    StudyKey {
        name: "metrics.error_label",
        kind: "string",
        default: "the key",
        meaning: "how the table and the plot name the error",
    },
    StudyKey {
        name: "metrics.extra",
        kind: "array of strings",
        default: "[]",
        meaning: "further summary.json keys tabulated beside the error",
    },
];

/// The study key that stands for the particles across the domain.
pub const RESOLUTION: &str = "resolution";

/// One override of the base case: a case key (or [`RESOLUTION`]) and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted, as errors name case keys: `sph.kernel`, `walls[0].radius`.
    pub key: String,
    pub value: toml::Value,
}

impl Override {
    /// As `--set` takes it.
    pub fn assignment(&self) -> String {
        if self.key == RESOLUTION {
            format!("resolution={{ particles = {} }}", self.value)
        } else {
            format!("{}={}", self.key, self.value)
        }
    }

    /// The value as tables and folder names show it: strings without their quotes.
    pub fn shown(&self) -> String {
        match &self.value {
            toml::Value::String(s) => s.clone(),
            v => v.to_string(),
        }
    }

    /// Whether the override sets the resolution (the plot's series run along it).
    pub fn is_resolution(&self) -> bool {
        self.key == RESOLUTION || self.key.starts_with("resolution.")
    }
}

/// One run of a study: the overrides it adds to the base and the folder it runs in.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub overrides: Vec<Override>,
    /// Under the study's output folder: `resolution-41_sph.kernel-cubic-spline`.
    pub folder: String,
}

impl Point {
    fn new(overrides: Vec<Override>) -> Point {
        let folder = if overrides.is_empty() {
            "base".to_string()
        } else {
            overrides
                .iter()
                .map(|o| format!("{}-{}", safe(&o.key), safe(&o.shown())))
                .collect::<Vec<_>>()
                .join("_")
        };
        Point { overrides, folder }
    }

    /// The value this point gives `key`, as shown.
    pub fn value_of(&self, key: &str) -> Option<String> {
        self.overrides
            .iter()
            .find(|o| o.key == key)
            .map(Override::shown)
    }
}

/// Characters a folder name keeps; the others become `-`.
fn safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '-'
            }
        })
        .collect::<String>()
        .trim_matches('-')
        .to_string()
}

/// What a study collects from each point's summary.json.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    pub error: String,
    /// Where set, the error is the key's value's distance from it, relative.
    pub reference: Option<f64>,
    pub error_label: String,
    pub extra: Vec<String>,
}

/// A checked study file.
#[derive(Clone, Debug)]
pub struct Study {
    /// The file as errors name it.
    pub file: String,
    pub source: String,
    pub name: String,
    pub description: String,
    /// The base case as the file writes it.
    pub case: String,
    /// The base case's text: the file beside the study, or the shipped case.
    pub base: CaseText,
    pub set: Vec<Override>,
    /// The keys the points override, in the file's order: a column each.
    pub columns: Vec<String>,
    pub points: Vec<Point>,
    pub metrics: Metrics,
}

impl Study {
    /// Reads and checks a study file, the base case with its `set` included.
    pub fn load(path: &Path) -> Result<Study, CaseError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| CaseError {
            file: file.clone(),
            line: None,
            key: String::new(),
            message: format!("cannot read the study file: {e}"),
        })?;
        let source = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..at].iter().filter(|b| **b == b'\n').count() + 1;
            CaseError {
                file: file.clone(),
                line: Some(line),
                key: String::new(),
                message: "not UTF-8 text (a study file is UTF-8)".into(),
            }
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Study::from_source(&file, &source, dir, &stem)
    }

    /// As [`Study::load`], from the text of a study file in folder `dir` (where a relative
    /// `case` is looked for); `stem` is the name where the file sets none.
    pub fn from_source(
        file: &str,
        source: &str,
        dir: &Path,
        stem: &str,
    ) -> Result<Study, CaseError> {
        let p = Parser { file, source };
        let doc: toml::Table = toml::from_str(source).map_err(|e| {
            let line = e.span().map(|s| line_at(source, s.start));
            CaseError {
                file: file.to_string(),
                line,
                key: line.map_or_else(String::new, |l| key_at_line(source, l)),
                message: format!("not valid TOML: {}", e.message()),
            }
        })?;
        p.allowed(&doc, "")?;
        let name = p
            .text(&doc, "", "name")?
            .unwrap_or_else(|| stem.to_string());
        if name.is_empty() {
            return Err(p.error("name", "expected a name of one character or more".into()));
        }
        let description = p.text(&doc, "", "description")?.unwrap_or_default();
        let case = p.text(&doc, "", "case")?.ok_or_else(|| p.missing("case"))?;
        let base = p.base(&case, dir)?;
        let set = match doc.get("set") {
            None => Vec::new(),
            Some(toml::Value::Table(t)) => p.overrides(t, "set", "")?,
            Some(v) => return Err(p.wrong("set", "a table of case keys", v)),
        };
        p.base_loads(&base, &set)?;
        let points = match (doc.get("axis"), doc.get("point")) {
            (Some(_), Some(_)) => {
                return Err(p.error(
                    "point",
                    "a study has [[axis]] tables or [[point]] tables, not both".into(),
                ));
            }
            (None, None) => {
                return Err(p.error(
                    "axis",
                    "missing field `axis`: expected [[axis]] tables (a product of values) or [[point]] tables (listed points)".into(),
                ));
            }
            (Some(a), None) => p.product(a)?,
            (None, Some(v)) => p.listed(v)?,
        };
        for (i, pt) in points.iter().enumerate() {
            if let Some(j) = points[..i].iter().position(|q| q.folder == pt.folder) {
                let key = if doc.contains_key("point") {
                    format!("point[{i}]")
                } else {
                    "axis".to_string()
                };
                return Err(p.error(
                    &key,
                    format!(
                        "point {} is point {} again: both run in the folder `{}`",
                        i + 1,
                        j + 1,
                        pt.folder
                    ),
                ));
            }
        }
        let mut columns: Vec<String> = Vec::new();
        for o in points.iter().flat_map(|pt| &pt.overrides) {
            if !columns.contains(&o.key) {
                columns.push(o.key.clone());
            }
        }
        let metrics = match doc.get("metrics") {
            Some(toml::Value::Table(m)) => p.metrics(m)?,
            Some(v) => return Err(p.wrong("metrics", "the table [metrics]", v)),
            None => return Err(p.missing("metrics")),
        };
        Ok(Study {
            file: file.to_string(),
            source: source.to_string(),
            name,
            description,
            case,
            base,
            set,
            columns,
            points,
            metrics,
        })
    }

    /// The line of a study key (or of the table around it).
    pub fn line(&self, key: &str) -> usize {
        line_or_end(&self.source, key)
    }

    /// An error at a key of this study file.
    pub fn error(&self, key: &str, message: String) -> CaseError {
        CaseError {
            file: self.file.clone(),
            line: Some(self.line(key)),
            key: key.to_string(),
            message,
        }
    }

    /// The base overrides and the point's, as `--set` takes them (the point's last).
    pub fn assignments(&self, point: &Point) -> Vec<String> {
        self.set
            .iter()
            .chain(&point.overrides)
            .map(Override::assignment)
            .collect()
    }
}

struct Parser<'a> {
    file: &'a str,
    source: &'a str,
}

fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// "the string \"x\"", "the integer 3": what a message says was found.
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the string {s:?}"),
        toml::Value::Integer(i) => format!("the integer {i}"),
        toml::Value::Float(f) => format!("the number {f}"),
        toml::Value::Boolean(b) => format!("the boolean {b}"),
        toml::Value::Datetime(d) => format!("the date-time {d}"),
        toml::Value::Array(a) => format!("an array of {} value(s)", a.len()),
        toml::Value::Table(_) => "a table".into(),
    }
}

/// Whether a value is of a case key's kind.
fn fits(kind: Kind, v: &toml::Value) -> bool {
    let number = |v: &toml::Value| v.as_float().is_some_and(f64::is_finite) || v.is_integer();
    let numbers = |v: &toml::Value, len: Option<usize>| {
        v.as_array()
            .is_some_and(|a| len.is_none_or(|n| a.len() == n) && a.iter().all(number))
    };
    match kind {
        Kind::Number => number(v),
        Kind::Integer => v.as_integer().is_some_and(|i| i >= 0),
        Kind::Bool => v.is_bool(),
        Kind::Text => v.is_str(),
        Kind::Words(words) => v.as_str().is_some_and(|s| words.contains(&s)),
        Kind::Pair => numbers(v, Some(2)),
        Kind::Points | Kind::Rows(_) => v
            .as_array()
            .is_some_and(|a| a.iter().all(|p| numbers(p, kind.width()))),
        Kind::Numbers => numbers(v, None),
    }
}

impl Parser<'_> {
    fn error(&self, key: &str, message: String) -> CaseError {
        CaseError {
            file: self.file.to_string(),
            line: Some(line_or_end(self.source, key)),
            key: key.to_string(),
            message,
        }
    }

    fn missing(&self, key: &str) -> CaseError {
        let children: Vec<String> = KEYS
            .iter()
            .filter_map(|k| k.name.strip_prefix(&format!("{key}.")))
            .map(|c| format!("`{c}`"))
            .collect();
        let expected = match KEYS.iter().find(|k| k.name == key) {
            Some(k) => format!("a {} ({})", k.kind, k.meaning),
            None => format!("the table [{key}] with keys {}", children.join(", ")),
        };
        self.error(key, format!("missing field `{key}`: expected {expected}"))
    }

    fn wrong(&self, key: &str, expected: &str, found: &toml::Value) -> CaseError {
        self.error(
            key,
            format!("expected {expected}, found {}", describe(found)),
        )
    }

    /// Refuses the keys of `table` (a study table: "" for the top level, `metrics`,
    /// `axis[]`) that the study format does not have.
    fn allowed(&self, t: &toml::Table, table: &str) -> Result<(), CaseError> {
        let registry = table.replace(|c: char| c.is_ascii_digit(), "");
        let allowed: Vec<&str> = KEYS
            .iter()
            .filter_map(|k| {
                let rest = if registry.is_empty() {
                    Some(k.name)
                } else {
                    k.name.strip_prefix(&format!("{registry}."))
                };
                rest.map(|r| r.split(['.', '[']).next().unwrap_or(r))
            })
            .fold(Vec::new(), |mut v, k| {
                if !v.contains(&k) {
                    v.push(k);
                }
                v
            });
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                let place = if table.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in [{}]", table.replace(|c: char| c.is_ascii_digit(), ""))
                };
                let list: Vec<String> = allowed.iter().map(|a| format!("`{a}`")).collect();
                return Err(self.error(
                    &join(table, k),
                    format!(
                        "unknown field `{k}`; the keys allowed {place} are {}",
                        list.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    fn text(&self, t: &toml::Table, table: &str, key: &str) -> Result<Option<String>, CaseError> {
        match t.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(self.wrong(&join(table, key), "a string", v)),
        }
    }

    /// The base case's text: the file beside the study, else the shipped case of that name.
    fn base(&self, case: &str, dir: &Path) -> Result<CaseText, CaseError> {
        let beside = dir.join(case);
        if beside.is_file() {
            let source = std::fs::read_to_string(&beside).map_err(|e| {
                self.error("case", format!("cannot read {}: {e}", beside.display()))
            })?;
            return Ok(CaseText {
                file: beside.display().to_string(),
                source: source.into(),
            });
        }
        match shipped::find(case.strip_suffix(".toml").unwrap_or(case)) {
            Some(c) => Ok(CaseText {
                file: c.file(),
                source: c.source.into(),
            }),
            None => Err(self.error(
                "case",
                format!(
                    "no case file {} beside the study, and no shipped case `{case}` (`tangent cases` lists them)",
                    beside.display()
                ),
            )),
        }
    }

    /// The base case with `set` applied must load: a refusal is named at the key of `set`
    /// that caused it.
    fn base_loads(&self, case: &CaseText, set: &[Override]) -> Result<(), CaseError> {
        let assignments: Vec<String> = set.iter().map(Override::assignment).collect();
        match crate::Scene::from_source(&case.file, &case.source, &assignments) {
            Ok(_) => Ok(()),
            Err(e) => {
                let blamed = set.iter().rev().find(|o| {
                    e.key == o.key
                        || e.key.starts_with(&format!("{}.", o.key))
                        || o.key.starts_with(&format!("{}.", e.key))
                        || e.message.contains(&o.assignment())
                });
                match blamed {
                    Some(o) => Err(self.error(
                        &format!("set.{}", o.key),
                        format!("the base case refuses it: {e}"),
                    )),
                    None => Err(self.error("case", format!("the base case does not load: {e}"))),
                }
            }
        }
    }

    /// The case keys of a table of overrides (`set`, `point[2]`), dotted keys and nested
    /// tables alike: `sph.kernel = "cubic-spline"` or `[set.sph] kernel = ...`.
    fn overrides(
        &self,
        t: &toml::Table,
        at: &str,
        prefix: &str,
    ) -> Result<Vec<Override>, CaseError> {
        let mut out = Vec::new();
        for (k, v) in t {
            let written = join(at, k);
            let key = crate::scene::canonical_key(&join(prefix, k));
            if key == RESOLUTION && !v.is_table() {
                self.resolution(&written, v)?;
                out.push(Override {
                    key,
                    value: v.clone(),
                });
            } else if let Some(entry) = keys::lookup(&key) {
                self.value(&written, entry, v)?;
                out.push(Override {
                    key,
                    value: v.clone(),
                });
            } else if let (toml::Value::Table(inner), true) = (v, keys::is_table(&key)) {
                out.extend(self.overrides(inner, &written, &key)?);
            } else {
                return Err(self.not_a_case_key(&written, &key));
            }
        }
        Ok(out)
    }

    fn not_a_case_key(&self, written: &str, key: &str) -> CaseError {
        let hint = if keys::is_table(key) {
            let list: Vec<String> = keys::children(key)
                .iter()
                .map(|c| format!("`{c}`"))
                .collect();
            format!(
                "; {} is a table of the case, with keys {}",
                keys::table_label(key),
                list.join(", ")
            )
        } else {
            String::new()
        };
        self.error(
            written,
            format!(
                "`{key}` is not a case key (docs/cases.md lists them; `resolution` sets the particles across){hint}"
            ),
        )
    }

    fn resolution(&self, written: &str, v: &toml::Value) -> Result<(), CaseError> {
        if v.as_integer().is_some_and(|n| n >= 2) {
            Ok(())
        } else {
            Err(self.wrong(
                written,
                "a whole number >= 2 (the particles across the domain's shorter side, wall rows included)",
                v,
            ))
        }
    }

    fn value(&self, written: &str, entry: &keys::Key, v: &toml::Value) -> Result<(), CaseError> {
        if fits(entry.kind, v) {
            Ok(())
        } else {
            Err(self.wrong(
                written,
                &format!("{} ({})", entry.kind.expected(), entry.what()),
                v,
            ))
        }
    }

    fn tables<'t>(&self, v: &'t toml::Value, key: &str) -> Result<Vec<&'t toml::Table>, CaseError> {
        let label = format!("[[{key}]] tables");
        let a = v.as_array().ok_or_else(|| self.wrong(key, &label, v))?;
        a.iter()
            .enumerate()
            .map(|(i, t)| {
                t.as_table()
                    .ok_or_else(|| self.wrong(&format!("{key}[{i}]"), "a table", t))
            })
            .collect()
    }

    /// The points of `[[axis]]` tables: every combination of their values, the first axis
    /// outermost.
    fn product(&self, v: &toml::Value) -> Result<Vec<Point>, CaseError> {
        let mut axes: Vec<Vec<Override>> = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        for (i, t) in self.tables(v, "axis")?.into_iter().enumerate() {
            let at = format!("axis[{i}]");
            self.allowed(t, &at)?;
            let written = self
                .text(t, &at, "key")?
                .ok_or_else(|| self.missing_in(&at, "key"))?;
            let key = crate::scene::canonical_key(&written);
            let entry = keys::lookup(&key);
            if key != RESOLUTION && entry.is_none() {
                return Err(self.not_a_case_key(&format!("{at}.key"), &key));
            }
            if seen.contains(&key) {
                return Err(self.error(
                    &format!("{at}.key"),
                    format!("`{key}` is the key of an axis before this one"),
                ));
            }
            seen.push(key.clone());
            let values_key = format!("{at}.values");
            let values = match t.get("values") {
                None => return Err(self.missing_in(&at, "values")),
                Some(toml::Value::Array(a)) => a,
                Some(other) => return Err(self.wrong(&values_key, "an array of values", other)),
            };
            if values.is_empty() {
                return Err(self.error(
                    &values_key,
                    format!("an axis needs one value or more; `{key}` has none"),
                ));
            }
            let mut axis = Vec::new();
            for (j, value) in values.iter().enumerate() {
                let at_value = format!("{values_key}[{j}]");
                let checked = match entry {
                    Some(e) => self.value(&values_key, e, value),
                    None => self.resolution(&values_key, value),
                };
                checked.map_err(|e| CaseError {
                    message: format!("{} at {at_value}", e.message),
                    ..e
                })?;
                if axis.iter().any(|o: &Override| &o.value == value) {
                    return Err(
                        self.error(&values_key, format!("{at_value} repeats the value {value}"))
                    );
                }
                axis.push(Override {
                    key: key.clone(),
                    value: value.clone(),
                });
            }
            axes.push(axis);
        }
        let mut points: Vec<Vec<Override>> = vec![Vec::new()];
        for axis in &axes {
            points = points
                .into_iter()
                .flat_map(|p| {
                    axis.iter().map(move |o| {
                        let mut q = p.clone();
                        q.push(o.clone());
                        q
                    })
                })
                .collect();
        }
        Ok(points.into_iter().map(Point::new).collect())
    }

    fn missing_in(&self, table: &str, key: &str) -> CaseError {
        let registry = table.replace(|c: char| c.is_ascii_digit(), "");
        let full = join(&registry, key);
        let k = KEYS.iter().find(|k| k.name == full);
        self.error(
            &join(table, key),
            format!(
                "missing field `{key}`: expected a {} ({})",
                k.map_or("value", |k| k.kind),
                k.map_or("", |k| k.meaning)
            ),
        )
    }

    fn listed(&self, v: &toml::Value) -> Result<Vec<Point>, CaseError> {
        self.tables(v, "point")?
            .into_iter()
            .enumerate()
            .map(|(i, t)| Ok(Point::new(self.overrides(t, &format!("point[{i}]"), "")?)))
            .collect()
    }

    fn metrics(&self, m: &toml::Table) -> Result<Metrics, CaseError> {
        self.allowed(m, "metrics")?;
        let error = self
            .text(m, "metrics", "error")?
            .ok_or_else(|| self.missing_in("metrics", "error"))?;
        if error.is_empty() || error.split('.').any(str::is_empty) {
            return Err(self.error(
                "metrics.error",
                format!("expected summary.json keys joined by dots, found {error:?}"),
            ));
        }
        let reference = match m.get("reference") {
            None => None,
            Some(v) => match v.as_float().or(v.as_integer().map(|i| i as f64)) {
                Some(r) if r.is_finite() && r != 0.0 => Some(r),
                _ => return Err(self.wrong("metrics.reference", "a number, not 0", v)),
            },
        };
        let error_label = self
            .text(m, "metrics", "error_label")?
            .unwrap_or_else(|| error.clone());
        let extra = match m.get("extra") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| match v {
                    toml::Value::String(s) if !s.is_empty() => Ok(s.clone()),
                    other => Err(self.wrong("metrics.extra", "an array of strings", other)),
                })
                .collect::<Result<_, _>>()?,
            Some(other) => return Err(self.wrong("metrics.extra", "an array of strings", other)),
        };
        Ok(Metrics {
            error,
            reference,
            error_label,
            extra,
        })
    }
}
