//! `tangent report`: every results table of docs/ written from the run folders under
//! results/, so that a number in the documentation and the run behind it cannot disagree.
//!
//! A table lives in its document between `<!-- report: NAME -->` and `<!-- /report -->`;
//! the prose around the markers is written by hand and kept. Each [`Table`] names its
//! folder under results/, renders the command that reproduces it (checked against what
//! the summaries record: the case's name and the spacing), the hardware once, and the
//! rows. A folder that is absent gives a one-line block saying so, never a row.

use crate::output::host::HostSummary;
use crate::output::{sig, write_atomic};
use crate::scene::case::Preconditioner;
use crate::scene::{Reference, Scene};
use crate::sweep::convergence;
use crate::sweep::cylinder::CylinderRow;
use crate::sweep::stability::TREATMENTS;
use anyhow::{Context, Result, anyhow, bail};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Where the report reads and writes: the run folders, the documents, and the case files
/// the commands name (all relative to the repository root in the commands it prints).
#[derive(Clone, Debug)]
pub struct Paths {
    pub results: PathBuf,
    pub docs: PathBuf,
    pub cases: PathBuf,
}

impl Default for Paths {
    fn default() -> Paths {
        Paths {
            results: "results".into(),
            docs: "docs".into(),
            cases: "cases".into(),
        }
    }
}

/// One generated table.
pub struct Table {
    /// The marker's name: `<!-- report: NAME -->`.
    pub marker: &'static str,
    /// The document under docs/ that holds it.
    pub doc: &'static str,
    /// Its folder under results/.
    pub folder: &'static str,
    render: fn(&Source) -> Result<String>,
}

/// What a table's renderer reads.
struct Source<'a> {
    /// The folder on disk.
    dir: PathBuf,
    /// The folder as the printed commands name it (`results/...`).
    shown: String,
    cases: &'a Path,
}

const VALIDATION: &str = "validation.md";
const PERFORMANCE: &str = "performance.md";
const STUDIES: &str = "studies.md";
/// The README sits beside docs/.
const README: &str = "../README.md";

/// Every table, in the order the documents hold them.
pub const TABLES: [Table; 23] = [
    Table {
        marker: "headline",
        doc: README,
        folder: "",
        render: headline,
    },
    Table {
        marker: "cavity-re100",
        doc: VALIDATION,
        folder: "cavity",
        render: cavity,
    },
    Table {
        marker: "exact-poiseuille",
        doc: VALIDATION,
        folder: "exact/poiseuille",
        render: exact,
    },
    Table {
        marker: "exact-couette",
        doc: VALIDATION,
        folder: "exact/couette",
        render: exact,
    },
    Table {
        marker: "exact-taylor-green",
        doc: VALIDATION,
        folder: "exact/taylor-green",
        render: exact,
    },
    Table {
        marker: "cavity-re100-wcsph",
        doc: VALIDATION,
        folder: "cavity-wcsph",
        render: cavity,
    },
    Table {
        marker: "exact-wcsph-poiseuille",
        doc: VALIDATION,
        folder: "exact-wcsph/poiseuille",
        render: exact,
    },
    Table {
        marker: "exact-wcsph-taylor-green",
        doc: VALIDATION,
        folder: "exact-wcsph/taylor-green",
        render: exact,
    },
    Table {
        marker: "stability",
        doc: VALIDATION,
        folder: "stability",
        render: stability,
    },
    Table {
        marker: "cylinder-135",
        doc: VALIDATION,
        folder: "cylinder-135",
        render: cylinder_135,
    },
    Table {
        marker: "cylinder-201",
        doc: VALIDATION,
        folder: "cylinder-201",
        render: cylinder_201,
    },
    Table {
        marker: "cylinder-blockage",
        doc: VALIDATION,
        folder: "cylinder-blockage",
        render: blockage,
    },
    Table {
        marker: "schemes",
        doc: VALIDATION,
        folder: "schemes",
        render: schemes,
    },
    Table {
        marker: "dam-break",
        doc: VALIDATION,
        folder: "dam-break",
        render: dam_break,
    },
    Table {
        marker: "dam-break-gpu",
        doc: VALIDATION,
        folder: "dam-break-gpu",
        render: dam_break,
    },
    Table {
        marker: "moving-square",
        doc: VALIDATION,
        folder: "moving-square",
        render: moving_square,
    },
    Table {
        marker: "bench",
        doc: PERFORMANCE,
        folder: "bench",
        render: bench,
    },
    Table {
        marker: "bench-gpu",
        doc: PERFORMANCE,
        folder: "bench-gpu",
        render: bench,
    },
    Table {
        marker: "bench-gpu-jacobi",
        doc: PERFORMANCE,
        folder: "bench-gpu-jacobi",
        render: bench,
    },
    Table {
        marker: "study-kernels",
        doc: STUDIES,
        folder: "studies/kernels",
        render: study,
    },
    Table {
        marker: "study-cavity-re100",
        doc: STUDIES,
        folder: "studies/cavity-re100",
        render: study,
    },
    Table {
        marker: "study-cylinder-re20",
        doc: STUDIES,
        folder: "studies/cylinder-re20",
        render: study,
    },
    Table {
        marker: "study-taylor-green",
        doc: STUDIES,
        folder: "studies/taylor-green",
        render: study,
    },
];

/// One table's block as rendered: the text between its two markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub marker: &'static str,
    pub doc: &'static str,
    pub text: String,
}

/// A table whose block in docs/ is not what results/ gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Drift {
    pub doc: PathBuf,
    pub table: &'static str,
}

impl std::fmt::Display for Drift {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: table `{}` differs from what its run folders give",
            self.doc.display(),
            self.table
        )
    }
}

/// Renders every table from the run folders.
pub fn render(paths: &Paths) -> Result<Vec<Block>> {
    TABLES
        .iter()
        .map(|t| {
            let source = Source {
                dir: paths.results.join(t.folder),
                shown: format!("results/{}", t.folder)
                    .trim_end_matches('/')
                    .to_string(),
                cases: &paths.cases,
            };
            let text = if source.dir.is_dir() {
                (t.render)(&source).with_context(|| format!("table `{}`", t.marker))?
            } else {
                format!("Not measured: {} is absent.\n", source.shown)
            };
            Ok(Block {
                marker: t.marker,
                doc: t.doc,
                text,
            })
        })
        .collect()
}

/// Writes every table into its document; returns the documents that changed.
pub fn write(paths: &Paths) -> Result<Vec<PathBuf>> {
    let blocks = render(paths)?;
    let mut written = Vec::new();
    for (path, old, new, _) in spliced(paths, &blocks)? {
        if new != old {
            write_atomic(&path, new.as_bytes())
                .with_context(|| format!("{}: cannot write it", path.display()))?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Writes nothing; returns the tables whose blocks in docs/ differ from what results/
/// gives (none where the documents are up to date).
pub fn check(paths: &Paths) -> Result<Vec<Drift>> {
    let blocks = render(paths)?;
    Ok(spliced(paths, &blocks)?
        .into_iter()
        .flat_map(|(path, _, _, changed)| {
            changed.into_iter().map(move |table| Drift {
                doc: path.clone(),
                table,
            })
        })
        .collect())
}

/// Each document: its path, its text, its text with the blocks put in, and the tables
/// whose blocks changed.
type Spliced = (PathBuf, String, String, Vec<&'static str>);

fn spliced(paths: &Paths, blocks: &[Block]) -> Result<Vec<Spliced>> {
    let mut docs: Vec<&'static str> = Vec::new();
    for b in blocks {
        if !docs.contains(&b.doc) {
            docs.push(b.doc);
        }
    }
    docs.into_iter()
        .map(|doc| {
            let path = paths.docs.join(doc);
            let old = std::fs::read_to_string(&path)
                .with_context(|| format!("{}: cannot read it", path.display()))?;
            let mine: Vec<&Block> = blocks.iter().filter(|b| b.doc == doc).collect();
            let (new, changed) = splice(&old, &path, &mine)?;
            Ok((path, old, new, changed))
        })
        .collect()
}

const BEGIN: &str = "<!-- report: ";
const BEGIN_END: &str = " -->";
const END: &str = "<!-- /report -->";

/// `text` with the lines between each block's markers replaced by the block, and the
/// markers whose lines changed. Every block must have its markers in `text`, once, and
/// every marker in `text` must be one of the blocks.
fn splice(text: &str, path: &Path, blocks: &[&Block]) -> Result<(String, Vec<&'static str>)> {
    let at = |line: usize| format!("{}:{}", path.display(), line + 1);
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    let mut changed = Vec::new();
    let mut seen: Vec<&'static str> = Vec::new();
    let mut k = 0;
    while k < lines.len() {
        let line = lines[k].trim_end();
        out.push_str(lines[k]);
        out.push('\n');
        if line == END {
            bail!(
                "{}: `{END}` without a `{BEGIN}NAME{BEGIN_END}` before it",
                at(k)
            );
        }
        let Some(name) = line
            .strip_prefix(BEGIN)
            .and_then(|r| r.strip_suffix(BEGIN_END))
        else {
            k += 1;
            continue;
        };
        let block = blocks.iter().find(|b| b.marker == name).ok_or_else(|| {
            let names: Vec<&str> = blocks.iter().map(|b| b.marker).collect();
            anyhow!(
                "{}: no table `{name}` for this document in src/report.rs (its tables: {})",
                at(k),
                names.join(", ")
            )
        })?;
        if seen.contains(&block.marker) {
            bail!("{}: table `{name}` is in this document twice", at(k));
        }
        seen.push(block.marker);
        let end = (k + 1..lines.len())
            .find(|&j| lines[j].trim_end() == END || lines[j].starts_with(BEGIN))
            .filter(|&j| lines[j].trim_end() == END)
            .ok_or_else(|| anyhow!("{}: table `{name}` has no `{END}` after it", at(k)))?;
        let old: String = lines[k + 1..end].iter().map(|l| format!("{l}\n")).collect();
        if old != block.text {
            changed.push(block.marker);
        }
        out.push_str(&block.text);
        out.push_str(END);
        out.push('\n');
        k = end + 1;
    }
    if let Some(b) = blocks.iter().find(|b| !seen.contains(&b.marker)) {
        bail!(
            "{}: no `{BEGIN}{}{BEGIN_END}` ... `{END}` block; add one where the table goes",
            path.display(),
            b.marker
        );
    }
    Ok((out, changed))
}

// ---- reading the run folders -------------------------------------------------------------

fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read it", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", path.display()))
}

/// The value at a dotted key (`errors.u_centerline_linf`).
fn at<'v>(v: &'v Value, key: &str) -> Option<&'v Value> {
    key.split('.').try_fold(v, |v, k| v.get(k))
}

fn opt(v: &Value, key: &str) -> Option<f64> {
    at(v, key).and_then(Value::as_f64)
}

fn num(v: &Value, path: &Path, key: &str) -> Result<f64> {
    opt(v, key).ok_or_else(|| anyhow!("{}: no number at key `{key}`", path.display()))
}

fn text<'v>(v: &'v Value, path: &Path, key: &str) -> Result<&'v str> {
    at(v, key)
        .and_then(Value::as_str)
        .ok_or_else(|| anyhow!("{}: no text at key `{key}`", path.display()))
}

/// The run folders of a table's folder.
struct RunFolders {
    /// Those named a prefix and a number, by that number.
    numbered: Vec<(u32, PathBuf)>,
    /// The others that hold a summary.json, by name.
    others: Vec<(String, PathBuf)>,
}

/// The sub-folders of `dir` whose names are `prefix` and a number, and the others that hold
/// a summary.json.
fn numbered(dir: &Path, prefix: &str) -> Result<RunFolders> {
    let mut numbered = Vec::new();
    let mut others = Vec::new();
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("{}: cannot list it", dir.display()))?;
    for e in entries {
        let e = e.with_context(|| format!("{}: cannot list it", dir.display()))?;
        if !e.path().is_dir() {
            continue;
        }
        let name = e.file_name().to_string_lossy().into_owned();
        match name
            .strip_prefix(prefix)
            .and_then(|n| n.parse::<u32>().ok())
        {
            Some(n) => numbered.push((n, e.path())),
            None if e.path().join("summary.json").is_file() => others.push((name, e.path())),
            None => {}
        }
    }
    numbered.sort();
    others.sort();
    Ok(RunFolders { numbered, others })
}

/// The machine of a run: its summary's `host`, else the `host.json` of its folder or of
/// one of the folders above it up to the table's.
fn host_of(
    summary: Option<&Value>,
    run_dir: &Path,
    table_dir: &Path,
) -> Result<Option<HostSummary>> {
    if let Some(h) = summary.and_then(|s| s.get("host")) {
        let h: HostSummary = serde_json::from_value(h.clone())
            .with_context(|| format!("{}: key `host`", run_dir.join("summary.json").display()))?;
        if h.is_recorded() {
            return Ok(Some(h));
        }
    }
    let mut dir = run_dir;
    loop {
        let path = dir.join("host.json");
        if path.is_file() {
            let h: HostSummary = serde_json::from_value(read_json(&path)?)
                .with_context(|| format!("{}: not a host record", path.display()))?;
            return Ok(Some(h));
        }
        if dir == table_dir {
            return Ok(None);
        }
        match dir.parent() {
            Some(p) if p.starts_with(table_dir) => dir = p,
            _ => return Ok(None),
        }
    }
}

/// The hardware line of a table and, where its rows ran on more than one machine, a column
/// that numbers each row's.
fn hardware(hosts: &[Option<HostSummary>]) -> (String, Option<Vec<String>>) {
    let name = |h: &Option<HostSummary>| match h {
        Some(h) => h.describe(),
        None => "hardware not recorded".into(),
    };
    let mut distinct: Vec<&Option<HostSummary>> = Vec::new();
    for h in hosts {
        if !distinct.contains(&h) {
            distinct.push(h);
        }
    }
    match distinct.as_slice() {
        [] => ("Hardware not recorded.\n".into(), None),
        [Some(h)] => (format!("Hardware: {}.\n", h.describe()), None),
        [None] => ("Hardware not recorded.\n".into(), None),
        many => {
            let list: Vec<String> = many
                .iter()
                .enumerate()
                .map(|(k, h)| format!("[{}] {}", k + 1, name(h)))
                .collect();
            let column = hosts
                .iter()
                .map(|h| {
                    let k = many.iter().position(|d| *d == h).unwrap_or(0);
                    format!("[{}]", k + 1)
                })
                .collect();
            (format!("Hardware: {}.\n", list.join("; ")), Some(column))
        }
    }
}

/// The `--set resolution...` flag (if any) that gives the case `case` with `overrides` the
/// spacing a summary records, checking that it is the case the summary names.
fn resolution_flag(
    case: &Path,
    overrides: &[String],
    summary: &Value,
    summary_path: &Path,
) -> Result<Option<ResolutionFlag>> {
    let spacing = num(summary, summary_path, "spacing_m")?;
    let name = text(summary, summary_path, "case")?;
    let same = |dx: f64| (dx - spacing).abs() <= 1e-12 * spacing;
    let base = Scene::load(case, overrides)?;
    if base.name != name {
        bail!(
            "{}: the run is of case `{name}`, but {} is `{}`",
            summary_path.display(),
            case.display(),
            base.name
        );
    }
    if same(base.dx) {
        return Ok(None);
    }
    let size = base.domain.size();
    let across = (size.x.min(size.y) / spacing).round() as u32 + 1;
    let mut with = overrides.to_vec();
    with.push(format!("resolution={{ particles = {across} }}"));
    if Scene::load(case, &with).is_ok_and(|s| same(s.dx)) {
        return Ok(Some(ResolutionFlag::Particles(across)));
    }
    Ok(Some(ResolutionFlag::Spacing(spacing)))
}

/// The `--set`s that give a run's kernel, smoothing length and shift's tensile correction
/// where they are not its case's, empty where they are.
fn sph_flags(case: &Scene, kernel: &str, h_over_dx: f64, tensile_correction: f64) -> String {
    let mut flags = String::new();
    if kernel != case.kernel.kind.name() {
        flags += &format!(" --set sph.kernel={kernel}");
    }
    let case_h_over_dx = case.kernel.h / case.dx;
    if (h_over_dx - case_h_over_dx).abs() > 1e-9 * case_h_over_dx {
        flags += &format!(" --set sph.h_over_dx={}", (h_over_dx * 1e3).round() / 1e3);
    }
    if tensile_correction != case.shifting_tensile_correction {
        flags += &format!(" --set sph.shifting_tensile_correction={tensile_correction}");
    }
    flags
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum ResolutionFlag {
    Particles(u32),
    Spacing(f64),
}

impl ResolutionFlag {
    fn set(self) -> String {
        match self {
            ResolutionFlag::Particles(n) => format!("--set resolution.particles={n}"),
            ResolutionFlag::Spacing(dx) => format!("--set resolution.spacing={dx:?}"),
        }
    }

    fn overrides(self) -> String {
        match self {
            ResolutionFlag::Particles(n) => format!("resolution={{ particles = {n} }}"),
            ResolutionFlag::Spacing(dx) => format!("resolution={{ spacing = {dx:?} }}"),
        }
    }
}

/// The `--set solver.preconditioner=...` flag a run's command needs, none for the default;
/// a summary that does not name its preconditioner is Jacobi's.
fn preconditioner_flag(summary: &Value) -> Option<String> {
    let used = preconditioner_used(summary);
    (used != Preconditioner::default().name())
        .then(|| format!("--set solver.preconditioner={used}"))
}

/// The `--set sph.scheme=...` flag of a run whose summary names a scheme other than the
/// default (ISPH).
fn scheme_flag(summary: &Value) -> Option<String> {
    summary
        .get("scheme")
        .and_then(Value::as_str)
        .filter(|s| *s != crate::scene::case::Scheme::default().name())
        .map(|s| format!("--set sph.scheme={s}"))
}

/// The preconditioner a run's summary names (Jacobi's where it names none).
fn preconditioner_used(summary: &Value) -> &str {
    summary
        .get("preconditioner")
        .and_then(Value::as_str)
        .unwrap_or(Preconditioner::Jacobi.name())
}

/// `--set K=V` flags as the overrides Scene::load takes.
fn overrides_of(flags: &str) -> Vec<String> {
    flags
        .split_whitespace()
        .filter(|w| *w != "--set")
        .map(str::to_string)
        .collect()
}

// ---- formatting --------------------------------------------------------------------------

/// A Markdown table.
struct Md {
    head: Vec<&'static str>,
    rows: Vec<Vec<String>>,
}

impl Md {
    fn new(head: &[&'static str]) -> Md {
        Md {
            head: head.to_vec(),
            rows: Vec::new(),
        }
    }

    /// Puts `column` (one cell a row) first, headed `name`.
    fn prepend(&mut self, name: &'static str, column: Vec<String>) {
        self.head.insert(0, name);
        for (row, cell) in self.rows.iter_mut().zip(column) {
            row.insert(0, cell);
        }
    }

    fn render(&self) -> String {
        let mut s = format!("| {} |\n", self.head.join(" | "));
        s += &format!("|{}\n", "---|".repeat(self.head.len()));
        for r in &self.rows {
            s += &format!("| {} |\n", r.join(" | "));
        }
        s
    }
}

fn fixed(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "-".into(),
    }
}

fn sci(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x:.digits$e}"),
        _ => "-".into(),
    }
}

/// The block's head: the commands in a shell block, then the hardware line.
fn head(commands: &[String], notes: &str, hardware: &str) -> String {
    let mut s = String::from("Reproduce (from the repository root):\n\n```sh\n");
    for c in commands {
        s += c;
        s.push('\n');
    }
    s += "```\n\n";
    if !notes.is_empty() {
        s += notes;
        s.push('\n');
    }
    s += hardware;
    s
}

fn backend_of(summary: &Value) -> String {
    match at(summary, "adapter.name").and_then(Value::as_str) {
        Some(name) => format!("gpu ({name})"),
        None => summary["backend"].as_str().unwrap_or("-").to_string(),
    }
}

fn list(values: impl IntoIterator<Item = impl ToString>) -> String {
    values
        .into_iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

// ---- the tables --------------------------------------------------------------------------

/// README's headline: one row per benchmark, from the finest run folder of each table
/// (the cavity's most particles across, the exact solutions' finest N, the cylinder at
/// 201 particles across the channel), against its reference, with the command that
/// reproduces the folder.
fn headline(src: &Source) -> Result<String> {
    let mut md = Md::new(&["benchmark", "metric", "reference", "tangent", "command"]);
    let cavity = match src.dir.join("cavity") {
        d if d.is_dir() => numbered(&d, "re100-")?.numbered,
        _ => Vec::new(),
    };
    if let Some((n, dir)) = cavity.last() {
        let path = dir.join("summary.json");
        let s = read_json(&path)?;
        let e = |k: &str| fixed(opt(&s, &format!("errors.{k}")), 4);
        md.rows.push(vec![
            format!("lid-driven cavity, Re = 100, {n} x {n}"),
            "centre-line L-inf error over U: u, v".into(),
            "Ghia, Ghia & Shin (1982); target < 0.03".into(),
            format!("{}, {}", e("u_centerline_linf"), e("v_centerline_linf")),
            format!("`tangent run cavity-re100 --resolution {n}`"),
        ]);
    }
    for (name, title, metric, flags) in [
        (
            "poiseuille",
            "plane Poiseuille flow",
            "velocity L-inf error over u_max",
            "",
        ),
        (
            "taylor-green",
            "Taylor-Green vortex, Re = 100",
            "velocity L-inf error over U; decay-rate error",
            " --resolutions 20,40,80",
        ),
    ] {
        let path = src.dir.join("exact").join(name).join("convergence.json");
        if !path.is_file() {
            continue;
        }
        let json = read_json(&path)?;
        let Some(r) = json.as_array().and_then(|rows| rows.last()) else {
            continue;
        };
        let n = num(r, &path, "spacings")?;
        let mut value = sci(Some(num(r, &path, "velocity_linf_rel")?), 2);
        if let Some(d) = opt(r, "decay_rate_error_rel") {
            value += &format!("; {} %", sig(100.0 * d, 2));
        }
        md.rows.push(vec![
            format!("{title}, N = {n}"),
            metric.into(),
            "the exact solution".into(),
            value,
            format!("`tangent validate {name}{flags}`"),
        ]);
    }
    if let Some(row) = cost_of_an_error(&src.dir.join("studies/cavity-re100/study.json"))? {
        md.rows.push(row);
    }
    // The cylinder at its finest spacing, each Reynolds number from the first folder that
    // holds it: cylinder-201-forces is the sweep's Re_D = 40 run made again, which closed
    // its steady window (the sweep's fell back to its last step). The sweep's older
    // summaries do not name their preconditioner.
    const TWO_LEVEL: &str = "--set solver.preconditioner=two-level";
    let how = CylinderRuns {
        case_dir: None,
        flags: &[(20, TWO_LEVEL), (40, TWO_LEVEL)],
        resumed_with: None,
    };
    let mut cylinder: Vec<CylinderRun> = Vec::new();
    for folder in ["cylinder-201-forces", "cylinder-201"] {
        let dir = src.dir.join(folder);
        if !dir.is_dir() {
            continue;
        }
        for r in cylinder_runs(&dir, &dir, src.cases, &how)? {
            if matches!(r.re, Some(20 | 40)) && !cylinder.iter().any(|c| c.re == r.re) {
                cylinder.push(r);
            }
        }
    }
    cylinder.sort_by_key(|r| r.re);
    let lit = |values: &[(f64, String)]| {
        values
            .iter()
            .map(|(v, s)| format!("{v} ({s})"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for r in &cylinder {
        let re = r.re.unwrap_or_default();
        md.rows.push(vec![
            format!(
                "cylinder, Re_D = {re}, D = {:.1} dx",
                cylinder_ratios(&r.scene).0
            ),
            "wake length L/D; drag coefficient C_D".into(),
            format!(
                "L/D: {}; C_D: {}",
                lit(&r.row.wake_length_literature),
                lit(&r.row.drag_coefficient_literature)
            ),
            format!(
                "{}; {}",
                fixed(Some(r.row.wake_length_over_d), 3),
                fixed(Some(r.row.drag_coefficient), 3)
            ),
            format!("`tangent validate cylinder --reynolds {re}{}`", r.flags),
        ]);
    }
    if md.rows.is_empty() {
        return Ok(format!(
            "Not measured: {} holds no run folder.\n",
            src.shown
        ));
    }
    Ok(md.render())
}

/// The headline's cost row from the cavity study: the error both schemes reach (the larger
/// of their best errors) and the least wall time each takes to reach it, and each scheme's
/// wall time at the finest resolution both ran (under ISPH, its fastest preconditioner
/// there). None where the study has not run or a scheme has no finished point.
fn cost_of_an_error(path: &Path) -> Result<Option<Vec<String>>> {
    if !path.is_file() {
        return Ok(None);
    }
    let record = crate::study::StudyRecord::read(path).map_err(|e| anyhow!(e))?;
    let column = |name: &str| {
        record
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| anyhow!("{}: the cavity study has no {name} column", path.display()))
    };
    let (scheme, resolution) = (column("sph.scheme")?, column("resolution")?);
    // (resolution, error, wall time) of each finished point of a scheme.
    let points = |name: &str| -> Vec<(u32, f64, f64)> {
        record
            .rows
            .iter()
            .filter(|r| r.values[scheme] == name)
            .filter_map(|r| Some((r.values[resolution].parse().ok()?, r.error?, r.wall_time_s?)))
            .collect()
    };
    let (isph, wcsph) = (points("isph"), points("wcsph"));
    let best = |p: &[(u32, f64, f64)]| p.iter().map(|x| x.1).reduce(f64::min);
    let (Some(a), Some(b)) = (best(&isph), best(&wcsph)) else {
        return Ok(None);
    };
    let least = |p: &[(u32, f64, f64)], keep: &dyn Fn(&(u32, f64, f64)) -> bool| {
        p.iter()
            .filter(|x| keep(x))
            .map(|x| x.2)
            .fold(f64::INFINITY, f64::min)
    };
    let ratio = |x: f64, y: f64| match x <= y {
        true => format!("ISPH {}x sooner", sig(y / x, 2)),
        false => format!("WCSPH {}x sooner", sig(x / y, 2)),
    };
    let target = a.max(b);
    let (x, y) = (
        least(&isph, &|p| p.1 <= target),
        least(&wcsph, &|p| p.1 <= target),
    );
    let mut cell = format!(
        "to {} U: ISPH {} s, WCSPH {} s ({})",
        sig(target, 2),
        sig(x, 3),
        sig(y, 3),
        ratio(x, y)
    );
    let finest = isph
        .iter()
        .map(|p| p.0)
        .filter(|n| wcsph.iter().any(|q| q.0 == *n))
        .max();
    if let Some(n) = finest {
        let (x, y) = (least(&isph, &|p| p.0 == n), least(&wcsph, &|p| p.0 == n));
        cell += &format!(
            "; at {n} across: ISPH {} s, WCSPH {} s ({})",
            sig(x, 3),
            sig(y, 3),
            ratio(x, y)
        );
    }
    Ok(Some(vec![
        "lid-driven cavity, Re = 100: what an error costs".into(),
        "wall time to steady state, u L-inf error over U".into(),
        "ISPH sooner (Cummins & Rudman 1999, as the seed reports); target 5x".into(),
        cell,
        format!("`tangent study {}`", record.study_file),
    ]))
}

/// Lid-driven cavity, Re = 100: one run folder `re100-<N>` per resolution.
fn cavity(src: &Source) -> Result<String> {
    let case = src.cases.join("cavity-re100.toml");
    let runs = numbered(&src.dir, "re100-")?.numbered;
    if runs.is_empty() {
        return Ok(format!(
            "Not measured: {} holds no re100-N run folder.\n",
            src.shown
        ));
    }
    let mut md = Md::new(&[
        "particles across",
        "particles",
        "backend",
        "preconditioner",
        "status",
        "steps",
        "simulated time (s)",
        "wall time (s)",
        "particle-steps/s",
        "PCG mean",
        "u L-inf",
        "u L2",
        "v L-inf",
        "v L2",
        "wall crossings",
    ]);
    let mut commands = Vec::new();
    let mut hosts = Vec::new();
    let mut densities = Vec::new();
    for (n, dir) in &runs {
        let path = dir.join("summary.json");
        let s = read_json(&path)?;
        let set = format!("resolution={{ particles = {n} }}");
        if resolution_flag(&case, &[set], &s, &path)?.is_some() {
            bail!(
                "{}: its spacing is not that of `--resolution {n}`",
                path.display()
            );
        }
        let scheme = scheme_flag(&s);
        // A scheme without a pressure solve has no preconditioner to name.
        let solver = match &scheme {
            Some(f) => format!(" {f}"),
            None => preconditioner_flag(&s).map_or(String::new(), |f| format!(" {f}")),
        };
        densities.push(opt(&s, "density_error_max"));
        commands.push(format!(
            "tangent run cases/cavity-re100.toml --resolution {n}{solver} --set output.vtk=false --out {}/re100-{n}",
            src.shown
        ));
        hosts.push(host_of(Some(&s), dir, &src.dir)?);
        let e = |k: &str| fixed(opt(&s, &format!("errors.{k}")), 4);
        md.rows.push(vec![
            n.to_string(),
            format!("{}", num(&s, &path, "particles")?),
            backend_of(&s),
            match scheme {
                Some(_) => "-".into(),
                None => preconditioner_used(&s).into(),
            },
            text(&s, &path, "status")?.into(),
            format!("{}", num(&s, &path, "steps")?),
            sig(num(&s, &path, "simulated_time_s")?, 4),
            fixed(Some(num(&s, &path, "wall_time_s")?), 1),
            sci(Some(num(&s, &path, "particle_steps_per_s")?), 2),
            match scheme {
                Some(_) => "-".into(),
                None => fixed(Some(num(&s, &path, "ppe_iterations_mean")?), 1),
            },
            e("u_centerline_linf"),
            e("u_centerline_l2"),
            e("v_centerline_linf"),
            e("v_centerline_l2"),
            format!("{}", num(&s, &path, "wall_crossings")?),
        ]);
    }
    if densities.iter().any(Option::is_some) {
        md.head.push("max abs(rho / rho0 - 1)");
        for (row, d) in md.rows.iter_mut().zip(&densities) {
            row.push(sci(*d, 2));
        }
    }
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&commands, "", &hw) + "\n" + &md.render())
}

/// An exact solution's convergence sweep (`tangent validate NAME`).
fn exact(src: &Source) -> Result<String> {
    let name = src
        .dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let case = src.cases.join(format!("{name}.toml"));
    let path = src.dir.join("convergence.json");
    let json = read_json(&path)?;
    let rows = json
        .as_array()
        .ok_or_else(|| anyhow!("{}: expected an array of rows", path.display()))?;
    let decay = rows
        .iter()
        .any(|r| opt(r, "decay_rate_error_rel").is_some());
    let mut head_row = vec![
        "N",
        "particles",
        "backend",
        "steps",
        "wall (s)",
        "L-inf rel",
        "order",
        "L2 rel",
        "order",
    ];
    if decay {
        head_row.push("decay-rate error");
    }
    let mut md = Md::new(&head_row);
    let mut hosts = Vec::new();
    let mut resolutions = Vec::new();
    let mut solvers: Vec<Option<String>> = Vec::new();
    let mut schemes: Vec<Option<String>> = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let row = |key: &str| num(r, &path, key).with_context(|| format!("row {}", k + 1));
        let n = row("spacings")? as u32;
        let expected = convergence::at_resolution(&case, n, &[])?.dx;
        let spacing = row("spacing_m")?;
        if (expected - spacing).abs() > 1e-12 * spacing {
            bail!(
                "{}: row {}: spacing {spacing} m is not that of {n} spacings across {}",
                path.display(),
                k + 1,
                case.display()
            );
        }
        resolutions.push(n);
        let run = src.dir.join(format!("n{n}"));
        let summary = match run.join("summary.json") {
            p if p.is_file() => Some(read_json(&p)?),
            _ => None,
        };
        hosts.push(host_of(summary.as_ref(), &run, &src.dir)?);
        let scheme = summary.as_ref().and_then(scheme_flag);
        solvers.push(match scheme {
            Some(_) => None,
            None => summary.as_ref().and_then(preconditioner_flag),
        });
        schemes.push(scheme);
        let mut cells = vec![
            n.to_string(),
            format!("{}", row("particles")?),
            r["backend"].as_str().unwrap_or("-").to_string(),
            format!("{}", row("steps")?),
            fixed(Some(row("wall_time_s")?), 1),
            sci(Some(row("velocity_linf_rel")?), 2),
            fixed(opt(r, "order_linf"), 2),
            sci(Some(row("velocity_l2_rel")?), 2),
            fixed(opt(r, "order_l2"), 2),
        ];
        if decay {
            cells.push(match opt(r, "decay_rate_error_rel") {
                Some(x) => format!("{} %", sig(100.0 * x, 2)),
                None => "-".into(),
            });
        }
        md.rows.push(cells);
    }
    let flags = if resolutions == [10, 20, 40] {
        String::new()
    } else {
        format!(" --resolutions {}", list(&resolutions))
    };
    let mut flags = flags;
    match solvers.first() {
        Some(first) if solvers.iter().any(|f| f != first) => {
            bail!(
                "{}: its runs used more than one preconditioner",
                path.display()
            )
        }
        Some(Some(f)) => flags += &format!(" {f}"),
        _ => {}
    }
    match schemes.first() {
        Some(first) if schemes.iter().any(|f| f != first) => {
            bail!("{}: its runs used more than one scheme", path.display())
        }
        Some(Some(f)) => flags += &format!(" {f}"),
        _ => {}
    }
    let command = format!(
        "tangent validate {name}{flags} --set output.vtk=false --out {}",
        src.shown
    );
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&[command], "", &hw) + "\n" + &md.render())
}

/// The hard cases under MBT and the rival wall treatments (`tangent validate stability`):
/// stability.json where there is one, else stability.csv; each run's summary.json under
/// `<case>/<treatment>/` gives the spacing it ran at.
fn stability(src: &Source) -> Result<String> {
    let json = src.dir.join("stability.json");
    let (rows, path) = if json.is_file() {
        let v = read_json(&json)?;
        let rows = v
            .as_array()
            .ok_or_else(|| anyhow!("{}: expected an array of rows", json.display()))?
            .clone();
        (rows, json)
    } else {
        let csv = src.dir.join("stability.csv");
        (read_csv(&csv)?, csv)
    };
    let mut md = Md::new(&[
        "case",
        "treatment",
        "steps survived",
        "max div error",
        "rms div error",
        "wall crossings",
        "min spacing / dx",
        "min wall distance / dx",
        "Ghia u L-inf",
        "wall (s)",
    ]);
    let mut hosts = Vec::new();
    let mut cases: Vec<HardCase> = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let field = |key: &str| text(r, &path, key).with_context(|| format!("row {}", k + 1));
        let value = |key: &str| num(r, &path, key).with_context(|| format!("row {}", k + 1));
        let case = field("case")?.to_string();
        let treatment = field("treatment")?.to_string();
        let status = field("status")?.to_string();
        let steps = value("steps")? as u64;
        let run = src.dir.join(&case).join(&treatment);
        let summary_path = run.join("summary.json");
        let summary = read_json(&summary_path)?;
        let case_file = src.cases.join(format!("{case}.toml"));
        let flag = resolution_flag(
            &case_file,
            &[format!("sph.wall_treatment=\"{treatment}\"")],
            &summary,
            &summary_path,
        )?
        .map(ResolutionFlag::set);
        // The preconditioner travels with the resolution: both are the case's flags.
        let flag = match (flag, preconditioner_flag(&summary)) {
            (Some(a), Some(b)) => Some(format!("{a} {b}")),
            (a, b) => a.or(b),
        };
        let max_steps = (status == "max-steps").then_some(steps);
        match cases.iter_mut().find(|c| c.case == case) {
            Some(c) => {
                if c.resolution != flag {
                    bail!(
                        "{}: case `{case}` ran at more than one resolution",
                        path.display()
                    );
                }
                c.treatments.push(treatment.clone());
                match (c.max_steps, max_steps) {
                    (Some(a), Some(b)) if a != b => bail!(
                        "{}: case `{case}` stopped at {a} and at {b} steps",
                        path.display()
                    ),
                    (None, Some(b)) => c.max_steps = Some(b),
                    _ => {}
                }
            }
            None => cases.push(HardCase {
                case: case.clone(),
                treatments: vec![treatment.clone()],
                resolution: flag,
                max_steps,
            }),
        }
        hosts.push(host_of(Some(&summary), &run, &src.dir)?);
        let survived = if status == "failed" {
            format!("{steps} (failed)")
        } else {
            steps.to_string()
        };
        md.rows.push(vec![
            case,
            treatment,
            survived,
            fixed(opt(r, "max_divergence_error"), 3),
            fixed(opt(r, "rms_divergence_error"), 4),
            format!("{}", value("wall_crossings")?),
            fixed(opt(r, "min_spacing_over_dx"), 3),
            fixed(opt(r, "min_wall_distance_over_dx"), 3),
            fixed(opt(r, "ghia_u_linf"), 3),
            fixed(opt(r, "wall_time_s"), 0),
        ]);
    }
    // Cases that share their flags share a command.
    let all: Vec<&str> = TREATMENTS.iter().map(|t| t.name()).collect();
    let mut groups: Vec<(Vec<String>, String)> = Vec::new();
    for HardCase {
        case,
        treatments,
        resolution: flag,
        max_steps,
    } in &cases
    {
        let mut flags = String::new();
        if treatments
            .iter()
            .map(String::as_str)
            .ne(all.iter().copied())
        {
            flags += &format!(" --treatments {}", list(treatments));
        }
        if let Some(f) = flag {
            flags += &format!(" {f}");
        }
        if let Some(m) = max_steps {
            flags += &format!(" --max-steps {m}");
        }
        match groups.iter_mut().find(|g| g.1 == flags) {
            Some(g) => g.0.push(case.clone()),
            None => groups.push((vec![case.clone()], flags)),
        }
    }
    let commands: Vec<String> = groups
        .iter()
        .map(|(cases, flags)| {
            format!(
                "tangent validate stability --cases {}{flags} --set output.vtk=false --out {}",
                list(cases),
                src.shown
            )
        })
        .collect();
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&commands, "", &hw) + "\n" + &md.render())
}

/// One hard case's command flags, from its rows.
struct HardCase {
    case: String,
    treatments: Vec<String>,
    /// `--set resolution...`, where it ran at another resolution than its case file's.
    resolution: Option<String>,
    /// `--max-steps`, where its runs were stopped after a number of steps.
    max_steps: Option<u64>,
}

/// A CSV table with a `#` comment first and a header line, as rows keyed by the header;
/// numbers become numbers and empty cells null.
fn read_csv(path: &Path) -> Result<Vec<Value>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read it", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| anyhow!("{}: no header line", path.display()))?;
    let keys: Vec<&str> = header.split(',').collect();
    lines
        .map(|(k, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != keys.len() {
                bail!(
                    "{}:{}: {} cells, the header has {}",
                    path.display(),
                    k + 1,
                    cells.len(),
                    keys.len()
                );
            }
            let row = keys
                .iter()
                .zip(cells)
                .map(|(key, cell)| {
                    let v = match cell.parse::<f64>() {
                        _ if cell.is_empty() => Value::Null,
                        Ok(x) if x.is_finite() => Value::from(x),
                        Ok(_) => Value::Null,
                        Err(_) => Value::from(cell),
                    };
                    (key.to_string(), v)
                })
                .collect();
            Ok(Value::Object(row))
        })
        .collect()
}

/// How the runs of a cylinder sweep were made, beyond the resolution and the preconditioner
/// (which the summaries record, or leave to Jacobi's).
struct CylinderRuns {
    /// `--case` where the cases are not cases/cylinder-re<N>.toml.
    case_dir: Option<&'static str>,
    /// The flags of the Reynolds numbers that ran with more than the resolution's.
    flags: &'static [(u32, &'static str)],
    /// The flags each run was resumed with to its end (`tangent run --resume`), if any.
    resumed_with: Option<&'static str>,
}

fn cylinder_135(src: &Source) -> Result<String> {
    let runs = CylinderRuns {
        case_dir: None,
        flags: &[
            (40, "--set solver.preconditioner=two-level"),
            (50, "--set solver.preconditioner=two-level"),
        ],
        resumed_with: None,
    };
    cylinder_table(src, &runs)
}

fn cylinder_201(src: &Source) -> Result<String> {
    const TWO_LEVEL: &str = "--set solver.preconditioner=two-level";
    let runs = CylinderRuns {
        case_dir: None,
        flags: &[
            (10, TWO_LEVEL),
            (20, TWO_LEVEL),
            (30, TWO_LEVEL),
            (40, TWO_LEVEL),
            (50, TWO_LEVEL),
        ],
        resumed_with: None,
    };
    cylinder_table(src, &runs)
}

/// One row of a cylinder table, read and checked against the command that makes it.
struct CylinderRun {
    folder: String,
    re: Option<u32>,
    row: CylinderRow,
    summary: Value,
    scene: Scene,
    resolution: Option<ResolutionFlag>,
    /// Every flag of its `tangent validate cylinder` beyond `--reynolds`.
    flags: String,
    host: Option<HostSummary>,
}

/// The runs of a `tangent validate cylinder` folder: its `re<N>` folders, then any other
/// run folder in it (compared with the case of the number its name starts with).
fn cylinder_runs(
    src_dir: &Path,
    table_dir: &Path,
    cases: &Path,
    how: &CylinderRuns,
) -> Result<Vec<CylinderRun>> {
    let RunFolders {
        numbered: sweep,
        others,
    } = numbered(src_dir, "re")?;
    let others = others.into_iter().map(|(name, dir)| {
        let re: Option<u32> = name
            .strip_prefix("re")
            .map(|r| {
                r.chars()
                    .take_while(char::is_ascii_digit)
                    .collect::<String>()
            })
            .and_then(|d| d.parse().ok());
        (name, re, dir, false)
    });
    let all = sweep
        .into_iter()
        .map(|(n, dir)| (format!("re{n}"), Some(n), dir, true))
        .chain(others);
    let mut runs = Vec::new();
    for (folder, re, dir, in_sweep) in all {
        let path = dir.join("summary.json");
        let summary = read_json(&path)?;
        let Some(number) = re else {
            bail!(
                "{}: not named re<N> after its Reynolds number",
                dir.display()
            );
        };
        let case = cases
            .join(how.case_dir.unwrap_or(""))
            .join(format!("cylinder-re{number}.toml"));
        let mut extra = how
            .flags
            .iter()
            .find(|f| f.0 == number)
            .map_or(String::new(), |f| f.1.to_string());
        if !extra.contains("solver.preconditioner")
            && let Some(f) = preconditioner_flag(&summary)
        {
            extra = [extra.as_str(), f.as_str()].join(" ").trim().to_string();
        }
        let extra = extra.as_str();
        let mut overrides = overrides_of(extra);
        let resolution = resolution_flag(&case, &overrides, &summary, &path)?;
        let mut flags = String::new();
        if let Some(r) = resolution {
            flags += &format!(" {}", r.set());
            overrides.push(r.overrides());
        }
        if !extra.is_empty() {
            flags += &format!(" {extra}");
        }
        let scene = Scene::load(&case, &overrides)?;
        let row = CylinderRow::from_summary(&summary, number as f64)
            .ok_or_else(|| anyhow!("{}: not a finished cylinder run", path.display()))?;
        let host = host_of(Some(&summary), &dir, table_dir)?;
        runs.push(CylinderRun {
            folder,
            re: in_sweep.then_some(number),
            row,
            summary,
            scene,
            resolution,
            flags,
            host,
        });
    }
    Ok(runs)
}

/// The cylinder's diameter over the spacing and over the channel's height.
fn cylinder_ratios(scene: &Scene) -> (f64, f64) {
    match scene.reference {
        Some(Reference::Cylinder { diameter, .. }) => {
            (diameter / scene.dx, diameter / scene.domain.size().y)
        }
        _ => (f64::NAN, f64::NAN),
    }
}

fn literature(values: &[(f64, String)]) -> String {
    let lo = values.iter().map(|v| v.0).fold(f64::INFINITY, f64::min);
    let hi = values.iter().map(|v| v.0).fold(f64::NEG_INFINITY, f64::max);
    match values.len() {
        0 => "-".into(),
        _ if lo == hi => format!("{lo}"),
        _ => format!("{lo} - {hi}"),
    }
}

/// The cells every cylinder table shares, from L/D on.
fn cylinder_cells(run: &CylinderRun) -> Vec<String> {
    let s = &run.summary;
    let r = &run.row;
    let windowed = at(s, "cylinder.drag_window_s").is_some_and(|w| !w.is_null());
    let u = opt(s, "cylinder.mean_velocity").unwrap_or(f64::NAN);
    let d = match run.scene.reference {
        Some(Reference::Cylinder { diameter, .. }) => diameter,
        _ => f64::NAN,
    };
    let time = opt(s, "simulated_time_s").unwrap_or(f64::NAN);
    vec![
        format!("{:.3}", r.wake_length_over_d),
        literature(&r.wake_length_literature),
        fixed(windowed.then_some(r.drag_coefficient), 3),
        fixed(opt(s, "cylinder.drag_coefficient_shifting"), 3),
        format!("{:.3}", r.drag_coefficient_last_step),
        format!("{:.3}", r.drag_coefficient_surface),
        literature(&r.drag_coefficient_literature),
        format!("{:.3}", r.approach_velocity_over_u),
        fixed(opt(s, "cylinder.wake_cross_flow_over_u"), 3),
        r.steps.to_string(),
        fixed(Some(time * u / d), 0),
        fixed(opt(s, "ppe_iterations_mean"), 1),
        fixed(Some(r.wall_time_s), 0),
        r.status.clone(),
    ]
}

const CYLINDER_COLUMNS: [&str; 14] = [
    "L/D",
    "literature L/D",
    "C_D (window)",
    "C_D (shifting)",
    "C_D (last step)",
    "C_D (surface)",
    "literature C_D",
    "u ahead / U",
    "wake cross-flow / U",
    "steps",
    "t U / D",
    "PCG mean",
    "wall (s)",
    "status",
];

/// The sweep's commands: one `tangent validate cylinder` per set of flags, the resumed legs,
/// and the `--reuse` that rebuilds the folder's tables from the runs.
fn cylinder_commands(runs: &[CylinderRun], how: &CylinderRuns, shown: &str) -> Vec<String> {
    let case = how.case_dir.map_or(String::new(), |d| {
        let first = runs.iter().find_map(|r| r.re).unwrap_or(0);
        format!(" --case cases/{d}/cylinder-re{first}.toml")
    });
    let mut groups: Vec<(Vec<u32>, &str)> = Vec::new();
    for r in runs {
        let Some(re) = r.re else { continue };
        match groups.iter_mut().find(|g| g.1 == r.flags) {
            Some(g) => g.0.push(re),
            None => groups.push((vec![re], &r.flags)),
        }
    }
    let mut commands: Vec<String> = groups
        .iter()
        .map(|(res, flags)| {
            format!(
                "tangent validate cylinder{case} --reynolds {}{flags} --set output.vtk=false --out {shown}",
                list(res)
            )
        })
        .collect();
    if let Some(resumed) = how.resumed_with {
        for r in runs.iter().filter(|r| r.re.is_some()) {
            commands.push(format!(
                "tangent run --resume {shown}/{} {resumed}",
                r.folder
            ));
        }
    }
    let all: Vec<u32> = runs.iter().filter_map(|r| r.re).collect();
    let resolution = runs
        .iter()
        .find(|r| r.re.is_some())
        .and_then(|r| r.resolution)
        .map_or(String::new(), |f| format!(" {}", f.set()));
    commands.push(format!(
        "tangent validate cylinder{case} --reuse --reynolds {}{resolution} --out {shown}",
        list(&all)
    ));
    commands
}

fn cylinder_table(src: &Source, how: &CylinderRuns) -> Result<String> {
    let runs = cylinder_runs(&src.dir, &src.dir, src.cases, how)?;
    if runs.is_empty() {
        return Ok(format!(
            "Not measured: {} holds no re<N> run folder.\n",
            src.shown
        ));
    }
    let mut head_row = vec!["run", "Re_D", "D / dx", "particles", "preconditioner"];
    head_row.extend(CYLINDER_COLUMNS);
    let mut md = Md::new(&head_row);
    for r in &runs {
        let (d_dx, _) = cylinder_ratios(&r.scene);
        let mut cells = vec![
            r.folder.clone(),
            format!("{:.2}", r.row.re_d),
            format!("{d_dx:.1}"),
            r.row.particles.to_string(),
            r.scene.preconditioner.name().to_string(),
        ];
        cells.extend(cylinder_cells(r));
        md.rows.push(cells);
    }
    let outside: Vec<String> = runs
        .iter()
        .filter(|r| r.re.is_none())
        .map(|r| format!("`{}`", r.folder))
        .collect();
    let notes = if outside.is_empty() {
        String::new()
    } else {
        format!(
            "Not made by these commands: {} (see the text).\n",
            outside.join(", ")
        )
    };
    let hosts: Vec<Option<HostSummary>> = runs.iter().map(|r| r.host.clone()).collect();
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&cylinder_commands(&runs, how, &src.shown), &notes, &hw) + "\n" + &md.render())
}

/// The seed's comparison (`tangent validate schemes`): its `isph` and `wcsph` run folders,
/// both of cylinder-re30 at one spacing.
fn schemes(src: &Source) -> Result<String> {
    use crate::sweep::schemes::{SCHEMES, SchemeRow, TABLE_HEAD};
    let case = src.cases.join("cylinder-re30.toml");
    let mut md = Md::new(&TABLE_HEAD);
    let mut hosts = Vec::new();
    let mut flags: Option<Option<ResolutionFlag>> = None;
    for scheme in SCHEMES {
        let dir = src.dir.join(scheme.name());
        let path = dir.join("summary.json");
        if !path.is_file() {
            return Ok(format!(
                "Not measured: {} holds no {} run.\n",
                src.shown,
                scheme.name()
            ));
        }
        let s = read_json(&path)?;
        let set = format!("sph.scheme=\"{}\"", scheme.name());
        let flag = resolution_flag(&case, &[set], &s, &path)?;
        if flags.is_some_and(|f| f != flag) {
            bail!(
                "{}: its spacing is not that of the {} run",
                path.display(),
                SCHEMES[0].name()
            );
        }
        flags = Some(flag);
        let row = SchemeRow::from_summary(&s).ok_or_else(|| {
            anyhow!(
                "{}: not a finished run with particle_quality",
                path.display()
            )
        })?;
        md.rows.push(row.cells().to_vec());
        hosts.push(host_of(Some(&s), &dir, &src.dir)?);
    }
    let resolution = match flags.flatten() {
        Some(ResolutionFlag::Particles(n)) => format!(" --resolution {n}"),
        Some(f) => format!(" {}", f.set()),
        None => String::new(),
    };
    let command = format!(
        "tangent validate schemes{resolution} --set output.vtk=false --out {}",
        src.shown
    );
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&[command], "", &hw) + "\n" + &md.render())
}

/// The dam break at each resolution of a `tangent validate dam-break --resolutions` folder
/// (its `across-N` runs, in increasing N).
fn dam_break(src: &Source) -> Result<String> {
    use crate::sweep::dam_break::{COLUMNS, DamBreakRow};
    let case = src.cases.join("dam-break.toml");
    let Some(crate::scene::Reference::DamBreak { width, .. }) = Scene::load(&case, &[])?.reference
    else {
        bail!("{}: not a dam break", case.display());
    };
    let mut runs: Vec<(u32, std::path::PathBuf)> = std::fs::read_dir(&src.dir)
        .with_context(|| format!("{}: cannot list it", src.dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let n = name.strip_prefix("across-")?.parse().ok()?;
            Some((n, e.path()))
        })
        .collect();
    runs.sort();
    if runs.is_empty() {
        return Ok(format!(
            "Not measured: {} holds no across-N run.\n",
            src.shown
        ));
    }
    let mut md = Md::new(&COLUMNS);
    let mut hosts = Vec::new();
    let mut on_gpu = true;
    for (_, dir) in &runs {
        let path = dir.join("summary.json");
        let s = read_json(&path)?;
        let row = DamBreakRow::from_summary(&s, dir, width)
            .ok_or_else(|| anyhow!("{}: not a dam-break run", path.display()))?;
        md.rows.push(row.cells());
        hosts.push(host_of(Some(&s), dir, &src.dir)?);
        on_gpu &= s["backend"].as_str().is_some_and(|b| b.starts_with("gpu"));
    }
    let across: Vec<String> = runs.iter().map(|(n, _)| n.to_string()).collect();
    let command = format!(
        "tangent validate dam-break --resolutions {}{} --set output.vtk=false --out {}",
        across.join(","),
        if on_gpu { " --backend gpu" } else { "" },
        src.shown
    );
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&[command], "", &hw) + "\n" + &md.render())
}

/// SPHERIC Test 6: every `tangent validate moving-square` folder under the table's folder
/// (named by its Reynolds numbers and resolution), a row per Reynolds number, with the
/// command that made the folder (and, for a run stopped at its checkpoint, the one that
/// went on from it).
fn moving_square(src: &Source) -> Result<String> {
    const COLUMNS: [&str; 18] = [
        "Re",
        "D / dx",
        "kernel",
        "h / dx",
        "tensile correction",
        "particles",
        "backend",
        "mean \\|C_D - C_D,ref\\| / C_D,ref, 2-8 s",
        "C_D,p peak",
        "reference",
        "mean C_D,p, 2-8 s",
        "reference",
        "mean C_D,v, 2-8 s",
        "reference",
        "closest pair / dx",
        "steps",
        "wall crossings",
        "wall (s)",
    ];
    let mut folders: Vec<(String, PathBuf)> = std::fs::read_dir(&src.dir)
        .with_context(|| format!("{}: cannot list it", src.dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("moving_square.csv").is_file())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
        .collect();
    folders.sort();
    if folders.is_empty() {
        return Ok(format!(
            "Not measured: {} holds no `tangent validate moving-square` folder.\n",
            src.shown
        ));
    }
    let mut md = Md::new(&COLUMNS);
    let (mut commands, mut hosts) = (Vec::new(), Vec::new());
    for (name, dir) in &folders {
        let rows = read_csv(&dir.join("moving_square.csv"))?;
        let (mut reynolds, mut flags, mut resumed) = (Vec::new(), None, false);
        for row in &rows {
            let path = dir.join("moving_square.csv");
            let re = num(row, &path, "reynolds")? as u32;
            let run = dir.join(format!("re{re}"));
            let summary_path = run.join("summary.json");
            let summary = read_json(&summary_path)?;
            let case = src.cases.join(format!("moving-square-re{re}.toml"));
            let resolution = resolution_flag(&case, &[], &summary, &summary_path)?;
            let scene = Scene::load(&case, &[])?;
            let spacing = num(&summary, &summary_path, "spacing_m")?;
            let kernel = text(&summary, &summary_path, "kernel")?;
            let h_over_dx = num(&summary, &summary_path, "smoothing_length_m")? / spacing;
            // Summaries written before the correction existed ran without it.
            let tensile = summary["shifting_tensile_correction"]
                .as_f64()
                .unwrap_or(0.0);
            let gpu = summary["backend"]
                .as_str()
                .is_some_and(|b| b.starts_with("gpu"));
            let these = format!(
                "{}{}{}",
                resolution
                    .map(|r| format!(" {}", r.set()))
                    .unwrap_or_default(),
                sph_flags(&scene, kernel, h_over_dx, tensile),
                if gpu { " --backend gpu" } else { "" }
            );
            if flags.as_ref().is_some_and(|f| *f != these) {
                bail!(
                    "{}: its runs differ in resolution, kernel, smoothing length, tensile correction or backend",
                    dir.display()
                );
            }
            flags = Some(these);
            resumed |= summary["resumed"].as_bool() == Some(true);
            reynolds.push(re);
            let cell = |key: &str, digits: usize| -> Result<String> {
                Ok(fixed(Some(num(row, &path, key)?), digits))
            };
            md.rows.push(vec![
                re.to_string(),
                format!("{:.0}", scene.length_scale / spacing),
                kernel.to_string(),
                sig(h_over_dx, 3),
                tensile.to_string(),
                format!("{:.0}", num(&summary, &summary_path, "particles")?),
                backend_of(&summary),
                cell("drag_error_2_to_8", 3)?,
                cell("pressure_peak", 3)?,
                cell("pressure_peak_reference", 3)?,
                cell("pressure_mean_2_to_8", 3)?,
                cell("pressure_mean_2_to_8_reference", 3)?,
                cell("viscous_mean_2_to_8", 3)?,
                cell("viscous_mean_2_to_8_reference", 3)?,
                fixed(summary["diagnostics"]["min_spacing_over_dx"].as_f64(), 3),
                format!("{:.0}", num(&summary, &summary_path, "steps")?),
                format!("{:.0}", num(&summary, &summary_path, "wall_crossings")?),
                fixed(Some(num(&summary, &summary_path, "wall_time_s")?), 0),
            ]);
            hosts.push(host_of(Some(&summary), &run, &src.dir)?);
        }
        let command = format!(
            "tangent validate moving-square --reynolds {}{} --out {}/{name}",
            list(&reynolds),
            flags.unwrap_or_default(),
            src.shown
        );
        let again = resumed.then(|| format!("{command} --reuse"));
        commands.push(command);
        commands.extend(again);
    }
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    let notes = match commands.iter().any(|c| c.ends_with("--reuse")) {
        true => {
            "Where a command is followed by itself with `--reuse`, its run stopped at its \
             checkpoint (a `--max-wall-time` limit or a stop request) and the second went on \
             from it: a resumed run is the uninterrupted one \
             (`resumed_runs_match_uninterrupted_runs`).\n"
        }
        false => "",
    };
    Ok(head(&commands, notes, &hw) + "\n" + &md.render())
}

/// The blockage check: the same cylinder in the seed's channel (`narrow`) and in one twice
/// as wide (`wide`), each a `tangent validate cylinder` folder, run on to its end.
fn blockage(src: &Source) -> Result<String> {
    let resumed = "--set time.steady_tolerance=1e-4 --set solver.preconditioner=two-level";
    let channels: [(&str, CylinderRuns); 2] = [
        (
            "narrow",
            CylinderRuns {
                case_dir: None,
                flags: &[],
                resumed_with: Some(resumed),
            },
        ),
        (
            "wide",
            CylinderRuns {
                case_dir: Some("cylinder-wide"),
                flags: &[],
                resumed_with: Some(resumed),
            },
        ),
    ];
    let mut present: Vec<String> = std::fs::read_dir(&src.dir)
        .with_context(|| format!("{}: cannot list it", src.dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    if let Some(unknown) = present
        .iter()
        .find(|p| channels.iter().all(|c| c.0 != p.as_str()))
    {
        bail!(
            "{}/{unknown}: no channel of that name in the blockage table of src/report.rs (narrow, wide)",
            src.dir.display()
        );
    }
    let mut head_row = vec!["channel", "D / H", "Re_D", "D / dx", "particles"];
    head_row.extend(CYLINDER_COLUMNS);
    let mut md = Md::new(&head_row);
    let mut commands = Vec::new();
    let mut hosts = Vec::new();
    let mut missing = Vec::new();
    for (channel, how) in &channels {
        let dir = src.dir.join(channel);
        if !dir.is_dir() {
            missing.push(format!("{}/{channel}", src.shown));
            continue;
        }
        let shown = format!("{}/{channel}", src.shown);
        let runs = cylinder_runs(&dir, &src.dir, src.cases, how)?;
        commands.extend(cylinder_commands(&runs, how, &shown));
        for r in &runs {
            let (d_dx, d_h) = cylinder_ratios(&r.scene);
            let mut cells = vec![
                channel.to_string(),
                format!("1/{:.0}", 1.0 / d_h),
                format!("{:.2}", r.row.re_d),
                format!("{d_dx:.1}"),
                r.row.particles.to_string(),
            ];
            cells.extend(cylinder_cells(r));
            md.rows.push(cells);
            hosts.push(r.host.clone());
        }
    }
    let notes = if missing.is_empty() {
        String::new()
    } else {
        format!("Not measured: {} absent.\n", missing.join(", "))
    };
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&commands, &notes, &hw) + "\n" + &md.render())
}

/// The warm-up steps of the bench rows that do not record theirs.
const BENCH_WARMUP_UNRECORDED: u64 = 3;

/// `tangent bench`: a folder's bench.json (results/bench, results/bench-gpu).
fn bench(src: &Source) -> Result<String> {
    let path = src.dir.join("bench.json");
    let json = read_json(&path)?;
    let rows = json
        .as_array()
        .ok_or_else(|| anyhow!("{}: expected an array of rows", path.display()))?;
    let staged = rows
        .iter()
        .any(|r| r["stage_ms"].as_array().is_some_and(|s| !s.is_empty()));
    let mut head_row = vec![
        "backend",
        "preconditioner",
        "particles",
        "timed steps",
        "step (ms)",
        "particle-steps/s",
        "PCG iterations per step",
    ];
    if staged {
        head_row.push("device time per stage");
    }
    let mut md = Md::new(&head_row);
    let (mut backends, mut preconditioners, mut particles) = (Vec::new(), Vec::new(), Vec::new());
    let (mut steps, mut warmup) = (Vec::new(), Vec::new());
    let mut hosts = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let value = |key: &str| num(r, &path, key).with_context(|| format!("row {}", k + 1));
        let backend = text(r, &path, "backend").with_context(|| format!("row {}", k + 1))?;
        let preconditioner =
            text(r, &path, "preconditioner").with_context(|| format!("row {}", k + 1))?;
        let kind = if backend == "cpu" { "cpu" } else { "gpu" };
        let n = value("particles")? as u64;
        for (seen, v) in [
            (&mut backends, kind.to_string()),
            (&mut preconditioners, preconditioner.to_string()),
            (&mut particles, n.to_string()),
            (&mut steps, format!("{}", value("steps")?)),
            (
                &mut warmup,
                opt(r, "warmup").map_or(BENCH_WARMUP_UNRECORDED.to_string(), |w| w.to_string()),
            ),
        ] {
            if !seen.contains(&v) {
                seen.push(v);
            }
        }
        hosts.push(host_of(Some(r), &src.dir, &src.dir)?);
        let mut cells = vec![
            backend.to_string(),
            preconditioner.to_string(),
            n.to_string(),
            format!("{}", value("steps")?),
            sig(value("median_step_ms")?, 3),
            sci(Some(value("particle_steps_per_s")?), 2),
            fixed(Some(value("pcg_iterations_per_step")?), 1),
        ];
        if staged {
            cells.push(stage_shares(&r["stage_ms"]));
        }
        md.rows.push(cells);
    }
    for (what, values) in [("--steps", &steps), ("--warmup", &warmup)] {
        if values.len() > 1 {
            bail!(
                "{}: the rows were timed with more than one {what} ({}); one command cannot make them",
                path.display(),
                values.join(", ")
            );
        }
    }
    let command = format!(
        "tangent bench --backends {} --preconditioners {} --particles {} --steps {} --warmup {} --out {}",
        list(&backends),
        list(&preconditioners),
        list(&particles),
        list(&steps),
        list(&warmup),
        src.shown
    );
    let (hw, column) = hardware(&hosts);
    if let Some(c) = column {
        md.prepend("host", c);
    }
    Ok(head(&[command], "", &hw) + "\n" + &md.render() + &bench_fit(rows, &path)?)
}

/// `tangent study`: a folder's study.json, each row's numbers read again from its point's
/// summary.json, and the folder's cost_accuracy.png.
fn study(src: &Source) -> Result<String> {
    let path = src.dir.join("study.json");
    let mut record = crate::study::StudyRecord::read(&path).map_err(|e| anyhow!(e))?;
    let summaries = crate::study::reread(&mut record, &src.dir).map_err(|e| anyhow!(e))?;
    let mut hosts = Vec::new();
    for (row, summary) in record.rows.iter().zip(&summaries) {
        if let Some(s) = summary {
            hosts.push(host_of(Some(s), &src.dir.join(&row.point), &src.dir)?);
        }
    }
    let (hw, column) = hardware(&hosts);
    let mut table = crate::study::markdown_table(&record);
    if let Some(column) = column {
        // One cell a row that ran; the rows that did not run name no machine.
        let mut tags = column.into_iter();
        let cells: Vec<String> = summaries
            .iter()
            .map(|s| match s {
                Some(_) => tags.next().unwrap_or_default(),
                None => "-".into(),
            })
            .collect();
        table = table
            .lines()
            .enumerate()
            .map(|(k, line)| match k {
                0 => format!("| host {line}\n"),
                1 => format!("|---{line}\n"),
                _ => format!("| {} {line}\n", cells[k - 2]),
            })
            .collect();
    }
    let mut backends: Vec<&str> = record
        .rows
        .iter()
        .filter_map(|r| r.backend.as_deref())
        .collect();
    backends.sort_unstable();
    backends.dedup();
    let flag = match backends.as_slice() {
        [] | ["cpu"] => String::new(),
        [b] => format!(" --backend {b}"),
        many => bail!(
            "{}: the points ran on more than one backend ({}); one command cannot make them",
            path.display(),
            many.join(", ")
        ),
    };
    let command = format!(
        "tangent study {}{flag} --out {}",
        record.study_file, src.shown
    );
    let notes = format!(
        "Error: {}. Pareto: no other point is as fast and as accurate, and better in one of the two.\n",
        crate::study::error_meaning(&record)
    );
    Ok(head(&[command], &notes, &hw)
        + "\n"
        + &table
        + &format!(
            "\n![{}: error against wall time](../{}/cost_accuracy.png)\n",
            record.name, src.shown
        ))
}

/// The power laws in N of each (backend, preconditioner) with two rows or more, as
/// `tangent bench` fits them for fit.json; empty where no series has two.
fn bench_fit(rows: &[Value], path: &Path) -> Result<String> {
    struct Series<'a> {
        backend: &'a str,
        preconditioner: &'a str,
        /// (N, step ms, PCG iterations per step).
        points: Vec<(f64, f64, f64)>,
    }
    let mut series: Vec<Series> = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        let value = |key: &str| num(r, path, key).with_context(|| format!("row {}", k + 1));
        let backend = text(r, path, "backend").with_context(|| format!("row {}", k + 1))?;
        let preconditioner =
            text(r, path, "preconditioner").with_context(|| format!("row {}", k + 1))?;
        let point = (
            value("particles")?,
            value("median_step_ms")?,
            value("pcg_iterations_per_step")?,
        );
        match series
            .iter_mut()
            .find(|s| s.backend == backend && s.preconditioner == preconditioner)
        {
            Some(s) => s.points.push(point),
            None => series.push(Series {
                backend,
                preconditioner,
                points: vec![point],
            }),
        }
    }
    let mut md = Md::new(&[
        "backend",
        "preconditioner",
        "points",
        "step time",
        "PCG iterations per step",
    ]);
    for s in series.iter().filter(|s| s.points.len() >= 2) {
        let against_n = |y: fn(&(f64, f64, f64)) -> f64| {
            let p: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, y(p))).collect();
            crate::bench::exponent_text(crate::bench::power_law_exponent(&p))
        };
        md.rows.push(vec![
            s.backend.to_string(),
            s.preconditioner.to_string(),
            s.points.len().to_string(),
            against_n(|p| p.1),
            against_n(|p| p.2),
        ]);
    }
    if md.rows.is_empty() {
        return Ok(String::new());
    }
    Ok(format!(
        "\nThe exponents b of step time and PCG iterations ~ N^b, fitted as `tangent bench` fits them for fit.json:\n\n{}",
        md.render()
    ))
}

/// `name ms (share %)` for each stage of a bench row's `stage_ms`, largest first.
fn stage_shares(stages: &Value) -> String {
    let mut stages: Vec<(String, f64)> = stages
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| Some((s.get(0)?.as_str()?.to_string(), s.get(1)?.as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    if stages.is_empty() {
        return "-".into();
    }
    let total: f64 = stages
        .iter()
        .map(|s| s.1)
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    stages.sort_by(|a, b| b.1.total_cmp(&a.1));
    stages
        .iter()
        .map(|(name, ms)| format!("{name} {} ms ({:.0} %)", sig(*ms, 3), 100.0 * ms / total))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(marker: &'static str, text: &str) -> Block {
        Block {
            marker,
            doc: VALIDATION,
            text: text.into(),
        }
    }

    #[test]
    fn splicing_replaces_only_the_text_between_the_markers() {
        let doc = "# Title\nprose\n<!-- report: a -->\nold\n<!-- /report -->\nmore prose\n";
        let a = block("a", "new\n");
        let (out, changed) = splice(doc, Path::new("d.md"), &[&a]).unwrap();
        assert_eq!(
            out,
            "# Title\nprose\n<!-- report: a -->\nnew\n<!-- /report -->\nmore prose\n"
        );
        assert_eq!(changed, ["a"]);
        let (again, changed) = splice(&out, Path::new("d.md"), &[&a]).unwrap();
        assert_eq!(again, out);
        assert!(changed.is_empty());
    }

    #[test]
    fn bad_markers_are_refused_with_the_file_and_line() {
        let a = block("a", "x\n");
        let cases = [
            (
                "p\n<!-- report: b -->\n<!-- /report -->\n",
                "d.md:2: no table `b`",
            ),
            (
                "<!-- report: a -->\nx\n",
                "d.md:1: table `a` has no `<!-- /report -->`",
            ),
            (
                "p\n\n<!-- /report -->\n",
                "d.md:3: `<!-- /report -->` without",
            ),
            ("prose only\n", "d.md: no `<!-- report: a -->`"),
            (
                "<!-- report: a -->\n<!-- /report -->\n<!-- report: a -->\n<!-- /report -->\n",
                "d.md:3: table `a` is in this document twice",
            ),
        ];
        for (doc, message) in cases {
            let e = splice(doc, Path::new("d.md"), &[&a])
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(message), "{e:?} for {doc:?}");
        }
    }

    #[test]
    fn numbers_keep_their_significant_digits() {
        assert_eq!(sig(1100.0, 4), "1100");
        assert_eq!(sig(0.012345, 3), "0.0123");
        assert_eq!(sig(1.5e7, 2), "1.5e7");
        assert_eq!(sig(f64::NAN, 3), "-");
        assert_eq!(fixed(None, 2), "-");
        assert_eq!(sci(Some(142_000.0), 2), "1.42e5");
    }

    #[test]
    fn one_machine_is_named_once_and_several_are_numbered() {
        let h = |m: &str| {
            Some(HostSummary {
                cpu_model: m.into(),
                cpu_threads: 2,
                arch: "x86_64".into(),
                os: "linux".into(),
            })
        };
        let (line, column) = hardware(&[h("A"), h("A")]);
        assert_eq!(line, "Hardware: A, 2 CPU threads, x86_64, linux.\n");
        assert!(column.is_none());
        assert_eq!(hardware(&[None]).0, "Hardware not recorded.\n");
        let (line, column) = hardware(&[h("A"), None, h("A")]);
        assert_eq!(
            line,
            "Hardware: [1] A, 2 CPU threads, x86_64, linux; [2] hardware not recorded.\n"
        );
        assert_eq!(column.unwrap(), ["[1]", "[2]", "[1]"]);
    }

    #[test]
    fn an_absent_folder_is_a_line_not_a_table() {
        let root =
            std::env::temp_dir().join(format!("tangent-report-absent-{}", std::process::id()));
        let paths = Paths {
            results: root.join("results"),
            docs: root.join("docs"),
            cases: "cases".into(),
        };
        let blocks = render(&paths).unwrap();
        assert_eq!(blocks.len(), TABLES.len());
        let cavity = blocks.iter().find(|b| b.marker == "cavity-re100").unwrap();
        assert_eq!(cavity.text, "Not measured: results/cavity is absent.\n");
    }
}
