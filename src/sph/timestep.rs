//! The adaptive time step (DESIGN.md §4, step 5): seed Eq. 15 plus the viscous and force
//! limits, capped by dt_max.

/// Which limit set the step, for diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DtLimit {
    Advection,
    Viscous,
    Force,
    Max,
}

/// dt = min(cfl h / max|v|, 0.125 h^2 / nu, 0.25 sqrt(h / |F|), dt_max).
pub fn time_step(
    cfl: f64,
    h: f64,
    max_speed: f64,
    nu: f64,
    max_force: f64,
    dt_max: f64,
) -> (f64, DtLimit) {
    let mut dt = dt_max;
    let mut limit = DtLimit::Max;
    let mut take = |candidate: f64, which: DtLimit| {
        if candidate.is_finite() && candidate < dt {
            dt = candidate;
            limit = which;
        }
    };
    if max_speed > 0.0 {
        take(cfl * h / max_speed, DtLimit::Advection);
    }
    if nu > 0.0 {
        take(0.125 * h * h / nu, DtLimit::Viscous);
    }
    if max_force > 0.0 {
        take(0.25 * (h / max_force).sqrt(), DtLimit::Force);
    }
    (dt, limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_limit_wins() {
        let (dt, l) = time_step(0.25, 1e-3, 1e-3, 1e-6, 0.0, 10.0);
        assert_eq!(l, DtLimit::Viscous);
        assert!((dt - 0.125).abs() < 1e-12);
        let (dt, l) = time_step(0.25, 1e-3, 1.0, 1e-9, 0.0, 10.0);
        assert_eq!(l, DtLimit::Advection);
        assert!((dt - 2.5e-4).abs() < 1e-15);
        assert_eq!(
            time_step(0.25, 1.0, 0.0, 0.0, 0.0, 0.5),
            (0.5, DtLimit::Max)
        );
    }
}
