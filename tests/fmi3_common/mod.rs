//! The built FMI 3.0 FMUs as an importer sees them, shared by the FMI 3.0 boundary's tests
//! (misuse, state machine, random sequences, derivatives): the binary of this platform is
//! unpacked from `target/fmu/fmi3/<Model>.fmu` (or, with `LAMFIN_FMU` set, from the `fmi3/`
//! folder next to it, as tests/fmu_common finds the FMI 2.0 ones) with its `resources/`, loaded
//! with libloading, and every one of the 75 functions of fmi3Functions.h is reached through a
//! raw C function pointer (a missing one fails the load). Instances get the unpacked
//! resources' directory as `resourcePath` (a native path with a trailing separator, as FMI 3.0
//! asks) and a `fmi3LogMessageCallback` that collects what is logged.
//!
//! The variables are read from the FMU's own FMI 3.0 `modelDescription.xml` ([`Md`]), not from
//! the library's tables: arrays with their lengths, `time`, the event indicators, the model
//! structure's dependencies. `fmi3Boolean` is C's `bool`, one byte: the raw types take and
//! return it as a `u8` (0 or 1), so that a byte the FMU writes is read without assuming it is a
//! valid Rust `bool` ([`Inst3::flag`] checks it is 0 or 1).
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// fmi3Instance.
pub type I = *mut c_void;
/// fmi3FMUState.
pub type FS = *mut c_void;
/// fmi3Status.
pub type St = c_int;
/// fmi3Boolean (C `bool`, one byte).
pub type B = u8;
/// fmi3ValueReference.
pub type Vr = u32;
/// fmi3String.
pub type S = *const c_char;

pub const OK: St = 0;
pub const WARNING: St = 1;
pub const DISCARD: St = 2;
pub const ERROR: St = 3;
pub const FATAL: St = 4;
/// fmi3Dependent (fmi3DependencyKind).
pub const DEPENDENT: c_int = 5;
/// The value reference of `time` in the descriptions (causality independent).
pub const TIME_VR: Vr = 1 << 30;

/// The interface of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi3InstantiateModelExchange.
    Me,
    /// fmi3InstantiateCoSimulation.
    Cs,
}

/// fmi3LogMessageCallback.
pub type LogFn = unsafe extern "C" fn(*mut c_void, St, *const c_char, *const c_char);

macro_rules! api {
    ($( $field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?; )*) => {
        /// The names of the functions of fmi3Functions.h, as [`Api`] resolves them.
        pub const FMI3_FUNCTIONS: &[&str] = &[$($sym),*];

        /// One FMU's library and description, with every fmi3 function.
        pub struct Api {
            /// Model identifier (`LaminatedFin`, `Servo`, `Hull`).
            pub id: &'static str,
            pub lib: &'static libloading::Library,
            /// The unpacked shared library.
            pub so: PathBuf,
            /// The instantiationToken of the description.
            pub token: CString,
            /// The unpacked `resources/` as a native path with a trailing separator.
            pub resources: CString,
            /// The unpacked `resources/` directory.
            pub resources_dir: PathBuf,
            /// The FMU's FMI 3.0 description.
            pub md: Md,
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl Api {
            fn resolve(
                id: &'static str,
                lib: &'static libloading::Library,
                so: PathBuf,
                token: CString,
                resources_dir: PathBuf,
                md: Md,
            ) -> Api {
                let mut r = resources_dir.display().to_string();
                r.push(std::path::MAIN_SEPARATOR);
                // SAFETY: the symbols are the FMU's exported C functions with these signatures
                // (fmi3FunctionTypes.h); the library is leaked, so the pointers stay valid.
                unsafe {
                    Api {
                        id,
                        lib,
                        so,
                        token,
                        resources: CString::new(r).unwrap(),
                        resources_dir,
                        md,
                        $( $field: *lib
                            .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($sym, "\0").as_bytes())
                            .unwrap_or_else(|e| panic!("{}: {e}", $sym)), )*
                    }
                }
            }
        }
    };
}

api! {
    get_version: "fmi3GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi3SetDebugLogging" => fn(I, B, usize, *const S) -> St;
    instantiate_me: "fmi3InstantiateModelExchange" => fn(S, S, S, B, B, *mut c_void, Option<LogFn>) -> I;
    instantiate_cs: "fmi3InstantiateCoSimulation" => fn(S, S, S, B, B, B, B, *const Vr, usize, *mut c_void, Option<LogFn>, *const c_void) -> I;
    instantiate_se: "fmi3InstantiateScheduledExecution" => fn(S, S, S, B, B, *mut c_void, Option<LogFn>, *const c_void, *const c_void, *const c_void) -> I;
    free_instance: "fmi3FreeInstance" => fn(I);
    enter_init: "fmi3EnterInitializationMode" => fn(I, B, f64, f64, B, f64) -> St;
    exit_init: "fmi3ExitInitializationMode" => fn(I) -> St;
    enter_event_mode: "fmi3EnterEventMode" => fn(I) -> St;
    terminate: "fmi3Terminate" => fn(I) -> St;
    reset: "fmi3Reset" => fn(I) -> St;
    get_float32: "fmi3GetFloat32" => fn(I, *const Vr, usize, *mut f32, usize) -> St;
    get_float64: "fmi3GetFloat64" => fn(I, *const Vr, usize, *mut f64, usize) -> St;
    get_int8: "fmi3GetInt8" => fn(I, *const Vr, usize, *mut i8, usize) -> St;
    get_uint8: "fmi3GetUInt8" => fn(I, *const Vr, usize, *mut u8, usize) -> St;
    get_int16: "fmi3GetInt16" => fn(I, *const Vr, usize, *mut i16, usize) -> St;
    get_uint16: "fmi3GetUInt16" => fn(I, *const Vr, usize, *mut u16, usize) -> St;
    get_int32: "fmi3GetInt32" => fn(I, *const Vr, usize, *mut i32, usize) -> St;
    get_uint32: "fmi3GetUInt32" => fn(I, *const Vr, usize, *mut u32, usize) -> St;
    get_int64: "fmi3GetInt64" => fn(I, *const Vr, usize, *mut i64, usize) -> St;
    get_uint64: "fmi3GetUInt64" => fn(I, *const Vr, usize, *mut u64, usize) -> St;
    get_boolean: "fmi3GetBoolean" => fn(I, *const Vr, usize, *mut B, usize) -> St;
    get_string: "fmi3GetString" => fn(I, *const Vr, usize, *mut S, usize) -> St;
    get_binary: "fmi3GetBinary" => fn(I, *const Vr, usize, *mut usize, *mut *const u8, usize) -> St;
    get_clock: "fmi3GetClock" => fn(I, *const Vr, usize, *mut B) -> St;
    set_float32: "fmi3SetFloat32" => fn(I, *const Vr, usize, *const f32, usize) -> St;
    set_float64: "fmi3SetFloat64" => fn(I, *const Vr, usize, *const f64, usize) -> St;
    set_int8: "fmi3SetInt8" => fn(I, *const Vr, usize, *const i8, usize) -> St;
    set_uint8: "fmi3SetUInt8" => fn(I, *const Vr, usize, *const u8, usize) -> St;
    set_int16: "fmi3SetInt16" => fn(I, *const Vr, usize, *const i16, usize) -> St;
    set_uint16: "fmi3SetUInt16" => fn(I, *const Vr, usize, *const u16, usize) -> St;
    set_int32: "fmi3SetInt32" => fn(I, *const Vr, usize, *const i32, usize) -> St;
    set_uint32: "fmi3SetUInt32" => fn(I, *const Vr, usize, *const u32, usize) -> St;
    set_int64: "fmi3SetInt64" => fn(I, *const Vr, usize, *const i64, usize) -> St;
    set_uint64: "fmi3SetUInt64" => fn(I, *const Vr, usize, *const u64, usize) -> St;
    set_boolean: "fmi3SetBoolean" => fn(I, *const Vr, usize, *const B, usize) -> St;
    set_string: "fmi3SetString" => fn(I, *const Vr, usize, *const S, usize) -> St;
    set_binary: "fmi3SetBinary" => fn(I, *const Vr, usize, *const usize, *const *const u8, usize) -> St;
    set_clock: "fmi3SetClock" => fn(I, *const Vr, usize, *const B) -> St;
    get_number_of_variable_dependencies: "fmi3GetNumberOfVariableDependencies" => fn(I, Vr, *mut usize) -> St;
    get_variable_dependencies: "fmi3GetVariableDependencies" => fn(I, Vr, *mut usize, *mut Vr, *mut usize, *mut c_int, usize) -> St;
    get_fmu_state: "fmi3GetFMUState" => fn(I, *mut FS) -> St;
    set_fmu_state: "fmi3SetFMUState" => fn(I, FS) -> St;
    free_fmu_state: "fmi3FreeFMUState" => fn(I, *mut FS) -> St;
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => fn(I, FS, *mut usize) -> St;
    serialize_fmu_state: "fmi3SerializeFMUState" => fn(I, FS, *mut u8, usize) -> St;
    deserialize_fmu_state: "fmi3DeserializeFMUState" => fn(I, *const u8, usize, *mut FS) -> St;
    get_directional_derivative: "fmi3GetDirectionalDerivative" => fn(I, *const Vr, usize, *const Vr, usize, *const f64, usize, *mut f64, usize) -> St;
    get_adjoint_derivative: "fmi3GetAdjointDerivative" => fn(I, *const Vr, usize, *const Vr, usize, *const f64, usize, *mut f64, usize) -> St;
    enter_configuration_mode: "fmi3EnterConfigurationMode" => fn(I) -> St;
    exit_configuration_mode: "fmi3ExitConfigurationMode" => fn(I) -> St;
    get_interval_decimal: "fmi3GetIntervalDecimal" => fn(I, *const Vr, usize, *mut f64, *mut c_int) -> St;
    get_interval_fraction: "fmi3GetIntervalFraction" => fn(I, *const Vr, usize, *mut u64, *mut u64, *mut c_int) -> St;
    get_shift_decimal: "fmi3GetShiftDecimal" => fn(I, *const Vr, usize, *mut f64) -> St;
    get_shift_fraction: "fmi3GetShiftFraction" => fn(I, *const Vr, usize, *mut u64, *mut u64) -> St;
    set_interval_decimal: "fmi3SetIntervalDecimal" => fn(I, *const Vr, usize, *const f64) -> St;
    set_interval_fraction: "fmi3SetIntervalFraction" => fn(I, *const Vr, usize, *const u64, *const u64) -> St;
    set_shift_decimal: "fmi3SetShiftDecimal" => fn(I, *const Vr, usize, *const f64) -> St;
    set_shift_fraction: "fmi3SetShiftFraction" => fn(I, *const Vr, usize, *const u64, *const u64) -> St;
    evaluate_discrete_states: "fmi3EvaluateDiscreteStates" => fn(I) -> St;
    update_discrete_states: "fmi3UpdateDiscreteStates" => fn(I, *mut B, *mut B, *mut B, *mut B, *mut B, *mut f64) -> St;
    enter_continuous_time_mode: "fmi3EnterContinuousTimeMode" => fn(I) -> St;
    completed_integrator_step: "fmi3CompletedIntegratorStep" => fn(I, B, *mut B, *mut B) -> St;
    set_time: "fmi3SetTime" => fn(I, f64) -> St;
    set_continuous_states: "fmi3SetContinuousStates" => fn(I, *const f64, usize) -> St;
    get_continuous_state_derivatives: "fmi3GetContinuousStateDerivatives" => fn(I, *mut f64, usize) -> St;
    get_event_indicators: "fmi3GetEventIndicators" => fn(I, *mut f64, usize) -> St;
    get_continuous_states: "fmi3GetContinuousStates" => fn(I, *mut f64, usize) -> St;
    get_nominals_of_continuous_states: "fmi3GetNominalsOfContinuousStates" => fn(I, *mut f64, usize) -> St;
    get_number_of_event_indicators: "fmi3GetNumberOfEventIndicators" => fn(I, *mut usize) -> St;
    get_number_of_continuous_states: "fmi3GetNumberOfContinuousStates" => fn(I, *mut usize) -> St;
    enter_step_mode: "fmi3EnterStepMode" => fn(I) -> St;
    get_output_derivatives: "fmi3GetOutputDerivatives" => fn(I, *const Vr, usize, *const i32, *mut f64, usize) -> St;
    do_step: "fmi3DoStep" => fn(I, f64, f64, B, *mut B, *mut B, *mut B, *mut f64) -> St;
    activate_model_partition: "fmi3ActivateModelPartition" => fn(I, Vr, f64) -> St;
}

// ---------------------------------------------------------------------------------------------
// The FMI 3.0 description, read from the FMU's modelDescription.xml

/// One variable of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub name: String,
    pub vr: Vr,
    /// The element name: `Float64` or `Enumeration`.
    pub ty: String,
    pub causality: String,
    pub variability: String,
    /// Declared with a `<Dimension>`.
    pub array: bool,
    /// The number of scalar values (1 for a scalar).
    pub len: usize,
    /// The state this is the derivative of (`derivative` attribute).
    pub derivative: Option<Vr>,
    /// The `start` attribute.
    pub start: Option<String>,
}

/// One element of `<ModelStructure>`: the unknown and its `dependencies` (None: the attribute
/// is absent, "depends on everything").
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub vr: Vr,
    pub dependencies: Option<Vec<Vr>>,
}

/// What the tests read of an FMI 3.0 description.
#[derive(Debug, Clone, Default)]
pub struct Md {
    pub xml: String,
    pub token: String,
    pub vars: Vec<Var>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub event_indicators: Vec<Unknown>,
}

/// The `key="value"` attributes of an element's opening tag (the text after its name).
fn attributes(tag: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq].trim().to_string();
        let after = &rest[eq + 2..];
        let end = after.find('"').expect("closed attribute");
        let value = after[..end]
            .replace("&gt;", ">")
            .replace("&lt;", "<")
            .replace("&quot;", "\"")
            .replace("&apos;", "'")
            .replace("&amp;", "&");
        out.push((key, value));
        rest = &after[end + 1..];
    }
    out
}

fn attr(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
}

/// The elements `<name ...>` of `xml` (its opening tag's attributes and, unless it closes
/// itself, its body up to `</name>`).
fn elements<'a>(xml: &'a str, name: &str) -> Vec<(Vec<(String, String)>, &'a str)> {
    let open = format!("<{name} ");
    let close = format!("</{name}>");
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(k) = xml[at..].find(&open) {
        let start = at + k + open.len();
        let end = start + xml[start..].find('>').expect("closed tag");
        let tag = &xml[start..end];
        let (attrs_text, body, next) = if let Some(t) = tag.strip_suffix('/') {
            (t, "", end + 1)
        } else {
            let stop = end + xml[end..].find(&close).expect("closing element");
            (tag, &xml[end + 1..stop], stop + close.len())
        };
        out.push((attributes(attrs_text), body));
        at = next;
    }
    out
}

fn section<'a>(xml: &'a str, name: &str) -> &'a str {
    let start = xml
        .find(&format!("<{name}>"))
        .unwrap_or_else(|| panic!("<{name}>"));
    let end = xml
        .find(&format!("</{name}>"))
        .unwrap_or_else(|| panic!("</{name}>"));
    &xml[start..end]
}

impl Md {
    /// Parses an FMI 3.0 modelDescription.xml.
    pub fn parse(xml: &str) -> Md {
        let root = &elements(xml, "fmiModelDescription")[0].0;
        assert_eq!(attr(root, "fmiVersion").as_deref(), Some("3.0"));
        let token = attr(root, "instantiationToken").expect("instantiationToken");
        let vars_xml = section(xml, "ModelVariables");
        let mut vars = Vec::new();
        for ty in [
            "Float64",
            "Enumeration",
            "Float32",
            "Int32",
            "Int64",
            "Boolean",
            "String",
        ] {
            for (a, body) in elements(vars_xml, ty) {
                let dims: Vec<usize> = elements(body, "Dimension")
                    .iter()
                    .map(|(d, _)| {
                        attr(d, "start")
                            .expect("a fixed dimension")
                            .parse()
                            .unwrap()
                    })
                    .collect();
                vars.push(Var {
                    name: attr(&a, "name").expect("name"),
                    vr: attr(&a, "valueReference").expect("vr").parse().unwrap(),
                    ty: ty.to_string(),
                    causality: attr(&a, "causality").unwrap_or_else(|| "local".into()),
                    variability: attr(&a, "variability").unwrap_or_else(|| "continuous".into()),
                    array: !dims.is_empty(),
                    len: dims.iter().product(),
                    derivative: attr(&a, "derivative").map(|d| d.parse().unwrap()),
                    start: attr(&a, "start"),
                });
            }
        }
        vars.sort_by_key(|v| v.vr);
        let structure = section(xml, "ModelStructure");
        let unknowns = |name: &str| -> Vec<Unknown> {
            elements(structure, name)
                .into_iter()
                .map(|(a, _)| Unknown {
                    vr: attr(&a, "valueReference").unwrap().parse().unwrap(),
                    dependencies: attr(&a, "dependencies")
                        .map(|d| d.split_whitespace().map(|x| x.parse().unwrap()).collect()),
                })
                .collect()
        };
        Md {
            xml: xml.to_string(),
            token,
            outputs: unknowns("Output"),
            derivatives: unknowns("ContinuousStateDerivative"),
            initial_unknowns: unknowns("InitialUnknown"),
            event_indicators: unknowns("EventIndicator"),
            vars,
        }
    }

    /// The variable of a name.
    pub fn var(&self, name: &str) -> &Var {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// The variable of a value reference.
    pub fn by_vr(&self, vr: Vr) -> Option<&Var> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    /// The value reference of a name.
    pub fn vr(&self, name: &str) -> Vr {
        self.var(name).vr
    }

    /// The states, in the order of the ContinuousStateDerivative elements.
    pub fn states(&self) -> Vec<&Var> {
        self.derivatives
            .iter()
            .map(|d| {
                let der = self.by_vr(d.vr).unwrap();
                self.by_vr(der.derivative.expect("derivative attribute"))
                    .unwrap()
            })
            .collect()
    }

    /// The number of continuous states (the sum of the states' sizes).
    pub fn n_states(&self) -> usize {
        self.states().iter().map(|v| v.len).sum()
    }

    /// The number of event indicators (the sum of the sizes of the EventIndicator elements).
    pub fn n_event_indicators(&self) -> usize {
        self.event_indicators
            .iter()
            .map(|e| self.by_vr(e.vr).unwrap().len)
            .sum()
    }

    /// The values `vrs` hold, in total.
    pub fn count(&self, vrs: &[Vr]) -> usize {
        vrs.iter()
            .map(|&v| self.by_vr(v).map_or(1, |v| v.len))
            .sum()
    }

    /// The FMI 2.0 scalars (value references) the variables `vrs` hold: an array's elements
    /// keep consecutive value references from its own (checked against the FMI 2.0
    /// description by the tests that rely on it).
    pub fn scalars(&self, vrs: &[Vr]) -> Vec<Vr> {
        vrs.iter()
            .flat_map(|&v| {
                let n = self.by_vr(v).map_or(1, |x| x.len) as Vr;
                v..v + n
            })
            .collect()
    }

    /// Inputs (value references).
    pub fn inputs(&self) -> Vec<&Var> {
        self.vars
            .iter()
            .filter(|v| v.causality == "input")
            .collect()
    }

    /// The continuous-time unknowns with their dependencies: the outputs and the state
    /// derivatives.
    pub fn unknowns(&self) -> Vec<&Unknown> {
        self.outputs.iter().chain(&self.derivatives).collect()
    }

    /// The capability flag `attr` of the interface element `element` (`ModelExchange`,
    /// `CoSimulation`).
    pub fn flag(&self, element: &str, name: &str) -> Option<String> {
        elements(&self.xml, element)
            .first()
            .and_then(|(a, _)| attr(a, name))
    }
}

// ---------------------------------------------------------------------------------------------
// Loading

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The folder of the FMI 3.0 FMUs: `fmi3/` next to `LAMFIN_FMU` (the FMI 2.0 fin's FMU), or
/// target/fmu/fmi3 built by fmu-build (run first, as tests/fmu_common does).
pub fn fmi3_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| match std::env::var_os("LAMFIN_FMU") {
        Some(p) => PathBuf::from(p)
            .parent()
            .expect("LAMFIN_FMU has a folder")
            .join("fmi3"),
        None => {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let st = std::process::Command::new(cargo)
                .current_dir(root())
                .args(["run", "--release", "-q", "-p", "fmu-build"])
                .env("CARGO_TERM_QUIET", "true")
                .stdout(std::process::Stdio::null())
                .status()
                .expect("run fmu-build");
            assert!(st.success(), "fmu-build failed");
            // The FMI 2.0 loader of the same test binary (tests/fmu_common, for the FMI 2.0
            // twins) and its child processes then use these FMUs rather than build again
            // (the tests load the FMI 3.0 FMU first).
            std::env::set_var("LAMFIN_FMU", root().join("target/fmu/LaminatedFin.fmu"));
            root().join("target/fmu/fmi3")
        }
    })
    .clone()
}

/// The FMI 3.0 platform tuple of this machine (`binaries/<tuple>/`).
pub const PLATFORM: &str = if cfg!(windows) {
    "x86_64-windows"
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    "aarch64-darwin"
} else if cfg!(target_os = "macos") {
    "x86_64-darwin"
} else {
    "x86_64-linux"
};

/// The FMU's binary of model `id` for this platform.
pub fn binary_entry(id: &str) -> String {
    format!(
        "binaries/{PLATFORM}/{id}.{}",
        std::env::consts::DLL_EXTENSION
    )
}

/// The fin's FMI 3.0 FMU, unpacked and loaded once per process.
pub fn api() -> &'static Api {
    api_of("LaminatedFin")
}

/// The FMI 3.0 FMU of model `id` (`LaminatedFin`, `Servo`, `Hull`), loaded once per process
/// (each from its own unpacked copy of the binary: three libraries).
pub fn api_of(id: &str) -> &'static Api {
    static FIN: OnceLock<Api> = OnceLock::new();
    static SERVO: OnceLock<Api> = OnceLock::new();
    static HULL: OnceLock<Api> = OnceLock::new();
    match id {
        "LaminatedFin" => FIN.get_or_init(|| load("LaminatedFin")),
        "Servo" => SERVO.get_or_init(|| load("Servo")),
        "Hull" => HULL.get_or_init(|| load("Hull")),
        other => panic!("no FMU {other}"),
    }
}

/// The FMI 3.0 FMU file of model `id`.
pub fn fmu_path(id: &str) -> PathBuf {
    fmi3_dir().join(format!("{id}.fmu"))
}

/// Unpacks and loads the FMU of model `id`.
fn load(id: &'static str) -> Api {
    let fmu = fmu_path(id);
    let mut zip = zip::ZipArchive::new(
        std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("open {}: {e}", fmu.display())),
    )
    .expect("zip");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .expect("modelDescription.xml in the .fmu")
        .read_to_string(&mut xml)
        .unwrap();
    let md = Md::parse(&xml);
    let exe = std::env::current_exe().unwrap();
    let tag = exe.file_stem().unwrap().to_string_lossy().into_owned();
    let dir = std::env::temp_dir().join(format!("lamfin3-{tag}-{id}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join(format!("{id}.{}", std::env::consts::DLL_EXTENSION));
    let mut bytes = Vec::new();
    let entry = binary_entry(id);
    zip.by_name(&entry)
        .unwrap_or_else(|e| panic!("{entry} in the .fmu: {e}"))
        .read_to_end(&mut bytes)
        .unwrap();
    std::fs::write(&so, bytes).unwrap();
    let resources = dir.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    for k in 0..zip.len() {
        let mut f = zip.by_index(k).unwrap();
        if let Some(rel) = f.name().strip_prefix("resources/").map(str::to_string) {
            if !rel.is_empty() && !f.is_dir() {
                let path = resources.join(rel);
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                let mut data = Vec::new();
                f.read_to_end(&mut data).unwrap();
                std::fs::write(path, data).unwrap();
            }
        }
    }
    // SAFETY: loading the FMU's library runs no initialisers beyond Rust's std.
    let lib = unsafe { libloading::Library::new(&so) }.expect("load the FMU's library");
    let token = CString::new(md.token.clone()).unwrap();
    Api::resolve(id, Box::leak(Box::new(lib)), so, token, resources, md)
}

// ---------------------------------------------------------------------------------------------
// Instances

/// One logged message.
#[derive(Debug, Clone)]
pub struct Log {
    pub status: St,
    pub category: String,
    pub message: String,
}

pub type Logs = Mutex<Vec<Log>>;

/// The importer's fmi3LogMessageCallback: appends to the `Logs` behind the instance
/// environment.
pub unsafe extern "C" fn collect(
    env: *mut c_void,
    status: St,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the Arc<Logs> pointer given at instantiation (alive as long as the
    // instance); the strings are the FMU's NUL-terminated strings for the call's duration.
    unsafe {
        let logs = &*(env as *const Logs);
        let s = |p: *const c_char| {
            if p.is_null() {
                "<NULL>".to_string()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        logs.lock().unwrap_or_else(|p| p.into_inner()).push(Log {
            status,
            category: s(category),
            message: s(message),
        });
    }
}

/// The arguments of an instantiation (None: NULL for the strings).
#[derive(Debug, Clone)]
pub struct Args {
    pub kind: Kind,
    pub name: Option<String>,
    /// None: NULL.
    pub token: Option<String>,
    /// None: NULL.
    pub resources: Option<String>,
    pub logging_on: bool,
    pub logger: bool,
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    pub required_intermediate: Vec<Vr>,
}

impl Args {
    /// The valid arguments for the FMU of `api`.
    pub fn valid(api: &Api, kind: Kind) -> Args {
        Args {
            kind,
            name: Some("adversary".into()),
            token: Some(api.md.token.clone()),
            resources: Some(api.resources.to_str().unwrap().to_string()),
            logging_on: false,
            logger: true,
            event_mode_used: false,
            early_return_allowed: false,
            required_intermediate: Vec::new(),
        }
    }
}

/// One FMI 3.0 instance with its log; freed on drop.
pub struct Inst3 {
    pub api: &'static Api,
    pub c: I,
    pub kind: Kind,
    pub logs: Arc<Logs>,
}

// SAFETY: an instance is used from one thread at a time (moved, never shared), as FMI 3.0
// allows; the logs are behind a Mutex.
unsafe impl Send for Inst3 {}

/// Calls the instantiation function of `args.kind` of `api`: the instance, or NULL with the
/// log of the refusal.
pub fn instantiate(api: &'static Api, args: &Args) -> (I, Arc<Logs>) {
    let logs = Arc::new(Logs::default());
    let cs = |s: &Option<String>| s.as_ref().map(|s| CString::new(s.as_str()).unwrap());
    let (name, token, res) = (cs(&args.name), cs(&args.token), cs(&args.resources));
    let p = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
    let env = Arc::as_ptr(&logs) as *mut c_void;
    let logger: Option<LogFn> = if args.logger { Some(collect) } else { None };
    // SAFETY: valid (or NULL) strings; the logger's environment outlives the instance (the
    // Arc is kept with it).
    let c = unsafe {
        match args.kind {
            Kind::Me => (api.instantiate_me)(
                p(&name),
                p(&token),
                p(&res),
                0,
                args.logging_on as B,
                env,
                logger,
            ),
            Kind::Cs => (api.instantiate_cs)(
                p(&name),
                p(&token),
                p(&res),
                0,
                args.logging_on as B,
                args.event_mode_used as B,
                args.early_return_allowed as B,
                if args.required_intermediate.is_empty() {
                    std::ptr::null()
                } else {
                    args.required_intermediate.as_ptr()
                },
                args.required_intermediate.len(),
                env,
                logger,
                std::ptr::null(),
            ),
        }
    };
    (c, logs)
}

impl Inst3 {
    /// A new instance of the fin's FMU; panics if refused.
    pub fn new(kind: Kind) -> Inst3 {
        Inst3::of(api(), kind)
    }

    /// A new instance of the FMU of `api`; panics if refused.
    pub fn of(api: &'static Api, kind: Kind) -> Inst3 {
        Inst3::with(api, &Args::valid(api, kind)).unwrap_or_else(|l| panic!("instantiate: {l:?}"))
    }

    /// An instance with these arguments, or the messages logged if refused.
    pub fn with(api: &'static Api, args: &Args) -> Result<Inst3, Vec<Log>> {
        let (c, logs) = instantiate(api, args);
        if c.is_null() {
            return Err(logs.lock().unwrap().clone());
        }
        Ok(Inst3 {
            api,
            c,
            kind: args.kind,
            logs,
        })
    }

    pub fn md(&self) -> &'static Md {
        &self.api.md
    }

    pub fn vr(&self, name: &str) -> Vr {
        self.api.md.vr(name)
    }

    /// Every message logged so far (and forgets them).
    pub fn take_logs(&self) -> Vec<Log> {
        std::mem::take(&mut *self.logs.lock().unwrap())
    }

    /// The error messages logged since the last call (and forgets every message).
    pub fn take_errors(&self) -> Vec<String> {
        self.take_logs()
            .into_iter()
            .filter(|l| l.status == ERROR)
            .map(|l| l.message)
            .collect()
    }

    /// The last error message logged, if any.
    pub fn last_error(&self) -> Option<String> {
        self.logs
            .lock()
            .unwrap()
            .iter()
            .rev()
            .find(|l| l.status == ERROR)
            .map(|l| l.message.clone())
    }

    /// A byte the FMU wrote as an fmi3Boolean: 0 or 1 (anything else fails).
    pub fn flag(b: B) -> bool {
        assert!(b <= 1, "an fmi3Boolean written as {b}");
        b == 1
    }

    /// fmi3EnterInitializationMode from `start`, with a stop time if given.
    pub fn enter_init_at(&self, start: f64, stop: Option<f64>) -> St {
        // SAFETY: a live instance (or one the FMU refuses).
        unsafe {
            (self.api.enter_init)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as B,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> St {
        self.enter_init_at(0.0, None)
    }
    pub fn exit_init(&self) -> St {
        // SAFETY: as above.
        unsafe { (self.api.exit_init)(self.c) }
    }
    /// Initialises from t = 0 (to Event Mode or Step Mode); panics if refused.
    pub fn init(&self) {
        assert_eq!(self.enter_init(), OK, "{:?}", self.last_error());
        assert_eq!(self.exit_init(), OK, "{:?}", self.last_error());
    }
    /// ME: initialises and moves on to Continuous-Time Mode.
    pub fn init_ct(&self) {
        self.init();
        assert_eq!(self.update_discrete_states().map(|_| OK), Ok(OK));
        assert_eq!(self.enter_ct(), OK);
    }
    pub fn reset(&self) -> St {
        // SAFETY: as above.
        unsafe { (self.api.reset)(self.c) }
    }
    pub fn terminate(&self) -> St {
        // SAFETY: as above.
        unsafe { (self.api.terminate)(self.c) }
    }
    pub fn enter_event(&self) -> St {
        // SAFETY: as above.
        unsafe { (self.api.enter_event_mode)(self.c) }
    }
    pub fn enter_ct(&self) -> St {
        // SAFETY: as above.
        unsafe { (self.api.enter_continuous_time_mode)(self.c) }
    }
    pub fn set_time(&self, t: f64) -> St {
        // SAFETY: as above.
        unsafe { (self.api.set_time)(self.c, t) }
    }

    /// fmi3GetFloat64 of `vrs` (arrays by element), with the number of values they hold.
    pub fn get(&self, vrs: &[Vr]) -> Result<Vec<f64>, St> {
        let n = self.md().count(vrs);
        let mut v = vec![0.0; n];
        // SAFETY: arrays of the lengths passed.
        let s =
            unsafe { (self.api.get_float64)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n) };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }
    /// fmi3GetFloat64 of one variable by name (all its elements).
    pub fn get_var(&self, name: &str) -> Result<Vec<f64>, St> {
        self.get(&[self.vr(name)])
    }
    /// fmi3GetFloat64 of one scalar by name.
    pub fn get1(&self, name: &str) -> Result<f64, St> {
        self.get_var(name).map(|v| v[0])
    }
    /// fmi3SetFloat64 (nValues = the values given).
    pub fn set(&self, vrs: &[Vr], values: &[f64]) -> St {
        // SAFETY: arrays of the lengths passed.
        unsafe {
            (self.api.set_float64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }
    pub fn set1(&self, name: &str, value: f64) -> St {
        self.set(&[self.vr(name)], &[value])
    }
    /// fmi3GetInt64.
    pub fn get_int(&self, vrs: &[Vr]) -> Result<Vec<i64>, St> {
        let mut v = vec![0i64; vrs.len()];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            (self.api.get_int64)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len())
        };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }
    /// fmi3SetInt64.
    pub fn set_int(&self, vrs: &[Vr], values: &[i64]) -> St {
        // SAFETY: arrays of the lengths passed.
        unsafe {
            (self.api.set_int64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    /// fmi3DoStep; the status, and lastSuccessfulTime with the three flags
    /// (eventHandlingNeeded, terminateSimulation, earlyReturn).
    pub fn step_full(&self, t: f64, h: f64) -> (St, f64, [bool; 3]) {
        let (mut e, mut term, mut early) = (7u8, 7u8, 7u8);
        let mut last = f64::NAN;
        // SAFETY: valid output slots.
        let s = unsafe {
            (self.api.do_step)(self.c, t, h, 1, &mut e, &mut term, &mut early, &mut last)
        };
        let flags = if s == OK {
            [Self::flag(e), Self::flag(term), Self::flag(early)]
        } else {
            [false; 3]
        };
        (s, last, flags)
    }
    pub fn step(&self, t: f64, h: f64) -> St {
        let (s, last, flags) = self.step_full(t, h);
        if s == OK {
            assert_eq!(flags, [false; 3], "DoStep flags");
            assert!(last.is_finite());
        }
        s
    }

    pub fn n_states(&self) -> usize {
        self.md().n_states()
    }
    pub fn n_indicators(&self) -> usize {
        self.md().n_event_indicators()
    }
    pub fn states(&self) -> Result<Vec<f64>, St> {
        let mut x = vec![0.0; self.n_states()];
        // SAFETY: room for nx values.
        let s = unsafe { (self.api.get_continuous_states)(self.c, x.as_mut_ptr(), x.len()) };
        if s == OK {
            Ok(x)
        } else {
            Err(s)
        }
    }
    pub fn set_states(&self, x: &[f64]) -> St {
        // SAFETY: nx values.
        unsafe { (self.api.set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }
    pub fn derivatives(&self) -> Result<Vec<f64>, St> {
        let mut dx = vec![0.0; self.n_states()];
        // SAFETY: room for nx values.
        let s = unsafe {
            (self.api.get_continuous_state_derivatives)(self.c, dx.as_mut_ptr(), dx.len())
        };
        if s == OK {
            Ok(dx)
        } else {
            Err(s)
        }
    }
    pub fn event_indicators(&self) -> Result<Vec<f64>, St> {
        let mut z = vec![0.0; self.n_indicators()];
        // SAFETY: room for ni values.
        let s = unsafe { (self.api.get_event_indicators)(self.c, z.as_mut_ptr(), z.len()) };
        if s == OK {
            Ok(z)
        } else {
            Err(s)
        }
    }
    pub fn nominals(&self) -> Result<Vec<f64>, St> {
        let mut x = vec![0.0; self.n_states()];
        // SAFETY: room for nx values.
        let s = unsafe {
            (self.api.get_nominals_of_continuous_states)(self.c, x.as_mut_ptr(), x.len())
        };
        if s == OK {
            Ok(x)
        } else {
            Err(s)
        }
    }
    /// fmi3UpdateDiscreteStates: the six outputs (discreteStatesNeedUpdate,
    /// terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged,
    /// nextEventTimeDefined) and nextEventTime, or the status.
    pub fn update_discrete_states(&self) -> Result<([bool; 5], f64), St> {
        let mut f = [7u8; 5];
        let mut next = f64::NAN;
        let [a, b, c, d, e] = &mut f;
        // SAFETY: valid output slots.
        let s = unsafe { (self.api.update_discrete_states)(self.c, a, b, c, d, e, &mut next) };
        if s == OK {
            Ok((f.map(Self::flag), next))
        } else {
            Err(s)
        }
    }
    /// fmi3CompletedIntegratorStep: (enterEventMode, terminateSimulation) or the status.
    pub fn completed_step(&self) -> Result<(bool, bool), St> {
        let (mut e, mut t) = (7u8, 7u8);
        // SAFETY: valid output slots.
        let s = unsafe { (self.api.completed_integrator_step)(self.c, 1, &mut e, &mut t) };
        if s == OK {
            Ok((Self::flag(e), Self::flag(t)))
        } else {
            Err(s)
        }
    }

    pub fn get_state(&self, slot: &mut FS) -> St {
        // SAFETY: a valid slot.
        unsafe { (self.api.get_fmu_state)(self.c, slot) }
    }
    pub fn set_state(&self, s: FS) -> St {
        // SAFETY: the FMU checks the state pointer.
        unsafe { (self.api.set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, slot: &mut FS) -> St {
        // SAFETY: a valid slot.
        unsafe { (self.api.free_fmu_state)(self.c, slot) }
    }
    /// The serialized bytes of a state.
    pub fn serialize(&self, s: FS) -> Result<Vec<u8>, St> {
        let mut n = 0usize;
        // SAFETY: a valid size slot, then a buffer of that size.
        unsafe {
            let st = (self.api.serialized_fmu_state_size)(self.c, s, &mut n);
            if st != OK {
                return Err(st);
            }
            let mut b = vec![0u8; n];
            let st = (self.api.serialize_fmu_state)(self.c, s, b.as_mut_ptr(), n);
            if st != OK {
                return Err(st);
            }
            Ok(b)
        }
    }
    /// fmi3DeserializeFMUState into `slot`.
    pub fn deserialize(&self, bytes: &[u8], slot: &mut FS) -> St {
        // SAFETY: a buffer of the size passed and a valid slot.
        unsafe { (self.api.deserialize_fmu_state)(self.c, bytes.as_ptr(), bytes.len(), slot) }
    }

    /// fmi3GetDirectionalDerivative with a seed per known element; the sensitivity per
    /// unknown element.
    pub fn directional(
        &self,
        unknowns: &[Vr],
        knowns: &[Vr],
        seed: &[f64],
    ) -> Result<Vec<f64>, St> {
        let mut out = vec![0.0; self.md().count(unknowns)];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            (self.api.get_directional_derivative)(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        if s == OK {
            Ok(out)
        } else {
            Err(s)
        }
    }
    /// fmi3GetAdjointDerivative with a seed per unknown element; the sensitivity per known
    /// element.
    pub fn adjoint(&self, unknowns: &[Vr], knowns: &[Vr], seed: &[f64]) -> Result<Vec<f64>, St> {
        let mut out = vec![0.0; self.md().count(knowns)];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            (self.api.get_adjoint_derivative)(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        if s == OK {
            Ok(out)
        } else {
            Err(s)
        }
    }
    /// fmi3GetVariableDependencies of `vr` (its number first): (element of the dependent,
    /// independent, its element, kind) each.
    pub fn dependencies(&self, vr: Vr) -> Result<Vec<(usize, Vr, usize, c_int)>, St> {
        let mut n = usize::MAX;
        // SAFETY: valid slots and arrays of n entries.
        unsafe {
            let s = (self.api.get_number_of_variable_dependencies)(self.c, vr, &mut n);
            if s != OK {
                return Err(s);
            }
            let (mut a, mut b, mut e, mut k) =
                (vec![0usize; n], vec![0u32; n], vec![0usize; n], vec![-1; n]);
            let s = (self.api.get_variable_dependencies)(
                self.c,
                vr,
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                e.as_mut_ptr(),
                k.as_mut_ptr(),
                n,
            );
            if s != OK {
                return Err(s);
            }
            Ok((0..n).map(|i| (a[i], b[i], e[i], k[i])).collect())
        }
    }
    /// fmi3GetNumberOfContinuousStates.
    pub fn number_of_states(&self) -> Result<usize, St> {
        let mut n = usize::MAX;
        // SAFETY: a valid slot.
        let s = unsafe { (self.api.get_number_of_continuous_states)(self.c, &mut n) };
        if s == OK {
            Ok(n)
        } else {
            Err(s)
        }
    }
    /// fmi3GetNumberOfEventIndicators.
    pub fn number_of_indicators(&self) -> Result<usize, St> {
        let mut n = usize::MAX;
        // SAFETY: a valid slot.
        let s = unsafe { (self.api.get_number_of_event_indicators)(self.c, &mut n) };
        if s == OK {
            Ok(n)
        } else {
            Err(s)
        }
    }
}

impl Drop for Inst3 {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

/// The FMI 2.0 description's scalars of the fin's FMI 2.0 FMU next to the FMI 3.0 ones
/// (name, value reference), read from its modelDescription.xml: the check that an FMI 3.0
/// array's elements are the FMI 2.0 scalars of consecutive value references.
pub fn fmi2_scalars(fmu: &Path) -> Vec<(String, Vr)> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    elements(section(&xml, "ModelVariables"), "ScalarVariable")
        .into_iter()
        .map(|(a, _)| {
            (
                attr(&a, "name").unwrap(),
                attr(&a, "valueReference").unwrap().parse().unwrap(),
            )
        })
        .collect()
}

/// Value references of `md` as a set.
pub fn set_of(vrs: &[Vr]) -> BTreeSet<Vr> {
    vrs.iter().copied().collect()
}
