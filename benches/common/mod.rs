//! The state the benchmarks measure at, shared by the criterion benchmarks (benches/model.rs)
//! and the instruction counts (examples/instructions.rs).

use lamfin::integrate::Simulator;
use lamfin::model::Params;
use lamfin::servo::Servo;

/// The simulator at t = 0.25 s of the chapter's experiment, and the servo's torque there: the
/// fin presses the film.
pub fn in_contact(refine: usize) -> (Simulator, f64) {
    let servo = Servo::default();
    let mut sim = Simulator::new(Params::default(), refine).unwrap();
    let mut tau = 0.0;
    for k in 0..250 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        sim.advance(1e-3).unwrap();
    }
    (sim, tau)
}
