//! The fast solver gives the same trajectory as the plain reference solve of the whole system
//! (paper eqs. 6-9 assembled and factored every step), for both contact models, while axles
//! enter and leave the compliant section.

mod common;

use common::sim::short_track;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings};

/// Four vehicles filling the paper's track: far axles are decoupled (beyond the band of A⁻¹),
/// so the axle system is solved as a banded matrix.
fn full_track(contact: ContactModel, solver: SolverKind) -> Config {
    Config {
        contact,
        solver: SolverSettings {
            method: solver,
            ..Default::default()
        },
        vehicles: 4,
        x0: 99.0,
        ..Default::default()
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Largest difference of the displacements and velocities (track and vehicles) over the run,
/// relative to their largest magnitude, and of the contact forces relative to the axle load.
fn compare(scenario: fn(ContactModel, SolverKind) -> Config, contact: ContactModel, steps: usize) -> (f64, f64) {
    let mut fast = Simulation::new(&scenario(contact, SolverKind::Fast)).unwrap();
    let mut reference = Simulation::new(&scenario(contact, SolverKind::Reference)).unwrap();
    let q_load = fast.config().axle_load();
    // [track, vehicles] x [displacement, velocity]: largest difference and largest value.
    let (mut diff, mut scale) = ([[0.0_f64; 2]; 2], [[0.0_f64; 2]; 2]);
    let mut force = 0.0_f64;
    for _ in 0..steps {
        fast.step(1e-4).unwrap();
        reference.step(1e-4).unwrap();
        let (a, b) = (fast.state(), reference.state());
        for k in 0..2 {
            let (track, vehicles) = ([[&a.q, &b.q], [&a.qd, &b.qd]], [[&a.x, &b.x], [&a.xd, &b.xd]]);
            for (part, [x, y]) in [(0, track[k]), (1, vehicles[k])] {
                diff[part][k] = diff[part][k].max(max_diff(x, y));
                scale[part][k] = scale[part][k].max(max_abs(y));
            }
        }
        force = force.max(max_diff(&a.p, &b.p) / q_load);
    }
    let trajectory = (0..4)
        .map(|i| diff[i / 2][i % 2] / scale[i / 2][i % 2])
        .fold(0.0, f64::max);
    println!("EQUIVALENCE {contact:?}: trajectory {trajectory:.3e}, contact force {force:.3e} of Q");
    (trajectory, force)
}

#[test]
fn fast_equals_reference_two_way_hertz() {
    // Measured: trajectory 2.9e-14, force 1.7e-15 Q (round-off of two factorizations).
    let (trajectory, force) = compare(short_track, ContactModel::TwoWayHertz, 8000);
    assert!(
        trajectory < 1e-12,
        "fast vs reference (two-way Hertz): trajectory differs by {trajectory:.3e}"
    );
    assert!(
        force < 1e-13,
        "fast vs reference (two-way Hertz): P differs by {force:.3e} Q"
    );
}

#[test]
fn fast_equals_reference_rigid() {
    // Measured: trajectory 1.2e-13, force 3.5e-14 Q.
    let (trajectory, force) = compare(short_track, ContactModel::Rigid, 8000);
    assert!(
        trajectory < 5e-12,
        "fast vs reference (rigid): trajectory differs by {trajectory:.3e}"
    );
    assert!(force < 1e-12, "fast vs reference (rigid): P differs by {force:.3e} Q");
}

#[test]
fn fast_equals_reference_with_a_banded_axle_system() {
    // Measured: trajectory 2.3e-14 / 1.1e-13, force 1.3e-15 / 3.3e-14 Q (two-way / rigid).
    for (contact, limits) in [
        (ContactModel::TwoWayHertz, (1e-12, 1e-13)),
        (ContactModel::Rigid, (5e-12, 1e-12)),
    ] {
        let (trajectory, force) = compare(full_track, contact, 1500);
        assert!(
            trajectory < limits.0,
            "fast vs reference ({contact:?}, 16 axles on 100 m): trajectory differs by {trajectory:.3e}"
        );
        assert!(
            force < limits.1,
            "fast vs reference ({contact:?}, 16 axles on 100 m): P differs by {force:.3e} Q"
        );
    }
}

/// A braking train: the rail under a wheel then has the a N' q term, in the rigid blocks of the
/// fast solver and in the reference's assembled stiffness alike.
#[test]
fn fast_equals_reference_while_braking() {
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let mut sims =
            [SolverKind::Fast, SolverKind::Reference].map(|m| Simulation::new(&short_track(contact, m)).unwrap());
        let mut worst = 0.0_f64;
        for sim in &mut sims {
            sim.inputs_mut().train_acceleration = -3.0;
        }
        for _ in 0..3000 {
            for sim in &mut sims {
                sim.step(1e-4).unwrap();
            }
            let (a, b) = (sims[0].state(), sims[1].state());
            worst = worst
                .max(max_diff(&a.q, &b.q) / max_abs(&b.q).max(1e-300))
                .max(max_diff(&a.x, &b.x) / max_abs(&b.x).max(1e-300));
        }
        assert!(sims[0].speed() < 40.0 - 0.8, "the train brakes: {}", sims[0].speed());
        println!("EQUIVALENCE braking {contact:?}: trajectory {worst:.3e}");
        // Measured: 2.9e-15 (two-way), 4.7e-15 (rigid).
        assert!(
            worst < 1e-13,
            "{contact:?}: fast vs reference while braking differ by {worst:e}"
        );
    }
}

/// The short track's two vehicles with car bodies that bend at 10 Hz (model.md 3).
fn bending_short_track(contact: ContactModel, method: SolverKind) -> Config {
    let mut c = short_track(contact, method);
    c.vehicle.bending_f = 10.0;
    c
}

#[test]
fn fast_equals_reference_with_bending_bodies() {
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let (trajectory, force) = compare(bending_short_track, contact, 8000);
        assert!(
            trajectory < 5e-12,
            "fast vs reference ({contact:?}, bending bodies): trajectory differs by {trajectory:.3e}"
        );
        assert!(
            force < 1e-12,
            "fast vs reference ({contact:?}, bending bodies): P differs by {force:.3e} Q"
        );
    }
}
