//! The FMI 2.0 state machine, table-driven: for every function of fmi2Functions.h that takes
//! an instance and every state an instance of this FMU can be in, the status the built
//! library returns, called through its C API with valid arguments.
//!
//! The table below is written from the FMI 2.0 standard's own tables of allowed calls
//! (section 3.2.3 for Model Exchange, 4.2.4 for Co-Simulation), not from the implementation:
//! an `x` there is a letter here. Where a call is allowed it must return what the function
//! returns for valid arguments (fmi2OK, or fmi2Discard for the asynchronous status queries of a
//! synchronous FMU); where it is not, fmi2Error, a logged message naming the function and the
//! state, and the instance in the Error state, from which only fmi2Reset leads out here.
//!
//! States never reached by this FMU: stepInProgress and stepCanceled (fmi2DoStep is synchronous,
//! never returns fmi2Pending), stepFailed (fmi2DoStep never returns fmi2Discard: a step that
//! cannot be completed is an fmi2Error) and fatal (never returned). fmi2FreeInstance is
//! exercised in every state: each case frees its instance at the end.

mod fmu_common;

use fmu_common::*;
use lamfin::fmi2::variables::{Causality, Type};
use std::ffi::c_char;

/// A state of the machine, by the letter used in the table.
#[derive(Debug, Clone, Copy, PartialEq)]
enum M {
    /// instantiated
    I,
    /// Initialization Mode
    N,
    /// Event Mode (ME)
    E,
    /// Continuous-Time Mode (ME)
    C,
    /// stepComplete (CS)
    S,
    /// terminated
    T,
    /// error
    X,
}

impl M {
    fn name(self) -> &'static str {
        match self {
            M::I => "Instantiated",
            M::N => "InitializationMode",
            M::E => "EventMode",
            M::C => "ContinuousTimeMode",
            M::S => "StepComplete",
            M::T => "Terminated",
            M::X => "Error",
        }
    }
}

const ME_STATES: [M; 6] = [M::I, M::N, M::E, M::C, M::T, M::X];
const CS_STATES: [M; 5] = [M::I, M::N, M::S, M::T, M::X];

/// One row of the standard's tables: the function, the states it may be called in for Model
/// Exchange (`None`: not a Model Exchange function) and for Co-Simulation, as letters
/// (I instantiated, N initialization, E event, C continuous-time, S stepComplete, T terminated,
/// X error), and what it returns when allowed with the arguments used here.
struct Row {
    name: &'static str,
    me: Option<&'static str>,
    cs: Option<&'static str>,
    allowed: St,
}

const fn row(name: &'static str, me: Option<&'static str>, cs: Option<&'static str>) -> Row {
    Row {
        name,
        me,
        cs,
        allowed: OK,
    }
}

/// FMI 2.0, tables of 3.2.3 and 4.2.4 (stepInProgress, stepCanceled, stepFailed and fatal
/// columns left out: never reached).
const TABLE: &[Row] = &[
    row("fmi2SetDebugLogging", Some("INECTX"), Some("INSTX")),
    row("fmi2SetupExperiment", Some("I"), Some("I")),
    row("fmi2EnterInitializationMode", Some("I"), Some("I")),
    row("fmi2ExitInitializationMode", Some("N"), Some("N")),
    row("fmi2Terminate", Some("EC"), Some("S")),
    row("fmi2Reset", Some("INECTX"), Some("INSTX")),
    row("fmi2GetReal", Some("NECTX"), Some("NSTX")),
    row("fmi2GetInteger", Some("NECTX"), Some("NSTX")),
    row("fmi2GetBoolean", Some("NECTX"), Some("NSTX")),
    row("fmi2GetString", Some("NECTX"), Some("NSTX")),
    row("fmi2SetReal", Some("INEC"), Some("INS")),
    row("fmi2SetInteger", Some("INE"), Some("INS")),
    row("fmi2SetBoolean", Some("INE"), Some("INS")),
    row("fmi2SetString", Some("INE"), Some("INS")),
    row("fmi2GetFMUstate", Some("INECTX"), Some("INSTX")),
    row("fmi2SetFMUstate", Some("INECTX"), Some("INSTX")),
    row("fmi2FreeFMUstate", Some("INECTX"), Some("INSTX")),
    row("fmi2SerializedFMUstateSize", Some("INECTX"), Some("INSTX")),
    row("fmi2SerializeFMUstate", Some("INECTX"), Some("INSTX")),
    row("fmi2DeSerializeFMUstate", Some("INECTX"), Some("INSTX")),
    row("fmi2GetDirectionalDerivative", Some("NECTX"), Some("NSTX")),
    row("fmi2EnterEventMode", Some("EC"), None),
    row("fmi2NewDiscreteStates", Some("E"), None),
    row("fmi2EnterContinuousTimeMode", Some("E"), None),
    row("fmi2CompletedIntegratorStep", Some("C"), None),
    row("fmi2SetTime", Some("EC"), None),
    row("fmi2SetContinuousStates", Some("C"), None),
    row("fmi2GetEventIndicators", Some("NECTX"), None),
    row("fmi2GetContinuousStates", Some("NECTX"), None),
    row("fmi2GetDerivatives", Some("ECTX"), None),
    row("fmi2GetNominalsOfContinuousStates", Some("IECTX"), None),
    row("fmi2SetRealInputDerivatives", None, Some("INS")),
    row("fmi2GetRealOutputDerivatives", None, Some("STX")),
    row("fmi2DoStep", None, Some("S")),
    // Allowed only in stepInProgress.
    row("fmi2CancelStep", None, Some("")),
    // fmi2DoStepStatus and fmi2PendingStatus exist only for an asynchronous step: fmi2Discard.
    Row {
        name: "fmi2GetStatus",
        me: None,
        cs: Some("ST"),
        allowed: DISCARD,
    },
    row("fmi2GetRealStatus", None, Some("ST")),
    // No integer status kind is defined: fmi2Discard.
    Row {
        name: "fmi2GetIntegerStatus",
        me: None,
        cs: Some("ST"),
        allowed: DISCARD,
    },
    row("fmi2GetBooleanStatus", None, Some("ST")),
    Row {
        name: "fmi2GetStringStatus",
        me: None,
        cs: Some("ST"),
        allowed: DISCARD,
    },
];

fn letter(s: M) -> char {
    format!("{s:?}").chars().next().unwrap()
}

/// A fresh instance of the FMU of `api` driven into state `s`.
fn instance_in(api: &'static Api, kind: i32, s: M) -> Inst {
    let i = Inst::of(api, kind, false);
    match s {
        M::I => {}
        M::N => {
            assert_eq!(i.setup(), OK);
            assert_eq!(i.enter_init(), OK);
        }
        M::E | M::S => i.init(),
        M::C => {
            i.init();
            assert_eq!(i.new_discrete_states(), OK);
            assert_eq!(i.enter_ct(), OK);
        }
        M::T => {
            i.init();
            assert_eq!(i.terminate(), OK);
        }
        M::X => {
            // fmi2ExitInitializationMode is not allowed in instantiated: fmi2Error.
            assert_eq!(i.exit_init(), ERROR);
            i.take_errors();
        }
    }
    i
}

/// Calls `name` on `i` with valid arguments. `spare` is an FMU state of this library.
fn call(i: &Inst, name: &str, spare: C) -> St {
    let a = i.api;
    let c = i.c;
    let t = i.t;
    // The variables the calls use: the first output, input and enumeration (if any) and the
    // first state derivative and state (or output and input, for a model without states).
    let first = |f: &dyn Fn(&lamfin::fmi2::variables::Variable) -> bool| {
        t.vars.iter().find(|v| f(v)).map(|v| v.vr)
    };
    let output = first(&|v| v.causality == Causality::Output).expect("an output");
    let input = first(&|v| v.causality == Causality::Input).expect("an input");
    let enumeration: Vec<u32> = first(&|v| matches!(v.ty, Type::Enumeration(_)))
        .into_iter()
        .collect();
    let unknown = t.derivative_vr.first().copied().unwrap_or(output);
    let known = t.state_vr.first().copied().unwrap_or(input);
    let nx = t.n_states();
    // Valid states: those of an initialised instance.
    let x0 = || {
        let h = Inst::of(i.api, ME, false);
        h.init();
        h.states().unwrap()
    };
    let mut out = vec![0.0; nx.max(i.t.n_event_indicators()).max(1)];
    let mut n: usize = 0;
    let mut int = 0;
    let mut real = 0.0;
    let mut info = EventInfo::default();
    let mut slot: C = std::ptr::null_mut();
    let mut bytes = vec![0u8; 1 << 16];
    let mut string: *const c_char = std::ptr::null();
    // SAFETY: a live instance; every array is valid for the count passed.
    unsafe {
        match name {
            "fmi2SetDebugLogging" => (a.set_debug_logging)(c, 0, 0, std::ptr::null()),
            "fmi2SetupExperiment" => (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (a.enter_init)(c),
            "fmi2ExitInitializationMode" => (a.exit_init)(c),
            "fmi2Terminate" => (a.terminate)(c),
            "fmi2Reset" => (a.reset)(c),
            "fmi2GetReal" => (a.get_real)(c, &output, 1, out.as_mut_ptr()),
            "fmi2GetInteger" => {
                (a.get_integer)(c, enumeration.as_ptr(), enumeration.len(), &mut int)
            }
            "fmi2GetBoolean" => (a.get_boolean)(c, std::ptr::null(), 0, std::ptr::null_mut()),
            "fmi2GetString" => (a.get_string)(c, std::ptr::null(), 0, std::ptr::null_mut()),
            "fmi2SetReal" => (a.set_real)(c, &input, 1, &0.01),
            "fmi2SetInteger" => (a.set_integer)(c, std::ptr::null(), 0, std::ptr::null()),
            "fmi2SetBoolean" => (a.set_boolean)(c, std::ptr::null(), 0, std::ptr::null()),
            "fmi2SetString" => (a.set_string)(c, std::ptr::null(), 0, std::ptr::null()),
            "fmi2GetFMUstate" => {
                let s = (a.get_fmu_state)(c, &mut slot);
                if !slot.is_null() {
                    (a.free_fmu_state)(c, &mut slot);
                }
                s
            }
            "fmi2SetFMUstate" => (a.set_fmu_state)(c, spare),
            "fmi2FreeFMUstate" => (a.free_fmu_state)(c, &mut slot),
            "fmi2SerializedFMUstateSize" => (a.serialized_size)(c, spare, &mut n),
            "fmi2SerializeFMUstate" => {
                (a.serialize)(c, spare, bytes.as_mut_ptr() as *mut c_char, bytes.len())
            }
            "fmi2DeSerializeFMUstate" => {
                // The bytes come from the spare state, serialized through another instance.
                let helper = Inst::of(i.api, i.kind, false);
                let mut size = 0;
                assert_eq!((a.serialized_size)(helper.c, spare, &mut size), OK);
                assert_eq!(
                    (a.serialize)(helper.c, spare, bytes.as_mut_ptr() as *mut c_char, size),
                    OK
                );
                let s = (a.deserialize)(c, bytes.as_ptr() as *const c_char, size, &mut slot);
                if !slot.is_null() {
                    (a.free_fmu_state)(helper.c, &mut slot);
                }
                s
            }
            "fmi2GetDirectionalDerivative" => {
                (a.directional)(c, &unknown, 1, &known, 1, &1.0, out.as_mut_ptr())
            }
            "fmi2EnterEventMode" => (a.enter_event_mode)(c),
            "fmi2NewDiscreteStates" => (a.new_discrete_states)(c, &mut info),
            "fmi2EnterContinuousTimeMode" => (a.enter_ct_mode)(c),
            "fmi2CompletedIntegratorStep" => {
                let (mut enter, mut term) = (0, 0);
                (a.completed_step)(c, 1, &mut enter, &mut term)
            }
            "fmi2SetTime" => (a.set_time)(c, 0.0),
            "fmi2SetContinuousStates" => (a.set_states)(c, x0().as_ptr(), nx),
            "fmi2GetEventIndicators" => {
                (a.get_event_indicators)(c, out.as_mut_ptr(), i.t.n_event_indicators())
            }
            "fmi2GetContinuousStates" => (a.get_states)(c, out.as_mut_ptr(), nx),
            "fmi2GetDerivatives" => (a.get_derivatives)(c, out.as_mut_ptr(), nx),
            "fmi2GetNominalsOfContinuousStates" => (a.get_nominals)(c, out.as_mut_ptr(), nx),
            "fmi2SetRealInputDerivatives" => (a.set_input_derivatives)(
                c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null(),
            ),
            "fmi2GetRealOutputDerivatives" => (a.get_output_derivatives)(
                c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            ),
            "fmi2DoStep" => (a.do_step)(c, 0.0, 1e-3, 1),
            "fmi2CancelStep" => (a.cancel_step)(c),
            "fmi2GetStatus" => (a.get_status)(c, 0, &mut int),
            "fmi2GetRealStatus" => (a.get_real_status)(c, 2, &mut real),
            "fmi2GetIntegerStatus" => (a.get_integer_status)(c, 0, &mut int),
            "fmi2GetBooleanStatus" => (a.get_boolean_status)(c, 3, &mut int),
            "fmi2GetStringStatus" => (a.get_string_status)(c, 1, &mut string),
            other => panic!("no call for {other}"),
        }
    }
}

fn check_kind(api: &'static Api, kind: i32, states: &[M]) -> usize {
    let helper = Inst::of(api, kind, false);
    let mut spare: C = std::ptr::null_mut();
    assert_eq!(helper.get_state(&mut spare), OK);
    let mut checked = 0;
    let mut failures = Vec::new();
    for r in TABLE {
        let allowed_in = if kind == ME { r.me } else { r.cs };
        for &s in states {
            let i = instance_in(api, kind, s);
            let allowed = allowed_in.is_some_and(|a| a.contains(letter(s)));
            let want = if allowed { r.allowed } else { ERROR };
            let got = call(&i, r.name, spare);
            checked += 1;
            let errors = i.take_errors();
            if got != want {
                failures.push(format!(
                    "{}: {} in {}: got {got}, want {want} ({errors:?})",
                    api.table.info.identifier,
                    r.name,
                    s.name()
                ));
                continue;
            }
            if !allowed {
                // The message names the function and the state ...
                let named = errors
                    .iter()
                    .any(|m| m.starts_with(r.name) && m.contains(&format!("state {}", s.name())));
                if !named {
                    failures.push(format!(
                        "{}: {} in {}: refused without naming both: {errors:?}",
                        api.table.info.identifier,
                        r.name,
                        s.name()
                    ));
                }
                // ... and the instance is now in Error: only what the standard allows there.
                assert_eq!(call(&i, "fmi2EnterInitializationMode", spare), ERROR);
                assert_eq!(call(&i, "fmi2GetReal", spare), OK, "GetReal in Error");
                assert_eq!(call(&i, "fmi2Reset", spare), OK);
                assert_eq!(call(&i, "fmi2SetupExperiment", spare), OK);
            }
        }
    }
    let mut spare_slot = spare;
    assert_eq!(helper.free_state(&mut spare_slot), OK);
    assert!(
        failures.is_empty(),
        "{} of {checked} (function, state) pairs differ from the standard:\n{}",
        failures.len(),
        failures.join("\n")
    );
    checked
}

/// The FMUs the library serves: the same table for each, through the one FMI layer.
const FMUS: [&str; 3] = ["LaminatedFin", "Servo", "Hull"];

#[test]
fn model_exchange_every_function_in_every_state_answers_as_the_standard_says() {
    for id in FMUS {
        let n = check_kind(api_of(id), ME, &ME_STATES);
        assert_eq!(n, TABLE.len() * ME_STATES.len(), "{id}");
    }
}

#[test]
fn co_simulation_every_function_in_every_state_answers_as_the_standard_says() {
    for id in FMUS {
        let n = check_kind(api_of(id), CS, &CS_STATES);
        assert_eq!(n, TABLE.len() * CS_STATES.len(), "{id}");
    }
}

#[test]
fn the_table_covers_every_function_that_takes_an_instance() {
    // fmi2Functions.h: 44 functions; fmi2GetTypesPlatform, fmi2GetVersion and fmi2Instantiate
    // take no instance, fmi2FreeInstance returns nothing (exercised by every case's drop).
    assert_eq!(TABLE.len(), 44 - 4);
    let mut names: Vec<_> = TABLE.iter().map(|r| r.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), TABLE.len());
}
