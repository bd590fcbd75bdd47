//! Oracle 6: the Newmark average-acceleration scheme is second order in time.
//!
//! Scenario: one vehicle standing (v = 0) with all axles on a 40 m track, starting in its static
//! equilibrium (model.md 2d) with the body and bogies given a downward velocity of 0.2 m/s, so
//! that a transient runs through vehicle and track. Undamped: the kick then leaves the initial
//! accelerations (zero at the static state) consistent with the equations, which second order needs
//! (with damping, C ẋ would call for new ones, and a wrong start costs an order). A standing train
//! keeps the system linear and time-invariant with constant forcing, so the exact trajectory of the
//! semi-discrete system is analytic in time and the global Newmark error is a clean C dt^2.
//! A moving train would cross element boundaries, where N''(s_j(t)) jumps: the forcing (and, for the
//! rigid contact, the system matrices) are then only piecewise smooth in time and the observed
//! order at a fixed time degrades to one (the crossing instants are not resolved by the step).

mod common;

use common::report;
use common::sim::*;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel};

fn state_at(contact: ContactModel, dt: f64, t: f64) -> Vec<f64> {
    let mut c = Config {
        vehicles: 1,
        speed: 0.0,
        x0: 32.5, // axles at 30, 27.5, 12.5, 10 m
        contact,
        probes: Probes::at(&[10.0, 20.0, 30.0]),
        ..Config::default()
    };
    c.track.length = 40.0;
    c.track.elements = 80;
    c.solver.dt = dt;
    (c.track.c, c.track.mu, c.vehicle.c1, c.vehicle.c2) = (0.0, 0.0, 0.0, 0.0);
    let mut sim = new_sim(&c);
    let mut kicked = sim.state().clone();
    for dof in [0, 2, 4] {
        kicked.xd[dof] = 0.2;
    }
    sim.restore(&kicked).unwrap();
    run(&mut sim, t);
    assert!((sim.time() - t).abs() < 1e-9, "time {} != {t}", sim.time());
    let v = sim.vehicle(0);
    let mut out = vec![v.body.z, v.body.phi * c.vehicle.a, v.bogies[0].z, v.bogies[1].z];
    for ws in v.wheelsets {
        out.push(ws.z);
        out.push(sim.track_point(ws.position).w);
    }
    for x in [5.0, 20.0, 35.0] {
        out.push(sim.track_point(x).w);
    }
    out
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn newmark_is_second_order() {
    let t = 0.3;
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let reference = state_at(contact, 1.25e-5, t);
        let errs: Vec<f64> = [4e-4, 2e-4, 1e-4]
            .iter()
            .map(|&dt| max_diff(&state_at(contact, dt, t), &reference))
            .collect();
        let r1 = errs[0] / errs[1];
        let r2 = errs[1] / errs[2];
        let tag = contact.name();
        println!("  {tag}: errors at dt = 4e-4, 2e-4, 1e-4: {errs:?} m");
        common::report_value(&format!("Newmark order ({tag})"), "error ratio 4e-4/2e-4", r1);
        common::report_value(&format!("Newmark order ({tag})"), "error ratio 2e-4/1e-4", r2);
        report(
            &format!("Newmark order ({tag}) |ratio(2e-4/1e-4) - 4| / 4"),
            100.0 * (r2 - 4.0).abs() / 4.0,
        );
        for r in [r1, r2] {
            assert!(
                (3.5..=4.5).contains(&r),
                "{tag}: error ratio {r:.3} for halving dt (errors {errs:?}); expected 3.5..4.5"
            );
        }
    }
}
