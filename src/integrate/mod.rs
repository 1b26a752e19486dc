//! Integrators (tableaux as constants, a generic explicit step) and the [`Simulator`] that
//! advances the model from t to t + H in internal steps.

pub mod rk;
pub mod simulator;
pub mod stiffness;
pub mod tableau;

pub use simulator::{Energy, SimError, Simulator, Stats};
