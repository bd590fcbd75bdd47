//! Oracle 5: two-way Hertz tends to the rigid contact as kH grows (one vehicle, 30 m/s).

mod common;

use common::report;
use common::sim::*;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel};

fn scenario(contact: ContactModel, kh: f64) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 30.0,
        contact,
        kh,
        ..Config::default()
    };
    c.track.length = 40.0;
    c.track.elements = 80;
    c.probes = Probes::at(&[10.0, 20.0, 30.0]);
    // contact frequency sqrt(kH / Mw) / 2 pi = 1.41 kHz at kH = 1.4e11: 70 steps per period
    c.solver.dt = 1e-5;
    c
}

/// (time history of probe 2 w, body z, front wheelset z)
fn history(c: &Config, t_end: f64) -> Vec<[f64; 3]> {
    let mut sim = new_sim(c);
    let mut h = Vec::new();
    run_with(&mut sim, t_end, |s| {
        let v = s.vehicle(0);
        h.push([s.probe(1).w, v.body.z, v.wheelsets[0].z]);
    });
    h
}

#[test]
fn two_way_hertz_converges_to_rigid_contact() {
    // By t = 1 s all four axles have been on the track (the last enters at 0.75 s) and the front
    // axle (at 27.5 m) has passed the mid-track probe.
    let t_end = 1.0;
    let rigid = history(&scenario(ContactModel::Rigid, 1.4e8), t_end);
    let peaks: Vec<f64> = (0..3)
        .map(|q| rigid.iter().map(|r| r[q].abs()).fold(0.0, f64::max))
        .collect();
    let names = ["track w at x = 20 m", "body z", "front wheelset z"];
    let stiffnesses = [1.4e8, 1.4e9, 1.4e10, 1.4e11];
    let mut errors = [[0.0; 3]; 4];
    for (k, kh) in stiffnesses.into_iter().enumerate() {
        let h = history(&scenario(ContactModel::TwoWayHertz, kh), t_end);
        assert_eq!(h.len(), rigid.len());
        for q in 0..3 {
            let d = h
                .iter()
                .zip(&rigid)
                .map(|(a, b)| (a[q] - b[q]).abs())
                .fold(0.0, f64::max);
            errors[k][q] = 100.0 * d / peaks[q];
            report(
                &format!("Hertz kH={kh:.1e} vs rigid: max diff of {} / rigid peak", names[q]),
                errors[k][q],
            );
        }
    }
    // The spring's compression is P / kH, so beyond the softest kH (where the wheel-on-track
    // resonance still moves) the difference falls as 1 / kH: order 1 per decade. Measured 0.98 to
    // 1.11 over the last two decades.
    for q in 0..3 {
        for k in 1..3 {
            let order = (errors[k][q] / errors[k + 1][q]).log10();
            assert!(
                (0.9..=1.2).contains(&order),
                "{}: order {order:.3} in kH from {:e} to {:e} ({:.3e} % -> {:.3e} %)",
                names[q],
                stiffnesses[k],
                stiffnesses[k + 1],
                errors[k][q],
                errors[k + 1][q]
            );
        }
    }
    // At kH = 1.4e11 (measured 1.4e-3 %, 6.5e-5 % and 1.3e-2 % of the peaks), within 10x.
    for (q, limit) in [1.4e-2, 6.5e-4, 1.3e-1].into_iter().enumerate() {
        assert!(
            errors[3][q] < limit,
            "{}: Hertz at kH = 1.4e11 still differs from rigid by {:.4e} % of the peak (limit {limit:e} %)",
            names[q],
            errors[3][q]
        );
    }
}
