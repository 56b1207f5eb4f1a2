//! Wall boundary conditions and the field values they give MBT ghosts (seed §2.3, Eq. 20).

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// How a wall acts on the velocity of the fluid next to it (`condition = "..."`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallCondition {
    /// v = v_wall at the wall: ghost v_g = 2 v_b - v_j (Eq. 20 with d_bf = d_bg).
    NoSlip,
    /// Zero normal velocity relative to the wall and zero shear (symmetry walls):
    /// the ghost reflects the normal component about the wall velocity.
    FreeSlip,
    /// Zero normal gradient of every field: the ghost copies its mother.
    ZeroGradient,
}

impl WallCondition {
    pub fn name(self) -> &'static str {
        match self {
            WallCondition::NoSlip => "no-slip",
            WallCondition::FreeSlip => "free-slip",
            WallCondition::ZeroGradient => "zero-gradient",
        }
    }

    /// Velocity of the ghost of a fluid particle with velocity `v_mother`, mirrored about a
    /// wall particle moving with `v_wall` whose unit normal is `normal`.
    #[inline]
    pub fn ghost_velocity(self, v_mother: DVec2, v_wall: DVec2, normal: DVec2) -> DVec2 {
        match self {
            WallCondition::NoSlip => 2.0 * v_wall - v_mother,
            WallCondition::FreeSlip => {
                let rel = v_mother - v_wall;
                v_mother - 2.0 * rel.dot(normal) * normal
            }
            WallCondition::ZeroGradient => v_mother,
        }
    }

    /// Velocity a wall particle shows fluid particle `v_fluid` in the velocity sums
    /// (viscous, divergence, velocity gradient). A no-slip wall shows its own velocity. A
    /// free-slip or zero-gradient wall shows the fluid's own tangential velocity, so that
    /// it exerts no shear on the fluid (seed Eq. 21, du/dn = 0): seen at its own velocity
    /// it would act as a partly no-slip wall.
    #[inline]
    pub fn wall_velocity_seen(self, v_fluid: DVec2, v_wall: DVec2, normal: DVec2) -> DVec2 {
        match self {
            WallCondition::NoSlip => v_wall,
            WallCondition::FreeSlip | WallCondition::ZeroGradient => {
                let rel = v_fluid - v_wall;
                v_wall + rel - rel.dot(normal) * normal
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_average_of_mother_and_ghost_meets_the_condition() {
        let n = DVec2::new(0.6, 0.8);
        let vb = DVec2::new(0.3, -0.1);
        let vj = DVec2::new(1.0, 2.0);
        let mid = |c: WallCondition| 0.5 * (vj + c.ghost_velocity(vj, vb, n));
        assert!((mid(WallCondition::NoSlip) - vb).length() < 1e-15);
        assert!(((mid(WallCondition::FreeSlip) - vb).dot(n)).abs() < 1e-15);
        assert_eq!(WallCondition::ZeroGradient.ghost_velocity(vj, vb, n), vj);
    }

    #[test]
    fn free_slip_wall_shows_no_tangential_velocity_difference() {
        let n = DVec2::new(0.6, 0.8);
        let vb = DVec2::new(0.3, -0.1);
        let vi = DVec2::new(1.0, 2.0);
        let t = n.perp();
        let seen = WallCondition::FreeSlip.wall_velocity_seen(vi, vb, n);
        assert!((vi - seen).dot(t).abs() < 1e-15);
        assert!(((seen - vb).dot(n)).abs() < 1e-15);
        assert_eq!(WallCondition::NoSlip.wall_velocity_seen(vi, vb, n), vb);
    }
}
