//! The FMI 2.0 FMUs: one library serves three models, each an FMU of its own (Model Exchange
//! and Co-Simulation), through one FMI layer written once:
//!
//! - [`variables`]: the variable table of an FMU, from which everything else is read.
//! - [`model_description`]: renders modelDescription.xml from a table.
//! - [`model`]: what a model provides to the layer ([`model::FmuModel`]).
//! - [`instance`]: the safe instance: the FMI state machine, the argument checks, the FMU
//!   states and the logging.
//! - [`ffi`]: every `fmi2*` C function; the only unsafe code of the crate.
//! - [`models`]: the models (`LaminatedFin`, `Servo`, `Hull`) and which GUID is which.

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod model;
pub mod model_description;
pub mod models;
pub mod variables;
