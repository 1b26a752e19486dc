//! The physics, in safe Rust, with no FMI in sight: one physical stage per file.

pub mod bag;
mod chain;
pub mod contact;
pub mod drag;
pub mod dynamics;
pub mod film;
pub mod fin;
pub mod fluid;
pub mod params;
pub mod rates;
pub mod reactive;
pub mod state;
pub mod tangent;
pub mod vec2;

pub use dynamics::{
    derivatives, stored_energy, Inputs, Loads, Model, ModelError, Powers, Workspace,
};
pub use params::{Integrator, ParamError, Params, GF_CM2, REAL_PARAMS};
pub use state::State;
pub use tangent::{tangent, Tangent};
