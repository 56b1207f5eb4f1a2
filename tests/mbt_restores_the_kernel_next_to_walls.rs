//! MBT ghosts complete the kernel next to walls: sum V W with ghosts equals the interior
//! lattice value beside a flat wall, stays close to it in a 90-degree corner and around a
//! circle, and the ghost couplings are symmetric (n_ij = n_ji).

mod common;

use glam::DVec2;
use std::collections::HashMap;
use tangent::Particles;
use tangent::cpu::ghosts::{GhostLists, mbt_ghosts};
use tangent::cpu::neighbours::NeighbourLists;
use tangent::scene::Scene;

struct Setup {
    scene: Scene,
    p: Particles,
    nl: NeighbourLists,
    ghosts: GhostLists,
}

fn setup(scene: Scene) -> Setup {
    let p = Particles::for_scene(&scene);
    let nl = NeighbourLists::build(&scene.domain, scene.kernel.support(), &p.position, 96).unwrap();
    let ghosts = mbt_ghosts(&p, &nl, &scene.domain, scene.kernel.support());
    Setup {
        scene,
        p,
        nl,
        ghosts,
    }
}

impl Setup {
    /// sum_j V_j W_ij over the particle itself, its real neighbours and (optionally) ghosts.
    fn shepard(&self, i: usize, with_ghosts: bool) -> f64 {
        let k = &self.scene.kernel;
        let p = &self.p;
        let mut s = p.volume(i) * k.w(0.0);
        for &j in self.nl.of(i) {
            let d = self
                .scene
                .domain
                .min_image(p.position[i] - p.position[j as usize]);
            s += p.volume(j as usize) * k.w(d.length());
        }
        if with_ghosts {
            for g in self.ghosts.of(i) {
                s += p.volume(g.mother as usize) * g.share * k.w(g.offset.length());
            }
        }
        s
    }

    /// The interior value: the fluid particle nearest to `c`, far from every wall.
    fn interior_at(&self, c: DVec2) -> f64 {
        let i = (0..self.p.n_fluid)
            .min_by(|a, b| {
                (self.p.position[*a] - c)
                    .length()
                    .total_cmp(&(self.p.position[*b] - c).length())
            })
            .unwrap();
        assert!(self.ghosts.of(i).is_empty());
        self.shepard(i, false)
    }

    fn interior(&self) -> f64 {
        self.interior_at(self.scene.domain.min + 0.5 * self.scene.domain.size())
    }

    fn near_wall(&self) -> Vec<usize> {
        (0..self.p.n_fluid)
            .filter(|&i| self.nl.of(i).iter().any(|&j| !self.p.is_fluid(j as usize)))
            .collect()
    }
}

fn channel() -> Scene {
    common::scene(
        r#"
name = "channel"
[fluid]
density = 1000.0
viscosity = 1.0e-3
[domain]
min = [0.0, 0.0]
max = [0.2, 0.1]
[domain.sides]
bottom = { condition = "no-slip" }
right = { condition = "periodic" }
top = { condition = "no-slip" }
left = { condition = "periodic" }
[resolution]
spacing = 0.005
[time]
end = 1.0
[scales]
speed = 1.0e-3
"#,
    )
}

fn cylinder() -> Scene {
    common::scene(&common::boxed(
        0.1,
        81,
        "[[walls]]\nshape = \"circle\"\ncondition = \"no-slip\"\ncenter = [0.05, 0.05]\nradius = 0.015\n",
    ))
}

#[test]
fn flat_wall_shepard_equals_the_interior_value() {
    let s = setup(channel());
    let interior = s.interior();
    let near = s.near_wall();
    assert!(
        near.len() >= 2 * 40 * 2,
        "three rows per wall are near it: {}",
        near.len()
    );
    for i in near {
        let with = s.shepard(i, true);
        assert!(
            (with - interior).abs() < 1e-12,
            "particle {i} at {}: {with} vs {interior}",
            s.p.position[i]
        );
        let without = s.shepard(i, false);
        let first_row = s.p.position[i].y.min(0.1 - s.p.position[i].y) < 1.5 * s.scene.dx;
        assert!(
            without <= interior + 1e-12 && (!first_row || without < interior - 1e-3),
            "{without}"
        );
    }
}

#[test]
fn corner_shepard_is_close_and_symmetric() {
    let s = setup(common::cavity(&["resolution.particles=41"]));
    let interior = s.interior();
    let dx = s.scene.dx;
    let at = |x: f64, y: f64| {
        (0..s.p.n_fluid)
            .find(|&i| (s.p.position[i] - DVec2::new(x, y)).length() < 1e-9)
            .unwrap()
    };
    for a in 1..=3 {
        for b in 1..=3 {
            let i = at(a as f64 * dx, b as f64 * dx);
            let j = at(b as f64 * dx, a as f64 * dx);
            let (with, without) = (s.shepard(i, true), s.shepard(i, false));
            eprintln!(
                "corner ({a},{b}): with {with:.5} without {without:.5} interior {interior:.5}"
            );
            assert!(
                (with - s.shepard(j, true)).abs() < 1e-12,
                "mirror symmetry about the bisector"
            );
            assert!(
                (with - interior).abs() <= (without - interior).abs() + 1e-12,
                "ghosts help at ({a}, {b})"
            );
            assert!((with - interior).abs() < 0.01, "({a}, {b}): {with}");
            if (a, b) == (1, 1) {
                assert!(
                    with > without + 1e-3,
                    "the corner particle gains from its ghosts"
                );
            }
            for g in s.ghosts.of(i) {
                let x = s.p.position[i] - g.offset;
                assert!(
                    x.x < 0.5 * dx || x.y < 0.5 * dx,
                    "ghost at {x} lies outside the fluid"
                );
            }
        }
    }
}

/// A cylinder of radius R with wall particles on it and fluid on rings at R + k dx: the
/// layout that conforms to the wall, so that what is measured is the ghost rule itself.
fn ring_layout(radius: f64, dx: f64, rings: usize) -> (Setup, Vec<usize>) {
    let scene = cylinder();
    let ring = |r: f64| {
        let n = (std::f64::consts::TAU * r / dx).round() as usize;
        (0..n).map(move |k| {
            let a = std::f64::consts::TAU * (k as f64 + 0.5 * (r / dx).round()) / n as f64;
            DVec2::new(a.cos(), a.sin())
        })
    };
    let c = DVec2::splat(0.05);
    let mut position = Vec::new();
    let mut ring_of = Vec::new();
    for k in 1..=rings {
        let r = radius + k as f64 * dx;
        for e in ring(r) {
            position.push(c + e * r);
            ring_of.push(k);
        }
    }
    let n_fluid = position.len();
    let mut wall_normal = Vec::new();
    for e in ring(radius) {
        position.push(c + e * radius);
        wall_normal.push(e);
    }
    let n = position.len();
    let p = Particles {
        n_fluid,
        position,
        velocity: vec![DVec2::ZERO; n],
        pressure: vec![0.0; n],
        mass: vec![1000.0 * dx * dx; n],
        density: vec![1000.0; n],
        wall_condition: vec![tangent::sph::boundary::WallCondition::NoSlip; n - n_fluid],
        wall_corner: vec![false; n - n_fluid],
        wall_normal,
    };
    let nl = NeighbourLists::build(&scene.domain, scene.kernel.support(), &p.position, 96).unwrap();
    let ghosts = mbt_ghosts(&p, &nl, &scene.domain, scene.kernel.support());
    (
        Setup {
            scene,
            p,
            nl,
            ghosts,
        },
        ring_of,
    )
}

#[test]
fn circle_shepard_is_close_to_the_interior_value() {
    let dx = 0.1 / 80.0;
    let radius = 0.015;
    let (s, ring_of) = ring_layout(radius, dx, 8);
    let c = DVec2::splat(0.05);
    // Rings 6 to 8 see no wall: their sum is the interior value of this layout.
    let far: Vec<f64> = (0..s.p.n_fluid)
        .filter(|&i| ring_of[i] == 6)
        .map(|i| s.shepard(i, false))
        .collect();
    let interior = far.iter().sum::<f64>() / far.len() as f64;
    let mut worst_with = 0.0f64;
    let mut worst_without = 0.0f64;
    for i in (0..s.p.n_fluid).filter(|&i| ring_of[i] <= 3) {
        worst_with = worst_with.max((s.shepard(i, true) - interior).abs());
        worst_without = worst_without.max((s.shepard(i, false) - interior).abs());
        for g in s.ghosts.of(i) {
            let x = s.p.position[i] - g.offset;
            assert!(
                (x - c).length() < radius,
                "ghost at {x} is not inside the cylinder"
            );
        }
    }
    eprintln!(
        "circle: interior {interior:.4}, worst |C - C_interior| with ghosts {worst_with:.4}, without {worst_without:.4}"
    );
    // Mirrored about a convex wall, the images of a ring at R + k dx are denser than a
    // lattice would be at R - k dx, so MBT over-fills slightly (2.5 % measured at
    // R = 12 dx); the truncation it replaces is 0.5 %, since the quintic weight beyond 2h is
    // small. Both stay within a few per cent.
    assert!(worst_with < 0.03, "{worst_with}");
    assert!(worst_without < 0.03, "{worst_without}");
}

fn assert_symmetric_couplings(s: &Setup) {
    let k = &s.scene.kernel;
    // (receiver, mother) -> (count, sum of share W)
    let mut map: HashMap<(u32, u32), (usize, f64)> = HashMap::new();
    for i in 0..s.p.n_fluid {
        for g in s.ghosts.of(i) {
            let e = map.entry((i as u32, g.mother)).or_default();
            e.0 += 1;
            e.1 += g.share * k.w(g.offset.length());
        }
    }
    assert!(!map.is_empty());
    for (&(i, j), &(n, w)) in &map {
        let &(m, v) = map
            .get(&(j, i))
            .unwrap_or_else(|| panic!("{i} sees ghosts of {j} but not the reverse"));
        assert_eq!(n, m, "n_ij != n_ji for ({i}, {j})");
        assert!(
            (w - v).abs() <= 1e-12 * w.abs().max(v.abs()),
            "({i}, {j}): {w} vs {v}"
        );
    }
}

#[test]
fn ghost_couplings_are_symmetric() {
    assert_symmetric_couplings(&setup(common::cavity(&["resolution.particles=41"])));
    assert_symmetric_couplings(&setup(cylinder()));
}
