//! The FMI layer's version-independent core, which the FMI 2.0 boundary ([`crate::fmi2`]) and
//! the FMI 3.0 boundary ([`crate::fmi3`]) both drive:
//!
//! - [`variables`]: the variable table of an FMU, from which everything else is read.
//! - [`arrays`]: the same table seen as FMI 3.0 variables (arrays of its scalars).
//! - [`model`]: what a model provides to the layer ([`model::FmuModel`]).
//! - [`instance`]: the safe instance: both versions' state machines (a mask per function),
//!   the argument checks, the FMU states and the logging.
//! - [`models`]: the models (`LaminatedFin`, `Servo`, `Hull`) and which GUID is which.
//!
//! The models do not know which version calls them; each boundary is a thin layer of C
//! functions over [`instance::Instance`], the only unsafe code of its version.

pub mod arrays;
pub mod instance;
pub mod model;
pub mod models;
pub mod variables;
