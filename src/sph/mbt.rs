//! The multiple boundary tangent (MBT) ghost rule of the seed (§2.3, steps 1-6), exactly as
//! DESIGN.md §4 states it, backend-free.
//!
//! For a receiver i (a fluid particle, or any point where a field is sampled):
//! - B(i): wall particles within the support of i;
//! - for b in B(i) and each fluid particle j within the support of b, the mirror image
//!   g = r_j - 2 ((r_j - r_b) . n_b) n_b is a ghost neighbour of i when |r_i - g| is inside
//!   the support and the mother j is itself inside the support of i (the corner rule);
//! - n_ij = how many b in B(i) give such a ghost of j; each of them carries m_j / n_ij;
//! - b mirrors only for receivers and mothers in front of its tangent (both, so that the
//!   decision for (i, j) is that for (j, i)): round a convex corner or a circle, a fluid
//!   particle behind a wall particle's tangent would be mirrored into the fluid, where
//!   real particles already fill the kernel (the seed's steps say "mirrored"; its ghosts
//!   are meant to lie outside the fluid);
//! - and only for receivers and mothers in its [`Shadow`], the fluid its tangent stands
//!   for: past a convex corner (a wall particle on b's tangent whose normal turns away
//!   along it) the tangent runs on through fluid, and the image of a particle beside the
//!   other face would land in the fluid next to its mother, at a distance that shrinks to
//!   nothing as the particle crosses the tangent. On a moving body the fluid streams past
//!   its corners, each crossing makes a ghost appear beside its mother, and the pressure
//!   solve answers that jump in the divergence with a spike over the whole face.
//!
//! Every "inside the support" test goes through [`within`], whose small margin makes the
//! decision for (i, j) and (j, i) agree on a lattice where ghosts sit exactly on the support
//! radius: reflection is an isometry, so the exact distances agree but their round-off may
//! not.

use glam::DVec2;

/// Relative margin of the support test (r < kappa h (1 - MARGIN)).
pub const MARGIN: f64 = 1e-9;

/// `|d| < support (1 - MARGIN)`.
#[inline]
pub fn within(d: DVec2, support: f64) -> bool {
    let s = support * (1.0 - MARGIN);
    d.length_squared() < s * s
}

/// Mirror image of the point `p` about the tangent line through `b` with unit normal `n`.
#[inline]
pub fn mirror(p: DVec2, b: DVec2, n: DVec2) -> DVec2 {
    p - 2.0 * (p - b).dot(n) * n
}

/// One ghost neighbour of a receiver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ghost {
    /// The fluid particle mirrored.
    pub mother: u32,
    /// The wall particle whose tangent it was mirrored about.
    pub wall: u32,
    /// r_i - r_g, the receiver minus the ghost.
    pub offset: DVec2,
    /// 1 / n_ij: the ghost's share of its mother's mass.
    pub share: f64,
}

/// A candidate near the receiver, as the vector from the receiver to it (minimum image).
#[derive(Clone, Copy, Debug)]
pub struct Near {
    pub index: u32,
    pub d: DVec2,
}

/// A wall particle near the receiver: its index, the vector from the receiver to it, its
/// unit normal (into the fluid) and its shadow.
#[derive(Clone, Copy, Debug)]
pub struct NearWall {
    pub index: u32,
    pub d: DVec2,
    pub normal: DVec2,
    pub shadow: Shadow,
}

/// The fluid a wall particle's tangent stands for, bounded by the convex corners within
/// a support of it: a face particle's tangent ends at the corners on it (`lo`, `hi`: the
/// corners' places along the tangent, the direction `normal.perp()`); a convex corner's
/// own (bisector) tangent stands for the fluid in front of both faces that meet there
/// (`faces`: the normals of the face particles whose tangents run into it). It depends on
/// the wall particle and its wall neighbours alone, so that the decision for a pair
/// (i, j) is that for (j, i). A straight wall, a concave corner and a circle (whose
/// neighbours are off its tangent) cast no bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shadow {
    pub lo: f64,
    pub hi: f64,
    pub faces: [DVec2; 2],
    pub n_faces: u32,
}

impl Shadow {
    /// No bound.
    pub const OPEN: Shadow = Shadow {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        faces: [DVec2::ZERO; 2],
        n_faces: 0,
    };

    /// The shadow of the wall particle with unit normal `normal` from its wall neighbours
    /// within the support: (the vector from it to the neighbour, the neighbour's normal).
    pub fn of(
        normal: DVec2,
        neighbours: impl IntoIterator<Item = (DVec2, DVec2)>,
        support: f64,
    ) -> Shadow {
        let tol = LINE * support;
        let tangent = normal.perp();
        let mut shadow = Shadow::OPEN;
        for (r, n) in neighbours {
            if !within(r, support) || r.length() <= tol {
                continue;
            }
            // The neighbour is a corner on this particle's tangent that turns away.
            if r.dot(normal).abs() <= tol && n.dot(r) > tol {
                let t = r.dot(tangent);
                if t > 0.0 {
                    shadow.hi = shadow.hi.min(t);
                } else {
                    shadow.lo = shadow.lo.max(t);
                }
            }
            // This particle is a corner on the neighbour's tangent, turning away from it.
            let known = shadow.faces[..shadow.n_faces as usize]
                .iter()
                .any(|f| f.dot(n) > 1.0 - MARGIN);
            if r.dot(n).abs() <= tol && normal.dot(-r) > tol && !known && shadow.n_faces < 2 {
                shadow.faces[shadow.n_faces as usize] = n;
                shadow.n_faces += 1;
            }
        }
        shadow
    }

    /// How much of the point `x` (from the wall particle, whose unit normal is `normal`)
    /// the tangent stands for: 1 inside the shadow, falling smoothly to 0 over the last
    /// `blend` before each bound, so that a particle moving past a corner passes from one
    /// tangent's images to the other's without a jump. Exactly 1 where there is no bound.
    #[inline]
    pub fn weight(&self, x: DVec2, normal: DVec2, blend: f64) -> f64 {
        let t = x.dot(normal.perp());
        let mut w = 1.0;
        if self.hi.is_finite() {
            w *= ramp((self.hi - t) / blend);
        }
        if self.lo.is_finite() {
            w *= ramp((t - self.lo) / blend);
        }
        for n in &self.faces[..self.n_faces as usize] {
            w *= ramp(x.dot(*n) / blend);
        }
        w
    }
}

/// 0 below 0, 1 above 1, a smooth step between.
#[inline]
fn ramp(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// The width over which a shadow's weight falls to 0 at a bound, as a fraction of the
/// support: about a spacing.
pub const BLEND: f64 = 0.25;

/// The least weight an image keeps: below it, where f32 and f64 may disagree on whether
/// a particle lies on a shadow's bound, the image is dropped on both backends.
pub const MIN_WEIGHT: f64 = 1e-6;

/// How far off a wall particle's tangent, as a fraction of the support, a neighbour still
/// counts as on it: far above the round-off of a moving wall's places in f32, far below
/// how far a circle's next particle lies off the tangent (dx / D, 0.07 dx at
/// D = 13.3 dx).
pub const LINE: f64 = 1e-4;

/// Which wall tangents a receiver's ghosts are mirrored about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GhostRule {
    /// The tangent of every wall particle in the support (MBT, the seed's method).
    MultipleTangents,
    /// Only the tangent of the wall particle nearest the receiver (Morris et al. 1997).
    SingleTangent,
}

impl GhostRule {
    /// Narrows the receiver's walls to those the rule mirrors about: for a single tangent
    /// the nearest (ties to the lower index, so that the choice is the GPU's too).
    pub fn select(self, walls: &mut Vec<NearWall>) {
        if self == GhostRule::SingleTangent
            && let Some(nearest) = walls.iter().copied().min_by(|a, b| {
                a.d.length_squared()
                    .total_cmp(&b.d.length_squared())
                    .then(a.index.cmp(&b.index))
            })
        {
            walls.clear();
            walls.push(nearest);
        }
    }
}

/// Appends the MBT ghosts of one receiver to `out`.
///
/// `fluids` are the fluid particles near the receiver (a fluid receiver lists itself with
/// d = 0: its own mirror images are ghosts too), `walls` the wall particles near it. The
/// receiver sits at the origin of both lists.
pub fn ghosts_for_receiver(
    support: f64,
    fluids: &[Near],
    walls: &[NearWall],
    out: &mut Vec<Ghost>,
) {
    let front = MARGIN * support;
    // Only tangents the receiver is in front of: behind one (round a convex corner or a
    // circle), its half-plane is fluid, not wall.
    let facing = |b: &&NearWall| within(b.d, support) && -b.d.dot(b.normal) > front;
    let blend = BLEND * support;
    for j in fluids.iter().filter(|j| within(j.d, support)) {
        let first = out.len();
        let mut total = 0.0;
        for b in walls.iter().filter(facing) {
            // A mother behind (or on) the tangent would be mirrored into the fluid.
            if !within(j.d - b.d, support) || (j.d - b.d).dot(b.normal) <= front {
                continue;
            }
            let weight = b.shadow.weight(-b.d, b.normal, blend)
                * b.shadow.weight(j.d - b.d, b.normal, blend);
            let g = mirror(j.d, b.d, b.normal);
            if weight > MIN_WEIGHT && within(g, support) {
                total += weight;
                out.push(Ghost {
                    mother: j.index,
                    wall: b.index,
                    offset: -g,
                    share: weight,
                });
            }
        }
        // n_ij images share the mother's mass; near a corner, where the weights fall,
        // their sum may be less than one image's, and then each keeps its weight.
        if total > 1.0 {
            for g in &mut out[first..] {
                g.share /= total;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wall particles of a square of side 1 at spacing 0.1 (corners with bisector
    /// normals, pointing out of the square into the fluid) near its corner (1, 1).
    fn square_corner() -> Vec<(DVec2, DVec2)> {
        let mut walls = Vec::new();
        for k in 0..5 {
            let y = 1.0 - 0.1 * f64::from(k);
            walls.push((DVec2::new(1.0, y), DVec2::X));
            walls.push((DVec2::new(y, 1.0), DVec2::Y));
        }
        walls.retain(|(p, _)| *p != DVec2::ONE);
        walls.push((DVec2::ONE, DVec2::ONE.normalize()));
        walls
    }

    fn shadow_at(walls: &[(DVec2, DVec2)], at: DVec2, support: f64) -> (DVec2, Shadow) {
        let normal = walls.iter().find(|w| w.0 == at).unwrap().1;
        let others = walls.iter().map(|&(p, n)| (p - at, n));
        (normal, Shadow::of(normal, others, support))
    }

    #[test]
    fn a_face_stands_for_the_fluid_up_to_its_convex_corner() {
        let walls = square_corner();
        let support = 0.35;
        let blend = BLEND * support;
        // The face x = 1 below the corner: its tangent ends 0.2 above it.
        let (n, face) = shadow_at(&walls, DVec2::new(1.0, 0.8), support);
        assert!(
            (face.hi - 0.2).abs() < 1e-12 && face.lo == f64::NEG_INFINITY,
            "{face:?}"
        );
        assert_eq!(face.n_faces, 0);
        assert_eq!(face.weight(DVec2::new(0.1, 0.0), n, blend), 1.0);
        // Past the corner it stands for nothing.
        assert_eq!(face.weight(DVec2::new(0.05, 0.25), n, blend), 0.0);
        // The corner's own tangent stands for the fluid in front of both faces.
        let (n, corner) = shadow_at(&walls, DVec2::ONE, support);
        assert_eq!(corner.n_faces, 2, "{corner:?}");
        assert_eq!(corner.weight(DVec2::new(0.2, 0.2), n, blend), 1.0);
        assert_eq!(corner.weight(DVec2::new(0.2, -0.05), n, blend), 0.0);
        assert_eq!(corner.weight(DVec2::new(-0.05, 0.2), n, blend), 0.0);
        // Between, the weight falls without a jump.
        let steps: Vec<f64> = (0..=100)
            .map(|k| face.weight(DVec2::new(0.1, 0.1 + 0.002 * f64::from(k)), DVec2::X, blend))
            .collect();
        assert!(steps.windows(2).all(|w| w[1] <= w[0] && w[0] - w[1] < 0.05));
    }

    #[test]
    fn straight_walls_and_concave_corners_cast_no_bound() {
        let support = 0.35;
        let wall: Vec<(DVec2, DVec2)> = (-3..=3)
            .map(|k| (DVec2::new(0.1 * f64::from(k), 0.0), DVec2::Y))
            .collect();
        let (_, flat) = shadow_at(&wall, DVec2::ZERO, support);
        assert_eq!(flat, Shadow::OPEN);
        // The inside of a box corner: the fluid lies in the quadrant x, y > 0.
        let mut walls: Vec<(DVec2, DVec2)> = (1..4)
            .flat_map(|k| {
                let s = 0.1 * f64::from(k);
                [
                    (DVec2::new(s, 0.0), DVec2::Y),
                    (DVec2::new(0.0, s), DVec2::X),
                ]
            })
            .collect();
        walls.push((DVec2::ZERO, DVec2::ONE.normalize()));
        for at in [DVec2::ZERO, DVec2::new(0.1, 0.0), DVec2::new(0.0, 0.2)] {
            assert_eq!(shadow_at(&walls, at, support).1, Shadow::OPEN, "{at}");
        }
    }

    #[test]
    fn mirror_is_an_isometry_about_the_line() {
        let b = DVec2::new(0.2, 0.1);
        let n = DVec2::new(1.0, 1.0).normalize();
        let p = DVec2::new(0.5, -0.3);
        let g = mirror(p, b, n);
        assert!(((p - b).dot(n) + (g - b).dot(n)).abs() < 1e-15);
        assert!((mirror(g, b, n) - p).length() < 1e-15);
    }
}
