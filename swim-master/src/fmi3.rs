//! The FMI 3.0 Co-Simulation calls the master makes, on an FMU's shared library loaded with
//! libloading: with [`crate::fmi2`], the only modules with `unsafe`. A [`Library`] holds the
//! library and its fmi3* functions; an [`Instance`] is one fmi3Instance, whose every call is
//! checked (a status above fmi3Warning is a failure, as fmpy counts it) and which
//! fmi3FreeInstance frees on drop. The instance is made without event mode, early return or
//! intermediate update (`eventModeUsed`, `earlyReturnAllowed` false, no required intermediate
//! variables), so it goes from Initialization Mode straight to Step Mode, and an fmi3DoStep that
//! asks to terminate or says it returned early is a failure. The logger keeps the FMU's messages,
//! so that a failure carries the FMU's own words; FMI 3.0 has no memory callbacks.
#![allow(unsafe_code)]

use crate::fmi2::Log;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::rc::Rc;
use std::sync::{Mutex, PoisonError};

type Instance3 = *mut c_void;
type Status = c_int;

const FMI3_OK: Status = 0;
const FMI3_WARNING: Status = 1;

/// fmi3LogMessageCallback: the environment, the status, the category and the message (plain
/// text: FMI 3.0's logger is not variadic).
type LogMessageFn = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);
/// fmi3IntermediateUpdateCallback, never passed (only its type, for the NULL pointer).
type IntermediateUpdateFn =
    unsafe extern "C" fn(*mut c_void, f64, bool, bool, bool, bool, *mut u8, *mut f64);

/// The most messages an instance keeps (the newest): a bound on the memory of an FMU that
/// warns at every step.
const KEEP: usize = 64;

type Logs = Mutex<Vec<Log>>;

/// The logger: appends the message to the [`Logs`] that the environment points to.
extern "C" fn log_message(
    env: *mut c_void,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings, valid during the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the address of the instance's boxed Logs, which outlive the instance
    // (the box is dropped after fmi3FreeInstance).
    let logs = unsafe { &*(env as *const Logs) };
    let mut logs = logs.lock().unwrap_or_else(PoisonError::into_inner);
    if logs.len() >= KEEP {
        logs.drain(..KEEP / 2);
    }
    logs.push(Log {
        status,
        category: text(category),
        message: text(message),
    });
}

macro_rules! functions {
    ($( $field:ident: $symbol:literal => fn($($arg:ty),*) $(-> $ret:ty)?; )*) => {
        /// The fmi3* functions the master calls.
        struct Functions {
            $( $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl Functions {
            fn load(lib: &libloading::Library) -> Result<Functions, String> {
                Ok(Functions {
                    $( $field: {
                        // SAFETY: the symbol is the FMU's exported C function of this signature
                        // (fmi3FunctionTypes.h; fmi3Boolean is C's bool); the pointer is used
                        // only while `lib` is loaded (Library keeps both).
                        let symbol = unsafe {
                            lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                                concat!($symbol, "\0").as_bytes(),
                            )
                        };
                        *symbol.map_err(|e| format!("it has no function {} ({e})", $symbol))?
                    }, )*
                })
            }
        }
    };
}

functions! {
    instantiate: "fmi3InstantiateCoSimulation" => fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, *const u32, usize, *mut c_void, Option<LogMessageFn>, Option<IntermediateUpdateFn>) -> Instance3;
    free_instance: "fmi3FreeInstance" => fn(Instance3);
    enter_initialization_mode: "fmi3EnterInitializationMode" => fn(Instance3, bool, f64, f64, bool, f64) -> Status;
    exit_initialization_mode: "fmi3ExitInitializationMode" => fn(Instance3) -> Status;
    terminate: "fmi3Terminate" => fn(Instance3) -> Status;
    set_float64: "fmi3SetFloat64" => fn(Instance3, *const u32, usize, *const f64, usize) -> Status;
    set_int32: "fmi3SetInt32" => fn(Instance3, *const u32, usize, *const i32, usize) -> Status;
    set_int64: "fmi3SetInt64" => fn(Instance3, *const u32, usize, *const i64, usize) -> Status;
    get_float64: "fmi3GetFloat64" => fn(Instance3, *const u32, usize, *mut f64, usize) -> Status;
    do_step: "fmi3DoStep" => fn(Instance3, f64, f64, bool, *mut u8, *mut u8, *mut u8, *mut f64) -> Status;
}

/// An FMU's shared library and its functions.
pub struct Library {
    functions: Functions,
    // Declared after `functions`, whose pointers point into it.
    _lib: libloading::Library,
}

impl Library {
    /// Loads the binary at `path` and finds its functions; the error says why not.
    pub fn load(path: &Path) -> Result<Library, String> {
        // SAFETY: loading runs the library's initialisers; an FMU's binary is meant to be
        // loaded by an importer, and the master calls it only through fmi3Functions.h.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("it does not load ({e})"))?;
        let functions = Functions::load(&lib)?;
        Ok(Library {
            functions,
            _lib: lib,
        })
    }
}

/// One Co-Simulation instance; fmi3FreeInstance on drop.
pub struct Instance {
    lib: Rc<Library>,
    c: Instance3,
    /// The component's name, which messages start with.
    component: String,
    logs: Box<Logs>,
    _strings: [CString; 3],
}

fn status_name(status: Status) -> &'static str {
    match status {
        0 => "ok",
        1 => "warning",
        2 => "discard",
        3 => "error",
        4 => "fatal",
        _ => "illegal return code",
    }
}

fn c_string(s: &str, what: &str) -> Result<CString, String> {
    CString::new(s).map_err(|_| format!("{what} {s:?} holds a NUL character"))
}

impl Instance {
    /// fmi3InstantiateCoSimulation (not visible, logging off, no event mode, no early return,
    /// no intermediate update) of the component `component`, named `instance_name`, with the
    /// FMU's instantiation token and the native path of its unpacked resources (with a trailing
    /// separator).
    pub fn new(
        lib: Rc<Library>,
        component: &str,
        instance_name: &str,
        token: &str,
        resources: &str,
    ) -> Result<Instance, String> {
        let strings = [
            c_string(instance_name, "instance name")?,
            c_string(token, "instantiation token")?,
            c_string(resources, "resource path")?,
        ];
        let logs: Box<Logs> = Box::default();
        let env = &*logs as *const Logs as *mut c_void;
        // SAFETY: valid NUL-terminated strings, kept alive with the instance; no required
        // intermediate variables (a NULL array of 0); the environment is the boxed Logs, which
        // the instance keeps until after fmi3FreeInstance.
        let c = unsafe {
            (lib.functions.instantiate)(
                strings[0].as_ptr(),
                strings[1].as_ptr(),
                strings[2].as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(log_message),
                None,
            )
        };
        let instance = Instance {
            lib,
            c,
            component: component.to_string(),
            logs,
            _strings: strings,
        };
        if c.is_null() {
            return Err(instance.failure("fmi3InstantiateCoSimulation", "returned NULL"));
        }
        Ok(instance)
    }

    /// The FMU's messages of warnings and errors, oldest first, joined.
    fn messages(&self) -> String {
        let logs = self.logs.lock().unwrap_or_else(PoisonError::into_inner);
        let texts: Vec<&str> = logs
            .iter()
            .filter(|l| l.status >= FMI3_WARNING)
            .map(|l| l.message.as_str())
            .collect();
        texts.join("; ")
    }

    fn failure(&self, function: &str, what: &str) -> String {
        let messages = self.messages();
        let mut text = format!("{}: {function} {what}", self.component);
        if !messages.is_empty() {
            text.push_str(": ");
            text.push_str(&messages);
        }
        text
    }

    fn check(&self, function: &str, status: Status) -> Result<(), String> {
        if status == FMI3_OK || status == FMI3_WARNING {
            Ok(())
        } else {
            Err(self.failure(
                function,
                &format!("failed with status {status} ({})", status_name(status)),
            ))
        }
    }

    /// fmi3EnterInitializationMode at `start_time`, without a tolerance or a stop time.
    pub fn enter_initialization_mode(&mut self, start_time: f64) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe {
            (self.lib.functions.enter_initialization_mode)(
                self.c, false, 0.0, start_time, false, 0.0,
            )
        };
        self.check("fmi3EnterInitializationMode", status)
    }

    /// fmi3ExitInitializationMode (to Step Mode: the instance has no event mode).
    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.exit_initialization_mode)(self.c) };
        self.check("fmi3ExitInitializationMode", status)
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.terminate)(self.c) };
        self.check("fmi3Terminate", status)
    }

    /// fmi3SetFloat64 of `values` to the scalar variables `vrs` (one value each).
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(self.failure("fmi3SetFloat64", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.set_float64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check("fmi3SetFloat64", status)
    }

    /// fmi3SetInt32 of `values` to the scalar variables `vrs` (one value each).
    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(self.failure("fmi3SetInt32", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.set_int32)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check("fmi3SetInt32", status)
    }

    /// fmi3SetInt64 of `values` to the scalar variables `vrs` (one value each): FMI 3.0 sets
    /// enumerations so.
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(self.failure("fmi3SetInt64", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.set_int64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check("fmi3SetInt64", status)
    }

    /// fmi3GetFloat64 of the variables `vrs` into `out`, which holds as many values as they
    /// do together (an array's vr holds all its elements, in order).
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        // SAFETY: a live instance; vrs holds vrs.len() references and out room for out.len()
        // values (the FMU refuses a count that does not match the references).
        let status = unsafe {
            (self.lib.functions.get_float64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        self.check("fmi3GetFloat64", status)
    }

    /// fmi3DoStep from `t` over `h` (noSetFMUStatePriorToCurrentPoint true, as fmpy). A step
    /// after which the FMU asks to terminate, or that returned early (which it may not: early
    /// return was not allowed), is a failure. eventHandlingNeeded is not looked at: without
    /// event mode the FMU handles its events within the step.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, f64::NAN);
        // SAFETY: a live instance; the four output slots are valid for the call.
        let status = unsafe {
            (self.lib.functions.do_step)(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.check("fmi3DoStep", status)?;
        if terminate != 0 {
            return Err(self.failure(
                "fmi3DoStep",
                &format!("from t = {t:?} s asked to terminate the simulation"),
            ));
        }
        if early != 0 {
            return Err(self.failure(
                "fmi3DoStep",
                &format!(
                    "from t = {t:?} s returned early, at {last:?} s, though early return was not allowed"
                ),
            ));
        }
        Ok(())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live instance, freed once; the logs it uses are dropped after this.
            unsafe { (self.lib.functions.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }
}
