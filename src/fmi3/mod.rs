//! The FMI 3.0 boundary: the `fmi3*` C functions ([`ffi`], the only unsafe code of the
//! version) and the FMI 3.0 `modelDescription.xml` ([`model_description`]), over the
//! version-independent core [`crate::fmi`] that FMI 2.0 uses too.

#[allow(unsafe_code)]
pub mod ffi;
pub mod model_description;
