//! The laminated fin robot: a rigid fin on a motor joint inside a closed loop of massless film
//! links with passive elastic joints, pushed through penalty contacts, with one-sided drag on
//! the film and the enclosed fluid's inertia on the fin (`docs/model.md` states the model).
//!
//! - [`model`]: the physics (parameters, state, the stages, derivatives).
//! - [`integrate`]: RK-Gill, RK4 and Dormand-Prince, and the [`integrate::Simulator`].
//! - [`servo`]: the chapter's PD servo, outside the plant.
//! - [`experiment`]: the chapter's experiment (servo + plant) and its summary figures.
//! - [`text`]: numbers as text.
//! - [`fmi`]: the FMI layer's core (variable tables, models, state machines), for both versions.
//! - [`fmi2`]: the FMI 2.0 FMUs (Model Exchange and Co-Simulation): its C functions are unsafe.
//! - [`fmi3`]: the FMI 3.0 FMUs (Model Exchange and Co-Simulation): its C functions are unsafe.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod experiment;
pub mod fmi;
pub mod fmi2;
pub mod fmi3;
pub mod integrate;
pub mod model;
pub mod servo;
pub mod text;
