//! The flow drive: a body force along x set every step so that the fluid's mean velocity
//! reaches a target (the cylinder's Re_D is set by its mean velocity, and a fixed force
//! would approach it only on the drag's time scale U / (2 F), thousands of seconds).
//!
//! A proportional-integral controller on the mean velocity U_b:
//! F = I + 2 (U - U_b) / tau, dI/dt = (U - U_b) / tau^2, which for a drag-free channel
//! (dU_b/dt = F) is a critically damped response with time constant tau. At steady state
//! F balances the drag, so F times the fluid mass is the force on the obstacles.

/// The controller's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowDrive {
    /// Target mean velocity along x, m/s.
    pub target: f64,
    /// Response time tau, s.
    pub response_time: f64,
    /// The integral term I, m/s^2 (starts at the case's body force).
    pub integral: f64,
}

impl FlowDrive {
    /// The force of the next step, from the mean velocity now, advancing the integral by dt.
    pub fn force(&mut self, mean_velocity: f64, dt: f64) -> f64 {
        let error = self.target - mean_velocity;
        let tau = self.response_time;
        self.integral += dt * error / (tau * tau);
        self.integral + 2.0 * error / tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frictionless_channel_settles_on_the_target() {
        let mut d = FlowDrive {
            target: 1.0,
            response_time: 10.0,
            integral: 0.0,
        };
        let (mut u, dt) = (0.0, 0.01);
        let mut peak: f64 = 0.0;
        for _ in 0..20_000 {
            u += dt * d.force(u, dt);
            peak = peak.max(u);
        }
        assert!((u - 1.0).abs() < 1e-6, "{u}");
        // Critically damped: a small overshoot from the integral term only.
        assert!(peak < 1.15, "{peak}");
    }
}
