//! The energy account: pointwise, the power flows balance exactly; the stored energy's rate
//! matches a difference of the stored energy along the motion; over the chapter's run the
//! integrated actuator work equals the change of stored energy plus everything dissipated.
//!
//! dI_F/dt: the chapter's fin equation `(I_R + I_F) alpha = tau` neglects it, so
//! d/dt(1/2 (I_R + I_F) omega^2) = omega tau + 1/2 dI_F/dt omega^2. The second term is
//! carried as `inertia_change` (power that no force supplies) and enters the balance:
//! W_A + W_inertia + W_closure = Delta E + D_joint + D_contact + D_drag.

use lamfin::experiment::Experiment;
use lamfin::integrate::Simulator;
use lamfin::model::{derivatives, stored_energy, Integrator, Params, Workspace};
use lamfin::servo::Servo;

fn run(dt: f64) -> (f64, f64) {
    let p = Params {
        dt,
        integrator: Integrator::RkGill,
        ..Params::default()
    };
    let run = Experiment {
        params: p,
        ..Experiment::default()
    }
    .run()
    .unwrap();
    let e = run.summary.energy;
    let supplied = e.actuator + e.inertia_change + e.closure;
    let accounted =
        run.stored_energy.1 - run.stored_energy.0 + e.joint_damping + e.contact_damping + e.drag;
    (e.actuator, supplied - accounted)
}

#[test]
fn integrated_energy_balance_closes_to_the_integrators_accuracy() {
    // The penalty force jumps by B_p dD/dt at contact onset, so the right-hand side is
    // discontinuous there and the global order falls from RK-Gill's 4 to about 2. On the
    // far-side caps of the stadium the contact is up to four times stiffer (|n| up to 2),
    // and the tip-corner joints spend about a sixth of the run there: with K_p/B_p =
    // 3000 /s, 1 ms is then near RK-Gill's stability edge (h lambda up to 3 against 2.8),
    // and the 1 ms residual is pre-asymptotic. Hence: at 1 ms the residual stays under
    // 1e-3 of the actuator work, at 0.5 ms under 1e-4, and quartering the step from 1 ms
    // shrinks it at least 16-fold (order >= 2). Measured: 3.6e-4, 1.6e-5 and 3.6e-7
    // relative at 1, 0.5 and 0.25 ms (the plate-and-round-cap law gave 5.0e-5 at 1 ms).
    let (work, r1) = run(1e-3);
    let (_, r2) = run(5e-4);
    let (_, r4) = run(2.5e-4);
    eprintln!(
        "W_A = {work:e} J, residual {r1:e} J at 1 ms, {r2:e} J at 0.5 ms, {r4:e} J at 0.25 ms"
    );
    assert!(work > 0.01, "the actuator must do work ({work})");
    assert!(
        r1.abs() < 1e-3 * work,
        "residual {r1:e} J of {work:e} J at 1 ms"
    );
    assert!(
        r2.abs() < 1e-4 * work,
        "residual {r2:e} J of {work:e} J at 0.5 ms"
    );
    assert!(
        r4.abs() * 16.0 < r1.abs(),
        "residual does not converge: {r1:e} -> {r4:e}"
    );
}

#[test]
fn power_flows_balance_pointwise_and_stored_rate_matches_differences() {
    let servo = Servo::default();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    let model = sim.model().clone();
    let mut checked_contact = 0;
    for k in 0..700 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        let p = sim.evaluate().unwrap().powers;
        let supplied = p.actuator + p.inertia_change + p.closure;
        let used = p.stored_rate + p.joint_damping + p.contact_damping + p.drag;
        let scale = p.actuator.abs() + p.joint_damping + p.drag + p.stored_rate.abs() + 1e-9;
        assert!(
            (supplied - used).abs() < 1e-9 * scale,
            "t = {t}: {supplied:e} vs {used:e}"
        );
        if k % 25 == 0 {
            // d E / dt along the state's own motion, by central differences.
            let y = sim.state().to_vec();
            let mut ws = Workspace::new(&model);
            let mut dy = vec![0.0; y.len()];
            derivatives(&model, &y, tau, &mut ws, &mut dy).unwrap();
            let h = 1e-7;
            let energy_at = |s: f64| {
                let ys: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + s * b).collect();
                let mut w = Workspace::new(&model);
                let mut d = vec![0.0; y.len()];
                derivatives(&model, &ys, tau, &mut w, &mut d).unwrap();
                stored_energy(&model, &ys, &w)
            };
            let fd = (energy_at(h) - energy_at(-h)) / (2.0 * h);
            let penetrating = ws.contacts.iter().filter(|c| c.depth > 0.0).count();
            if penetrating > 0 {
                checked_contact += 1;
            }
            assert!(
                (fd - p.stored_rate).abs() < 1e-6 * (p.stored_rate.abs() + p.actuator.abs() + 1e-6),
                "t = {t}: dE/dt {:e}, fd {fd:e}",
                p.stored_rate
            );
        }
        sim.advance(1e-3).unwrap();
    }
    assert!(checked_contact > 0, "no sample with contact was checked");
}
