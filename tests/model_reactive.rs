//! The outer water's reactive force (k_A > 0) in the whole model: the energy account with its
//! new terms (the outer water's kinetic energy E_A among the stored energies, the wake's flux
//! among the losses, the reactive thrust's useful power), pointwise and over runs, in still
//! water and swimming; what it does to the chapter's experiment; and the refusal of a k_A the
//! model cannot mean. The reactive law alone, on prescribed motions, is tested in
//! `src/model/reactive.rs`; its tangents in tests/model_tangent.rs and tests/model_swim.rs.

use lamfin::experiment::{Experiment, Run};
use lamfin::integrate::Simulator;
use lamfin::model::{derivatives, stored_energy, Inputs, Integrator, Model, Params, Workspace};
use lamfin::servo::Servo;

mod model_common;
use model_common::assert_powers_balance;

fn with_k_a(k_a: f64) -> Params {
    Params {
        added_mass_factor: k_a,
        ..Params::default()
    }
}

/// `actuator + inertia_change + closure = stored_rate + joint_damping + contact_damping +
/// drag + thrust + wake` at every control instant of 0.7 s of the servo loop (start-up, saturation,
/// the first strokes' contacts), and the stored energy's rate (E_A's included) is the
/// derivative of the stored energy along the motion, at the instant's stream.
#[test]
fn the_account_balances_pointwise_with_the_reactive_force() {
    let servo = Servo::default();
    for u in [0.0, 0.2, -0.1] {
        let mut sim = Simulator::new(with_k_a(1.0), 1).unwrap();
        sim.set_swim_speed(u);
        let model = sim.model().clone();
        let (mut wake_seen, mut outer_seen) = (0.0f64, 0.0f64);
        for k in 0..700 {
            let t = k as f64 * 1e-3;
            sim.set_time(t);
            let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
            sim.set_input(tau);
            let ws = sim.evaluate().unwrap();
            let p = ws.powers;
            assert_powers_balance(&p, &format!("U = {u}, t = {t}"));
            // The wake's flux has the sign of U (and vanishes in still water).
            assert!(p.wake * u.signum() >= 0.0 && (u != 0.0 || p.wake == 0.0));
            assert_eq!(p.thrust, u * ws.loads.thrust());
            assert_eq!(
                ws.loads.thrust(),
                ws.loads.thrust_drag() + ws.loads.thrust_reactive()
            );
            wake_seen = wake_seen.max(p.wake.abs());
            outer_seen = outer_seen.max(ws.outer.energy);
            if k % 25 == 0 {
                let y = sim.state().to_vec();
                let inputs = Inputs::new(tau, u);
                let mut w = Workspace::new(&model);
                let mut dy = vec![0.0; y.len()];
                derivatives(&model, &y, inputs, &mut w, &mut dy).unwrap();
                let h = 1e-7;
                let energy_at = |s: f64| {
                    let ys: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + s * b).collect();
                    let mut w = Workspace::new(&model);
                    let mut d = vec![0.0; y.len()];
                    derivatives(&model, &ys, inputs, &mut w, &mut d).unwrap();
                    stored_energy(&model, &ys, &w)
                };
                let fd = (energy_at(h) - energy_at(-h)) / (2.0 * h);
                assert!(
                    (fd - p.stored_rate).abs()
                        < 1e-6 * (p.stored_rate.abs() + p.actuator.abs() + 1e-6),
                    "U = {u}, t = {t}: dE/dt {:e}, fd {fd:e}",
                    p.stored_rate
                );
            }
            sim.advance(1e-3).unwrap();
        }
        assert!(outer_seen > 1e-4, "U = {u}: E_A up to {outer_seen:e} J");
        assert!(
            u == 0.0 || wake_seen > 1e-4,
            "U = {u}: P_wake up to {wake_seen:e} W"
        );
    }
}

fn run(params: Params, u: f64) -> Run {
    Experiment {
        params,
        swim_speed: u,
        ..Experiment::default()
    }
    .run()
    .unwrap()
}

/// The integrated account's residual over the chapter's 3 s run, and the actuator work.
fn residual(integrator: Integrator, dt: f64, u: f64) -> (f64, f64) {
    let r = run(
        Params {
            dt,
            integrator,
            ..with_k_a(1.0)
        },
        u,
    );
    let e = r.summary.energy;
    let supplied = e.actuator + e.inertia_change + e.closure;
    let accounted = r.stored_energy.1 - r.stored_energy.0
        + e.joint_damping
        + e.contact_damping
        + e.drag
        + e.thrust
        + e.wake;
    (e.actuator, supplied - accounted)
}

/// Over the run, the account closes to the integrator's accuracy. Swimming at 0.2 m/s within
/// the bounds of tests/model_energy.rs (RK-Gill: 1e-3 of the actuator work at 1 ms, 1e-4 at
/// 0.5 ms, 16-fold smaller at 0.25 ms); measured 2.5e-5, 4.3e-7 and 1.9e-7.
///
/// In still water the fixed 1 ms step does not reach those bounds: 2.3e-3 at 1 ms, 9.4e-4 at
/// 0.5 ms, 1.2e-4 at 0.25 ms. Nearly all of it (54 of 58 uJ at 1 ms) is made in five steps at
/// 0.472-0.477 s, where the fin, with 3.5 times the inertia (I_A) and driven at the torque limit,
/// strikes the film in its first stroke: a contact event that the steps cross. Quartering the
/// step still shrinks it 16-fold or more (20-fold), and the adaptive integrator, which locates
/// the contact onsets, closes it to 1.5e-6; both are asserted.
#[test]
fn the_account_closes_over_runs_with_the_reactive_force() {
    let (work, r1) = residual(Integrator::RkGill, 1e-3, 0.2);
    let (_, r2) = residual(Integrator::RkGill, 5e-4, 0.2);
    let (_, r4) = residual(Integrator::RkGill, 2.5e-4, 0.2);
    eprintln!("U = 0.2: W_A = {work:e} J, residual {r1:e}, {r2:e}, {r4:e} J at 1, 0.5, 0.25 ms");
    assert!(work > 0.01, "{work}");
    assert!(r1.abs() < 1e-3 * work && r2.abs() < 1e-4 * work);
    assert!(r4.abs() * 16.0 < r1.abs(), "{r1:e} -> {r4:e}");
    let (work, s1) = residual(Integrator::RkGill, 1e-3, 0.0);
    let (_, s4) = residual(Integrator::RkGill, 2.5e-4, 0.0);
    let (_, adaptive) = residual(Integrator::Dopri5, 1e-3, 0.0);
    eprintln!(
        "U = 0: W_A = {work:e} J, residual {s1:e} J at 1 ms, {s4:e} J at 0.25 ms, {adaptive:e} J adaptive"
    );
    assert!(work > 0.01, "{work}");
    assert!(s4.abs() * 16.0 < s1.abs(), "{s1:e} -> {s4:e}");
    assert!(adaptive.abs() < 1e-5 * work, "{adaptive:e} of {work:e}");
}

/// What the reactive force does to the chapter's experiment (EI 31.4, [0.5, 3] s): the outer
/// water's inertia makes the servo torque-limited nearly all the time, the fin still swings
/// several degrees, and the thrust is many times the drag's alone at the same speed.
#[test]
fn the_reactive_force_dominates_the_thrust_and_limits_the_servo() {
    for u in [0.0, 0.2] {
        let drag_only = run(Params::with_ei_gfcm2(31.4), u).summary;
        let reactive = run(
            Params {
                added_mass_factor: 1.0,
                ..Params::with_ei_gfcm2(31.4)
            },
            u,
        )
        .summary;
        eprintln!(
            "U = {u}: thrust {:.4e} N with k_A = 1 vs {:.4e} N drag only; saturated {:.1} %, swing {:.2} / {:.2} deg",
            reactive.mean_thrust,
            drag_only.mean_thrust,
            100.0 * reactive.saturation_fraction,
            reactive.amplitude_max_deg,
            reactive.amplitude_min_deg
        );
        assert!(reactive.saturation_fraction > 0.9 && drag_only.saturation_fraction < 0.1);
        assert!(reactive.mean_thrust > 0.03 && reactive.mean_thrust < 0.08);
        assert!(reactive.mean_thrust > 10.0 * drag_only.mean_thrust.abs());
        assert!(reactive.amplitude_max_deg > 5.0 && reactive.amplitude_min_deg < -5.0);
    }
}

#[test]
fn a_negative_or_non_finite_k_a_is_refused_by_name() {
    for bad in [-1e-9, -1.0, f64::NAN, f64::INFINITY] {
        let e = with_k_a(bad).validate().unwrap_err();
        assert_eq!(e.field, "k_A");
        assert!(
            e.reason.contains("must not be negative") || e.reason.contains("finite"),
            "{e}"
        );
        assert!(Simulator::new(with_k_a(bad), 1).is_err());
    }
    assert!(with_k_a(0.0).validate().is_ok() && with_k_a(2.5).validate().is_ok());
}

/// A tunable k_A changed on a model (as the FMU does at fmi2SetReal) makes or drops the plate;
/// a refused value leaves the model as it was.
#[test]
fn set_params_turns_the_reactive_force_on_and_off() {
    let mut m = Model::new(Params::default(), 1).unwrap();
    assert!(m.plate.is_none() && (m.plate_length - 0.09898).abs() < 5e-6);
    m.set_params(with_k_a(1.0)).unwrap();
    let plate = m.plate.expect("k_A = 1 makes a plate");
    assert_eq!(plate.length, m.plate_length);
    assert!(m.set_params(with_k_a(-1.0)).is_err());
    assert_eq!(
        m.params.added_mass_factor, 1.0,
        "a refused value leaves the model"
    );
    assert!(m.plate.is_some());
    m.set_params(with_k_a(0.0)).unwrap();
    assert!(m.plate.is_none());
}
