//! Misuse of the built FMU through its C API, as a careless or hostile importer would: bad
//! instantiation arguments, NULL / freed / foreign pointers, NULL arrays with counts, unknown
//! and wrong-type value references, values that are not finite or out of range, bad steps,
//! blow-ups, FMU states from elsewhere. Every attempt must come back as a status with a logged
//! message (or a NULL instance with one), never a crash, a hang or a non-finite number; and the
//! instance must stay usable where the standard allows. Also: 8 instances on 8 threads give
//! the serial runs' numbers bit for bit.

mod child;
mod fmu_common;

use fmu_common::*;
use std::ffi::{c_char, c_int, c_void, CString};
use std::sync::{Arc, RwLock};

/// Tests in this binary run in parallel; the one that reuses a freed instance's address takes
/// this exclusively, so the allocator cannot hand that address to another test's instance.
static EXCLUSIVE: RwLock<()> = RwLock::new(());

fn shared() -> std::sync::RwLockReadGuard<'static, ()> {
    EXCLUSIVE.read().unwrap_or_else(|p| p.into_inner())
}

/// Asserts that `got` is `want` and that the last logged error contains every piece.
fn refused(i: &Inst, got: St, pieces: &[&str]) {
    assert_eq!(got, ERROR, "expected fmi2Error for {pieces:?}");
    let m = i.last_error().expect("a logged error");
    for p in pieces {
        assert!(m.contains(p), "{m:?} lacks {p:?}");
    }
    eprintln!("refused: {m}");
}

/// fmi2Instantiate with the given arguments (None: the valid default); the instance (freed at
/// once) or the messages logged.
fn instantiate(
    kind: c_int,
    name: Option<&str>,
    guid: Option<&str>,
    resources: Option<&str>,
    with_logger: bool,
    with_functions: bool,
) -> Result<(), Vec<String>> {
    let api = api();
    let logs = Arc::new(Logs::default());
    let callbacks = Callbacks {
        logger: if with_logger { Some(collect) } else { None },
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: Arc::as_ptr(&logs) as *mut c_void,
    };
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    let res = resources.map(|r| CString::new(r).unwrap());
    let p = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
    // SAFETY: valid (or NULL) strings; callbacks alive for the call and the instance.
    let c = unsafe {
        (api.instantiate)(
            p(&name),
            kind,
            if guid.is_none() {
                api.guid.as_ptr()
            } else {
                p(&guid)
            },
            p(&res),
            if with_functions {
                &callbacks
            } else {
                std::ptr::null()
            },
            0,
            0,
        )
    };
    if c.is_null() {
        let m: Vec<String> = logs
            .lock()
            .unwrap()
            .iter()
            .map(|l| l.message.clone())
            .collect();
        eprintln!("instantiation refused: {m:?}");
        Err(m)
    } else {
        // SAFETY: a live instance, freed once.
        unsafe { (api.free_instance)(c) };
        Ok(())
    }
}

#[test]
fn instantiation_refuses_bad_arguments_with_a_message() {
    if let Some(stderr) =
        child::standard_error_of("instantiation_refuses_bad_arguments_with_a_message")
    {
        // The two instantiations without a logger: their refusals, and nothing else.
        let lines = child::complaints(&stderr);
        assert_eq!(
            lines,
            [
                "fmi2Instantiate: functions->logger is NULL: FMI 2.0 requires a logger callback",
                "fmi2Instantiate: functions (fmi2CallbackFunctions) is NULL"
            ],
            "{stderr}"
        );
        return;
    }
    let _g = shared();
    let name = Some("x");
    let has = |r: Result<(), Vec<String>>, piece: &str| {
        let m = r.expect_err("refused");
        assert!(
            m.iter()
                .any(|m| m.starts_with("fmi2Instantiate") && m.contains(piece)),
            "{m:?} lacks {piece}"
        );
    };
    has(
        instantiate(CS, name, Some("{not-this-one}"), None, true, true),
        "fmuGUID {not-this-one} is the GUID of no FMU of this binary",
    );
    has(
        instantiate(7, name, None, None, true, true),
        "fmuType 7 is neither",
    );
    has(
        instantiate(CS, None, None, None, true, true),
        "instanceName is NULL",
    );
    has(
        instantiate(ME, Some(""), None, None, true, true),
        "instanceName is empty",
    );
    for uri in ["http://example.org/resources", "resources/", "C:\\temp"] {
        has(
            instantiate(CS, name, None, Some(uri), true, true),
            "is not a file URI",
        );
    }
    // No logger, no callbacks: refused (the message goes to standard error).
    assert_eq!(
        instantiate(CS, name, None, None, false, true),
        Err(Vec::new())
    );
    assert_eq!(
        instantiate(ME, name, None, None, false, false),
        Err(Vec::new())
    );
    // A file URI of a missing directory is only a warning: the model needs no resources.
    assert_eq!(
        instantiate(
            CS,
            name,
            None,
            Some("file:///nonexistent/lamfin"),
            true,
            true
        ),
        Ok(())
    );
}

#[test]
fn null_freed_and_foreign_instances_are_refused_without_a_crash() {
    let name = "null_freed_and_foreign_instances_are_refused_without_a_crash";
    if let Some(stderr) = child::standard_error_of(name) {
        // No instance to log through: every refusal is a line on standard error, naming the
        // call and the pointer (six calls on five pointers; freeing NULL is no refusal).
        let lines = child::complaints(&stderr);
        assert_eq!(lines.len(), 6 * 5 + 4, "{stderr}");
        let not_live = "is NULL or not a live instance of this FMU (freed?)";
        assert_eq!(lines.iter().filter(|l| l.contains(not_live)).count(), 30);
        let twice = "is not a live instance of this FMU (freed twice?)";
        assert_eq!(lines.iter().filter(|l| l.contains(twice)).count(), 4);
        assert!(lines
            .iter()
            .any(|l| l.starts_with("fmi2DoStep: the instance 0x1 ")));
        return;
    }
    let _g = EXCLUSIVE.write().unwrap_or_else(|p| p.into_inner());
    let api = api();
    let mut junk = [0u64; 64];
    let foreign = junk.as_mut_ptr() as C;
    let freed = {
        let i = Inst::new(CS, false);
        i.c
    }; // dropped: freed
    for c in [
        std::ptr::null_mut(),
        foreign,
        freed,
        1 as C,
        usize::MAX as C,
    ] {
        let mut x = [0.0; 64];
        let vr = 0u32;
        // SAFETY: the FMU must refuse `c` before touching anything.
        unsafe {
            assert_eq!((api.enter_init)(c), ERROR);
            assert_eq!((api.get_real)(c, &vr, 1, x.as_mut_ptr()), ERROR);
            assert_eq!((api.do_step)(c, 0.0, 1e-3, 0), ERROR);
            assert_eq!((api.get_derivatives)(c, x.as_mut_ptr(), 1), ERROR);
            assert_eq!((api.reset)(c), ERROR);
            assert_eq!((api.set_debug_logging)(c, 1, 0, std::ptr::null()), ERROR);
            // Freeing NULL is fine; freeing a freed or foreign pointer is refused, not done.
            (api.free_instance)(c);
        }
    }
    assert!(junk.iter().all(|&w| w == 0), "a foreign block was written");
}

#[test]
fn null_arrays_sizes_and_value_references_are_refused_by_name() {
    let _g = shared();
    let api = api();
    let i = Inst::new(CS, false);
    i.init();
    let theta = i.vr("theta");
    let integrator = i.vr("integrator");
    let mut x = [0.0; 4];
    let mut n = [0 as c_int; 4];
    // SAFETY: NULL arrays with non-zero counts, to be refused before any read.
    unsafe {
        refused(
            &i,
            (api.get_real)(i.c, std::ptr::null(), 3, x.as_mut_ptr()),
            &["fmi2GetReal", "vr is NULL (n = 3)"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_real)(i.c, &theta, 1, std::ptr::null_mut()),
            &["fmi2GetReal", "value is NULL"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.set_real)(i.c, &theta, 1, std::ptr::null()),
            &["fmi2SetReal", "value is NULL"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_integer)(i.c, std::ptr::null(), 1, n.as_mut_ptr()),
            &["fmi2GetInteger", "vr is NULL"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_real)(i.c, &99_999, 1, x.as_mut_ptr()),
            &["unknown value reference 99999"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.set_real)(i.c, &u32::MAX, 1, &1.0),
            &["unknown value reference 4294967295"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_integer)(i.c, &theta, 1, n.as_mut_ptr()),
            &["theta", "not of type Enumeration"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_real)(i.c, &integrator, 1, x.as_mut_ptr()),
            &["integrator", "not of type Real"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.get_boolean)(i.c, &theta, 1, n.as_mut_ptr()),
            &["no Boolean variables"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        let s = CString::new("x").unwrap();
        refused(
            &i,
            (api.set_string)(i.c, &theta, 1, &s.as_ptr()),
            &["fmi2SetString", "no String variables"],
        );
        assert_eq!(i.reset(), OK);
        i.init();
        refused(
            &i,
            (api.set_integer)(i.c, &integrator, 1, &9),
            &["integrator = 9"],
        );
        assert_eq!(i.reset(), OK);
        refused(
            &i,
            (api.set_debug_logging)(i.c, 1, 2, std::ptr::null()),
            &["categories is NULL"],
        );
    }
    let me = Inst::new(ME, false);
    me.init();
    assert_eq!(me.new_discrete_states(), OK);
    assert_eq!(me.enter_ct(), OK);
    let nx = me.t.n_states();
    let mut dx = vec![0.0; nx];
    // SAFETY: NULL arrays and wrong counts, to be refused.
    unsafe {
        refused(
            &me,
            (api.get_derivatives)(me.c, std::ptr::null_mut(), nx),
            &["fmi2GetDerivatives", "derivatives is NULL"],
        );
        assert_eq!(me.reset(), OK);
        me.init();
        refused(
            &me,
            (api.get_derivatives)(me.c, dx.as_mut_ptr(), nx - 1),
            &[&format!("nx = {}, the FMU has {nx}", nx - 1)],
        );
        assert_eq!(me.reset(), OK);
        me.init();
        refused(
            &me,
            (api.new_discrete_states)(me.c, std::ptr::null_mut()),
            &["eventInfo is NULL"],
        );
        assert_eq!(me.reset(), OK);
        me.init();
        assert_eq!(me.new_discrete_states(), OK);
        assert_eq!(me.enter_ct(), OK);
        refused(
            &me,
            (api.set_states)(me.c, std::ptr::null(), nx),
            &["fmi2SetContinuousStates", "x is NULL"],
        );
        assert_eq!(me.reset(), OK);
        me.init();
        let mut out = 0.0;
        refused(
            &me,
            (api.directional)(
                me.c,
                &me.t.derivative_vr[1],
                1,
                std::ptr::null(),
                1,
                &1.0,
                &mut out,
            ),
            &["vKnown_ref is NULL"],
        );
    }
}

#[test]
fn what_may_not_be_set_now_is_refused_by_name_and_state() {
    let _g = shared();
    let cs = Inst::new(CS, false);
    cs.init();
    refused(&cs, cs.set1("theta", 1.0), &["theta", "cannot be set"]);
    assert_eq!(cs.reset(), OK);
    cs.init();
    refused(
        &cs,
        cs.set1("base_half_width", 0.02),
        &["base_half_width", "Fixed", "StepComplete"],
    );
    assert_eq!(cs.reset(), OK);
    cs.init();
    assert_eq!(
        cs.set1("EI", 31.4 * 9.80665e-7),
        OK,
        "tunable while stepping"
    );
    assert_eq!(cs.terminate(), OK);
    refused(&cs, cs.set1("tau_A", 0.0), &["fmi2SetReal", "Terminated"]);

    let me = Inst::new(ME, false);
    me.init();
    assert_eq!(me.new_discrete_states(), OK);
    assert_eq!(me.enter_ct(), OK);
    refused(
        &me,
        me.set1("EI", 1e-5),
        &["EI", "cannot be set in state ContinuousTimeMode"],
    );
    assert_eq!(me.reset(), OK);
    me.init();
    refused(
        &me,
        me.set1("link_length", 0.004),
        &["link_length", "Fixed", "EventMode"],
    );
}

#[test]
fn non_finite_and_out_of_range_values_are_refused_with_the_reason() {
    let _g = shared();
    let i = Inst::new(CS, false);
    for (name, v, why) in [
        ("tau_A", f64::NAN, "tau_A = NaN is not finite"),
        ("tau_A", f64::INFINITY, "tau_A = inf is not finite"),
        ("swim_speed", f64::NAN, "swim_speed = NaN is not finite"),
        (
            "swim_speed",
            f64::NEG_INFINITY,
            "swim_speed = -inf is not finite",
        ),
        ("EI", f64::NAN, "must be finite"),
        ("fluid_density", f64::NEG_INFINITY, "must be finite"),
        ("theta_start", f64::NAN, "must be finite"),
        ("EI", -1.0, "must be positive"),
        ("contact_stiffness", -300.0, "must be positive"),
        ("link_length", 0.0, "must be positive"),
        ("fluid_density", -1.0, "must not be negative"),
        ("dt_internal", 0.0, "must be positive"),
        ("rtol", -1e-6, "must be in (0, 1)"),
        (
            "rtol",
            1.0,
            "must be in (0, 1): a relative error of 1 or more",
        ),
        (
            "fin_half_thickness",
            0.01,
            "must be in (0, 0.01) m: the fin must fit",
        ),
        ("rest_r21", 3.2, "must be in [-3.14159"),
        ("theta_start", -0.1, "must be in [0, 3.14159"),
        ("fin_length", 0.2, "must be in (0, 0.0979"),
        ("fin_length", 1.0, "inside the bag"),
        (
            "k_A",
            -0.5,
            "must not be negative: the outer water's added mass",
        ),
        ("k_A", f64::INFINITY, "must be finite"),
    ] {
        refused(&i, i.set1(name, v), &["fmi2SetReal", name, why]);
        assert_eq!(i.reset(), OK);
    }
    // A refused vector changes nothing, not even its valid entries.
    let (ei, tau) = (i.vr("EI"), i.vr("tau_A"));
    refused(&i, i.set(&[tau, ei], &[0.01, f64::NAN]), &["EI"]);
    assert_eq!(i.reset(), OK);
    assert_eq!(i.setup(), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.get1("tau_A"), Ok(0.0));
    // Each value valid alone (in its declared range), the pair not: refused at
    // fmi2ExitInitializationMode, by the range at the values set.
    assert_eq!(i.set1("base_half_width", 0.005), OK);
    assert_eq!(i.set1("fin_half_thickness", 0.006), OK);
    refused(
        &i,
        i.exit_init(),
        &[
            "fmi2ExitInitializationMode",
            "fin_half_thickness",
            "must be in (0, 0.005) m: the fin must fit between the base joints",
        ],
    );
    assert_eq!(i.reset(), OK);
    // The chapter's fin started 17 degrees off its rest angle reaches past the bag's side.
    assert_eq!(i.setup(), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set1("theta_start", 1.27), OK);
    refused(
        &i,
        i.exit_init(),
        &[
            "fmi2ExitInitializationMode",
            "fin_length",
            "= 0.08: must be in (0, 0.0",
            "theta_start",
        ],
    );
    assert_eq!(i.reset(), OK);
    // After initialisation, a tunable change is checked against the parameters in force and
    // reverted if refused: a fin long enough for the bag upright but not 17 degrees off.
    assert_eq!(i.setup(), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.set1("fin_length", 0.09), OK);
    assert_eq!(i.get1("fin_length"), Ok(0.09));
    assert_eq!(i.reset(), OK);
    // A rest angle far from Eq. 18's: in range alone, but the film's loop cannot close.
    let rest = i.t.by_name("rest_r1").unwrap().start.unwrap();
    assert_eq!(i.setup(), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set1("rest_r1", 1.85 * rest), OK);
    refused(
        &i,
        i.exit_init(),
        &[
            "fmi2ExitInitializationMode",
            "initial film shape that does not close",
        ],
    );
    assert_eq!(i.reset(), OK);
    // Time arguments.
    // SAFETY: a live instance.
    unsafe {
        refused(
            &i,
            (i.api.setup_experiment)(i.c, 0, 0.0, f64::NAN, 0, 0.0),
            &["startTime NaN"],
        );
        assert_eq!(i.reset(), OK);
        refused(
            &i,
            (i.api.setup_experiment)(i.c, 0, 0.0, 1.0, 1, 0.5),
            &["stopTime 0.5 is before startTime 1"],
        );
    }
    let me = Inst::new(ME, false);
    me.init();
    assert_eq!(me.new_discrete_states(), OK);
    assert_eq!(me.enter_ct(), OK);
    let mut x = me.states().unwrap();
    x[1] = f64::NAN;
    refused(
        &me,
        me.set_states(&x),
        &["x[1] (omega) = NaN is not finite"],
    );
    assert_eq!(me.reset(), OK);
    me.init();
    // SAFETY: a live instance.
    refused(
        &me,
        unsafe { (me.api.set_time)(me.c, f64::INFINITY) },
        &["fmi2SetTime", "time inf is not finite"],
    );
}

#[test]
fn bad_steps_are_refused_and_the_instance_comes_back() {
    let _g = shared();
    let i = Inst::new(CS, false);
    i.init();
    let mut before: C = std::ptr::null_mut();
    assert_eq!(i.step(0.0, 1e-3), OK);
    assert_eq!(i.get_state(&mut before), OK);
    let reference: Vec<f64> = {
        assert_eq!(i.step(1e-3, 1e-3), OK);
        i.get(&[i.vr("theta"), i.vr("omega")]).unwrap()
    };
    assert_eq!(i.set_state(before), OK);
    for (t, h, why) in [
        (1e-3, 0.0, "communicationStepSize 0 must be positive"),
        (1e-3, -1e-3, "communicationStepSize -0.001 must be positive"),
        (1e-3, f64::NAN, "communicationStepSize NaN must be positive"),
        (
            1e-3,
            f64::INFINITY,
            "communicationStepSize inf must be positive",
        ),
        (
            0.5,
            1e-3,
            "currentCommunicationPoint 0.5 differs from the FMU's time 0.001",
        ),
        (0.0, 1e-3, "currentCommunicationPoint 0 differs"),
        (1e-3 * (1.0 + 1e-6), 1e-3, "differs"),
        (f64::NAN, 1e-3, "currentCommunicationPoint NaN differs"),
    ] {
        refused(&i, i.step(t, h), &["fmi2DoStep", why]);
        // Error: a second step is refused, naming the first error ...
        refused(&i, i.step(1e-3, 1e-3), &["state Error", why]);
        // ... outputs stay readable and finite, and the FMU state saved before leads back.
        assert!(i.get1("theta").unwrap().is_finite());
        assert_eq!(i.set_state(before), OK);
        assert_eq!(i.step(1e-3, 1e-3), OK, "usable after SetFMUstate");
        assert_eq!(i.get(&[i.vr("theta"), i.vr("omega")]).unwrap(), reference);
        assert_eq!(i.set_state(before), OK);
    }
    // A drift of rounding size is accepted.
    assert_eq!(i.step(1e-3 * (1.0 + 1e-12), 1e-3), OK);
    let mut slot = before;
    assert_eq!(i.free_state(&mut slot), OK);
    // Past stopTime.
    let s = Inst::new(CS, false);
    // SAFETY: a live instance.
    unsafe { assert_eq!((s.api.setup_experiment)(s.c, 0, 0.0, 0.0, 1, 0.01), OK) };
    assert_eq!(s.enter_init(), OK);
    assert_eq!(s.exit_init(), OK);
    assert_eq!(s.step(0.0, 0.01), OK);
    refused(&s, s.step(0.01, 1e-3), &["goes past stopTime 0.01"]);
}

#[test]
fn a_simulation_that_cannot_go_on_is_an_error_with_time_and_cause_never_nan() {
    let _g = shared();
    // Co-Simulation: an internal step far too long for the film, a contact far too stiff,
    // an adaptive tolerance no step can meet, a closure gain that folds the film, a film too
    // stiff for the internal step (named with the remedy the CLI gives: the stable step and
    // EI, 5.5 / (2 EI dt / (l b)) of each).
    for (name, v, h, cause) in [
        ("dt_internal", 0.05, 0.05, "closure residual"),
        (
            "EI",
            1e9 * lamfin::model::GF_CM2,
            0.01,
            "too stiff for rk_gill steps of 0.001 s (EI = 1e9 gf cm^2, stable up to about 56100 gf cm^2 at this step: 2 EI dt / (link_length joint_damping) <= 5.5); give dt_internal <= 5.61e-8 s, or EI <= 56100 gf cm^2",
        ),
        ("contact_stiffness", 1e12, 0.01, "closure residual"),
        ("rtol", 1e-300, 0.01, "fell under the minimum"),
        ("closure_gain", 1e9, 0.01, "folded to 180 degrees"),
    ] {
        let i = Inst::new(CS, false);
        i.init();
        if name == "rtol" {
            // SAFETY: one value.
            unsafe { (i.api.set_integer)(i.c, &i.vr("integrator"), 1, &3) };
            assert_eq!(i.set1("atol", 1e-300), OK);
        }
        assert_eq!(i.set1(name, v), OK);
        assert_eq!(i.set1("tau_A", 0.05), OK);
        let mut t = 0.0;
        let mut st = OK;
        for _ in 0..50 {
            st = i.step(t, h);
            if st != OK {
                break;
            }
            t += h;
        }
        refused(
            &i,
            st,
            &[
                "fmi2DoStep",
                "the simulation cannot go on",
                "at t = ",
                cause,
            ],
        );
        // The state is that of the last communication point: finite outputs, its time.
        let all: Vec<u32> =
            i.t.vars
                .iter()
                .filter(|v| v.ty == lamfin::fmi2::variables::Type::Real)
                .map(|v| v.vr)
                .collect();
        let values = i.get(&all).expect("diagnostic outputs in Error");
        assert!(values.iter().all(|v| v.is_finite()), "{name}: NaN outputs");
        // The standard's status queries are not allowed in Error; their refusal says why.
        let mut last = 0.0;
        // SAFETY: a live instance.
        let s = unsafe { (i.api.get_real_status)(i.c, 2, &mut last) };
        refused(&i, s, &["fmi2GetRealStatus", "state Error", cause]);
        assert_eq!(i.reset(), OK);
        i.init();
        assert_eq!(i.step(0.0, 1e-3), OK, "usable after fmi2Reset");
    }
    // Model Exchange: a state vector off the closed loop. It evaluates (an implicit
    // integrator's trial point may be anywhere), finite; accepting it is refused.
    let me = Inst::new(ME, false);
    me.init();
    assert_eq!(me.new_discrete_states(), OK);
    assert_eq!(me.enter_ct(), OK);
    let mut x = me.states().unwrap();
    x[5] += 0.5;
    assert_eq!(me.set_states(&x), OK);
    let dx = me.derivatives().expect("a finite trial point evaluates");
    assert!(dx.iter().all(|v| v.is_finite()));
    let (mut enter, mut term) = (0, 0);
    // SAFETY: a live instance and two valid flags.
    let got = unsafe { (me.api.completed_step)(me.c, 1, &mut enter, &mut term) };
    assert_eq!(got, ERROR);
    let m = me.last_error().unwrap();
    assert!(
        m.starts_with("fmi2CompletedIntegratorStep")
            && m.contains("at t = 0")
            && m.contains("closure"),
        "{m}"
    );
    eprintln!("refused: {m}");
    // Reading outputs in Error: finite.
    assert!(me.get1("tau_p").is_ok_and(f64::is_finite));
}

#[test]
fn fmu_states_from_elsewhere_are_refused() {
    let _g = shared();
    let api = api();
    let cs = Inst::new(CS, false);
    cs.init();
    let me = Inst::new(ME, false);
    me.init();
    let mut s: C = std::ptr::null_mut();
    assert_eq!(me.get_state(&mut s), OK);
    refused(
        &cs,
        cs.set_state(s),
        &["saved in state EventMode", "CoSimulation"],
    );
    assert_eq!(cs.reset(), OK);
    let mut stale = s;
    assert_eq!(me.free_state(&mut s), OK);
    assert!(s.is_null());
    assert_eq!(me.free_state(&mut s), OK, "freeing NULL is fine");
    refused(&cs, cs.set_state(stale), &["not a live FMU state"]);
    assert_eq!(cs.reset(), OK);
    refused(&cs, cs.free_state(&mut stale), &["not a live FMU state"]);
    assert_eq!(cs.reset(), OK);
    refused(
        &cs,
        cs.set_state(std::ptr::null_mut()),
        &["FMUstate is NULL"],
    );
    assert_eq!(cs.reset(), OK);
    let mut junk = [0u64; 16];
    refused(
        &cs,
        cs.set_state(junk.as_mut_ptr() as C),
        &["not a live FMU state"],
    );
    assert_eq!(cs.reset(), OK);
    cs.init();
    assert_eq!(cs.step(0.0, 1e-3), OK);
    let mut good: C = std::ptr::null_mut();
    assert_eq!(cs.get_state(&mut good), OK);
    let mut n = 0usize;
    // SAFETY: buffers of the sizes passed.
    unsafe {
        assert_eq!((api.serialized_size)(cs.c, good, &mut n), OK);
        let mut b = vec![0u8; n];
        refused(
            &cs,
            (api.serialize)(cs.c, good, b.as_mut_ptr() as *mut c_char, n - 1),
            &["smaller than the serialized state"],
        );
        assert_eq!(cs.set_state(good), OK);
        assert_eq!(
            (api.serialize)(cs.c, good, b.as_mut_ptr() as *mut c_char, n),
            OK
        );
        let mut out: C = std::ptr::null_mut();
        let mut de = |bytes: &[u8], why: &str| {
            refused(
                &cs,
                (api.deserialize)(cs.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut out),
                &["fmi2DeSerializeFMUstate", why],
            );
            assert!(out.is_null());
            assert_eq!(cs.set_state(good), OK);
        };
        de(b"garbage garbage garbage", "bad magic");
        de(&b[..n / 2], "truncated");
        de(&[b.as_slice(), &[0]].concat(), "trailing bytes");
        // The envelope: magic, the GUID (its length, 38 characters), the state-machine state,
        // the length of the fin's bytes; then the fin's: its layout (the number of
        // parameters), two parameter sets, two flags, the time.
        let header = 8 + 8 + 38 + 1 + 8;
        assert_eq!(b[8], 38, "the GUID's length");
        // Another FMU's GUID (one hex digit changed).
        let mut other = b.clone();
        other[8 + 8 + 5] ^= 1;
        de(&other, "serialized FMU state of another FMU");
        // The time made NaN.
        let mut nan = b.clone();
        let np = lamfin::model::REAL_PARAMS.len();
        let at = header + 8 + 2 * (8 * np + 1) + 2;
        nan[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        de(&nan, "t = NaN is not finite");
        // A parameter (the first: inertia_fin) made negative.
        let mut neg = b.clone();
        neg[header + 8..header + 16].copy_from_slice(&(-1.0f64).to_le_bytes());
        de(&neg, "must be positive");
        refused(
            &cs,
            (api.deserialize)(cs.c, std::ptr::null(), n, &mut out),
            &["serializedState is NULL"],
        );
    }
    assert_eq!(cs.set_state(good), OK);
    assert_eq!(cs.free_state(&mut good), OK);
}

#[test]
fn eight_instances_on_eight_threads_match_the_serial_runs_bit_for_bit() {
    let _g = shared();
    fn run(k: usize) -> Vec<f64> {
        let i = Inst::new(CS, false);
        assert_eq!(i.setup(), OK);
        // Eight films, 3.14 to 314 gf cm^2, log-spaced.
        let ei = lamfin::model::params::PROTOTYPE_EI_GFCM2
            * 10f64.powf(k as f64 * 2.0 / 7.0)
            * 9.80665e-7;
        assert_eq!(i.set1("EI", ei), OK);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        let all: Vec<u32> =
            i.t.vars
                .iter()
                .filter(|v| v.ty == lamfin::fmi2::variables::Type::Real)
                .map(|v| v.vr)
                .collect();
        let mut out = Vec::new();
        for s in 0..150 {
            let tau = if (s / 25) % 2 == 0 { 0.03 } else { -0.03 };
            assert_eq!(i.set1("tau_A", tau), OK);
            assert_eq!(i.step(s as f64 * 1e-3, 1e-3), OK);
            out.extend(i.get(&all).unwrap());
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
