//! The FMI 3.0 state machine, table-driven: for every function of fmi3Functions.h that takes
//! an instance and every state an instance of these FMUs can be in, the status the built
//! library returns, called through its C API with valid arguments.
//!
//! The table below is written from the FMI 3.0.2 standard's lists of "Allowed Function Calls"
//! (section 2.3 for the common states, the super states FMU State Settable and Initialized,
//! 3.2 for Continuous-Time Mode, 4.2 for Step Mode), not from the implementation: a letter
//! here is a function listed in that state there. Where the library deliberately differs, the
//! row says so and why (`lib`); a separate test checks that each such difference is real, and
//! another that the masks of `Func3` (src/fmi/instance.rs) are the table's letters, so the
//! source, the table and the binary agree.
//!
//! States: I Instantiated, N Initialization Mode, E Event Mode (ME), C Continuous-Time Mode
//! (ME), S Step Mode (CS), T Terminated, X Error. FMI 3.0 has no Error state of its own (an
//! fmi3Error leads to Terminated, where values may be read "for debugging purposes"); the
//! library keeps FMI 2.0's, whose allowed calls are the standard's Terminated ones (so the X
//! column is the T column) and from which fmi3Reset, fmi3SetFMUState and fmi3FreeInstance
//! lead out. Never reached by these FMUs: Configuration and Reconfiguration Mode (no structural
//! parameters), Clock Activation Mode and Scheduled Execution (no clocks), Intermediate Update
//! Mode (providesIntermediateUpdate = false), Event Mode of Co-Simulation (hasEventMode =
//! false), and Step Discarded / Fatal (never returned). The functions of those modes are
//! refused in every state with a message that says why (`unsupported`).
//!
//! Where a call is allowed it must return fmi3OK; where it is not, fmi3Error, a logged message
//! naming the function and the state, and the instance in the Error state, from which only
//! fmi3Reset (or fmi3SetFMUState) leads out. fmi3FreeInstance is exercised in every state: each
//! case frees its instance at the end.

mod fmi3_common;

use fmi3_common::*;
use lamfin::fmi::instance::{Func3, Interface, Mode};
use std::ffi::c_int;

/// A state of the machine, by the letter used in the table.
#[derive(Debug, Clone, Copy, PartialEq)]
enum M {
    I,
    N,
    E,
    C,
    S,
    T,
    X,
}

impl M {
    fn name(self) -> &'static str {
        match self {
            M::I => "Instantiated",
            M::N => "InitializationMode",
            M::E => "EventMode",
            M::C => "ContinuousTimeMode",
            M::S => "StepMode",
            M::T => "Terminated",
            M::X => "Error",
        }
    }
    fn letter(self) -> char {
        format!("{self:?}").chars().next().unwrap()
    }
    /// The library's state-machine bit of this state.
    fn bit(self) -> u32 {
        (match self {
            M::I => Mode::Instantiated,
            M::N => Mode::InitializationMode,
            M::E => Mode::EventMode,
            M::C => Mode::ContinuousTimeMode,
            M::S => Mode::StepComplete,
            M::T => Mode::Terminated,
            M::X => Mode::Error,
        }) as u32
    }
}

const ME_STATES: [M; 6] = [M::I, M::N, M::E, M::C, M::T, M::X];
const CS_STATES: [M; 5] = [M::I, M::N, M::S, M::T, M::X];

/// One row: the function, the states the standard allows it in for Model Exchange and for
/// Co-Simulation (letters; "" for a function of the other interface, or one that must not be
/// called given the FMU's capabilities), where the library differs (its letters, ME and CS,
/// and why), and for a function the FMUs do not support, what the refusal says.
struct Row {
    name: &'static str,
    me: &'static str,
    cs: &'static str,
    lib: Option<(&'static str, &'static str, &'static str)>,
    unsupported: Option<&'static str>,
}

const fn row(name: &'static str, me: &'static str, cs: &'static str) -> Row {
    Row {
        name,
        me,
        cs,
        lib: None,
        unsupported: None,
    }
}

const fn deviates(
    name: &'static str,
    me: &'static str,
    cs: &'static str,
    lib: (&'static str, &'static str, &'static str),
) -> Row {
    Row {
        name,
        me,
        cs,
        lib: Some(lib),
        unsupported: None,
    }
}

const fn unsupported(name: &'static str, why: &'static str) -> Row {
    Row {
        name,
        me: "",
        cs: "",
        lib: None,
        unsupported: Some(why),
    }
}

const ALL_ME: &str = "INECTX";
const ALL_CS: &str = "INSTX";

/// FMI 3.0.2, sections 2.3.2-2.3.11, 3.2.1 and 4.2.1.
const TABLE: &[Row] = &[
    // Super state FMU State Settable: every state.
    row("fmi3SetDebugLogging", ALL_ME, ALL_CS),
    row("fmi3Reset", ALL_ME, ALL_CS),
    row("fmi3GetFMUState", ALL_ME, ALL_CS),
    row("fmi3SetFMUState", ALL_ME, ALL_CS),
    row("fmi3FreeFMUState", ALL_ME, ALL_CS),
    row("fmi3SerializedFMUStateSize", ALL_ME, ALL_CS),
    row("fmi3SerializeFMUState", ALL_ME, ALL_CS),
    row("fmi3DeserializeFMUState", ALL_ME, ALL_CS),
    // Instantiated, Initialization Mode.
    row("fmi3EnterInitializationMode", "I", "I"),
    row("fmi3ExitInitializationMode", "N", "N"),
    // Super state Initialized (Event, Continuous-Time, Step Mode).
    row("fmi3Terminate", "EC", "S"),
    // Getters: Instantiated ("get variable start values", 2.3.3; so the call here reads an
    // input, which has one), Initialization, Event, Continuous-Time, Step Mode, Terminated.
    row("fmi3GetFloat32", ALL_ME, ALL_CS),
    row("fmi3GetFloat64", ALL_ME, ALL_CS),
    row("fmi3GetInt8", ALL_ME, ALL_CS),
    row("fmi3GetUInt8", ALL_ME, ALL_CS),
    row("fmi3GetInt16", ALL_ME, ALL_CS),
    row("fmi3GetUInt16", ALL_ME, ALL_CS),
    row("fmi3GetInt32", ALL_ME, ALL_CS),
    row("fmi3GetUInt32", ALL_ME, ALL_CS),
    row("fmi3GetInt64", ALL_ME, ALL_CS),
    row("fmi3GetUInt64", ALL_ME, ALL_CS),
    row("fmi3GetBoolean", ALL_ME, ALL_CS),
    row("fmi3GetString", ALL_ME, ALL_CS),
    row("fmi3GetBinary", ALL_ME, ALL_CS),
    // Setters: Instantiated, Initialization, Event, Step Mode; in Continuous-Time Mode only
    // continuous-time inputs (and states), which only a float can be.
    row("fmi3SetFloat64", "INEC", "INS"),
    deviates(
        "fmi3SetFloat32",
        "INEC",
        "INS",
        (
            "INE",
            "INS",
            "stricter: the FMU has no Float32 variable, so no continuous-time Float32 input \
             Continuous-Time Mode would let one set",
        ),
    ),
    row("fmi3SetInt8", "INE", "INS"),
    row("fmi3SetUInt8", "INE", "INS"),
    row("fmi3SetInt16", "INE", "INS"),
    row("fmi3SetUInt16", "INE", "INS"),
    row("fmi3SetInt32", "INE", "INS"),
    row("fmi3SetUInt32", "INE", "INS"),
    row("fmi3SetInt64", "INE", "INS"),
    row("fmi3SetUInt64", "INE", "INS"),
    row("fmi3SetBoolean", "INE", "INS"),
    row("fmi3SetString", "INE", "INS"),
    row("fmi3SetBinary", "INE", "INS"),
    // 2.2.11: "before fmi3ExitInitializationMode the initial dependencies, after it the runtime
    // ones": no state restriction (the later texts list them in every state).
    row("fmi3GetNumberOfVariableDependencies", ALL_ME, ALL_CS),
    row("fmi3GetVariableDependencies", ALL_ME, ALL_CS),
    // Initialization, Event, Continuous-Time, Step Mode, Terminated.
    row("fmi3GetDirectionalDerivative", "NECTX", "NSTX"),
    row("fmi3GetAdjointDerivative", "NECTX", "NSTX"),
    // Model Exchange.
    row("fmi3EnterEventMode", "C", ""),
    row("fmi3UpdateDiscreteStates", "E", ""),
    row("fmi3EnterContinuousTimeMode", "E", ""),
    row("fmi3CompletedIntegratorStep", "C", ""),
    deviates(
        "fmi3SetTime",
        "C",
        "",
        (
            "EC",
            "",
            "more permissive (FMI 2.0's mask): FMI 3.0 sets the time in Continuous-Time Mode \
             only, fmi3EnterEventMode keeps it",
        ),
    ),
    row("fmi3SetContinuousStates", "C", ""),
    row("fmi3GetContinuousStateDerivatives", "NECTX", ""),
    row("fmi3GetEventIndicators", "NECTX", ""),
    row("fmi3GetContinuousStates", "NECTX", ""),
    row("fmi3GetNominalsOfContinuousStates", "NECTX", ""),
    deviates(
        "fmi3GetNumberOfEventIndicators",
        "IE",
        "",
        (
            ALL_ME,
            ALL_CS,
            "more permissive: a constant of these FMUs (no structural parameters), answered \
             in every state and in Co-Simulation too",
        ),
    ),
    deviates(
        "fmi3GetNumberOfContinuousStates",
        "IE",
        "",
        (
            ALL_ME,
            ALL_CS,
            "more permissive: a constant of these FMUs (no structural parameters), answered \
             in every state and in Co-Simulation too",
        ),
    ),
    // Co-Simulation.
    row("fmi3DoStep", "", "S"),
    // What these FMUs do not support: refused everywhere, saying why.
    unsupported("fmi3EnterConfigurationMode", "no structural parameters"),
    unsupported("fmi3ExitConfigurationMode", "no structural parameters"),
    unsupported("fmi3GetClock", "no clocks"),
    unsupported("fmi3SetClock", "no clocks"),
    unsupported("fmi3GetIntervalDecimal", "no clocks"),
    unsupported("fmi3GetIntervalFraction", "no clocks"),
    unsupported("fmi3GetShiftDecimal", "no clocks"),
    unsupported("fmi3GetShiftFraction", "no clocks"),
    unsupported("fmi3SetIntervalDecimal", "no clocks"),
    unsupported("fmi3SetIntervalFraction", "no clocks"),
    unsupported("fmi3SetShiftDecimal", "no clocks"),
    unsupported("fmi3SetShiftFraction", "no clocks"),
    unsupported(
        "fmi3EvaluateDiscreteStates",
        "providesEvaluateDiscreteStates = false",
    ),
    unsupported("fmi3EnterStepMode", "hasEventMode = false"),
    unsupported("fmi3GetOutputDerivatives", "maxOutputDerivativeOrder = 0"),
    unsupported(
        "fmi3ActivateModelPartition",
        "not a Scheduled Execution FMU",
    ),
];

impl Row {
    /// The letters the library must follow for an interface.
    fn expected(&self, kind: Kind) -> &'static str {
        match (self.lib, kind) {
            (Some((me, _, _)), Kind::Me) => me,
            (Some((_, cs, _)), Kind::Cs) => cs,
            (None, Kind::Me) => self.me,
            (None, Kind::Cs) => self.cs,
        }
    }
}

/// A fresh instance of the FMU of `api` driven into state `s`.
fn instance_in(api: &'static Api, kind: Kind, s: M) -> Inst3 {
    let i = Inst3::of(api, kind);
    match s {
        M::I => {}
        M::N => assert_eq!(i.enter_init(), OK),
        M::E | M::S => i.init(),
        M::C => i.init_ct(),
        M::T => {
            i.init();
            assert_eq!(i.terminate(), OK);
        }
        M::X => {
            // fmi3ExitInitializationMode is not allowed in Instantiated: fmi3Error.
            assert_eq!(i.exit_init(), ERROR);
            i.take_errors();
        }
    }
    i
}

fn null<T>() -> *const T {
    std::ptr::null()
}

fn null_mut<T>() -> *mut T {
    std::ptr::null_mut()
}

/// Calls `name` on `i` with valid arguments. `spare` is an FMU state of this library.
fn call(i: &Inst3, name: &str, spare: FS) -> St {
    let a = i.api;
    let c = i.c;
    let md = i.md();
    let first = |f: &dyn Fn(&Var) -> bool| md.vars.iter().find(|v| f(v)).map(|v| v.vr);
    let output = first(&|v| v.causality == "output").expect("an output");
    let input = first(&|v| v.causality == "input").expect("an input");
    let enumeration: Vec<Vr> = first(&|v| v.ty == "Enumeration").into_iter().collect();
    let unknown = md.derivatives.first().map_or(output, |d| d.vr);
    let known = md.states().first().map_or(input, |v| v.vr);
    let nx = md.n_states();
    let ni = md.n_event_indicators();
    let mut out = vec![0.0; nx.max(ni).max(1)];
    let mut n: usize = 0;
    let mut int64 = [0i64; 1];
    let (mut b1, mut b2, mut b3, mut b4, mut b5) = (0u8, 0u8, 0u8, 0u8, 0u8);
    let mut real = 0.0;
    let mut slot: FS = null_mut();
    let mut bytes = vec![0u8; 1 << 16];
    // SAFETY: a live instance; every array is valid for the count passed.
    unsafe {
        match name {
            "fmi3SetDebugLogging" => (a.set_debug_logging)(c, 0, 0, null()),
            "fmi3EnterInitializationMode" => (a.enter_init)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi3ExitInitializationMode" => (a.exit_init)(c),
            "fmi3EnterEventMode" => (a.enter_event_mode)(c),
            "fmi3Terminate" => (a.terminate)(c),
            "fmi3Reset" => (a.reset)(c),
            // An input: it has a value in every state (an output none before initialisation).
            "fmi3GetFloat64" => (a.get_float64)(c, &input, 1, out.as_mut_ptr(), 1),
            "fmi3GetInt64" => (a.get_int64)(
                c,
                enumeration.as_ptr(),
                enumeration.len(),
                int64.as_mut_ptr(),
                enumeration.len(),
            ),
            "fmi3GetFloat32" => (a.get_float32)(c, null(), 0, null_mut(), 0),
            "fmi3GetInt8" => (a.get_int8)(c, null(), 0, null_mut(), 0),
            "fmi3GetUInt8" => (a.get_uint8)(c, null(), 0, null_mut(), 0),
            "fmi3GetInt16" => (a.get_int16)(c, null(), 0, null_mut(), 0),
            "fmi3GetUInt16" => (a.get_uint16)(c, null(), 0, null_mut(), 0),
            "fmi3GetInt32" => (a.get_int32)(c, null(), 0, null_mut(), 0),
            "fmi3GetUInt32" => (a.get_uint32)(c, null(), 0, null_mut(), 0),
            "fmi3GetUInt64" => (a.get_uint64)(c, null(), 0, null_mut(), 0),
            "fmi3GetBoolean" => (a.get_boolean)(c, null(), 0, null_mut(), 0),
            "fmi3GetString" => (a.get_string)(c, null(), 0, null_mut(), 0),
            "fmi3GetBinary" => (a.get_binary)(c, null(), 0, null_mut(), null_mut(), 0),
            "fmi3SetFloat64" => (a.set_float64)(c, &input, 1, &0.01, 1),
            "fmi3SetInt64" => {
                let start: Vec<i64> = enumeration.iter().map(|_| 1).collect();
                (a.set_int64)(
                    c,
                    enumeration.as_ptr(),
                    enumeration.len(),
                    start.as_ptr(),
                    start.len(),
                )
            }
            "fmi3SetFloat32" => (a.set_float32)(c, null(), 0, null(), 0),
            "fmi3SetInt8" => (a.set_int8)(c, null(), 0, null(), 0),
            "fmi3SetUInt8" => (a.set_uint8)(c, null(), 0, null(), 0),
            "fmi3SetInt16" => (a.set_int16)(c, null(), 0, null(), 0),
            "fmi3SetUInt16" => (a.set_uint16)(c, null(), 0, null(), 0),
            "fmi3SetInt32" => (a.set_int32)(c, null(), 0, null(), 0),
            "fmi3SetUInt32" => (a.set_uint32)(c, null(), 0, null(), 0),
            "fmi3SetUInt64" => (a.set_uint64)(c, null(), 0, null(), 0),
            "fmi3SetBoolean" => (a.set_boolean)(c, null(), 0, null(), 0),
            "fmi3SetString" => (a.set_string)(c, null(), 0, null(), 0),
            "fmi3SetBinary" => (a.set_binary)(c, null(), 0, null(), null(), 0),
            "fmi3GetNumberOfVariableDependencies" => {
                (a.get_number_of_variable_dependencies)(c, unknown, &mut n)
            }
            "fmi3GetVariableDependencies" => {
                // The number comes from another instance (the call under test is this one).
                let helper = Inst3::of(i.api, i.kind);
                let m = helper.dependencies(unknown).expect("dependencies").len();
                let (mut e, mut v, mut k, mut kinds) = (
                    vec![0usize; m],
                    vec![0u32; m],
                    vec![0usize; m],
                    vec![0 as c_int; m],
                );
                (a.get_variable_dependencies)(
                    c,
                    unknown,
                    e.as_mut_ptr(),
                    v.as_mut_ptr(),
                    k.as_mut_ptr(),
                    kinds.as_mut_ptr(),
                    m,
                )
            }
            "fmi3GetFMUState" => {
                let s = (a.get_fmu_state)(c, &mut slot);
                if !slot.is_null() {
                    (a.free_fmu_state)(c, &mut slot);
                }
                s
            }
            "fmi3SetFMUState" => (a.set_fmu_state)(c, spare),
            "fmi3FreeFMUState" => (a.free_fmu_state)(c, &mut slot),
            "fmi3SerializedFMUStateSize" => (a.serialized_fmu_state_size)(c, spare, &mut n),
            "fmi3SerializeFMUState" => {
                (a.serialize_fmu_state)(c, spare, bytes.as_mut_ptr(), bytes.len())
            }
            "fmi3DeserializeFMUState" => {
                // The bytes come from the spare state, serialized through another instance.
                let helper = Inst3::of(i.api, i.kind);
                let b = helper.serialize(spare).expect("serialize");
                let s = (a.deserialize_fmu_state)(c, b.as_ptr(), b.len(), &mut slot);
                if !slot.is_null() {
                    assert_eq!(helper.free_state(&mut slot), OK);
                }
                s
            }
            "fmi3GetDirectionalDerivative" => (a.get_directional_derivative)(
                c,
                &unknown,
                1,
                &known,
                1,
                &1.0,
                1,
                out.as_mut_ptr(),
                1,
            ),
            "fmi3GetAdjointDerivative" => {
                (a.get_adjoint_derivative)(c, &unknown, 1, &known, 1, &1.0, 1, out.as_mut_ptr(), 1)
            }
            "fmi3EnterConfigurationMode" => (a.enter_configuration_mode)(c),
            "fmi3ExitConfigurationMode" => (a.exit_configuration_mode)(c),
            "fmi3GetClock" => (a.get_clock)(c, null(), 0, null_mut()),
            "fmi3SetClock" => (a.set_clock)(c, null(), 0, null()),
            "fmi3GetIntervalDecimal" => {
                (a.get_interval_decimal)(c, null(), 0, null_mut(), null_mut())
            }
            "fmi3GetIntervalFraction" => {
                (a.get_interval_fraction)(c, null(), 0, null_mut(), null_mut(), null_mut())
            }
            "fmi3GetShiftDecimal" => (a.get_shift_decimal)(c, null(), 0, null_mut()),
            "fmi3GetShiftFraction" => (a.get_shift_fraction)(c, null(), 0, null_mut(), null_mut()),
            "fmi3SetIntervalDecimal" => (a.set_interval_decimal)(c, null(), 0, null()),
            "fmi3SetIntervalFraction" => (a.set_interval_fraction)(c, null(), 0, null(), null()),
            "fmi3SetShiftDecimal" => (a.set_shift_decimal)(c, null(), 0, null()),
            "fmi3SetShiftFraction" => (a.set_shift_fraction)(c, null(), 0, null(), null()),
            "fmi3EvaluateDiscreteStates" => (a.evaluate_discrete_states)(c),
            "fmi3UpdateDiscreteStates" => (a.update_discrete_states)(
                c, &mut b1, &mut b2, &mut b3, &mut b4, &mut b5, &mut real,
            ),
            "fmi3EnterContinuousTimeMode" => (a.enter_continuous_time_mode)(c),
            "fmi3CompletedIntegratorStep" => (a.completed_integrator_step)(c, 1, &mut b1, &mut b2),
            "fmi3SetTime" => (a.set_time)(c, 0.0),
            "fmi3SetContinuousStates" => {
                // Valid states: those of an initialised instance.
                let h = Inst3::of(i.api, Kind::Me);
                h.init();
                let x = h.states().unwrap();
                (a.set_continuous_states)(c, x.as_ptr(), nx)
            }
            "fmi3GetContinuousStateDerivatives" => {
                (a.get_continuous_state_derivatives)(c, out.as_mut_ptr(), nx)
            }
            "fmi3GetEventIndicators" => (a.get_event_indicators)(c, out.as_mut_ptr(), ni),
            "fmi3GetContinuousStates" => (a.get_continuous_states)(c, out.as_mut_ptr(), nx),
            "fmi3GetNominalsOfContinuousStates" => {
                (a.get_nominals_of_continuous_states)(c, out.as_mut_ptr(), nx)
            }
            "fmi3GetNumberOfEventIndicators" => (a.get_number_of_event_indicators)(c, &mut n),
            "fmi3GetNumberOfContinuousStates" => (a.get_number_of_continuous_states)(c, &mut n),
            "fmi3EnterStepMode" => (a.enter_step_mode)(c),
            "fmi3GetOutputDerivatives" => {
                (a.get_output_derivatives)(c, null(), 0, null(), null_mut(), 0)
            }
            "fmi3DoStep" => (a.do_step)(c, 0.0, 1e-3, 1, &mut b1, &mut b2, &mut b3, &mut real),
            "fmi3ActivateModelPartition" => (a.activate_model_partition)(c, 0, 0.0),
            other => panic!("no call for {other}"),
        }
    }
}

fn check_kind(api: &'static Api, kind: Kind, states: &[M]) -> usize {
    let helper = Inst3::of(api, kind);
    let mut spare: FS = std::ptr::null_mut();
    assert_eq!(helper.get_state(&mut spare), OK);
    let mut checked = 0;
    let mut failures = Vec::new();
    for r in TABLE {
        let allowed_in = r.expected(kind);
        for &s in states {
            let i = instance_in(api, kind, s);
            let allowed = r.unsupported.is_none() && allowed_in.contains(s.letter());
            let want = if allowed { OK } else { ERROR };
            let got = call(&i, r.name, spare);
            checked += 1;
            let errors = i.take_errors();
            let what = format!("{} {kind:?}: {} in {}", api.id, r.name, s.name());
            if got != want {
                failures.push(format!("{what}: got {got}, want {want} ({errors:?})"));
                continue;
            }
            if allowed {
                if !errors.is_empty() {
                    failures.push(format!("{what}: fmi3OK with errors logged: {errors:?}"));
                }
                continue;
            }
            // The message names the function, and the state or the reason ...
            let other_interface = errors.iter().any(|m| m.contains("not available in a"));
            let named = errors.iter().any(|m| {
                m.starts_with(&format!("{}: ", r.name))
                    && match r.unsupported {
                        Some(why) if !other_interface => m.contains(why),
                        _ => m.contains(&format!("state {}", s.name())),
                    }
            });
            if !named {
                failures.push(format!(
                    "{what}: refused without naming the function and {}: {errors:?}",
                    r.unsupported.unwrap_or("the state")
                ));
            }
            // ... and the instance is now in Error: only what the standard allows there, and
            // fmi3Reset leads back to a usable instance.
            assert_eq!(call(&i, "fmi3EnterInitializationMode", spare), ERROR);
            assert_eq!(
                call(&i, "fmi3GetFloat64", spare),
                OK,
                "{what}: Get in Error"
            );
            assert_eq!(call(&i, "fmi3Reset", spare), OK);
            assert_eq!(call(&i, "fmi3EnterInitializationMode", spare), OK);
            assert_eq!(call(&i, "fmi3ExitInitializationMode", spare), OK);
        }
    }
    let mut spare_slot = spare;
    assert_eq!(helper.free_state(&mut spare_slot), OK);
    assert!(
        failures.is_empty(),
        "{} of {checked} (function, state) pairs differ from the table:\n{}",
        failures.len(),
        failures.join("\n")
    );
    checked
}

/// The FMUs the library serves: the same table for each, through the one FMI layer.
const FMUS: [&str; 3] = ["LaminatedFin", "Servo", "Hull"];

#[test]
fn model_exchange_every_function_in_every_state_answers_as_the_table_says() {
    for id in FMUS {
        let n = check_kind(api_of(id), Kind::Me, &ME_STATES);
        assert_eq!(n, TABLE.len() * ME_STATES.len(), "{id}");
    }
}

#[test]
fn co_simulation_every_function_in_every_state_answers_as_the_table_says() {
    for id in FMUS {
        let n = check_kind(api_of(id), Kind::Cs, &CS_STATES);
        assert_eq!(n, TABLE.len() * CS_STATES.len(), "{id}");
    }
}

#[test]
fn the_table_covers_every_function_that_takes_an_instance() {
    // fmi3Functions.h: 75 functions; fmi3GetVersion and the three fmi3Instantiate* take no
    // instance, fmi3FreeInstance returns nothing (exercised by every case's drop).
    assert_eq!(FMI3_FUNCTIONS.len(), 75);
    assert_eq!(TABLE.len(), 75 - 5);
    let mut names: Vec<_> = TABLE.iter().map(|r| r.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), TABLE.len(), "a function twice");
    let without: Vec<_> = FMI3_FUNCTIONS
        .iter()
        .filter(|f| !names.contains(f))
        .collect();
    assert_eq!(
        without,
        [
            &"fmi3GetVersion",
            &"fmi3InstantiateModelExchange",
            &"fmi3InstantiateCoSimulation",
            &"fmi3InstantiateScheduledExecution",
            &"fmi3FreeInstance"
        ]
    );
    for r in TABLE {
        for letters in [r.me, r.cs] {
            assert!(letters.chars().all(|c| "INECSTX".contains(c)), "{}", r.name);
        }
        // ME letters are ME states, CS letters CS states.
        assert!(!r.me.contains('S') && !r.cs.contains('E') && !r.cs.contains('C'));
    }
}

#[test]
fn each_documented_deviation_from_the_standard_is_real() {
    let mut seen = 0;
    for r in TABLE {
        if let Some((me, cs, why)) = r.lib {
            seen += 1;
            assert!(
                (me, cs) != (r.me, r.cs),
                "{}: documented as deviating ({why}) but the letters are the standard's",
                r.name
            );
            assert!(!why.is_empty());
            eprintln!(
                "{}: standard ME {:?} CS {:?}, library ME {me:?} CS {cs:?}: {why}",
                r.name, r.me, r.cs
            );
        }
    }
    assert_eq!(seen, 4, "deviating rows");
}

/// Every variant of Func3, checked exhaustively at compile time by `exhaustive`.
const FUNC3: [Func3; 71] = {
    use Func3::*;
    [
        SetDebugLogging,
        FreeInstance,
        EnterInitializationMode,
        ExitInitializationMode,
        Terminate,
        Reset,
        GetFloat64,
        GetInt64,
        GetFloat32,
        GetInt8,
        GetUInt8,
        GetInt16,
        GetUInt16,
        GetInt32,
        GetUInt32,
        GetUInt64,
        GetBoolean,
        GetString,
        GetBinary,
        SetFloat64,
        SetInt64,
        SetFloat32,
        SetInt8,
        SetUInt8,
        SetInt16,
        SetUInt16,
        SetInt32,
        SetUInt32,
        SetUInt64,
        SetBoolean,
        SetString,
        SetBinary,
        GetNumberOfVariableDependencies,
        GetVariableDependencies,
        GetFMUState,
        SetFMUState,
        FreeFMUState,
        SerializedFMUStateSize,
        SerializeFMUState,
        DeserializeFMUState,
        GetDirectionalDerivative,
        GetAdjointDerivative,
        EnterConfigurationMode,
        ExitConfigurationMode,
        GetClock,
        SetClock,
        GetIntervalDecimal,
        GetIntervalFraction,
        GetShiftDecimal,
        GetShiftFraction,
        SetIntervalDecimal,
        SetIntervalFraction,
        SetShiftDecimal,
        SetShiftFraction,
        EvaluateDiscreteStates,
        GetNumberOfContinuousStates,
        GetNumberOfEventIndicators,
        EnterEventMode,
        UpdateDiscreteStates,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetContinuousStateDerivatives,
        GetEventIndicators,
        GetContinuousStates,
        GetNominalsOfContinuousStates,
        EnterStepMode,
        GetOutputDerivatives,
        DoStep,
        ActivateModelPartition,
    ]
};

/// Fails to compile when Func3 gains a variant that FUNC3 lacks.
#[allow(dead_code)]
fn exhaustive(f: Func3) {
    use Func3::*;
    match f {
        SetDebugLogging
        | FreeInstance
        | EnterInitializationMode
        | ExitInitializationMode
        | Terminate
        | Reset
        | GetFloat64
        | GetInt64
        | GetFloat32
        | GetInt8
        | GetUInt8
        | GetInt16
        | GetUInt16
        | GetInt32
        | GetUInt32
        | GetUInt64
        | GetBoolean
        | GetString
        | GetBinary
        | SetFloat64
        | SetInt64
        | SetFloat32
        | SetInt8
        | SetUInt8
        | SetInt16
        | SetUInt16
        | SetInt32
        | SetUInt32
        | SetUInt64
        | SetBoolean
        | SetString
        | SetBinary
        | GetNumberOfVariableDependencies
        | GetVariableDependencies
        | GetFMUState
        | SetFMUState
        | FreeFMUState
        | SerializedFMUStateSize
        | SerializeFMUState
        | DeserializeFMUState
        | GetDirectionalDerivative
        | GetAdjointDerivative
        | EnterConfigurationMode
        | ExitConfigurationMode
        | GetClock
        | SetClock
        | GetIntervalDecimal
        | GetIntervalFraction
        | GetShiftDecimal
        | GetShiftFraction
        | SetIntervalDecimal
        | SetIntervalFraction
        | SetShiftDecimal
        | SetShiftFraction
        | EvaluateDiscreteStates
        | GetNumberOfContinuousStates
        | GetNumberOfEventIndicators
        | EnterEventMode
        | UpdateDiscreteStates
        | EnterContinuousTimeMode
        | CompletedIntegratorStep
        | SetTime
        | SetContinuousStates
        | GetContinuousStateDerivatives
        | GetEventIndicators
        | GetContinuousStates
        | GetNominalsOfContinuousStates
        | EnterStepMode
        | GetOutputDerivatives
        | DoStep
        | ActivateModelPartition => {}
    }
}

#[test]
fn the_masks_of_func3_in_the_source_are_the_tables_letters() {
    let letters = |mask: u32, states: &[M]| -> String {
        states
            .iter()
            .filter(|s| mask & s.bit() != 0)
            .map(|s| s.letter())
            .collect()
    };
    let mut failures = Vec::new();
    for f in FUNC3 {
        if f == Func3::FreeInstance {
            assert_eq!(letters(f.mask(), &ME_STATES), ALL_ME);
            continue;
        }
        let r = TABLE
            .iter()
            .find(|r| r.name == f.name())
            .unwrap_or_else(|| panic!("{} not in the table", f.name()));
        let (me_ok, cs_ok) = match f.interface() {
            Interface::Common => (true, true),
            Interface::ModelExchange => (true, false),
            Interface::CoSimulation => (false, true),
        };
        let mask_me = if me_ok {
            letters(f.mask(), &ME_STATES)
        } else {
            String::new()
        };
        let mask_cs = if cs_ok {
            letters(f.mask(), &CS_STATES)
        } else {
            String::new()
        };
        let (want_me, want_cs) = match r.unsupported {
            // Passed by the state machine (every state of its interface), refused by the body.
            Some(_) => (
                if me_ok { ALL_ME } else { "" }.to_string(),
                if cs_ok { ALL_CS } else { "" }.to_string(),
            ),
            None => (r.expected(Kind::Me).into(), r.expected(Kind::Cs).into()),
        };
        if (mask_me.as_str(), mask_cs.as_str()) != (want_me.as_str(), want_cs.as_str()) {
            failures.push(format!(
                "{}: Func3 mask ME {mask_me:?} CS {mask_cs:?}, table ME {want_me:?} CS {want_cs:?}",
                f.name()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
