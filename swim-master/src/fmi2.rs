//! The FMI 2.0 Co-Simulation calls the master makes, on an FMU's shared library loaded with
//! libloading: the only module with `unsafe`. A [`Library`] holds the library and its fmi2*
//! functions; an [`Instance`] is one fmi2Component, whose every call is checked (a status above
//! fmi2Warning is a failure, as fmpy counts it) and which fmi2FreeInstance frees on drop. The
//! callbacks: a logger that keeps the FMU's messages, so that a failure carries the FMU's own
//! words, and calloc/free from the C library for the memory callbacks.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::rc::Rc;
use std::sync::{Mutex, PoisonError};

type Component = *mut c_void;
type Status = c_int;

const FMI2_OK: Status = 0;
const FMI2_WARNING: Status = 1;
const FMI2_CO_SIMULATION: c_int = 1;
const FMI2_FALSE: c_int = 0;
const FMI2_TRUE: c_int = 1;

/// fmi2CallbackLogger without its variadic tail. The FMUs of this project pass the message as
/// the format (with `%` doubled) and no arguments, and on the x86-64 ABIs a fixed-argument
/// function reads the fixed arguments of a variadic call alike.
type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char);
type AllocateFn = unsafe extern "C" fn(usize, usize) -> *mut c_void;
type FreeFn = unsafe extern "C" fn(*mut c_void);
type StepFinishedFn = unsafe extern "C" fn(*mut c_void, Status);

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// fmi2CallbackFunctions.
#[repr(C)]
struct Callbacks {
    logger: Option<LoggerFn>,
    allocate_memory: Option<AllocateFn>,
    free_memory: Option<FreeFn>,
    step_finished: Option<StepFinishedFn>,
    component_environment: *mut c_void,
}

/// One message the FMU logged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Log {
    /// Its fmi2Status.
    pub status: i32,
    /// Its category.
    pub category: String,
    /// The message.
    pub message: String,
}

/// The most messages an instance keeps (the newest): a bound on the memory of an FMU that
/// warns at every step.
const KEEP: usize = 64;

type Logs = Mutex<Vec<Log>>;

/// The logger: appends the message to the [`Logs`] that the environment points to.
extern "C" fn logger(
    env: *mut c_void,
    _instance_name: *const c_char,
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
    // (the box is dropped after fmi2FreeInstance).
    let logs = unsafe { &*(env as *const Logs) };
    let mut logs = logs.lock().unwrap_or_else(PoisonError::into_inner);
    if logs.len() >= KEEP {
        logs.drain(..KEEP / 2);
    }
    logs.push(Log {
        status,
        category: text(category),
        message: text(message).replace("%%", "%"),
    });
}

macro_rules! functions {
    ($( $field:ident: $symbol:literal => fn($($arg:ty),*) $(-> $ret:ty)?; )*) => {
        /// The fmi2* functions the master calls.
        struct Functions {
            $( $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl Functions {
            fn load(lib: &libloading::Library) -> Result<Functions, String> {
                Ok(Functions {
                    $( $field: {
                        // SAFETY: the symbol is the FMU's exported C function of this signature
                        // (fmi2Functions.h); the pointer is used only while `lib` is loaded
                        // (Library keeps both).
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
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component;
    free_instance: "fmi2FreeInstance" => fn(Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Component) -> Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Component) -> Status;
    terminate: "fmi2Terminate" => fn(Component) -> Status;
    set_real: "fmi2SetReal" => fn(Component, *const u32, usize, *const f64) -> Status;
    set_integer: "fmi2SetInteger" => fn(Component, *const u32, usize, *const c_int) -> Status;
    get_real: "fmi2GetReal" => fn(Component, *const u32, usize, *mut f64) -> Status;
    do_step: "fmi2DoStep" => fn(Component, f64, f64, c_int) -> Status;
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
        // loaded by an importer, and the master calls it only through fmi2Functions.h.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("it does not load ({e})"))?;
        let functions = Functions::load(&lib)?;
        Ok(Library {
            functions,
            _lib: lib,
        })
    }
}

/// One Co-Simulation instance; fmi2FreeInstance on drop.
pub struct Instance {
    lib: Rc<Library>,
    c: Component,
    /// The component's name, which messages start with.
    component: String,
    logs: Box<Logs>,
    _callbacks: Box<Callbacks>,
    _strings: [CString; 3],
}

fn status_name(status: Status) -> &'static str {
    match status {
        0 => "ok",
        1 => "warning",
        2 => "discard",
        3 => "error",
        4 => "fatal",
        5 => "pending",
        _ => "illegal return code",
    }
}

fn c_string(s: &str, what: &str) -> Result<CString, String> {
    CString::new(s).map_err(|_| format!("{what} {s:?} holds a NUL character"))
}

impl Instance {
    /// fmi2Instantiate as a Co-Simulation slave (not visible, logging off) of the component
    /// `component`, named `instance_name`, with the FMU's GUID and the `file:` URI of its
    /// unpacked resources.
    pub fn new(
        lib: Rc<Library>,
        component: &str,
        instance_name: &str,
        guid: &str,
        resources: &str,
    ) -> Result<Instance, String> {
        let strings = [
            c_string(instance_name, "instance name")?,
            c_string(guid, "GUID")?,
            c_string(resources, "resource location")?,
        ];
        let logs: Box<Logs> = Box::default();
        let callbacks = Box::new(Callbacks {
            logger: Some(logger),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: &*logs as *const Logs as *mut c_void,
        });
        // SAFETY: valid NUL-terminated strings and callbacks, all kept alive with the instance.
        let c = unsafe {
            (lib.functions.instantiate)(
                strings[0].as_ptr(),
                FMI2_CO_SIMULATION,
                strings[1].as_ptr(),
                strings[2].as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                FMI2_FALSE,
            )
        };
        let instance = Instance {
            lib,
            c,
            component: component.to_string(),
            logs,
            _callbacks: callbacks,
            _strings: strings,
        };
        if c.is_null() {
            return Err(instance.failure("fmi2Instantiate", "returned NULL"));
        }
        Ok(instance)
    }

    /// The FMU's messages of warnings and errors, oldest first, joined.
    fn messages(&self) -> String {
        let logs = self.logs.lock().unwrap_or_else(PoisonError::into_inner);
        let texts: Vec<&str> = logs
            .iter()
            .filter(|l| l.status >= FMI2_WARNING)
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
        if status == FMI2_OK || status == FMI2_WARNING {
            Ok(())
        } else {
            Err(self.failure(
                function,
                &format!("failed with status {status} ({})", status_name(status)),
            ))
        }
    }

    /// fmi2SetupExperiment without a tolerance or a stop time.
    pub fn setup_experiment(&mut self, start_time: f64) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe {
            (self.lib.functions.setup_experiment)(
                self.c, FMI2_FALSE, 0.0, start_time, FMI2_FALSE, 0.0,
            )
        };
        self.check("fmi2SetupExperiment", status)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", status)
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", status)
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.terminate)(self.c) };
        self.check("fmi2Terminate", status)
    }

    /// fmi2SetReal of `values` to the variables `vrs` (as many).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(self.failure("fmi2SetReal", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", status)
    }

    /// fmi2SetInteger of `values` to the variables `vrs` (as many).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        if vrs.len() != values.len() {
            return Err(self.failure("fmi2SetInteger", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", status)
    }

    /// fmi2GetReal of the variables `vrs` into `out` (as many).
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        if vrs.len() != out.len() {
            return Err(self.failure("fmi2GetReal", "called with unequal lengths"));
        }
        // SAFETY: a live instance; both arrays hold vrs.len() elements.
        let status = unsafe {
            (self.lib.functions.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", status)
    }

    /// fmi2DoStep from `t` over `h` (noSetFMUStatePriorToCurrentPoint true, as fmpy).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.functions.do_step)(self.c, t, h, FMI2_TRUE) };
        self.check("fmi2DoStep", status)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live instance, freed once; the callbacks and logs it uses are dropped
            // after this.
            unsafe { (self.lib.functions.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }
}
