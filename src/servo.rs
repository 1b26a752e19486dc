//! The chapter's servo (Section 4), outside the plant: a PD law on a sinusoidal reference,
//! saturated at the actuator's limit. The plant's input is the torque it returns.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// PD servo with saturation and the reference
/// `theta_d(t) = center - amplitude * shape(2 pi f t)`, where `shape` is the sine, or, with a
/// squareness `s > 0`, `tanh(s sin(phase)) / tanh(s)`: the same amplitude and period, flatter
/// at the turns and steeper between them (a square wave as `s` grows).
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
    /// Squareness of the reference's shape [1] (0: the chapter's sine).
    pub squareness: f64,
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
            squareness: 0.0,
        }
    }
}

impl Servo {
    /// Desired fin angle at time t [rad].
    pub fn reference(&self, t: f64) -> f64 {
        self.center - self.amplitude * self.shape(2.0 * PI * self.frequency * t)
    }

    /// The reference's shape at a phase [rad]: a function of period 2 pi from -1 to 1, the
    /// sine itself at squareness 0.
    pub fn shape(&self, phase: f64) -> f64 {
        let s = self.squareness;
        if s == 0.0 {
            phase.sin()
        } else {
            (s * phase.sin()).tanh() / s.tanh()
        }
    }

    /// The PD torque before saturation toward a given reference angle [N m].
    pub fn unsaturated_command(&self, reference: f64, theta: f64, omega: f64) -> f64 {
        self.kp * (reference - theta) - self.kd * omega
    }

    /// The saturated torque command toward a given reference angle [N m].
    pub fn command(&self, reference: f64, theta: f64, omega: f64) -> f64 {
        self.unsaturated_command(reference, theta, omega)
            .clamp(-self.tau_max, self.tau_max)
    }

    /// The saturated torque command [N m].
    pub fn torque(&self, t: f64, theta: f64, omega: f64) -> f64 {
        self.command(self.reference(t), theta, omega)
    }

    /// True when the PD torque is at or beyond the limit.
    pub fn saturates(&self, t: f64, theta: f64, omega: f64) -> bool {
        self.saturates_toward(self.reference(t), theta, omega)
    }

    /// True when the PD torque toward a given reference angle is at or beyond the limit.
    pub fn saturates_toward(&self, reference: f64, theta: f64, omega: f64) -> bool {
        self.unsaturated_command(reference, theta, omega).abs() >= self.tau_max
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

    #[test]
    fn the_command_is_the_pd_law_clamped_both_ways() {
        let s = Servo::default();
        // Inside the limits: K_P (ref - theta) - K_D omega = 30 * 0.001 - 0.1 * 0.01.
        let pd = s.command(1.0, 0.999, 0.01);
        assert!((pd - 0.029).abs() < 1e-15, "{pd}");
        assert_eq!(s.unsaturated_command(1.0, 0.999, 0.01), pd);
        // Past them, on either side.
        assert_eq!(s.command(0.0, 1.0, 0.0), -s.tau_max);
        assert_eq!(s.command(1.0, 0.0, 0.0), s.tau_max);
        assert_eq!(s.command(1.0, 1.0, 1.0), -s.tau_max.min(s.kd));
    }

    #[test]
    fn a_square_reference_keeps_the_amplitude_and_flattens_the_turns() {
        let sine = Servo::default();
        let square = Servo {
            squareness: 3.0,
            ..sine
        };
        // The same extremes, at the same instants (f = 2 Hz: a quarter period is 0.125 s) ...
        for t in [0.125, 0.375] {
            assert!((square.reference(t) - sine.reference(t)).abs() < 1e-15);
        }
        assert_eq!(square.reference(0.0), FRAC_PI_2);
        // ... but further from the centre in between: at 1/12 of the period sin = 1/2, and
        // tanh(1.5) / tanh(3) = 0.9101.
        let t = 1.0 / 24.0;
        let (a, b) = (
            FRAC_PI_2 - sine.reference(t),
            FRAC_PI_2 - square.reference(t),
        );
        assert!((a / sine.amplitude - 0.5).abs() < 1e-12, "{a}");
        assert!(
            (b / sine.amplitude - 1.5f64.tanh() / 3.0f64.tanh()).abs() < 1e-12,
            "{b}"
        );
        // Odd and of period 2 pi.
        for phase in [0.3, 1.1, 2.9] {
            assert_eq!(square.shape(-phase), -square.shape(phase));
            assert!((square.shape(phase + 2.0 * PI) - square.shape(phase)).abs() < 1e-14);
        }
    }
}
