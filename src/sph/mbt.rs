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
//!   are meant to lie outside the fluid).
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

/// A wall particle near the receiver: its index, the vector from the receiver to it, and
/// its unit normal (into the fluid).
#[derive(Clone, Copy, Debug)]
pub struct NearWall {
    pub index: u32,
    pub d: DVec2,
    pub normal: DVec2,
}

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
    for j in fluids.iter().filter(|j| within(j.d, support)) {
        let first = out.len();
        for b in walls.iter().filter(facing) {
            // A mother behind (or on) the tangent would be mirrored into the fluid.
            if !within(j.d - b.d, support) || (j.d - b.d).dot(b.normal) <= front {
                continue;
            }
            let g = mirror(j.d, b.d, b.normal);
            if within(g, support) {
                out.push(Ghost {
                    mother: j.index,
                    wall: b.index,
                    offset: -g,
                    share: 0.0,
                });
            }
        }
        let n = out.len() - first;
        if n > 0 {
            let share = 1.0 / n as f64;
            for g in &mut out[first..] {
                g.share = share;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
