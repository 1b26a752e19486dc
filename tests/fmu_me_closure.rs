//! Model Exchange holds the film's loop closure through the C API: an importer's integrator
//! (here explicit Euler and the classical RK4, written against the raw function pointers) calls
//! fmi2CompletedIntegratorStep after every step; past `ME_EVENT_CLOSURE` it is asked for an
//! event, fmi2NewDiscreteStates projects the film back onto the closure manifold and says so
//! (valuesOfContinuousStatesChanged), a loop torn beyond `ME_CLOSURE_LIMIT` is fmi2Error with
//! the cause in the log, and FMU states round-trip exactly across the projection.

mod fmu_common;

use fmu_common::*;
use lamfin::fmi2::models::fin::{ME_CLOSURE_LIMIT, ME_EVENT_CLOSURE, ME_PROJECTION_ACCEPT};
use std::ffi::c_char;

/// An initialised ME instance in continuous-time mode, with the input set.
fn me(tau: f64) -> Inst {
    let i = Inst::new(ME, true);
    i.init();
    assert_eq!(i.set1("tau_A", tau), OK);
    let mut info = EventInfo::default();
    // SAFETY: a live instance and a valid eventInfo.
    assert_eq!(unsafe { (i.api.new_discrete_states)(i.c, &mut info) }, OK);
    assert_eq!(
        info.values_changed, 0,
        "the initial state is closed already"
    );
    assert_eq!(i.enter_ct(), OK);
    i
}

/// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
fn completed(i: &Inst) -> (St, i32, i32) {
    let (mut enter, mut term) = (7, 7);
    // SAFETY: a live instance and two valid flags.
    let s = unsafe { (i.api.completed_step)(i.c, 1, &mut enter, &mut term) };
    (s, enter, term)
}

fn new_discrete(i: &Inst) -> (St, EventInfo) {
    let mut info = EventInfo::default();
    // SAFETY: a live instance and a valid eventInfo.
    let s = unsafe { (i.api.new_discrete_states)(i.c, &mut info) };
    (s, info)
}

fn set_time(i: &Inst, t: f64) {
    // SAFETY: a live instance.
    assert_eq!(unsafe { (i.api.set_time)(i.c, t) }, OK);
}

/// The derivatives at (t, x).
fn rhs(i: &Inst, t: f64, x: &[f64]) -> Vec<f64> {
    set_time(i, t);
    assert_eq!(i.set_states(x), OK);
    i.derivatives()
        .unwrap_or_else(|s| panic!("fmi2GetDerivatives: {s} ({:?})", i.last_error()))
}

/// One explicit Euler step, or one RK4 step, from (t, x) by h; sets the new state.
fn step(i: &Inst, rk4: bool, t: f64, x: &[f64], h: f64) -> Vec<f64> {
    let axpy = |a: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(k).map(|(a, k)| a + s * k).collect()
    };
    let x1 = if rk4 {
        let k1 = rhs(i, t, x);
        let k2 = rhs(i, t + h / 2.0, &axpy(x, &k1, h / 2.0));
        let k3 = rhs(i, t + h / 2.0, &axpy(x, &k2, h / 2.0));
        let k4 = rhs(i, t + h, &axpy(x, &k3, h));
        (0..x.len())
            .map(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]))
            .collect()
    } else {
        axpy(x, &rhs(i, t, x), h)
    };
    set_time(i, t + h);
    assert_eq!(i.set_states(&x1), OK);
    x1
}

/// Runs an importer's loop for `n` steps of `h` from the instance's state at `t`: after every
/// step fmi2CompletedIntegratorStep, and if it asks, an event (projection). Returns the time,
/// the state and the number of events.
fn integrate(i: &Inst, rk4: bool, mut t: f64, h: f64, n: usize) -> (f64, Vec<f64>, usize) {
    let mut x = i.states().unwrap();
    let mut events = 0;
    for _ in 0..n {
        x = step(i, rk4, t, &x, h);
        t += h;
        let (s, enter, term) = completed(i);
        assert_eq!(s, OK, "at t = {t}: {:?}", i.last_error());
        assert_eq!(term, 0);
        if enter != 0 {
            events += 1;
            assert_eq!(i.enter_event(), OK);
            let (s, info) = new_discrete(i);
            assert_eq!(s, OK, "{:?}", i.last_error());
            assert_eq!(info.values_changed, 1);
            assert!(closure(i) <= ME_PROJECTION_ACCEPT);
            assert_eq!(i.enter_ct(), OK);
            x = i.states().unwrap();
        }
    }
    (t, x, events)
}

/// The closure residual output at the current point [m].
fn closure(i: &Inst) -> f64 {
    i.get1("closure_residual")
        .unwrap_or_else(|s| panic!("closure_residual: {s} ({:?})", i.last_error()))
}

/// The state with film joint `j` (0-based among the film angles) turned by `d` rad.
fn bent(x: &[f64], j: usize, d: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    y[2 + j] += d;
    y
}

#[test]
fn explicit_integrators_under_a_torque_keep_the_closure_and_project_when_asked() {
    for rk4 in [false, true] {
        let i = me(0.02);
        // Small steps: the integrator holds the closure (Baumgarte), so it is never asked.
        let (t, _, events) = integrate(&i, rk4, 0.0, 1e-4, 200);
        let r = closure(&i);
        eprintln!("rk4 = {rk4}: t = {t:.4} s, closure {r:e} m, {events} events");
        assert!(r < ME_EVENT_CLOSURE, "{r:e}");
        // Off the manifold by more than the threshold (not torn): one event, then on again.
        let x = i.states().unwrap();
        let y = bent(&x, 5, 2e-4);
        assert_eq!(i.set_states(&y), OK);
        let r = closure(&i);
        assert!(r > ME_EVENT_CLOSURE && r < ME_CLOSURE_LIMIT, "{r:e}");
        let (s, enter, term) = completed(&i);
        assert_eq!((s, enter, term), (OK, 1, 0), "residual {r:e}");
        assert!(i
            .logs
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.message.contains("event requested")));
        assert_eq!(i.enter_event(), OK);
        let (s, info) = new_discrete(&i);
        assert_eq!(s, OK, "{:?}", i.last_error());
        assert_eq!(info.values_changed, 1);
        assert_eq!(info.new_discrete_states_needed, 0);
        assert_eq!(info.terminate_simulation, 0);
        let z = i.states().unwrap();
        let after = closure(&i);
        eprintln!("projection: {r:e} m -> {after:e} m");
        assert!(after <= ME_PROJECTION_ACCEPT, "{after:e}");
        // Only the film angles move, and by about the perturbation.
        assert_eq!(z[..2], y[..2]);
        let moved = z
            .iter()
            .zip(&y)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(moved > 0.0 && moved < 2e-4, "{moved:e}");
        // A second iteration has nothing left to do.
        let (s, info) = new_discrete(&i);
        assert_eq!((s, info.values_changed), (OK, 0));
        assert_eq!(i.states().unwrap(), z);
        assert_eq!(i.enter_ct(), OK);
        // And the loop goes on.
        let (_, _, events) = integrate(&i, rk4, t, 1e-4, 50);
        assert_eq!(events, 0);
        assert!(closure(&i) < ME_EVENT_CLOSURE);
    }
}

#[test]
fn large_euler_steps_are_pulled_back_by_events() {
    // Explicit Euler at 1 ms, through the fin's contact with the film: its first-order error
    // drifts the closure past the threshold now and then; every drift is projected away.
    let i = me(0.04);
    let x0 = i.states().unwrap();
    let (t, x, events) = integrate(&i, false, 0.0, 1e-3, 300);
    let r = closure(&i);
    let bent = x[2..]
        .iter()
        .zip(&x0[2..])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!(
        "Euler at 1 ms to t = {t:.3} s: theta {:.4} rad, film bent by up to {bent:.3e} rad, {events} events, closure {r:e} m",
        x[0]
    );
    // The fin pushed the film (contact), and Euler's drift called for events.
    assert!(bent > 1e-2, "{bent:e}");
    assert!(events > 0);
    assert!(r <= ME_EVENT_CLOSURE, "{r:e}");
}

#[test]
fn a_torn_loop_is_an_error_with_its_cause() {
    // In continuous-time mode, fmi2CompletedIntegratorStep refuses it.
    let i = me(0.0);
    let x = i.states().unwrap();
    let torn = bent(&x, 10, 0.3);
    assert_eq!(i.set_states(&torn), OK);
    let (s, _, _) = completed(&i);
    assert_eq!(s, ERROR);
    let msg = i.last_error().unwrap();
    assert!(
        msg.contains("fmi2CompletedIntegratorStep") && msg.contains("torn"),
        "{msg}"
    );
    assert!(msg.contains(&format!("{ME_CLOSURE_LIMIT:e}")), "{msg}");
    assert_eq!(i.enter_event(), ERROR, "the instance is in Error");

    // In event mode (the importer did not ask), fmi2NewDiscreteStates refuses it and leaves the
    // state as it was.
    let i = me(0.0);
    assert_eq!(i.set_states(&torn), OK);
    assert_eq!(i.enter_event(), OK);
    let (s, _) = new_discrete(&i);
    assert_eq!(s, ERROR);
    let msg = i.last_error().unwrap();
    assert!(
        msg.contains("fmi2NewDiscreteStates") && msg.contains("torn"),
        "{msg}"
    );
    assert_eq!(i.states().unwrap(), torn);
}

#[test]
fn completed_integrator_step_checks_its_arguments_and_state() {
    let i = me(0.0);
    let mut flag = 0;
    // SAFETY: NULL flags are refused before any write.
    let s = unsafe { (i.api.completed_step)(i.c, 1, std::ptr::null_mut(), &mut flag) };
    assert_eq!(s, ERROR);
    assert!(i.last_error().unwrap().contains("enterEventMode is NULL"));

    let i = me(0.0);
    // SAFETY: as above.
    let s = unsafe { (i.api.completed_step)(i.c, 1, &mut flag, std::ptr::null_mut()) };
    assert_eq!(s, ERROR);
    assert!(i
        .last_error()
        .unwrap()
        .contains("terminateSimulation is NULL"));

    // Continuous-time mode only.
    let i = me(0.0);
    assert_eq!(i.enter_event(), OK);
    assert_eq!(completed(&i).0, ERROR);
    assert!(i
        .last_error()
        .unwrap()
        .contains("not allowed in state EventMode"));
}

fn serialize(i: &Inst, s: C) -> Vec<c_char> {
    let mut n = 0;
    // SAFETY: a live state and a valid size slot.
    assert_eq!(unsafe { (i.api.serialized_size)(i.c, s, &mut n) }, OK);
    let mut b = vec![0 as c_char; n];
    // SAFETY: room for n bytes.
    assert_eq!(unsafe { (i.api.serialize)(i.c, s, b.as_mut_ptr(), n) }, OK);
    b
}

#[test]
fn fmu_states_round_trip_exactly_across_a_projection() {
    let i = me(0.03);
    let (t, _, _) = integrate(&i, true, 0.0, 1e-4, 20);
    let y = bent(&i.states().unwrap(), 3, -3e-4);
    assert_eq!(i.set_states(&y), OK);
    let d_before = i.derivatives().unwrap();
    let mut saved: C = std::ptr::null_mut();
    assert_eq!(i.get_state(&mut saved), OK);
    let bytes = serialize(&i, saved);

    // The event and a few steps after it.
    assert_eq!(completed(&i).1, 1);
    assert_eq!(i.enter_event(), OK);
    assert_eq!(new_discrete(&i).1.values_changed, 1);
    let projected = i.states().unwrap();
    let d_projected = i.derivatives().unwrap();
    assert_eq!(i.enter_ct(), OK);
    let (_, x_end, _) = integrate(&i, true, t, 1e-4, 10);

    // Restored (the live state, then the deserialised bytes): the same numbers, bit for bit.
    let mut restored: C = std::ptr::null_mut();
    // SAFETY: the bytes written by fmi2SerializeFMUstate and a valid slot.
    let s = unsafe { (i.api.deserialize)(i.c, bytes.as_ptr(), bytes.len(), &mut restored) };
    assert_eq!(s, OK);
    for state in [saved, restored] {
        assert_eq!(i.set_state(state), OK);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&i.states().unwrap()), bits(&y));
        assert_eq!(bits(&i.derivatives().unwrap()), bits(&d_before));
        assert_eq!(completed(&i).1, 1);
        assert_eq!(i.enter_event(), OK);
        assert_eq!(new_discrete(&i).1.values_changed, 1);
        assert_eq!(bits(&i.states().unwrap()), bits(&projected));
        assert_eq!(bits(&i.derivatives().unwrap()), bits(&d_projected));
        assert_eq!(i.enter_ct(), OK);
        let (_, x, _) = integrate(&i, true, t, 1e-4, 10);
        assert_eq!(bits(&x), bits(&x_end));
    }
    assert_eq!(i.free_state(&mut saved), OK);
    assert_eq!(i.free_state(&mut restored), OK);
}
