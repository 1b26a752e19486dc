//! Misuse of the built FMI 3.0 FMUs through their C API, as a careless or hostile importer
//! would (tests/fmu_misuse.rs does the same for FMI 2.0): bad instantiation arguments, NULL /
//! freed / foreign instance pointers (FMI 2.0 components among them, of the same library and
//! of the FMI 2.0 FMU's), NULL arrays with counts, wrong nValues, unknown value references,
//! setting outputs, `time` or the event indicators, values that are not finite or out of range,
//! enumerations through fmi3SetInt64, every function the FMUs do not support, FMU states from
//! elsewhere and serialized garbage. Every attempt must come back as a status with a logged
//! message that names why (or a NULL instance with one), never a crash or a non-finite number;
//! and after fmi3Reset the instance runs as a fresh one does, to the bit.

mod child;
mod fmi3_common;
mod fmu_common;

use fmi3_common::*;
use std::ffi::{c_char, c_int, c_void, CString};
use std::sync::{Arc, RwLock};

/// Tests in this binary run in parallel; the one that reuses a freed instance's address takes
/// this exclusively, so the allocator cannot hand that address to another test's instance.
static EXCLUSIVE: RwLock<()> = RwLock::new(());

fn shared() -> std::sync::RwLockReadGuard<'static, ()> {
    EXCLUSIVE.read().unwrap_or_else(|p| p.into_inner())
}

fn null<T>() -> *const T {
    std::ptr::null()
}

fn null_mut<T>() -> *mut T {
    std::ptr::null_mut()
}

/// Asserts that `got` is fmi3Error and that the last logged error names the function and
/// holds every piece.
fn refused(i: &Inst3, got: St, func: &str, pieces: &[&str]) {
    assert_eq!(got, ERROR, "expected fmi3Error from {func} for {pieces:?}");
    let m = i.last_error().expect("a logged error");
    assert!(
        m.starts_with(&format!("{func}: ")),
        "{m:?} does not name {func}"
    );
    for p in pieces {
        assert!(m.contains(p), "{m:?} lacks {p:?}");
    }
    eprintln!("refused: {m}");
}

/// What a short run of an instance gives: Co-Simulation five steps of 1 ms under a torque
/// (every Float64 the description has, as read after each step), Model Exchange the states,
/// derivatives and event indicators after initialisation.
fn short_run(i: &Inst3) -> Vec<f64> {
    let md = i.md();
    let input = md.inputs()[0].vr;
    let all: Vec<Vr> = md
        .vars
        .iter()
        .filter(|v| v.ty == "Float64" && v.vr != TIME_VR && v.causality != "independent")
        .filter(|v| v.name != "contact_depth" || i.kind == Kind::Me)
        .map(|v| v.vr)
        .collect();
    let mut out = Vec::new();
    match i.kind {
        Kind::Cs => {
            i.init();
            assert_eq!(i.set(&[input], &[0.03]), OK);
            for k in 0..5 {
                assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK, "{:?}", i.last_error());
                out.extend(i.get(&all).expect("the outputs"));
            }
        }
        Kind::Me => {
            i.init_ct();
            assert_eq!(i.set(&[input], &[0.03]), OK);
            out.extend(i.states().unwrap());
            out.extend(i.derivatives().unwrap());
            out.extend(i.event_indicators().unwrap());
            out.extend(i.get(&all).expect("the outputs"));
        }
    }
    assert!(out.iter().all(|v| v.is_finite()), "non-finite numbers");
    out
}

/// After a refusal: fmi3Reset, and the instance runs as a fresh one does, to the bit; then it
/// is reset again, ready for the next misuse.
fn runs_normally(i: &Inst3) {
    assert_eq!(i.reset(), OK, "fmi3Reset: {:?}", i.last_error());
    i.take_logs();
    let fresh = Inst3::of(i.api, i.kind);
    let (a, b) = (short_run(i), short_run(&fresh));
    assert!(
        a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
        "after fmi3Reset the instance does not run as a fresh one"
    );
    assert!(i.take_errors().is_empty());
    assert_eq!(i.reset(), OK);
}

/// A refused call, then the instance back to normal by fmi3Reset.
fn refused_then_normal(i: &Inst3, got: St, func: &str, pieces: &[&str]) {
    refused(i, got, func, pieces);
    runs_normally(i);
}

#[test]
fn every_fmi3_function_is_exported_and_nothing_else_of_fmi3() {
    use object::{Object, ObjectSymbol};
    let _g = shared();
    assert_eq!(
        FMI3_FUNCTIONS.len(),
        75,
        "fmi3Functions.h declares 75 functions"
    );
    let mut names: Vec<_> = FMI3_FUNCTIONS.to_vec();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 75);
    for id in ["LaminatedFin", "Servo", "Hull"] {
        // Loading resolves every one of the 75 (it panics on a missing one) ...
        let api = api_of(id);
        // ... and the binary's dynamic symbols hold those and no other fmi3 name.
        let bytes = std::fs::read(&api.so).unwrap();
        let file = object::File::parse(&*bytes).unwrap();
        let exported: Vec<String> = file
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok())
            .filter(|n| n.starts_with("fmi3"))
            .map(str::to_string)
            .collect();
        let mut exported_sorted = exported.clone();
        exported_sorted.sort_unstable();
        assert_eq!(exported_sorted, names, "{id}: the fmi3 exports");
        // SAFETY: a static C string.
        let v = unsafe { std::ffi::CStr::from_ptr((api.get_version)()) };
        assert_eq!(v.to_str().unwrap(), "3.0");
    }
    // The three FMUs carry the same library.
    let so = |id| std::fs::read(&api_of(id).so).unwrap();
    assert!(so("LaminatedFin") == so("Servo") && so("Servo") == so("Hull"));
}

/// The message logged with a refused instantiation.
fn refusal(api: &'static Api, args: &Args) -> String {
    let (c, logs) = instantiate(api, args);
    assert!(c.is_null(), "instantiated with {args:?}");
    let logs = logs.lock().unwrap();
    assert_eq!(logs.len(), 1, "{logs:?}");
    assert_eq!(
        (logs[0].status, logs[0].category.as_str()),
        (ERROR, "logStatusError")
    );
    eprintln!("instantiation refused: {}", logs[0].message);
    logs[0].message.clone()
}

#[test]
fn instantiation_refuses_bad_arguments_with_a_message() {
    // The FMUs found (built) before the child process starts, which then finds them too.
    fmi3_dir();
    if let Some(stderr) =
        child::standard_error_of("instantiation_refuses_bad_arguments_with_a_message")
    {
        // The refusals without a logger: on standard error, and nothing else.
        let lines = child::complaints(&stderr);
        assert_eq!(lines.len(), 2, "{stderr}");
        assert!(
            lines[0].starts_with("fmi3InstantiateCoSimulation: ")
                && lines[0].contains("{not-this-one} is the GUID of no FMU of this binary"),
            "{stderr}"
        );
        assert_eq!(
            lines[1],
            "fmi3InstantiateModelExchange: instanceName is NULL"
        );
        return;
    }
    let _g = shared();
    let api = api();
    let cs = Args::valid(api, Kind::Cs);
    let me = Args::valid(api, Kind::Me);
    let has = |m: String, func: &str, pieces: &[&str]| {
        assert!(m.starts_with(&format!("{func}: ")), "{m}");
        for p in pieces {
            assert!(m.contains(p), "{m:?} lacks {p:?}");
        }
    };
    const CSI: &str = "fmi3InstantiateCoSimulation";
    const MEI: &str = "fmi3InstantiateModelExchange";
    has(
        refusal(
            api,
            &Args {
                token: Some("{not-this-one}".into()),
                ..cs.clone()
            },
        ),
        CSI,
        &[
            "the resources and the modelDescription.xml disagree",
            "refinement.json says refinement m = 1",
            "but instantiationToken is {not-this-one}, no refinement of this binary",
        ],
    );
    has(
        refusal(
            api,
            &Args {
                token: Some("{not-this-one}".into()),
                resources: None,
                ..me.clone()
            },
        ),
        MEI,
        // (FMI 2.0's names of the arguments: see the ignored test below)
        &[
            "{not-this-one} is the GUID of no FMU of this binary",
            "is NULL",
        ],
    );
    has(
        refusal(
            api,
            &Args {
                token: None,
                ..me.clone()
            },
        ),
        MEI,
        &["instantiationToken is NULL"],
    );
    has(
        refusal(
            api,
            &Args {
                name: None,
                ..cs.clone()
            },
        ),
        CSI,
        &["instanceName is NULL"],
    );
    has(
        refusal(
            api,
            &Args {
                name: Some(String::new()),
                ..me.clone()
            },
        ),
        MEI,
        &["instanceName is empty"],
    );
    // The token of another refinement of the fin with these resources (refinement m = 1).
    let other = lamfin::fmi2::models::fin::refinement::guid_of_refinement(2).unwrap();
    has(
        refusal(
            api,
            &Args {
                token: Some(other.clone()),
                ..cs.clone()
            },
        ),
        CSI,
        &[
            "the resources and the modelDescription.xml disagree",
            "says refinement m = 1",
            &format!("instantiationToken is {other}"),
        ],
    );
    has(
        refusal(
            api,
            &Args {
                resources: Some(String::new()),
                ..cs.clone()
            },
        ),
        CSI,
        &["resourcePath is empty"],
    );
    // Co-Simulation without event mode and intermediate update.
    has(
        refusal(
            api,
            &Args {
                event_mode_used: true,
                ..cs.clone()
            },
        ),
        CSI,
        &["eventModeUsed = true", "hasEventMode = false"],
    );
    has(
        refusal(
            api,
            &Args {
                required_intermediate: vec![api.md.vr("tau_A"), api.md.vr("theta")],
                ..cs.clone()
            },
        ),
        CSI,
        &[
            "2 required intermediate variables",
            "providesIntermediateUpdate = false",
        ],
    );
    // Scheduled Execution.
    let logs = Arc::new(Logs::default());
    let (name, token) = (CString::new("x").unwrap(), api.token.clone());
    // SAFETY: valid strings; the environment outlives the call.
    let c = unsafe {
        (api.instantiate_se)(
            name.as_ptr(),
            token.as_ptr(),
            api.resources.as_ptr(),
            0,
            0,
            Arc::as_ptr(&logs) as *mut c_void,
            Some(collect),
            null(),
            null(),
            null(),
        )
    };
    assert!(c.is_null());
    let m = logs.lock().unwrap()[0].message.clone();
    has(
        m,
        "fmi3InstantiateScheduledExecution",
        &["not Scheduled Execution"],
    );

    // Accepted: earlyReturnAllowed (the FMU never returns early), a resource path without
    // its trailing separator, one of no directory and NULL (warnings: the refinement then
    // comes from the token), each instance running as a fresh valid one does.
    let valid = Inst3::with(api, &cs).unwrap();
    let reference = short_run(&valid);
    let trimmed = api.resources_dir.display().to_string();
    for (args, warning) in [
        (
            Args {
                early_return_allowed: true,
                ..cs.clone()
            },
            None,
        ),
        (
            Args {
                resources: Some(trimmed),
                ..cs.clone()
            },
            None,
        ),
        (
            Args {
                resources: Some("/nonexistent/lamfin/resources/".into()),
                logging_on: true,
                ..cs.clone()
            },
            Some("resourcePath \"/nonexistent/lamfin/resources/\" is not a directory: refinement m = 1 identified from instantiationToken"),
        ),
        (
            Args {
                resources: None,
                logging_on: true,
                ..cs.clone()
            },
            // (FMI 2.0's names of the arguments: see the ignored test below)
            Some("is NULL, so resources/refinement.json was not read: refinement m = 1 identified from "),
        ),
    ] {
        let i = Inst3::with(api, &args).unwrap_or_else(|l| panic!("{args:?}: {l:?}"));
        let logs = i.take_logs();
        let warnings: Vec<&Log> = logs.iter().filter(|l| l.status == WARNING).collect();
        match warning {
            None => assert!(warnings.is_empty(), "{warnings:?}"),
            Some(w) => {
                assert_eq!(warnings.len(), 1, "{logs:?}");
                assert_eq!(warnings[0].category, "logStatusWarning");
                let m = &warnings[0].message;
                assert!(m.starts_with("fmi3InstantiateCoSimulation: ") && m.contains(w), "{m}");
            }
        }
        assert!(logs.iter().all(|l| l.status != ERROR), "{logs:?}");
        let got = short_run(&i);
        assert!(
            got.iter().zip(&reference).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{args:?}"
        );
    }
    // loggingOn: the events are logged, under logEvents, with fmi3OK.
    let i = Inst3::with(
        api,
        &Args {
            logging_on: true,
            ..me.clone()
        },
    )
    .unwrap();
    i.init();
    let logs = i.take_logs();
    assert!(
        logs.iter().any(|l| l.category == "logEvents"
            && l.status == OK
            && l.message
                .starts_with("fmi3InstantiateModelExchange: ModelExchange instance")),
        "{logs:?}"
    );
    assert!(logs
        .iter()
        .any(|l| l.message.starts_with("initialized at t = 0") && l.message.contains("EventMode")));

    // No logger (allowed by FMI 3.0): a refused instantiation goes to standard error; a valid
    // one works, and its refusals come back as statuses (logged nowhere).
    let (c, _) = instantiate(
        api,
        &Args {
            logger: false,
            token: Some("{not-this-one}".into()),
            resources: None,
            ..cs.clone()
        },
    );
    assert!(c.is_null());
    let (c, _) = instantiate(
        api,
        &Args {
            logger: false,
            name: None,
            ..me.clone()
        },
    );
    assert!(c.is_null());
    let quiet = Inst3::with(
        api,
        &Args {
            logger: false,
            ..cs.clone()
        },
    )
    .unwrap();
    assert_eq!(quiet.step(0.0, 1e-3), ERROR);
    assert_eq!(quiet.reset(), OK);
    let got = short_run(&quiet);
    assert!(got
        .iter()
        .zip(&reference)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// Known bug: with resourcePath NULL the FMI 3.0 messages name FMI 2.0's arguments
/// (`fmuGUID`, `fmuResourceLocation`): src/fmi/models/fin/refinement.rs `words(None)` cannot
/// tell the version from a NULL location.
#[test]
fn messages_about_a_null_resource_path_use_fmi3_names() {
    let api = api();
    let args = Args {
        resources: None,
        logging_on: true,
        ..Args::valid(api, Kind::Cs)
    };
    let i = Inst3::with(api, &args).unwrap();
    let warning = i
        .take_logs()
        .into_iter()
        .find(|l| l.status == WARNING)
        .expect("a warning")
        .message;
    assert_eq!(
        warning,
        "fmi3InstantiateCoSimulation: resourcePath is NULL, so resources/refinement.json was \
         not read: refinement m = 1 identified from instantiationToken"
    );
    let m = refusal(
        api,
        &Args {
            token: Some("{not-this-one}".into()),
            ..args
        },
    );
    assert!(
        m.contains("instantiationToken {not-this-one}") && m.ends_with("resourcePath is NULL"),
        "{m}"
    );
}

/// Known bug: FMI 3.0 (2.3.1) asks for an instanceName with "at least one character that is
/// not a white space"; the FMU refuses "" but accepts "   " (src/fmi3/ffi.rs `instantiate`
/// tests `is_empty`, not `trim().is_empty()`).
#[test]
fn a_blank_instance_name_is_refused() {
    let api = api();
    for kind in [Kind::Cs, Kind::Me] {
        let m = refusal(
            api,
            &Args {
                name: Some(" \t ".into()),
                ..Args::valid(api, kind)
            },
        );
        assert!(m.contains("instanceName"), "{m}");
    }
}

/// fmi2Instantiate of a library (an fmi2CallbackFunctions with the FMI 2.0 collecting
/// logger): a Co-Simulation component.
fn fmi2_component(
    lib: &libloading::Library,
    guid: &CString,
    uri: &str,
) -> (C2, Box<fmu_common::Callbacks>, Arc<fmu_common::Logs>) {
    type Instantiate2 = unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const fmu_common::Callbacks,
        c_int,
        c_int,
    ) -> C2;
    let logs = Arc::new(fmu_common::Logs::default());
    let callbacks = Box::new(fmu_common::Callbacks {
        logger: Some(fmu_common::collect),
        allocate: null(),
        free: null(),
        step_finished: null(),
        env: Arc::as_ptr(&logs) as *mut c_void,
    });
    let name = CString::new("fmi2").unwrap();
    let uri = CString::new(uri).unwrap();
    // SAFETY: the library's fmi2Instantiate; valid strings and callbacks that outlive the
    // component.
    let c = unsafe {
        let f = lib.get::<Instantiate2>(b"fmi2Instantiate\0").unwrap();
        f(
            name.as_ptr(),
            fmu_common::CS,
            guid.as_ptr(),
            uri.as_ptr(),
            &*callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null(), "fmi2Instantiate: {:?}", logs.lock().unwrap());
    (c, callbacks, logs)
}

type C2 = *mut c_void;
type Fmi2One = unsafe extern "C" fn(C2) -> c_int;
type Fmi2GetReal = unsafe extern "C" fn(C2, *const u32, usize, *mut f64) -> c_int;

/// fmi2GetReal of `vr` of a library's component.
fn fmi2_get(lib: &libloading::Library, c: C2, vr: u32) -> (c_int, f64) {
    let mut x = f64::NAN;
    // SAFETY: the library's fmi2GetReal with one value reference and room for one value.
    let s = unsafe {
        let f = lib.get::<Fmi2GetReal>(b"fmi2GetReal\0").unwrap();
        f(c, &vr, 1, &mut x)
    };
    (s, x)
}

/// An FMI 2.0 call of a library that takes only the component.
fn fmi2_call(lib: &libloading::Library, name: &str, c: C2) -> c_int {
    // SAFETY: the library's function of that name takes the component alone.
    unsafe {
        let f = lib.get::<Fmi2One>(format!("{name}\0").as_bytes()).unwrap();
        f(c)
    }
}

#[test]
fn null_freed_and_foreign_instances_are_refused_without_a_crash() {
    let name = "null_freed_and_foreign_instances_are_refused_without_a_crash";
    fmi3_dir();
    if let Some(stderr) = child::standard_error_of(name) {
        // No instance to log through: every refusal is a line on standard error naming the
        // call and the pointer: ten calls on each of eight pointers and seven fmi3FreeInstance
        // (freeing NULL is no refusal); then five FMI 2.0 calls on an FMI 3.0 instance.
        let lines = child::complaints(&stderr);
        let not_live = "is NULL or not a live FMI 3.0 instance of this FMU (freed?)";
        let twice = "is not a live FMI 3.0 instance of this FMU (freed twice?)";
        let fmi2_not_live = "is NULL or not a live instance of this FMU (freed?)";
        let fmi2_twice = "is not a live instance of this FMU (freed twice?)";
        let count = |p: &str| lines.iter().filter(|l| l.contains(p)).count();
        assert_eq!(count(not_live), 8 * 10, "{stderr}");
        assert_eq!(count(twice), 7, "{stderr}");
        assert_eq!(count(fmi2_not_live), 4, "{stderr}");
        assert_eq!(count(fmi2_twice), 1, "{stderr}");
        assert_eq!(lines.len(), 80 + 7 + 5, "{stderr}");
        assert!(lines
            .iter()
            .any(|l| l.starts_with("fmi3DoStep: the instance 0x1 ")));
        assert!(lines
            .iter()
            .any(|l| l.starts_with("fmi3GetClock: the instance 0x0 ")));
        return;
    }
    let _g = EXCLUSIVE.write().unwrap_or_else(|p| p.into_inner());
    let api = api();
    let mut junk = [0u64; 64];
    let foreign = junk.as_mut_ptr() as I;
    let freed = {
        let i = Inst3::new(Kind::Cs);
        i.c
    }; // dropped: freed
       // An FMI 2.0 component of the same library (it exports both versions' functions) ...
    let uri = fmu_common::file_uri(&api.resources_dir);
    let (same2, _cb1, _l1) = fmi2_component(api.lib, &api.token, &uri);
    // ... and one of the FMI 2.0 FMU's own library (another copy).
    let api2 = fmu_common::api();
    let other2 = fmu_common::Inst::of(api2, fmu_common::CS, false);
    // An FMI 3.0 instance of another copy of the library (the servo's FMU).
    let servo = Inst3::of(api_of("Servo"), Kind::Cs);
    for c in [
        null_mut(),
        foreign,
        freed,
        1 as I,
        usize::MAX as I,
        same2,
        other2.c,
        servo.c,
    ] {
        let mut x = [0.0; 64];
        let mut flags = [0u8; 6];
        let mut slot: FS = null_mut();
        let vr = 0u32;
        // SAFETY: the FMU must refuse `c` before touching anything.
        unsafe {
            assert_eq!((api.enter_init)(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
            assert_eq!((api.get_float64)(c, &vr, 1, x.as_mut_ptr(), 1), ERROR);
            let [a, b, e, f, g, h] = &mut flags;
            assert_eq!(
                (api.do_step)(c, 0.0, 1e-3, 0, a, b, e, x.as_mut_ptr()),
                ERROR
            );
            assert_eq!(
                (api.get_continuous_state_derivatives)(c, x.as_mut_ptr(), 1),
                ERROR
            );
            assert_eq!((api.reset)(c), ERROR);
            assert_eq!((api.set_debug_logging)(c, 1, 0, null()), ERROR);
            assert_eq!((api.get_fmu_state)(c, &mut slot), ERROR);
            assert!(slot.is_null());
            assert_eq!(
                (api.update_discrete_states)(c, a, b, e, f, g, x.as_mut_ptr()),
                ERROR
            );
            assert_eq!((api.get_clock)(c, null(), 0, h), ERROR);
            assert_eq!((api.terminate)(c), ERROR);
            // Freeing NULL is fine; freeing a freed or foreign pointer is refused, not done.
            (api.free_instance)(c);
        }
        assert!(
            x.iter().all(|&v| v == 0.0) && flags == [0; 6],
            "an output was written"
        );
    }
    assert!(junk.iter().all(|&w| w == 0), "a foreign block was written");
    // The FMI 2.0 components and the servo's instance live on, untouched.
    let theta = api.md.vr("theta");
    assert_eq!(fmi2_call(api.lib, "fmi2EnterInitializationMode", same2), OK);
    assert_eq!(fmi2_call(api.lib, "fmi2ExitInitializationMode", same2), OK);
    assert_eq!(
        fmi2_get(api.lib, same2, theta),
        (OK, std::f64::consts::FRAC_PI_2)
    );
    other2.init();
    assert_eq!(other2.get1("theta"), Ok(std::f64::consts::FRAC_PI_2));
    servo.init();
    assert_eq!(servo.step(0.0, 1e-3), OK);
    // The other way: an FMI 3.0 instance passed to the library's FMI 2.0 functions.
    let i = Inst3::new(Kind::Cs);
    for f in ["fmi2EnterInitializationMode", "fmi2Reset", "fmi2Terminate"] {
        assert_eq!(fmi2_call(api.lib, f, i.c), ERROR, "{f}");
    }
    assert_eq!(fmi2_get(api.lib, i.c, theta).0, ERROR);
    // SAFETY: the library's fmi2FreeInstance, which must refuse an FMI 3.0 instance.
    unsafe {
        let f = api
            .lib
            .get::<unsafe extern "C" fn(C2)>(b"fmi2FreeInstance\0")
            .unwrap();
        f(i.c);
        let f = api
            .lib
            .get::<unsafe extern "C" fn(C2)>(b"fmi2FreeInstance\0")
            .unwrap();
        f(same2);
    }
    assert!(i.take_errors().is_empty(), "nothing reached its logger");
    runs_normally(&i);
}

#[test]
fn null_arrays_wrong_counts_and_unknown_value_references_are_refused_by_name() {
    let _g = shared();
    let api = api();
    let i = Inst3::new(Kind::Cs);
    let md = i.md();
    let (theta, tau, speed) = (md.vr("theta"), md.vr("tau_A"), md.vr("swim_speed"));
    let (x_joint, integrator) = (md.vr("x_joint"), md.vr("integrator"));
    let mut x = [0.0; 64];
    let mut n = [0i64; 4];
    const GET: &str = "fmi3GetFloat64";
    const SET: &str = "fmi3SetFloat64";
    // SAFETY: NULL arrays with non-zero counts and short counts, to be refused before any
    // read or write beyond what was passed.
    unsafe {
        i.init();
        let s = (api.get_float64)(i.c, null(), 3, x.as_mut_ptr(), 3);
        refused_then_normal(&i, s, GET, &["valueReferences is NULL (n = 3)"]);
        i.init();
        let s = (api.get_float64)(i.c, &theta, 1, null_mut(), 1);
        refused_then_normal(&i, s, GET, &["values is NULL (n = 1)"]);
        i.init();
        let s = (api.set_float64)(i.c, &tau, 1, null(), 1);
        refused_then_normal(&i, s, SET, &["values is NULL (n = 1)"]);
        // nValues must be the number of values the value references hold (41 for x_joint).
        for wrong in [0, 1, 40, 42] {
            i.init();
            let s = (api.get_float64)(i.c, &x_joint, 1, x.as_mut_ptr(), wrong);
            refused_then_normal(
                &i,
                s,
                GET,
                &[&format!(
                    "nValues = {wrong}, but the value references hold 41 values"
                )],
            );
        }
        i.init();
        let s = (api.set_float64)(i.c, [tau, speed].as_ptr(), 2, [0.01].as_ptr(), 1);
        refused_then_normal(
            &i,
            s,
            SET,
            &["nValues = 1, but the value references hold 2 values"],
        );
        i.init();
        let s = (api.get_int64)(i.c, &integrator, 1, n.as_mut_ptr(), 2);
        refused_then_normal(
            &i,
            s,
            "fmi3GetInt64",
            &["nValues = 2, but the value references hold 1 values"],
        );
        for bad in [99_999, u32::MAX, TIME_VR + 2, x_joint + 1] {
            i.init();
            let s = (api.get_float64)(i.c, &bad, 1, x.as_mut_ptr(), 1);
            refused_then_normal(&i, s, GET, &[&format!("unknown value reference {bad}")]);
            i.init();
            let s = (api.set_float64)(i.c, &bad, 1, &1.0, 1);
            refused_then_normal(&i, s, SET, &[&format!("unknown value reference {bad}")]);
        }
        // Types.
        i.init();
        let s = (api.get_int64)(i.c, &theta, 1, n.as_mut_ptr(), 1);
        refused_then_normal(
            &i,
            s,
            "fmi3GetInt64",
            &["(theta) is not of type Enumeration"],
        );
        i.init();
        let s = (api.get_float64)(i.c, &integrator, 1, x.as_mut_ptr(), 1);
        refused_then_normal(&i, s, GET, &["(integrator) is not of type Float64"]);
        // The FMUs have only Float64 and Enumeration variables: any value reference of the
        // other types is refused, naming the type; none is fine.
        macro_rules! none_of_type {
            ($($f:ident, $name:literal, $ty:literal, $buf:expr;)*) => {$(
                i.init();
                assert_eq!((api.$f)(i.c, null(), 0, $buf, 0), OK, $name);
                let s = (api.$f)(i.c, &theta, 1, $buf, 1);
                refused_then_normal(&i, s, $name, &[&format!(
                    "value reference {theta}: the FMU has no {} variables", $ty
                )]);
            )*};
        }
        let mut f32s = [0f32; 2];
        let (mut i8s, mut u8s, mut i16s, mut u16s) = ([0i8; 2], [0u8; 2], [0i16; 2], [0u16; 2]);
        let (mut i32s, mut u32s, mut u64s) = ([0i32; 2], [0u32; 2], [0u64; 2]);
        let mut strs: [S; 2] = [null(); 2];
        let one = CString::new("x").unwrap();
        let strs_in: [S; 1] = [one.as_ptr()];
        none_of_type! {
            get_float32, "fmi3GetFloat32", "Float32", f32s.as_mut_ptr();
            get_int8, "fmi3GetInt8", "Int8", i8s.as_mut_ptr();
            get_uint8, "fmi3GetUInt8", "UInt8", u8s.as_mut_ptr();
            get_int16, "fmi3GetInt16", "Int16", i16s.as_mut_ptr();
            get_uint16, "fmi3GetUInt16", "UInt16", u16s.as_mut_ptr();
            get_int32, "fmi3GetInt32", "Int32", i32s.as_mut_ptr();
            get_uint32, "fmi3GetUInt32", "UInt32", u32s.as_mut_ptr();
            get_uint64, "fmi3GetUInt64", "UInt64", u64s.as_mut_ptr();
            get_boolean, "fmi3GetBoolean", "Boolean", u8s.as_mut_ptr();
            get_string, "fmi3GetString", "String", strs.as_mut_ptr();
            set_float32, "fmi3SetFloat32", "Float32", f32s.as_ptr();
            set_int8, "fmi3SetInt8", "Int8", i8s.as_ptr();
            set_uint8, "fmi3SetUInt8", "UInt8", u8s.as_ptr();
            set_int16, "fmi3SetInt16", "Int16", i16s.as_ptr();
            set_uint16, "fmi3SetUInt16", "UInt16", u16s.as_ptr();
            set_int32, "fmi3SetInt32", "Int32", i32s.as_ptr();
            set_uint32, "fmi3SetUInt32", "UInt32", u32s.as_ptr();
            set_uint64, "fmi3SetUInt64", "UInt64", u64s.as_ptr();
            set_boolean, "fmi3SetBoolean", "Boolean", u8s.as_ptr();
            set_string, "fmi3SetString", "String", strs_in.as_ptr();
        }
        assert!(f32s == [0.0; 2] && strs == [null(); 2], "nothing written");
        let (mut sizes, mut ptrs) = ([0usize; 1], [null::<u8>(); 1]);
        i.init();
        let s = (api.get_binary)(i.c, &theta, 1, sizes.as_mut_ptr(), ptrs.as_mut_ptr(), 1);
        refused_then_normal(&i, s, "fmi3GetBinary", &["no Binary variables"]);
        i.init();
        let s = (api.set_binary)(i.c, &theta, 1, sizes.as_ptr(), ptrs.as_ptr(), 1);
        refused_then_normal(&i, s, "fmi3SetBinary", &["no Binary variables"]);
        // Logging categories.
        let s = (api.set_debug_logging)(i.c, 1, 2, null());
        refused_then_normal(
            &i,
            s,
            "fmi3SetDebugLogging",
            &["categories is NULL (n = 2)"],
        );
        let bad = CString::new("logNothing").unwrap();
        let s = (api.set_debug_logging)(i.c, 1, 1, &bad.as_ptr());
        refused_then_normal(
            &i,
            s,
            "fmi3SetDebugLogging",
            &["unknown log category \"logNothing\""],
        );
        let cats: [S; 2] = [bad.as_ptr(), null()];
        let s = (api.set_debug_logging)(i.c, 1, 2, cats[1..].as_ptr());
        refused_then_normal(&i, s, "fmi3SetDebugLogging", &["category is NULL"]);
        // Slots.
        let s = (api.get_number_of_continuous_states)(i.c, null_mut());
        refused_then_normal(
            &i,
            s,
            "fmi3GetNumberOfContinuousStates",
            &["nContinuousStates is NULL"],
        );
        let s = (api.get_number_of_event_indicators)(i.c, null_mut());
        refused_then_normal(
            &i,
            s,
            "fmi3GetNumberOfEventIndicators",
            &["nEventIndicators is NULL"],
        );
        let s = (api.get_fmu_state)(i.c, null_mut());
        refused_then_normal(&i, s, "fmi3GetFMUState", &["FMUstate pointer is NULL"]);
        i.init();
        let (mut a, mut b, mut c) = (0u8, 0u8, 0u8);
        let mut last = 0.0;
        let s = (api.do_step)(i.c, 0.0, 1e-3, 0, null_mut(), &mut b, &mut c, &mut last);
        refused_then_normal(&i, s, "fmi3DoStep", &["eventHandlingNeeded is NULL"]);
        i.init();
        let s = (api.do_step)(i.c, 0.0, 1e-3, 0, &mut a, &mut b, null_mut(), &mut last);
        refused_then_normal(&i, s, "fmi3DoStep", &["earlyReturn is NULL"]);
        i.init();
        let s = (api.do_step)(i.c, 0.0, 1e-3, 0, &mut a, &mut b, &mut c, null_mut());
        refused_then_normal(&i, s, "fmi3DoStep", &["lastSuccessfulTime is NULL"]);
    }

    // Model Exchange.
    let me = Inst3::new(Kind::Me);
    let nx = me.n_states();
    let ni = me.n_indicators();
    assert_eq!((nx, ni), (52, 41));
    let mut dx = vec![0.0; nx + 1];
    // SAFETY: NULL arrays and wrong counts, to be refused.
    unsafe {
        me.init_ct();
        let s = (api.get_continuous_state_derivatives)(me.c, null_mut(), nx);
        refused_then_normal(
            &me,
            s,
            "fmi3GetContinuousStateDerivatives",
            &["derivatives is NULL (n = 52)"],
        );
        for wrong in [0, nx - 1, nx + 1] {
            me.init_ct();
            let s = (api.get_continuous_state_derivatives)(me.c, dx.as_mut_ptr(), wrong);
            refused_then_normal(
                &me,
                s,
                "fmi3GetContinuousStateDerivatives",
                &[&format!("nx = {wrong}, the FMU has {nx}")],
            );
        }
        me.init_ct();
        let s = (api.get_event_indicators)(me.c, dx.as_mut_ptr(), ni - 1);
        refused_then_normal(
            &me,
            s,
            "fmi3GetEventIndicators",
            &["ni = 40, the FMU has 41"],
        );
        me.init_ct();
        let s = (api.set_continuous_states)(me.c, null(), nx);
        refused_then_normal(
            &me,
            s,
            "fmi3SetContinuousStates",
            &["continuousStates is NULL (n = 52)"],
        );
        me.init_ct();
        let s = (api.get_continuous_states)(me.c, dx.as_mut_ptr(), nx + 1);
        refused_then_normal(
            &me,
            s,
            "fmi3GetContinuousStates",
            &["nx = 53, the FMU has 52"],
        );
        me.init_ct();
        let s = (api.get_nominals_of_continuous_states)(me.c, null_mut(), nx);
        refused_then_normal(
            &me,
            s,
            "fmi3GetNominalsOfContinuousStates",
            &["nominals is NULL"],
        );
        me.init_ct();
        let (mut e, mut t) = (0u8, 0u8);
        let s = (api.completed_integrator_step)(me.c, 1, null_mut(), &mut t);
        refused_then_normal(
            &me,
            s,
            "fmi3CompletedIntegratorStep",
            &["enterEventMode or terminateSimulation is NULL"],
        );
        me.init_ct();
        let s = (api.completed_integrator_step)(me.c, 1, &mut e, null_mut());
        refused_then_normal(
            &me,
            s,
            "fmi3CompletedIntegratorStep",
            &["enterEventMode or terminateSimulation is NULL"],
        );
        // Each of fmi3UpdateDiscreteStates' six slots NULL in turn.
        let names = [
            "discreteStatesNeedUpdate",
            "terminateSimulation",
            "nominalsOfContinuousStatesChanged",
            "valuesOfContinuousStatesChanged",
            "nextEventTimeDefined",
            "nextEventTime",
        ];
        for (k, name) in names.iter().enumerate() {
            me.init();
            let mut f = [9u8; 5];
            let mut next = 0.0;
            let p: Vec<*mut u8> = (0..5)
                .map(|j| {
                    if j == k {
                        null_mut()
                    } else {
                        &mut f[j] as *mut u8
                    }
                })
                .collect();
            let next_p: *mut f64 = if k == 5 { null_mut() } else { &mut next };
            let s = (api.update_discrete_states)(me.c, p[0], p[1], p[2], p[3], p[4], next_p);
            assert!(
                f.iter().all(|&b| b == 9),
                "a slot was written before the refusal"
            );
            refused_then_normal(
                &me,
                s,
                "fmi3UpdateDiscreteStates",
                &[&format!("{name} is NULL")],
            );
        }
    }
}

#[test]
fn what_may_not_be_set_now_is_refused_by_name_and_state() {
    let _g = shared();
    let cs = Inst3::new(Kind::Cs);
    let md = cs.md();
    let (time, depth) = (TIME_VR, md.vr("contact_depth"));
    assert_eq!(depth, TIME_VR + 1);
    let x41 = vec![0.0; 41];
    for (vrs, values, pieces) in [
        (
            vec![md.vr("theta")],
            vec![1.0],
            vec!["theta", "causality Output", "cannot be set"],
        ),
        (
            vec![md.vr("x_joint")],
            x41.clone(),
            vec!["x_joint[1]", "cannot be set"],
        ),
        (
            vec![md.vr("q")],
            x41.clone(),
            vec!["q[1]", "causality Local", "cannot be set"],
        ),
        (
            vec![md.vr("der(q)")],
            x41.clone(),
            vec!["der(q[1])", "cannot be set"],
        ),
        (
            vec![time],
            vec![0.5],
            vec!["time (value reference 1073741824) is not settable"],
        ),
        (
            vec![depth],
            x41.clone(),
            vec!["contact_depth (value reference 1073741825) is not settable"],
        ),
    ] {
        cs.init();
        let s = cs.set(&vrs, &values);
        refused_then_normal(&cs, s, "fmi3SetFloat64", &pieces);
    }
    // All or nothing: a refused vector changes none of its values, not even the valid ones.
    cs.init();
    let s = cs.set(&[md.vr("tau_A"), md.vr("theta")], &[0.01, 1.0]);
    refused(&cs, s, "fmi3SetFloat64", &["theta", "cannot be set"]);
    assert_eq!(cs.get1("tau_A"), Ok(0.0));
    runs_normally(&cs);
    // Parameters by their variability and the state.
    cs.init();
    let s = cs.set1("base_half_width", 0.02);
    refused_then_normal(
        &cs,
        s,
        "fmi3SetFloat64",
        &["parameter base_half_width (Fixed) cannot be set in state StepMode"],
    );
    cs.init();
    assert_eq!(
        cs.set1("EI", 31.4 * 9.80665e-7),
        OK,
        "tunable while stepping"
    );
    assert_eq!(cs.get1("EI"), Ok(31.4 * 9.80665e-7));
    assert_eq!(cs.terminate(), OK);
    let s = cs.set1("tau_A", 0.0);
    refused_then_normal(
        &cs,
        s,
        "fmi3SetFloat64",
        &["not allowed in state Terminated"],
    );

    let me = Inst3::new(Kind::Me);
    me.init_ct();
    assert_eq!(
        me.set1("tau_A", 0.02),
        OK,
        "a continuous input in Continuous-Time Mode"
    );
    let s = me.set1("EI", 1e-5);
    refused_then_normal(
        &me,
        s,
        "fmi3SetFloat64",
        &["parameter EI (Tunable) cannot be set in state ContinuousTimeMode"],
    );
    me.init();
    let s = me.set1("link_length", 0.004);
    refused_then_normal(
        &me,
        s,
        "fmi3SetFloat64",
        &["parameter link_length (Fixed) cannot be set in state EventMode"],
    );
    me.init();
    let s = me.set(&[TIME_VR], &[0.5]);
    refused_then_normal(
        &me,
        s,
        "fmi3SetFloat64",
        &["time (value reference 1073741824)"],
    );
    // Time is read through fmi3GetFloat64, and set by fmi3SetTime only.
    me.init_ct();
    assert_eq!(me.set_time(0.25), OK);
    assert_eq!(me.get(&[TIME_VR]), Ok(vec![0.25]));
    // The event indicators through fmi3GetFloat64 are fmi3GetEventIndicators'.
    assert_eq!(me.get(&[depth]), me.event_indicators());
}

#[test]
fn non_finite_and_out_of_range_values_are_refused_by_name() {
    let _g = shared();
    let i = Inst3::new(Kind::Cs);
    for (name, v, why) in [
        ("tau_A", f64::NAN, "tau_A = NaN is not finite"),
        ("tau_A", f64::INFINITY, "tau_A = inf is not finite"),
        ("swim_speed", f64::NAN, "swim_speed = NaN is not finite"),
        (
            "swim_speed",
            f64::NEG_INFINITY,
            "swim_speed = -inf is not finite",
        ),
        ("EI", f64::NAN, "EI: must be finite (got NaN)"),
        (
            "fluid_density",
            f64::NEG_INFINITY,
            "fluid_density: must be finite",
        ),
        ("theta_start", f64::NAN, "theta_start: must be finite"),
        ("k_A", f64::INFINITY, "k_A: must be finite"),
        ("EI", -1.0, "must be positive"),
        ("link_length", 0.0, "must be positive"),
        ("rtol", 1.0, "must be in (0, 1)"),
        ("fin_length", 0.2, "must be in (0, 0.0979"),
        ("k_A", -0.5, "must not be negative"),
    ] {
        let s = i.set1(name, v);
        refused_then_normal(&i, s, "fmi3SetFloat64", &[why]);
    }
    // A NaN in an array's values (setting the two inputs at once) is refused by its name.
    i.init();
    let s = i.set(&[i.vr("tau_A"), i.vr("swim_speed")], &[0.01, f64::NAN]);
    refused(&i, s, "fmi3SetFloat64", &["swim_speed = NaN is not finite"]);
    assert_eq!(i.get1("tau_A"), Ok(0.0));
    runs_normally(&i);
    // Times.
    let s = i.enter_init_at(f64::NAN, None);
    refused_then_normal(
        &i,
        s,
        "fmi3EnterInitializationMode",
        &["startTime NaN is not finite"],
    );
    let s = i.enter_init_at(1.0, Some(0.5));
    refused_then_normal(
        &i,
        s,
        "fmi3EnterInitializationMode",
        &["stopTime 0.5 is before startTime 1"],
    );
    for (t, h, why) in [
        (0.0, 0.0, "communicationStepSize 0 must be positive"),
        (0.0, -1e-3, "communicationStepSize -0.001 must be positive"),
        (0.0, f64::NAN, "communicationStepSize NaN must be positive"),
        (
            0.0,
            f64::INFINITY,
            "communicationStepSize inf must be positive",
        ),
        (
            0.5,
            1e-3,
            "currentCommunicationPoint 0.5 differs from the FMU's time 0",
        ),
        (f64::NAN, 1e-3, "currentCommunicationPoint NaN differs"),
    ] {
        i.init();
        let (s, last, _) = i.step_full(t, h);
        assert_eq!(
            last, 0.0,
            "lastSuccessfulTime: the start of the refused step"
        );
        refused_then_normal(&i, s, "fmi3DoStep", &[why]);
    }
    assert_eq!(i.enter_init_at(0.0, Some(0.01)), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(
        i.step_full(0.0, 0.01).1,
        0.01,
        "lastSuccessfulTime after the step"
    );
    let s = i.step(0.01, 1e-3);
    refused_then_normal(&i, s, "fmi3DoStep", &["goes past stopTime 0.01"]);

    let me = Inst3::new(Kind::Me);
    me.init_ct();
    let mut x = me.states().unwrap();
    x[1] = f64::NAN;
    let s = me.set_states(&x);
    refused_then_normal(
        &me,
        s,
        "fmi3SetContinuousStates",
        &["x[1] (omega) = NaN is not finite"],
    );
    me.init_ct();
    let s = me.set_time(f64::INFINITY);
    refused_then_normal(&me, s, "fmi3SetTime", &["time inf is not finite"]);
    me.init_ct();
    let (q, dq) = (me.vr("q"), me.vr("der(q)"));
    let mut seed = vec![0.0; 41];
    seed[3] = f64::NAN;
    let s = me.directional(&[dq], &[q], &seed).unwrap_err();
    refused_then_normal(
        &me,
        s,
        "fmi3GetDirectionalDerivative",
        &["seed NaN is not finite"],
    );
    me.init_ct();
    seed[3] = f64::NEG_INFINITY;
    let s = me.adjoint(&[dq], &[q], &seed).unwrap_err();
    refused_then_normal(
        &me,
        s,
        "fmi3GetAdjointDerivative",
        &["seed -inf is not finite"],
    );
}

#[test]
fn enumerations_go_through_int64_range_checked_and_never_as_float64() {
    let _g = shared();
    let i = Inst3::new(Kind::Cs);
    let e = i.vr("integrator");
    assert_eq!(i.md().var("integrator").ty, "Enumeration");
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.get_int(&[e]), Ok(vec![1]), "rk_gill by default");
    assert_eq!(i.reset(), OK);
    for (v, why) in [
        (
            9,
            "integrator = 9: must be 1 (rk_gill), 2 (rk4) or 3 (dopri5)".to_string(),
        ),
        (0, "integrator = 0: must be 1".to_string()),
        (-1, "integrator = -1: must be 1".to_string()),
        // Out of the 32 bits of FMI 2.0's integers: refused, not wrapped onto an item.
        (
            (1 << 32) + 1,
            format!("enumeration value {} is out of range", (1i64 << 32) + 1),
        ),
        (
            i64::MAX,
            format!("enumeration value {} is out of range", i64::MAX),
        ),
        (
            i64::MIN,
            format!("enumeration value {} is out of range", i64::MIN),
        ),
    ] {
        i.init();
        let s = i.set_int(&[e], &[v]);
        refused(&i, s, "fmi3SetInt64", &[&why]);
        assert_eq!(i.get_int(&[e]), Ok(vec![1]), "unchanged by the refusal");
        runs_normally(&i);
    }
    // Through fmi3SetFloat64 / fmi3GetFloat64: the wrong type, whatever the value.
    i.init();
    let s = i.set(&[e], &[2.0]);
    refused_then_normal(
        &i,
        s,
        "fmi3SetFloat64",
        &["(integrator) is not of type Float64"],
    );
    // Settable while stepping (tunable): dopri5 gives another trajectory than rk_gill.
    let runs: Vec<Vec<f64>> = [1i64, 3]
        .iter()
        .map(|&k| {
            let j = Inst3::new(Kind::Cs);
            j.init();
            assert_eq!(j.set_int(&[e], &[k]), OK);
            assert_eq!(j.get_int(&[e]), Ok(vec![k]));
            assert_eq!(j.set1("tau_A", 0.03), OK);
            for s in 0..20 {
                assert_eq!(j.step(s as f64 * 1e-3, 1e-3), OK);
            }
            j.get(&[j.vr("theta"), j.vr("omega")]).unwrap()
        })
        .collect();
    assert_ne!(runs[0], runs[1]);
    // The servo's enumeration (its reference's source), through the same calls.
    let servo = Inst3::of(api_of("Servo"), Kind::Cs);
    let r = servo.vr("reference");
    servo.init();
    assert_eq!(servo.set_int(&[r], &[2]), OK);
    assert_eq!(servo.get_int(&[r]), Ok(vec![2]));
    let s = servo.set_int(&[r], &[3]);
    refused_then_normal(&servo, s, "fmi3SetInt64", &["reference = 3: must be 1"]);
}

#[test]
fn every_unsupported_function_is_refused_saying_why_and_leaves_nothing_broken() {
    let _g = shared();
    let api = api();
    let theta = api.md.vr("theta");
    for kind in [Kind::Cs, Kind::Me] {
        let i = Inst3::new(kind);
        // Sentinels: nothing may be written through the pointers these calls get.
        let mut f = [7.5f64; 4];
        let mut u = [7u64; 4];
        let mut q = [7 as c_int; 4];
        let mut b = [7u8; 4];
        let vrs = [theta, 0];
        type Call<'a> = (&'static str, &'static str, Box<dyn Fn(I) -> St + 'a>);
        let (fp, up, qp, bp) = (
            f.as_mut_ptr(),
            u.as_mut_ptr(),
            q.as_mut_ptr(),
            b.as_mut_ptr(),
        );
        let v = vrs.as_ptr();
        // SAFETY (each closure): valid buffers of at least the counts passed.
        let calls: Vec<Call> = vec![
            (
                "fmi3EnterConfigurationMode",
                "no structural parameters, hence no configuration mode",
                Box::new(move |c| unsafe { (api.enter_configuration_mode)(c) }),
            ),
            (
                "fmi3ExitConfigurationMode",
                "no structural parameters",
                Box::new(move |c| unsafe { (api.exit_configuration_mode)(c) }),
            ),
            (
                "fmi3GetClock",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.get_clock)(c, v, 2, bp) }),
            ),
            (
                "fmi3SetClock",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.set_clock)(c, v, 2, bp) }),
            ),
            (
                "fmi3GetIntervalDecimal",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.get_interval_decimal)(c, v, 2, fp, qp) }),
            ),
            (
                "fmi3GetIntervalFraction",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.get_interval_fraction)(c, v, 2, up, up, qp) }),
            ),
            (
                "fmi3GetShiftDecimal",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.get_shift_decimal)(c, v, 2, fp) }),
            ),
            (
                "fmi3GetShiftFraction",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.get_shift_fraction)(c, v, 2, up, up) }),
            ),
            (
                "fmi3SetIntervalDecimal",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.set_interval_decimal)(c, v, 2, fp) }),
            ),
            (
                "fmi3SetIntervalFraction",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.set_interval_fraction)(c, v, 2, up, up) }),
            ),
            (
                "fmi3SetShiftDecimal",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.set_shift_decimal)(c, v, 2, fp) }),
            ),
            (
                "fmi3SetShiftFraction",
                "the FMU has no clocks",
                Box::new(move |c| unsafe { (api.set_shift_fraction)(c, v, 2, up, up) }),
            ),
            (
                "fmi3EvaluateDiscreteStates",
                "no discrete states to evaluate (providesEvaluateDiscreteStates = false)",
                Box::new(move |c| unsafe { (api.evaluate_discrete_states)(c) }),
            ),
        ];
        let mut calls = calls;
        let ord = [1i32, 1];
        let o = ord.as_ptr();
        if kind == Kind::Cs {
            calls.push((
                "fmi3EnterStepMode",
                "no event mode (hasEventMode = false): fmi3ExitInitializationMode enters Step Mode",
                Box::new(move |c| unsafe { (api.enter_step_mode)(c) }),
            ));
            calls.push((
                "fmi3GetOutputDerivatives",
                "no output derivatives (maxOutputDerivativeOrder = 0)",
                Box::new(move |c| unsafe { (api.get_output_derivatives)(c, v, 1, o, fp, 1) }),
            ));
            calls.push((
                "fmi3ActivateModelPartition",
                "not a Scheduled Execution FMU: it has no model partitions",
                Box::new(move |c| unsafe { (api.activate_model_partition)(c, 0, 0.0) }),
            ));
            // Model Exchange's event functions in Co-Simulation (no event mode).
            calls.push((
                "fmi3EnterEventMode",
                "not available in a CoSimulation instance (state StepMode)",
                Box::new(move |c| unsafe { (api.enter_event_mode)(c) }),
            ));
            calls.push((
                "fmi3UpdateDiscreteStates",
                "not available in a CoSimulation instance",
                Box::new(move |c| unsafe {
                    (api.update_discrete_states)(c, bp, bp, bp, bp, bp, fp)
                }),
            ));
        } else {
            calls.push((
                "fmi3EnterStepMode",
                "not available in a ModelExchange instance (state EventMode)",
                Box::new(move |c| unsafe { (api.enter_step_mode)(c) }),
            ));
            calls.push((
                "fmi3DoStep",
                "not available in a ModelExchange instance",
                Box::new(move |c| unsafe { (api.do_step)(c, 0.0, 1e-3, 0, bp, bp, bp, fp) }),
            ));
        }
        for (func, why, call) in &calls {
            i.init();
            let s = call(i.c);
            refused_then_normal(&i, s, func, &[why]);
        }
        assert!(
            f == [7.5; 4] && u == [7; 4] && q == [7; 4] && b == [7; 4],
            "nothing written"
        );
        assert!(calls.len() >= 15);
    }
}

#[test]
fn fmu_states_freed_foreign_or_garbled_are_refused_and_a_serialized_one_rolls_back_exactly() {
    let _g = shared();
    let api = api();
    let cs = Inst3::new(Kind::Cs);
    let me = Inst3::new(Kind::Me);
    me.init();
    cs.init();
    const SETS: &str = "fmi3SetFMUState";
    // A Model Exchange state in a Co-Simulation instance.
    let mut s: FS = null_mut();
    assert_eq!(me.get_state(&mut s), OK);
    let got = cs.set_state(s);
    refused_then_normal(
        &cs,
        got,
        SETS,
        &["FMU state saved in state EventMode, not one of a CoSimulation instance"],
    );
    // Freed: the slot is set to NULL, freeing NULL is fine, the stale pointer is refused.
    let mut stale = s;
    assert_eq!(me.free_state(&mut s), OK);
    assert!(s.is_null());
    assert_eq!(me.free_state(&mut s), OK, "freeing NULL is fine");
    let got = cs.set_state(stale);
    refused_then_normal(&cs, got, SETS, &["not a live FMU state"]);
    let got = cs.free_state(&mut stale);
    refused_then_normal(&cs, got, "fmi3FreeFMUState", &["not a live FMU state"]);
    let got = cs.set_state(null_mut());
    refused_then_normal(&cs, got, SETS, &["FMUstate is NULL"]);
    let mut junk = [0u64; 16];
    let got = cs.set_state(junk.as_mut_ptr() as FS);
    refused_then_normal(&cs, got, SETS, &["not a live FMU state"]);
    assert!(junk.iter().all(|&w| w == 0));
    // Another FMU's state: the servo's, from another library (not one of this library's
    // states) and from this one (the same library serves the servo's token).
    let servo_other = Inst3::of(api_of("Servo"), Kind::Cs);
    let mut ss: FS = null_mut();
    assert_eq!(servo_other.get_state(&mut ss), OK);
    let got = cs.set_state(ss);
    refused_then_normal(&cs, got, SETS, &["not a live FMU state"]);
    assert_eq!(servo_other.free_state(&mut ss), OK);
    let servo_here = Inst3::with(
        api,
        &Args {
            token: Some(api_of("Servo").md.token.clone()),
            ..Args::valid(api, Kind::Cs)
        },
    )
    .unwrap();
    assert_eq!(servo_here.get_state(&mut ss), OK);
    let got = cs.set_state(ss);
    refused_then_normal(
        &cs,
        got,
        SETS,
        &["FMU state of another FMU (GUID {152df9f8"],
    );
    assert_eq!(servo_here.free_state(&mut ss), OK);

    // Serialized round trip: a state saved mid-run, serialized, deserialized (here and in a
    // fresh instance) and restored, gives the same trajectory to the bit.
    cs.init();
    assert_eq!(cs.set1("tau_A", 0.03), OK);
    let steps = |i: &Inst3, k0: usize| -> Vec<f64> {
        let mut out = Vec::new();
        for k in k0..k0 + 10 {
            assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK);
            out.extend(
                i.get(&[i.vr("theta"), i.vr("omega"), i.vr("x_joint")])
                    .unwrap(),
            );
        }
        out
    };
    steps(&cs, 0);
    let mut good: FS = null_mut();
    assert_eq!(cs.get_state(&mut good), OK);
    let reference = steps(&cs, 10);
    let bytes = cs.serialize(good).unwrap();
    let mut back: FS = null_mut();
    assert_eq!(cs.deserialize(&bytes, &mut back), OK);
    assert_eq!(cs.set_state(back), OK);
    assert_eq!(steps(&cs, 10), reference, "restored here");
    let fresh = Inst3::new(Kind::Cs);
    fresh.init();
    let mut there: FS = null_mut();
    assert_eq!(fresh.deserialize(&bytes, &mut there), OK);
    assert_eq!(fresh.set_state(there), OK);
    assert_eq!(steps(&fresh, 10), reference, "restored in another instance");
    // Deserializing into a slot that holds a state overwrites it.
    assert_eq!(fresh.deserialize(&bytes, &mut there), OK);
    assert_eq!(fresh.free_state(&mut there), OK);
    assert_eq!(cs.free_state(&mut back), OK);
    // SAFETY: buffers of the sizes passed, NULL where the refusal is the point.
    unsafe {
        let n = bytes.len();
        let mut b = vec![0u8; n];
        let got = (api.serialize_fmu_state)(cs.c, good, b.as_mut_ptr(), n - 1);
        refused(
            &cs,
            got,
            "fmi3SerializeFMUState",
            &["smaller than the serialized state"],
        );
        assert!(b.iter().all(|&x| x == 0), "nothing written");
        assert_eq!(cs.set_state(good), OK, "the way back from Error");
        let got = (api.serialize_fmu_state)(cs.c, good, null_mut(), n);
        refused(
            &cs,
            got,
            "fmi3SerializeFMUState",
            &["serializedState is NULL"],
        );
        assert_eq!(cs.set_state(good), OK);
        let got = (api.serialized_fmu_state_size)(cs.c, good, null_mut());
        refused(&cs, got, "fmi3SerializedFMUStateSize", &["size is NULL"]);
        assert_eq!(cs.set_state(good), OK);
        let mut out: FS = null_mut();
        let got = (api.deserialize_fmu_state)(cs.c, null(), n, &mut out);
        refused(
            &cs,
            got,
            "fmi3DeserializeFMUState",
            &["serializedState is NULL"],
        );
        assert_eq!(cs.set_state(good), OK);
    }
    let mut out: FS = null_mut();
    let mut de = |b: &[u8], why: &str| {
        let got = cs.deserialize(b, &mut out);
        refused(&cs, got, "fmi3DeserializeFMUState", &[why]);
        assert!(out.is_null());
        assert_eq!(cs.set_state(good), OK);
    };
    de(b"garbage garbage garbage", "bad magic");
    de(&[], "bad magic");
    de(&bytes[..bytes.len() / 2], "truncated");
    de(&[bytes.as_slice(), &[0]].concat(), "trailing bytes");
    // The envelope: magic, the GUID (its length, 38 characters), the state-machine state,
    // the length of the fin's bytes; then the fin's: its layout (the number of parameters),
    // two parameter sets, two flags, the time.
    let header = 8 + 8 + 38 + 1 + 8;
    assert_eq!(bytes[8], 38, "the GUID's length");
    let mut other = bytes.clone();
    other[8 + 8 + 5] ^= 1;
    de(&other, "serialized FMU state of another FMU");
    let mut nan = bytes.clone();
    let np = lamfin::model::REAL_PARAMS.len();
    let at = header + 8 + 2 * (8 * np + 1) + 2;
    nan[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    de(&nan, "t = NaN is not finite");
    let mut neg = bytes.clone();
    neg[header + 8..header + 16].copy_from_slice(&(-1.0f64).to_le_bytes());
    de(&neg, "must be positive");
    let mut mode = bytes.clone();
    mode[8 + 8 + 38] = 200;
    de(&mode, "bad state-machine state");
    // After all that, the state restores the trajectory still.
    assert_eq!(cs.set_state(good), OK);
    assert_eq!(steps(&cs, 10), reference);
    assert_eq!(cs.free_state(&mut good), OK);
    runs_normally(&cs);
}

#[test]
fn after_an_error_values_stay_finite_and_the_saved_state_leads_back() {
    let _g = shared();
    let i = Inst3::new(Kind::Cs);
    i.init();
    assert_eq!(i.set1("tau_A", 0.03), OK);
    assert_eq!(i.step(0.0, 1e-3), OK);
    let mut before: FS = null_mut();
    assert_eq!(i.get_state(&mut before), OK);
    assert_eq!(i.step(1e-3, 1e-3), OK);
    let reference = i.get(&[i.vr("theta"), i.vr("omega")]).unwrap();
    assert_eq!(i.set_state(before), OK);
    let s = i.step(0.5, 1e-3);
    refused(&i, s, "fmi3DoStep", &["differs from the FMU's time 0.001"]);
    // In Error: a second step is refused naming the first error; values stay readable.
    let s = i.step(1e-3, 1e-3);
    refused(
        &i,
        s,
        "fmi3DoStep",
        &[
            "not allowed in state Error",
            "since \"fmi3DoStep: currentCommunicationPoint 0.5",
        ],
    );
    let all: Vec<Vr> = i
        .md()
        .vars
        .iter()
        .filter(|v| v.ty == "Float64" && v.vr != TIME_VR + 1)
        .map(|v| v.vr)
        .collect();
    let values = i.get(&all).expect("diagnostic values in Error");
    assert!(values.iter().all(|v| v.is_finite()));
    // fmi3SetFMUState leads back to Step Mode, and the step runs as it did.
    assert_eq!(i.set_state(before), OK);
    assert_eq!(i.step(1e-3, 1e-3), OK);
    assert_eq!(i.get(&[i.vr("theta"), i.vr("omega")]).unwrap(), reference);
    assert_eq!(i.free_state(&mut before), OK);
    // A simulation that cannot go on: an error with time and cause, never NaN.
    let j = Inst3::new(Kind::Cs);
    j.init();
    assert_eq!(j.set1("dt_internal", 0.05), OK);
    assert_eq!(j.set1("tau_A", 0.05), OK);
    let mut t = 0.0;
    let mut st = OK;
    for _ in 0..50 {
        let (s, last, _) = j.step_full(t, 0.05);
        st = s;
        if s != OK {
            assert_eq!(last, t, "lastSuccessfulTime: the start of the failed step");
            break;
        }
        t += 0.05;
    }
    refused(
        &j,
        st,
        "fmi3DoStep",
        &["the simulation cannot go on", "at t = ", "closure residual"],
    );
    assert!(j.get(&all).unwrap().iter().all(|v| v.is_finite()));
    runs_normally(&j);
    // Model Exchange: a state vector torn off the closed loop evaluates (finite), and
    // accepting it is refused with the cause.
    let me = Inst3::new(Kind::Me);
    me.init_ct();
    let mut x = me.states().unwrap();
    x[5] += 0.5;
    assert_eq!(me.set_states(&x), OK);
    assert!(me.derivatives().unwrap().iter().all(|v| v.is_finite()));
    let s = me.completed_step().unwrap_err();
    refused(
        &me,
        s,
        "fmi3CompletedIntegratorStep",
        &["at t = 0", "closure"],
    );
    assert!(me.get1("tau_p").is_ok_and(f64::is_finite));
    runs_normally(&me);
}

#[test]
fn an_fmi2_state_of_the_same_library_is_the_same_model_state() {
    // The library keeps one registry of FMU states for both versions, and a state names its
    // FMU by the GUID, which is the FMI 3.0 instantiation token: an FMU state of an FMI 2.0
    // component of the same library is a state of the same FMU, and restores exactly.
    let _g = shared();
    let api = api();
    let uri = fmu_common::file_uri(&api.resources_dir);
    let (c2, _cb, _logs) = fmi2_component(api.lib, &api.token, &uri);
    type Setup = unsafe extern "C" fn(C2, c_int, f64, f64, c_int, f64) -> c_int;
    type GetState = unsafe extern "C" fn(C2, *mut FS) -> c_int;
    let mut s2: FS = null_mut();
    // SAFETY: the library's FMI 2.0 functions on its live component.
    unsafe {
        let setup = api.lib.get::<Setup>(b"fmi2SetupExperiment\0").unwrap();
        assert_eq!(setup(c2, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2_call(api.lib, "fmi2EnterInitializationMode", c2), OK);
        assert_eq!(fmi2_call(api.lib, "fmi2ExitInitializationMode", c2), OK);
        let get = api.lib.get::<GetState>(b"fmi2GetFMUstate\0").unwrap();
        assert_eq!(get(c2, &mut s2), OK);
    }
    let i = Inst3::new(Kind::Cs);
    i.init();
    assert_eq!(i.set1("tau_A", 0.02), OK);
    for k in 0..5 {
        assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK);
    }
    assert_eq!(i.set_state(s2), OK);
    assert_eq!(
        i.get1("theta"),
        Ok(std::f64::consts::FRAC_PI_2),
        "back at the start"
    );
    // And the FMI 3.0 function frees it.
    assert_eq!(i.free_state(&mut s2), OK);
    assert!(s2.is_null());
    // SAFETY: the library's fmi2FreeInstance on its live component.
    unsafe {
        let f = api
            .lib
            .get::<unsafe extern "C" fn(C2)>(b"fmi2FreeInstance\0")
            .unwrap();
        f(c2);
    }
}

#[test]
fn seeds_and_sensitivities_of_the_wrong_length_or_kind_are_refused() {
    let _g = shared();
    let api = api();
    let i = Inst3::new(Kind::Me);
    let md = i.md();
    let (q, dq, x_joint) = (md.vr("q"), md.vr("der(q)"), md.vr("x_joint"));
    let (theta, tau) = (md.vr("theta"), md.vr("tau_A"));
    let mut sens = vec![0.0; 200];
    let seed = vec![1.0; 200];
    type F = unsafe extern "C" fn(
        I,
        *const Vr,
        usize,
        *const Vr,
        usize,
        *const f64,
        usize,
        *mut f64,
        usize,
    ) -> St;
    for (name, f) in [
        (
            "fmi3GetDirectionalDerivative",
            api.get_directional_derivative as F,
        ),
        ("fmi3GetAdjointDerivative", api.get_adjoint_derivative as F),
    ] {
        let directional = name == "fmi3GetDirectionalDerivative";
        // Unknowns der(q) and x_joint (82 values), knowns q and tau_A (42 values).
        let (u, k) = ([dq, x_joint], [q, tau]);
        let (n_seed, n_sens) = if directional { (42, 82) } else { (82, 42) };
        i.init_ct();
        // SAFETY: arrays at least as long as every count passed (or NULL, to be refused).
        unsafe {
            assert_eq!(
                f(
                    i.c,
                    u.as_ptr(),
                    2,
                    k.as_ptr(),
                    2,
                    seed.as_ptr(),
                    n_seed,
                    sens.as_mut_ptr(),
                    n_sens
                ),
                OK
            );
            assert!(sens[..n_sens].iter().all(|v| v.is_finite()));
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                2,
                seed.as_ptr(),
                n_seed - 1,
                sens.as_mut_ptr(),
                n_sens,
            );
            refused_then_normal(
                &i,
                s,
                name,
                &[&format!(
                    "nSeed = {}, but the value references hold {n_seed} values",
                    n_seed - 1
                )],
            );
            i.init_ct();
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                2,
                seed.as_ptr(),
                n_seed,
                sens.as_mut_ptr(),
                n_sens + 1,
            );
            refused_then_normal(
                &i,
                s,
                name,
                &[&format!(
                    "nSensitivity = {}, but the value references hold {n_sens} values",
                    n_sens + 1
                )],
            );
            // The seed and sensitivity of the other function's lengths (swapped).
            i.init_ct();
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                2,
                seed.as_ptr(),
                n_sens,
                sens.as_mut_ptr(),
                n_seed,
            );
            refused_then_normal(&i, s, name, &["nSeed"]);
            i.init_ct();
            let s = f(
                i.c,
                null(),
                2,
                k.as_ptr(),
                2,
                seed.as_ptr(),
                n_seed,
                sens.as_mut_ptr(),
                n_sens,
            );
            refused_then_normal(&i, s, name, &["unknowns is NULL (n = 2)"]);
            i.init_ct();
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                null(),
                2,
                seed.as_ptr(),
                n_seed,
                sens.as_mut_ptr(),
                n_sens,
            );
            refused_then_normal(&i, s, name, &["knowns is NULL (n = 2)"]);
            i.init_ct();
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                2,
                null(),
                n_seed,
                sens.as_mut_ptr(),
                n_sens,
            );
            refused_then_normal(&i, s, name, &["seed is NULL"]);
            i.init_ct();
            let s = f(
                i.c,
                u.as_ptr(),
                2,
                k.as_ptr(),
                2,
                seed.as_ptr(),
                n_seed,
                null_mut(),
                n_sens,
            );
            refused_then_normal(&i, s, name, &["sensitivity is NULL"]);
            // What is neither an unknown nor a known.
            for (uu, kk, why) in [
                (tau, theta, "unknown tau_A is neither an output nor a state derivative"),
                (md.vr("EI"), theta, "unknown EI is neither an output nor a state derivative"),
                (dq, x_joint, "known x_joint[1] is neither a state nor an input"),
                (TIME_VR, theta, "time (value reference 1073741824) is not an output or a state derivative"),
                (TIME_VR + 1, theta, "contact_depth (value reference 1073741825) is not an output or a state derivative"),
                (dq, TIME_VR + 1, "contact_depth (value reference 1073741825) is not a state or an input"),
                (dq, 99_999, "unknown value reference 99999"),
                (md.vr("integrator"), theta, "(integrator) is not of type Float64"),
            ] {
                i.init_ct();
                let nu = md.count(&[uu]);
                let nk = md.count(&[kk]);
                let (ns, nv) = if directional { (nk, nu) } else { (nu, nk) };
                let s = f(i.c, &uu, 1, &kk, 1, seed.as_ptr(), ns, sens.as_mut_ptr(), nv);
                refused_then_normal(&i, s, name, &[why]);
            }
        }
    }
    // Variable dependencies: of what has none, with a wrong count, NULL arrays.
    let dep = |vr: Vr| i.dependencies(vr);
    for (vr, why) in [
        (
            md.vr("EI"),
            "EI (value reference 6) is neither an output nor a state derivative",
        ),
        (
            tau,
            "tau_A (value reference 26) is neither an output nor a state derivative",
        ),
        (TIME_VR, "time (value reference 1073741824) is neither"),
        (99_999, "unknown value reference 99999"),
    ] {
        let s = dep(vr).unwrap_err();
        refused_then_normal(&i, s, "fmi3GetNumberOfVariableDependencies", &[why]);
    }
    let n = dep(dq).unwrap().len();
    let (mut a, mut b, mut e, mut k) = (
        vec![0usize; n + 1],
        vec![0u32; n + 1],
        vec![0usize; n + 1],
        vec![0 as c_int; n + 1],
    );
    // SAFETY: arrays of n + 1 entries (or NULL, to be refused).
    unsafe {
        for wrong in [0, n - 1, n + 1] {
            let s = (api.get_variable_dependencies)(
                i.c,
                dq,
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                e.as_mut_ptr(),
                k.as_mut_ptr(),
                wrong,
            );
            refused_then_normal(
                &i,
                s,
                "fmi3GetVariableDependencies",
                &[&format!(
                    "nDependencies = {wrong}, but the variable has {n}"
                )],
            );
        }
        let s = (api.get_variable_dependencies)(
            i.c,
            dq,
            a.as_mut_ptr(),
            null_mut(),
            e.as_mut_ptr(),
            k.as_mut_ptr(),
            n,
        );
        refused_then_normal(
            &i,
            s,
            "fmi3GetVariableDependencies",
            &["independents is NULL"],
        );
        let s = (api.get_number_of_variable_dependencies)(i.c, dq, null_mut());
        refused_then_normal(
            &i,
            s,
            "fmi3GetNumberOfVariableDependencies",
            &["nDependencies is NULL"],
        );
    }
}

#[test]
fn eight_instances_on_eight_threads_match_the_serial_runs_bit_for_bit() {
    let _g = shared();
    fn run(k: usize) -> Vec<f64> {
        let i = Inst3::new(Kind::Cs);
        assert_eq!(i.enter_init(), OK);
        let ei = lamfin::model::params::PROTOTYPE_EI_GFCM2
            * 10f64.powf(k as f64 * 2.0 / 7.0)
            * 9.80665e-7;
        assert_eq!(i.set1("EI", ei), OK);
        assert_eq!(i.exit_init(), OK);
        let vrs = [
            i.vr("theta"),
            i.vr("omega"),
            i.vr("x_joint"),
            i.vr("f_contact"),
        ];
        let mut out = Vec::new();
        for s in 0..60 {
            let tau = if (s / 15) % 2 == 0 { 0.03 } else { -0.03 };
            assert_eq!(i.set1("tau_A", tau), OK);
            assert_eq!(i.step(s as f64 * 1e-3, 1e-3), OK);
            out.extend(i.get(&vrs).unwrap());
        }
        out
    }
    let serial: Vec<Vec<f64>> = (0..8).map(run).collect();
    let threads: Vec<_> = (0..8).map(|k| std::thread::spawn(move || run(k))).collect();
    let parallel: Vec<Vec<f64>> = threads.into_iter().map(|t| t.join().unwrap()).collect();
    for k in 0..8 {
        let same = serial[k]
            .iter()
            .zip(&parallel[k])
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "film {k} differs between serial and threaded runs");
    }
    for k in 1..8 {
        assert_ne!(serial[0], serial[k], "the films differ");
    }
}

#[test]
fn in_instantiated_only_start_values_are_read() {
    let _g = shared();
    let i = Inst3::new(Kind::Cs);
    let md = i.md();
    let start = |name: &str| -> f64 { md.var(name).start.as_deref().unwrap().parse().unwrap() };
    // Parameters and inputs: their start values (as the description states them), or what
    // was set; the enumeration through fmi3GetInt64.
    assert_eq!(i.get1("EI"), Ok(start("EI")));
    assert_eq!(i.get1("tau_A"), Ok(0.0));
    assert_eq!(i.set1("EI", 31.4 * 9.80665e-7), OK);
    assert_eq!(
        i.get(&[i.vr("EI"), i.vr("swim_speed")]),
        Ok(vec![31.4 * 9.80665e-7, 0.0])
    );
    assert_eq!(i.get_int(&[i.vr("integrator")]), Ok(vec![1]));
    assert!(i.take_errors().is_empty());
    // What the model computes has no value yet: refused, naming it.
    for (vrs, name) in [
        (vec![i.vr("theta")], "theta"),
        (vec![i.vr("EI"), i.vr("x_joint")], "x_joint[1]"),
        (vec![TIME_VR], "time"),
        (vec![TIME_VR + 1], "contact_depth"),
    ] {
        let s = i.get(&vrs).unwrap_err();
        refused_then_normal(
            &i,
            s,
            "fmi3GetFloat64",
            &[&format!("{name} has no value before initialization")],
        );
    }
}
