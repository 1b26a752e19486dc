//! The built FMU (`target/fmu/LaminatedFin.fmu`, made by fmu-build) driven as an importer
//! would: its `binaries/linux64/LaminatedFin.so` is unpacked and loaded with libloading, and
//! only the C functions are called. Model Exchange with our own integration loop over
//! fmi2GetDerivatives and Co-Simulation with fmi2DoStep both match the physics library run
//! directly; the state machine refuses wrong calls; FMU states roll back exactly; directional
//! derivatives (exact) match analytic entries and Richardson-extrapolated finite differences.
//!
//! Set `LAMFIN_FMU` to test another .fmu; otherwise fmu-build is run first.

mod child;
mod fmi2_functions;
use fmi2_functions::FMI2_FUNCTIONS;
use lamfin::fmi2::models::fin::refinement::{parse_resource_json, RESOURCE_FILE};
use lamfin::fmi2::models::fin::{FinTable as Table, Output};
use lamfin::integrate::Simulator;
use lamfin::model::{Integrator, Params};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

type C = *mut c_void;
type St = c_int;
const OK: St = 0;
const DISCARD: St = 2;
const ERROR: St = 3;
const ME: c_int = 0;
const CS: c_int = 1;

/// The importer's logger. fmi2CallbackLogger is variadic; the FMU calls it with the message as
/// the format ('%' doubled) and no variadic arguments, so a fixed-argument function reads it
/// (stable Rust cannot define a variadic function).
type LoggerFn = unsafe extern "C" fn(*mut c_void, *const c_char, St, *const c_char, *const c_char);

#[repr(C)]
struct Callbacks {
    logger: Option<LoggerFn>,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

#[repr(C)]
#[derive(Default, Debug)]
struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_changed: c_int,
    values_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

macro_rules! api {
    ($( $field:ident: $sym:literal => fn($($arg:ty),*) $(-> $ret:ty)?; )*) => {
        struct Api {
            lib: &'static libloading::Library,
            guid: CString,
            /// `file://` URI of the unpacked `resources/`.
            resources: String,
            /// The table of the FMU's refinement (from its `resources/refinement.json`).
            table: &'static Table,
            $( $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }
        impl Api {
            fn load(
                lib: &'static libloading::Library,
                guid: CString,
                resources: String,
                table: &'static Table,
            ) -> Api {
                // SAFETY: the symbols are the FMU's exported C functions with these signatures
                // (fmi2Functions.h); the library is leaked, so the pointers stay valid.
                unsafe {
                    Api {
                        lib,
                        guid,
                        resources,
                        table,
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
    types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    version: "fmi2GetVersion" => fn() -> *const c_char;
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
    set_real: "fmi2SetReal" => fn(C, *const u32, usize, *const f64) -> St;
    set_integer: "fmi2SetInteger" => fn(C, *const u32, usize, *const c_int) -> St;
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
    do_step: "fmi2DoStep" => fn(C, f64, f64, c_int) -> St;
    cancel_step: "fmi2CancelStep" => fn(C) -> St;
    get_real_status: "fmi2GetRealStatus" => fn(C, c_int, *mut f64) -> St;
    get_status: "fmi2GetStatus" => fn(C, c_int, *mut c_int) -> St;
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Builds (unless `LAMFIN_FMU` is set), unpacks and loads the FMU, once per test process.
fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| {
        let fmu = match std::env::var_os("LAMFIN_FMU") {
            Some(p) => PathBuf::from(p),
            None => {
                let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
                let st = std::process::Command::new(cargo)
                    .current_dir(root())
                    .args(["run", "--release", "-q", "-p", "fmu-build"])
                    .env("CARGO_TERM_QUIET", "true") // and fmu-build\'s own cargo builds
                    .stdout(std::process::Stdio::null())
                    .status()
                    .expect("run fmu-build");
                assert!(st.success(), "fmu-build failed");
                root().join("target/fmu/LaminatedFin.fmu")
            }
        };
        let mut zip =
            zip::ZipArchive::new(std::fs::File::open(&fmu).expect("open .fmu")).expect("zip");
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
        let dir = std::env::temp_dir().join(format!("lamfin-fmu-test-{}", std::process::id()));
        let resources = dir.join("resources");
        std::fs::create_dir_all(&resources).unwrap();
        for k in 0..zip.len() {
            let mut f = zip.by_index(k).unwrap();
            if let Some(rel) = f.name().strip_prefix("resources/").map(str::to_string) {
                if !rel.is_empty() && !f.is_dir() {
                    let mut data = Vec::new();
                    f.read_to_end(&mut data).unwrap();
                    std::fs::write(resources.join(rel), data).unwrap();
                }
            }
        }
        let text = std::fs::read_to_string(resources.join(RESOURCE_FILE))
            .expect("resources/refinement.json in the .fmu");
        let m = parse_resource_json(&text).expect("refinement.json parses");
        let table: &'static Table = Box::leak(Box::new(Table::new(m)));
        let so = dir.join("LaminatedFin.so");
        let mut bytes = Vec::new();
        zip.by_name("binaries/linux64/LaminatedFin.so")
            .expect("binaries/linux64/LaminatedFin.so in the .fmu")
            .read_to_end(&mut bytes)
            .unwrap();
        std::fs::write(&so, bytes).unwrap();
        // SAFETY: loading the FMU's library runs no initialisers beyond Rust's std.
        let lib = unsafe { libloading::Library::new(&so) }.expect("load LaminatedFin.so");
        Api::load(
            Box::leak(Box::new(lib)),
            CString::new(guid).unwrap(),
            format!("file://{}", resources.display()),
            table,
        )
    })
}

/// The variable table of the FMU under test.
fn table() -> &'static Table {
    api().table
}

#[derive(Debug, Clone)]
struct Log {
    status: St,
    category: String,
    message: String,
}

type Logs = Mutex<Vec<Log>>;

unsafe extern "C" fn collect(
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

/// One instance, with its log.
struct Inst {
    api: &'static Api,
    c: C,
    logs: Arc<Logs>,
    _callbacks: Box<Callbacks>,
    t: &'static Table,
}

impl Inst {
    /// An instance given the unpacked resources, as an importer would.
    fn new(kind: c_int, logging_on: bool) -> Inst {
        Self::with(kind, logging_on, Some(&api().resources), None).expect("instantiate")
    }

    fn with(
        kind: c_int,
        logging_on: bool,
        resources: Option<&str>,
        guid: Option<&str>,
    ) -> Result<Inst, Vec<Log>> {
        let api = api();
        let logs = Arc::new(Logs::default());
        let callbacks = Box::new(Callbacks {
            logger: Some(collect),
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: Arc::as_ptr(&logs) as *mut c_void,
        });
        let name = CString::new("test").unwrap();
        let guid = guid.map(|g| CString::new(g).unwrap());
        let res = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                kind,
                guid.as_ref().unwrap_or(&api.guid).as_ptr(),
                res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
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
            logs,
            _callbacks: callbacks,
            t: api.table,
        })
    }

    fn vr(&self, name: &str) -> u32 {
        self.t
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    }

    fn init(&self) {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((self.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((self.api.enter_init)(self.c), OK);
            assert_eq!((self.api.exit_init)(self.c), OK);
        }
    }

    fn get(&self, vrs: &[u32]) -> Result<Vec<f64>, St> {
        let mut v = vec![0.0; vrs.len()];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }

    fn get1(&self, name: &str) -> f64 {
        self.get(&[self.vr(name)]).unwrap()[0]
    }

    fn set(&self, vrs: &[u32], values: &[f64]) -> St {
        // SAFETY: arrays of the lengths passed.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    fn set1(&self, name: &str, value: f64) -> St {
        self.set(&[self.vr(name)], &[value])
    }

    fn step(&self, t: f64, h: f64) -> St {
        // SAFETY: a live instance.
        unsafe { (self.api.do_step)(self.c, t, h, 0) }
    }

    fn states(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.t.n_states()];
        // SAFETY: room for nx values.
        assert_eq!(
            unsafe { (self.api.get_states)(self.c, x.as_mut_ptr(), x.len()) },
            OK
        );
        x
    }

    fn set_states(&self, x: &[f64]) -> St {
        // SAFETY: nx values.
        unsafe { (self.api.set_states)(self.c, x.as_ptr(), x.len()) }
    }

    fn derivatives(&self) -> Vec<f64> {
        let mut dx = vec![0.0; self.t.n_states()];
        // SAFETY: room for nx values.
        assert_eq!(
            unsafe { (self.api.get_derivatives)(self.c, dx.as_mut_ptr(), dx.len()) },
            OK
        );
        dx
    }

    fn me_to_continuous(&self) {
        let mut info = EventInfo::default();
        // SAFETY: a live ME instance, a valid eventInfo.
        unsafe {
            assert_eq!((self.api.new_discrete_states)(self.c, &mut info), OK);
            assert_eq!(info.new_discrete_states_needed, 0);
            assert_eq!((self.api.enter_ct_mode)(self.c), OK);
        }
    }

    fn errors_naming(&self, func: &str) -> usize {
        self.logs
            .lock()
            .unwrap()
            .iter()
            .filter(|l| {
                l.status == ERROR && l.category == "logStatusError" && l.message.starts_with(func)
            })
            .count()
    }

    fn categories(&self, on: bool, cats: &[&str]) -> St {
        let c: Vec<CString> = cats.iter().map(|s| CString::new(*s).unwrap()).collect();
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: cats.len() valid strings.
        unsafe { (self.api.set_debug_logging)(self.c, on as c_int, p.len(), p.as_ptr()) }
    }

    fn get_state(&self) -> C {
        let mut s: C = std::ptr::null_mut();
        // SAFETY: a valid slot.
        assert_eq!(unsafe { (self.api.get_fmu_state)(self.c, &mut s) }, OK);
        assert!(!s.is_null());
        s
    }

    fn set_state(&self, s: C) {
        // SAFETY: a state of this FMU.
        assert_eq!(unsafe { (self.api.set_fmu_state)(self.c, s) }, OK);
    }

    fn free_state(&self, mut s: C) {
        // SAFETY: a state of this FMU.
        assert_eq!(unsafe { (self.api.free_fmu_state)(self.c, &mut s) }, OK);
        assert!(s.is_null());
    }

    fn serialize(&self, s: C) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: a state of this FMU, buffers of the sizes given.
        unsafe {
            assert_eq!((self.api.serialized_size)(self.c, s, &mut n), OK);
            let mut b = vec![0u8; n];
            assert_eq!(
                (self.api.serialize)(self.c, s, b.as_mut_ptr() as *mut c_char, n),
                OK
            );
            b
        }
    }

    fn deserialize(&self, b: &[u8]) -> C {
        let mut s: C = std::ptr::null_mut();
        // SAFETY: a buffer of the size given, a valid slot.
        assert_eq!(
            unsafe { (self.api.deserialize)(self.c, b.as_ptr() as *const c_char, b.len(), &mut s) },
            OK
        );
        s
    }

    fn directional(&self, unknowns: &[u32], knowns: &[u32], dv: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; unknowns.len()];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            (self.api.directional)(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(s, OK);
        out
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

/// A torque history that turns the fin and saturates once.
fn torque(k: usize) -> f64 {
    match k {
        0..=99 => 0.02,
        100..=199 => -0.03,
        200..=249 => 0.1,
        _ => 0.0,
    }
}

#[test]
fn every_fmi2_function_is_exported_and_the_platform_is_default() {
    let api = api();
    for name in FMI2_FUNCTIONS {
        // SAFETY: only looks the symbol up.
        let sym = unsafe { api.lib.get::<*const c_void>(format!("{name}\0").as_bytes()) };
        assert!(sym.is_ok(), "{name} is not exported");
    }
    // SAFETY: static C strings.
    unsafe {
        assert_eq!(
            CStr::from_ptr((api.types_platform)()).to_str().unwrap(),
            "default"
        );
        assert_eq!(CStr::from_ptr((api.version)()).to_str().unwrap(), "2.0");
    }
}

#[test]
fn co_simulation_matches_the_library_bit_for_bit() {
    let fmu = Inst::new(CS, false);
    fmu.init();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    let tau = fmu.vr("tau_A");
    let (theta, omega, q7) = (fmu.vr("theta"), fmu.vr("omega"), fmu.vr("q[7]"));
    let h = 1e-3;
    for k in 0..300 {
        assert_eq!(fmu.set(&[tau], &[torque(k)]), OK);
        assert_eq!(fmu.step(k as f64 * h, h), OK);
        sim.set_input(torque(k));
        sim.advance(h).unwrap();
    }
    let got = fmu.get(&[theta, omega, q7]).unwrap();
    let want = [sim.state()[0], sim.state()[1], sim.state()[2 + 6]];
    assert_eq!(got, want, "FMU vs library after 0.3 s");
    assert!(got[0] > 1.6, "the fin moved: theta = {}", got[0]);
    // Variable communication steps, sub-stepped to at most dt_internal, land exactly.
    let mut t = 0.3;
    for h in [2.5e-3, 0.7e-3, 1e-3, 4e-4, 3.3e-3] {
        assert_eq!(fmu.step(t, h), OK);
        sim.advance(h).unwrap();
        t += h;
    }
    let got = fmu.get(&[theta, omega, q7]).unwrap();
    assert_eq!(got, [sim.state()[0], sim.state()[1], sim.state()[2 + 6]]);
    let mut last = 0.0;
    // SAFETY: a live instance, a valid slot.
    assert_eq!(
        unsafe { (fmu.api.get_real_status)(fmu.c, 2, &mut last) },
        OK
    );
    assert_eq!(last, t);
    // The applied torque is the input clamped to tau_max.
    fmu.set(&[tau], &[0.5]);
    assert_eq!(fmu.get1("tau_applied"), 0.0588);
}

/// The chapter's servo loop through the FMU's Co-Simulation with the body swimming at U: the
/// cycle-mean thrust over [0.5, 1] s (trapezoidal, as the library's summary takes it) equals the
/// library's to 1e-9 relative, and falls as U rises (from a body backing up, U < 0, which is
/// allowed: a body pushed backwards, whose fin then pulls harder).
#[test]
fn swimming_thrust_matches_the_library_and_falls_with_speed() {
    let servo = lamfin::servo::Servo::default();
    let h = 1e-3;
    let mut means = Vec::new();
    for u in [-0.03, 0.0, 0.03, 0.06, 0.1] {
        let fmu = Inst::new(CS, false);
        fmu.init();
        let (tau, speed) = (fmu.vr("tau_A"), fmu.vr("swim_speed"));
        let (theta, omega) = (fmu.vr("theta"), fmu.vr("omega"));
        assert_eq!(fmu.set(&[speed], &[u]), OK);
        let mut samples = Vec::new();
        for k in 0..=1000 {
            let t = k as f64 * h;
            let x = fmu.get(&[theta, omega]).unwrap();
            assert_eq!(fmu.set(&[tau], &[servo.torque(t, x[0], x[1])]), OK);
            if k >= 500 {
                samples.push(fmu.get1("thrust"));
            }
            if k < 1000 {
                assert_eq!(fmu.step(t, h), OK);
            }
        }
        let n = samples.len() - 1;
        let mean = (samples.iter().sum::<f64>() - 0.5 * (samples[0] + samples[n])) / n as f64;
        let run = lamfin::experiment::Experiment {
            t_end: 1.0,
            swim_speed: u,
            ..Default::default()
        }
        .run()
        .unwrap();
        let want = run.summary.mean_thrust;
        assert!(
            ((mean - want) / want).abs() < 1e-9,
            "U = {u}: FMU {mean} N vs library {want} N"
        );
        means.push(mean);
    }
    assert!(means[1] > 1e-3, "{means:?}");
    assert!(means.windows(2).all(|w| w[1] < w[0]), "{means:?}");
}

/// The works (`W_*`, the integrals of the `P_*` powers) through Co-Simulation, in the servo
/// loop with the body swimming: they are the library's energy account bit for bit; over the
/// second half second the actuator's work is the sum of the held torque times each step's turn,
/// `sum tau_k (theta_(k+1) - theta_k)`; the account balances; each work's derivative is its
/// power; and a work read before or after the inputs change is the same (a state).
#[test]
fn the_works_integrate_the_powers_over_each_step() {
    works_over_each_step(0.0, 0.05, 1e-3);
}

/// The same with the outer water's reactive force (k_A = 1), whose wake takes its share of the
/// account, in still water and swimming at 0.2 m/s.
#[test]
fn the_works_integrate_the_powers_over_each_step_with_the_reactive_force() {
    // In still water the 1 ms step crosses the fin's first strike on the film, which leaves the
    // stored energy's integral 3.6e-3 of the actuator's work off (tests/model_reactive.rs
    // traces it to five steps at 0.47 s); swimming, the usual bound holds.
    works_over_each_step(1.0, 0.0, 5e-3);
    works_over_each_step(1.0, 0.2, 1e-3);
}

/// The works test at k_A and swimming speed U; `stored_bound` bounds the stored energy's
/// integral against its change, relative to the actuator's work (the integrator's accuracy).
fn works_over_each_step(k_a: f64, u: f64, stored_bound: f64) {
    use lamfin::fmi2::models::fin::table::{POWERS, WORKS};
    let servo = lamfin::servo::Servo::default();
    let h = 1e-3;
    let params = Params {
        added_mass_factor: k_a,
        ..Params::default()
    };
    let fmu = Inst::new(CS, false);
    assert_eq!(fmu.set1("k_A", k_a), OK);
    fmu.init();
    let mut sim = Simulator::new(params.clone(), 1).unwrap();
    sim.set_swim_speed(u);
    let (tau, speed) = (fmu.vr("tau_A"), fmu.vr("swim_speed"));
    let (theta, omega, applied) = (fmu.vr("theta"), fmu.vr("omega"), fmu.vr("tau_applied"));
    let works: Vec<u32> = WORKS.iter().map(|(n, _)| fmu.vr(n)).collect();
    assert_eq!(fmu.set(&[speed], &[u]), OK);
    let (mut turned, mut at_half) = (0.0, vec![]);
    // The torque held over the last step, and the angle at its start.
    let (mut held, mut last_theta) = (f64::NAN, f64::NAN);
    for k in 0..=1000 {
        let t = k as f64 * h;
        let x = fmu.get(&[theta, omega]).unwrap();
        let before = fmu.get(&works).unwrap();
        assert_eq!(fmu.set(&[tau], &[servo.torque(t, x[0], x[1])]), OK);
        assert_eq!(
            fmu.get(&works).unwrap(),
            before,
            "a work moved with the input"
        );
        if k == 500 {
            at_half = before.clone();
        }
        if k > 500 {
            turned += held * (x[0] - last_theta);
        }
        last_theta = x[0];
        if k < 1000 {
            held = fmu.get(&[applied]).unwrap()[0];
            assert_eq!(fmu.step(t, h), OK);
            sim.set_input(servo.torque(t, x[0], x[1]));
            sim.advance(h).unwrap();
        }
    }
    let w = fmu.get(&works).unwrap();
    assert_eq!(
        w,
        sim.energy().terms(),
        "FMU works vs the library's account"
    );
    let actuator = w[0] - at_half[0];
    // Either way: with the reactive force in still water, the fin's start-up transient beats
    // against the servo for seconds (nothing but the film damps it), and over this half second
    // the fin gives the motor more than it takes.
    assert!(actuator.abs() > 1e-4, "the actuator worked: {actuator:e} J");
    let rel = (actuator - turned).abs() / actuator;
    println!("W_actuator over [0.5, 1] s: {actuator:e} J; sum tau_k dtheta_k: {turned:e} J (relative difference {rel:e})");
    assert!(
        rel < 1e-12,
        "W_actuator {actuator:e} vs sum tau dtheta {turned:e}"
    );
    // In = out: actuator + inertia change + closure = stored + the dissipations + thrust +
    // wake.
    let [act, joint, contact, drag, inertia, closure, stored, thrust, wake] = w[..] else {
        panic!("{} works", w.len())
    };
    let residual = act + inertia + closure - (stored + joint + contact + drag + thrust + wake);
    println!("k_A = {k_a}, U = {u}: works {w:?}, residual {residual:e} J");
    assert!(drag > 0.0 && joint > 0.0, "{w:?}");
    // Useful work while swimming, none in still water; a wake with the reactive force only,
    // and none in still water (P_wake has the factor U).
    assert!(if u > 0.0 { thrust > 0.0 } else { thrust == 0.0 }, "{w:?}");
    assert!(
        if k_a > 0.0 && u > 0.0 {
            wake > 0.0
        } else {
            wake == 0.0
        },
        "{w:?}"
    );
    assert!(
        residual.abs() < 1e-6 * act,
        "account residual {residual:e} J of {act:e} J"
    );
    // The stored energy gained is the change of the stored energy, to the integrator's accuracy
    // through the contacts' kinks (tests/model_energy.rs's bound at 1 ms: 1e-3 of the work).
    let mut start = Simulator::new(params, 1).unwrap();
    start.set_swim_speed(u);
    let ws0 = start.evaluate().unwrap().clone();
    let e0 = lamfin::model::stored_energy(start.model(), start.state(), &ws0);
    let ws = sim.evaluate().unwrap().clone();
    let e1 = lamfin::model::stored_energy(sim.model(), sim.state(), &ws);
    let gap = (stored - (e1 - e0)).abs();
    println!(
        "W_stored {stored:e} J vs the stored energy's change {:e} J: {:e} of W_actuator",
        e1 - e0,
        gap / act
    );
    assert!(
        gap < stored_bound * act,
        "W_stored {stored:e} vs {:e}",
        e1 - e0
    );
    // Each work's derivative is its power.
    for ((work, _), (power, _)) in WORKS.iter().zip(POWERS) {
        assert_eq!(fmu.get1(&format!("der({work})")), fmu.get1(power), "{work}");
    }
}

#[test]
fn model_exchange_with_our_own_rk4_loop_matches_the_library() {
    let fmu = Inst::new(ME, false);
    fmu.init();
    fmu.me_to_continuous();
    let tau = fmu.vr("tau_A");
    let h = 1e-3;
    let mut x = fmu.states();
    let n = x.len();
    let mut sim = Simulator::new(
        Params {
            integrator: Integrator::Rk4,
            ..Params::default()
        },
        1,
    )
    .unwrap();
    // The plant's states, then the works (zero at the start).
    assert_eq!(x, sim.state_and_energy(), "initial states");
    let api = fmu.api;
    for k in 0..300 {
        let t = k as f64 * h;
        assert_eq!(fmu.set(&[tau], &[torque(k)]), OK);
        let f = |t: f64, y: &[f64]| -> Vec<f64> {
            // SAFETY: a live ME instance in continuous-time mode.
            assert_eq!(unsafe { (api.set_time)(fmu.c, t) }, OK);
            assert_eq!(fmu.set_states(y), OK);
            fmu.derivatives()
        };
        let axpy =
            |a: f64, d: &[f64]| -> Vec<f64> { x.iter().zip(d).map(|(x, d)| x + a * d).collect() };
        let k1 = f(t, &x);
        let k2 = f(t + h / 2.0, &axpy(h / 2.0, &k1));
        let k3 = f(t + h / 2.0, &axpy(h / 2.0, &k2));
        let k4 = f(t + h, &axpy(h, &k3));
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        assert_eq!(fmu.set_states(&x), OK);
        let (mut enter, mut term) = (1, 1);
        // SAFETY: valid flags.
        assert_eq!(
            unsafe { (api.completed_step)(fmu.c, 1, &mut enter, &mut term) },
            OK
        );
        assert_eq!((enter, term), (0, 0));
        sim.set_input(torque(k));
        sim.advance(h).unwrap();
    }
    // The works too: integrated by the importer's RK4 from the powers it reads as their
    // derivatives, they are the library's energy account.
    assert_eq!(x.len(), sim.state_and_energy().len());
    let d = x
        .iter()
        .zip(sim.state_and_energy())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("ME (own RK4 over fmi2GetDerivatives) vs library RK4: max state difference {d:e}");
    assert!(d < 1e-9, "max state difference {d}");
    assert!(x[0] > 1.6);
}

#[test]
fn the_state_machine_refuses_wrong_calls_and_names_the_function() {
    let name = "the_state_machine_refuses_wrong_calls_and_names_the_function";
    if let Some(stderr) = child::standard_error_of(name) {
        // Two calls on a NULL and a freed instance: their refusals go to standard error.
        let lines = child::complaints(&stderr);
        assert_eq!(lines.len(), 2, "{stderr}");
        let not_live = "is NULL or not a live instance of this FMU (freed?)";
        assert!(
            lines.iter().all(
                |l| l.starts_with("fmi2EnterInitializationMode: the instance ")
                    && l.ends_with(not_live)
            ),
            "{stderr}"
        );
        return;
    }
    let api = api();
    let cs = Inst::new(CS, false);
    // Before initialisation: no step, no outputs.
    assert_eq!(cs.step(0.0, 1e-3), ERROR);
    assert_eq!(cs.errors_naming("fmi2DoStep"), 1);
    // SAFETY: live instances, valid arguments throughout.
    unsafe {
        assert_eq!((api.reset)(cs.c), OK);
        assert_eq!(cs.get(&[cs.vr("theta")]), Err(ERROR));
        assert_eq!(cs.errors_naming("fmi2GetReal"), 1);
        (api.reset)(cs.c);
        // An ME function on a CS instance.
        let mut dx = vec![0.0; 43];
        assert_eq!((api.get_derivatives)(cs.c, dx.as_mut_ptr(), 43), ERROR);
        assert_eq!(cs.errors_naming("fmi2GetDerivatives"), 1);
        (api.reset)(cs.c);
        cs.init();
        // A fixed parameter after initialisation; a tunable one is fine.
        assert_eq!(cs.set1("base_half_width", 0.02), ERROR);
        assert_eq!(cs.errors_naming("fmi2SetReal"), 1);
        (api.reset)(cs.c);
        cs.init();
        assert_eq!(cs.set1("EI", 31.4 * 9.80665e-7), OK);
        // Unknown value reference, outputs are not settable, NULL arrays.
        assert_eq!(cs.get(&[99_999]), Err(ERROR));
        (api.reset)(cs.c);
        cs.init();
        assert_eq!(cs.set1("theta", 1.0), ERROR);
        (api.reset)(cs.c);
        cs.init();
        assert_eq!(
            (api.get_real)(cs.c, std::ptr::null(), 3, std::ptr::null_mut()),
            ERROR
        );
        assert!(cs
            .logs
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.message.contains("NULL")));
        // In the Error state only reset/free/getters are allowed.
        assert_eq!(cs.step(0.0, 1e-3), ERROR);
        (api.reset)(cs.c);
        cs.init();
        // A parameter out of range is refused by name.
        assert_eq!(cs.set1("EI", -1.0), ERROR);
        assert!(cs
            .logs
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.message.contains("EI")));
        (api.reset)(cs.c);
        cs.init();
        // currentCommunicationPoint: a drift of 1e-12 is accepted, 1e-6 is refused.
        assert_eq!(cs.step(1e-12, 1e-3), OK);
        assert_eq!(cs.step(1e-3 + 1e-6, 1e-3), ERROR);
        (api.reset)(cs.c);
        cs.init();
        // No cancel, no asynchronous status.
        assert_eq!((api.cancel_step)(cs.c), ERROR);
        (api.reset)(cs.c);
        cs.init();
        let mut st = 0;
        assert_eq!((api.get_status)(cs.c, 0, &mut st), DISCARD);
        let mut last = -1.0;
        assert_eq!(cs.step(0.0, 2e-3), OK);
        assert_eq!((api.get_real_status)(cs.c, 2, &mut last), OK);
        assert_eq!(last, 2e-3);
        // A NULL or foreign component is refused without a crash.
        assert_eq!((api.enter_init)(std::ptr::null_mut()), ERROR);
        let mut junk = [0u64; 8];
        assert_eq!((api.enter_init)(junk.as_mut_ptr() as C), ERROR);
    }

    let me = Inst::new(ME, false);
    // SAFETY: live instance, valid arguments.
    unsafe {
        assert_eq!((api.set_time)(me.c, 0.1), ERROR);
        assert_eq!(me.errors_naming("fmi2SetTime"), 1);
        (api.reset)(me.c);
        me.init();
        // Event mode: states cannot be set until continuous-time mode.
        let x = me.states();
        assert_eq!(me.set_states(&x), ERROR);
        assert_eq!(me.errors_naming("fmi2SetContinuousStates"), 1);
        (api.reset)(me.c);
        me.init();
        me.me_to_continuous();
        assert_eq!(me.set_states(&x), OK);
        assert_eq!(me.set_states(&x[..42]), ERROR);
        (api.reset)(me.c);
        me.init();
        me.me_to_continuous();
        // Parameters cannot change in continuous-time mode; the input can.
        assert_eq!(me.set1("EI", 1e-5), ERROR);
        (api.reset)(me.c);
        me.init();
        me.me_to_continuous();
        assert_eq!(me.set1("tau_A", 0.01), OK);
        // An event: event mode, no new discrete states, back to continuous time; a tunable
        // parameter may change in event mode.
        assert_eq!((api.enter_event_mode)(me.c), OK);
        assert_eq!(me.set1("EI", 1e-5), OK);
        me.me_to_continuous();
        assert_eq!(me.step(0.0, 1e-3), ERROR);
        assert_eq!(me.errors_naming("fmi2DoStep"), 1);
        (api.reset)(me.c);
        me.init();
        assert_eq!((api.terminate)(me.c), OK);
        assert_eq!((api.enter_event_mode)(me.c), ERROR);
        assert!(me.get(&[me.vr("theta")]).is_ok(), "getters after terminate");
    }
}

#[test]
fn logging_categories_are_honoured() {
    let api = api();
    let count = |i: &Inst, cat: &str| {
        i.logs
            .lock()
            .unwrap()
            .iter()
            .filter(|l| l.category == cat)
            .count()
    };
    // loggingOn = false: errors only.
    let a = Inst::new(CS, false);
    a.init();
    assert_eq!(count(&a, "logEvents"), 0);
    assert_eq!(a.step(5.0, 1e-3), ERROR);
    assert_eq!(count(&a, "logStatusError"), 1);
    // logStatusError switched off: silent.
    // SAFETY: live instance.
    unsafe { (api.reset)(a.c) };
    assert_eq!(a.categories(false, &["logStatusError"]), OK);
    a.init();
    assert_eq!(a.step(5.0, 1e-3), ERROR);
    assert_eq!(count(&a, "logStatusError"), 1);
    // logEvents on: initialisation and steps are logged; logAll adds a line per call.
    // SAFETY: live instance.
    unsafe { (api.reset)(a.c) };
    assert_eq!(a.categories(true, &["logEvents"]), OK);
    a.init();
    let events = count(&a, "logEvents");
    assert!(events >= 2, "{events}");
    assert_eq!(count(&a, "logAll"), 0);
    assert_eq!(a.categories(true, &["logAll"]), OK);
    a.get1("theta");
    assert!(a
        .logs
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.category == "logAll" && l.message == "fmi2GetReal"));
    // Unknown categories are refused.
    assert_eq!(a.categories(true, &["logNonsense"]), ERROR);
    // A '%' in a message reaches the importer's printf-style logger intact.
    assert_eq!(a.categories(true, &["log%sNonsense"]), ERROR);
    assert!(a
        .logs
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.message.contains("\"log%sNonsense\"")));
    // loggingOn = true at instantiation: events from the start.
    let b = Inst::new(ME, true);
    assert!(count(&b, "logEvents") >= 1);
    // logStatusWarning: a resource location that is not a directory warns.
    let w = Inst::with(CS, true, Some("file:///nonexistent/lamfin/"), None).unwrap();
    assert_eq!(count(&w, "logStatusWarning"), 1);
    let quiet = Inst::with(CS, false, Some("file:///nonexistent/lamfin/"), None).unwrap();
    assert_eq!(count(&quiet, "logStatusWarning"), 0);
}

#[test]
fn instantiation_checks_guid_and_takes_resources_with_or_without_slash() {
    let dir = std::env::temp_dir()
        .join(format!("lamfin-fmu-test-{}", std::process::id()))
        .join("resources");
    // The loader unpacked the FMU's resources (refinement.json among them) there.
    assert_eq!(api().resources, format!("file://{}", dir.display()));
    let file = dir.join(RESOURCE_FILE);
    for uri in [
        format!("file://{}", dir.display()),
        format!("file://{}/", dir.display()),
        format!("file:{}/", dir.display()),
        format!("file://localhost{}", dir.display()),
        // %-escapes are decoded ("-" is %2D).
        format!("file://{}", dir.display().to_string().replace('-', "%2D")),
    ] {
        let i = Inst::with(CS, true, Some(&uri), None).unwrap();
        let logs = i.logs.lock().unwrap();
        for piece in [
            format!("resources in {}", dir.display()),
            format!("refinement m = 1 (from {})", file.display()),
        ] {
            assert!(
                logs.iter().any(|l| l.message.contains(&piece)),
                "{uri}: {piece}: {logs:?}"
            );
        }
        assert!(logs.iter().all(|l| l.status == OK), "{uri}: {logs:?}");
    }
    let logs = Inst::with(
        CS,
        false,
        None,
        Some("{00000000-0000-0000-0000-000000000000}"),
    )
    .err()
    .expect("wrong GUID refused");
    assert!(logs
        .iter()
        .any(|l| l.message.starts_with("fmi2Instantiate") && l.message.contains("GUID")));
}

#[test]
fn reset_returns_to_the_just_instantiated_state() {
    let api = api();
    let fresh = Inst::new(CS, false);
    fresh.init();
    let used = Inst::new(CS, false);
    // SAFETY: live instance.
    unsafe { assert_eq!((api.setup_experiment)(used.c, 0, 0.0, 0.0, 0, 0.0), OK) };
    assert_eq!(used.set1("EI", 314.0 * 9.80665e-7), OK);
    assert_eq!(used.set1("theta_start", 1.6), OK);
    // SAFETY: live instance.
    unsafe {
        (api.enter_init)(used.c);
        (api.exit_init)(used.c);
    }
    for k in 0..50 {
        used.set1("tau_A", torque(k));
        assert_eq!(used.step(k as f64 * 1e-3, 1e-3), OK);
    }
    // SAFETY: live instance.
    unsafe { assert_eq!((api.reset)(used.c), OK) };
    assert_eq!(
        used.step(0.0, 1e-3),
        ERROR,
        "reset goes back to Instantiated"
    );
    // SAFETY: live instance.
    unsafe { (api.reset)(used.c) };
    used.init();
    assert_eq!(used.get1("EI"), Params::default().ei);
    assert_eq!(used.get1("theta_start"), Params::default().theta_start);
    for k in 0..100 {
        for i in [&fresh, &used] {
            i.set1("tau_A", torque(k));
            assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK);
        }
    }
    let vrs: Vec<u32> = table()
        .vars
        .iter()
        .filter(|v| v.causality != lamfin::fmi2::variables::Causality::Parameter)
        .map(|v| v.vr)
        .collect();
    assert_eq!(fresh.get(&vrs).unwrap(), used.get(&vrs).unwrap());
}

/// Runs `n` CS steps from step `k0` and returns every real variable after each.
fn cs_trajectory(i: &Inst, k0: usize, n: usize) -> Vec<Vec<f64>> {
    let all: Vec<u32> = table()
        .vars
        .iter()
        .filter(|v| v.ty == lamfin::fmi2::variables::Type::Real)
        .map(|v| v.vr)
        .collect();
    (k0..k0 + n)
        .map(|k| {
            i.set1("tau_A", torque(k));
            assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK);
            i.get(&all).unwrap()
        })
        .collect()
}

#[test]
fn fmu_state_get_set_serialize_roll_back_exactly() {
    let a = Inst::new(CS, false);
    a.init();
    cs_trajectory(&a, 0, 120);
    a.get1("tau_p"); // evaluated point: the saved warm start is the one before the evaluation
    let s = a.get_state();
    let first = cs_trajectory(&a, 120, 150);
    a.set_state(s);
    let again = cs_trajectory(&a, 120, 150);
    assert_eq!(first, again, "set FMU state");
    // Serialised into bytes, de-serialised in another instance.
    let bytes = a.serialize(s);
    let b = Inst::new(CS, false);
    b.init();
    let s2 = b.deserialize(&bytes);
    b.set_state(s2);
    assert_eq!(
        cs_trajectory(&b, 120, 150),
        first,
        "de-serialized FMU state"
    );
    assert_eq!(b.serialize(s2), bytes);
    // Overwriting an existing state, and garbage refused.
    let api = api();
    let mut s3 = s2;
    // SAFETY: a live state slot and a buffer of the size given.
    unsafe {
        assert_eq!((api.get_fmu_state)(b.c, &mut s3), OK);
        assert_eq!(s3, s2, "reused");
        let junk = [7u8; 64];
        let mut s4: C = std::ptr::null_mut();
        assert_eq!(
            (api.deserialize)(b.c, junk.as_ptr() as *const c_char, junk.len(), &mut s4),
            ERROR
        );
    }
    a.free_state(s);
    b.free_state(s2);

    // Model Exchange: states, time, input and warm starts.
    let me = Inst::new(ME, false);
    me.init();
    me.me_to_continuous();
    me.set1("tau_A", 0.02);
    let x0 = me.states();
    let mut x = x0.clone();
    let walk = |x: &mut Vec<f64>| -> Vec<Vec<f64>> {
        (0..100)
            .map(|_| {
                assert_eq!(me.set_states(x), OK);
                let d = me.derivatives();
                for (xi, di) in x.iter_mut().zip(&d) {
                    *xi += 1e-3 * di;
                }
                d
            })
            .collect()
    };
    walk(&mut x);
    assert_eq!(me.set_states(&x), OK);
    me.derivatives();
    let s = me.get_state();
    let xs = x.clone();
    let first = walk(&mut x);
    me.set_state(s);
    let bytes = me.serialize(s);
    let mut x2 = xs.clone();
    assert_eq!(me.states(), xs);
    assert_eq!(walk(&mut x2), first);
    let s2 = me.deserialize(&bytes);
    me.set_state(s2);
    let mut x3 = xs;
    assert_eq!(walk(&mut x3), first);
    me.free_state(s);
    me.free_state(s2);
}

#[test]
fn directional_derivatives_match_analytic_entries_and_richardson_differences() {
    let fmu = Inst::new(ME, false);
    fmu.init();
    fmu.me_to_continuous();
    let t = table();
    let ns = t.n_states();
    // Move somewhere with film motion and contact: explicit Euler under torque.
    fmu.set1("tau_A", 0.03);
    let mut x = fmu.states();
    for _ in 0..150 {
        fmu.set_states(&x);
        let d = fmu.derivatives();
        for (xi, di) in x.iter_mut().zip(&d) {
            *xi += 5e-4 * di;
        }
    }
    fmu.set_states(&x);
    let der: Vec<u32> = t.derivative_vr.clone();
    let tau = fmu.vr("tau_A");
    let (theta, omega) = (fmu.vr("theta"), fmu.vr("omega"));
    let before = fmu.derivatives();
    // Exact entries: d der(theta)/d omega = 1; d der(omega)/d tau_A = 1/(I_R + I_F).
    let col_omega = fmu.directional(&der, &[omega], &[1.0]);
    assert!((col_omega[0] - 1.0).abs() < 1e-9, "{}", col_omega[0]);
    let i_total = Params::default().inertia_fin + fmu.get1("I_F");
    let col_tau = fmu.directional(&[der[1], fmu.vr("tau_applied")], &[tau], &[1.0]);
    assert!(
        (col_tau[0] * i_total - 1.0).abs() < 1e-8,
        "{} vs {}",
        col_tau[0],
        1.0 / i_total
    );
    assert!((col_tau[1] - 1.0).abs() < 1e-9);
    // Saturated: no dependence on the input.
    fmu.set1("tau_A", 0.1);
    let sat = fmu.directional(&[der[1], fmu.vr("tau_applied")], &[tau], &[1.0]);
    assert_eq!(sat, [0.0, 0.0]);
    fmu.set1("tau_A", 0.03);
    // The instance's own evaluations are undisturbed by the differences: a twin instance given
    // the same FMU state (so the same warm start), that never asks for them, computes the same
    // derivatives, bit for bit.
    fmu.set_states(&x);
    let twin = Inst::new(ME, false);
    twin.init();
    twin.me_to_continuous();
    let s = fmu.get_state();
    let s2 = twin.deserialize(&fmu.serialize(s));
    twin.set_state(s2);
    fmu.free_state(s);
    twin.free_state(s2);
    let mut y = x.clone();
    for _ in 0..20 {
        for i in [&fmu, &twin] {
            assert_eq!(i.set_states(&y), OK);
        }
        fmu.directional(&der, &[theta, tau], &[1.0, 0.5]);
        let (d1, d2) = (fmu.derivatives(), twin.derivatives());
        fmu.directional(&der, &[omega], &[1.0]);
        assert_eq!(d1, d2);
        for (yi, di) in y.iter_mut().zip(&d1) {
            *yi += 5e-4 * di;
        }
    }
    let _ = before;

    // Every column (each state and the input) of the exact directional derivatives against
    // Richardson-extrapolated central differences through fmi2SetContinuousStates /
    // fmi2SetReal / fmi2GetDerivatives / fmi2GetReal: R = (4 D(h/2) - D(h)) / 3 with
    // D(h) = (F(x + h e) - F(x - h e)) / (2 h), h = 1e-5 (rad, rad/s, N m), error O(h^4).
    // Unknowns: every state derivative and every output but the closure residual's size
    // (|g| is not differentiable at g = 0, where the film is kept). The state is away from
    // kinks (no contact onset, clip or drag switch within h: else the bound would not hold).
    let outputs: Vec<u32> = t
        .vars
        .iter()
        .filter(|v| matches!(t.output(v.role), Some(o) if o != Output::ClosureResidual))
        .map(|v| v.vr)
        .collect();
    assert!(outputs.len() > 100, "{}", outputs.len());
    let mut unknowns = der.clone();
    unknowns.extend(&outputs);
    let tau0 = 0.03;
    let eval = |y: &[f64], tau_a: f64| -> Vec<f64> {
        assert_eq!(fmu.set_states(y), OK);
        assert_eq!(fmu.set1("tau_A", tau_a), OK);
        let mut v = fmu.derivatives();
        v.extend(fmu.get(&outputs).unwrap());
        v
    };
    let mut worst: f64 = 0.0;
    let mut columns = t.state_vr.clone();
    columns.push(tau);
    for (col, &kvr) in columns.iter().enumerate() {
        fmu.set_states(&x);
        fmu.set1("tau_A", tau0);
        let dd = fmu.directional(&unknowns, &[kvr], &[1.0]);
        let shifted = |s: f64| -> (Vec<f64>, f64) {
            let mut p = x.clone();
            if col < ns {
                p[col] += s;
                (p, tau0)
            } else {
                (p, tau0 + s)
            }
        };
        let cd = |h: f64| -> Vec<f64> {
            let (pp, tp) = shifted(h);
            let fp = eval(&pp, tp);
            let (pm, tm) = shifted(-h);
            let fm = eval(&pm, tm);
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let (d1, d2) = (cd(1e-5), cd(5e-6));
        for k in 0..unknowns.len() {
            let rich = (4.0 * d2[k] - d1[k]) / 3.0;
            let scale = 1.0 + rich.abs().max(dd[k].abs());
            let err = (dd[k] - rich).abs() / scale;
            worst = worst.max(err);
            assert!(
                err < 1e-7,
                "d {} / d {}: FMU {} vs Richardson {rich}",
                t.vars[unknowns[k] as usize].name,
                t.vars[kvr as usize].name,
                dd[k]
            );
        }
    }
    println!("directional derivatives vs Richardson differences: worst scaled error {worst:e}");
    fmu.set1("tau_A", tau0);
    // A combined seed is the sum of the columns.
    fmu.set_states(&x);
    let a = fmu.directional(&der, &[theta], &[1.0]);
    let b = fmu.directional(&der, &[omega], &[1.0]);
    let ab = fmu.directional(&der, &[theta, omega], &[1.0, 1.0]);
    for k in 0..ns {
        assert!(
            (ab[k] - a[k] - b[k]).abs() < 1e-12 * (1.0 + ab[k].abs()),
            "{k}"
        );
    }
    // Co-Simulation: outputs with respect to the input.
    let cs = Inst::new(CS, false);
    cs.init();
    cs.set1("tau_A", 0.01);
    let d = cs.directional(
        &[cs.vr("tau_applied"), cs.vr("P_actuator")],
        &[cs.vr("tau_A")],
        &[1.0],
    );
    assert!((d[0] - 1.0).abs() < 1e-9);
    assert!(d[1].abs() < 1e-12, "omega = 0 at the start");
}

#[test]
fn event_indicators_are_the_contact_penetrations() {
    let fmu = Inst::new(ME, false);
    fmu.init();
    let mut z = vec![0.0; 41];
    // SAFETY: room for 41 values.
    assert_eq!(
        unsafe { (fmu.api.get_event_indicators)(fmu.c, z.as_mut_ptr(), 41) },
        OK
    );
    assert!(z.iter().all(|d| *d < 0.0), "no contact at rest");
    // The film's R17 (a corner at the fin's tip) is the nearest to the fin at rest.
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    let ws = sim.evaluate().unwrap();
    let want: Vec<f64> = ws.contacts.iter().map(|c| c.depth).collect();
    assert_eq!(z, want);
    // SAFETY: a wrong count is refused.
    assert_eq!(
        unsafe { (fmu.api.get_event_indicators)(fmu.c, z.as_mut_ptr(), 40) },
        ERROR
    );
}

#[test]
fn several_instances_in_several_threads_do_not_share_state() {
    let run = |ei: f64| -> Vec<f64> {
        let i = Inst::new(CS, false);
        // SAFETY: live instance.
        unsafe { (i.api.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0) };
        i.set1("EI", ei * 9.80665e-7);
        // SAFETY: live instance.
        unsafe {
            (i.api.enter_init)(i.c);
            (i.api.exit_init)(i.c);
        }
        cs_trajectory(&i, 0, 200).pop().unwrap()
    };
    let f = lamfin::experiment::CHAPTER_FILMS_GFCM2;
    let films = [f[0], f[1], f[2], f[0]];
    let alone: Vec<Vec<f64>> = films.iter().map(|&e| run(e)).collect();
    let threads: Vec<_> = films
        .iter()
        .map(|&e| std::thread::spawn(move || run(e)))
        .collect();
    let together: Vec<Vec<f64>> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    assert_eq!(alone, together);
    assert_ne!(alone[0], alone[2], "the films differ");
    assert_eq!(alone[0], alone[3]);
}

#[test]
fn the_integrator_enumeration_selects_the_co_simulation_method() {
    let api = api();
    let run = |value: c_int| -> Vec<f64> {
        let i = Inst::new(CS, false);
        let vr = i.vr("integrator");
        // SAFETY: live instance, arrays of one.
        unsafe {
            assert_eq!((api.set_integer)(i.c, &vr, 1, &value), OK);
            let mut got = 0;
            (api.setup_experiment)(i.c, 0, 0.0, 0.0, 0, 0.0);
            (api.enter_init)(i.c);
            assert_eq!((api.get_integer)(i.c, &vr, 1, &mut got), OK);
            assert_eq!(got, value);
            (api.exit_init)(i.c);
            // No Boolean variables: an empty request is fine, any reference is refused.
            let mut b = 0;
            assert_eq!((api.get_boolean)(i.c, std::ptr::null(), 0, &mut b), OK);
            assert_eq!((api.get_boolean)(i.c, &vr, 1, &mut b), ERROR);
            (api.reset)(i.c);
            (api.set_integer)(i.c, &vr, 1, &value);
        }
        i.init();
        cs_trajectory(&i, 0, 100).pop().unwrap()
    };
    let (gill, rk4, dopri) = (run(1), run(2), run(3));
    let theta = table().by_name("theta").unwrap().vr as usize;
    assert_ne!(gill, rk4);
    assert!((gill[theta] - rk4[theta]).abs() < 1e-6);
    assert!(
        (gill[theta] - dopri[theta]).abs() < 1e-4,
        "{} vs {}",
        gill[theta],
        dopri[theta]
    );
    let i = Inst::new(CS, false);
    let vr = i.vr("integrator");
    // SAFETY: live instance.
    assert_eq!(unsafe { (api.set_integer)(i.c, &vr, 1, &4) }, ERROR);
}

#[test]
fn model_structure_dependencies_cover_the_numerical_jacobian() {
    let t = table();
    let fmu = Inst::new(ME, false);
    fmu.init();
    fmu.me_to_continuous();
    // A state with the film moving and touching the fin, the torque unsaturated.
    fmu.set1("tau_A", 0.03);
    let mut x = fmu.states();
    for _ in 0..150 {
        fmu.set_states(&x);
        let d = fmu.derivatives();
        for (xi, di) in x.iter_mut().zip(&d) {
            *xi += 5e-4 * di;
        }
    }
    fmu.set_states(&x);
    let unknowns: Vec<&lamfin::fmi2::variables::Variable> = t
        .vars
        .iter()
        .filter(|v| t.dependencies(v).is_some())
        .collect();
    let uvr: Vec<u32> = unknowns.iter().map(|v| v.vr).collect();
    let mut knowns = t.state_vr.clone();
    knowns.extend(&t.input_vr);
    let mut entries = 0;
    for &k in &knowns {
        let col = fmu.directional(&uvr, &[k], &[1.0]);
        for (v, d) in unknowns.iter().zip(&col) {
            if d.abs() > 1e-7 {
                entries += 1;
                let deps = t.dependencies(v).unwrap();
                assert!(
                    deps.contains(&k),
                    "{} depends on {} (d = {d:e}) but ModelStructure does not say so",
                    v.name,
                    t.vars[k as usize].name
                );
            }
        }
    }
    assert!(entries > 1000, "only {entries} nonzero entries");
}

/// With the outer water's reactive force (k_A = 1) and the body swimming at 0.2 m/s: every
/// column (each state, the torque and the swimming speed) of the exact directional derivatives
/// of every state derivative and output against Richardson differences, and ModelStructure's
/// dependencies cover what moves.
#[test]
fn directional_derivatives_and_dependencies_with_the_reactive_force() {
    const STEPS: usize = 150;
    let t = table();
    let fmu = Inst::new(ME, false);
    assert_eq!(fmu.set1("k_A", 1.0), OK);
    fmu.init();
    fmu.me_to_continuous();
    let (tau, speed) = (fmu.vr("tau_A"), fmu.vr("swim_speed"));
    let (tau0, u0) = (0.03, 0.2);
    fmu.set1("tau_A", tau0);
    fmu.set1("swim_speed", u0);
    let mut x = fmu.states();
    for _ in 0..STEPS {
        fmu.set_states(&x);
        let d = fmu.derivatives();
        for (xi, di) in x.iter_mut().zip(&d) {
            *xi += 5e-4 * di;
        }
    }
    let ns = t.n_states();
    let outputs: Vec<u32> = t
        .vars
        .iter()
        .filter(|v| matches!(t.output(v.role), Some(o) if o != Output::ClosureResidual))
        .map(|v| v.vr)
        .collect();
    let mut unknowns = t.derivative_vr.clone();
    unknowns.extend(&outputs);
    let eval = |y: &[f64], inputs: [f64; 2]| -> Vec<f64> {
        assert_eq!(fmu.set_states(y), OK);
        assert_eq!(fmu.set(&[tau, speed], &inputs), OK);
        let mut v = fmu.derivatives();
        v.extend(fmu.get(&outputs).unwrap());
        v
    };
    let mut columns = t.state_vr.clone();
    columns.extend([tau, speed]);
    let (mut worst, mut entries): (f64, usize) = (0.0, 0);
    let reactive = ["thrust_reactive", "F_reactive_x", "tau_R", "E_A", "P_wake"].map(|n| fmu.vr(n));
    let mut reactive_moved = [false; 5];
    for (col, &kvr) in columns.iter().enumerate() {
        eval(&x, [tau0, u0]);
        let dd = fmu.directional(&unknowns, &[kvr], &[1.0]);
        let cd = |h: f64| -> Vec<f64> {
            let at = |s: f64| {
                let mut p = x.clone();
                let mut inputs = [tau0, u0];
                if col < ns {
                    p[col] += s;
                } else {
                    inputs[col - ns] += s;
                }
                eval(&p, inputs)
            };
            let (fp, fm) = (at(h), at(-h));
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let (d1, d2) = (cd(1e-5), cd(5e-6));
        for k in 0..unknowns.len() {
            let rich = (4.0 * d2[k] - d1[k]) / 3.0;
            let err = (dd[k] - rich).abs() / (1.0 + rich.abs().max(dd[k].abs()));
            worst = worst.max(err);
            let name = &t.vars[unknowns[k] as usize].name;
            assert!(
                err < 1e-7,
                "d {name} / d {}: FMU {} vs Richardson {rich}",
                t.vars[kvr as usize].name,
                dd[k]
            );
            if dd[k].abs() > 1e-7 {
                entries += 1;
                let deps = t.dependencies(&t.vars[unknowns[k] as usize]).unwrap();
                assert!(
                    deps.contains(&kvr),
                    "{name} depends on {} (d = {:e}) but ModelStructure does not say so",
                    t.vars[kvr as usize].name,
                    dd[k]
                );
                if let Some(r) = reactive.iter().position(|&v| v == unknowns[k]) {
                    reactive_moved[r] = true;
                }
            }
        }
    }
    println!("k_A = 1, U = {u0}: worst scaled error {worst:e}, {entries} nonzero entries");
    assert!(entries > 1000, "only {entries} nonzero entries");
    assert_eq!(
        reactive_moved, [true; 5],
        "every reactive output moves with something"
    );
    // The reactive part of the thrust moves with the torque (through the fin's acceleration).
    let d = fmu.directional(
        &[fmu.vr("thrust_reactive"), fmu.vr("thrust")],
        &[tau],
        &[1.0],
    );
    assert!(d[0] != 0.0 && d[0] == d[1], "{d:?}");
}

#[test]
fn model_exchange_derivatives_are_a_function_of_the_point_alone() {
    let a = Inst::new(ME, false);
    let b = Inst::new(ME, false);
    for i in [&a, &b] {
        i.init();
        i.me_to_continuous();
        i.set1("tau_A", 0.03);
    }
    let x0 = a.states();
    // a wanders off first; b goes straight to the point.
    let mut x = x0.clone();
    for _ in 0..50 {
        a.set_states(&x);
        let d = a.derivatives();
        for (xi, di) in x.iter_mut().zip(&d) {
            *xi += 1e-3 * di;
        }
    }
    for i in [&a, &b] {
        assert_eq!(i.set_states(&x), OK);
    }
    assert_eq!(a.derivatives(), b.derivatives());
    // Near equilibrium, a state nudged by 1e-20 changes the derivatives by no noise.
    for i in [&a, &b] {
        i.set1("tau_A", 0.0);
        assert_eq!(i.set_states(&x0), OK);
    }
    let d0 = a.derivatives();
    let mut x1 = x0.clone();
    x1[1] += 1e-20;
    b.set_states(&x1);
    let d1 = b.derivatives();
    assert_eq!(d1[0], 1e-20);
    // (The works' derivatives, the powers after the film rates, do depend on omega.)
    let ns = a.t.n_states() - lamfin::fmi2::models::fin::table::WORKS.len();
    assert_eq!(
        d0[2..ns],
        d1[2..ns],
        "film rates do not depend on omega without contact"
    );
}
