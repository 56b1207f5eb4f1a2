//! The rectangular domain box with its periodic axes: minimum-image vectors and wrapping.

use glam::DVec2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    pub min: DVec2,
    pub max: DVec2,
    /// `[x, y]`: whether the axis is periodic.
    pub periodic: [bool; 2],
}

impl Domain {
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// The shortest vector equivalent to `d` under the periodic axes.
    #[inline]
    pub fn min_image(&self, mut d: DVec2) -> DVec2 {
        let size = self.size();
        for axis in 0..2 {
            if self.periodic[axis] {
                let l = size[axis];
                d[axis] -= l * (d[axis] / l).round();
            }
        }
        d
    }

    /// Brings a position back into the box along the periodic axes.
    #[inline]
    pub fn wrap(&self, mut p: DVec2) -> DVec2 {
        let size = self.size();
        for axis in 0..2 {
            if self.periodic[axis] {
                let l = size[axis];
                let mut x = (p[axis] - self.min[axis]).rem_euclid(l);
                if x >= l {
                    x -= l;
                }
                p[axis] = self.min[axis] + x;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_min_image_agree() {
        let d = Domain {
            min: DVec2::new(-1.0, 0.0),
            max: DVec2::new(2.0, 1.0),
            periodic: [true, false],
        };
        let p = d.wrap(DVec2::new(2.5, 0.3));
        assert!((p.x + 0.5).abs() < 1e-12 && p.y == 0.3);
        let m = d.min_image(DVec2::new(2.9, 0.4));
        assert!((m.x + 0.1).abs() < 1e-12 && m.y == 0.4);
    }
}
