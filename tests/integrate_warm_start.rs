//! The simulator's two reuses of earlier work, checked against runs without them:
//!
//! - the first-stage reuse: a step after `evaluate()` takes that evaluation as its first stage
//!   (one evaluation fewer) and gives the bits it gives without it; a change of input or state
//!   in between voids it;
//! - the warm-start extrapolation from the rates of the two latest stage times
//!   ([`RateHistory`]): independent of how a master sums its times, carried by snapshots, and
//!   cheaper for the rate solver than the last solution as the warm start.

use lamfin::integrate::simulator::{RateHistory, Snapshot, N_ENERGY};
use lamfin::integrate::{Energy, Simulator};
use lamfin::model::{Integrator, Params};
use lamfin::servo::Servo;

const H: f64 = 1e-3;

fn sim(integrator: Integrator) -> Simulator {
    Simulator::new(
        Params {
            integrator,
            ..Params::default()
        },
        1,
    )
    .unwrap()
}

/// The chapter's servo's torque at the simulator's current point, at time `k H`.
fn servo_torque(s: &Simulator, k: usize) -> f64 {
    Servo::default().torque(k as f64 * H, s.state()[0], s.state()[1])
}

/// State and energy accumulators, as bits.
fn bits(s: &Simulator) -> Vec<u64> {
    s.state()
        .iter()
        .chain(&s.energy().terms())
        .map(|x| x.to_bits())
        .collect()
}

/// `steps` servo steps of `H` from `k0`; with `read`, the outputs are evaluated before each.
fn run_servo(s: &mut Simulator, k0: usize, steps: usize, read: bool) {
    for k in k0..k0 + steps {
        s.set_input(servo_torque(s, k));
        if read {
            s.evaluate().unwrap();
        }
        s.advance(H).unwrap();
    }
}

/// Stages per internal step of the fixed-step methods.
fn stages(integrator: Integrator) -> u64 {
    match integrator {
        Integrator::RkGill | Integrator::Rk4 => 4,
        Integrator::Dopri5 => 7,
    }
}

/// Rounding-level agreement, where the warm start of a rate solve differs (an input or state
/// changed after `evaluate()` moved it).
const ROUNDING: f64 = 1e-12;

fn assert_close(a: &Simulator, b: &Simulator, what: &str) {
    let g = gap(a, b);
    assert!(g < ROUNDING, "{what}: states differ by {g:e} (relative)");
    // Relative to the account's largest term: some terms are rounding noise themselves.
    let (ea, eb) = (energies(a), energies(b));
    let scale = ea.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in ea.iter().zip(&eb).enumerate() {
        assert!(
            (x - y).abs() <= ROUNDING * scale,
            "{what}: energy term {i}: {x:e} against {y:e}"
        );
    }
}

fn energies(s: &Simulator) -> [f64; N_ENERGY] {
    s.energy().terms()
}

/// The integrated powers, in the energy account's order.
fn powers(s: &mut Simulator) -> [f64; N_ENERGY] {
    Energy::rates(&s.evaluate().unwrap().powers)
}

#[test]
fn the_energy_account_integrates_the_powers() {
    // Over one short step, each term grows by the trapezoid of its power at the step's ends
    // (to a part in a thousand, against a step that is small for the motion).
    for integrator in Integrator::ALL {
        let mut s = sim(integrator);
        s.set_swim_speed(0.1);
        run_servo(&mut s, 0, 100, false);
        let h = 1e-5;
        let (e0, p0) = (energies(&s), powers(&mut s));
        s.advance(h).unwrap();
        let (e1, p1) = (energies(&s), powers(&mut s));
        let mut checked = 0;
        for i in 0..e0.len() {
            let (de, trap) = (e1[i] - e0[i], 0.5 * h * (p0[i] + p1[i]));
            if p0[i].abs().max(p1[i].abs()) < 1e-12 {
                continue;
            }
            checked += 1;
            assert!(
                (de - trap).abs() <= 1e-3 * trap.abs() + 1e-3 * h * p0[i].abs().max(p1[i].abs()),
                "{integrator:?} term {i}: gained {de:e}, trapezoid {trap:e}"
            );
        }
        assert!(
            checked >= 4,
            "{integrator:?}: only {checked} powers are not zero"
        );
    }
}

/// A test found this false at first: `evaluate_into` did not record its film rates into the
/// warm-start history, which the step's own first stage does, so the last stage after
/// `evaluate()` started Newton elsewhere and the results differed in the last bits. It now
/// warm-starts and records as the first stage would.
#[test]
fn a_step_after_evaluate_gives_the_same_bits_with_one_evaluation_fewer() {
    for integrator in Integrator::ALL {
        let (mut plain, mut read) = (sim(integrator), sim(integrator));
        for k in 0..50 {
            plain.set_input(servo_torque(&plain, k));
            read.set_input(servo_torque(&read, k));
            let before = read.stats().evaluations;
            read.evaluate().unwrap();
            assert_eq!(
                read.stats().evaluations,
                before + 1,
                "evaluate() counts one"
            );
            read.advance(H).unwrap();
            plain.advance(H).unwrap();
            assert_eq!(
                bits(&read),
                bits(&plain),
                "{integrator:?} step {k}: reading the outputs changed the step"
            );
            if integrator != Integrator::Dopri5 {
                // evaluate() + one step: the step's first stage is the evaluation.
                assert_eq!(
                    read.stats().evaluations - before,
                    stages(integrator),
                    "{integrator:?} step {k}: evaluate() + advance is not {} evaluations",
                    stages(integrator)
                );
            }
        }
        assert_eq!(read.stats().steps, plain.stats().steps);
        assert_eq!(read.stats().rejected, plain.stats().rejected);
        // Per accepted first attempt the reuse saves exactly the evaluation that was added.
        if integrator != Integrator::Dopri5 {
            assert_eq!(read.stats().evaluations, plain.stats().evaluations);
            assert_eq!(plain.stats().evaluations, 50 * stages(integrator));
        }
    }
}

#[test]
fn a_step_after_evaluate_takes_one_evaluation_fewer_and_the_same_numbers() {
    for integrator in Integrator::ALL {
        let (mut plain, mut read) = (sim(integrator), sim(integrator));
        for k in 0..50 {
            plain.set_input(servo_torque(&plain, k));
            read.set_input(servo_torque(&read, k));
            let before = read.stats().evaluations;
            read.evaluate().unwrap();
            assert_eq!(
                read.stats().evaluations,
                before + 1,
                "evaluate() counts one"
            );
            read.advance(H).unwrap();
            plain.advance(H).unwrap();
            assert_close(&read, &plain, &format!("{integrator:?} step {k}"));
            if integrator != Integrator::Dopri5 {
                // evaluate() + one step: the step's first stage is the evaluation.
                assert_eq!(
                    read.stats().evaluations - before,
                    stages(integrator),
                    "{integrator:?} step {k}: evaluate() + advance is not {} evaluations",
                    stages(integrator)
                );
            }
        }
        assert_eq!(read.stats().steps, plain.stats().steps);
        if integrator != Integrator::Dopri5 {
            assert_eq!(read.stats().evaluations, plain.stats().evaluations);
            assert_eq!(plain.stats().evaluations, 50 * stages(integrator));
        } else {
            // Every attempt of a step (a retry after a rejection or a contact onset too) starts
            // from the evaluation: at least one fewer per step, so no more in all with the 50
            // evaluate() calls.
            assert_eq!(read.stats().rejected, plain.stats().rejected);
            assert!(read.stats().evaluations <= plain.stats().evaluations);
        }
    }
}

#[test]
fn two_evaluations_in_a_row_are_both_counted_and_the_step_reuses_the_last() {
    let (mut plain, mut read) = (sim(Integrator::RkGill), sim(Integrator::RkGill));
    run_servo(&mut plain, 0, 20, false);
    run_servo(&mut read, 0, 20, false);
    let k = 20;
    plain.set_input(servo_torque(&plain, k));
    read.set_input(servo_torque(&read, k));
    let before = read.stats().evaluations;
    read.evaluate().unwrap();
    read.evaluate().unwrap();
    read.advance(H).unwrap();
    plain.advance(H).unwrap();
    assert_eq!(read.stats().evaluations - before, 2 + 3);
    assert_close(&read, &plain, "after two evaluations");
}

#[test]
fn the_first_stage_is_reused_by_one_step_only() {
    // A second step after evaluate() + step evaluates all its stages (the state moved).
    let (mut plain, mut read) = (sim(Integrator::RkGill), sim(Integrator::RkGill));
    run_servo(&mut plain, 0, 20, false);
    run_servo(&mut read, 0, 20, false);
    read.evaluate().unwrap();
    let before = read.stats().evaluations;
    read.advance(2.0 * H).unwrap();
    plain.advance(2.0 * H).unwrap();
    assert_eq!(read.stats().evaluations - before, 3 + 4);
    assert_close(&read, &plain, "two steps");
}

#[test]
fn an_input_changed_after_evaluate_voids_the_reuse() {
    for integrator in Integrator::ALL {
        let (mut plain, mut read, mut stale) = (sim(integrator), sim(integrator), sim(integrator));
        for s in [&mut plain, &mut read, &mut stale] {
            run_servo(s, 0, 30, false);
        }
        // The old input, read; then a new one before the step (as a master sets its inputs
        // after reading the outputs).
        let old = servo_torque(&read, 30);
        let new = -old;
        read.set_input(old);
        read.evaluate().unwrap();
        read.set_input(new);
        plain.set_input(new);
        stale.set_input(old);
        let before = read.stats().evaluations;
        read.advance(H).unwrap();
        plain.advance(H).unwrap();
        stale.advance(H).unwrap();
        assert_close(
            &read,
            &plain,
            &format!("{integrator:?}: the step used the evaluation at the old input"),
        );
        assert!(
            gap(&plain, &stale) > 1e6 * ROUNDING,
            "the input does not matter here"
        );
        if integrator != Integrator::Dopri5 {
            assert_eq!(read.stats().evaluations - before, stages(integrator));
        }
        // The same with the swimming speed.
        let (mut plain, mut read) = (plain.clone(), plain);
        read.evaluate().unwrap();
        read.set_swim_speed(0.2);
        plain.set_swim_speed(0.2);
        read.advance(H).unwrap();
        plain.advance(H).unwrap();
        assert_close(&read, &plain, &format!("{integrator:?}: swim speed"));
        assert_eq!(read.stats().evaluations, plain.stats().evaluations + 1);
    }
}

#[test]
fn a_state_set_after_evaluate_voids_the_reuse() {
    for integrator in Integrator::ALL {
        let (mut plain, mut read) = (sim(integrator), sim(integrator));
        run_servo(&mut plain, 0, 30, false);
        run_servo(&mut read, 0, 30, false);
        read.set_input(servo_torque(&read, 30));
        plain.set_input(servo_torque(&plain, 30));
        read.evaluate().unwrap();
        let mut y = read.state().to_vec();
        y[1] += 0.5; // the fin's rate
        read.set_state(&y);
        plain.set_state(&y);
        let before = read.stats().evaluations;
        read.advance(H).unwrap();
        plain.advance(H).unwrap();
        assert_close(
            &read,
            &plain,
            &format!("{integrator:?}: the step used the evaluation at the old state"),
        );
        if integrator != Integrator::Dopri5 {
            assert_eq!(read.stats().evaluations - before, stages(integrator));
        }
    }
}

#[test]
fn params_and_solver_changed_after_evaluate_void_the_reuse() {
    let (mut plain, mut read) = (sim(Integrator::RkGill), sim(Integrator::RkGill));
    run_servo(&mut plain, 0, 30, false);
    run_servo(&mut read, 0, 30, false);
    read.evaluate().unwrap();
    let p = Params {
        ei: 10.0 * plain.model().params.ei,
        ..plain.model().params.clone()
    };
    read.set_params(p.clone()).unwrap();
    plain.set_params(p).unwrap();
    read.advance(H).unwrap();
    plain.advance(H).unwrap();
    assert_close(&read, &plain, "parameters");
    assert_eq!(read.stats().evaluations, plain.stats().evaluations + 1);

    read.evaluate().unwrap();
    read.use_dense_rate_solver(true);
    plain.use_dense_rate_solver(true);
    read.advance(H).unwrap();
    plain.advance(H).unwrap();
    assert_eq!(read.stats().evaluations, plain.stats().evaluations + 2);
    assert_close(&read, &plain, "dense solver");
}

#[test]
fn a_restore_after_evaluate_voids_the_reuse() {
    let mut s = sim(Integrator::RkGill);
    run_servo(&mut s, 0, 30, false);
    let snap = s.snapshot();
    run_servo(&mut s, 30, 5, false);
    s.evaluate().unwrap();
    s.restore(&snap).unwrap();
    let mut fresh = sim(Integrator::RkGill);
    fresh.restore(&snap).unwrap();
    run_servo(&mut s, 30, 5, false);
    run_servo(&mut fresh, 30, 5, false);
    assert_eq!(bits(&s), bits(&fresh));
}

#[test]
fn setting_the_time_to_k_h_before_each_step_changes_no_bit() {
    // A master's communication points k H differ from the simulator's sums of H in the last
    // bits; the extrapolation's ratio must not see it.
    // (Fixed-step methods: Dormand-Prince's last step to t + H is t + H - t long, which
    // depends on the bits of t anyway.)
    for integrator in [Integrator::RkGill, Integrator::Rk4] {
        let (mut summed, mut master) = (sim(integrator), sim(integrator));
        let mut differed = 0;
        for k in 0..300 {
            if summed.time() != k as f64 * H {
                differed += 1;
            }
            master.set_time(k as f64 * H);
            summed.set_input(servo_torque(&summed, k));
            master.set_input(servo_torque(&master, k));
            summed.advance(H).unwrap();
            master.advance(H).unwrap();
            assert_eq!(bits(&summed), bits(&master), "{integrator:?} step {k}");
        }
        // Else the test shows nothing.
        assert!(differed > 0, "the summed times are all k H");
    }
}

#[test]
fn a_snapshot_carries_the_warm_start_history() {
    for integrator in Integrator::ALL {
        let mut s = sim(integrator);
        run_servo(&mut s, 0, 80, false);
        let snap = s.snapshot();
        assert!(
            snap.history.times.iter().all(|t| t.is_finite())
                && snap.history.rates.iter().all(|u| !u.is_empty()),
            "{integrator:?}: no history after 80 steps: {:?}",
            snap.history.times
        );
        run_servo(&mut s, 80, 40, false);

        let mut fresh = sim(integrator);
        fresh.restore(&snap).unwrap();
        assert_eq!(fresh.snapshot(), snap);
        run_servo(&mut fresh, 80, 40, false);
        assert_eq!(bits(&fresh), bits(&s), "{integrator:?}: restored run");

        // Without the history the continuation is (slightly) different: the history matters.
        let mut forgetful = sim(integrator);
        forgetful
            .restore(&Snapshot {
                history: RateHistory::empty(),
                ..snap.clone()
            })
            .unwrap();
        run_servo(&mut forgetful, 80, 40, false);
        assert_ne!(
            bits(&forgetful),
            bits(&s),
            "{integrator:?}: the history does not matter"
        );
    }
}

#[test]
fn set_state_forgets_the_history() {
    // set_state to the current state: the same problem, but the first stages after it start
    // from the last solution, not from an extrapolation through the previous state's rates.
    let mut s = sim(Integrator::RkGill);
    run_servo(&mut s, 0, 50, false);
    let mut cleared = s.clone();
    let y = cleared.state().to_vec();
    cleared.set_state(&y);
    let h = cleared.snapshot().history;
    assert!(h.times.iter().all(|t| t.is_nan()) && h.rates.iter().all(Vec::is_empty));
    run_servo(&mut s, 50, 30, false);
    run_servo(&mut cleared, 50, 30, false);
    assert_ne!(bits(&cleared), bits(&s));
    assert_close(&cleared, &s, "set_state to the same state");
}

/// Rate-solver work (factorisations and chord steps) over 1 s of the servo, the history
/// defeated before every step or not.
fn solver_work(integrator: Integrator, defeat: bool) -> u64 {
    let mut s = sim(integrator);
    for k in 0..1000 {
        if defeat {
            let y = s.state().to_vec();
            s.set_state(&y);
        }
        s.set_input(servo_torque(&s, k));
        s.advance(H).unwrap();
    }
    let solver = &s.workspace().solver;
    solver.total_factorisations + solver.total_chord_steps
}

#[test]
fn the_extrapolated_warm_start_saves_rate_solver_work() {
    for integrator in [Integrator::RkGill, Integrator::Dopri5] {
        let (extrapolated, defeated) = (
            solver_work(integrator, false),
            solver_work(integrator, true),
        );
        eprintln!("{integrator:?}: {extrapolated} factorisations + chord steps extrapolated, {defeated} from the last solution");
        assert!(
            extrapolated < defeated,
            "{integrator:?}: extrapolated {extrapolated} >= {defeated}"
        );
    }
}

/// The largest difference of the states, relative to the largest entry.
fn gap(a: &Simulator, b: &Simulator) -> f64 {
    let scale = a.state().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.state()
        .iter()
        .zip(b.state())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn no_solve_is_recorded_before_the_first_step() {
    // NaN times: "no solve recorded", whatever the time the run starts at.
    let none =
        |h: &RateHistory| h.times.iter().all(|t| t.is_nan()) && h.rates.iter().all(Vec::is_empty);
    assert!(none(&RateHistory::empty()));
    let s = sim(Integrator::RkGill);
    assert!(none(&s.snapshot().history), "{:?}", s.snapshot().history);
    // One step records the two latest distinct stage times.
    let mut s = s;
    s.set_time(0.25);
    s.advance(H).unwrap();
    let h = s.snapshot().history;
    assert_eq!(h.times, [0.25 + H, 0.25 + 0.5 * H]);
    assert!(h.rates.iter().all(|u| u.len() == s.state().len() - 2));
    assert_eq!(&h.rates[0][..], s.workspace().film_rates());
}

#[test]
fn a_history_time_that_is_nan_is_no_solve_recorded() {
    // A saved state may carry a NaN time with rates (the FMU's bytes allow it): the rates at a
    // NaN time are not extrapolated from, as with no history at all.
    for integrator in [Integrator::RkGill, Integrator::Dopri5] {
        let mut s = sim(integrator);
        run_servo(&mut s, 0, 60, false);
        let snap = s.snapshot();
        let mut odd = snap.history.clone();
        odd.times[0] = f64::NAN;
        let (mut a, mut b) = (sim(integrator), sim(integrator));
        a.restore(&Snapshot {
            history: odd,
            ..snap.clone()
        })
        .unwrap();
        b.restore(&Snapshot {
            history: RateHistory::empty(),
            ..snap
        })
        .unwrap();
        run_servo(&mut a, 60, 20, false);
        run_servo(&mut b, 60, 20, false);
        assert_eq!(bits(&a), bits(&b), "{integrator:?}");
    }
}

#[test]
fn set_params_switches_the_integrator() {
    // From the initial state: switching then stepping is stepping with the other method.
    for (from, to) in [
        (Integrator::RkGill, Integrator::Dopri5),
        (Integrator::Dopri5, Integrator::Rk4),
    ] {
        let (mut switched, mut direct) = (sim(from), sim(to));
        switched
            .set_params(Params {
                integrator: to,
                ..Params::default()
            })
            .unwrap();
        run_servo(&mut switched, 0, 20, false);
        run_servo(&mut direct, 0, 20, false);
        assert_eq!(bits(&switched), bits(&direct), "{from:?} to {to:?}");
        assert_eq!(switched.stats(), direct.stats());
    }
}

#[test]
fn a_snapshot_of_another_length_is_refused_and_changes_nothing() {
    let mut s = sim(Integrator::RkGill);
    run_servo(&mut s, 0, 10, false);
    let good = s.snapshot();
    let mut short_y = good.clone();
    short_y.y.pop();
    let mut short_warm = good.clone();
    short_warm.warm.pop();
    let mut short_history = good.clone();
    assert!(!short_history.history.rates[1].is_empty());
    short_history.history.rates[1].pop();
    for bad in [short_y, short_warm, short_history] {
        let mut t = sim(Integrator::RkGill);
        let before = t.snapshot();
        assert!(t.restore(&bad).is_err());
        assert_eq!(bits(&t), {
            let mut u = sim(Integrator::RkGill);
            u.restore(&before).unwrap();
            bits(&u)
        });
    }
}
