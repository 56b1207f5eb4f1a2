//! The fringe region (Spalart & Watmuff 1993; Nordström, Nordin & Henningson 1999, SIAM J.
//! Sci. Comput. 20): a band across a periodic flow where a forcing
//! a = lambda(x) (U - v) relaxes the velocity towards a uniform stream U, so that the flow
//! leaving one end of the period enters the other as a uniform stream again. A periodic
//! box then stands for an open one: the wake of an obstacle is damped before it comes round
//! and the obstacle meets the free stream its Reynolds number is built on.
//!
//! lambda(x) = rate sin^2(pi (x - start) / (end - start)) inside the band and 0 outside:
//! smooth at both edges, so that the forcing itself makes no sharp pressure jumps, and
//! over a band of length l a stream at speed U crosses it with its disturbance damped by
//! exp(-rate l / (2 U)).

use glam::DVec2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fringe {
    /// The band along x, m: start < end.
    pub start: f64,
    pub end: f64,
    /// The peak relaxation rate, 1/s.
    pub rate: f64,
    /// The stream the band restores, m/s.
    pub velocity: DVec2,
}

impl Fringe {
    /// lambda at `x` (a position inside the domain), 1/s.
    #[inline]
    pub fn rate_at(&self, x: f64) -> f64 {
        if x <= self.start || x >= self.end {
            return 0.0;
        }
        let s = (std::f64::consts::PI * (x - self.start) / (self.end - self.start)).sin();
        self.rate * s * s
    }

    /// The forcing on a particle at `position` moving at `velocity`, m/s^2.
    #[inline]
    pub fn acceleration(&self, position: DVec2, velocity: DVec2) -> DVec2 {
        self.rate_at(position.x) * (self.velocity - velocity)
    }

    /// The longest step at which the explicit forcing cannot overshoot the stream
    /// (lambda dt <= 1/2).
    pub fn dt_limit(&self) -> f64 {
        0.5 / self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band() -> Fringe {
        Fringe {
            start: 0.6,
            end: 0.9,
            rate: 2.0,
            velocity: DVec2::new(1.0, 0.0),
        }
    }

    #[test]
    fn the_rate_vanishes_outside_the_band_and_peaks_at_its_middle() {
        let f = band();
        assert_eq!(f.rate_at(0.3), 0.0);
        assert_eq!(f.rate_at(0.6), 0.0);
        assert_eq!(f.rate_at(0.95), 0.0);
        assert!((f.rate_at(0.75) - 2.0).abs() < 1e-12);
        assert!(f.rate_at(0.61) < 0.05 * 2.0);
    }

    #[test]
    fn the_forcing_relaxes_towards_the_stream() {
        let f = band();
        let a = f.acceleration(DVec2::new(0.75, 0.1), DVec2::new(0.5, 0.2));
        assert!((a - DVec2::new(1.0, -0.4)).length() < 1e-12);
        assert_eq!(
            f.acceleration(DVec2::new(0.75, 0.1), f.velocity),
            DVec2::ZERO
        );
    }

    #[test]
    fn a_stream_crossing_the_band_keeps_the_damping_the_docs_state() {
        // A disturbance carried at U through the band decays as exp(-rate l / (2 U)).
        let f = band();
        let (u, dt) = (1.0, 1e-5);
        let (mut x, mut w) = (f.start, 1.0);
        while x < f.end {
            w -= dt * f.rate_at(x) * w;
            x += u * dt;
        }
        let expected = (-f.rate * (f.end - f.start) / (2.0 * u)).exp();
        assert!((w - expected).abs() < 1e-4 * expected, "{w} {expected}");
    }
}
