//! Runs the paper scenario with the fast solver for profiling (`perf record`).
fn main() {
    let mut sim = traintrack::model::Simulation::new(&traintrack::model::Config::default()).unwrap();
    sim.step(6.0).unwrap();
    println!("{:?}", sim.probe(0));
}
