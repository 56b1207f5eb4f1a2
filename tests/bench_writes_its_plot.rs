//! `tangent bench` writes, beside bench.json's rows, a fit.json with a finite exponent in N
//! for every series of two particle counts and a bench.png; a preconditioner a backend
//! does not run is a failed row that leaves the others measured and written.

mod common;

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn bench(out: &Path, backends: &str, preconditioners: &str, particles: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args([
            "bench",
            "--backends",
            backends,
            "--preconditioners",
            preconditioners,
            "--particles",
            particles,
            "--warmup",
            "0",
            "--steps",
            "1",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn bench_writes_rows_fit_and_plot() {
    let out = common::scratch("bench-plot");
    let run = bench(&out, "cpu", "jacobi,multigrid", "400,900");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );

    let rows = json(&out.join("bench.json"));
    let rows = rows.as_array().expect("bench.json is an array of rows");
    let keys: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| {
            (
                r["backend"].as_str().unwrap(),
                r["preconditioner"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        keys,
        [
            ("cpu", "jacobi"),
            ("cpu", "jacobi"),
            ("cpu", "multigrid"),
            ("cpu", "multigrid")
        ]
    );
    for pair in rows.chunks(2) {
        let n: Vec<u64> = pair
            .iter()
            .map(|r| r["particles"].as_u64().unwrap())
            .collect();
        assert!(
            n[0] < n[1] && n[0] >= 300 && n[1] <= 1200,
            "about 400 and 900 particles: {n:?}"
        );
    }
    for r in rows {
        assert_eq!(r["steps"], 1);
        assert_eq!(r["warmup"], 0);
        for key in ["median_step_ms", "pcg_iterations_per_step"] {
            let v = r[key].as_f64().unwrap();
            assert!(v > 0.0 && v.is_finite(), "{key} = {v}");
        }
    }

    let fits = json(&out.join("fit.json"));
    let fits = fits.as_array().expect("fit.json is an array");
    assert_eq!(fits.len(), 2, "{fits:?}");
    for (f, preconditioner) in fits.iter().zip(["jacobi", "multigrid"]) {
        assert_eq!(f["backend"], "cpu");
        assert_eq!(f["preconditioner"], preconditioner);
        assert_eq!(f["points"], 2);
        for key in ["time_exponent", "iterations_exponent"] {
            let b = f[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{preconditioner}: {key} = {}", f[key]));
            assert!(b.is_finite(), "{preconditioner}: {key} = {b}");
        }
    }
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("N^"), "the exponents are printed: {stdout}");

    let png = std::fs::read(out.join("bench.png")).expect("bench.png is written");
    assert!(png.len() > 8, "bench.png holds an image");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "bench.png is a PNG");
}

#[test]
fn a_preconditioner_the_gpu_does_not_run_fails_its_row_alone() {
    let out = common::scratch("bench-refused");
    // The GPU refuses two-level before it looks for an adapter, so this holds on any
    // machine.
    let run = bench(&out, "cpu,gpu", "two-level", "400");
    assert!(!run.status.success(), "a failed row fails the command");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("1 row(s) not measured") && stderr.contains("gpu, two-level"),
        "{stderr}"
    );
    let rows = json(&out.join("bench.json"));
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(rows[0]["backend"], "cpu");
    assert_eq!(rows[0]["preconditioner"], "two-level");
    assert_eq!(json(&out.join("fit.json")), serde_json::json!([]));
    assert!(out.join("bench.png").is_file());
}
