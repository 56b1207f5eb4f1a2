//! `tangent study` runs every point of a study into its folder and writes study.csv,
//! study.json, study.md and cost_accuracy.png with a row per point; `--reuse` runs nothing
//! that finished; a point that fails, is refused or is left by `--max-wall-time` is a row
//! with its status while the command succeeds.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;
use tangent::study::StudyRecord;

fn tangent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
        .args(args)
        .output()
        .unwrap()
}

fn succeeds(out: &Output) {
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Taylor-Green to t = 0.3 s at 10 and 16 particles across: a fraction of a second each.
const TWO_POINTS: &str = r#"
name = "tg-two"
description = "Taylor-Green at two coarse resolutions"
case = "taylor-green"

[set]
output.vtk = false
time.end = 0.3
validation.times = [0.1, 0.2]

[[axis]]
key = "resolution"
values = [10, 16]

[metrics]
error = "errors.velocity_linf_rel"
error_label = "velocity L-inf / U"
extra = ["errors.velocity_l2_rel"]
"#;

fn study(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn record(out: &Path) -> StudyRecord {
    StudyRecord::read(&out.join("study.json")).unwrap()
}

fn mtime(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

fn run_study(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "study",
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    tangent(&args)
}

#[test]
fn two_points_write_every_table_and_reuse_runs_nothing() {
    let dir = common::scratch("study-two-points");
    let file = study(&dir, "tg.toml", TWO_POINTS);
    let out = dir.join("out");
    succeeds(&run_study(&file, &out, &[]));

    let r = record(&out);
    assert_eq!(r.name, "tg-two");
    assert_eq!(r.columns, ["resolution"]);
    let folders: Vec<&str> = r.rows.iter().map(|r| r.point.as_str()).collect();
    assert_eq!(folders, ["resolution-10", "resolution-16"]);
    for row in &r.rows {
        assert_eq!(row.status, "completed", "{row:?}");
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(&row.point).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            row.error,
            summary["errors"]["velocity_linf_rel"].as_f64(),
            "the error is the summary's"
        );
        assert_eq!(row.extra, [summary["errors"]["velocity_l2_rel"].as_f64()]);
        assert_eq!(row.wall_time_s, summary["wall_time_s"].as_f64());
        let (p, s) = (
            summary["particles"].as_u64().unwrap(),
            summary["steps"].as_u64().unwrap(),
        );
        assert_eq!(row.particle_steps, Some((p * s) as f64));
    }
    assert!(r.rows[0].particles < r.rows[1].particles);
    assert!(
        r.rows.iter().any(|r| r.pareto),
        "a front has one point or more"
    );

    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[0].starts_with("resolution,point,status,error,wall_time_s,particle_steps"));
    assert!(lines[1].starts_with("10,resolution-10,completed,"), "{csv}");
    assert!(lines[2].starts_with("16,resolution-16,completed,"), "{csv}");
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(
        md.contains("| `resolution` | status | velocity L-inf / U |"),
        "{md}"
    );
    assert!(
        md.contains("| 10 | completed |") && md.contains("| 16 | completed |"),
        "{md}"
    );
    let png = std::fs::read(out.join("cost_accuracy.png")).unwrap();
    assert!(png.len() > 1000 && png.starts_with(b"\x89PNG"));

    let summaries: Vec<PathBuf> = r
        .rows
        .iter()
        .map(|r| out.join(&r.point).join("summary.json"))
        .collect();
    let before: Vec<SystemTime> = summaries.iter().map(|p| mtime(p)).collect();
    succeeds(&run_study(&file, &out, &["--reuse"]));
    let after: Vec<SystemTime> = summaries.iter().map(|p| mtime(p)).collect();
    assert_eq!(before, after, "--reuse ran a finished point again");
    assert_eq!(record(&out), r, "the reused rows are the rows");

    // A changed base is another point: --reuse runs it again.
    let changed = study(
        &dir,
        "tg.toml",
        &TWO_POINTS.replace("time.end = 0.3", "time.end = 0.25"),
    );
    succeeds(&run_study(&changed, &out, &["--reuse"]));
    assert_ne!(mtime(&summaries[0]), before[0]);
}

#[test]
fn failed_and_refused_points_are_rows() {
    let dir = common::scratch("study-failed-point");
    // At 21 across a fixed step of 50 s, where the CFL limit allows 1.25 s, blows up at
    // once; h/dx = 4 is outside its range.
    let file = study(
        &dir,
        "bad-points.toml",
        r#"
case = "cavity-re100"
[set]
output.vtk = false
time.end = 500.0
[[point]]
resolution = 11
[[point]]
resolution = 21
time.fixed_dt = 50.0
[[point]]
resolution = 21
sph.h_over_dx = 4.0
[metrics]
error = "errors.u_centerline_linf"
"#,
    );
    let out = dir.join("out");
    succeeds(&run_study(&file, &out, &[]));
    let r = record(&out);
    assert_eq!(r.name, "bad-points", "the name defaults to the file's");
    let status: Vec<&str> = r.rows.iter().map(|r| r.status.as_str()).collect();
    assert_eq!(status, ["completed", "failed", "refused"]);
    assert!(r.rows[1].message.as_deref().unwrap().contains("blow-up"));
    assert!(r.rows[1].error.is_none() || !r.rows[1].pareto);
    assert!(
        r.rows[2]
            .message
            .as_deref()
            .unwrap()
            .contains("sph.h_over_dx"),
        "{:?}",
        r.rows[2]
    );
    assert!(r.rows[0].pareto && !r.rows[1].pareto && !r.rows[2].pareto);
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert!(
        csv.contains(",failed,") && csv.contains(",refused,"),
        "{csv}"
    );
    assert!(out.join("cost_accuracy.png").is_file());
}

#[test]
fn a_tiny_wall_time_leaves_points_not_run_and_reuse_runs_them() {
    let dir = common::scratch("study-wall-time");
    let file = study(&dir, "tg.toml", TWO_POINTS);
    let out = dir.join("out");
    succeeds(&run_study(&file, &out, &["--max-wall-time", "0"]));
    let r = record(&out);
    let status: Vec<&str> = r.rows.iter().map(|r| r.status.as_str()).collect();
    assert_eq!(status, ["not run", "not run"]);
    assert!(r.rows.iter().all(|r| r.error.is_none() && !r.pareto));
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(md.contains("| 10 | not run | - |"), "{md}");
    assert!(out.join("cost_accuracy.png").is_file());

    succeeds(&run_study(&file, &out, &["--reuse"]));
    let status: Vec<String> = record(&out).rows.into_iter().map(|r| r.status).collect();
    assert_eq!(status, ["completed", "completed"]);
}

#[test]
fn a_metric_absent_from_a_summary_names_the_point_and_the_study_key() {
    let dir = common::scratch("study-missing-metric");
    let text = TWO_POINTS.replace(
        "error = \"errors.velocity_linf_rel\"",
        "error = \"errors.velocity_max\"",
    );
    let file = study(&dir, "tg.toml", &text);
    let out = run_study(&file, &dir.join("out"), &[]);
    assert!(!out.status.success());
    let line = text
        .lines()
        .position(|l| l.contains("errors.velocity_max"))
        .unwrap()
        + 1;
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        message.contains(&format!(
            "tg.toml:{line}: key `metrics.error`: point `resolution-10`"
        )) && message.contains("no number at `errors.velocity_max`")
            && message.contains("velocity_linf_rel"),
        "{message}"
    );
}

#[test]
fn a_point_the_wall_time_stops_goes_on_from_its_checkpoint_with_reuse() {
    let dir = common::scratch("study-resume");
    // The cavity at 31 across to steady state: several seconds, well past a 1 s limit.
    let file = study(
        &dir,
        "cavity.toml",
        r#"
case = "cavity-re100"
[set]
output.vtk = false
output.checkpoint_interval = 20.0
[[axis]]
key = "resolution"
values = [31, 11]
[metrics]
error = "errors.u_centerline_linf"
"#,
    );
    let out = dir.join("out");
    succeeds(&run_study(&file, &out, &["--max-wall-time", "1"]));
    let r = record(&out);
    if r.rows[0].status != "wall-time" {
        eprintln!(
            "skipped: the first point ended ({}) before the 1 s limit",
            r.rows[0].status
        );
        return;
    }
    assert_eq!(r.rows[1].status, "not run");
    assert!(r.rows[0].steps.unwrap() > 0 && r.rows[0].error.is_none());
    assert!(out.join(&r.rows[0].point).join("checkpoint.bin").is_file());

    succeeds(&run_study(&file, &out, &["--reuse"]));
    let r = record(&out);
    assert_eq!(r.rows[0].status, "steady");
    assert!(r.rows[1].status == "steady" || r.rows[1].status == "completed");
    assert!(r.rows[0].error.is_some() && r.rows[1].error.is_some());
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join(&r.rows[0].point).join("summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["resumed"], true, "the stopped point went on");
}
