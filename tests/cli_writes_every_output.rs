//! `tangent run` writes ParaView files, both centre lines as CSV, the PNG plot,
//! diagnostics.csv, a checkpoint and a summary.json with every documented key; `tangent
//! plan` prints the stages; a bad case exits non-zero with the file and key in the message;
//! `tangent validate stability` tabulates every case under every treatment asked for, and
//! its table holds every run of its folder.

mod common;

use std::process::Command;

fn tangent() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tangent"))
}

#[test]
fn run_writes_the_outputs() {
    let out = common::scratch("cli-run");
    let case = common::repo().join("cases/cavity-re100.toml");
    let status = tangent()
        .args([
            "run",
            case.to_str().unwrap(),
            "--resolution",
            "31",
            "--max-steps",
            "5",
            "--quiet",
            "--set",
            "output.interval=2.0",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    for f in [
        "frame_00000.vtp",
        "frame_00001.vtp",
        "cavity-re100.pvd",
        "u_centerline.csv",
        "v_centerline.csv",
        "u_centerline_ghia.csv",
        "v_centerline_ghia.csv",
        "centerlines.png",
        "diagnostics.csv",
        "checkpoint.bin",
        "summary.json",
    ] {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 0, "{f} is empty");
    }
    let pvd = std::fs::read_to_string(out.join("cavity-re100.pvd")).unwrap();
    assert!(pvd.contains("frame_00000.vtp") && pvd.contains("timestep="));
    let (vtp, arrays) = common::binary_frame(&out.join("frame_00001.vtp"));
    assert!(
        vtp.starts_with("<?xml")
            && vtp.contains("header_type=\"UInt64\"")
            && vtp.contains("Name=\"velocity\"")
            && vtp.contains("Name=\"pressure\"")
            && vtp.contains("NumberOfPoints=\"961\""),
        "{vtp}"
    );
    for (name, len) in [("", 3 * 961), ("velocity", 3 * 961), ("pressure", 961)] {
        let a = arrays.iter().find(|a| a.name == name).unwrap();
        assert_eq!(a.values.len(), len, "array `{name}`");
    }
    let png = std::fs::read(out.join("centerlines.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "case",
        "backend",
        "particles",
        "steps",
        "simulated_time_s",
        "wall_time_s",
        "particle_steps_per_s",
        "ppe_iterations_mean",
        "ppe_iterations_max",
        "wall_crossings",
        "host",
    ] {
        assert!(!s[key].is_null(), "summary.json lacks {key}");
    }
    for key in [
        "max_speed_over_u",
        "kinetic_energy",
        "max_divergence_error",
        "rms_divergence_error",
        "density_error",
        "min_neighbours",
        "min_shepard",
        "wall_crossings",
        "pcg_iterations_mean",
        "pcg_final_residual",
        "ppe_unconverged_steps",
        "nan_detected",
    ] {
        assert!(
            !s["diagnostics"][key].is_null(),
            "summary.json lacks diagnostics.{key}"
        );
    }
    assert_eq!(s["diagnostics"]["nan_detected"], false);
    assert_eq!(s["steps"], 5);
    assert_eq!(s["status"], "max-steps");
    assert_eq!(s["particles"], 961);
    for key in [
        "u_centerline_linf",
        "u_centerline_l2",
        "v_centerline_linf",
        "v_centerline_l2",
    ] {
        assert!(
            s["errors"][key].as_f64().is_some_and(f64::is_finite),
            "errors.{key}"
        );
    }
    let u = std::fs::read_to_string(out.join("u_centerline_ghia.csv")).unwrap();
    assert!(u.lines().any(|l| l.starts_with("0.5,-0.20581,")), "{u}");
}

#[test]
fn plan_prints_the_stages() {
    let case = common::repo().join("cases/cavity-re100.toml");
    let out = tangent()
        .args(["plan", case.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("mbt-ghosts")
            && text.contains("pressure-solve")
            && !text.contains("body-force"),
        "{text}"
    );
}

#[test]
fn bad_case_fails_with_file_and_key() {
    let case = common::repo().join("cases/cavity-re100.toml");
    let out = tangent()
        .args([
            "plan",
            case.to_str().unwrap(),
            "--set",
            "fluid.viscosity=-1",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("cavity-re100.toml")
            && err.contains("fluid.viscosity")
            && err.contains("non-negative"),
        "{err}"
    );
}

#[test]
fn bench_writes_its_table() {
    let out = common::scratch("cli-bench");
    let case = common::repo().join("cases/cavity-re100.toml");
    let run = tangent()
        .args([
            "bench",
            "--case",
            case.to_str().unwrap(),
            "--particles",
            "400,900",
            "--backends",
            "cpu",
            "--preconditioners",
            "jacobi,two-level",
            "--warmup",
            "1",
            "--steps",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(text.contains("particle-steps/s"), "{text}");
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for (r, pc) in rows
        .iter()
        .zip(["jacobi", "jacobi", "two-level", "two-level"])
    {
        assert_eq!(r["backend"], "cpu");
        assert_eq!(r["preconditioner"], pc);
        assert!(r["particle_steps_per_s"].as_f64().unwrap() > 0.0);
        assert!(r["pcg_iterations_per_step"].as_f64().unwrap() >= 1.0);
    }
}

#[test]
fn validate_stability_tabulates_every_case_and_treatment() {
    let out = common::scratch("cli-stability");
    let o = tangent()
        .args([
            "validate",
            "stability",
            "--cases",
            "cavity-cfl-limit",
            "--treatments",
            "mbt,lennard-jones",
            "--max-steps",
            "3",
            "--set",
            "resolution.particles=21",
            "--set",
            "output.vtk=false",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(
        table.contains("| cavity-cfl-limit | mbt | 3 |")
            && table.contains("| cavity-cfl-limit | lennard-jones |"),
        "{table}"
    );
    let csv = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    assert_eq!(
        csv.lines()
            .filter(|l| l.starts_with("cavity-cfl-limit,"))
            .count(),
        2
    );
    // A second sweep into the same folder adds its runs to the folder's table.
    let again = tangent()
        .args([
            "validate",
            "stability",
            "--cases",
            "cavity-perturbed",
            "--treatments",
            "mbt",
            "--max-steps",
            "2",
            "--set",
            "resolution.particles=21",
            "--set",
            "output.vtk=false",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let csv = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    let cases: Vec<&str> = csv
        .lines()
        .filter_map(|l| l.split(',').next())
        .filter(|c| c.starts_with("cavity-"))
        .collect();
    assert_eq!(
        cases,
        ["cavity-perturbed", "cavity-cfl-limit", "cavity-cfl-limit"],
        "{csv}"
    );
    let refused = tangent()
        .args(["validate", "cylinder", "--resolutions", "69"])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("resolution.particles"));
}
