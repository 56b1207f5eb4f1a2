//! The plan of a scene holds the stages its effects call for and no others.

mod common;

use tangent::{Plan, Stage};

#[test]
fn cavity_plan() {
    let plan = Plan::for_scene(&common::cavity(&[]));
    for s in [
        Stage::Neighbours,
        Stage::MbtGhosts,
        Stage::Viscous,
        Stage::PressureSolve,
        Stage::Projection,
        Stage::Shifting,
        Stage::Advection,
        Stage::TimeStep,
    ] {
        assert!(plan.has(s), "{s:?} missing");
    }
    assert!(!plan.has(Stage::BodyForce), "no body force in the cavity");
    assert!(
        !plan.has(Stage::PeriodicWrap),
        "no periodic axis in the cavity"
    );
    let order: Vec<Stage> = plan.stages.iter().map(|s| s.stage).collect();
    let pos = |s: Stage| order.iter().position(|x| *x == s).unwrap();
    assert!(
        pos(Stage::Neighbours) < pos(Stage::MbtGhosts)
            && pos(Stage::MbtGhosts) < pos(Stage::Viscous)
    );
    assert!(
        pos(Stage::Viscous) < pos(Stage::PressureSolve)
            && pos(Stage::PressureSolve) < pos(Stage::Projection)
    );
}

#[test]
fn effects_switch_stages_off_and_on() {
    let inviscid = common::boxed(0.1, 41, "").replace("viscosity = 1.0e-3", "viscosity = 0.0");
    let plan = Plan::for_scene(&common::scene(&inviscid));
    assert!(!plan.has(Stage::Viscous));
    let plan = Plan::for_scene(&common::cavity(&[
        "sph.shifting=0",
        "time.fixed_dt=0.1",
        "sph.wall_treatment=none",
    ]));
    assert!(
        !plan.has(Stage::Shifting) && !plan.has(Stage::TimeStep) && !plan.has(Stage::MbtGhosts)
    );
    let plan = Plan::for_scene(&common::cavity(&["fluid.body_force=[0.0, -9.81]"]));
    assert!(plan.has(Stage::BodyForce));
}

#[test]
fn periodic_axes_add_the_wrap() {
    let text = common::boxed(0.1, 41, "[scales]\nspeed = 1e-3\n")
        .replace(
            "right = { condition = \"no-slip\" }",
            "right = { condition = \"periodic\" }",
        )
        .replace(
            "left = { condition = \"no-slip\" }",
            "left = { condition = \"periodic\" }",
        );
    let plan = Plan::for_scene(&common::scene(&text));
    assert!(plan.has(Stage::PeriodicWrap));
}

#[test]
fn only_a_case_with_a_fringe_pays_for_it() {
    let load = |name: &str| {
        let path = common::repo().join(format!("cases/{name}.toml"));
        Plan::for_scene(&tangent::Scene::load(&path, &[]).expect("the case loads"))
    };
    let cylinder = load("cylinder-re20");
    assert!(cylinder.has(Stage::Fringe) && cylinder.has(Stage::FlowDrive));
    // Periodic and forced along x, but no band: no fringe stage.
    let channel = load("poiseuille");
    assert!(!channel.has(Stage::Fringe));
}

#[test]
fn a_wcsph_plan_has_no_pressure_solve_and_holds_no_pressure_system() {
    let wcsph = common::cavity(&["sph.scheme=\"wcsph\"", "resolution.particles=21"]);
    let plan = Plan::for_scene(&wcsph);
    for s in [Stage::PressureSolve, Stage::Projection] {
        assert!(!plan.has(s), "{s:?} in a WCSPH plan");
    }
    let order: Vec<Stage> = plan.stages.iter().map(|s| s.stage).collect();
    let pos = |s: Stage| {
        order
            .iter()
            .position(|x| *x == s)
            .unwrap_or_else(|| panic!("{s:?} missing"))
    };
    assert!(pos(Stage::MbtGhosts) < pos(Stage::EquationOfState));
    assert!(pos(Stage::EquationOfState) < pos(Stage::Viscous));
    assert!(pos(Stage::Viscous) < pos(Stage::PressureForce));
    assert!(pos(Stage::PressureForce) < pos(Stage::Continuity));
    assert!(pos(Stage::Continuity) < pos(Stage::Shifting));
    let isph = Plan::for_scene(&common::cavity(&[]));
    for s in [
        Stage::EquationOfState,
        Stage::PressureForce,
        Stage::Continuity,
    ] {
        assert!(!isph.has(s), "{s:?} in an ISPH plan");
    }

    let mut solver = tangent::cpu::CpuSolver::new(wcsph);
    let mut isph = tangent::cpu::CpuSolver::new(common::cavity(&["resolution.particles=21"]));
    for _ in 0..3 {
        assert_eq!(solver.step().expect("a WCSPH step").pcg.iterations, 0);
        isph.step().expect("an ISPH step");
    }
    assert!(!solver.holds_pressure_system());
    assert!(isph.holds_pressure_system());
}
