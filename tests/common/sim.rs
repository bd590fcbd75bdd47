//! Small helpers to set up and drive `traintrack::model::Simulation` for the oracle tests.

use traintrack::model::numerics::banded::{BandLdlt, SymBand};
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings, TrackConfig};

/// Bare track (no vehicles), the given mesh, paper track data, default everything else.
pub fn bare_track(length: f64, elements: usize) -> Config {
    let mut c = Config {
        vehicles: 0,
        probes: Probes::at(&[length / 4.0, length / 2.0, 3.0 * length / 4.0]),
        ..Config::default()
    };
    c.track.length = length;
    c.track.elements = elements;
    c
}

pub fn new_sim(c: &Config) -> Simulation {
    Simulation::new(c).unwrap_or_else(|e| panic!("config rejected: {e}"))
}

/// Steps of exactly dt until the step count reaches round(t_end / dt); calls `f` after every step.
pub fn run_with(sim: &mut Simulation, t_end: f64, mut f: impl FnMut(&Simulation)) {
    let dt = sim.config().solver.dt;
    let done = (sim.time() / dt).round() as i64;
    let n = ((t_end / dt).round() as i64 - done).max(0);
    for _ in 0..n {
        sim.step(dt).expect("step failed");
        f(sim);
    }
}

pub fn run(sim: &mut Simulation, t_end: f64) {
    run_with(sim, t_end, |_| {});
}

/// Relative difference |a - b| / |scale| in percent.
pub fn pct(a: f64, b: f64, scale: f64) -> f64 {
    100.0 * (a - b).abs() / scale.abs()
}

/// Two vehicles entering and leaving a 40 m track: every axle couples with every other.
pub fn short_track(contact: ContactModel, method: SolverKind) -> Config {
    Config {
        contact,
        solver: SolverSettings {
            method,
            ..Default::default()
        },
        vehicles: 2,
        speed: 40.0,
        x0: 20.0,
        track: TrackConfig {
            length: 40.0,
            elements: 80,
            ..Default::default()
        },
        probes: Probes::at(&[10.0, 20.0, 30.0]),
        ..Default::default()
    }
}

/// `signals` of `sim` at t = 0 and after every 1 ms communication step up to `t` (a run compared
/// sample by sample with another one, e.g. the endless window against a long section).
pub fn record(sim: &mut Simulation, t: f64, signals: impl Fn(&Simulation) -> Vec<f64>) -> Vec<Vec<f64>> {
    let steps = (t / 1e-3).round() as usize;
    let mut rows = vec![signals(sim)];
    for _ in 0..steps {
        sim.step(1e-3).unwrap();
        rows.push(signals(sim));
    }
    rows
}

/// The worst over the signals (columns) of max |a - b| / max |b|, each over the run; a signal that
/// is zero throughout (e.g. support 2's ballast) by its absolute difference.
pub fn worst_relative(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    (0..b[0].len())
        .map(|k| {
            let peak = b.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
            let diff = a.iter().zip(b).map(|(x, y)| (x[k] - y[k]).abs()).fold(0.0, f64::max);
            if peak > 0.0 {
                diff / peak
            } else {
                diff
            }
        })
        .fold(0.0, f64::max)
}

/// The fast solver against the reference solver on `c` over `steps` steps of 1e-4 s: the largest
/// state difference relative to the reference's largest entry (track q, vehicle x), the largest
/// contact-force difference over Q, and the window's travel (the two windows must move together).
fn fast_vs_reference(c: &Config, steps: usize) -> (f64, f64, f64) {
    let max_abs = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    let mut fast = new_sim(c);
    let mut reference = new_sim(&Config {
        solver: SolverSettings {
            method: SolverKind::Reference,
            ..c.solver.clone()
        },
        ..c.clone()
    });
    let (q, x0) = (fast.system().train.axle_load, fast.window_x0());
    let (mut trajectory, mut force) = (0.0_f64, 0.0_f64);
    for _ in 0..steps {
        fast.step(1e-4).unwrap();
        reference.step(1e-4).unwrap();
        let (a, b) = (fast.state(), reference.state());
        assert_eq!(a.window_start, b.window_start);
        trajectory = trajectory
            .max(max_diff(&a.q, &b.q) / max_abs(&b.q))
            .max(max_diff(&a.x, &b.x) / max_abs(&b.x));
        force = force.max(max_diff(&a.p, &b.p) / q);
    }
    (trajectory, force, fast.window_x0() - x0)
}

/// The window tests' fast = reference check: over `steps` steps the window travels more than
/// `min_travel` m, and the fast solver's states are within 1e-10 of the reference's largest
/// entries and its contact forces within 1e-10 Q (the measure of tests/solver_equivalence.rs).
pub fn assert_fast_equals_reference_in_window(c: &Config, steps: usize, min_travel: f64, what: &str) {
    let (trajectory, force, travel) = fast_vs_reference(c, steps);
    assert!(travel > min_travel, "{what}: the window must have moved");
    println!("ORACLE window fast vs reference ({what}): state {trajectory:.3e}, P {force:.3e} Q");
    assert!(trajectory < 1e-10 && force < 1e-10, "{what}: {trajectory}, {force}");
}

/// The static solution K q = f of a point load P at x on a bare track of these data.
pub fn static_deflection(c: &Config, x: f64, p: f64) -> (Simulation, Vec<f64>) {
    let sim = new_sim(c);
    let sys = sim.system();
    let mut k: SymBand = sys.matrices.stiffness.clone();
    for (i, free) in sys.track.free.iter().enumerate() {
        if !free {
            k.make_identity_row(i);
        }
    }
    let mut f = vec![0.0; sys.track.dofs()];
    sys.track.shape_at(x).unwrap().spread(p, &mut f);
    BandLdlt::factor(&k).unwrap().solve_in_place(&mut f);
    (sim, f)
}
