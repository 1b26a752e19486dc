use lamfin::integrate::Simulator;
use lamfin::model::Params;
use lamfin::servo::Servo;
fn main() {
    let servo = Servo::default();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        sim.set_input(servo.torque(t, sim.state()[0], sim.state()[1]));
        sim.advance(1e-3).unwrap();
    }
    let s = &sim.workspace().solver;
    println!(
        "evals {} its {} factorisations {} chords {}",
        sim.stats().evaluations,
        s.total_iterations,
        s.total_factorisations,
        s.total_chord_steps,
    );
}
