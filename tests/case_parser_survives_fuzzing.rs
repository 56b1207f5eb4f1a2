//! No mutation of a shipped case file makes loading panic: each is refused with a message
//! that names the file, a line and a key (no key only where the TOML syntax is broken or
//! the bytes are not UTF-8), or is accepted and survives one CPU step.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use tangent::Scene;
use tangent::cpu::CpuSolver;
use tangent::scene::keys;

const MUTANTS: usize = 5000;
/// The pressure solve's iteration cap for the one step of an accepted mutant.
const MAX_ITERATIONS: u32 = 50;
/// The fixed seed; `TANGENT_FUZZ_SEED=N` explores another sequence.
const SEED: u64 = 0x7a6e_6765_6e74_2d31;

fn seed() -> u64 {
    std::env::var("TANGENT_FUZZ_SEED")
        .ok()
        .map(|s| s.parse().expect("TANGENT_FUZZ_SEED is a whole number"))
        .unwrap_or(SEED)
}

/// SplitMix64: small, seeded, the same sequence on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const WRONG_TYPES: &[&str] = &[
    "\"text\"",
    "''",
    "true",
    "[]",
    "[1, 2, 3]",
    "[[0.0]]",
    "{ a = 1 }",
    "{}",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "",
    "=",
];
const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "5e-324",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "99999999999999999999",
    "1e400",
    "0x7fffffff",
];
const WORDS: &[&str] = &[
    "\"no-slip\"",
    "\"periodic\"",
    "\"circle\"",
    "\"polygon\"",
    "\"segment\"",
    "\"none\"",
    "\"two-level\"",
    "\"cylinder\"",
    "\"taylor-green\"",
    "\"wendland-c2\"",
    "\"sticky\"",
];
const UNKNOWN_KEYS: &[&str] = &[
    "colour = 3",
    "visocity = 1.0",
    "[fluids]",
    "[[wall]]",
    "a.b = 1",
];
const PUNCTUATION: &[u8] = b"[]{}=,.\"'#\n \\x0-";
const NOT_UTF8: &[&[u8]] = &[
    b"\xff",
    b"\xfe\xfe",
    b"\xc3",
    b"\xe2\x82",
    b"\x80",
    b"\xed\xa0\x80",
];

/// Replaces the particles-or-spacing line by the coarsest `particles = n` the case
/// accepts, so that a step takes milliseconds.
fn coarsen(name: &str, text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let at = lines
        .iter()
        .position(|l| {
            let l = l.trim_start();
            l.starts_with("particles =") || l.starts_with("spacing =")
        })
        .unwrap_or_else(|| panic!("{name}: no resolution line"));
    for n in (9..=81).step_by(2) {
        let mut out = lines.clone();
        let line = format!("particles = {n}");
        out[at] = &line;
        let candidate = out.join("\n") + "\n";
        if Scene::from_source(name, &candidate, &[]).is_ok() {
            return candidate;
        }
    }
    panic!("{name}: no resolution up to 81 particles across is accepted")
}

fn bases() -> Vec<(String, String)> {
    let mut files = Vec::new();
    let mut dirs = vec![common::repo().join("cases")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 10, "the shipped cases: {files:?}");
    files
        .iter()
        .map(|p| {
            let name = p
                .strip_prefix(common::repo())
                .unwrap()
                .display()
                .to_string();
            let text = std::fs::read_to_string(p).unwrap();
            (name.clone(), coarsen(&name, &text))
        })
        .collect()
}

/// Byte ranges of the lines of `text`, newline included.
fn line_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, b) in text.iter().enumerate() {
        if *b == b'\n' {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < text.len() {
        spans.push((start, text.len()));
    }
    spans
}

/// Byte ranges of the number tokens of `text`.
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            && (i == 0 || !(text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && (text[i - 1] == b'-' || text[i - 1] == b'+') {
                i - 1
            } else {
                i
            };
            let mut e = i;
            while e < text.len() && (text[e].is_ascii_alphanumeric() || b".+-_".contains(&text[e]))
            {
                e += 1;
            }
            spans.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    spans
}

/// The byte range of the value of a `key = value` line.
fn value_span(text: &[u8], line: (usize, usize)) -> Option<(usize, usize)> {
    let l = &text[line.0..line.1];
    if l.first() == Some(&b'#') || l.first() == Some(&b'[') {
        return None;
    }
    let eq = l.iter().position(|b| *b == b'=')?;
    let end = l
        .iter()
        .rposition(|b| *b != b'\n' && *b != b'\r')
        .map_or(eq + 1, |p| p + 1);
    Some((line.0 + eq + 1, line.0 + end.max(eq + 1)))
}

fn splice(text: &mut Vec<u8>, (s, e): (usize, usize), with: &[u8]) {
    text.splice(s..e, with.iter().copied());
}

/// Applies one random mutation and says which.
fn mutate(rng: &mut Rng, text: &mut Vec<u8>) -> String {
    let lines = line_spans(text);
    if lines.is_empty() {
        text.extend_from_slice(b"name = 1\n");
        return "wrote a line into the empty file".into();
    }
    let line = *rng.pick(&lines);
    let assignments: Vec<(usize, usize)> = lines
        .iter()
        .copied()
        .filter(|l| value_span(text, *l).is_some())
        .collect();
    let assignment = if assignments.is_empty() {
        line
    } else {
        *rng.pick(&assignments)
    };
    let shown = |l: (usize, usize)| {
        String::from_utf8_lossy(&text[l.0..l.1])
            .trim_end()
            .to_string()
    };
    match rng.below(14) {
        0 => {
            let what = format!("deleted line `{}`", shown(line));
            splice(text, line, b"");
            what
        }
        1 => {
            let what = format!("duplicated line `{}`", shown(line));
            let copy = text[line.0..line.1].to_vec();
            let mut copy = copy;
            if copy.last() != Some(&b'\n') {
                copy.push(b'\n');
            }
            splice(text, (line.1, line.1), &copy);
            what
        }
        2 => {
            let other = *rng.pick(&lines);
            let (a, b) = if line.0 <= other.0 {
                (line, other)
            } else {
                (other, line)
            };
            if a == b {
                return "swapped a line with itself".into();
            }
            let what = format!("swapped `{}` and `{}`", shown(a), shown(b));
            let (la, lb) = (text[a.0..a.1].to_vec(), text[b.0..b.1].to_vec());
            splice(text, b, &la);
            splice(text, a, &lb);
            what
        }
        3 | 4 => {
            let line = assignment;
            let Some(v) = value_span(text, line) else {
                return format!("left `{}` (no value)", shown(line));
            };
            let with = if rng.below(2) == 0 {
                rng.pick(WRONG_TYPES)
            } else {
                rng.pick(WORDS)
            };
            let what = format!("set the value of `{}` to `{with}`", shown(line));
            splice(text, v, format!(" {with}").as_bytes());
            what
        }
        5 | 6 => {
            let numbers = number_spans(text);
            if numbers.is_empty() {
                return "found no number".into();
            }
            let n = *rng.pick(&numbers);
            let with = rng.pick(EXTREMES);
            let what = format!(
                "replaced the number `{}` at byte {} by `{with}`",
                String::from_utf8_lossy(&text[n.0..n.1]),
                n.0
            );
            splice(text, n, with.as_bytes());
            what
        }
        7 => {
            let k = rng.pick(UNKNOWN_KEYS);
            let what = format!("inserted `{k}` after `{}`", shown(line));
            splice(text, (line.1, line.1), format!("{k}\n").as_bytes());
            what
        }
        8 => {
            let at = rng.below(text.len() + 1);
            let bytes = rng.pick(NOT_UTF8);
            splice(text, (at, at), bytes);
            format!("inserted the bytes {bytes:02x?} at byte {at}")
        }
        9 => {
            let at = if rng.below(8) == 0 {
                0
            } else {
                rng.below(text.len() + 1)
            };
            text.truncate(at);
            format!("truncated the file to {at} bytes")
        }
        10 => {
            let line = if rng.below(2) == 0 { assignment } else { line };
            let l = &text[line.0..line.1];
            let key_end = l.iter().position(|b| *b == b'=' || *b == b']').unwrap_or(0);
            if key_end < 2 {
                return format!("left `{}` (no key)", shown(line));
            }
            let at = line.0 + rng.below(key_end - 1);
            let what = format!("dropped byte {at} of the key in `{}`", shown(line));
            text.remove(at);
            what
        }
        11 => {
            let at = rng.below(text.len());
            let with = *rng.pick(PUNCTUATION);
            let what = format!("set byte {at} to {:?}", with as char);
            text[at] = with;
            what
        }
        12 => {
            let headers: Vec<(usize, usize)> = lines
                .iter()
                .copied()
                .filter(|l| text[l.0] == b'[')
                .collect();
            if headers.is_empty() {
                return "found no header".into();
            }
            let h = *rng.pick(&headers);
            let copy = text[h.0..h.1].to_vec();
            let what = format!("repeated the header `{}` at the end", shown(h));
            text.extend_from_slice(b"\n");
            text.extend_from_slice(&copy);
            what
        }
        _ => {
            let line = assignment;
            let Some(v) = value_span(text, line) else {
                return format!("left `{}` (no value)", shown(line));
            };
            let what = format!("emptied the value of `{}`", shown(line));
            splice(text, v, b"");
            what
        }
    }
}

/// An override of a random registered key with a wrong or extreme value.
fn random_override(rng: &mut Rng) -> String {
    let all: Vec<&keys::Key> = keys::all().collect();
    let key = rng.pick(&all).name.replace("[]", "[0]");
    let value = match rng.below(3) {
        0 => rng.pick(WRONG_TYPES),
        1 => rng.pick(EXTREMES),
        _ => rng.pick(WORDS),
    };
    format!("{key}={value}")
}

/// The shape of a refusal; `Err` says what is wrong with it.
fn check_refusal(
    file: &str,
    lines: usize,
    overridden: bool,
    e: &tangent::scene::CaseError,
) -> Result<(), String> {
    let shown = e.to_string();
    if e.file != file {
        return Err(format!("names the file `{}`, not `{file}`", e.file));
    }
    if e.message.trim().is_empty() {
        return Err("says nothing".into());
    }
    let head = match e.line {
        Some(l) if (1..=lines.max(1)).contains(&l) => format!("{file}:{l}: "),
        Some(l) => return Err(format!("names line {l} of a file of {lines} lines")),
        None if overridden && e.message.contains("--set ") => format!("{file}: "),
        None => return Err("names no line".into()),
    };
    let syntax =
        e.message.starts_with("not valid TOML: ") || e.message.starts_with("not UTF-8 text: ");
    if e.key.is_empty() {
        if !syntax || e.message.contains("duplicate key") {
            return Err("names no key, and is not a syntax error".into());
        }
        if !shown.starts_with(&head) {
            return Err(format!("does not start with `{head}`"));
        }
    } else {
        let want = format!("{head}key `{}`: ", e.key);
        if !shown.starts_with(&want) || e.key.contains(char::is_whitespace) {
            return Err(format!("does not start with `{want}`"));
        }
    }
    Ok(())
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a panic without a message".into())
}

#[test]
fn mutated_case_files_are_refused_by_name_or_run_a_step() {
    let bases = bases();
    let seed = seed();
    let mut rng = Rng(seed);
    let mut failures: Vec<String> = Vec::new();
    let (mut refused, mut accepted, mut step_errors) = (0usize, 0usize, 0usize);
    let started = std::time::Instant::now();
    let mut slowest = (0.0, String::new());
    for mutant in 0..MUTANTS {
        let (file, base) = &bases[mutant % bases.len()];
        let mut bytes = base.clone().into_bytes();
        let mutations: Vec<String> = (0..1 + rng.below(3))
            .map(|_| mutate(&mut rng, &mut bytes))
            .collect();
        let overrides: Vec<String> = if rng.below(10) == 0 {
            vec![random_override(&mut rng)]
        } else {
            Vec::new()
        };
        let what = || {
            format!(
                "mutant {mutant} (seed {seed}) of {file}: {}{}",
                mutations.join("; "),
                if overrides.is_empty() {
                    String::new()
                } else {
                    format!("; --set {}", overrides.join(" "))
                }
            )
        };
        let began = std::time::Instant::now();
        let loaded = catch_unwind(|| Scene::from_bytes(file, &bytes, &overrides));
        match loaded {
            Err(p) => failures.push(format!("{}: loading panicked: {}", what(), panic_text(p))),
            Ok(Err(e)) => {
                refused += 1;
                let lines = bytes.iter().filter(|b| **b == b'\n').count() + 1;
                if let Err(why) = check_refusal(file, lines, !overrides.is_empty(), &e) {
                    failures.push(format!("{}: the refusal `{e}` {why}", what()));
                }
            }
            Ok(Ok(mut scene)) => {
                accepted += 1;
                // A mutant may stretch the domain to 10^5 particles, where the pressure
                // solve would run thousands of iterations: the step is what is under test
                // here, not the solve's convergence.
                scene.max_iterations = scene.max_iterations.min(MAX_ITERATIONS);
                let stepped =
                    catch_unwind(AssertUnwindSafe(|| CpuSolver::new(scene).step().is_ok()));
                match stepped {
                    Err(p) => {
                        failures.push(format!("{}: the step panicked: {}", what(), panic_text(p)))
                    }
                    Ok(false) => step_errors += 1,
                    Ok(true) => {}
                }
            }
        }
        let took = began.elapsed().as_secs_f64();
        if took > slowest.0 {
            slowest = (took, what());
        }
    }
    eprintln!(
        "{MUTANTS} mutants of {} cases in {:.1} s: {refused} refused, {accepted} accepted ({step_errors} steps refused to go on); the slowest, {:.2} s: {}",
        bases.len(),
        started.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
    assert!(
        failures.is_empty(),
        "{} of {MUTANTS} mutants failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(
        refused > MUTANTS / 4 && accepted > MUTANTS / 20,
        "the mutations should both break and keep cases: {refused} refused, {accepted} accepted"
    );
}
