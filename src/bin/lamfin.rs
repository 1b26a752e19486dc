use lamfin::experiment::Experiment;
fn main() {
    let t0 = std::time::Instant::now();
    let run = Experiment::default().run().unwrap();
    println!("{:#?}", run.summary);
    println!("stored {:?} wall {:?}", run.stored_energy, t0.elapsed());
}
