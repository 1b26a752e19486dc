//! The FMI 2.0 FMU (Model Exchange and Co-Simulation in one library, modelIdentifier
//! `LaminatedFin`):
//!
//! - [`variables`]: THE table of variables, generated from the physics parameters.
//! - [`model_description`]: renders modelDescription.xml from the table.
//! - [`instance`]: the safe instance and the FMI state machine.
//! - [`ffi`]: every `fmi2*` C function; the only unsafe code of the crate.

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod model_description;
pub mod variables;
