//! The lid-driven cavity against Ghia et al. (1982): centre-line profiles sampled from the
//! particles and their errors at Ghia's points.

use super::ghia::{self, Profile};
use super::linf_l2;
use super::sample::sample_velocity;
use crate::particles::Particles;
use crate::scene::Scene;
use glam::DVec2;
use serde::Serialize;

/// One centre line: coordinates and velocities normalised by L and U.
#[derive(Clone, Debug, Serialize)]
pub struct CentreLine {
    pub coordinate: Vec<f64>,
    pub value: Vec<f64>,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct CavityErrors {
    pub u_centerline_linf: f64,
    pub u_centerline_l2: f64,
    pub v_centerline_linf: f64,
    pub v_centerline_l2: f64,
    /// Ghia points compared per profile (the two wall points, where the value is the
    /// boundary condition itself, are left out).
    pub points_compared: usize,
}

#[derive(Clone, Debug)]
pub struct CavityComparison {
    /// u / U against y / L on x = L/2.
    pub u: CentreLine,
    /// v / U against x / L on y = L/2.
    pub v: CentreLine,
    /// Ghia's points (coordinate, value) and the SPH value sampled at each.
    pub ghia_u: Vec<(f64, f64, f64)>,
    pub ghia_v: Vec<(f64, f64, f64)>,
    /// Errors, if Ghia has data at this Re.
    pub errors: Option<CavityErrors>,
}

fn line(particles: &Particles, scene: &Scene, profile: Profile, coords: &[f64]) -> Vec<f64> {
    let (min, size) = (scene.domain.min, scene.domain.size());
    let points: Vec<DVec2> = coords
        .iter()
        .map(|&c| match profile {
            Profile::U => min + DVec2::new(0.5 * size.x, c * size.y),
            Profile::V => min + DVec2::new(c * size.x, 0.5 * size.y),
        })
        .collect();
    sample_velocity(particles, scene, &points)
        .into_iter()
        .map(|v| match profile {
            Profile::U => v.x / scene.speed_scale,
            Profile::V => v.y / scene.speed_scale,
        })
        .collect()
}

/// Samples both centre lines at 101 points and at Ghia's points.
pub fn compare(particles: &Particles, scene: &Scene, reynolds: Option<u32>) -> CavityComparison {
    let dense: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
    let u = CentreLine {
        value: line(particles, scene, Profile::U, &dense),
        coordinate: dense.clone(),
    };
    let v = CentreLine {
        value: line(particles, scene, Profile::V, &dense),
        coordinate: dense,
    };
    let at_points = |profile: Profile, table: Vec<(f64, f64)>| -> Vec<(f64, f64, f64)> {
        let coords: Vec<f64> = table.iter().map(|r| r.0).collect();
        let sampled = line(particles, scene, profile, &coords);
        table
            .iter()
            .zip(sampled)
            .map(|(r, s)| (r.0, r.1, s))
            .collect()
    };
    let (ghia_u, ghia_v) = reynolds
        .and_then(|re| Some((ghia::table(re, Profile::U)?, ghia::table(re, Profile::V)?)))
        .map(|(tu, tv)| (at_points(Profile::U, tu), at_points(Profile::V, tv)))
        .unwrap_or_default();
    let errors = (!ghia_u.is_empty()).then(|| {
        // The end points are the wall conditions themselves, not results.
        let interior = |t: &[(f64, f64, f64)]| {
            t.iter()
                .filter(|r| r.0 > 0.0 && r.0 < 1.0)
                .map(|r| r.2 - r.1)
                .collect::<Vec<_>>()
        };
        let (du, dv) = (interior(&ghia_u), interior(&ghia_v));
        let (u_linf, u_l2) = linf_l2(du.iter().copied());
        let (v_linf, v_l2) = linf_l2(dv.iter().copied());
        CavityErrors {
            u_centerline_linf: u_linf,
            u_centerline_l2: u_l2,
            v_centerline_linf: v_linf,
            v_centerline_l2: v_l2,
            points_compared: du.len(),
        }
    });
    CavityComparison {
        u,
        v,
        ghia_u,
        ghia_v,
        errors,
    }
}
