//! scripts/device-bench.sh, which runs each (preconditioner, particle count) as a
//! `tangent bench` of its own, merges into its bench.json the rows one `tangent bench` with
//! the same settings writes, in the same order, and logs what became of each row; a row
//! with no time left is not started and the script says so; a bad setting is refused
//! by name.

mod common;

use std::path::Path;
use std::process::{Command, Output};

/// What identifies a row: backend, preconditioner, particles, warm-up and timed steps.
type Key = (String, String, u64, u64, u64);

fn keys(bench_json: &Path) -> Vec<Key> {
    let text = std::fs::read_to_string(bench_json)
        .unwrap_or_else(|e| panic!("{}: {e}", bench_json.display()));
    let rows: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    rows.iter()
        .map(|r| {
            (
                r["backend"].as_str().unwrap().to_string(),
                r["preconditioner"].as_str().unwrap().to_string(),
                r["particles"].as_u64().unwrap(),
                r["warmup"].as_u64().unwrap(),
                r["steps"].as_u64().unwrap(),
            )
        })
        .collect()
}

/// The script at 400 and 900 particles, one timed step, into `out`, with `extra` settings.
fn script(out: &Path, extra: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new("bash");
    cmd.arg(common::repo().join("scripts/device-bench.sh"))
        .current_dir(common::repo())
        .env("OUT", out)
        .env("TANGENT", env!("CARGO_BIN_EXE_tangent"))
        .env("DEVICE_BENCH_PARTICLES", "400,900")
        .env("DEVICE_BENCH_WARMUP", "0")
        .env("DEVICE_BENCH_STEPS", "1");
    for name in [
        "DEVICE_BENCH_PRECONDITIONERS",
        "DEVICE_BENCH_SECONDS",
        "DEVICE_BENCH_ADAPTER",
    ] {
        cmd.env_remove(name);
    }
    for (k, v) in extra {
        cmd.env(k, v);
    }
    cmd.output().expect("bash runs the script")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn the_script_writes_the_rows_of_one_bench_run() {
    if common::gpu("the_script_writes_the_rows_of_one_bench_run").is_none() {
        return;
    }
    let out = common::scratch("device-bench");
    let ran = script(&out, &[]);
    let reference = common::scratch("device-bench-reference");
    let one = Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args([
            "bench",
            "--backends",
            "gpu",
            "--preconditioners",
            "multigrid,jacobi",
        ])
        .args([
            "--particles",
            "400,900",
            "--warmup",
            "0",
            "--steps",
            "1",
            "--out",
        ])
        .arg(&reference)
        .output()
        .unwrap();
    assert_eq!(
        ran.status.success(),
        one.status.success(),
        "the script:\n{}\none tangent bench:\n{}",
        text(&ran),
        text(&one)
    );
    let (merged, expected) = (
        keys(&out.join("bench/bench.json")),
        keys(&reference.join("bench.json")),
    );
    assert_eq!(
        merged, expected,
        "the script's rows against one bench run's"
    );
    let jacobi: Vec<u64> = merged
        .iter()
        .filter(|k| k.1 == "jacobi")
        .map(|k| k.2)
        .collect();
    assert_eq!(jacobi.len(), 2, "a jacobi row at each size: {merged:?}");
    let log = std::fs::read_to_string(out.join("device-bench.log")).unwrap();
    for row in [
        "multigrid at about 400 particles",
        "jacobi at about 400 particles",
        "multigrid at about 900 particles",
        "jacobi at about 900 particles",
    ] {
        assert!(log.contains(row), "the log names {row}:\n{log}");
    }
    assert!(log.contains("GPU adapter 0:"), "the log lists the adapters");
    // The merged rows replotted: a series per preconditioner, its exponents fitted.
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench/fit.json")).unwrap())
            .unwrap();
    assert_eq!(fit.as_array().map(|a| a.len()), Some(2), "{fit}");
    let png = std::fs::read(out.join("bench/bench.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "bench.png is a PNG");
}

#[test]
fn with_no_time_left_no_row_starts_and_the_script_says_so() {
    let out = common::scratch("device-bench-no-time");
    let ran = script(
        &out,
        &[
            ("DEVICE_BENCH_SECONDS", "0"),
            ("DEVICE_BENCH_PRECONDITIONERS", "jacobi"),
        ],
    );
    assert_eq!(ran.status.code(), Some(1), "{}", text(&ran));
    assert_eq!(keys(&out.join("bench/bench.json")), Vec::<Key>::new());
    let log = std::fs::read_to_string(out.join("device-bench.log")).unwrap();
    for n in [400, 900] {
        let line =
            format!("jacobi at about {n} particles: not started, the budget of 0 s is spent");
        assert!(log.contains(&line), "{line}:\n{log}");
    }
}

#[test]
fn a_bad_setting_is_refused_by_name() {
    let out = common::scratch("device-bench-bad");
    let ran = script(&out, &[("DEVICE_BENCH_STEPS", "three")]);
    assert_eq!(ran.status.code(), Some(2), "{}", text(&ran));
    assert!(
        text(&ran).contains("DEVICE_BENCH_STEPS=three: expected a whole number"),
        "{}",
        text(&ran)
    );
    let ran = script(&out, &[("TANGENT", "/nonexistent/tangent")]);
    assert_eq!(ran.status.code(), Some(2), "{}", text(&ran));
    assert!(
        text(&ran).contains("TANGENT=/nonexistent/tangent is not an executable file"),
        "{}",
        text(&ran)
    );
}
