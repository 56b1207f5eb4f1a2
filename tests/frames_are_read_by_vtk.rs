//! A ParaView frame in either `output.vtk_format`, read back by VTK's own XML PolyData
//! reader (scripts/read_vtp.py, Python VTK), holds the run's particles: their count, the
//! arrays' names and types, one vertex per point, and every value, bit for bit in binary
//! and as its `%.9e` text in ASCII. Without Python VTK the tests say they were skipped;
//! TANGENT_REQUIRE_VTK=1 (set by .ci/run) makes that a failure.

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use tangent::Particles;
use tangent::cpu::CpuSolver;
use tangent::run::{Backend, RunOptions, run};

/// The Python that has VTK: TANGENT_PYTHON, else `python3` on the PATH.
fn python() -> String {
    std::env::var("TANGENT_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Whether VTK's XML reader imports; a missing one fails the test under
/// TANGENT_REQUIRE_VTK=1 and skips it otherwise.
fn vtk_available(test: &str) -> bool {
    let probe = Command::new(python())
        .args(["-c", "import vtkmodules.vtkIOXML"])
        .output();
    let why = match probe {
        Ok(o) if o.status.success() => return true,
        Ok(o) => String::from_utf8_lossy(&o.stderr).trim().to_string(),
        Err(e) => format!("{}: {e}", python()),
    };
    if std::env::var("TANGENT_REQUIRE_VTK").as_deref() == Ok("1") {
        panic!("{test}: TANGENT_REQUIRE_VTK=1 but no Python VTK: {why}");
    }
    eprintln!("{test}: skipped, no Python VTK ({why})");
    false
}

/// The 21-across cavity after a few CPU steps with frames in `format`: the last frame
/// written, and the particles and time it should hold.
fn run_cavity(format: &str) -> (PathBuf, Particles, f64) {
    let out = common::scratch(&format!("frames-read-by-vtk-{format}"));
    let mut solver = CpuSolver::new(common::cavity(&[
        "resolution.particles=21",
        &format!("output.vtk_format={format}"),
    ]));
    let opts = RunOptions {
        out_dir: out.clone(),
        max_steps: Some(3),
        ..Default::default()
    };
    run(&mut solver, &opts).expect("the cavity runs");
    let last = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtp"))
        .max()
        .expect("a frame");
    assert_ne!(last, out.join("frame_00000.vtp"), "a frame after the start");
    (last, solver.particles().unwrap().clone(), solver.time())
}

fn read_by_vtk(frame: &Path) -> Value {
    let o = Command::new(python())
        .arg(common::repo().join("scripts/read_vtp.py"))
        .arg(frame)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "read_vtp.py {}: {}",
        frame.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("read_vtp.py prints JSON")
}

/// Asserts that VTK's `tuples` are `want`, value by value and bit for bit.
fn same(what: &str, tuples: &Value, want: &[Vec<f64>]) {
    let tuples = tuples
        .as_array()
        .unwrap_or_else(|| panic!("{what}: no tuples"));
    assert_eq!(tuples.len(), want.len(), "{what}: tuples");
    for (i, (got, want)) in tuples.iter().zip(want).enumerate() {
        let got: Vec<f64> = got
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(
            got.len() == want.len()
                && got
                    .iter()
                    .zip(want)
                    .all(|(g, w)| g.to_bits() == w.to_bits()),
            "{what}[{i}]: VTK read {got:?}, the run holds {want:?}"
        );
    }
}

/// Checks the frame against the particles, each value as `written` makes it.
fn frame_holds(frame: &Path, p: &Particles, time: f64, written: impl Fn(f64) -> f64) {
    let v = read_by_vtk(frame);
    let n = p.len();
    assert_eq!(v["number_of_points"], n, "points");
    assert_eq!(v["number_of_verts"], n, "vertices");
    assert_eq!(v["points_type"], "double");
    let xyz = |a: &[glam::DVec2]| -> Vec<Vec<f64>> {
        a.iter()
            .map(|x| vec![written(x.x), written(x.y), 0.0])
            .collect()
    };
    same("points", &v["points"], &xyz(&p.position));
    let field = v["field_data"].as_object().unwrap();
    assert_eq!(field.keys().collect::<Vec<_>>(), ["TimeValue"]);
    assert_eq!(field["TimeValue"]["type"], "double");
    same(
        "TimeValue",
        &field["TimeValue"]["tuples"],
        &[vec![written(time)]],
    );
    let data = v["point_data"].as_object().unwrap();
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    assert_eq!(names, ["pressure", "velocity", "wall"]);
    for (name, ty, components) in [
        ("velocity", "double", 3),
        ("pressure", "double", 1),
        ("wall", "unsigned char", 1),
    ] {
        assert_eq!(data[name]["type"], ty, "{name}");
        assert_eq!(data[name]["components"], components, "{name}");
    }
    same("velocity", &data["velocity"]["tuples"], &xyz(&p.velocity));
    let pressure: Vec<Vec<f64>> = p.pressure.iter().map(|&x| vec![written(x)]).collect();
    same("pressure", &data["pressure"]["tuples"], &pressure);
    let wall: Vec<Vec<f64>> = (0..n)
        .map(|i| vec![if p.is_fluid(i) { 0.0 } else { 1.0 }])
        .collect();
    assert!(wall.iter().any(|w| w[0] == 1.0) && wall.iter().any(|w| w[0] == 0.0));
    same("wall", &data["wall"]["tuples"], &wall);
    let offsets: Vec<usize> = (0..=n).collect();
    let connectivity: Vec<usize> = (0..n).collect();
    assert_eq!(v["verts_offsets"], serde_json::json!(offsets));
    assert_eq!(v["verts_connectivity"], serde_json::json!(connectivity));
}

#[test]
fn binary_frames_hold_the_particles_bit_for_bit() {
    if !vtk_available("binary_frames_hold_the_particles_bit_for_bit") {
        return;
    }
    let (frame, p, time) = run_cavity("binary");
    let bytes = std::fs::read(&frame).unwrap();
    let appended = b"format=\"appended\"";
    assert!(bytes.windows(appended.len()).any(|w| w == appended));
    frame_holds(&frame, &p, time, |x| x);
}

#[test]
fn ascii_frames_hold_the_particles_to_their_digits() {
    if !vtk_available("ascii_frames_hold_the_particles_to_their_digits") {
        return;
    }
    let (frame, p, time) = run_cavity("ascii");
    let text = std::fs::read_to_string(&frame).unwrap();
    assert!(text.contains("format=\"ascii\"") && !text.contains("appended"));
    frame_holds(&frame, &p, time, |x| format!("{x:.9e}").parse().unwrap());
}
