//! The models the library serves, one FMU each, all through the one FMI layer: the GUID an
//! importer passes to fmi2Instantiate says which ([`resolve`]).
//!
//! - [`fin`]: the laminated fin (`LaminatedFin.fmu`), one table per film refinement.
//! - [`servo`]: the chapter's PD servo with its reference (`Servo.fmu`).
//! - [`hull`]: a one-degree-of-freedom hull in surge (`Hull.fmu`).
//! - [`small`]: what the small models share.
//!
//! The two small models are their equations ([`small::Equations`]) on a shared core
//! ([`small::Small`]); they describe their parameters with [`Param`].

pub mod fin;
pub mod hull;
pub mod servo;
pub mod small;

use super::instance::{FmiError, FmiResult, Resolved};
use super::variables::{Enumeration, Role, Table, Type, FIXED, TUNABLE};
use crate::model::params::Range;
pub use fin::refinement::Location;

/// The identifiers of the FMUs this library serves.
pub const IDENTIFIERS: [&str; 3] = [fin::MODEL_IDENTIFIER, servo::IDENTIFIER, hull::IDENTIFIER];

/// One parameter of a small model: real, or an enumeration (its value 1, 2, ... kept as a
/// real in the model's numbers), with its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// FMI name.
    pub name: &'static str,
    /// Unit (FMI notation).
    pub unit: &'static str,
    /// Display unit, if any.
    pub display_unit: Option<&'static str>,
    /// Meaning.
    pub description: &'static str,
    /// Start value.
    pub start: f64,
    /// The values it accepts (its modelDescription's `min` and `max`).
    pub range: Range,
    /// Whether it may change after initialisation.
    pub tunable: bool,
    /// An enumeration's type (its items valued 1, 2, ...; the range is theirs), or None for a
    /// real.
    pub enumeration: Option<Enumeration>,
}

impl Param {
    /// Checks a value against the range, as the fin's parameters are checked.
    pub fn check(&self, x: f64) -> FmiResult {
        if let Some(e) = self.enumeration {
            let n = e.items.len();
            return if x.fract() == 0.0 && (1.0..=n as f64).contains(&x) {
                Ok(())
            } else {
                Err(FmiError::error(format!(
                    "{}: {x} is no item of {} (1 to {n})",
                    self.name, e.name
                )))
            };
        }
        match self.range.refusal(x, self.unit) {
            None => Ok(()),
            Some(reason) => Err(FmiError::error(format!(
                "{}: {reason} (got {x})",
                self.name
            ))),
        }
    }
}

/// Appends parameters to a table, as `Role::Param(k)` in their order (an enumeration's type
/// to the table's enumerations).
pub fn push_params(t: &mut Table, params: &[Param]) {
    for (k, p) in params.iter().enumerate() {
        let declared = if p.tunable { TUNABLE } else { FIXED };
        let ty = match p.enumeration {
            Some(e) => {
                t.enumerations.push(e);
                Type::Enumeration(t.enumerations.len() - 1)
            }
            None => Type::Real,
        };
        let vr = t.push(
            p.name,
            p.description.to_string(),
            Role::Param(k),
            ty,
            declared,
            (p.unit, p.display_unit),
            Some(p.start),
        );
        if p.enumeration.is_none() {
            t.bound(vr, p.range);
        }
    }
}

/// A small model's table and GUID, built once.
pub struct Built {
    /// The table.
    pub table: Table,
    /// Its GUID.
    pub guid: String,
}

/// The model and table of the FMU being instantiated with `fmu_guid` and `location` (the
/// `fmuResourceLocation`, None when NULL): a small model whose GUID it is, or the fin (whose
/// refinement comes from its resources, checked against the GUID). Err: the message to log.
pub fn resolve(fmu_guid: &str, location: Option<&str>) -> Result<Resolved, String> {
    resolve_at(fmu_guid, Location::Uri(location))
}

/// [`resolve`] for either version's location: FMI 3.0 passes `resourcePath`, a native path.
pub fn resolve_at(fmu_guid: &str, location: Location) -> Result<Resolved, String> {
    for r in [servo::resolved(), hull::resolved()] {
        if r.guid == fmu_guid {
            let resources = location.dir().filter(|d| d.is_dir());
            return Ok(Resolved { resources, ..r });
        }
    }
    fin::refinement::resolve_at(fmu_guid, location)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_guid_names_its_own_model() {
        let g = [
            fin::refinement::guid_of_refinement(1).unwrap(),
            servo::resolved().guid,
            hull::resolved().guid,
        ];
        for (k, guid) in g.iter().enumerate() {
            let r = resolve(guid, None).unwrap();
            assert_eq!(r.table.info.identifier, IDENTIFIERS[k]);
            assert_eq!(&r.guid, guid);
        }
        let e = resolve("{00000000-0000-0000-0000-000000000000}", None).unwrap_err();
        assert!(e.contains("Servo") && e.contains("Hull"), "{e}");
    }

    #[test]
    fn parameter_bounds() {
        let p = Param {
            name: "M",
            unit: "kg",
            display_unit: None,
            description: "",
            start: 1.0,
            range: Range::positive(""),
            tunable: true,
            enumeration: None,
        };
        assert!(p.check(1e-9).is_ok());
        assert_eq!(
            p.check(0.0).unwrap_err().message,
            "M: must be positive (got 0)"
        );
        let q = Param {
            range: Range::non_negative(""),
            ..p
        };
        assert!(q.check(0.0).is_ok() && q.check(-1e-12).is_err());
        let any = Param {
            range: Range::ANY,
            ..p
        };
        assert!(any.check(-1e300).is_ok());
        let gait = Param {
            range: Range::closed(0.0, 1.0, "a share"),
            unit: "",
            ..p
        };
        assert_eq!(
            gait.check(1.5).unwrap_err().message,
            "M: must be in [0, 1]: a share (got 1.5)"
        );
    }
}
