//! The chapter's servo (Section 4), outside the plant: a PD law on a sinusoidal reference,
//! saturated at the actuator's limit. The plant's input is the torque it returns.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// PD servo with saturation and the reference `theta_d(t) = center - amplitude sin(2 pi f t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Servo {
    /// Proportional gain K_P [N m/rad] (30).
    pub kp: f64,
    /// Derivative gain K_D on the fin rate [N m s/rad] (0.1).
    pub kd: f64,
    /// Reference amplitude [rad] (pi/18, 10 degrees).
    pub amplitude: f64,
    /// Reference frequency f [Hz] (2).
    pub frequency: f64,
    /// Reference centre [rad] (pi/2).
    pub center: f64,
    /// Torque limit [N m] (0.0588).
    pub tau_max: f64,
}

impl Default for Servo {
    fn default() -> Self {
        Servo {
            kp: 30.0,
            kd: 0.1,
            amplitude: PI / 18.0,
            frequency: 2.0,
            center: FRAC_PI_2,
            tau_max: 0.0588,
        }
    }
}

impl Servo {
    /// Desired fin angle at time t [rad].
    pub fn reference(&self, t: f64) -> f64 {
        self.center - self.amplitude * (2.0 * PI * self.frequency * t).sin()
    }

    /// The PD torque before saturation [N m].
    pub fn unsaturated(&self, t: f64, theta: f64, omega: f64) -> f64 {
        self.kp * (self.reference(t) - theta) - self.kd * omega
    }

    /// The saturated torque command [N m].
    pub fn torque(&self, t: f64, theta: f64, omega: f64) -> f64 {
        self.unsaturated(t, theta, omega)
            .clamp(-self.tau_max, self.tau_max)
    }

    /// True when the PD torque is at or beyond the limit.
    pub fn saturates(&self, t: f64, theta: f64, omega: f64) -> bool {
        self.unsaturated(t, theta, omega).abs() >= self.tau_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_and_saturation() {
        let s = Servo::default();
        assert_eq!(s.reference(0.0), FRAC_PI_2);
        assert!((s.reference(0.125) - (FRAC_PI_2 - PI / 18.0)).abs() < 1e-12);
        assert_eq!(s.torque(0.0, 0.0, 0.0), s.tau_max);
        assert!(s.saturates(0.0, 0.0, 0.0));
        assert!(!s.saturates(0.0, FRAC_PI_2, 0.0));
    }
}
