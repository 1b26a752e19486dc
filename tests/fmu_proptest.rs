//! Random sequences of FMI calls with random arguments against the built library (proptest).
//! Each sequence runs on one instance (Model Exchange or Co-Simulation) and is checked against
//! a small model of the FMI 2.0 state machine written here: every call the standard forbids in
//! the model's state must return fmi2Error (and the instance is then in Error); a call allowed
//! there must return fmi2OK exactly when its arguments are valid; nothing panics, crashes or
//! hands out a non-finite number. Whenever the calls so far were legal, the numbers read equal
//! a reference run of the physics library, bit for bit: Co-Simulation states against a
//! `Simulator` stepped alongside (FMU states are clones of it), Model Exchange derivatives
//! against `derivatives` evaluated directly.
//!
//! `LAMFIN_PROPTEST_CASES` sets the number of sequences per interface (default 5000),
//! `LAMFIN_PROPTEST_SEED` the seed they are drawn from (default: a fixed one, so CI is
//! repeatable).

mod fmu_common;

use fmu_common::*;
use lamfin::fmi2::models::fin::table::WORKS;
use lamfin::fmi2::models::fin::{ME_CLOSURE_LIMIT, ME_EVENT_CLOSURE};
use lamfin::fmi2::variables::{Causality, Role, Type, Variability};
use lamfin::integrate::{Energy, Simulator};
use lamfin::model::film::{
    closure_norm, closure_residual, film_kinematics, project_closure, FilmLayout, Kinematics,
};
use lamfin::model::state::PROJECTION_TOL;
use lamfin::model::{derivatives, Params, REAL_PARAMS};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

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
    Setup(f64),
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    /// fmi2Reset, fmi2SetupExperiment, fmi2EnterInitializationMode,
    /// fmi2ExitInitializationMode (and, ME, on to continuous-time mode).
    Restart,
    /// A real value to a value reference (any: parameters, input, outputs, unknown ones).
    SetReal(u32, f64),
    /// The input torque.
    SetInput(f64),
    /// Parameter `REAL_PARAMS[k]` at its default times a factor (NaN, 0, -1 among them).
    SetParam(usize, f64),
    /// Reads value references.
    GetReal(Vec<u32>),
    /// fmi2GetReal with a NULL array and a count.
    GetRealNull,
    /// fmi2DoStep at the FMU's time plus an offset (in units of 1e-12 relative, or absolute).
    DoStep(f64, f64),
    GetState(usize),
    SetState(usize),
    FreeState(usize),
    EnterEvent,
    NewDiscrete,
    EnterContinuous,
    SetTime(f64),
    /// The current states moved by a small amount each.
    SetStates(Vec<f64>),
    GetDerivatives,
    CompletedStep,
}

const SLOTS: usize = 3;

use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
/// Calls that returned fmi2OK, steps taken, numbers compared with the reference.
static OKS: AtomicUsize = AtomicUsize::new(0);
static STEPS: AtomicUsize = AtomicUsize::new(0);
static COMPARED: AtomicUsize = AtomicUsize::new(0);
static CALLS: AtomicUsize = AtomicUsize::new(0);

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

fn op(kind: i32, n_vars: u32, nx: usize) -> impl Strategy<Value = Op> {
    let vr = prop_oneof![8 => 0..n_vars, 1 => n_vars..n_vars + 5, 1 => Just(u32::MAX)];
    let vr2 = vr.clone();
    // The other interface's calls are drawn rarely (each one is an error), so that sequences
    // get deep into their own interface's states.
    let (me, cs) = if kind == ME { (6, 1) } else { (1, 6) };
    prop_oneof![
        1 => prop_oneof![Just(0.0), Just(0.5), Just(f64::NAN)].prop_map(Op::Setup),
        1 => Just(Op::EnterInit),
        1 => Just(Op::ExitInit),
        2 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        2 => Just(Op::Restart),
        1 => (vr, value()).prop_map(|(v, x)| Op::SetReal(v, x)),
        6 => prop_oneof![8 => -0.06..0.06f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)]
            .prop_map(Op::SetInput),
        2 => (
            0..REAL_PARAMS.len(),
            prop_oneof![8 => 0.5..2.0f64, 1 => Just(0.0), 1 => Just(-1.0), 1 => Just(f64::NAN)]
        )
            .prop_map(|(k, f)| Op::SetParam(k, f)),
        4 => prop::collection::vec(vr2, 0..4).prop_map(Op::GetReal),
        3 => Just(Op::GetReal(table().state_vr.clone())),
        1 => Just(Op::GetRealNull),
        3 * cs => (
            prop_oneof![12 => Just(0.0), 2 => -1.0..1.0f64, 1 => Just(1e-6), 1 => Just(0.1)],
            prop_oneof![12 => Just(1e-3), 4 => Just(2.5e-3), 1 => Just(0.0), 1 => Just(-1e-3), 1 => Just(f64::NAN)],
        )
            .prop_map(|(o, h)| Op::DoStep(o, h)),
        2 => (0..SLOTS).prop_map(Op::GetState),
        2 => (0..SLOTS).prop_map(Op::SetState),
        1 => (0..SLOTS).prop_map(Op::FreeState),
        me => Just(Op::EnterEvent),
        me => Just(Op::NewDiscrete),
        me => Just(Op::EnterContinuous),
        me => prop_oneof![Just(0.0), Just(0.01), Just(f64::NAN)].prop_map(Op::SetTime),
        me => prop::collection::vec(-1e-5..1e-5f64, nx).prop_map(Op::SetStates),
        me => Just(Op::GetDerivatives),
        me => Just(Op::CompletedStep),
    ]
}

/// What the test knows of the instance: the state machine and the reference run.
#[derive(Clone)]
struct Model {
    kind: i32,
    mode: Mode,
    params: Params,
    input: f64,
    start: f64,
    /// Co-Simulation: the reference simulator and whether the instance evaluated the current
    /// point on it (the evaluation moves the rate solve's warm start). None once the reference
    /// cannot follow (an error, or outputs read before initialisation).
    reference: Option<(Simulator, bool)>,
    /// Model Exchange: the states as set.
    x: Vec<f64>,
    time: f64,
}

impl Model {
    fn new(kind: i32) -> Model {
        let sim = Simulator::new(Params::default(), table().refine).unwrap();
        Model {
            kind,
            mode: Mode::Instantiated,
            params: Params::default(),
            input: 0.0,
            start: 0.0,
            x: sim.state_and_energy().to_vec(),
            reference: Some((sim, false)),
            time: 0.0,
        }
    }
}

/// FMI 2.0's tables (3.2.3, 4.2.4) for the calls used here.
fn allowed(kind: i32, op: &Op, m: Mode) -> bool {
    use Mode::*;
    let me = kind == ME;
    let cs = !me;
    match op {
        Op::Setup(_) | Op::EnterInit => m == Instantiated,
        Op::ExitInit => m == Init,
        Op::Terminate => matches!(m, Event | Continuous | Step),
        Op::Reset | Op::GetState(_) | Op::SetState(_) | Op::FreeState(_) => true,
        Op::Restart => unreachable!("expanded"),
        Op::SetReal(..) | Op::SetInput(_) | Op::SetParam(..) => {
            matches!(m, Instantiated | Init | Event | Continuous | Step)
        }
        Op::GetReal(_) | Op::GetRealNull => {
            matches!(m, Init | Event | Continuous | Step | Terminated | Error)
        }
        Op::DoStep(..) => cs && m == Step,
        Op::EnterEvent | Op::SetTime(_) => me && matches!(m, Event | Continuous),
        Op::NewDiscrete | Op::EnterContinuous => me && m == Event,
        Op::SetStates(_) | Op::CompletedStep => me && m == Continuous,
        Op::GetDerivatives => me && matches!(m, Event | Continuous | Terminated | Error),
    }
}

struct Run {
    inst: Inst,
    model: Model,
    slots: [(C, Option<Model>); SLOTS],
    nvars: u32,
}

impl Drop for Run {
    fn drop(&mut self) {
        for (s, _) in &mut self.slots {
            if !s.is_null() {
                assert_eq!(self.inst.free_state(s), OK);
            }
        }
    }
}

fn fail(msg: String) -> Result<(), TestCaseError> {
    Err(TestCaseError::fail(msg))
}

impl Run {
    /// Performs `op`, checks its status against the model, updates the model.
    fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let i = &self.inst;
        let t = table();
        let m = self.model.mode;
        let ok_here = allowed(self.model.kind, op, m);
        // The status the arguments call for when the call is allowed: Some(OK / ERROR).
        let mut want: Option<St> = Some(OK);
        let got: St;
        let mut next = self.model.clone();
        match op {
            Op::Setup(start) => {
                // SAFETY: a live instance.
                got = unsafe { (i.api.setup_experiment)(i.c, 0, 0.0, *start, 0, 0.0) };
                if start.is_finite() {
                    next.start = *start;
                    next.time = *start;
                    if let Some((s, _)) = &mut next.reference {
                        s.set_time(*start);
                    }
                } else {
                    want = Some(ERROR);
                }
            }
            Op::EnterInit => {
                got = i.enter_init();
                next.mode = Mode::Init;
            }
            Op::ExitInit => {
                got = i.exit_init();
                next.mode = if i.kind == ME {
                    Mode::Event
                } else {
                    Mode::Step
                };
                // Each value valid alone, the set maybe not (the fin thicker than the base).
                if !buildable(&next.params) {
                    want = Some(ERROR);
                } else if next.reference.is_some() {
                    let mut s = Simulator::new(next.params.clone(), t.refine).unwrap();
                    s.set_time(next.start);
                    s.set_input(next.input);
                    next.x = s.state_and_energy().to_vec();
                    next.reference = Some((s, false));
                }
            }
            Op::Terminate => {
                got = i.terminate();
                next.mode = Mode::Terminated;
            }
            Op::Reset => {
                got = i.reset();
                next = Model::new(i.kind);
            }
            Op::SetReal(..) | Op::SetInput(_) | Op::SetParam(..) => {
                let (vr, x) = match op {
                    Op::SetReal(vr, x) => (vr, x),
                    Op::SetInput(x) => (&t.input_vr[0], x),
                    Op::SetParam(k, f) => {
                        let info = &REAL_PARAMS[*k];
                        let vr = t
                            .vars
                            .iter()
                            .find(|v| v.role == Role::Param(*k))
                            .map(|v| &v.vr)
                            .unwrap();
                        (vr, &((info.get)(&Params::default()) * f))
                    }
                    _ => unreachable!(),
                };
                got = i.set(&[*vr], &[*x]);
                match t.get(*vr) {
                    None => want = Some(ERROR),
                    Some(v) if v.ty != Type::Real => want = Some(ERROR),
                    Some(v) => match v.role {
                        Role::Input(_) => {
                            if x.is_finite() {
                                next.input = *x;
                                if let Some((s, e)) = &mut next.reference {
                                    s.set_input(*x);
                                    *e = false;
                                }
                            } else {
                                want = Some(ERROR);
                            }
                        }
                        Role::Param(k) => {
                            let settable = match m {
                                Mode::Instantiated | Mode::Init => true,
                                Mode::Event | Mode::Step => v.variability == Variability::Tunable,
                                _ => false,
                            };
                            let info = &REAL_PARAMS[k];
                            if settable && info.check_value(*x).is_ok() {
                                (info.set)(&mut next.params, *x);
                                let setup = matches!(m, Mode::Instantiated | Mode::Init);
                                if !setup && next.params.validate().is_err() {
                                    want = Some(ERROR);
                                } else if !setup {
                                    if let Some((s, e)) = &mut next.reference {
                                        s.set_params(next.params.clone()).unwrap();
                                        *e = false;
                                    }
                                }
                            } else {
                                want = Some(ERROR);
                            }
                        }
                        _ => want = Some(ERROR),
                    },
                }
                let is_input = t.get(*vr).is_some_and(|v| v.causality == Causality::Input);
                if m == Mode::Continuous && !is_input {
                    want = Some(ERROR);
                }
            }
            Op::GetReal(vrs) => {
                let r = i.get(vrs);
                got = match &r {
                    Ok(_) => OK,
                    Err(s) => *s,
                };
                let bad = vrs
                    .iter()
                    .any(|&v| t.get(v).is_none_or(|v| v.ty != Type::Real));
                let simulated = vrs.iter().any(|&v| {
                    t.get(v).is_some_and(|v| {
                        matches!(
                            v.role,
                            Role::State(_) | Role::Output(_) | Role::Derivative(_)
                        )
                    })
                });
                if bad || (simulated && m == Mode::Init && !buildable(&next.params)) {
                    // (Reading a simulated value builds the simulator: refused parameters.)
                    want = Some(ERROR);
                } else if simulated && m == Mode::Error {
                    want = None; // diagnostics only, as for fmi2GetDerivatives
                }
                if let (Ok(values), false) = (&r, bad) {
                    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                        return fail(format!("GetReal handed out {v}"));
                    }
                    let evaluates = vrs.iter().any(|&v| {
                        matches!(
                            t.vars[v as usize].role,
                            Role::Output(_) | Role::Derivative(_)
                        )
                    });
                    if evaluates && matches!(m, Mode::Init) {
                        // Evaluated on the setup simulator: the reference cannot follow.
                        next.reference = None;
                    }
                    if let (Some((s, e)), true) = (&mut next.reference, i.kind == CS) {
                        if evaluates && !*e && m != Mode::Init {
                            s.evaluate().unwrap();
                            *e = true;
                        }
                        if m != Mode::Init {
                            for (&vr, &got) in vrs.iter().zip(values) {
                                if let Role::State(k) = t.vars[vr as usize].role {
                                    let want = s.state_and_energy()[k];
                                    COMPARED.fetch_add(1, Relaxed);
                                    if got.to_bits() != want.to_bits() {
                                        return fail(format!(
                                            "state {k}: FMU {got} vs reference {want}"
                                        ));
                                    }
                                }
                            }
                        }
                    }
                }
            }
            Op::GetRealNull => {
                // SAFETY: NULL with a count: refused before any read.
                got = unsafe { (i.api.get_real)(i.c, std::ptr::null(), 2, std::ptr::null_mut()) };
                want = Some(ERROR);
            }
            Op::DoStep(offset, h) => {
                let now = next.reference.as_ref().map_or(f64::NAN, |(s, _)| s.time());
                let tc = if *offset == 0.0 {
                    now
                } else if offset.abs() < 1.0 && *offset != 1e-6 && *offset != 0.1 {
                    now * (1.0 + offset * 1e-12)
                } else {
                    now + offset
                };
                got = i.step(tc, *h);
                let tol = 1e-9 * now.abs().max(h.abs()).max(1e-3);
                if !(h.is_finite() && *h > 0.0 && (tc - now).abs() <= tol) {
                    want = Some(ERROR);
                } else if let Some((s, e)) = &mut next.reference {
                    s.set_time(tc);
                    s.advance(*h).unwrap();
                    *e = false;
                } else {
                    want = None;
                }
            }
            Op::GetState(k) => {
                got = i.get_state(&mut self.slots[*k].0);
                self.slots[*k].1 = Some(self.model.clone());
            }
            Op::SetState(k) => {
                got = i.set_state(self.slots[*k].0);
                match &self.slots[*k].1 {
                    None => want = Some(ERROR),
                    Some(saved) if saved.params.validate().is_err() => want = Some(ERROR),
                    Some(saved) => {
                        let keep = next.mode;
                        next = saved.clone();
                        next.mode = if keep == Mode::Error {
                            saved.mode
                        } else {
                            keep
                        };
                        if keep != Mode::Error && keep != saved.mode {
                            // Same numbers, another mode: the reference's evaluation flag
                            // is the saved one; nothing else to follow.
                        }
                    }
                }
            }
            Op::FreeState(k) => {
                got = i.free_state(&mut self.slots[*k].0);
                self.slots[*k].1 = None;
                if !self.slots[*k].0.is_null() {
                    return fail("FreeFMUstate left the slot set".into());
                }
            }
            Op::EnterEvent => {
                got = i.enter_event();
                next.mode = Mode::Event;
            }
            Op::NewDiscrete => {
                got = i.new_discrete_states();
                if ok_here {
                    // Event mode projects the film if its loop closure drifted past the event
                    // threshold (the model follows with the library's projection), and refuses
                    // a torn loop. Without a reference the states are not known exactly.
                    match (&next.reference, closure_of(&next.params, &next.x)) {
                        (None, _) => want = None,
                        (Some(_), r) if r.is_nan() || r > ME_CLOSURE_LIMIT => want = Some(ERROR),
                        (Some(_), r) if r > ME_EVENT_CLOSURE => {
                            let f = FilmLayout::new(&next.params, t.refine);
                            let ns = next.x.len() - WORKS.len();
                            project_closure(&f, &mut next.x[2..ns], PROJECTION_TOL);
                        }
                        _ => {}
                    }
                }
            }
            Op::EnterContinuous => {
                got = i.enter_ct();
                next.mode = Mode::Continuous;
            }
            Op::SetTime(tt) => {
                // SAFETY: a live instance.
                got = unsafe { (i.api.set_time)(i.c, *tt) };
                if tt.is_finite() {
                    next.time = *tt;
                } else {
                    want = Some(ERROR);
                }
            }
            Op::SetStates(dx) => {
                let x: Vec<f64> = next.x.iter().zip(dx).map(|(a, b)| a + b).collect();
                got = i.set_states(&x);
                next.x = x;
            }
            Op::GetDerivatives => {
                let r = i.derivatives();
                got = match &r {
                    Ok(_) => OK,
                    Err(s) => *s,
                };
                if m == Mode::Error {
                    // Diagnostics only (FMI 2.0): the point may not evaluate (parameters still
                    // pending from setup, say); either way never a NaN.
                    want = None;
                }
                if let Ok(dx) = &r {
                    if let Some(v) = dx.iter().find(|v| !v.is_finite()) {
                        return fail(format!("GetDerivatives handed out {v}"));
                    }
                }
                if let (Ok(dx), Some(_)) = (&r, &next.reference) {
                    // The reference: the library's derivatives at the point, cold-started.
                    let s = Simulator::new(next.params.clone(), t.refine).unwrap();
                    let mut ws = s.workspace().clone();
                    ws.solver.u.fill(0.0);
                    let mut want_dx = vec![0.0; dx.len()];
                    // The plant's derivatives, then the works': the powers.
                    let ns = next.x.len() - WORKS.len();
                    let (plant, works) = want_dx.split_at_mut(ns);
                    derivatives(s.model(), &next.x[..ns], next.input, &mut ws, plant).unwrap();
                    works.copy_from_slice(&Energy::rates(&ws.powers));
                    let same = dx
                        .iter()
                        .zip(&want_dx)
                        .all(|(a, b)| a.to_bits() == b.to_bits());
                    COMPARED.fetch_add(dx.len(), Relaxed);
                    if !same {
                        return fail("ME derivatives differ from the library's".into());
                    }
                }
            }
            Op::Restart => unreachable!("expanded"),
            Op::CompletedStep => {
                let (mut a, mut b) = (7, 7);
                // SAFETY: two valid flags.
                got = unsafe { (i.api.completed_step)(i.c, 1, &mut a, &mut b) };
                // An event exactly when the loop closure drifted past the event threshold;
                // fmi2Error for a torn loop; never termination.
                let r = closure_of(&next.params, &next.x);
                if ok_here && next.reference.is_some() {
                    if r.is_nan() || r > ME_CLOSURE_LIMIT {
                        want = Some(ERROR);
                    } else if got == OK && (a != 0) != (r > ME_EVENT_CLOSURE) {
                        return fail(format!(
                            "CompletedIntegratorStep: enterEventMode = {a} at closure residual {r:e} m"
                        ));
                    }
                } else if ok_here {
                    want = None;
                }
                if got == OK && b != 0 {
                    return fail("CompletedIntegratorStep asked for termination".into());
                }
            }
        }
        let expected = if ok_here { want } else { Some(ERROR) };
        if let Some(w) = expected {
            if got != w {
                return fail(format!(
                    "{op:?} in {m:?}: status {got}, want {w} (log: {:?})",
                    i.last_error()
                ));
            }
        }
        CALLS.fetch_add(1, Relaxed);
        if got == OK {
            OKS.fetch_add(1, Relaxed);
            if matches!(op, Op::DoStep(..)) {
                STEPS.fetch_add(1, Relaxed);
            }
            self.model = next;
        } else if got == ERROR {
            let msg = i.last_error().unwrap_or_default();
            if msg.is_empty() {
                return fail(format!("{op:?}: fmi2Error without a message"));
            }
            self.model.mode = Mode::Error;
            self.model.reference = None;
        } else {
            return fail(format!("{op:?}: unexpected status {got}"));
        }
        let _ = self.nvars;
        Ok(())
    }
}

/// Whether the instance accepts `p` to build its simulator: each value in range, the set
/// consistent, and the initial film shape closing (FMU documentation, "Errors").
/// The film loop closure residual of the ME states `x` under parameters `p` [m].
fn closure_of(p: &Params, x: &[f64]) -> f64 {
    let f = FilmLayout::new(p, table().refine);
    let mut kin = Kinematics::new(&f);
    film_kinematics(&f, &x[2..x.len() - WORKS.len()], &mut kin);
    closure_norm(&f, &closure_residual(&f, &kin))
}

fn buildable(p: &Params) -> bool {
    p.validate().is_ok()
        && Simulator::new(p.clone(), table().refine)
            .is_ok_and(|s| s.closure_max() <= lamfin::integrate::simulator::CLOSURE_LIMIT)
}

fn cases() -> u32 {
    std::env::var("LAMFIN_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000)
}

fn sequences(kind: i32) {
    let t = table();
    let nvars = t.vars.len() as u32;
    let nx = t.n_states();
    // A fixed seed, so that CI runs the same sequences every time; LAMFIN_PROPTEST_SEED
    // draws others.
    let seed: u64 = std::env::var("LAMFIN_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_261_212);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..12].copy_from_slice(&kind.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: cases(),
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    );
    // Sequences start from the beginning of a simulation half the time, to reach the
    // stepping states often.
    let prefix = prop_oneof![
        1 => Just(vec![]),
        2 => Just(vec![Op::Setup(0.0), Op::EnterInit, Op::ExitInit]),
        1 => Just(vec![
            Op::Setup(0.0),
            Op::EnterInit,
            Op::ExitInit,
            Op::NewDiscrete,
            Op::EnterContinuous,
        ]),
    ];
    let strategy = (prefix, prop::collection::vec(op(kind, nvars, nx), 1..40));
    let count = std::cell::Cell::new(0u64);
    let result = runner.run(&strategy, |(prefix, ops)| {
        count.set(count.get() + 1);
        let mut run = Run {
            inst: Inst::new(kind, false),
            model: Model::new(kind),
            slots: [
                (std::ptr::null_mut(), None),
                (std::ptr::null_mut(), None),
                (std::ptr::null_mut(), None),
            ],
            nvars,
        };
        for op in prefix.iter().chain(&ops) {
            if let Op::Restart = op {
                run.apply(&Op::Reset)?;
                run.apply(&Op::Setup(0.0))?;
                run.apply(&Op::EnterInit)?;
                run.apply(&Op::ExitInit)?;
                if kind == ME {
                    run.apply(&Op::NewDiscrete)?;
                    run.apply(&Op::EnterContinuous)?;
                }
            } else {
                run.apply(op)?;
            }
        }
        // Every sequence ends by reading all the states (against the reference if legal).
        run.apply(&Op::GetReal(run.inst.t.state_vr.clone()))?;
        Ok(())
    });
    eprintln!(
        "{} random sequences ({} cases) on {}; so far in this process: {} calls, {} fmi2OK, {} steps, {} numbers equal to the reference",
        count.get(),
        cases(),
        if kind == ME { "ME" } else { "CS" },
        CALLS.load(Relaxed),
        OKS.load(Relaxed),
        STEPS.load(Relaxed),
        COMPARED.load(Relaxed),
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn random_co_simulation_call_sequences_follow_the_state_machine_and_the_reference() {
    sequences(CS);
}

#[test]
fn random_model_exchange_call_sequences_follow_the_state_machine_and_the_reference() {
    sequences(ME);
}
