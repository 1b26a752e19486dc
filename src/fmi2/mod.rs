//! The FMI 2.0 FMU (Model Exchange and Co-Simulation in one library, modelIdentifier
//! `LaminatedFin`):
//!
//! - [`variables`]: THE table of variables (one per film refinement), generated from the
//!   physics parameters.
//! - [`model_description`]: renders modelDescription.xml from the table.
//! - [`refinement`]: the film refinement of an instance, read from its resources at
//!   fmi2Instantiate and checked against the GUID (one build serves every refinement).
//! - [`instance`]: the safe instance and the FMI state machine.
//! - [`ffi`]: every `fmi2*` C function; the only unsafe code of the crate.

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod model_description;
pub mod refinement;
pub mod variables;
