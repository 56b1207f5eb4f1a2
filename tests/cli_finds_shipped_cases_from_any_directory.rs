//! The built `tangent`, run from a folder outside the checkout with no cases/ in it, lists
//! the shipped cases and plans, runs and sweeps them by name.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh, empty folder under the system's temporary directory, removed on drop.
struct Elsewhere(PathBuf);

impl Elsewhere {
    fn new(test: &str) -> Elsewhere {
        let dir = std::env::temp_dir().join(format!("tangent-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let dir = dir.canonicalize().unwrap();
        let repo = common::repo().canonicalize().unwrap();
        assert!(
            !dir.starts_with(&repo),
            "{} is inside the checkout {}: set TMPDIR elsewhere",
            dir.display(),
            repo.display()
        );
        Elsewhere(dir)
    }

    fn tangent(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_tangent"))
            .args(args)
            .current_dir(&self.0)
            .output()
            .unwrap()
    }
}

impl Drop for Elsewhere {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn succeeded(args: &[&str], o: &Output) -> String {
    assert!(
        o.status.success(),
        "tangent {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn shipped_cases_run_from_any_directory() {
    let here = Elsewhere::new("run");
    assert!(!here.0.join("cases").exists());

    let args = ["cases"];
    let listed = succeeded(&args, &here.tangent(&args));
    let lines: Vec<&str> = listed.lines().collect();
    assert_eq!(
        lines.len(),
        tangent::scene::shipped::SHIPPED.len(),
        "{listed}"
    );
    assert!(lines.iter().any(|l| l.starts_with("cavity-re100 ")
        && l.ends_with("Lid-driven cavity, Re = 100 (Yildiz, Rook & Suleman 2009, §3)")));
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("cylinder-wide/cylinder-re20 "))
    );

    for case in ["cavity-re100", "cases/cylinder-wide/cylinder-re20.toml"] {
        let args = ["plan", case];
        let plan = succeeded(&args, &here.tangent(&args));
        assert!(plan.contains("pressure-solve"), "{plan}");
    }

    let out = here.0.join("run");
    let args = [
        "run",
        "cavity-re100",
        "--resolution",
        "21",
        "--max-steps",
        "2",
        "--quiet",
        "--set",
        "output.vtk=false",
        "--out",
        out.to_str().unwrap(),
    ];
    let ran = succeeded(&args, &here.tangent(&args));
    assert!(ran.contains("after 2 steps"), "{ran}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 2);
}

#[test]
fn a_sweep_finds_its_shipped_cases() {
    let here = Elsewhere::new("sweep");
    let out = here.0.join("stability");
    let args = [
        "validate",
        "stability",
        "--cases",
        "cavity-re1000,backward-facing-step",
        "--treatments",
        "mbt",
        "--max-steps",
        "1",
        "--quiet",
        "--set",
        "resolution.particles=21",
        "--set",
        "output.vtk=false",
        "--out",
        out.to_str().unwrap(),
    ];
    let table = succeeded(&args, &here.tangent(&args));
    assert!(
        table.contains("| backward-facing-step | mbt | 1 |"),
        "{table}"
    );
    assert!(out.join("stability.csv").exists());
}

#[test]
fn an_unknown_name_is_refused_with_the_close_ones() {
    let here = Elsewhere::new("unknown");
    let o = here.tangent(&["run", "cavity-re10"]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("cavity-re10: no such file, and no shipped case of that name (close names: cavity-re100, cavity-re1000)"),
        "{stderr}"
    );
}
