//! Every fmi2* function of the FMI 2.0 `fmi2Functions.h` (common, Model Exchange and
//! Co-Simulation), `extern "C"` and unmangled, a few lines each. All of the crate's unsafe code
//! is here: the FMI 2 types are declared once below, every pointer is checked for NULL before
//! it is read, and every body runs inside one panic boundary ([`run`], [`boundary`]) so that no
//! panic crosses into the importer (it is logged and becomes `fmi2Error`).
#![allow(non_snake_case, non_camel_case_types)]
// The exported functions take the importer's raw pointers by the C ABI's contract (FMI 2.0):
// each is checked for NULL and read only through the helpers below, in `unsafe` blocks.
#![allow(clippy::not_unsafe_ptr_arg_deref)]
#![deny(unsafe_op_in_unsafe_fn)]

use super::instance::{
    serial, Category, FmiError, FmiResult, FmuState, Func, Instance, Kind, Status,
};
use super::models::resolve;
use std::collections::BTreeSet;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// fmi2Component.
pub type fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type fmi2FMUstate = *mut c_void;
/// fmi2ValueReference.
pub type fmi2ValueReference = c_uint;
/// fmi2Real.
pub type fmi2Real = f64;
/// fmi2Integer.
pub type fmi2Integer = c_int;
/// fmi2Boolean.
pub type fmi2Boolean = c_int;
/// fmi2String.
pub type fmi2String = *const c_char;
/// fmi2Byte.
pub type fmi2Byte = c_char;
/// fmi2Status (fmi2OK = 0 ... fmi2Fatal = 4, fmi2Pending = 5).
pub type fmi2Status = c_int;
/// fmi2Type (fmi2ModelExchange = 0, fmi2CoSimulation = 1).
pub type fmi2Type = c_int;
/// fmi2StatusKind (fmi2DoStepStatus = 0, fmi2PendingStatus, fmi2LastSuccessfulTime,
/// fmi2Terminated).
pub type fmi2StatusKind = c_int;

const FMI2_OK: fmi2Status = 0;
const FMI2_ERROR: fmi2Status = 3;
const FMI2_TRUE: fmi2Boolean = 1;
const FMI2_FALSE: fmi2Boolean = 0;
const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
const FMI2_TERMINATED: fmi2StatusKind = 3;

/// fmi2CallbackLogger (variadic: the message is a printf format).
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
/// fmi2CallbackAllocateMemory.
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// fmi2CallbackFreeMemory.
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// fmi2StepFinished.
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

/// fmi2CallbackFunctions.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Logger (may be NULL here: then nothing is logged).
    pub logger: Option<fmi2CallbackLogger>,
    /// Not used (canNotUseMemoryManagementFunctions).
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    /// Not used.
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    /// Not used (no asynchronous steps).
    pub stepFinished: Option<fmi2StepFinished>,
    /// Passed back to the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2EventInfo {
    /// newDiscreteStatesNeeded.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// terminateSimulation.
    pub terminateSimulation: fmi2Boolean,
    /// nominalsOfContinuousStatesChanged.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// valuesOfContinuousStatesChanged.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// nextEventTimeDefined.
    pub nextEventTimeDefined: fmi2Boolean,
    /// nextEventTime.
    pub nextEventTime: fmi2Real,
}

/// Tag of a live component: a pointer that does not carry it is refused.
const LIVE: u64 = 0x4c61_6d46_696e_3230; // "LamFin20"
/// Tag of a live FMU state.
const LIVE_STATE: u64 = 0x4c61_6d53_7461_7465; // "LamState"

/// What an `fmi2Component` points to.
struct Component {
    tag: u64,
    inst: Instance,
}

/// What an `fmi2FMUstate` points to.
pub(crate) struct StateBox {
    tag: u64,
    pub(crate) state: FmuState,
}

pub(crate) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// The addresses of the live components and FMU states this library handed out: a pointer
/// is dereferenced only if it is one of them, so NULL, freed, foreign or twice-freed pointers
/// are refused without touching their memory.
pub(crate) static LIVE_COMPONENTS: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());
pub(crate) static LIVE_STATES: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

pub(crate) fn registry(set: &Mutex<BTreeSet<usize>>) -> std::sync::MutexGuard<'_, BTreeSet<usize>> {
    // A panic never happens while the lock is held; recover from poisoning all the same.
    set.lock().unwrap_or_else(|p| p.into_inner())
}

pub(crate) fn is_live(set: &Mutex<BTreeSet<usize>>, p: *mut c_void) -> bool {
    !p.is_null() && registry(set).contains(&(p as usize))
}

/// The live instance behind `c`, or None for NULL or a pointer this library did not hand out
/// (or already freed).
fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    if !is_live(&LIVE_COMPONENTS, c) {
        return None;
    }
    // SAFETY: `c` is a live Box<Component> from fmi2Instantiate (registered there, removed at
    // fmi2FreeInstance); the importer uses an instance from one thread at a time (FMI 2.0,
    // 2.1.3). The tag is a second check.
    let comp = unsafe { &mut *(c as *mut Component) };
    if comp.tag == LIVE {
        Some(&mut comp.inst)
    } else {
        None
    }
}

/// Where a refusal goes when there is no instance, hence no logger: standard error. The
/// prefix names the library, not a model: the same library is every FMU's (LaminatedFin,
/// Servo, Hull), and without an instance it does not know which one it was loaded as.
pub(crate) fn complain(message: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "lamfin FMU: {message}");
}

/// Runs `body` as `func` on the instance `c` inside the panic boundary.
fn run(c: fmi2Component, func: Func, body: impl FnOnce(&mut Instance) -> FmiResult) -> fmi2Status {
    let Some(inst) = instance(c) else {
        boundary((), || {
            complain(&format!(
                "{}: the instance {c:?} is NULL or not a live instance of this FMU (freed?)",
                func.name()
            ))
        });
        return FMI2_ERROR;
    };
    let r = catch_unwind(AssertUnwindSafe(|| inst.call(func, body)));
    match r {
        Ok(Ok(())) => FMI2_OK,
        Ok(Err(s)) => s as fmi2Status,
        Err(p) => {
            let e = FmiError::error(format!("internal error (panic): {}", panic_message(&*p)));
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fail(func, &e)));
            FMI2_ERROR
        }
    }
}

/// A panic boundary for the functions without an instance.
pub(crate) fn boundary<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

/// A slice from an importer's (pointer, length), refusing NULL with a length.
///
/// # Safety
/// A non-null `ptr` must be valid for `n` reads of `T`.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!("{what} is NULL (n = {n})")));
    }
    // SAFETY: the caller guarantees `ptr` is valid for `n` reads.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A mutable slice from an importer's (pointer, length), refusing NULL with a length.
///
/// # Safety
/// A non-null `ptr` must be valid for `n` writes of `T` and not aliased.
pub(crate) unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!("{what} is NULL (n = {n})")));
    }
    // SAFETY: the caller guarantees `ptr` is valid for `n` writes and not aliased.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// One output value through a pointer, refusing NULL.
///
/// # Safety
/// A non-null `ptr` must be valid for one write.
pub(crate) unsafe fn write<T>(ptr: *mut T, value: T, what: &str) -> FmiResult {
    if ptr.is_null() {
        return Err(FmiError::error(format!("{what} is NULL")));
    }
    // SAFETY: non-null, and the caller guarantees it is valid for one write.
    unsafe { ptr.write(value) };
    Ok(())
}

/// A C string, refusing NULL and non-UTF-8.
///
/// # Safety
/// A non-null `s` must point to a NUL-terminated string.
pub(crate) unsafe fn string<'a>(s: fmi2String, what: &str) -> FmiResult<&'a str> {
    if s.is_null() {
        return Err(FmiError::error(format!("{what} is NULL")));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map_err(|_| FmiError::error(format!("{what} is not UTF-8")))
}

/// The live FMU state behind `s`.
pub(crate) fn fmu_state<'a>(s: fmi2FMUstate) -> FmiResult<&'a mut StateBox> {
    if !is_live(&LIVE_STATES, s) {
        return Err(FmiError::error(
            "FMUstate is NULL or not a live FMU state of this FMU (freed?)",
        ));
    }
    // SAFETY: a live Box<StateBox> this library allocated (registered at allocation, removed
    // when freed); the tag is a second check.
    let b = unsafe { &mut *(s as *mut StateBox) };
    if b.tag != LIVE_STATE {
        return Err(FmiError::error("FMUstate is not a live state of this FMU"));
    }
    Ok(b)
}

/// Stores a state into `*slot`, reusing the box already there if any.
///
/// # Safety
/// `slot` must be valid for reads and writes (checked for NULL).
pub(crate) unsafe fn store_state(slot: *mut fmi2FMUstate, state: FmuState) -> FmiResult {
    if slot.is_null() {
        return Err(FmiError::error("FMUstate pointer is NULL"));
    }
    // SAFETY: non-null; the caller guarantees it is valid for reads and writes.
    let current = unsafe { *slot };
    if !current.is_null() {
        fmu_state(current)?.state = state;
        return Ok(());
    }
    let b = Box::new(StateBox {
        tag: LIVE_STATE,
        state,
    });
    let p = Box::into_raw(b) as fmi2FMUstate;
    registry(&LIVE_STATES).insert(p as usize);
    // SAFETY: valid for writes (above).
    unsafe { *slot = p };
    Ok(())
}

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

/// The importer's logger, with its environment and our instance name.
struct CLogger {
    f: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        // The message is the logger's printf format, with no arguments: a '%' in it is doubled,
        // so importers that format print it as is, and those that do not still get the text.
        let message = c_string(&message.replace('%', "%%"));
        // SAFETY: the logger is the importer's function for this instance; the strings live
        // for the call, and the format has no conversion that would read a variadic argument.
        unsafe {
            (self.f)(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Common functions

/// fmi2GetTypesPlatform: "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion: "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2SetDebugLogging.
#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    run(c, Func::SetDebugLogging, |inst| {
        // SAFETY: the importer passes nCategories category strings.
        let ptrs = unsafe { slice(categories, nCategories, "categories")? };
        let mut names = Vec::with_capacity(ptrs.len());
        for &p in ptrs {
            // SAFETY: each entry is a NUL-terminated string (checked for NULL).
            names.push(unsafe { string(p, "category")? });
        }
        inst.set_debug_logging(loggingOn != FMI2_FALSE, &names)
    })
}

/// fmi2Instantiate: both kinds; NULL on a bad argument, a GUID of another build, or resources
/// whose refinement is not the GUID's.
#[no_mangle]
pub extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    boundary(std::ptr::null_mut(), || {
        let cb = if functions.is_null() {
            None
        } else {
            // SAFETY: non-null; the importer passes a valid fmi2CallbackFunctions (copied).
            Some(unsafe { *functions })
        };
        // SAFETY: a non-null instanceName is NUL-terminated.
        let name = unsafe { string(instanceName, "instanceName") };
        let logger = cb.and_then(|cb| {
            cb.logger.map(|f| CLogger {
                f,
                env: cb.componentEnvironment,
                name: c_string(name.as_deref().unwrap_or("?")),
            })
        });
        let refuse = |msg: String| {
            if let Some(l) = &logger {
                l.log(
                    Status::Error,
                    Category::StatusError.name(),
                    &format!("fmi2Instantiate: {msg}"),
                );
            } else {
                complain(&format!("fmi2Instantiate: {msg}"));
            }
            std::ptr::null_mut()
        };
        match cb {
            None => return refuse("functions (fmi2CallbackFunctions) is NULL".into()),
            Some(cb) if cb.logger.is_none() => {
                return refuse(
                    "functions->logger is NULL: FMI 2.0 requires a logger callback".into(),
                )
            }
            Some(_) => {}
        }
        let name = match name {
            Ok(n) if !n.is_empty() => n.to_string(),
            Ok(_) => return refuse("instanceName is empty".into()),
            Err(e) => return refuse(e.message),
        };
        let kind = match fmuType {
            0 => Kind::ModelExchange,
            1 => Kind::CoSimulation,
            t => {
                return refuse(format!(
                    "fmuType {t} is neither fmi2ModelExchange nor fmi2CoSimulation"
                ))
            }
        };
        // SAFETY: a non-null fmuGUID is NUL-terminated.
        let guid = match unsafe { string(fmuGUID, "fmuGUID") } {
            Ok(g) => g,
            Err(e) => return refuse(e.message),
        };
        let location = if fmuResourceLocation.is_null() {
            None
        } else {
            // SAFETY: non-null, NUL-terminated.
            match unsafe { string(fmuResourceLocation, "fmuResourceLocation") } {
                Ok(uri) => Some(uri),
                Err(e) => return refuse(e.message),
            }
        };
        // The model of the GUID (the fin's refinement m: resources/refinement.json, checked
        // against the GUID).
        let resolved = match resolve(guid, location) {
            Ok(r) => r,
            Err(msg) => return refuse(msg),
        };
        let log: super::instance::Logger = match logger {
            Some(l) => Box::new(move |s, cat, msg| l.log(s, cat, msg)),
            None => Box::new(|_, _, _| {}),
        };
        match Instance::new(kind, &name, resolved, loggingOn != FMI2_FALSE, log) {
            Ok(inst) => {
                let p = Box::into_raw(Box::new(Component { tag: LIVE, inst })) as fmi2Component;
                registry(&LIVE_COMPONENTS).insert(p as usize);
                p
            }
            Err(e) => {
                complain(&format!("fmi2Instantiate: {}", e.message));
                std::ptr::null_mut()
            }
        }
    })
}

/// fmi2FreeInstance: NULL is fine; must not be called twice with the same value.
#[no_mangle]
pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    boundary((), || {
        if c.is_null() {
            return;
        }
        if instance(c).is_none() {
            complain(&format!(
                "fmi2FreeInstance: {c:?} is not a live instance of this FMU (freed twice?)"
            ));
            return;
        }
        registry(&LIVE_COMPONENTS).remove(&(c as usize));
        // SAFETY: `c` is a live Box<Component> from fmi2Instantiate (registered, now
        // unregistered, so a second call is refused); it is freed once here.
        let mut b = unsafe { Box::from_raw(c as *mut Component) };
        b.tag = 0;
        drop(b);
    })
}

/// fmi2SetupExperiment.
#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    run(c, Func::SetupExperiment, |inst| {
        inst.setup_experiment(
            startTime,
            (stopTimeDefined != FMI2_FALSE).then_some(stopTime),
        )
    })
}

/// fmi2EnterInitializationMode.
#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    run(c, Func::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode()
    })
}

/// fmi2ExitInitializationMode.
#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    run(c, Func::ExitInitializationMode, |inst| {
        inst.exit_initialization_mode()
    })
}

/// fmi2Terminate.
#[no_mangle]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    run(c, Func::Terminate, |inst| inst.terminate())
}

/// fmi2Reset.
#[no_mangle]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    run(c, Func::Reset, |inst| inst.reset())
}

/// fmi2GetReal.
#[no_mangle]
pub extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Func::GetReal, |inst| {
        // SAFETY: the importer passes nvr references and room for nvr values.
        let (vr, value) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        inst.get_real(vr, value)
    })
}

/// fmi2GetInteger.
#[no_mangle]
pub extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Func::GetInteger, |inst| {
        // SAFETY: the importer passes nvr references and room for nvr values.
        let (vr, value) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        inst.get_integer(vr, value)
    })
}

/// fmi2GetBoolean (the FMU has no Boolean variables).
#[no_mangle]
pub extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Func::GetBoolean, |inst| {
        // SAFETY: the importer passes nvr references.
        let vr = unsafe { slice(vr, nvr, "vr")? };
        inst.no_variables(vr, "Boolean")
    })
}

/// fmi2GetString (the FMU has no String variables).
#[no_mangle]
pub extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    run(c, Func::GetString, |inst| {
        // SAFETY: the importer passes nvr references.
        let vr = unsafe { slice(vr, nvr, "vr")? };
        inst.no_variables(vr, "String")
    })
}

/// fmi2SetReal.
#[no_mangle]
pub extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    run(c, Func::SetReal, |inst| {
        // SAFETY: the importer passes nvr references and nvr values.
        let (vr, value) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        inst.set_real(vr, value)
    })
}

/// fmi2SetInteger.
#[no_mangle]
pub extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    run(c, Func::SetInteger, |inst| {
        // SAFETY: the importer passes nvr references and nvr values.
        let (vr, value) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        inst.set_integer(vr, value)
    })
}

/// fmi2SetBoolean (the FMU has no Boolean variables).
#[no_mangle]
pub extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    run(c, Func::SetBoolean, |inst| {
        // SAFETY: the importer passes nvr references.
        let vr = unsafe { slice(vr, nvr, "vr")? };
        inst.no_variables(vr, "Boolean")
    })
}

/// fmi2SetString (the FMU has no String variables).
#[no_mangle]
pub extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    run(c, Func::SetString, |inst| {
        // SAFETY: the importer passes nvr references.
        let vr = unsafe { slice(vr, nvr, "vr")? };
        inst.no_variables(vr, "String")
    })
}

/// fmi2GetFMUstate: allocates a state, or overwrites the one `*FMUstate` points to.
#[no_mangle]
pub extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    run(c, Func::GetFMUstate, |inst| {
        let s = inst.get_state()?;
        // SAFETY: FMUstate is the importer's slot (checked for NULL inside).
        unsafe { store_state(FMUstate, s) }
    })
}

/// fmi2SetFMUstate.
#[no_mangle]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    run(c, Func::SetFMUstate, |inst| {
        let s = fmu_state(FMUstate)?.state.clone();
        inst.set_state(&s)
    })
}

/// fmi2FreeFMUstate: sets `*FMUstate` to NULL; NULL is fine.
#[no_mangle]
pub extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMUstate is the importer's slot (checked for NULL inside).
    run(c, Func::FreeFMUstate, |_| unsafe { free_state(FMUstate) })
}

/// Frees the state in `*slot` and sets the slot to NULL; a NULL slot or state is fine.
///
/// # Safety
/// A non-null `slot` must be valid for reads and writes.
pub(crate) unsafe fn free_state(slot: *mut fmi2FMUstate) -> FmiResult {
    if slot.is_null() {
        return Ok(());
    }
    // SAFETY: non-null slot of the importer, valid for reads and writes.
    let s = unsafe { *slot };
    if s.is_null() {
        return Ok(());
    }
    fmu_state(s)?;
    registry(&LIVE_STATES).remove(&(s as usize));
    // SAFETY: a live Box<StateBox> from this FMU (registered, now unregistered so it is
    // freed once): the slot is cleared and the tag zeroed.
    unsafe {
        let mut b = Box::from_raw(s as *mut StateBox);
        b.tag = 0;
        drop(b);
        *slot = std::ptr::null_mut();
    }
    Ok(())
}

/// fmi2SerializedFMUstateSize.
#[no_mangle]
pub extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    run(c, Func::SerializedFMUstateSize, |_| {
        let n = serial::to_bytes(&fmu_state(FMUstate)?.state).len();
        // SAFETY: the importer's size slot (checked for NULL inside).
        unsafe { write(size, n, "size") }
    })
}

/// fmi2SerializeFMUstate.
#[no_mangle]
pub extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    run(c, Func::SerializeFMUstate, |_| {
        let bytes = serial::to_bytes(&fmu_state(FMUstate)?.state);
        if size < bytes.len() {
            return Err(FmiError::error(format!(
                "size {size} is smaller than the serialized state ({} bytes)",
                bytes.len()
            )));
        }
        // SAFETY: the importer's buffer of `size` bytes.
        let out = unsafe { slice_mut(serializedState as *mut u8, bytes.len(), "serializedState")? };
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// fmi2DeSerializeFMUstate: allocates a state, or overwrites the one `*FMUstate` points to.
#[no_mangle]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, Func::DeSerializeFMUstate, |inst| {
        // SAFETY: the importer's buffer of `size` bytes.
        let bytes = unsafe { slice(serializedState as *const u8, size, "serializedState")? };
        let s = serial::from_bytes(bytes)?;
        inst.check_state(&s)?;
        // SAFETY: FMUstate is the importer's slot (checked for NULL inside).
        unsafe { store_state(FMUstate, s) }
    })
}

/// fmi2GetDirectionalDerivative.
#[no_mangle]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    run(c, Func::GetDirectionalDerivative, |inst| {
        // SAFETY: the importer passes arrays of the lengths it gives.
        let (u, k, dv, out) = unsafe {
            (
                slice(vUnknown_ref, nUnknown, "vUnknown_ref")?,
                slice(vKnown_ref, nKnown, "vKnown_ref")?,
                slice(dvKnown, nKnown, "dvKnown")?,
                slice_mut(dvUnknown, nUnknown, "dvUnknown")?,
            )
        };
        inst.directional_derivative(u, k, dv, out)
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange

/// fmi2EnterEventMode.
#[no_mangle]
pub extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    run(c, Func::EnterEventMode, |inst| inst.enter_event_mode())
}

/// fmi2NewDiscreteStates.
#[no_mangle]
pub extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    run(c, Func::NewDiscreteStates, |inst| {
        let e = inst.new_discrete_states()?;
        let info = fmi2EventInfo {
            newDiscreteStatesNeeded: boolean(e.new_discrete_states_needed),
            terminateSimulation: boolean(e.terminate_simulation),
            nominalsOfContinuousStatesChanged: boolean(e.nominals_changed),
            valuesOfContinuousStatesChanged: boolean(e.values_changed),
            nextEventTimeDefined: boolean(e.next_event_time.is_some()),
            nextEventTime: e.next_event_time.unwrap_or(0.0),
        };
        // SAFETY: the importer's eventInfo (checked for NULL inside).
        unsafe { write(eventInfo, info, "eventInfo") }
    })
}

/// fmi2EnterContinuousTimeMode.
#[no_mangle]
pub extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    run(c, Func::EnterContinuousTimeMode, |inst| {
        inst.enter_continuous_time_mode()
    })
}

/// fmi2CompletedIntegratorStep: asks for an event when the film loop closure has drifted past
/// [`super::instance::ME_EVENT_CLOSURE`] (event mode then projects it); never for termination.
#[no_mangle]
pub extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Func::CompletedIntegratorStep, |inst| {
        if enterEventMode.is_null() {
            return Err(FmiError::error("enterEventMode is NULL"));
        }
        if terminateSimulation.is_null() {
            return Err(FmiError::error("terminateSimulation is NULL"));
        }
        let event = inst.completed_integrator_step()?;
        // SAFETY: the importer's two flags (checked for NULL above and inside).
        unsafe {
            write(enterEventMode, boolean(event), "enterEventMode")?;
            write(terminateSimulation, FMI2_FALSE, "terminateSimulation")
        }
    })
}

/// fmi2SetTime.
#[no_mangle]
pub extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    run(c, Func::SetTime, |inst| inst.set_time(time))
}

/// fmi2SetContinuousStates.
#[no_mangle]
pub extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    run(c, Func::SetContinuousStates, |inst| {
        // SAFETY: the importer passes nx values.
        let x = unsafe { slice(x, nx, "x")? };
        inst.set_continuous_states(x)
    })
}

/// fmi2GetDerivatives.
#[no_mangle]
pub extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    run(c, Func::GetDerivatives, |inst| {
        // SAFETY: the importer passes room for nx values.
        let out = unsafe { slice_mut(derivatives, nx, "derivatives")? };
        inst.get_derivatives(out)
    })
}

/// fmi2GetEventIndicators.
#[no_mangle]
pub extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    run(c, Func::GetEventIndicators, |inst| {
        // SAFETY: the importer passes room for ni values.
        let out = unsafe { slice_mut(eventIndicators, ni, "eventIndicators")? };
        inst.get_event_indicators(out)
    })
}

/// fmi2GetContinuousStates.
#[no_mangle]
pub extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    run(c, Func::GetContinuousStates, |inst| {
        // SAFETY: the importer passes room for nx values.
        let out = unsafe { slice_mut(x, nx, "x")? };
        inst.get_continuous_states(out)
    })
}

/// fmi2GetNominalsOfContinuousStates.
#[no_mangle]
pub extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    run(c, Func::GetNominalsOfContinuousStates, |inst| {
        // SAFETY: the importer passes room for nx values.
        let out = unsafe { slice_mut(x_nominal, nx, "x_nominal")? };
        inst.get_nominals(out)
    })
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation

/// fmi2SetRealInputDerivatives: refused (canInterpolateInputs = false).
#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    run(c, Func::SetRealInputDerivatives, |_| {
        if nvr == 0 {
            return Ok(());
        }
        Err(FmiError::error(
            "canInterpolateInputs is false: input derivatives are not used",
        ))
    })
}

/// fmi2GetRealOutputDerivatives: refused (maxOutputDerivativeOrder = 0).
#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Func::GetRealOutputDerivatives, |_| {
        if nvr == 0 {
            return Ok(());
        }
        Err(FmiError::error(
            "maxOutputDerivativeOrder is 0: no output derivatives",
        ))
    })
}

/// fmi2DoStep.
#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    run(c, Func::DoStep, |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// fmi2CancelStep: refused (steps are synchronous, there is never one to cancel).
#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    run(c, Func::CancelStep, |_| Ok(()))
}

fn discard(what: &str) -> FmiResult {
    Err(FmiError {
        status: Status::Discard,
        message: format!("{what} is not available (steps are synchronous)"),
    })
}

/// fmi2GetStatus: fmi2Discard (no asynchronous step is ever pending).
#[no_mangle]
pub extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    run(c, Func::GetStatus, |_| discard("fmi2GetStatus"))
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime; other kinds fmi2Discard.
#[no_mangle]
pub extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    run(c, Func::GetRealStatus, |inst| {
        if s != FMI2_LAST_SUCCESSFUL_TIME {
            return discard(&format!("real status kind {s}"));
        }
        // SAFETY: the importer's value slot (checked for NULL inside).
        unsafe { write(value, inst.last_successful_time(), "value") }
    })
}

/// fmi2GetIntegerStatus: fmi2Discard (no integer status kind is defined).
#[no_mangle]
pub extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    run(c, Func::GetIntegerStatus, |_| {
        discard(&format!("integer status kind {s}"))
    })
}

/// fmi2GetBooleanStatus: fmi2Terminated is false; other kinds fmi2Discard.
#[no_mangle]
pub extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    run(c, Func::GetBooleanStatus, |_| {
        if s != FMI2_TERMINATED {
            return discard(&format!("boolean status kind {s}"));
        }
        // SAFETY: the importer's value slot (checked for NULL inside).
        unsafe { write(value, FMI2_FALSE, "value") }
    })
}

/// fmi2GetStringStatus: fmi2Discard (no asynchronous step is ever pending).
#[no_mangle]
pub extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    run(c, Func::GetStringStatus, |_| {
        discard(&format!("string status kind {s}"))
    })
}
