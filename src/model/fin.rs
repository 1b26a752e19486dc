//! The fin equation only (Eqs. 1-5): `(I_R + I_F) d2theta/dt2 = tau_A + tau_p`, and with the
//! outer water's reactive force (k_A > 0) `(I_R + I_F + I_A) d2theta/dt2 = tau_A + tau_p +
//! tau_R` (see `reactive`).
//!
//! As in the chapter, dI_F/dt is left out of the fin equation; the energy account carries the
//! power `1/2 dI_F/dt omega^2` that this leaves unbalanced (see `dynamics::Powers`).

/// The actuator torque actually applied: the input clamped to +-tau_max [N m].
pub fn applied_torque(tau_in: f64, tau_max: f64) -> f64 {
    tau_in.clamp(-tau_max, tau_max)
}

/// The outer water's part of the fin equation: its added inertia I_A and its torque tau_R.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OuterTerms {
    /// Added moment of inertia I_A [kg m^2].
    pub inertia: f64,
    /// The stream's torque tau_R [N m].
    pub torque: f64,
}

/// Angular acceleration of the fin [rad/s^2]; `outer` None is the chapter's equation, to the
/// bit.
pub fn fin_acceleration(
    inertia_fin: f64,
    inertia_fluid: f64,
    tau_applied: f64,
    tau_p: f64,
    outer: Option<OuterTerms>,
) -> f64 {
    match outer {
        None => (tau_applied + tau_p) / (inertia_fin + inertia_fluid),
        Some(o) => (tau_applied + tau_p + o.torque) / (inertia_fin + inertia_fluid + o.inertia),
    }
}
