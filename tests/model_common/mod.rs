//! Shared by the model tests: states along the chapter's experiment, and the power balance.
// Each test crate that includes this module uses a part of it.
#![allow(dead_code)]

use lamfin::integrate::Simulator;
use lamfin::model::{Model, Params, Powers};
use lamfin::servo::Servo;

/// States of the chapter's experiment (servo at 1 ms) every `every` ms over `t_end`, from
/// t = 0, each with the torque held over its step, and the model they belong to.
pub fn servo_states(
    params: Params,
    refine: usize,
    t_end: f64,
    every: usize,
) -> (Model, Vec<(Vec<f64>, f64)>) {
    let servo = Servo::default();
    let mut sim = Simulator::new(params, refine).unwrap();
    let mut out = Vec::new();
    for k in 0..(t_end / 1e-3).round() as usize {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        if k % every == 0 {
            out.push((sim.state().to_vec(), tau));
        }
        sim.advance(1e-3).unwrap();
    }
    (sim.model().clone(), out)
}

/// Asserts that the power flows balance at one instant, `actuator + inertia_change + closure =
/// stored_rate + joint_damping + contact_damping + drag + thrust + wake`, to 1e-9 of the
/// flows' size; `at` names the instant in the message.
pub fn assert_powers_balance(p: &Powers, at: &str) {
    let supplied = p.actuator + p.inertia_change + p.closure;
    let used = p.stored_rate + p.joint_damping + p.contact_damping + p.drag + p.thrust + p.wake;
    let scale = p.actuator.abs()
        + p.joint_damping
        + p.drag
        + p.thrust.abs()
        + p.wake.abs()
        + p.stored_rate.abs()
        + 1e-9;
    assert!(
        (supplied - used).abs() < 1e-9 * scale,
        "{at}: {supplied:e} vs {used:e}"
    );
}
