//! Every results table in docs/ is the one `tangent report` writes from the run folders
//! under results/, and a changed number in a run's summary.json changes its table.

mod common;

use std::path::Path;
use tangent::report::{self, Drift, Paths};

fn paths_under(root: &Path) -> Paths {
    Paths {
        results: root.join("results"),
        docs: root.join("docs"),
        cases: common::repo().join("cases"),
    }
}

/// Copies `from` into `to`, leaving out checkpoints (the report never reads them).
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_tree(&e.path(), &target);
        } else if e.file_name() != "checkpoint.bin" {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// The lines of a document outside its report blocks.
fn prose(doc: &str) -> Vec<&str> {
    let mut inside = false;
    doc.lines()
        .filter(|l| {
            if l.starts_with("<!-- report: ") {
                inside = true;
                return true;
            }
            if *l == "<!-- /report -->" {
                inside = false;
            }
            !inside
        })
        .collect()
}

#[test]
fn the_docs_tables_are_those_results_gives() {
    let drift = report::check(&paths_under(&common::repo())).unwrap_or_else(|e| panic!("{e:#}"));
    let lines: Vec<String> = drift.iter().map(Drift::to_string).collect();
    assert!(
        drift.is_empty(),
        "{}\nrun `tangent report` (cargo run --release -- report) to write them from results/",
        lines.join("\n")
    );
}

#[test]
fn a_changed_number_in_a_summary_changes_its_table() {
    let root = common::scratch("docs-tables");
    copy_tree(&common::repo().join("results"), &root.join("results"));
    copy_tree(&common::repo().join("docs"), &root.join("docs"));
    std::fs::copy(common::repo().join("README.md"), root.join("README.md")).unwrap();
    let paths = paths_under(&root);
    assert_eq!(report::check(&paths).unwrap(), []);

    let cavity = root.join("results/cavity");
    let run = std::fs::read_dir(&cavity)
        .expect("results/cavity holds the cavity runs")
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("summary.json").is_file())
        .min()
        .expect("a cavity run folder");
    let path = run.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["errors"]["u_centerline_linf"] = serde_json::json!(0.5);
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();

    let doc = root.join("docs/validation.md");
    let drift = report::check(&paths).unwrap();
    assert!(
        drift.contains(&Drift {
            doc: doc.clone(),
            table: "cavity-re100"
        }),
        "{drift:?}"
    );
    // The README's headline reads the finest cavity run, which may be this one.
    assert!(
        drift
            .iter()
            .all(|d| d.table == "cavity-re100" || d.table == "headline"),
        "{drift:?}"
    );
    let blocks = report::render(&paths).unwrap();
    let table = blocks.iter().find(|b| b.marker == "cavity-re100").unwrap();
    assert!(table.text.contains("| 0.5000 |"), "{}", table.text);

    let before = std::fs::read_to_string(&doc).unwrap();
    assert!(report::write(&paths).unwrap().contains(&doc));
    let after = std::fs::read_to_string(&doc).unwrap();
    assert_eq!(prose(&after), prose(&before), "the prose is kept");
    assert!(after.contains(&table.text));
    assert_eq!(report::check(&paths).unwrap(), []);
}

#[test]
fn a_summary_that_lacks_a_key_is_named_with_the_key() {
    let root = common::scratch("docs-tables-bad");
    copy_tree(
        &common::repo().join("results/exact/couette"),
        &root.join("results/exact/couette"),
    );
    let path = root.join("results/exact/couette/convergence.json");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen("\"velocity_l2_rel\"", "\"l2\"", 1)).unwrap();
    let e = report::render(&paths_under(&root)).unwrap_err();
    let message = format!("{e:#}");
    assert!(
        message.contains("exact-couette")
            && message.contains("convergence.json")
            && message.contains("`velocity_l2_rel`")
            && message.contains("row 1"),
        "{message}"
    );
}
