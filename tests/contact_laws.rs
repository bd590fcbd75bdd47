//! The one-way and nonlinear Hertz laws: they reduce to the two-way law where no wheel lifts, the
//! fast solver (iterated on the small axle system) equals the reference (iterated on the whole
//! assembled system), lift-off and landing included, and a wheel in flight carries nothing.

mod common;

use common::sim::short_track;
use traintrack::model::train::Axle;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind};

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Test 1 of the issue: without excitation no wheel lifts, so one-way Hertz is two-way Hertz.
#[test]
fn one_way_equals_two_way_when_no_wheel_lifts() {
    let base = Config {
        vehicles: 2,
        ..Config::default()
    };
    let mut two = Simulation::new(&base).unwrap();
    let mut one = Simulation::new(&Config {
        contact: ContactModel::OneWayHertz,
        ..base
    })
    .unwrap();
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        two.step(1e-3).unwrap();
        one.step(1e-3).unwrap();
        let (a, b) = (one.state(), two.state());
        worst = worst
            .max(max_rel_diff(&a.q, &b.q))
            .max(max_rel_diff(&a.x, &b.x))
            .max(max_rel_diff(&a.p, &b.p));
        assert!(a.in_contact.iter().all(|&c| c), "no wheel lifts without excitation");
    }
    println!(
        "ORACLE one-way vs two-way without lift-off: error = {:.4e} %",
        100.0 * worst
    );
    assert!(worst < 1e-12, "one-way differs from two-way by {worst:e} (relative)");
}

/// A wheelset of vehicle 1 thrown 5 mm up: it flies (R = 0 exactly, contact false), falls back
/// and lands, with the rest of the train in contact. The state is one the law allows: 5 mm above
/// the rail the wheel carries nothing (P = -Q) and is off it.
fn lifted_wheel(contact: ContactModel, method: SolverKind) -> Simulation {
    let mut sim = Simulation::new(&short_track(contact, method)).unwrap();
    sim.step(0.05).unwrap();
    let mut state = sim.state().clone();
    state.x[Axle::new(0).dof()] -= 5e-3;
    state.p[0] = -sim.system().train.axle_load;
    state.in_contact[0] = false;
    sim.restore(&state).unwrap();
    sim
}

#[test]
fn fast_equals_reference_through_lift_off_and_landing() {
    // Measured: 2.4e-15 (one-way), 9.9e-13 (nonlinear: its contact iteration stops at a change of
    // 1e-12 Q, SolverSettings::contact_tolerance, which bounds how closely the two solvers agree).
    for (contact, limit) in [
        (ContactModel::OneWayHertz, 1e-13),
        (ContactModel::NonlinearHertz, 2e-11),
    ] {
        let mut fast = lifted_wheel(contact, SolverKind::Fast);
        let mut reference = lifted_wheel(contact, SolverKind::Reference);
        let (mut worst, mut flight_steps, mut landed) = (0.0_f64, 0, false);
        for _ in 0..1500 {
            fast.step(1e-4).unwrap();
            reference.step(1e-4).unwrap();
            let (a, b) = (fast.state(), reference.state());
            assert_eq!(
                a.in_contact, b.in_contact,
                "{contact:?}: the solvers disagree on which wheels touch"
            );
            let q = fast.config().axle_load();
            let forces = a.p.iter().zip(&b.p).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / q;
            worst = worst
                .max(max_rel_diff(&a.q, &b.q))
                .max(max_rel_diff(&a.x, &b.x))
                .max(forces);
            let front = fast.wheelset(0, 0);
            if !front.in_contact {
                flight_steps += 1;
                assert_eq!(front.r, 0.0, "{contact:?}: a wheel in flight carries no load");
            } else if flight_steps > 0 {
                landed = true;
            }
        }
        println!(
            "ORACLE fast vs reference with lift-off ({contact:?}): error = {:.4e} %",
            100.0 * worst
        );
        assert!(
            flight_steps > 10,
            "{contact:?}: the wheel must fly ({flight_steps} steps)"
        );
        assert!(landed, "{contact:?}: the wheel must land again");
        assert!(worst < limit, "{contact:?}: fast vs reference differ by {worst:e}");
    }
}
