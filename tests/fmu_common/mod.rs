//! The built FMUs' shared libraries as an importer sees them, shared by the adversarial FMU
//! tests (state machine table, misuse, property-based sequences) and by fmu-drive, the same
//! loader built for Windows and run under wine: the binary of this platform (`.so`; `.dll`
//! under wine) is unpacked from
//! `target/fmu/LaminatedFin.fmu` (or `LAMFIN_FMU`; `Servo.fmu` and `Hull.fmu` next to it) with
//! its `resources/`, loaded with libloading, and every one of the 44 functions of
//! fmi2Functions.h is reached through a raw C function pointer. Instances get the unpacked
//! resources' URI, as an importer passes it, so the fin's library reads its refinement from
//! `resources/refinement.json`.
#![allow(dead_code)]

use lamfin::fmi2::models::fin::refinement::{parse_resource_json, RESOURCE_FILE};
use lamfin::fmi2::models::fin::FinTable;
use lamfin::fmi2::models::{hull, servo};
use lamfin::fmi2::variables::Table;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

pub type C = *mut c_void;
pub type St = c_int;
pub const OK: St = 0;
pub const WARNING: St = 1;
pub const DISCARD: St = 2;
pub const ERROR: St = 3;
pub const ME: c_int = 0;
pub const CS: c_int = 1;

/// fmi2CallbackLogger without its variadic tail: the FMU passes the message as the format
/// ('%' doubled) and no arguments, so a fixed-argument function reads it.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, St, *const c_char, *const c_char);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<LoggerFn>,
    pub allocate: *const c_void,
    pub free: *const c_void,
    pub step_finished: *const c_void,
    pub env: *mut c_void,
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Default, Debug, Clone, Copy)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_changed: c_int,
    pub values_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

macro_rules! api {
    ($( $field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?; )*) => {
        /// The FMU's functions.
        pub struct Api {
            pub guid: CString,
            /// `file://` URI of the unpacked `resources/`.
            pub resources: CString,
            /// The FMU's table (the fin's: of its refinement, from its
            /// `resources/refinement.json`).
            pub table: &'static Table,
            /// The fin's table, for the fin's FMU.
            pub fin: Option<&'static FinTable>,
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }
        impl Api {
            fn load(
                lib: &'static libloading::Library,
                guid: CString,
                resources: CString,
                table: &'static Table,
                fin: Option<&'static FinTable>,
            ) -> Api {
                // SAFETY: the symbols are the FMU's exported C functions with these signatures
                // (fmi2Functions.h); the library is leaked, so the pointers stay valid.
                unsafe {
                    Api {
                        guid,
                        resources,
                        table,
                        fin,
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
    set_debug_logging: "fmi2SetDebugLogging" => fn(C, c_int, usize, *const *const c_char) -> St;
    instantiate: "fmi2Instantiate" => fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> C;
    free_instance: "fmi2FreeInstance" => fn(C);
    setup_experiment: "fmi2SetupExperiment" => fn(C, c_int, f64, f64, c_int, f64) -> St;
    enter_init: "fmi2EnterInitializationMode" => fn(C) -> St;
    exit_init: "fmi2ExitInitializationMode" => fn(C) -> St;
    terminate: "fmi2Terminate" => fn(C) -> St;
    reset: "fmi2Reset" => fn(C) -> St;
    get_real: "fmi2GetReal" => fn(C, *const u32, usize, *mut f64) -> St;
    get_integer: "fmi2GetInteger" => fn(C, *const u32, usize, *mut c_int) -> St;
    get_boolean: "fmi2GetBoolean" => fn(C, *const u32, usize, *mut c_int) -> St;
    get_string: "fmi2GetString" => fn(C, *const u32, usize, *mut *const c_char) -> St;
    set_real: "fmi2SetReal" => fn(C, *const u32, usize, *const f64) -> St;
    set_integer: "fmi2SetInteger" => fn(C, *const u32, usize, *const c_int) -> St;
    set_boolean: "fmi2SetBoolean" => fn(C, *const u32, usize, *const c_int) -> St;
    set_string: "fmi2SetString" => fn(C, *const u32, usize, *const *const c_char) -> St;
    get_fmu_state: "fmi2GetFMUstate" => fn(C, *mut C) -> St;
    set_fmu_state: "fmi2SetFMUstate" => fn(C, C) -> St;
    free_fmu_state: "fmi2FreeFMUstate" => fn(C, *mut C) -> St;
    serialized_size: "fmi2SerializedFMUstateSize" => fn(C, C, *mut usize) -> St;
    serialize: "fmi2SerializeFMUstate" => fn(C, C, *mut c_char, usize) -> St;
    deserialize: "fmi2DeSerializeFMUstate" => fn(C, *const c_char, usize, *mut C) -> St;
    directional: "fmi2GetDirectionalDerivative" => fn(C, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> St;
    enter_event_mode: "fmi2EnterEventMode" => fn(C) -> St;
    new_discrete_states: "fmi2NewDiscreteStates" => fn(C, *mut EventInfo) -> St;
    enter_ct_mode: "fmi2EnterContinuousTimeMode" => fn(C) -> St;
    completed_step: "fmi2CompletedIntegratorStep" => fn(C, c_int, *mut c_int, *mut c_int) -> St;
    set_time: "fmi2SetTime" => fn(C, f64) -> St;
    set_states: "fmi2SetContinuousStates" => fn(C, *const f64, usize) -> St;
    get_derivatives: "fmi2GetDerivatives" => fn(C, *mut f64, usize) -> St;
    get_event_indicators: "fmi2GetEventIndicators" => fn(C, *mut f64, usize) -> St;
    get_states: "fmi2GetContinuousStates" => fn(C, *mut f64, usize) -> St;
    get_nominals: "fmi2GetNominalsOfContinuousStates" => fn(C, *mut f64, usize) -> St;
    set_input_derivatives: "fmi2SetRealInputDerivatives" => fn(C, *const u32, usize, *const c_int, *const f64) -> St;
    get_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(C, *const u32, usize, *const c_int, *mut f64) -> St;
    do_step: "fmi2DoStep" => fn(C, f64, f64, c_int) -> St;
    cancel_step: "fmi2CancelStep" => fn(C) -> St;
    get_status: "fmi2GetStatus" => fn(C, c_int, *mut c_int) -> St;
    get_real_status: "fmi2GetRealStatus" => fn(C, c_int, *mut f64) -> St;
    get_integer_status: "fmi2GetIntegerStatus" => fn(C, c_int, *mut c_int) -> St;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(C, c_int, *mut c_int) -> St;
    get_string_status: "fmi2GetStringStatus" => fn(C, c_int, *mut *const c_char) -> St;
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The fin's FMU (built unless `LAMFIN_FMU` is set), unpacked and loaded once per process.
pub fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| load("LaminatedFin"))
}

/// The FMU of model `id` (`LaminatedFin`, `Servo`, `Hull`), loaded once per process.
pub fn api_of(id: &str) -> &'static Api {
    static SERVO: OnceLock<Api> = OnceLock::new();
    static HULL: OnceLock<Api> = OnceLock::new();
    match id {
        "LaminatedFin" => api(),
        "Servo" => SERVO.get_or_init(|| load(id)),
        "Hull" => HULL.get_or_init(|| load(id)),
        other => panic!("no FMU {other}"),
    }
}

/// Where the fin's FMU is: `LAMFIN_FMU`, or target/fmu/LaminatedFin.fmu built by fmu-build.
pub fn fin_fmu() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| match std::env::var_os("LAMFIN_FMU") {
        Some(p) => PathBuf::from(p),
        None => {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let st = std::process::Command::new(cargo)
                .current_dir(root())
                .args(["run", "--release", "-q", "-p", "fmu-build"])
                // Quiet too the cargo builds fmu-build runs (one per platform); errors show.
                .env("CARGO_TERM_QUIET", "true")
                .stdout(std::process::Stdio::null())
                .status()
                .expect("run fmu-build");
            assert!(st.success(), "fmu-build failed");
            root().join("target/fmu/LaminatedFin.fmu")
        }
    })
    .clone()
}

/// Unpacks and loads the FMU of model `id`.
fn load(id: &str) -> Api {
    let fin = fin_fmu();
    let fmu = if id == "LaminatedFin" {
        fin
    } else {
        fin.with_file_name(format!("{id}.fmu"))
    };
    let mut zip = zip::ZipArchive::new(
        std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("open {}: {e}", fmu.display())),
    )
    .expect("zip");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .expect("modelDescription.xml in the .fmu")
        .read_to_string(&mut xml)
        .unwrap();
    let guid = xml
        .split("guid=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .expect("guid attribute")
        .to_string();
    let exe = std::env::current_exe().unwrap();
    let tag = exe.file_stem().unwrap().to_string_lossy().into_owned();
    let dir = std::env::temp_dir().join(format!("lamfin-{tag}-{id}-{}", std::process::id()));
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
    let (table, fin): (&'static Table, _) = match id {
        "LaminatedFin" => {
            let text = std::fs::read_to_string(resources.join(RESOURCE_FILE))
                .expect("resources/refinement.json in the .fmu");
            let m = parse_resource_json(&text).expect("refinement.json parses");
            let t: &'static FinTable = Box::leak(Box::new(FinTable::new(m)));
            (t, Some(t))
        }
        "Servo" => (&servo::table().table, None),
        _ => (&hull::table().table, None),
    };
    let uri = CString::new(file_uri(&resources)).unwrap();
    // SAFETY: loading the FMU's library runs no initialisers beyond Rust's std.
    let lib = unsafe { libloading::Library::new(&so) }.expect("load the FMU's library");
    Api::load(
        Box::leak(Box::new(lib)),
        CString::new(guid).unwrap(),
        uri,
        table,
        fin,
    )
}

/// The FMI 2.0 platform folder of the machine this runs on (the loader runs on Linux, and
/// under wine as a Windows program: tests/fmu_win64.rs).
pub const PLATFORM: &str = if cfg!(windows) {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "linux64"
};

/// The FMU's binary of model `id` for this platform: `binaries/<platform>/<id>.<ext>`.
pub fn binary_entry(id: &str) -> String {
    format!(
        "binaries/{PLATFORM}/{id}.{}",
        std::env::consts::DLL_EXTENSION
    )
}

/// The `file:` URI of an absolute local directory, as importers pass `fmuResourceLocation`:
/// `file:///dir` on Unix, `file:///C:/dir` on Windows (RFC 8089). Spaces and `%` escaped.
pub fn file_uri(dir: &std::path::Path) -> String {
    let path = dir.display().to_string().replace('\\', "/");
    let path = path.replace('%', "%25").replace(' ', "%20");
    if path.starts_with('/') {
        format!("file://{path}")
    } else {
        format!("file:///{path}")
    }
}

/// The fin's variable table (of the FMU under test).
pub fn table() -> &'static FinTable {
    api().fin.expect("the fin's FMU")
}

/// One logged message.
#[derive(Debug, Clone)]
pub struct Log {
    pub status: St,
    pub category: String,
    pub message: String,
}

pub type Logs = Mutex<Vec<Log>>;

/// The importer's logger: appends to the `Logs` behind the component environment.
pub unsafe extern "C" fn collect(
    env: *mut c_void,
    _name: *const c_char,
    status: St,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the Arc<Logs> pointer given at instantiation (alive as long as the
    // instance); the strings are the FMU's NUL-terminated strings for the call's duration.
    unsafe {
        let logs = &*(env as *const Logs);
        let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        logs.lock().unwrap().push(Log {
            status,
            category: s(category),
            message: s(message).replace("%%", "%"),
        });
    }
}

/// One instance with its log; freed on drop.
pub struct Inst {
    pub api: &'static Api,
    pub c: C,
    pub kind: c_int,
    pub logs: Arc<Logs>,
    _callbacks: Box<Callbacks>,
    pub t: &'static Table,
}

// SAFETY: an instance is used from one thread at a time (moved, never shared), as FMI 2.0
// allows; the logs are behind a Mutex.
unsafe impl Send for Inst {}

impl Inst {
    /// A new instance (loggingOn as given) of the FMU under test, given its unpacked
    /// resources; panics if refused.
    pub fn new(kind: c_int, logging_on: bool) -> Inst {
        Inst::of(api(), kind, logging_on)
    }

    /// A new instance of the FMU of `api`.
    pub fn of(api: &'static Api, kind: c_int, logging_on: bool) -> Inst {
        Inst::with_api(
            api,
            kind,
            logging_on,
            &api.guid,
            Some(&api.resources),
            api.table,
        )
        .unwrap_or_else(|logs| panic!("instantiate: {logs:?}"))
    }

    /// An instance with this GUID and resource location (None: NULL), whose variables are
    /// those of `t`; the messages logged if refused.
    pub fn with(
        kind: c_int,
        logging_on: bool,
        guid: &CStr,
        resources: Option<&CStr>,
        t: &'static Table,
    ) -> Result<Inst, Vec<Log>> {
        Inst::with_api(api(), kind, logging_on, guid, resources, t)
    }

    /// As [`Inst::with`], through the library of `api`.
    pub fn with_api(
        api: &'static Api,
        kind: c_int,
        logging_on: bool,
        guid: &CStr,
        resources: Option<&CStr>,
        t: &'static Table,
    ) -> Result<Inst, Vec<Log>> {
        let logs = Arc::new(Logs::default());
        let callbacks = Box::new(Callbacks {
            logger: Some(collect),
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: Arc::as_ptr(&logs) as *mut c_void,
        });
        let name = CString::new("adversary").unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.map_or(std::ptr::null(), CStr::as_ptr),
                &*callbacks,
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            return Err(logs.lock().unwrap().clone());
        }
        Ok(Inst {
            api,
            c,
            kind,
            logs,
            _callbacks: callbacks,
            t,
        })
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.t
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    }

    /// The error messages logged since the last call of `take_errors`.
    pub fn take_errors(&self) -> Vec<String> {
        let mut logs = self.logs.lock().unwrap();
        let out = logs
            .iter()
            .filter(|l| l.status == ERROR)
            .map(|l| l.message.clone())
            .collect();
        logs.clear();
        out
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

    pub fn setup(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }
    pub fn enter_init(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.enter_init)(self.c) }
    }
    pub fn exit_init(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.exit_init)(self.c) }
    }
    pub fn init(&self) {
        assert_eq!(self.setup(), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.exit_init(), OK);
    }
    pub fn reset(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.reset)(self.c) }
    }
    pub fn terminate(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.terminate)(self.c) }
    }
    pub fn get(&self, vrs: &[u32]) -> Result<Vec<f64>, St> {
        let mut v = vec![0.0; vrs.len()];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }
    pub fn get1(&self, name: &str) -> Result<f64, St> {
        self.get(&[self.vr(name)]).map(|v| v[0])
    }
    pub fn set(&self, vrs: &[u32], values: &[f64]) -> St {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: arrays of the lengths passed.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set1(&self, name: &str, value: f64) -> St {
        self.set(&[self.vr(name)], &[value])
    }
    pub fn step(&self, t: f64, h: f64) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.do_step)(self.c, t, h, 0) }
    }
    pub fn states(&self) -> Result<Vec<f64>, St> {
        let mut x = vec![0.0; self.t.n_states()];
        // SAFETY: room for nx values.
        let s = unsafe { (self.api.get_states)(self.c, x.as_mut_ptr(), x.len()) };
        if s == OK {
            Ok(x)
        } else {
            Err(s)
        }
    }
    pub fn set_states(&self, x: &[f64]) -> St {
        // SAFETY: nx values.
        unsafe { (self.api.set_states)(self.c, x.as_ptr(), x.len()) }
    }
    pub fn derivatives(&self) -> Result<Vec<f64>, St> {
        let mut dx = vec![0.0; self.t.n_states()];
        // SAFETY: room for nx values.
        let s = unsafe { (self.api.get_derivatives)(self.c, dx.as_mut_ptr(), dx.len()) };
        if s == OK {
            Ok(dx)
        } else {
            Err(s)
        }
    }
    pub fn new_discrete_states(&self) -> St {
        let mut info = EventInfo::default();
        // SAFETY: a valid eventInfo.
        unsafe { (self.api.new_discrete_states)(self.c, &mut info) }
    }
    pub fn enter_ct(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.enter_ct_mode)(self.c) }
    }
    pub fn enter_event(&self) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.enter_event_mode)(self.c) }
    }
    pub fn get_state(&self, slot: &mut C) -> St {
        // SAFETY: a valid slot.
        unsafe { (self.api.get_fmu_state)(self.c, slot) }
    }
    pub fn set_state(&self, s: C) -> St {
        // SAFETY: the FMU checks the state pointer.
        unsafe { (self.api.set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, slot: &mut C) -> St {
        // SAFETY: a valid slot.
        unsafe { (self.api.free_fmu_state)(self.c, slot) }
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}
