//! Every fmi3* function of the FMI 3.0 `fmi3Functions.h`, `extern "C"` and unmangled, a few
//! lines each, over the same [`Instance`] as FMI 2.0's (created for [`Version::Fmi3`]) and the
//! table's FMI 3.0 view ([`View`]: arrays, `time`, the event indicators). The unsafe code of the
//! version is here; the pointer helpers and the panic boundary are FMI 2.0's
//! ([`crate::fmi2::ffi`]), shared. Every pointer is checked for NULL before it is read, every
//! body runs inside the panic boundary, and a function the FMUs do not support (clocks,
//! configuration mode, event mode in Co-Simulation, Scheduled Execution, intermediate update,
//! output derivatives) returns fmi3Error with a message that says so.
#![allow(non_snake_case, non_camel_case_types)]
// The exported functions take the importer's raw pointers by the C ABI's contract (FMI 3.0):
// each is checked for NULL and read only through the helpers, in `unsafe` blocks.
#![allow(clippy::not_unsafe_ptr_arg_deref)]
#![allow(clippy::too_many_arguments)]
#![deny(unsafe_op_in_unsafe_fn)]

use crate::fmi::arrays::{Holds, View};
use crate::fmi::instance::{
    serial, Category, FmiError, FmiResult, Func3, Instance, Kind, Logger, Mode, Status, Version,
};
use crate::fmi::models::{resolve_at, Location};
use crate::fmi2::ffi::{
    boundary, c_string, complain, fmu_state, free_state, is_live, panic_message, registry, slice,
    slice_mut, store_state, string, write,
};
use std::collections::BTreeSet;
use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// fmi3Instance.
pub type fmi3Instance = *mut c_void;
/// fmi3InstanceEnvironment.
pub type fmi3InstanceEnvironment = *mut c_void;
/// fmi3FMUState.
pub type fmi3FMUState = *mut c_void;
/// fmi3ValueReference.
pub type fmi3ValueReference = u32;
/// fmi3Float64.
pub type fmi3Float64 = f64;
/// fmi3Boolean: C's `bool`, read as a byte (any non-zero byte is true).
pub type fmi3Boolean = u8;
/// fmi3String.
pub type fmi3String = *const c_char;
/// fmi3Byte.
pub type fmi3Byte = u8;
/// fmi3Status (fmi3OK = 0 ... fmi3Fatal = 4).
pub type fmi3Status = c_int;
/// fmi3DependencyKind (fmi3Independent = 0 ... fmi3Dependent = 5).
pub type fmi3DependencyKind = c_int;

const FMI3_OK: fmi3Status = 0;
const FMI3_ERROR: fmi3Status = 3;
const FMI3_DEPENDENT: fmi3DependencyKind = 5;

/// fmi3LogMessageCallback.
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
/// fmi3IntermediateUpdateCallback (never called: providesIntermediateUpdate = false).
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);

/// Tag of a live FMI 3.0 instance: a pointer that does not carry it is refused.
const LIVE3: u64 = 0x4c61_6d46_696e_3330; // "LamFin30"

/// What an `fmi3Instance` points to.
struct Component {
    tag: u64,
    inst: Instance,
    view: View,
}

/// The addresses of the live FMI 3.0 instances (FMI 2.0 components are not among them, so an
/// fmi2Component passed to an fmi3 function is refused).
static LIVE_INSTANCES: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

/// The live instance behind `c`, or None.
fn component<'a>(c: fmi3Instance) -> Option<&'a mut Component> {
    if !is_live(&LIVE_INSTANCES, c) {
        return None;
    }
    // SAFETY: `c` is a live Box<Component> from fmi3Instantiate* (registered there, removed at
    // fmi3FreeInstance); the importer uses an instance from one thread at a time. The tag is a
    // second check.
    let comp = unsafe { &mut *(c as *mut Component) };
    (comp.tag == LIVE3).then_some(comp)
}

/// Runs `body` as `func` on the instance `c` inside the panic boundary.
fn run(
    c: fmi3Instance,
    func: Func3,
    body: impl FnOnce(&mut Instance, &View) -> FmiResult,
) -> fmi3Status {
    let Some(comp) = component(c) else {
        boundary((), || {
            complain(&format!(
                "{}: the instance {c:?} is NULL or not a live FMI 3.0 instance of this FMU (freed?)",
                func.name()
            ))
        });
        return FMI3_ERROR;
    };
    let Component { inst, view, .. } = comp;
    let r = catch_unwind(AssertUnwindSafe(|| inst.call(func, |i| body(i, view))));
    match r {
        Ok(Ok(())) => FMI3_OK,
        Ok(Err(s)) => s as fmi3Status,
        Err(p) => {
            let e = FmiError::error(format!("internal error (panic): {}", panic_message(&*p)));
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fail(func, &e)));
            FMI3_ERROR
        }
    }
}

/// A refusal of something the FMUs do not support.
fn unsupported(why: &str) -> FmiResult {
    Err(FmiError::error(why))
}

/// Checks that `n` values were passed for value references that hold `want`.
fn check_count(n: usize, want: usize, what: &str) -> FmiResult {
    if n == want {
        Ok(())
    } else {
        Err(FmiError::error(format!(
            "{what} = {n}, but the value references hold {want} values"
        )))
    }
}

/// The number of values the variables `vrs` hold.
fn count(view: &View, vrs: &[u32]) -> FmiResult<usize> {
    vrs.iter().map(|&vr| Ok(view.get(vr)?.len())).sum()
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers, set debug logging, create and destroy instances

/// fmi3GetVersion: "3.0".
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3SetDebugLogging.
#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    run(c, Func3::SetDebugLogging, |inst, _| {
        // SAFETY: the importer passes nCategories category strings.
        let ptrs = unsafe { slice(categories, nCategories, "categories")? };
        let mut names = Vec::with_capacity(ptrs.len());
        for &p in ptrs {
            // SAFETY: each entry is a NUL-terminated string (checked for NULL).
            names.push(unsafe { string(p, "category")? });
        }
        inst.set_debug_logging(loggingOn != 0, &names)
    })
}

/// The importer's logger with its environment.
struct CLogger {
    f: fmi3LogMessageCallback,
    env: fmi3InstanceEnvironment,
}

impl CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let message: CString = c_string(message);
        // SAFETY: the logger is the importer's function for this instance; the strings live
        // for the call (FMI 3.0's message is plain text, not a format).
        unsafe {
            (self.f)(
                self.env,
                status as fmi3Status,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// What both fmi3Instantiate* functions do once their own arguments are checked: NULL on a
/// bad argument or a token of no FMU of this binary, with the message logged (on standard
/// error without a logger).
#[allow(clippy::too_many_arguments)]
fn instantiate(
    func: &str,
    kind: Kind,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    loggingOn: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    refusal: Option<String>,
) -> fmi3Instance {
    let logger = logMessage.map(|f| CLogger { f, env });
    let refuse = |msg: String| {
        match &logger {
            Some(l) => l.log(
                Status::Error,
                Category::StatusError.name(),
                &format!("{func}: {msg}"),
            ),
            None => complain(&format!("{func}: {msg}")),
        }
        std::ptr::null_mut()
    };
    if let Some(why) = refusal {
        return refuse(why);
    }
    // SAFETY: a non-null instanceName is NUL-terminated.
    let name = match unsafe { string(instanceName, "instanceName") } {
        // FMI 3.0: at least one character that is not white space.
        Ok(n) if !n.trim().is_empty() => n.to_string(),
        Ok(_) => return refuse("instanceName is empty or white space only".into()),
        Err(e) => return refuse(e.message),
    };
    // SAFETY: a non-null instantiationToken is NUL-terminated.
    let token = match unsafe { string(instantiationToken, "instantiationToken") } {
        Ok(t) => t,
        Err(e) => return refuse(e.message),
    };
    let path = if resourcePath.is_null() {
        None
    } else {
        // SAFETY: non-null, NUL-terminated.
        match unsafe { string(resourcePath, "resourcePath") } {
            Ok(p) => Some(p),
            Err(e) => return refuse(e.message),
        }
    };
    let resolved = match resolve_at(token, Location::Path(path)) {
        Ok(r) => r,
        Err(msg) => return refuse(msg),
    };
    let view = View::new(resolved.table);
    let log: Logger = match logger {
        Some(l) => Box::new(move |s, cat, msg| l.log(s, cat, msg)),
        None => Box::new(|_, _, _| {}),
    };
    match Instance::with_version(Version::Fmi3, kind, &name, resolved, loggingOn != 0, log) {
        Ok(inst) => {
            let comp = Component {
                tag: LIVE3,
                inst,
                view,
            };
            let p = Box::into_raw(Box::new(comp)) as fmi3Instance;
            registry(&LIVE_INSTANCES).insert(p as usize);
            p
        }
        Err(e) => {
            complain(&format!("{func}: {}", e.message));
            std::ptr::null_mut()
        }
    }
}

/// fmi3InstantiateModelExchange.
#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        instantiate(
            "fmi3InstantiateModelExchange",
            Kind::ModelExchange,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            None,
        )
    })
}

/// fmi3InstantiateCoSimulation: without event mode, intermediate update or early return
/// (eventModeUsed and required intermediate variables are refused; earlyReturnAllowed is
/// fine: the FMU never returns early).
#[no_mangle]
pub extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        let refusal = if eventModeUsed != 0 {
            Some(
                "eventModeUsed = true, but the FMU's Co-Simulation has no event mode \
                 (hasEventMode = false): instantiate with eventModeUsed = false"
                    .to_string(),
            )
        } else if nRequiredIntermediateVariables > 0 {
            Some(format!(
                "{nRequiredIntermediateVariables} required intermediate variables, but the FMU \
                 provides no intermediate update (providesIntermediateUpdate = false)"
            ))
        } else {
            None
        };
        instantiate(
            "fmi3InstantiateCoSimulation",
            Kind::CoSimulation,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            refusal,
        )
    })
}

/// fmi3InstantiateScheduledExecution: the FMUs are not Scheduled Execution FMUs (NULL).
#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _clockUpdate: *const c_void,
    _lockPreemption: *const c_void,
    _unlockPreemption: *const c_void,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        instantiate(
            "fmi3InstantiateScheduledExecution",
            Kind::CoSimulation,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            Some(
                "the FMU supports Model Exchange and Co-Simulation, not Scheduled Execution".into(),
            ),
        )
    })
}

/// fmi3FreeInstance: NULL is fine; must not be called twice with the same value.
#[no_mangle]
pub extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    boundary((), || {
        if c.is_null() {
            return;
        }
        if component(c).is_none() {
            complain(&format!(
                "fmi3FreeInstance: {c:?} is not a live FMI 3.0 instance of this FMU (freed twice?)"
            ));
            return;
        }
        registry(&LIVE_INSTANCES).remove(&(c as usize));
        // SAFETY: `c` is a live Box<Component> from fmi3Instantiate* (registered, now
        // unregistered, so a second call is refused); it is freed once here.
        let mut b = unsafe { Box::from_raw(c as *mut Component) };
        b.tag = 0;
        drop(b);
    })
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset

/// fmi3EnterInitializationMode: the experiment's start and stop time (the tolerance is not
/// used: Co-Simulation's own tolerances are the parameters rtol and atol).
#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    run(c, Func3::EnterInitializationMode, |inst, _| {
        inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))?;
        inst.enter_initialization_mode()
    })
}

/// fmi3ExitInitializationMode: to Event Mode (Model Exchange) or Step Mode (Co-Simulation).
#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::ExitInitializationMode, |inst, _| {
        inst.exit_initialization_mode()
    })
}

/// fmi3EnterEventMode (Model Exchange).
#[no_mangle]
pub extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::EnterEventMode, |inst, _| inst.enter_event_mode())
}

/// fmi3Terminate.
#[no_mangle]
pub extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::Terminate, |inst, _| inst.terminate())
}

/// fmi3Reset.
#[no_mangle]
pub extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::Reset, |inst, _| inst.reset())
}

// ---------------------------------------------------------------------------------------------
// Getting and setting values

/// fmi3GetFloat64: scalars, arrays (their elements in order), `time` and the event indicators.
#[no_mangle]
pub extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    run(c, Func3::GetFloat64, |inst, view| {
        // SAFETY: the importer passes nValueReferences references and room for nValues values.
        let (vrs, out) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice_mut(values, nValues, "values")?,
            )
        };
        check_count(nValues, count(view, vrs)?, "nValues")?;
        let mut at = 0;
        for &vr in vrs {
            let v = view.get(vr)?;
            let part = &mut out[at..at + v.len()];
            match &v.holds {
                Holds::Rows(rows) => inst.get_real(rows, part)?,
                _ if inst.mode() == Mode::Instantiated => inst.check_readable(&v.name, false)?,
                Holds::Time => part[0] = inst.time(),
                Holds::Indicators(_) => inst.get_event_indicators(part)?,
            }
            at += v.len();
        }
        Ok(())
    })
}

/// fmi3SetFloat64: parameters (tunable ones after initialisation) and inputs, all or none.
#[no_mangle]
pub extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    run(c, Func3::SetFloat64, |inst, view| {
        // SAFETY: the importer passes nValueReferences references and nValues values.
        let (vrs, values) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice(values, nValues, "values")?,
            )
        };
        let rows = view.rows(vrs, "settable")?;
        check_count(nValues, rows.len(), "nValues")?;
        inst.set_real(&rows, values)
    })
}

/// The value of an enumeration as an i32 (FMI 3.0 passes them as Int64).
fn enumeration_value(x: i64) -> FmiResult<i32> {
    i32::try_from(x).map_err(|_| FmiError::error(format!("enumeration value {x} is out of range")))
}

/// fmi3GetInt64: the enumeration parameters.
#[no_mangle]
pub extern "C" fn fmi3GetInt64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut i64,
    nValues: usize,
) -> fmi3Status {
    run(c, Func3::GetInt64, |inst, view| {
        // SAFETY: the importer passes nValueReferences references and room for nValues values.
        let (vrs, out) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice_mut(values, nValues, "values")?,
            )
        };
        let rows = view.rows(vrs, "an enumeration")?;
        check_count(nValues, rows.len(), "nValues")?;
        let mut got = vec![0i32; rows.len()];
        inst.get_integer(&rows, &mut got)?;
        for (o, g) in out.iter_mut().zip(got) {
            *o = i64::from(g);
        }
        Ok(())
    })
}

/// fmi3SetInt64: the enumeration parameters.
#[no_mangle]
pub extern "C" fn fmi3SetInt64(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const i64,
    nValues: usize,
) -> fmi3Status {
    run(c, Func3::SetInt64, |inst, view| {
        // SAFETY: the importer passes nValueReferences references and nValues values.
        let (vrs, values) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice(values, nValues, "values")?,
            )
        };
        let rows = view.rows(vrs, "an enumeration")?;
        check_count(nValues, rows.len(), "nValues")?;
        let values: Vec<i32> = values
            .iter()
            .map(|&x| enumeration_value(x))
            .collect::<FmiResult<_>>()?;
        inst.set_integer(&rows, &values)
    })
}

/// The getters and setters of the types the FMUs have no variable of: fmi3OK for no value
/// reference, else fmi3Error naming the first one.
macro_rules! no_variables_of_type {
    ($($f:ident, $func:ident, $ptr:ty, $ty:literal;)*) => {$(
        #[doc = concat!("`", stringify!($f), "` (the FMUs have no ", $ty, " variables).")]
        #[no_mangle]
        pub extern "C" fn $f(
            c: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            _values: $ptr,
            _nValues: usize,
        ) -> fmi3Status {
            run(c, Func3::$func, |inst, _| {
                // SAFETY: the importer passes nValueReferences references.
                let vrs = unsafe { slice(valueReferences, nValueReferences, "valueReferences")? };
                inst.no_variables(vrs, $ty)
            })
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32, GetFloat32, *mut f32, "Float32";
    fmi3GetInt8, GetInt8, *mut i8, "Int8";
    fmi3GetUInt8, GetUInt8, *mut u8, "UInt8";
    fmi3GetInt16, GetInt16, *mut i16, "Int16";
    fmi3GetUInt16, GetUInt16, *mut u16, "UInt16";
    fmi3GetInt32, GetInt32, *mut i32, "Int32";
    fmi3GetUInt32, GetUInt32, *mut u32, "UInt32";
    fmi3GetUInt64, GetUInt64, *mut u64, "UInt64";
    fmi3GetBoolean, GetBoolean, *mut fmi3Boolean, "Boolean";
    fmi3GetString, GetString, *mut fmi3String, "String";
    fmi3SetFloat32, SetFloat32, *const f32, "Float32";
    fmi3SetInt8, SetInt8, *const i8, "Int8";
    fmi3SetUInt8, SetUInt8, *const u8, "UInt8";
    fmi3SetInt16, SetInt16, *const i16, "Int16";
    fmi3SetUInt16, SetUInt16, *const u16, "UInt16";
    fmi3SetInt32, SetInt32, *const i32, "Int32";
    fmi3SetUInt32, SetUInt32, *const u32, "UInt32";
    fmi3SetUInt64, SetUInt64, *const u64, "UInt64";
    fmi3SetBoolean, SetBoolean, *const fmi3Boolean, "Boolean";
    fmi3SetString, SetString, *const fmi3String, "String";
}

/// fmi3GetBinary (the FMUs have no Binary variables).
#[no_mangle]
pub extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut *const fmi3Byte,
    _nValues: usize,
) -> fmi3Status {
    run(c, Func3::GetBinary, |inst, _| {
        // SAFETY: the importer passes nValueReferences references.
        let vrs = unsafe { slice(valueReferences, nValueReferences, "valueReferences")? };
        inst.no_variables(vrs, "Binary")
    })
}

/// fmi3SetBinary (the FMUs have no Binary variables).
#[no_mangle]
pub extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const *const fmi3Byte,
    _nValues: usize,
) -> fmi3Status {
    run(c, Func3::SetBinary, |inst, _| {
        // SAFETY: the importer passes nValueReferences references.
        let vrs = unsafe { slice(valueReferences, nValueReferences, "valueReferences")? };
        inst.no_variables(vrs, "Binary")
    })
}

// ---------------------------------------------------------------------------------------------
// Variable dependencies

/// fmi3GetNumberOfVariableDependencies: of an output or a state derivative, per element.
#[no_mangle]
pub extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    run(c, Func3::GetNumberOfVariableDependencies, |inst, view| {
        let n = view
            .element_dependencies(inst.table(), valueReference)?
            .len();
        // SAFETY: the importer's slot (checked for NULL inside).
        unsafe { write(nDependencies, n, "nDependencies") }
    })
}

/// fmi3GetVariableDependencies: the dependencies of each element (all `fmi3Dependent`).
#[no_mangle]
pub extern "C" fn fmi3GetVariableDependencies(
    c: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    run(c, Func3::GetVariableDependencies, |inst, view| {
        let deps = view.element_dependencies(inst.table(), dependent)?;
        if nDependencies != deps.len() {
            return Err(FmiError::error(format!(
                "nDependencies = {nDependencies}, but the variable has {} \
                 (fmi3GetNumberOfVariableDependencies)",
                deps.len()
            )));
        }
        let n = deps.len();
        // SAFETY: the importer passes four arrays of nDependencies entries.
        let (a, b, e, k) = unsafe {
            (
                slice_mut(elementIndicesOfDependent, n, "elementIndicesOfDependent")?,
                slice_mut(independents, n, "independents")?,
                slice_mut(
                    elementIndicesOfIndependents,
                    n,
                    "elementIndicesOfIndependents",
                )?,
                slice_mut(dependencyKinds, n, "dependencyKinds")?,
            )
        };
        for (i, &(dep, ind, el)) in deps.iter().enumerate() {
            (a[i], b[i], e[i], k[i]) = (dep, ind, el, FMI3_DEPENDENT);
        }
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------------
// FMU states

/// fmi3GetFMUState: allocates a state, or overwrites the one `*FMUState` points to.
#[no_mangle]
pub extern "C" fn fmi3GetFMUState(c: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    run(c, Func3::GetFMUState, |inst, _| {
        let s = inst.get_state()?;
        // SAFETY: FMUState is the importer's slot (checked for NULL inside).
        unsafe { store_state(FMUState, s) }
    })
}

/// fmi3SetFMUState.
#[no_mangle]
pub extern "C" fn fmi3SetFMUState(c: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    run(c, Func3::SetFMUState, |inst, _| {
        let s = fmu_state(FMUState)?.state.clone();
        inst.set_state(&s)
    })
}

/// fmi3FreeFMUState: sets `*FMUState` to NULL; NULL is fine.
#[no_mangle]
pub extern "C" fn fmi3FreeFMUState(c: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: FMUState is the importer's slot (checked for NULL inside).
    run(c, Func3::FreeFMUState, |_, _| unsafe {
        free_state(FMUState)
    })
}

/// fmi3SerializedFMUStateSize.
#[no_mangle]
pub extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    run(c, Func3::SerializedFMUStateSize, |_, _| {
        let n = serial::to_bytes(&fmu_state(FMUState)?.state).len();
        // SAFETY: the importer's size slot (checked for NULL inside).
        unsafe { write(size, n, "size") }
    })
}

/// fmi3SerializeFMUState.
#[no_mangle]
pub extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    run(c, Func3::SerializeFMUState, |_, _| {
        let bytes = serial::to_bytes(&fmu_state(FMUState)?.state);
        if size < bytes.len() {
            return Err(FmiError::error(format!(
                "size {size} is smaller than the serialized state ({} bytes)",
                bytes.len()
            )));
        }
        // SAFETY: the importer's buffer of `size` bytes.
        let out = unsafe { slice_mut(serializedState, bytes.len(), "serializedState")? };
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// fmi3DeserializeFMUState: allocates a state, or overwrites the one `*FMUState` points to.
#[no_mangle]
pub extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(c, Func3::DeserializeFMUState, |inst, _| {
        // SAFETY: the importer's buffer of `size` bytes.
        let bytes = unsafe { slice(serializedState, size, "serializedState")? };
        let s = serial::from_bytes(bytes)?;
        inst.check_state(&s)?;
        // SAFETY: FMUState is the importer's slot (checked for NULL inside).
        unsafe { store_state(FMUState, s) }
    })
}

// ---------------------------------------------------------------------------------------------
// Partial derivatives

/// The table rows of the unknowns and the knowns of a partial-derivative call, with the
/// lengths of its seed and sensitivity checked: `seed_of_knowns` for the directional
/// derivative (the seed is per known), false for the adjoint (per unknown).
#[allow(clippy::type_complexity)]
fn partials(
    view: &View,
    unknowns: &[u32],
    knowns: &[u32],
    n_seed: usize,
    n_sensitivity: usize,
    seed_of_knowns: bool,
) -> FmiResult<(Vec<u32>, Vec<u32>)> {
    let u = view.rows(unknowns, "an output or a state derivative")?;
    let k = view.rows(
        knowns,
        "a state or an input (the FMU's derivatives are by the states and the inputs only)",
    )?;
    let (want_seed, want_sens) = if seed_of_knowns {
        (k.len(), u.len())
    } else {
        (u.len(), k.len())
    };
    check_count(n_seed, want_seed, "nSeed")?;
    check_count(n_sensitivity, want_sens, "nSensitivity")?;
    Ok((u, k))
}

/// The body of both partial-derivative functions: `adjoint` false is the directional
/// derivative (`sensitivity = J seed`, the seed per known), true the adjoint one
/// (`sensitivity = J^T seed`, the seed per unknown).
#[allow(clippy::too_many_arguments)]
fn partial_derivative(
    c: fmi3Instance,
    func: Func3,
    (unknowns, n_unknowns): (*const fmi3ValueReference, usize),
    (knowns, n_knowns): (*const fmi3ValueReference, usize),
    (seed, n_seed): (*const fmi3Float64, usize),
    (sensitivity, n_sensitivity): (*mut fmi3Float64, usize),
    adjoint: bool,
) -> fmi3Status {
    run(c, func, |inst, view| {
        // SAFETY: the importer passes arrays of the lengths it gives.
        let (u, k) = unsafe {
            (
                slice(unknowns, n_unknowns, "unknowns")?,
                slice(knowns, n_knowns, "knowns")?,
            )
        };
        let (u, k) = partials(view, u, k, n_seed, n_sensitivity, !adjoint)?;
        // SAFETY: as above.
        let (seed, out) = unsafe {
            (
                slice(seed, n_seed, "seed")?,
                slice_mut(sensitivity, n_sensitivity, "sensitivity")?,
            )
        };
        if adjoint {
            inst.adjoint_derivative(&u, &k, seed, out)
        } else {
            inst.directional_derivative(&u, &k, seed, out)
        }
    })
}

/// fmi3GetDirectionalDerivative: sensitivity = J seed, J the exact Jacobian of the unknowns
/// (outputs, state derivatives; arrays by element) by the knowns (states, inputs).
#[no_mangle]
pub extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    partial_derivative(
        c,
        Func3::GetDirectionalDerivative,
        (unknowns, nUnknowns),
        (knowns, nKnowns),
        (seed, nSeed),
        (sensitivity, nSensitivity),
        false,
    )
}

/// fmi3GetAdjointDerivative: sensitivity = J^T seed (the seed per unknown, the sensitivity
/// per known), from the exact directional derivatives.
#[no_mangle]
pub extern "C" fn fmi3GetAdjointDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    partial_derivative(
        c,
        Func3::GetAdjointDerivative,
        (unknowns, nUnknowns),
        (knowns, nKnowns),
        (seed, nSeed),
        (sensitivity, nSensitivity),
        true,
    )
}

// ---------------------------------------------------------------------------------------------
// What the FMUs do not support: configuration mode, clocks, discrete-state evaluation

const NO_STRUCTURAL: &str =
    "the FMU has no structural parameters, hence no configuration mode (one FMU per refinement m)";
const NO_CLOCKS: &str = "the FMU has no clocks";

/// fmi3EnterConfigurationMode (refused: no structural parameters).
#[no_mangle]
pub extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::EnterConfigurationMode, |_, _| {
        unsupported(NO_STRUCTURAL)
    })
}

/// fmi3ExitConfigurationMode (refused: no structural parameters).
#[no_mangle]
pub extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::ExitConfigurationMode, |_, _| {
        unsupported(NO_STRUCTURAL)
    })
}

/// The clock functions, all refused (the FMUs have no clocks).
macro_rules! no_clocks {
    ($($f:ident, $func:ident, ($($arg:ident: $t:ty),*);)*) => {$(
        #[doc = concat!("`", stringify!($f), "` (refused: the FMUs have no clocks).")]
        #[no_mangle]
        pub extern "C" fn $f(c: fmi3Instance, $($arg: $t),*) -> fmi3Status {
            $(let _ = $arg;)*
            run(c, Func3::$func, |_, _| unsupported(NO_CLOCKS))
        }
    )*};
}

no_clocks! {
    fmi3GetClock, GetClock, (vr: *const u32, n: usize, values: *mut fmi3Boolean);
    fmi3SetClock, SetClock, (vr: *const u32, n: usize, values: *const fmi3Boolean);
    fmi3GetIntervalDecimal, GetIntervalDecimal, (vr: *const u32, n: usize, intervals: *mut f64, qualifiers: *mut c_int);
    fmi3GetIntervalFraction, GetIntervalFraction, (vr: *const u32, n: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut c_int);
    fmi3GetShiftDecimal, GetShiftDecimal, (vr: *const u32, n: usize, shifts: *mut f64);
    fmi3GetShiftFraction, GetShiftFraction, (vr: *const u32, n: usize, counters: *mut u64, resolutions: *mut u64);
    fmi3SetIntervalDecimal, SetIntervalDecimal, (vr: *const u32, n: usize, intervals: *const f64);
    fmi3SetIntervalFraction, SetIntervalFraction, (vr: *const u32, n: usize, counters: *const u64, resolutions: *const u64);
    fmi3SetShiftDecimal, SetShiftDecimal, (vr: *const u32, n: usize, shifts: *const f64);
    fmi3SetShiftFraction, SetShiftFraction, (vr: *const u32, n: usize, counters: *const u64, resolutions: *const u64);
}

/// fmi3EvaluateDiscreteStates (refused: providesEvaluateDiscreteStates = false).
#[no_mangle]
pub extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::EvaluateDiscreteStates, |_, _| {
        unsupported(
            "the FMU has no discrete states to evaluate (providesEvaluateDiscreteStates = false)",
        )
    })
}

/// fmi3UpdateDiscreteStates (Model Exchange's event iteration): the film projected back onto
/// the closed loop when its closure residual asked for an event.
#[no_mangle]
pub extern "C" fn fmi3UpdateDiscreteStates(
    c: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    run(c, Func3::UpdateDiscreteStates, |inst, _| {
        let slots = [
            (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
            (terminateSimulation, "terminateSimulation"),
            (
                nominalsOfContinuousStatesChanged,
                "nominalsOfContinuousStatesChanged",
            ),
            (
                valuesOfContinuousStatesChanged,
                "valuesOfContinuousStatesChanged",
            ),
            (nextEventTimeDefined, "nextEventTimeDefined"),
        ];
        if let Some((_, name)) = slots.iter().find(|(p, _)| p.is_null()) {
            return Err(FmiError::error(format!("{name} is NULL")));
        }
        if nextEventTime.is_null() {
            return Err(FmiError::error("nextEventTime is NULL"));
        }
        let e = inst.new_discrete_states()?;
        let flags = [
            e.new_discrete_states_needed,
            e.terminate_simulation,
            e.nominals_changed,
            e.values_changed,
            e.next_event_time.is_some(),
        ];
        for ((p, name), f) in slots.into_iter().zip(flags) {
            // SAFETY: non-null (checked above) output slots of the importer.
            unsafe { write(p, u8::from(f), name)? };
        }
        // SAFETY: non-null (checked above).
        unsafe {
            write(
                nextEventTime,
                e.next_event_time.unwrap_or(0.0),
                "nextEventTime",
            )
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange

/// fmi3EnterContinuousTimeMode.
#[no_mangle]
pub extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::EnterContinuousTimeMode, |inst, _| {
        inst.enter_continuous_time_mode()
    })
}

/// fmi3CompletedIntegratorStep: asks for an event when the film's loop closure drifted.
#[no_mangle]
pub extern "C" fn fmi3CompletedIntegratorStep(
    c: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    run(c, Func3::CompletedIntegratorStep, |inst, _| {
        if enterEventMode.is_null() || terminateSimulation.is_null() {
            return Err(FmiError::error(
                "enterEventMode or terminateSimulation is NULL",
            ));
        }
        let event = inst.completed_integrator_step()?;
        // SAFETY: non-null (checked above) output slots of the importer.
        unsafe {
            write(enterEventMode, u8::from(event), "enterEventMode")?;
            write(terminateSimulation, 0, "terminateSimulation")
        }
    })
}

/// fmi3SetTime.
#[no_mangle]
pub extern "C" fn fmi3SetTime(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    run(c, Func3::SetTime, |inst, _| inst.set_time(time))
}

/// fmi3SetContinuousStates.
#[no_mangle]
pub extern "C" fn fmi3SetContinuousStates(
    c: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    run(c, Func3::SetContinuousStates, |inst, _| {
        // SAFETY: the importer passes nContinuousStates values.
        let x = unsafe { slice(continuousStates, nContinuousStates, "continuousStates")? };
        inst.set_continuous_states(x)
    })
}

/// Defines a Model Exchange function that fills an importer's array of `n` reals.
macro_rules! me_array {
    ($($f:ident, $func:ident, $arg:ident, $n:ident, $method:ident;)*) => {$(
        #[doc = concat!("`", stringify!($f), "`.")]
        #[no_mangle]
        pub extern "C" fn $f(c: fmi3Instance, $arg: *mut fmi3Float64, $n: usize) -> fmi3Status {
            run(c, Func3::$func, |inst, _| {
                // SAFETY: the importer passes room for n values.
                let out = unsafe { slice_mut($arg, $n, stringify!($arg))? };
                inst.$method(out)
            })
        }
    )*};
}

me_array! {
    fmi3GetContinuousStateDerivatives, GetContinuousStateDerivatives, derivatives, nContinuousStates, get_derivatives;
    fmi3GetEventIndicators, GetEventIndicators, eventIndicators, nEventIndicators, get_event_indicators;
    fmi3GetContinuousStates, GetContinuousStates, continuousStates, nContinuousStates, get_continuous_states;
    fmi3GetNominalsOfContinuousStates, GetNominalsOfContinuousStates, nominals, nContinuousStates, get_nominals;
}

/// fmi3GetNumberOfEventIndicators.
#[no_mangle]
pub extern "C" fn fmi3GetNumberOfEventIndicators(
    c: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    run(c, Func3::GetNumberOfEventIndicators, |inst, _| {
        let n = inst.table().n_event_indicators();
        // SAFETY: the importer's slot (checked for NULL inside).
        unsafe { write(nEventIndicators, n, "nEventIndicators") }
    })
}

/// fmi3GetNumberOfContinuousStates.
#[no_mangle]
pub extern "C" fn fmi3GetNumberOfContinuousStates(
    c: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    run(c, Func3::GetNumberOfContinuousStates, |inst, _| {
        let n = inst.table().n_states();
        // SAFETY: the importer's slot (checked for NULL inside).
        unsafe { write(nContinuousStates, n, "nContinuousStates") }
    })
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation

/// fmi3EnterStepMode (refused: without event mode, fmi3ExitInitializationMode enters Step
/// Mode itself).
#[no_mangle]
pub extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
    run(c, Func3::EnterStepMode, |_, _| {
        unsupported(
            "the FMU's Co-Simulation has no event mode (hasEventMode = false): \
             fmi3ExitInitializationMode enters Step Mode",
        )
    })
}

/// fmi3GetOutputDerivatives (refused: maxOutputDerivativeOrder = 0).
#[no_mangle]
pub extern "C" fn fmi3GetOutputDerivatives(
    c: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _orders: *const i32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    run(c, Func3::GetOutputDerivatives, |_, _| {
        unsupported("the FMU provides no output derivatives (maxOutputDerivativeOrder = 0)")
    })
}

/// fmi3DoStep: from `currentCommunicationPoint` by `communicationStepSize`, never early, never
/// asking for event handling; `lastSuccessfulTime` is the FMU's time after the call (the
/// start of the step when it failed).
#[no_mangle]
pub extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    run(c, Func3::DoStep, |inst, _| {
        let flags = [
            (eventHandlingNeeded, "eventHandlingNeeded"),
            (terminateSimulation, "terminateSimulation"),
            (earlyReturn, "earlyReturn"),
        ];
        if let Some((_, name)) = flags.iter().find(|(p, _)| p.is_null()) {
            return Err(FmiError::error(format!("{name} is NULL")));
        }
        if lastSuccessfulTime.is_null() {
            return Err(FmiError::error("lastSuccessfulTime is NULL"));
        }
        let r = inst.do_step(currentCommunicationPoint, communicationStepSize);
        for (p, name) in flags {
            // SAFETY: non-null (checked above) output slots of the importer.
            unsafe { write(p, 0, name)? };
        }
        // SAFETY: non-null (checked above).
        unsafe {
            write(
                lastSuccessfulTime,
                inst.last_successful_time(),
                "lastSuccessfulTime",
            )?
        };
        r
    })
}

/// fmi3ActivateModelPartition (refused: not a Scheduled Execution FMU).
#[no_mangle]
pub extern "C" fn fmi3ActivateModelPartition(
    c: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    run(c, Func3::ActivateModelPartition, |_, _| {
        unsupported("the FMU is not a Scheduled Execution FMU: it has no model partitions")
    })
}
