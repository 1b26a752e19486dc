//! The simulator advances from t to t + H for arbitrary H, landing exactly on t + H in steps
//! of at most dt; refuses non-positive or non-finite H; and a snapshot restores the exact
//! trajectory, bit for bit.

use lamfin::integrate::{SimError, Simulator};
use lamfin::model::{Integrator, Params};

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

#[test]
fn lands_exactly_on_the_communication_point() {
    for integrator in Integrator::ALL {
        let mut s = sim(integrator);
        s.set_input(0.03);
        let mut t = 0.0;
        for h in [0.0037, 1e-3, 2.5e-4, 0.0101, 1e-6] {
            let before = s.stats().steps;
            s.advance(h).unwrap();
            t += h;
            assert!(
                (s.time() - t).abs() <= 1e-15,
                "{integrator:?}: t = {} expected {t}",
                s.time()
            );
            let steps = s.stats().steps - before;
            if integrator != Integrator::Dopri5 {
                // The fewest uniform steps of at most dt.
                assert_eq!(
                    steps,
                    (h / 1e-3 * (1.0 - 1e-12)).ceil().max(1.0) as u64,
                    "H = {h}"
                );
            } else {
                assert!(steps as f64 >= h / 1e-3, "H = {h}: {steps} steps");
            }
        }
    }
}

#[test]
fn one_long_step_equals_many_short_ones_for_fixed_step_methods() {
    // 10 ms in one call or in ten: the same internal steps, so the same bits.
    let (mut a, mut b) = (sim(Integrator::RkGill), sim(Integrator::RkGill));
    a.set_input(0.05);
    b.set_input(0.05);
    a.advance(0.01).unwrap();
    for k in 0..10 {
        b.set_time(k as f64 * 1e-3);
        b.advance(1e-3).unwrap();
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn bad_steps_are_refused_and_the_state_kept() {
    let mut s = sim(Integrator::RkGill);
    let y0 = s.state().to_vec();
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(s.advance(h), Err(SimError::BadStep { .. })),
            "H = {h}"
        );
    }
    assert_eq!(s.state(), &y0[..]);
    assert_eq!(s.time(), 0.0);
}

#[test]
fn snapshot_restores_the_trajectory_bit_for_bit() {
    for integrator in Integrator::ALL {
        let mut s = sim(integrator);
        s.set_input(0.0588);
        for _ in 0..60 {
            s.advance(1e-3).unwrap();
        }
        let snap = s.snapshot();
        // Into a snapshot of another time, other inputs and an empty history: the same.
        let mut reused = sim(integrator).snapshot();
        s.snapshot_into(&mut reused);
        assert_eq!(reused, snap, "{integrator:?}: snapshot_into");
        let mut first = Vec::new();
        for k in 0..40 {
            s.set_input(if k % 2 == 0 { -0.04 } else { 0.02 });
            s.advance(1e-3).unwrap();
            first.push(s.state().to_vec());
        }
        s.restore(&snap).unwrap();
        for (k, expected) in first.iter().enumerate() {
            s.set_input(if k % 2 == 0 { -0.04 } else { 0.02 });
            s.advance(1e-3).unwrap();
            assert_eq!(s.state(), &expected[..], "{integrator:?} step {k}");
        }
    }
}

#[test]
fn a_blow_up_is_reported_not_returned_as_nan() {
    let mut s = sim(Integrator::RkGill);
    let mut y = s.state().to_vec();
    y[5] = f64::NAN;
    s.set_state(&y);
    let e = s.advance(1e-3).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn a_failed_step_leaves_the_last_good_state() {
    // 50 ms steps into the contacts: every stage evaluates, but the step's result is off the
    // closure manifold; the check must refuse it before it replaces the state.
    let params = Params {
        dt: 0.05,
        ..Params::default()
    };
    let mut s = Simulator::new(params, 1).unwrap();
    s.set_input(0.0588);
    let mut last_good = (s.time(), s.state().to_vec());
    let err = loop {
        match s.advance(0.05) {
            Ok(()) => last_good = (s.time(), s.state().to_vec()),
            Err(e) => break e,
        }
        assert!(s.time() < 2.0, "the long steps should have failed");
    };
    eprintln!("failed as expected: {err}");
    assert!(matches!(err, SimError::ClosureDrift { .. }), "{err}");
    assert!(
        s.state().iter().all(|v| v.is_finite()),
        "a non-finite state was kept"
    );
    assert_eq!(s.time(), last_good.0);
    assert_eq!(
        s.state(),
        &last_good.1[..],
        "the refused state replaced the last good one"
    );
}
