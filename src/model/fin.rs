//! The fin equation only (Eqs. 1-5): `(I_R + I_F) d2theta/dt2 = tau_A + tau_p`.
//!
//! As in the chapter, dI_F/dt is left out of the fin equation; the energy account carries the
//! power `1/2 dI_F/dt omega^2` that this leaves unbalanced (see `dynamics::Powers`).

/// The actuator torque actually applied: the input clamped to +-tau_max [N m].
pub fn applied_torque(tau_in: f64, tau_max: f64) -> f64 {
    tau_in.clamp(-tau_max, tau_max)
}

/// Angular acceleration of the fin [rad/s^2].
pub fn fin_acceleration(inertia_fin: f64, inertia_fluid: f64, tau_applied: f64, tau_p: f64) -> f64 {
    (tau_applied + tau_p) / (inertia_fin + inertia_fluid)
}
