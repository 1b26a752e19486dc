//! Shared by the model tests: states along the chapter's experiment.

use lamfin::integrate::Simulator;
use lamfin::model::{Model, Params};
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
