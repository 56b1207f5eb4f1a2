//! The seed's rival wall treatments are scene options, each its own stage in the plan and
//! nothing else's: single-tangent ghosts are MBT's on a flat wall (the two differ only
//! where tangents meet), and the repulsive forces push fluid away from a wall.

mod common;

use glam::DVec2;
use tangent::Stage;
use tangent::cpu::CpuSolver;
use tangent::cpu::stages::{Neighbourhood, wall_force};
use tangent::plan::Plan;
use tangent::run::{RunOptions, run};
use tangent::scene::case::WallTreatment;

fn with(treatment: WallTreatment) -> tangent::Scene {
    let set = format!("sph.wall_treatment=\"{}\"", treatment.name());
    common::cavity(&["resolution.particles=21", &set])
}

#[test]
fn each_treatment_plans_its_own_stage_only() {
    let own = |t: WallTreatment| match t {
        WallTreatment::Mbt => Some(Stage::MbtGhosts),
        WallTreatment::SingleTangent => Some(Stage::SingleTangentGhosts),
        WallTreatment::LennardJones => Some(Stage::LennardJonesForce),
        WallTreatment::Monaghan => Some(Stage::MonaghanForce),
        WallTreatment::Specular => Some(Stage::SpecularReflection),
        WallTreatment::None => None,
    };
    for t in WallTreatment::ALL {
        let plan = Plan::for_scene(&with(t));
        for other in WallTreatment::ALL {
            if let Some(stage) = own(other) {
                assert_eq!(
                    plan.has(stage),
                    t == other,
                    "{}: {}",
                    t.name(),
                    stage.name()
                );
            }
        }
    }
}

#[test]
fn single_tangent_is_mbt_on_flat_walls() {
    let errors = |t: WallTreatment| {
        let path = common::repo().join("cases/poiseuille.toml");
        let scene = tangent::sweep::convergence::at_resolution(
            &path,
            10,
            &[
                "output.vtk=false".into(),
                format!("sph.wall_treatment=\"{}\"", t.name()),
            ],
        )
        .unwrap();
        let mut solver = CpuSolver::new(scene);
        let opts = RunOptions {
            out_dir: common::scratch(&format!("flat-{}", t.name())),
            ..Default::default()
        };
        let s = run(&mut solver, &opts).unwrap();
        (
            s.errors.unwrap()["velocity_linf_rel"].as_f64().unwrap(),
            solver.particles.velocity,
        )
    };
    let (e_mbt, v_mbt) = errors(WallTreatment::Mbt);
    let (e_single, v_single) = errors(WallTreatment::SingleTangent);
    let largest = v_mbt.iter().map(|v| v.length()).fold(0.0, f64::max);
    let diff = v_mbt
        .iter()
        .zip(&v_single)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    eprintln!("Poiseuille: MBT {e_mbt:.3e}, single tangent {e_single:.3e}, difference {diff:.1e}");
    assert!(diff < 1e-9 * largest, "{diff} of {largest}");
}

#[test]
fn repulsive_forces_push_away_from_the_wall() {
    for t in [WallTreatment::LennardJones, WallTreatment::Monaghan] {
        let scene = with(t);
        let mut p = tangent::Particles::for_scene(&scene);
        // A fluid particle a quarter spacing above the bottom wall, mid-way along it.
        let i = (0..p.n_fluid)
            .min_by(|a, b| {
                let d = |k: usize| (p.position[k] - DVec2::new(0.05, 0.0)).length();
                d(*a).total_cmp(&d(*b))
            })
            .unwrap();
        p.position[i].y = 0.25 * scene.dx;
        let solver = CpuSolver::from_state(scene, p, 0.0);
        let (nl, gl) = solver.neighbourhood().unwrap();
        let force = solver.scene.wall_force().unwrap();
        let a = wall_force(&Neighbourhood::of(&solver, &nl, &gl), force)[i];
        assert!(a.y > 0.0 && a.y > 10.0 * a.x.abs(), "{}: {a}", t.name());
    }
}
