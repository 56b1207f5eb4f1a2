//! The study tables of docs/ read each point's numbers and machine from its summary.json:
//! a changed number there changes the table, the Pareto front is marked again from the
//! runs, and points run on two machines are numbered by machine.

mod common;

use std::path::Path;
use tangent::report::{self, Paths};

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_tree(&e.path(), &target);
        } else if e.file_name() != "checkpoint.bin" && e.file_name() != "centerlines.png" {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

#[test]
fn a_changed_error_in_a_point_summary_changes_the_study_table() {
    let root = common::scratch("study-table");
    let results = root.join("results");
    copy_tree(
        &common::repo().join("results/studies/kernels"),
        &results.join("studies/kernels"),
    );
    let paths = Paths {
        results: results.clone(),
        docs: root.join("docs"),
        cases: common::repo().join("cases"),
    };
    let block = |paths: &Paths| {
        report::render(paths)
            .unwrap()
            .into_iter()
            .find(|b| b.marker == "study-kernels")
            .unwrap()
            .text
    };
    let before = block(&paths);
    assert!(before.contains("tangent study studies/kernels.toml --out results/studies/kernels"));
    assert!(before.contains("cost_accuracy.png"));

    let record =
        tangent::study::StudyRecord::read(&results.join("studies/kernels/study.json")).unwrap();
    let slowest = record
        .rows
        .iter()
        .filter(|r| r.error.is_some())
        .max_by(|a, b| a.wall_time_s.partial_cmp(&b.wall_time_s).unwrap())
        .unwrap();
    assert!(!slowest.pareto || record.rows.iter().filter(|r| r.pareto).count() == 1);
    let path = results
        .join("studies/kernels")
        .join(&slowest.point)
        .join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // The slowest point made the most accurate by far: the front must take it.
    summary["errors"]["u_centerline_linf"] = serde_json::json!(1.234e-5);
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    let after = block(&paths);
    assert_ne!(after, before);
    let row = after
        .lines()
        .find(|l| l.contains("| 1.23e-5 |"))
        .unwrap_or_else(|| panic!("{after}"));
    assert!(row.ends_with("| yes |"), "{row}");

    std::fs::remove_file(&path).unwrap();
    let e = report::render(&paths).unwrap_err();
    assert!(
        format!("{e:#}").contains(&slowest.point),
        "a run's missing summary is named: {e:#}"
    );
}

#[test]
fn points_run_on_two_machines_are_numbered_by_machine() {
    let root = common::scratch("study-table-hosts");
    let results = root.join("results");
    let dir = results.join("studies/kernels");
    copy_tree(&common::repo().join("results/studies/kernels"), &dir);
    let record = tangent::study::StudyRecord::read(&dir.join("study.json")).unwrap();
    let path = dir.join(&record.rows[0].point).join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["host"]["cpu_model"] = serde_json::json!("Another CPU");
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    let paths = Paths {
        results,
        docs: root.join("docs"),
        cases: common::repo().join("cases"),
    };
    let text = report::render(&paths)
        .unwrap()
        .into_iter()
        .find(|b| b.marker == "study-kernels")
        .unwrap()
        .text;
    assert!(text.contains("Hardware: [1] Another CPU"), "{text}");
    let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| ")).collect();
    assert!(rows[0].starts_with("| host | `resolution`"), "{text}");
    assert!(rows[1].starts_with("| [1] | 21 |"), "{text}");
    assert!(rows[2].starts_with("| [2] | 41 |"), "{text}");
}
