//! `Params`: every constant of the model, with its SI unit, its default and its check.
//!
//! The fields are declared once, in the `params!` table below. The table generates the struct,
//! its `Default` (the chapter's Table 1 with the errata of docs/model.md applied), and
//! [`REAL_PARAMS`], the metadata that validation, the CLI and the FMU's variable table read.
//! Nothing else lists the fields.
//!
//! The parameter file (`lamfin params`, `lamfin run --params FILE`, the FMU's
//! `resources/film_EI_*.json`) is JSON keyed by the FMU's variable names, in the FMU's SI units,
//! with the integrator as its FMI enumeration value: the file is a dictionary of FMU start
//! values, `fmpy.simulate_fmu(fmu, start_values=json.load(open(FILE)))` as it stands. The names
//! of the first format (`ei`, `dt`, `"integrator": "rk-gill"`) are still read, with a note
//! ([`ParamsFile::notes`]) that the caller shows as a deprecation warning.

use super::bag;
use crate::text::shortest;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};

/// 1 gf cm^2 in N m^2 (the chapter states flexural rigidity in gram-force square centimetres).
pub const GF_CM2: f64 = 9.80665e-7;

/// Flexural rigidity of the prototype's film (poly bag TL12-38), in gf cm^2.
#[allow(clippy::approx_constant)] // the film's measured value, not pi
pub const PROTOTYPE_EI_GFCM2: f64 = 3.14;

/// Which integrator advances the state.
///
/// Serialised as its FMI enumeration value (1, 2, 3: the FMU's `integrator`), the one spelling
/// an FMU importer takes as a start value (fmpy converts an Enumeration's start value with
/// `int()`); read from that value or from an item name (`"rk_gill"`, or the old `"rk-gill"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Runge-Kutta-Gill, fixed step (the chapter's method).
    #[default]
    RkGill,
    /// Classical fourth-order Runge-Kutta, fixed step.
    Rk4,
    /// Dormand-Prince 5(4) with error control (`rtol`, `atol`), steps of at most `dt`.
    Dopri5,
}

impl Integrator {
    /// All integrators, in the order of their FMI enumeration values (1, 2, 3).
    pub const ALL: [Integrator; 3] = [Integrator::RkGill, Integrator::Rk4, Integrator::Dopri5];

    /// The name on the command line: the FMU's enumeration item (`rk_gill`, `rk4`, `dopri5`).
    pub fn name(self) -> &'static str {
        match self {
            Integrator::RkGill => "rk_gill",
            Integrator::Rk4 => "rk4",
            Integrator::Dopri5 => "dopri5",
        }
    }

    /// The spelling of the first parameter-file format and CLI, where it differs.
    pub fn old_name(self) -> Option<&'static str> {
        match self {
            Integrator::RkGill => Some("rk-gill"),
            _ => None,
        }
    }

    /// The FMI enumeration value (1-based), as a parameter file stores it.
    pub fn value(self) -> i64 {
        match self {
            Integrator::RkGill => 1,
            Integrator::Rk4 => 2,
            Integrator::Dopri5 => 3,
        }
    }

    /// The integrator of an FMI enumeration value.
    pub fn from_value(v: i64) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.value() == v)
    }

    /// Parses a name as given by [`Integrator::name`] or [`Integrator::old_name`].
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|i| i.name() == s || i.old_name() == Some(s))
    }

    /// What a parameter file or the CLI accepts, for error messages.
    pub fn expected() -> String {
        let items: Vec<String> = Self::ALL
            .iter()
            .map(|i| format!("{} ({})", i.value(), i.name()))
            .collect();
        format!("{}, {} or {}", items[0], items[1], items[2])
    }
}

impl Serialize for Integrator {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_i64(self.value())
    }
}

impl<'de> Deserialize<'de> for Integrator {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        integrator_of(&v).map_err(serde::de::Error::custom)
    }
}

/// The integrator a JSON value spells (enumeration value or item name).
fn integrator_of(v: &Value) -> Result<Integrator, String> {
    let found = match v {
        Value::Number(n) => n.as_i64().and_then(Integrator::from_value),
        Value::String(s) => Integrator::from_name(s),
        _ => None,
    };
    found.ok_or_else(|| format!("`integrator` = {v}: expected {}", Integrator::expected()))
}

/// The values a parameter accepts: an interval whose ends are open or closed (an infinite end:
/// no bound), and the reason for it. Every value must also be finite.
///
/// A parameter states it once, in the table ([`ParamInfo::range`]); the library's checks, the
/// CLI, the FMU (`min` and `max` in its modelDescription, which are closed bounds: an open end
/// is written as its value and the FMU refuses the value itself) and the sweep tool read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end (`-inf`: none).
    pub min: f64,
    /// Whether the lower end itself is refused.
    pub min_open: bool,
    /// Upper end (`+inf`: none).
    pub max: f64,
    /// Whether the upper end itself is refused.
    pub max_open: bool,
    /// Why the values outside are refused (empty where the bound says it all).
    pub why: &'static str,
}

impl Range {
    /// Every finite value.
    pub const ANY: Range = Range {
        min: f64::NEG_INFINITY,
        min_open: true,
        max: f64::INFINITY,
        max_open: true,
        why: "",
    };

    /// Strictly positive.
    pub const fn positive(why: &'static str) -> Range {
        Range {
            min: 0.0,
            ..Range::ANY
        }
        .because(why)
    }

    /// Zero or positive.
    pub const fn non_negative(why: &'static str) -> Range {
        Range {
            min: 0.0,
            min_open: false,
            ..Range::ANY
        }
        .because(why)
    }

    /// From `min` to `max`, both included.
    pub const fn closed(min: f64, max: f64, why: &'static str) -> Range {
        Range {
            min,
            min_open: false,
            max,
            max_open: false,
            why,
        }
    }

    /// This range with the upper end `max` (refused itself if `open`).
    pub const fn up_to(self, max: f64, open: bool) -> Range {
        Range {
            max,
            max_open: open,
            ..self
        }
    }

    /// `v` if this range holds it, else `+inf`: a bound made of another parameter is no bound
    /// while that parameter is itself out of range (its own check says so, by its name).
    pub fn or_none(&self, v: f64) -> f64 {
        if self.contains(v) {
            v
        } else {
            f64::INFINITY
        }
    }

    /// This range with its reason.
    pub const fn because(self, why: &'static str) -> Range {
        Range { why, ..self }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        v.is_finite() && above && below
    }

    /// The lower end as FMI's `min` (closed), if there is one.
    pub fn fmi_min(&self) -> Option<f64> {
        self.min.is_finite().then_some(self.min)
    }

    /// The upper end as FMI's `max` (closed), if there is one.
    pub fn fmi_max(&self) -> Option<f64> {
        self.max.is_finite().then_some(self.max)
    }

    /// The interval in words, with the unit: `must be positive`, `must be in (0, 0.1] m`.
    pub fn requirement(&self, unit: &str) -> String {
        let unit = unit_suffix(unit);
        match (self.min.is_finite(), self.max.is_finite()) {
            (false, false) => "must be finite".into(),
            (true, false) if self.min == 0.0 && self.min_open => "must be positive".into(),
            (true, false) if self.min == 0.0 => "must not be negative".into(),
            (true, false) => {
                let rel = if self.min_open { ">" } else { ">=" };
                format!("must be {rel} {}{unit}", self.min)
            }
            (false, true) => {
                let rel = if self.max_open { "<" } else { "<=" };
                format!("must be {rel} {}{unit}", self.max)
            }
            (true, true) => format!("must be in {}{unit}", self.bracketed(|v| v.to_string())),
        }
    }

    /// The interval in brackets, `(0, 0.098]`, `[0, inf)`, `(-inf, inf)` (a round bracket: the
    /// end is refused), the numbers as [`shortest`] writes them.
    pub fn interval(&self) -> String {
        self.bracketed(|v| {
            if v == f64::INFINITY {
                "inf".to_string()
            } else if v == f64::NEG_INFINITY {
                "-inf".to_string()
            } else {
                shortest(v)
            }
        })
    }

    /// `[min, max]`, the ends written by `end`, each bracket round where the end is refused
    /// (an infinite end is).
    fn bracketed(&self, end: impl Fn(f64) -> String) -> String {
        let open = |v: f64, open: bool| open || v.is_infinite();
        format!(
            "{}{}, {}{}",
            if open(self.min, self.min_open) {
                "("
            } else {
                "["
            },
            end(self.min),
            end(self.max),
            if open(self.max, self.max_open) {
                ")"
            } else {
                "]"
            },
        )
    }

    /// Why `v` is refused (the requirement and the reason), or None if it is inside.
    pub fn refusal(&self, v: f64, unit: &str) -> Option<String> {
        if self.contains(v) {
            return None;
        }
        if !v.is_finite() {
            return Some("must be finite".into());
        }
        Some(match self.why {
            "" => self.requirement(unit),
            why => format!("{}: {why}", self.requirement(unit)),
        })
    }
}

/// Whether a field may change during a run (FMI `tunable`) or only shapes the initial state
/// and the film's layout (FMI `fixed`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tuning {
    /// Takes effect from the next evaluation; safe to change between steps.
    Tunable,
    /// Read once when the simulation is set up.
    Fixed,
}

/// Metadata of one real-valued field of [`Params`].
#[derive(Debug, Clone, Copy)]
pub struct ParamInfo {
    /// Field name in Rust (and the key of the first parameter-file format).
    pub name: &'static str,
    /// Key in the parameter file: the FMU's variable name (`EI`, `dt_internal`, else `name`).
    pub key: &'static str,
    /// SI unit, in FMI notation (`"N.m2"`, `"kg/m3"`, `"1"` for dimensionless).
    pub unit: &'static str,
    /// One-line meaning.
    pub description: &'static str,
    /// Default value.
    pub default: f64,
    /// The values it accepts, given the other parameters (most ranges ignore them): see
    /// [`ParamInfo::declared`] for the one the FMU states.
    pub range: fn(&Params) -> Range,
    /// Tunable or fixed.
    pub tuning: Tuning,
    /// Reads the field.
    pub get: fn(&Params) -> f64,
    /// Writes the field (no validation: call [`Params::validate`]).
    pub set: fn(&mut Params, f64),
}

/// The file key of a field: its FMU name where given (`ei as "EI"`), else the field's name.
macro_rules! key_of {
    ($field:ident) => {
        stringify!($field)
    };
    ($field:ident $key:literal) => {
        $key
    };
}

macro_rules! params {
    ($( #[doc = $doc:literal] $field:ident $(as $key:literal)? [$unit:literal] = $default:expr, $range:expr, $tuning:ident; )*) => {
        /// Every constant of the model; fixed during a run unless marked tunable.
        ///
        /// Defaults are the chapter's Table 1 and Section 4, with the errata of docs/model.md applied
        /// (base joints at `a = 0.01 m`). Per-joint constants are given for the chapter's
        /// 5 mm links; a refined film rescales them (see [`crate::model::film::FilmLayout`]).
        ///
        /// Serialised with the FMU's names (see the module doc); read by [`Params::from_json`].
        #[derive(Debug, Clone, PartialEq, Serialize)]
        pub struct Params {
            $( #[doc = $doc] $(#[serde(rename = $key)])? pub $field: f64, )*
            /// Integrator: `rk_gill` (default), `rk4` or `dopri5`.
            pub integrator: Integrator,
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $field: $default, )* integrator: Integrator::RkGill }
            }
        }

        /// The real-valued fields of [`Params`], in declaration order.
        pub const REAL_PARAMS: &[ParamInfo] = &[ $(
            ParamInfo {
                name: stringify!($field),
                key: key_of!($field $($key)?),
                unit: $unit,
                description: $doc,
                default: $default,
                range: $range,
                tuning: Tuning::$tuning,
                get: |p| p.$field,
                set: |p, v| p.$field = v,
            },
        )* ];
    };
}

params! {
    /// Moment of inertia of the rigid fin about its pivot, I_R [kg m^2].
    inertia_fin ["kg.m2"] = 4.033e-4, |_| POSITIVE, Tunable;
    /// Length of the fin plate from the pivot to the start of its round tip cap, L_fin [m].
    fin_length ["m"] = 0.08, |p| POSITIVE.up_to(bag::fin_reach(p), false).because(FITS_BAG), Tunable;
    /// Half-thickness of the fin plate, h (also the tip cap's radius) [m].
    fin_half_thickness ["m"] = 0.001, |p| POSITIVE.up_to(POSITIVE.or_none(p.base_half_width), true).because(
        "the fin must fit between the base joints (base_half_width)"
    ), Tunable;
    /// Half the distance between the film's fixed base joints, a: R1 at (+a, 0), L1 at (-a, 0) [m].
    base_half_width ["m"] = 0.01, |_| POSITIVE, Fixed;
    /// Length of one film link of the chapter's film (refinement m divides it), l [m].
    link_length ["m"] = 0.005, |_| POSITIVE, Fixed;
    /// Depth of fin and film out of the plane, d [m].
    depth ["m"] = 0.1, |_| POSITIVE, Tunable;
    /// Flexural rigidity of the film, EI; joint stiffness k = 2 EI / l (3.14 gf cm^2) [N m^2].
    ei as "EI" ["N.m2"] = PROTOTYPE_EI_GFCM2 * GF_CM2, |_| POSITIVE, Tunable;
    /// Damping of one film joint of the chapter's 5 mm link, b [N m s/rad].
    joint_damping ["N.m.s/rad"] = 0.004, |_| Range::positive(
        "the massless film's joint rates are its damping's balance of the joint torques"
    ), Tunable;
    /// Penalty stiffness of one fin-joint contact of the chapter's film, K_p [N/m].
    contact_stiffness ["N/m"] = 300.0, |_| POSITIVE, Tunable;
    /// Penalty damping of one fin-joint contact of the chapter's film, B_p [N s/m].
    contact_damping ["N.s/m"] = 0.1, |_| POSITIVE, Tunable;
    /// Density of the enclosed insulating fluid (Fluorinert FC-3283), rho [kg/m^3].
    fluid_density ["kg/m3"] = 1830.0, |_| NON_NEGATIVE, Tunable;
    /// Density of the surrounding water, rho_w [kg/m^3].
    water_density ["kg/m3"] = 1000.0, |_| NON_NEGATIVE, Tunable;
    /// Drag coefficient of a film link moving outward, C_d [1].
    drag_coefficient ["1"] = 1.3, |_| NON_NEGATIVE, Tunable;
    /// Actuator torque limit: the applied torque is the input clamped to +-tau_max [N m].
    tau_max ["N.m"] = 0.0588, |_| POSITIVE, Tunable;
    /// Rest angle of joint R1 (Eq. 18), also its initial angle [rad].
    rest_r1 ["rad"] = 92.86241_f64.to_radians(), |_| HALF_TURN, Fixed;
    /// Rest angle of joint R17, the right bend at the fin's tip height (Eq. 18) [rad].
    rest_r17 ["rad"] = 14.59520_f64.to_radians(), |_| HALF_TURN, Fixed;
    /// Rest angle of joint R21, the apex (Eq. 18) [rad].
    rest_r21 ["rad"] = 145.08480_f64.to_radians(), |_| HALF_TURN, Fixed;
    /// Rest angle of joint L1 (Eq. 18) [rad].
    rest_l1 ["rad"] = 87.13760_f64.to_radians(), |_| HALF_TURN, Fixed;
    /// Rest angle of joint L17, the left bend at the fin's tip height (Eq. 18) [rad].
    rest_l17 ["rad"] = -14.59520_f64.to_radians(), |_| HALF_TURN, Fixed;
    /// Initial fin angle, counter-clockwise from +x (pi/2: along +y, at rest) [rad].
    theta_start ["rad"] = std::f64::consts::FRAC_PI_2, |_| Range::closed(
        0.0, std::f64::consts::PI, "the fin starts on the film's side of the base line"
    ), Fixed;
    /// Initial fin angular rate [rad/s].
    omega_start ["rad/s"] = 0.0, |_| Range::ANY, Fixed;
    /// Baumgarte gain holding the loop closure: the residual decays as exp(-beta t) [1/s].
    closure_gain ["1/s"] = 20.0, |_| NON_NEGATIVE, Tunable;
    /// Largest internal integration step (the fixed step of RK-Gill and RK4) [s].
    dt as "dt_internal" ["s"] = 1e-3, |_| POSITIVE, Tunable;
    /// Relative tolerance of the adaptive integrator [1].
    rtol ["1"] = 1e-6, |_| POSITIVE.up_to(1.0, true).because(
        "a relative error of 1 or more bounds nothing"
    ), Tunable;
    /// Absolute tolerance of the adaptive integrator (on angles and rates) [1].
    atol ["1"] = 1e-9, |_| POSITIVE, Tunable;
    /// Added-mass factor of the outer water's reactive force, k_A: Lighthill's elongated-body theory on the plate from the pivot to the bag's apex (0: off, the chapter's model; 1: strip theory; below 1: a 3-D correction) [1].
    added_mass_factor as "k_A" ["1"] = 0.0, |_| Range::non_negative(
        "the outer water's added mass cannot be negative"
    ), Tunable;
}

/// A unit after a number (` m`), nothing for a dimensionless one (`1`, or none).
fn unit_suffix(unit: &str) -> String {
    match unit {
        "" | "1" => String::new(),
        u => format!(" {u}"),
    }
}

/// The range of most parameters: strictly positive, the bound saying it all.
const POSITIVE: Range = Range::positive("");

/// Zero or positive.
const NON_NEGATIVE: Range = Range::non_negative("");

/// A rest angle of the film: a joint bent by more than half a turn folds the film.
const HALF_TURN: Range = Range::closed(
    -std::f64::consts::PI,
    std::f64::consts::PI,
    "a joint bent by more than half a turn folds the film onto itself",
);

/// Why `fin_length` has an upper end ([`bag::fin_reach`]).
const FITS_BAG: &str = "the fin, at its start angle theta_start, must end inside the bag's rest shape: its tip (fin_length + fin_half_thickness from the pivot) no farther than the film (contact acts at the film's joints only: a fin reaching past the film would meet nothing there)";

/// A field that was refused, with the value and the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The field's name: its parameter-file key, which is the FMU's variable name (`EI`).
    pub field: String,
    /// The refused value, as written.
    pub value: String,
    /// Why it was refused.
    pub reason: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter `{}` = {}: {}",
            self.field, self.value, self.reason
        )
    }
}

impl std::error::Error for ParamError {}

impl ParamInfo {
    /// The range the FMU states for this field (its modelDescription's `min` and `max`): the
    /// field's range at the default values of the others. Most ranges ignore them; the
    /// exceptions are `fin_length` (the bag it must fit) and `fin_half_thickness`.
    pub fn declared(&self) -> Range {
        (self.range)(&Params::default())
    }

    /// The one-line meaning without its closing ` [unit].` (the unit is a field of its own).
    pub fn meaning(&self) -> &'static str {
        let desc = self.description.trim().trim_end_matches('.');
        let desc = match desc.rfind(" [") {
            Some(k) if desc.ends_with(']') => &desc[..k],
            _ => desc,
        };
        desc.trim_end_matches('.')
    }

    /// Checks one value against the declared range ([`ParamInfo::declared`]); the error names
    /// the field (by its file key) and the value. [`Params::validate`] then checks each field
    /// against its range at the parameters as set.
    pub fn check_value(&self, v: f64) -> Result<(), ParamError> {
        match self.declared().refusal(v, self.unit) {
            Some(reason) => Err(self.refused(v, reason)),
            None => Ok(()),
        }
    }

    fn refused(&self, v: f64, reason: String) -> ParamError {
        ParamError {
            field: self.key.to_string(),
            value: format!("{v}"),
            reason,
        }
    }
}

/// Looks up a real field by its Rust name or its file key (`ei` or `EI`).
pub fn param_info(name: &str) -> Option<&'static ParamInfo> {
    REAL_PARAMS.iter().find(|p| p.name == name || p.key == name)
}

/// A parameter file as read: the parameters, and notes on what it spells the old way.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsFile {
    /// The parameters (fields the file leaves out take the defaults).
    pub params: Params,
    /// One line per old spelling met (`ei` for `EI`, ...): the caller shows them as
    /// deprecation warnings. Empty for a file in the current format.
    pub notes: Vec<String>,
}

impl Params {
    /// The chapter's parameters with flexural rigidity `ei_gfcm2` given in gf cm^2.
    pub fn with_ei_gfcm2(ei_gfcm2: f64) -> Self {
        Params {
            ei: ei_gfcm2 * GF_CM2,
            ..Params::default()
        }
    }

    /// Checks every field against its range at these parameters; the first refused one is
    /// reported by name and value.
    pub fn validate(&self) -> Result<(), ParamError> {
        for info in REAL_PARAMS {
            let v = (info.get)(self);
            if let Some(reason) = (info.range)(self).refusal(v, info.unit) {
                return Err(info.refused(v, reason));
            }
        }
        Ok(())
    }

    /// The fields that differ from `other`'s, as `key = value unit` (the integrator by name), in
    /// the table's order.
    pub fn differences(&self, other: &Params) -> Vec<String> {
        let mut out: Vec<String> = REAL_PARAMS
            .iter()
            .filter(|i| (i.get)(self).to_bits() != (i.get)(other).to_bits())
            .map(|i| {
                format!(
                    "{} = {}{}",
                    i.key,
                    shortest((i.get)(self)),
                    unit_suffix(i.unit)
                )
            })
            .collect();
        if self.integrator != other.integrator {
            out.push(format!("integrator = {}", self.integrator.name()));
        }
        out
    }

    /// Parses and validates JSON; unknown fields and bad values are refused by name. The
    /// notes on old spellings are dropped: see [`Params::from_json_with_notes`].
    pub fn from_json(text: &str) -> Result<Self, ParamsFileError> {
        Self::from_json_with_notes(text).map(|f| f.params)
    }

    /// Parses and validates JSON, with a note for every old spelling it meets.
    pub fn from_json_with_notes(text: &str) -> Result<ParamsFile, ParamsFileError> {
        let value: Value = serde_json::from_str(text).map_err(|e| ParamsFileError {
            file: None,
            kind: FileErrorKind::Json(e.to_string()),
        })?;
        let (params, notes) =
            Self::from_value(&value).map_err(|kind| ParamsFileError { file: None, kind })?;
        Ok(ParamsFile { params, notes })
    }

    /// Reads an object of the file format, one key at a time, so that every error names the
    /// key (serde's derive names neither the field of a type error nor the file).
    fn from_value(value: &Value) -> Result<(Params, Vec<String>), FileErrorKind> {
        let Value::Object(map) = value else {
            return Err(FileErrorKind::Format(format!(
                "expected a JSON object of parameters (as `lamfin params` prints), found {}",
                kind_of(value)
            )));
        };
        let mut p = Params::default();
        let mut notes = Vec::new();
        for (key, v) in map {
            if key == "integrator" {
                p.integrator = integrator_of(v).map_err(FileErrorKind::Format)?;
                if let Value::String(s) = v {
                    notes.push(format!(
                        "`\"integrator\": \"{s}\"` is deprecated: write `\"integrator\": {}` (the FMU's enumeration value, which fmpy takes as a start value)",
                        p.integrator.value()
                    ));
                }
                continue;
            }
            let Some(info) = param_info(key) else {
                return Err(FileErrorKind::Format(format!(
                    "unknown parameter `{key}` (known: {}, integrator)",
                    REAL_PARAMS
                        .iter()
                        .map(|i| i.key)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            if key != info.key {
                // An old name: refuse it next to its new one (which of the two would win?).
                if map.contains_key(info.key) {
                    return Err(FileErrorKind::Format(format!(
                        "`{key}` and `{}` are the same parameter (`{key}` is its old name): give only `{}`",
                        info.key, info.key
                    )));
                }
                notes.push(format!(
                    "`{key}` is the old name of `{}` (deprecated): rename it, the FMU knows only `{}`",
                    info.key, info.key
                ));
            }
            let x = v.as_f64().ok_or_else(|| {
                FileErrorKind::Format(format!(
                    "`{key}` = {v}: expected a number in {}",
                    if unit_suffix(info.unit).is_empty() {
                        "SI units"
                    } else {
                        info.unit
                    }
                ))
            })?;
            (info.set)(&mut p, x);
        }
        p.validate().map_err(FileErrorKind::Invalid)?;
        Ok((p, notes))
    }

    /// Pretty JSON of every field, keyed by the FMU's names (the parameter file).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("Params always serialise")
    }

    /// Loads and validates a JSON file; the notes on old spellings are dropped.
    pub fn load(path: &Path) -> Result<Self, ParamsFileError> {
        Self::load_with_notes(path).map(|f| f.params)
    }

    /// Loads and validates a JSON file; every error names the file.
    pub fn load_with_notes(path: &Path) -> Result<ParamsFile, ParamsFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| ParamsFileError {
            file: Some(path.to_path_buf()),
            kind: FileErrorKind::Io(e.to_string()),
        })?;
        Self::from_json_with_notes(&text).map_err(|e| ParamsFileError {
            file: Some(path.to_path_buf()),
            ..e
        })
    }

    /// Writes the parameters as JSON.
    pub fn save(&self, path: &Path) -> Result<(), ParamsFileError> {
        std::fs::write(path, self.to_json() + "\n").map_err(|e| ParamsFileError {
            file: Some(path.to_path_buf()),
            kind: FileErrorKind::Io(e.to_string()),
        })
    }
}

impl<'de> Deserialize<'de> for Params {
    /// The same reader as [`Params::from_json`] (old names accepted, notes dropped).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        Params::from_value(&v)
            .map(|(p, _)| p)
            .map_err(serde::de::Error::custom)
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Why a parameter file could not be used; the message names the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsFileError {
    /// The file, when the parameters came from one (None for text given directly).
    pub file: Option<PathBuf>,
    /// What is wrong with it.
    pub kind: FileErrorKind,
}

/// What is wrong with a parameter file.
#[derive(Debug, Clone, PartialEq)]
pub enum FileErrorKind {
    /// The file could not be read or written.
    Io(String),
    /// Not valid JSON (serde's message, with line and column).
    Json(String),
    /// Valid JSON, but not a parameter object: an unknown key, a value of the wrong type, an
    /// old name next to its new one.
    Format(String),
    /// A value out of range.
    Invalid(ParamError),
}

impl fmt::Display for FileErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileErrorKind::Io(e) | FileErrorKind::Json(e) | FileErrorKind::Format(e) => {
                write!(f, "{e}")
            }
            FileErrorKind::Invalid(e) => write!(f, "{e}"),
        }
    }
}

impl fmt::Display for ParamsFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, &self.kind) {
            (Some(file), FileErrorKind::Io(e)) => {
                write!(f, "cannot access parameter file {}: {e}", file.display())
            }
            (Some(file), kind) => write!(f, "bad parameter file {}: {kind}", file.display()),
            (None, kind) => write!(f, "bad parameters: {kind}"),
        }
    }
}

impl std::error::Error for ParamsFileError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_stiffness_matches_chapter() {
        let k = 2.0 * Params::default().ei / Params::default().link_length;
        assert!((k - 0.001231).abs() < 1e-6, "k = {k}");
        let k314 = 2.0 * Params::with_ei_gfcm2(314.0).ei / 0.005;
        assert!((k314 - 0.1231).abs() < 1e-4, "k = {k314}");
    }

    #[test]
    fn table_covers_every_field() {
        // The JSON of the defaults has exactly the table's keys plus the integrator.
        let v: serde_json::Value = serde_json::from_str(&Params::default().to_json()).unwrap();
        let keys: Vec<_> = v.as_object().unwrap().keys().cloned().collect();
        assert_eq!(keys.len(), REAL_PARAMS.len() + 1);
        assert_eq!(v["integrator"], 1);
        for info in REAL_PARAMS {
            assert!(keys.iter().any(|k| k == info.key), "{} missing", info.key);
            let mut p = Params::default();
            (info.set)(&mut p, 0.123);
            assert_eq!((info.get)(&p), 0.123, "{} get/set", info.name);
        }
    }

    #[test]
    fn serde_reads_the_file_format_with_the_integrator_by_value_or_name() {
        let p: Params =
            serde_json::from_str(r#"{"EI": 1.5e-5, "integrator": 2, "dt_internal": 5e-4}"#)
                .unwrap();
        assert_eq!((p.ei, p.integrator, p.dt), (1.5e-5, Integrator::Rk4, 5e-4));
        let p: Params = serde_json::from_str(r#"{"ei": 2e-5, "integrator": "dopri5"}"#).unwrap();
        assert_eq!((p.ei, p.integrator), (2e-5, Integrator::Dopri5));
        let i: Integrator = serde_json::from_str("3").unwrap();
        assert_eq!(i, Integrator::Dopri5);
        assert!(serde_json::from_str::<Integrator>("4").is_err());
        let e = serde_json::from_str::<Params>(r#"{"EI": "soft"}"#).unwrap_err();
        assert!(
            e.to_string().contains("`EI` = \"soft\": expected a number"),
            "{e}"
        );
        for (text, kind) in [
            ("[1]", "an array"),
            ("null", "null"),
            ("true", "a boolean"),
            ("1", "a number"),
            ("\"x\"", "a string"),
        ] {
            let e = serde_json::from_str::<Params>(text).unwrap_err();
            assert!(
                e.to_string().contains(&format!("found {kind}")),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn every_range_takes_its_ends_as_stated_and_refuses_beyond() {
        let mut open_ends = 0;
        for info in REAL_PARAMS {
            let r = info.declared();
            assert!(r.contains(info.default), "{}: default outside", info.key);
            for (end, open, outward) in [(r.min, r.min_open, -1.0), (r.max, r.max_open, 1.0)] {
                if !end.is_finite() {
                    continue;
                }
                open_ends += usize::from(open);
                assert_eq!(
                    info.check_value(end).is_ok(),
                    !open,
                    "{} at {end}",
                    info.key
                );
                let beyond = end + outward * (end.abs() * 1e-9).max(1e-300);
                let e = info.check_value(beyond).unwrap_err();
                assert!(e.reason.starts_with("must"), "{}: {e}", info.key);
            }
            assert!(info.check_value(f64::NAN).is_err(), "{}", info.key);
            assert!(info.check_value(f64::INFINITY).is_err(), "{}", info.key);
        }
        assert!(open_ends >= 10, "{open_ends}");
    }

    #[test]
    fn requirements_in_words() {
        let r = Range::positive("");
        assert_eq!(r.requirement("m"), "must be positive");
        assert_eq!(r.refusal(0.0, "m").unwrap(), "must be positive");
        assert_eq!(r.refusal(1e-300, "m"), None);
        assert_eq!(
            Range::non_negative("").requirement(""),
            "must not be negative"
        );
        let r = Range::closed(-1.0, 2.5, "why not");
        assert_eq!(r.requirement("rad"), "must be in [-1, 2.5] rad");
        assert_eq!(
            r.refusal(3.0, "rad").unwrap(),
            "must be in [-1, 2.5] rad: why not"
        );
        assert_eq!(r.refusal(2.5, "rad"), None);
        assert_eq!(r.refusal(-1.0, "rad"), None);
        assert_eq!(r.refusal(f64::NAN, "rad").unwrap(), "must be finite");
        let r = Range::positive("").up_to(1.0, true);
        assert_eq!(r.requirement(""), "must be in (0, 1)");
        assert_eq!((r.fmi_min(), r.fmi_max()), (Some(0.0), Some(1.0)));
        assert_eq!((Range::ANY.fmi_min(), Range::ANY.fmi_max()), (None, None));
        assert_eq!(Range::ANY.requirement("m"), "must be finite");
        assert_eq!(Range::ANY.interval(), "(-inf, inf)");
        assert_eq!(Range::non_negative("").interval(), "[0, inf)");
        assert_eq!(
            Range::closed(-0.5, 1e-3, "").up_to(1e-3, true).interval(),
            "[-0.5, 1e-3)"
        );
        let r = Range {
            min: 1.0,
            ..Range::ANY
        };
        assert_eq!(r.requirement("s"), "must be > 1 s");
        let r = Range {
            min: 1.0,
            min_open: false,
            ..Range::ANY
        };
        assert_eq!(r.requirement("s"), "must be >= 1 s");
        let r = Range {
            max: 2.0,
            ..Range::ANY
        };
        assert_eq!(r.requirement("s"), "must be < 2 s");
        assert_eq!(r.up_to(2.0, false).requirement("s"), "must be <= 2 s");
    }

    #[test]
    fn the_fin_must_fit_the_bag() {
        let reach = crate::model::bag::fin_reach(&Params::default());
        let info = param_info("fin_length").unwrap();
        assert_eq!(info.declared().fmi_max(), Some(reach));
        for length in [0.1, 0.2, 1.0] {
            let p = Params {
                fin_length: length,
                ..Params::default()
            };
            let e = p.validate().unwrap_err();
            assert_eq!(e.field, "fin_length");
            assert!(e.reason.contains(&format!("(0, {reach}] m")), "{e}");
            assert!(e.reason.contains("inside the bag"), "{e}");
        }
        // Its range follows the start angle: tilted far, the chapter's fin reaches the side.
        let tilted = Params {
            theta_start: 0.3,
            ..Params::default()
        };
        let e = tilted.validate().unwrap_err();
        assert_eq!(e.field, "fin_length", "{e}");
        // A bad shape is reported by its own name, not as a fin too long.
        let e = Params {
            link_length: 0.0,
            ..Params::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "link_length");
        let e = Params {
            fin_half_thickness: 0.01,
            ..Params::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "fin_half_thickness");
        assert!(e.reason.contains("(0, 0.01) m"), "{e}");
    }
}
