//! Random sequences of FMI 3.0 calls with random arguments against the built FMI 3.0 fin FMU
//! (proptest), each mirrored on an FMI 2.0 twin, an instance of the fin's FMI 2.0 FMU (its own
//! .fmu and library), wherever FMI 2.0 has the call:
//!
//! - every call the FMI 3.0 state machine refuses in the current state (the library's masks,
//!   as tests/fmi3_state_machine.rs checks them against the standard) returns fmi3Error with a
//!   message saying so, and the instance is then in Error (the twin is put there too, by a call
//!   FMI 2.0 refuses);
//! - a call allowed there returns what the twin's FMI 2.0 call returns (the argument checks and
//!   the physics are the same), except where FMI 3.0 checks what FMI 2.0 has no notion of
//!   (value references of `time`, the event indicators or an array's inner element, nValues,
//!   64-bit enumeration values), which it refuses;
//! - every number read equals the twin's, bit for bit: fmi3GetFloat64 of arrays (`x_joint`,
//!   `q`, ...) against fmi2GetReal of their scalars, states, derivatives, event indicators,
//!   directional derivatives, and the adjoint derivatives against the twin's directional ones
//!   combined as the adjoint's definition says; nothing panics, crashes or hands out a
//!   non-finite number.
//!
//! `LAMFIN_PROPTEST_CASES` sets the number of sequences per interface (default 1500),
//! `LAMFIN_PROPTEST_SEED` the seed they are drawn from (default: a fixed one, so CI is
//! repeatable). A plain test runs a longer Co-Simulation of random steps and inputs and a Model
//! Exchange loop through both versions, bit for bit.

mod fmi3_common;
mod fmu_common;

use fmi3_common::*;
use lamfin::fmi2::variables::Role;
use lamfin::model::{Params, REAL_PARAMS};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

type Twin = fmu_common::Inst;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Instantiated,
    Init,
    Event,
    Continuous,
    Step,
    Terminated,
    Error,
}

/// A call, with its arguments drawn at random.
#[derive(Debug, Clone)]
enum Op {
    /// fmi3EnterInitializationMode(startTime, stopTime).
    EnterInit(f64, Option<f64>),
    ExitInit,
    Terminate,
    Reset,
    /// fmi3Reset, fmi3EnterInitializationMode, fmi3ExitInitializationMode (and, ME, on to
    /// Continuous-Time Mode).
    Restart,
    /// fmi3SetFloat64 of any value references (parameters, inputs, outputs, arrays, `time`,
    /// the event indicators, unknown ones), nValues off by the second number.
    SetReal(Vec<Vr>, f64, i8),
    /// An input (tau_A or swim_speed).
    SetInput(usize, f64),
    /// Parameter `REAL_PARAMS[k]` at its default times a factor (NaN, 0, -1 among them).
    SetParam(usize, f64),
    /// fmi3SetInt64 of the integrator.
    SetEnum(i64),
    GetEnum,
    /// fmi3GetFloat64 of any value references.
    GetReal(Vec<Vr>),
    /// fmi3GetFloat64 with nValues one too many.
    GetRealWrongCount(Vr),
    /// fmi3DoStep at the FMU's time plus an offset (relative 1e-12 units, or absolute).
    DoStep(f64, f64),
    GetState(usize),
    SetState(usize),
    FreeState(usize),
    EnterEvent,
    UpdateDiscrete,
    EnterContinuous,
    SetTime(f64),
    /// The current states moved by a small amount each.
    SetStates(Vec<f64>),
    GetDerivatives,
    GetIndicators,
    GetStates,
    GetNominals,
    CompletedStep,
    /// Directional derivative of unknowns set `u` by knowns set `k` ([`SETS`]), seed scale.
    Directional(usize, usize, f64),
    /// Adjoint derivative of unknowns set `u` by knowns set `k`, seed scale.
    Adjoint(usize, usize, f64),
    /// One of the functions the FMU does not support.
    Unsupported(usize),
    /// The FMI 3.0 inquiries without an FMI 2.0 twin (numbers of states, indicators,
    /// dependencies).
    Inquire(Vr),
}

const SLOTS: usize = 3;

/// Calls made, fmi3OK returned, steps taken, numbers compared with the twin.
static CALLS: AtomicUsize = AtomicUsize::new(0);
static OKS: AtomicUsize = AtomicUsize::new(0);
static STEPS: AtomicUsize = AtomicUsize::new(0);
static COMPARED: AtomicUsize = AtomicUsize::new(0);

/// The unknown and known sets of the partial-derivative calls, by name (EI, a parameter, is no
/// unknown, x_joint, an output, no known: refused by both versions).
const UNKNOWN_SETS: &[&[&str]] = &[
    &["der(q)"],
    &["x_joint", "der(omega)"],
    &["der(theta)", "thrust", "f_contact"],
    &["EI"],
];
const KNOWN_SETS: &[&[&str]] = &[
    &["q"],
    &["theta", "tau_A"],
    &["swim_speed", "omega", "q"],
    &["x_joint"],
];

fn names_to_vrs(md: &Md, names: &[&str]) -> Vec<Vr> {
    names.iter().map(|n| md.vr(n)).collect()
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -0.06..0.06f64,
        2 => 1e-7..1e-3f64,
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

fn vr_strategy(md: &'static Md) -> impl Strategy<Value = Vr> + Clone {
    let all: Vec<Vr> = md.vars.iter().map(|v| v.vr).collect();
    let x_inner = md.vr("x_joint") + 1;
    prop_oneof![
        40 => prop::sample::select(all),
        1 => Just(99_999u32),
        1 => Just(x_inner),
        1 => Just(u32::MAX),
    ]
}

fn op(kind: Kind, md: &'static Md, nx: usize) -> impl Strategy<Value = Op> {
    let vr = vr_strategy(md);
    // The other interface's calls are drawn rarely (each one is an error), so that sequences
    // get deep into their own interface's states.
    let cs = if kind == Kind::Me { 1 } else { 6 };
    // Model Exchange's own calls, drawn as one group: often in Model Exchange, rarely in
    // Co-Simulation (each one an error there).
    let me_group = if kind == Kind::Me { 6 * 9 } else { 2 };
    let me_calls = prop_oneof![
        Just(Op::EnterEvent),
        Just(Op::UpdateDiscrete),
        Just(Op::EnterContinuous),
        prop_oneof![Just(0.0), Just(0.01), Just(f64::NAN)].prop_map(Op::SetTime),
        prop::collection::vec(-1e-5..1e-5f64, nx).prop_map(Op::SetStates),
        Just(Op::GetDerivatives),
        Just(Op::GetIndicators),
        Just(Op::GetStates),
        Just(Op::CompletedStep),
    ];
    let sets = (
        0..UNKNOWN_SETS.len(),
        0..KNOWN_SETS.len(),
        prop_oneof![Just(1.0), -2.0..2.0f64],
    );
    prop_oneof![
        1 => (
            prop_oneof![4 => Just(0.0), 1 => Just(0.5), 1 => Just(f64::NAN)],
            prop_oneof![4 => Just(None), 1 => Just(Some(10.0)), 1 => Just(Some(0.2))],
        )
            .prop_map(|(a, b)| Op::EnterInit(a, b)),
        1 => Just(Op::ExitInit),
        2 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        4 => Just(Op::Restart),
        2 => (
            prop::collection::vec(vr.clone(), 1..3),
            value(),
            prop_oneof![8 => Just(0i8), 1 => Just(1i8), 1 => Just(-1i8)]
        )
            .prop_map(|(v, x, d)| Op::SetReal(v, x, d)),
        6 => (
            0..2usize,
            prop_oneof![8 => -0.06..0.06f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]
        )
            .prop_map(|(k, x)| Op::SetInput(k, x)),
        2 => (
            0..REAL_PARAMS.len(),
            prop_oneof![8 => 0.5..2.0f64, 1 => Just(0.0), 1 => Just(-1.0), 1 => Just(f64::NAN)]
        )
            .prop_map(|(k, f)| Op::SetParam(k, f)),
        1 => prop_oneof![Just(1i64), Just(2), Just(3), Just(0), Just(1 << 32 | 2), Just(i64::MIN)]
            .prop_map(Op::SetEnum),
        1 => Just(Op::GetEnum),
        5 => prop::collection::vec(vr.clone(), 0..4).prop_map(Op::GetReal),
        2 => Just(Op::GetReal(names_to_vrs(md, &["theta", "omega", "q", "x_joint"]))),
        1 => vr.clone().prop_map(Op::GetRealWrongCount),
        3 * cs => (
            prop_oneof![12 => Just(0.0), 2 => -1.0..1.0f64, 1 => Just(1e-6), 1 => Just(0.1)],
            prop_oneof![12 => Just(1e-3), 4 => Just(2.5e-3), 1 => Just(0.0), 1 => Just(-1e-3), 1 => Just(f64::NAN)],
        )
            .prop_map(|(o, h)| Op::DoStep(o, h)),
        3 => (0..SLOTS).prop_map(Op::GetState),
        1 => (0..SLOTS).prop_map(Op::SetState),
        1 => (0..SLOTS).prop_map(Op::FreeState),
        me_group => me_calls,
        1 => Just(Op::GetNominals),
        2 => sets.clone().prop_map(|(u, k, s)| Op::Directional(u, k, s)),
        1 => sets.prop_map(|(u, k, s)| Op::Adjoint(u, k, s)),
        1 => (0..UNSUPPORTED.len()).prop_map(Op::Unsupported),
        1 => vr.prop_map(Op::Inquire),
    ]
}

/// The functions the FMU does not support (refused in every state, saying why).
const UNSUPPORTED: [&str; 7] = [
    "fmi3EnterConfigurationMode",
    "fmi3GetClock",
    "fmi3SetIntervalDecimal",
    "fmi3EvaluateDiscreteStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3ActivateModelPartition",
];

/// The library's FMI 3.0 masks (tests/fmi3_state_machine.rs holds them against the
/// standard) for the calls used here.
fn allowed(kind: Kind, op: &Op, m: Mode) -> bool {
    use Mode::*;
    let me = kind == Kind::Me;
    let cs = !me;
    let gettable = matches!(
        m,
        Instantiated | Init | Event | Continuous | Step | Terminated | Error
    );
    let partials = gettable && m != Instantiated;
    match op {
        Op::EnterInit(..) => m == Instantiated,
        Op::ExitInit => m == Init,
        Op::Terminate => matches!(m, Event | Continuous | Step),
        Op::Reset | Op::GetState(_) | Op::SetState(_) | Op::FreeState(_) | Op::Inquire(_) => true,
        Op::Restart => unreachable!("expanded"),
        Op::SetReal(..) | Op::SetInput(..) | Op::SetParam(..) => {
            matches!(m, Instantiated | Init | Event | Continuous | Step)
        }
        Op::SetEnum(_) => matches!(m, Instantiated | Init | Event | Step),
        Op::GetEnum | Op::GetReal(_) | Op::GetRealWrongCount(_) => gettable,
        Op::Directional(..) | Op::Adjoint(..) => partials,
        Op::DoStep(..) => cs && m == Step,
        Op::EnterEvent | Op::SetStates(_) | Op::CompletedStep => me && m == Continuous,
        Op::UpdateDiscrete | Op::EnterContinuous => me && m == Event,
        Op::SetTime(_) => me && matches!(m, Event | Continuous),
        Op::GetDerivatives => me && matches!(m, Init | Event | Continuous | Terminated | Error),
        Op::GetIndicators | Op::GetStates => {
            me && matches!(m, Init | Event | Continuous | Terminated | Error)
        }
        Op::GetNominals => me && matches!(m, Init | Event | Continuous | Terminated | Error),
        Op::Unsupported(_) => false,
    }
}

fn fail(msg: String) -> Result<(), TestCaseError> {
    Err(TestCaseError::fail(msg))
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The twin's fmi2GetEventIndicators.
fn twin_indicators(t: &Twin, n: usize) -> Result<Vec<f64>, St> {
    let mut z = vec![0.0; n];
    // SAFETY: room for n values.
    let s = unsafe { (t.api.get_event_indicators)(t.c, z.as_mut_ptr(), n) };
    if s == OK {
        Ok(z)
    } else {
        Err(s)
    }
}

/// The twin's fmi2GetDirectionalDerivative.
fn twin_directional(t: &Twin, u: &[Vr], k: &[Vr], seed: &[f64]) -> Result<Vec<f64>, St> {
    let mut out = vec![0.0; u.len()];
    // SAFETY: arrays of the lengths passed.
    let s = unsafe {
        (t.api.directional)(
            t.c,
            u.as_ptr(),
            u.len(),
            k.as_ptr(),
            k.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    if s == OK {
        Ok(out)
    } else {
        Err(s)
    }
}

struct Run {
    three: Inst3,
    two: Twin,
    kind: Kind,
    mode: Mode,
    /// The FMU's time (Co-Simulation), as the last successful step left it.
    time: f64,
    /// The states as last read or set (Model Exchange).
    x: Vec<f64>,
    /// FMU states: FMI 3.0's, the twin's, the mode and the time they were saved in.
    slots: [(FS, fmu_common::C, Mode, f64); SLOTS],
}

impl Drop for Run {
    fn drop(&mut self) {
        for (s3, s2, _, _) in &mut self.slots {
            if !s3.is_null() {
                assert_eq!(self.three.free_state(s3), OK);
            }
            if !s2.is_null() {
                assert_eq!(self.two.free_state(s2), OK);
            }
        }
    }
}

/// Outcome of mirroring a call on the twin.
enum Twinned {
    /// The twin's status (the FMI 3.0 call must return the same).
    Status(St),
    /// FMI 3.0 refuses what FMI 2.0 has no notion of: fmi3Error expected, the twin put in
    /// Error.
    Refused,
    /// No FMI 2.0 counterpart, nothing changed: fmi3OK expected.
    Alone,
}

impl Run {
    fn new(kind: Kind) -> Run {
        let k2 = if kind == Kind::Me {
            fmu_common::ME
        } else {
            fmu_common::CS
        };
        Run {
            three: Inst3::new(kind),
            two: Twin::new(k2, false),
            kind,
            mode: Mode::Instantiated,
            time: 0.0,
            x: Vec::new(),
            slots: [(
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                Mode::Instantiated,
                0.0,
            ); SLOTS],
        }
    }

    /// Puts the twin in Error (a call FMI 2.0 refuses in every state).
    fn poison(&self) -> Result<(), TestCaseError> {
        // SAFETY: NULL arrays with a count: refused before any read.
        let s = unsafe {
            (self.two.api.get_real)(self.two.c, std::ptr::null(), 2, std::ptr::null_mut())
        };
        if s != ERROR {
            return fail(format!("poisoning the twin returned {s}"));
        }
        Ok(())
    }

    fn compare(&self, what: &str, three: &[f64], two: &[f64]) -> Result<(), TestCaseError> {
        if let Some(v) = three.iter().find(|v| !v.is_finite()) {
            return fail(format!("{what}: FMI 3.0 handed out {v}"));
        }
        if !same_bits(three, two) {
            return fail(format!("{what}: FMI 3.0 {three:?} vs FMI 2.0 {two:?}"));
        }
        COMPARED.fetch_add(three.len(), Relaxed);
        Ok(())
    }

    /// Performs `op` on both, checks the status against the state machine and the twin, and
    /// the numbers against the twin's; updates the model.
    fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let md = self.three.md();
        let m = self.mode;
        let ok_here = allowed(self.kind, op, m);
        let (three, two) = (&self.three, &self.two);
        let got: St;
        let mut twinned = Twinned::Alone;
        let mut next = m;
        // The FMU's time after the call, if it returns fmi3OK.
        let mut next_time = self.time;
        // Calls refused by the state machine are made on the FMI 3.0 instance only.
        macro_rules! twin {
            ($e:expr) => {
                if ok_here {
                    twinned = Twinned::Status($e);
                }
            };
        }
        match op {
            Op::EnterInit(start, stop) => {
                got = three.enter_init_at(*start, *stop);
                // SAFETY: a live component.
                twin!({
                    let s = unsafe {
                        (two.api.setup_experiment)(
                            two.c,
                            0,
                            0.0,
                            *start,
                            stop.is_some() as i32,
                            stop.unwrap_or(0.0),
                        )
                    };
                    if s == OK {
                        two.enter_init()
                    } else {
                        s
                    }
                });
                next = Mode::Init;
                next_time = *start;
            }
            Op::ExitInit => {
                got = three.exit_init();
                twin!(two.exit_init());
                next = if self.kind == Kind::Me {
                    Mode::Event
                } else {
                    Mode::Step
                };
            }
            Op::Terminate => {
                got = three.terminate();
                twin!(two.terminate());
                next = Mode::Terminated;
            }
            Op::Reset => {
                got = three.reset();
                twin!(two.reset());
                next = Mode::Instantiated;
                next_time = 0.0;
            }
            Op::Restart => unreachable!("expanded"),
            Op::SetReal(vrs, x, delta) => {
                let n = (md.count(vrs) as i64 + *delta as i64).max(0) as usize;
                let values = vec![*x; n];
                // SAFETY: arrays of the lengths passed.
                got = unsafe {
                    (three.api.set_float64)(three.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
                };
                let fmi3_only = vrs
                    .iter()
                    .any(|&v| md.by_vr(v).is_none_or(|v| v.vr >= TIME_VR));
                if ok_here {
                    twinned = if fmi3_only || *delta != 0 {
                        Twinned::Refused
                    } else {
                        Twinned::Status(two.set(&md.scalars(vrs), &values))
                    };
                }
            }
            Op::SetInput(k, x) => {
                let name = ["tau_A", "swim_speed"][*k];
                got = three.set1(name, *x);
                twin!(two.set1(name, *x));
            }
            Op::SetParam(k, f) => {
                let vr = fmu_common::table()
                    .vars
                    .iter()
                    .find(|v| v.role == Role::Param(*k))
                    .unwrap()
                    .vr;
                let x = (REAL_PARAMS[*k].get)(&Params::default()) * f;
                got = three.set(&[vr], &[x]);
                twin!(two.set(&[vr], &[x]));
            }
            Op::SetEnum(v) => {
                let e = md.vr("integrator");
                got = three.set_int(&[e], &[*v]);
                if ok_here {
                    twinned = match i32::try_from(*v) {
                        // SAFETY: one value reference and one value.
                        Ok(x) => {
                            Twinned::Status(unsafe { (two.api.set_integer)(two.c, &e, 1, &x) })
                        }
                        Err(_) => Twinned::Refused,
                    };
                }
            }
            Op::GetEnum => {
                let e = md.vr("integrator");
                let r = three.get_int(&[e]);
                got = r.as_ref().map_or_else(|s| *s, |_| OK);
                let mut x = 0;
                // In Instantiated FMI 3.0 reads the start value (FMI 2.0 nothing).
                let here = ok_here && m != Mode::Instantiated;
                if here {
                    // SAFETY: one value reference and room for one value.
                    twinned =
                        Twinned::Status(unsafe { (two.api.get_integer)(two.c, &e, 1, &mut x) });
                }
                if let (Ok(v), true) = (&r, here) {
                    if v[0] != i64::from(x) {
                        return fail(format!("integrator {} vs FMI 2.0 {x}", v[0]));
                    }
                }
            }
            Op::GetReal(vrs) => {
                let r = three.get(vrs);
                got = r.as_ref().map_or_else(|s| *s, |_| OK);
                if ok_here && m == Mode::Instantiated {
                    // FMI 3.0 alone (FMI 2.0 reads nothing before initialisation): the start
                    // values, of the Float64 variables that have one (parameters, inputs).
                    let readable = vrs.iter().all(|&v| {
                        md.by_vr(v)
                            .is_some_and(|v| v.ty == "Float64" && v.start.is_some())
                    });
                    twinned = if readable {
                        Twinned::Alone
                    } else {
                        Twinned::Refused
                    };
                    if let Ok(values) = &r {
                        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
                            return fail(format!("a start value {x}"));
                        }
                    }
                } else if ok_here {
                    if vrs.iter().any(|&v| md.by_vr(v).is_none()) {
                        twinned = Twinned::Refused;
                    } else {
                        // Variable by variable, as fmi3GetFloat64 evaluates them.
                        let mut st = OK;
                        let mut want: Vec<Option<Vec<f64>>> = Vec::new();
                        for &v in vrs {
                            let var = md.by_vr(v).unwrap();
                            let part = match var.name.as_str() {
                                "time" => Ok(None),
                                "contact_depth" if self.kind == Kind::Me => {
                                    twin_indicators(two, var.len).map(Some)
                                }
                                // In Co-Simulation the indicators are evaluated as an output
                                // is (and have no FMI 2.0 getter there).
                                "contact_depth" => two.get(&[md.vr("f_contact")]).map(|_| None),
                                _ => two.get(&md.scalars(&[v])).map(Some),
                            };
                            match part {
                                Ok(p) => want.push(p),
                                Err(s) => {
                                    st = s;
                                    break;
                                }
                            }
                        }
                        twinned = Twinned::Status(st);
                        if let (Ok(values), OK) = (&r, st) {
                            let mut at = 0;
                            for (&v, w) in vrs.iter().zip(&want) {
                                let n = md.by_vr(v).unwrap().len;
                                let part = &values[at..at + n];
                                match w {
                                    Some(w) => self.compare(&format!("vr {v}"), part, w)?,
                                    None if part.iter().all(|p| p.is_finite()) => {}
                                    None => return fail(format!("vr {v}: {part:?}")),
                                }
                                at += n;
                            }
                        }
                    }
                }
            }
            Op::GetRealWrongCount(vr) => {
                let n = md.count(&[*vr]) + 1;
                let mut out = vec![0.0; n];
                // SAFETY: room for n values.
                got = unsafe { (three.api.get_float64)(three.c, vr, 1, out.as_mut_ptr(), n) };
                if ok_here {
                    twinned = Twinned::Refused;
                }
            }
            Op::DoStep(offset, h) => {
                let now = self.time;
                let tc = if *offset == 0.0 {
                    now
                } else if offset.abs() < 1.0 && *offset != 1e-6 && *offset != 0.1 {
                    now * (1.0 + offset * 1e-12)
                } else {
                    now + offset
                };
                let (s, last, _) = three.step_full(tc, *h);
                got = s;
                twin!(two.step(tc, *h));
                if ok_here && got == OK {
                    let mut t2 = f64::NAN;
                    // SAFETY: a valid slot (fmi2LastSuccessfulTime).
                    let s2 = unsafe { (two.api.get_real_status)(two.c, 2, &mut t2) };
                    if s2 != OK || t2.to_bits() != last.to_bits() {
                        return fail(format!("lastSuccessfulTime {last} vs FMI 2.0 {t2}"));
                    }
                    next_time = last;
                    STEPS.fetch_add(1, Relaxed);
                }
            }
            Op::GetState(k) => {
                got = three.get_state(&mut self.slots[*k].0);
                twin!(two.get_state(&mut self.slots[*k].1));
                if got == OK {
                    self.slots[*k].2 = m;
                    self.slots[*k].3 = self.time;
                }
            }
            Op::SetState(k) => {
                got = three.set_state(self.slots[*k].0);
                twin!(two.set_state(self.slots[*k].1));
                if m == Mode::Error {
                    next = self.slots[*k].2;
                }
                next_time = self.slots[*k].3;
            }
            Op::FreeState(k) => {
                got = three.free_state(&mut self.slots[*k].0);
                twin!(two.free_state(&mut self.slots[*k].1));
                if !self.slots[*k].0.is_null() {
                    return fail("fmi3FreeFMUState left the slot set".into());
                }
            }
            Op::EnterEvent => {
                got = three.enter_event();
                twin!(two.enter_event());
                next = Mode::Event;
            }
            Op::UpdateDiscrete => {
                let r = three.update_discrete_states();
                got = r.as_ref().map_or_else(|s| *s, |_| OK);
                let mut info = fmu_common::EventInfo::default();
                // SAFETY: a valid eventInfo.
                twin!(unsafe { (two.api.new_discrete_states)(two.c, &mut info) });
                if let (Ok((f, _)), true) = (r, ok_here) {
                    let i2 = [
                        info.new_discrete_states_needed,
                        info.terminate_simulation,
                        info.nominals_changed,
                        info.values_changed,
                        info.next_event_time_defined,
                    ]
                    .map(|b| b != 0);
                    if f != i2 {
                        return fail(format!("UpdateDiscreteStates {f:?} vs FMI 2.0 {i2:?}"));
                    }
                }
            }
            Op::EnterContinuous => {
                got = three.enter_ct();
                twin!(two.enter_ct());
                next = Mode::Continuous;
            }
            Op::SetTime(t) => {
                got = three.set_time(*t);
                // SAFETY: a live component.
                twin!(unsafe { (two.api.set_time)(two.c, *t) });
            }
            Op::SetStates(dx) => 'set: {
                if ok_here {
                    // The current states, read through both.
                    let (a, b) = (three.states(), two.states());
                    match (a, b) {
                        (Ok(a), Ok(b)) => {
                            self.compare("states", &a, &b)?;
                            self.x = a;
                        }
                        // Both refused (the instance cannot build its model): that is the
                        // call's outcome.
                        (Err(sa), Err(sb)) if sa == sb => {
                            got = sa;
                            twinned = Twinned::Status(sb);
                            break 'set;
                        }
                        (a, b) => return fail(format!("states in {m:?}: {a:?} vs {b:?}")),
                    }
                }
                let x: Vec<f64> = if self.x.len() == dx.len() {
                    self.x.iter().zip(dx).map(|(a, b)| a + b).collect()
                } else {
                    dx.clone()
                };
                got = three.set_states(&x);
                twin!(two.set_states(&x));
            }
            Op::GetDerivatives | Op::GetIndicators | Op::GetStates | Op::GetNominals => {
                let (r3, r2) = match op {
                    // (FMI 2.0 has no fmi2GetDerivatives in Initialization Mode, but reads the
                    // derivatives as variables there: the same evaluation.)
                    Op::GetDerivatives if m == Mode::Init => (
                        three.derivatives(),
                        ok_here.then(|| {
                            let d: Vec<Vr> = md.derivatives.iter().map(|d| d.vr).collect();
                            two.get(&md.scalars(&d))
                        }),
                    ),
                    Op::GetDerivatives => (three.derivatives(), ok_here.then(|| two.derivatives())),
                    Op::GetIndicators => (
                        three.event_indicators(),
                        ok_here.then(|| twin_indicators(two, three.n_indicators())),
                    ),
                    Op::GetStates => (three.states(), ok_here.then(|| two.states())),
                    _ => {
                        let mut n2 = vec![0.0; three.n_states()];
                        // (FMI 2.0 has no fmi2GetNominalsOfContinuousStates in
                        // Initialization Mode: no twin there.)
                        let r2 = (ok_here && m != Mode::Init).then(|| {
                            // SAFETY: room for nx values.
                            match unsafe {
                                (two.api.get_nominals)(two.c, n2.as_mut_ptr(), n2.len())
                            } {
                                OK => Ok(n2.clone()),
                                s => Err(s),
                            }
                        });
                        (three.nominals(), r2)
                    }
                };
                got = r3.as_ref().map_or_else(|s| *s, |_| OK);
                if let Some(r2) = &r2 {
                    twinned = Twinned::Status(r2.as_ref().map_or_else(|s| *s, |_| OK));
                    if let (Ok(a), Ok(b)) = (&r3, r2) {
                        self.compare(&format!("{op:?}"), a, b)?;
                    }
                }
            }
            Op::CompletedStep => {
                let r = three.completed_step();
                got = r.as_ref().map_or_else(|s| *s, |_| OK);
                let (mut e, mut t) = (7, 7);
                // SAFETY: two valid flags.
                twin!(unsafe { (two.api.completed_step)(two.c, 1, &mut e, &mut t) });
                if let (Ok(f), true) = (r, ok_here) {
                    if f != (e != 0, t != 0) {
                        return fail(format!(
                            "CompletedIntegratorStep {f:?} vs FMI 2.0 ({e}, {t})"
                        ));
                    }
                }
            }
            Op::Directional(ui, ki, scale) | Op::Adjoint(ui, ki, scale) => {
                let (u, k) = (
                    names_to_vrs(md, UNKNOWN_SETS[*ui]),
                    names_to_vrs(md, KNOWN_SETS[*ki]),
                );
                let (su, sk) = (md.scalars(&u), md.scalars(&k));
                let adjoint = matches!(op, Op::Adjoint(..));
                let n_seed = if adjoint { su.len() } else { sk.len() };
                let seed: Vec<f64> = (0..n_seed)
                    .map(|j| scale * (1.0 + j as f64 / 7.0))
                    .collect();
                let r = if adjoint {
                    three.adjoint(&u, &k, &seed)
                } else {
                    three.directional(&u, &k, &seed)
                };
                got = r.as_ref().map_or_else(|s| *s, |_| OK);
                if ok_here && !adjoint {
                    let r2 = twin_directional(two, &su, &sk, &seed);
                    twinned = Twinned::Status(r2.as_ref().map_or_else(|s| *s, |_| OK));
                    if let (Ok(a), Ok(b)) = (&r, &r2) {
                        self.compare("directional", a, b)?;
                    }
                } else if ok_here {
                    // The adjoint's definition on the twin: column j of the Jacobian (a
                    // directional derivative along known element j) dotted with the seed.
                    let mut st = OK;
                    let mut want = Vec::new();
                    for &kj in &sk {
                        match twin_directional(two, &su, &[kj], &[1.0]) {
                            Ok(col) => {
                                want.push(col.iter().zip(&seed).map(|(j, s)| j * s).sum::<f64>())
                            }
                            Err(s) => {
                                st = s;
                                break;
                            }
                        }
                    }
                    // (A known that is neither a state nor an input is refused before the
                    // first column; an empty set of columns has nothing to refuse.)
                    twinned = Twinned::Status(st);
                    if let (Ok(a), OK) = (&r, st) {
                        self.compare("adjoint", a, &want)?;
                    }
                }
            }
            Op::Unsupported(k) => {
                let (a, c) = (three.api, three.c);
                // SAFETY: calls the FMU refuses before reading any argument (NULL with zero
                // counts anyway).
                got = unsafe {
                    match UNSUPPORTED[*k] {
                        "fmi3EnterConfigurationMode" => (a.enter_configuration_mode)(c),
                        "fmi3GetClock" => (a.get_clock)(c, null(), 0, std::ptr::null_mut()),
                        "fmi3SetIntervalDecimal" => (a.set_interval_decimal)(c, null(), 0, null()),
                        "fmi3EvaluateDiscreteStates" => (a.evaluate_discrete_states)(c),
                        "fmi3EnterStepMode" => (a.enter_step_mode)(c),
                        "fmi3GetOutputDerivatives" => (a.get_output_derivatives)(
                            c,
                            null(),
                            0,
                            null(),
                            std::ptr::null_mut(),
                            0,
                        ),
                        _ => (a.activate_model_partition)(c, 0, 0.0),
                    }
                };
            }
            Op::Inquire(vr) => {
                got = match (three.number_of_states(), three.number_of_indicators()) {
                    (Ok(n), Ok(ni)) if n == md.n_states() && ni == md.n_event_indicators() => OK,
                    other => return fail(format!("numbers of states, indicators: {other:?}")),
                };
                // The dependencies of an unknown (and a refusal of anything else, which puts
                // the instance in Error: expected then).
                let is_unknown = md.unknowns().iter().any(|u| u.vr == *vr);
                match three.dependencies(*vr) {
                    Ok(d) if is_unknown && d.iter().all(|e| e.3 == DEPENDENT) => {}
                    Err(ERROR) if !is_unknown => {
                        self.poison()?;
                        self.mode = Mode::Error;
                        CALLS.fetch_add(1, Relaxed);
                        return Ok(());
                    }
                    other => return fail(format!("dependencies of {vr}: {other:?}")),
                }
            }
        }
        let expected = if !ok_here {
            ERROR
        } else {
            match twinned {
                Twinned::Status(s) => s,
                Twinned::Refused => ERROR,
                Twinned::Alone => OK,
            }
        };
        if got != expected {
            return fail(format!(
                "{op:?} in {m:?}: status {got}, want {expected} (FMI 3.0 log: {:?}; FMI 2.0 log: {:?})",
                three.last_error(),
                two.last_error()
            ));
        }
        CALLS.fetch_add(1, Relaxed);
        match got {
            OK => {
                OKS.fetch_add(1, Relaxed);
                self.mode = next;
                self.time = next_time;
            }
            ERROR => {
                let msg = three.last_error().unwrap_or_default();
                if msg.is_empty() {
                    return fail(format!("{op:?}: fmi3Error without a message"));
                }
                if !ok_here
                    && !matches!(op, Op::Unsupported(_))
                    && !msg.contains(&format!("not allowed in state {}", mode_name(m)))
                    && !msg.contains("not available in a")
                {
                    return fail(format!("{op:?} in {m:?} refused with {msg:?}"));
                }
                if !matches!(twinned, Twinned::Status(_)) {
                    self.poison()?;
                }
                self.mode = Mode::Error;
            }
            DISCARD => {}
            other => return fail(format!("{op:?}: unexpected status {other}")),
        }
        Ok(())
    }
}

fn null<T>() -> *const T {
    std::ptr::null()
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Instantiated => "Instantiated",
        Mode::Init => "InitializationMode",
        Mode::Event => "EventMode",
        Mode::Continuous => "ContinuousTimeMode",
        Mode::Step => "StepMode",
        Mode::Terminated => "Terminated",
        Mode::Error => "Error",
    }
}

fn cases() -> u32 {
    std::env::var("LAMFIN_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1500)
}

fn sequences(kind: Kind) {
    let md: &'static Md = &api().md;
    let nx = md.n_states();
    let seed: u64 = std::env::var("LAMFIN_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_261_212);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8] = 3;
    bytes[9] = kind as u8;
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: cases(),
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    );
    // Sequences start from the beginning of a simulation most of the time, to reach the
    // stepping states often.
    let started = vec![Op::EnterInit(0.0, None), Op::ExitInit];
    let mut ct = started.clone();
    if kind == Kind::Me {
        ct.extend([Op::UpdateDiscrete, Op::EnterContinuous]);
    }
    let prefix = prop_oneof![1 => Just(vec![]), 2 => Just(started), 1 => Just(ct)];
    let strategy = (prefix, prop::collection::vec(op(kind, md, nx), 1..40));
    let count = std::cell::Cell::new(0u64);
    let result = runner.run(&strategy, |(prefix, ops)| {
        count.set(count.get() + 1);
        let mut run = Run::new(kind);
        for op in prefix.iter().chain(&ops) {
            if let Op::Restart = op {
                run.apply(&Op::Reset)?;
                run.apply(&Op::EnterInit(0.0, None))?;
                run.apply(&Op::ExitInit)?;
                if kind == Kind::Me {
                    run.apply(&Op::UpdateDiscrete)?;
                    run.apply(&Op::EnterContinuous)?;
                }
            } else {
                run.apply(op)?;
            }
        }
        // Every sequence ends by reading the fin's angle, rate and film through both.
        run.apply(&Op::GetReal(names_to_vrs(
            md,
            &["theta", "omega", "q", "x_joint"],
        )))?;
        Ok(())
    });
    eprintln!(
        "{} random FMI 3.0 sequences ({} cases) on {kind:?}; so far in this process: {} calls, {} fmi3OK, {} steps, {} numbers equal to FMI 2.0's",
        count.get(),
        cases(),
        CALLS.load(Relaxed),
        OKS.load(Relaxed),
        STEPS.load(Relaxed),
        COMPARED.load(Relaxed),
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(OKS.load(Relaxed) > 0 && COMPARED.load(Relaxed) > 0);
}

#[test]
fn random_co_simulation_sequences_follow_the_state_machine_and_equal_fmi2() {
    sequences(Kind::Cs);
}

#[test]
fn random_model_exchange_sequences_follow_the_state_machine_and_equal_fmi2() {
    sequences(Kind::Me);
}

/// A deterministic generator for the plain runs: numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn a_co_simulation_of_random_steps_and_inputs_equals_fmi2_bit_for_bit() {
    let three = Inst3::new(Kind::Cs);
    let two = Twin::new(fmu_common::CS, false);
    let md = three.md();
    three.init();
    two.init();
    let arrays = names_to_vrs(
        md,
        &[
            "theta",
            "omega",
            "x_joint",
            "y_joint",
            "f_contact",
            "thrust",
            "W_actuator",
        ],
    );
    let scalars = md.scalars(&arrays);
    let mut rng = Lcg(42);
    let mut t = 0.0;
    let mut compared = 0;
    for s in 0..400 {
        let tau = 0.06 * (2.0 * rng.next() - 1.0);
        let speed = 0.05 * rng.next();
        for (n, x) in [("tau_A", tau), ("swim_speed", speed)] {
            assert_eq!(three.set1(n, x), OK);
            assert_eq!(two.set1(n, x), OK);
        }
        if s == 200 {
            // A tunable parameter changed mid-run, through both.
            assert_eq!(three.set1("EI", 31.4 * 9.80665e-7), OK);
            assert_eq!(two.set1("EI", 31.4 * 9.80665e-7), OK);
        }
        let h = [1e-3, 2.5e-3, 5e-4][(rng.next() * 3.0) as usize];
        let (st, last, _) = three.step_full(t, h);
        assert_eq!(st, OK, "{:?}", three.last_error());
        assert_eq!(two.step(t, h), OK);
        t = last;
        let a = three.get(&arrays).unwrap();
        let b = two.get(&scalars).unwrap();
        assert!(same_bits(&a, &b), "step {s}");
        assert_eq!(three.get(&[TIME_VR]).unwrap(), vec![t]);
        compared += a.len();
    }
    assert_eq!(compared, 400 * (2 + 41 * 3 + 2));
    // The film moved: the run is not trivially equal.
    let x = three.get_var("x_joint").unwrap();
    let three0 = Inst3::new(Kind::Cs);
    three0.init();
    assert_ne!(x, three0.get_var("x_joint").unwrap());
}

#[test]
fn a_model_exchange_loop_equals_fmi2_bit_for_bit() {
    // Fixed-step RK4 over fmi3SetContinuousStates / fmi3GetContinuousStateDerivatives, with
    // fmi3CompletedIntegratorStep and event iterations when asked, against the same loop over
    // the FMI 2.0 functions.
    let three = Inst3::new(Kind::Me);
    let two = Twin::new(fmu_common::ME, false);
    three.init_ct();
    two.init();
    assert_eq!(two.new_discrete_states(), OK);
    assert_eq!(two.enter_ct(), OK);
    let mut x = three.states().unwrap();
    assert!(same_bits(&x, &two.states().unwrap()));
    let h = 5e-4;
    let mut events = 0;
    for s in 0..200 {
        let tau = if (s / 50) % 2 == 0 { 0.04 } else { -0.04 };
        assert_eq!(three.set1("tau_A", tau), OK);
        assert_eq!(two.set1("tau_A", tau), OK);
        let f = |y: &[f64]| -> Vec<f64> {
            assert_eq!(three.set_states(y), OK);
            assert_eq!(two.set_states(y), OK);
            let (a, b) = (three.derivatives().unwrap(), two.derivatives().unwrap());
            assert!(same_bits(&a, &b));
            a
        };
        let k1 = f(&x);
        let y2: Vec<f64> = x.iter().zip(&k1).map(|(a, k)| a + 0.5 * h * k).collect();
        let k2 = f(&y2);
        let y3: Vec<f64> = x.iter().zip(&k2).map(|(a, k)| a + 0.5 * h * k).collect();
        let k3 = f(&y3);
        let y4: Vec<f64> = x.iter().zip(&k3).map(|(a, k)| a + h * k).collect();
        let k4 = f(&y4);
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if s == 100 {
            // A kick off the closed loop (5 um of closure residual): an event, whose
            // iteration projects the film back.
            x[7] += 1e-3;
        }
        let t = (s + 1) as f64 * h;
        assert_eq!(three.set_time(t), OK);
        // SAFETY: a live component.
        assert_eq!(unsafe { (two.api.set_time)(two.c, t) }, OK);
        assert_eq!(three.set_states(&x), OK);
        assert_eq!(two.set_states(&x), OK);
        let (event, term) = three.completed_step().unwrap();
        let (mut e2, mut t2) = (0, 0);
        // SAFETY: two valid flags.
        assert_eq!(
            unsafe { (two.api.completed_step)(two.c, 1, &mut e2, &mut t2) },
            OK
        );
        assert_eq!((event, term), (e2 != 0, t2 != 0));
        let z = three.event_indicators().unwrap();
        assert!(same_bits(&z, &twin_indicators(&two, z.len()).unwrap()));
        if event {
            events += 1;
            assert_eq!(three.enter_event(), OK);
            assert_eq!(two.enter_event(), OK);
            let (flags, _) = three.update_discrete_states().unwrap();
            assert_eq!(two.new_discrete_states(), OK);
            assert_eq!(three.enter_ct(), OK);
            assert_eq!(two.enter_ct(), OK);
            assert!(flags[3], "the projection changed the states");
            x = three.states().unwrap();
        }
        assert!(same_bits(&three.states().unwrap(), &two.states().unwrap()));
    }
    let theta = three.get1("theta").unwrap();
    assert!(
        (theta - std::f64::consts::FRAC_PI_2).abs() > 1e-3,
        "the fin moved: {theta}"
    );
    assert!(events >= 1, "the kick asked for no event");
    eprintln!("{events} event iterations in the loop");
}
