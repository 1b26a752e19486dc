//! The FMI 2.0 boundary: the `fmi2*` C functions ([`ffi`], the only unsafe code of the
//! version) and the FMI 2.0 `modelDescription.xml` ([`model_description`]), over the
//! version-independent core [`crate::fmi`]. The core's modules are re-exported here under
//! their FMI 2.0 paths, which the FMI 2.0 tests and tools use.

#[allow(unsafe_code)]
pub mod ffi;
pub mod model_description;

pub use crate::fmi::{instance, model, models, variables};
