//! Oracles of the one-way and nonlinear laws with rail excitation (issue "Wheels that leave the
//! rail", tests 2, 3, 5 and 6): a wheel in flight follows the free motion of its wheelset on the
//! primary suspension, the linearised nonlinear law tends to the two-way law, a wheel flat's impact
//! force against the unsprung-mass estimate, and fast = reference over a dip with lift-off.

mod common;

use common::report;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings, TrackConfig};

/// One vehicle at 90 m/s over a 2 mm, 0.5 m dip at 40 m: the front wheel lifts off.
fn over_a_dip(contact: ContactModel, depth: f64, speed: f64, dt: f64) -> Config {
    let mut c = Config {
        contact,
        vehicles: 1,
        speed,
        solver: SolverSettings {
            dt,
            ..Default::default()
        },
        ..Config::default()
    };
    c.rail.dip_depth = depth;
    c.rail.dip_length = 0.5;
    c.rail.dip_x = 40.0;
    c
}

/// RK4 on Mw V̈ = Q - k1 (V - z_b) - c1 (V̇ - ż_b), with the bogie's point above the wheelset
/// z_b(t) given as samples (t, z_b, ż_b), linearly interpolated between them.
fn free_wheelset(mw: f64, k1: f64, c1: f64, q: f64, v0: [f64; 2], bogie: [&[f64]; 3]) -> Vec<f64> {
    let [t, zb, zb_t] = bogie;
    let lerp = |y: &[f64], i: usize, s: f64| y[i] + s * (y[i + 1] - y[i]);
    let rhs = |x: [f64; 2], i: usize, s: f64| {
        [
            x[1],
            (q - k1 * (x[0] - lerp(zb, i, s)) - c1 * (x[1] - lerp(zb_t, i, s))) / mw,
        ]
    };
    let mut out = vec![v0[0]];
    let mut x = v0;
    for i in 0..t.len() - 1 {
        let (h, sub) = (t[i + 1] - t[i], 20);
        for k in 0..sub {
            let (s0, sh) = (k as f64 / sub as f64, 1.0 / sub as f64);
            let hh = h / sub as f64;
            let k1v = rhs(x, i, s0);
            let k2v = rhs([x[0] + 0.5 * hh * k1v[0], x[1] + 0.5 * hh * k1v[1]], i, s0 + 0.5 * sh);
            let k3v = rhs([x[0] + 0.5 * hh * k2v[0], x[1] + 0.5 * hh * k2v[1]], i, s0 + 0.5 * sh);
            let k4v = rhs([x[0] + hh * k3v[0], x[1] + hh * k3v[1]], i, s0 + sh);
            for d in 0..2 {
                x[d] += hh / 6.0 * (k1v[d] + 2.0 * k2v[d] + 2.0 * k3v[d] + k4v[d]);
            }
        }
        out.push(x[0]);
    }
    out
}

#[test]
fn a_wheel_in_flight_moves_on_its_primary_suspension_alone() {
    for contact in [ContactModel::OneWayHertz, ContactModel::NonlinearHertz] {
        let c = over_a_dip(contact, 2e-3, 90.0, 1e-5);
        let mut sim = Simulation::new(&c).unwrap();
        let (mut t, mut v, mut vt, mut zb, mut zbt, mut flying) = (vec![], vec![], vec![], vec![], vec![], vec![]);
        while sim.time() < 0.6 {
            sim.step(1e-5).unwrap();
            let (ws, bogie) = (sim.wheelset(0, 0), sim.bogie(0, 0));
            t.push(sim.time());
            v.push(ws.z);
            vt.push(ws.z_t);
            zb.push(bogie.z + c.vehicle.b * bogie.phi);
            zbt.push(bogie.z_t + c.vehicle.b * bogie.phi_t);
            flying.push(!ws.in_contact);
        }
        let take_off = flying
            .iter()
            .position(|&f| f)
            .expect("the front wheel must lift off the dip");
        let landing = take_off + flying[take_off..].iter().position(|&f| !f).expect("and land again");
        // From the last step on the rail to the last step in flight, the wheel carries nothing.
        let span = take_off - 1..landing;
        let oracle = free_wheelset(
            c.vehicle.mw,
            c.vehicle.k1,
            c.vehicle.c1,
            c.axle_load(),
            [v[span.start], vt[span.start]],
            [&t[span.clone()], &zb[span.clone()], &zbt[span.clone()]],
        );
        let amplitude = v[span.clone()]
            .iter()
            .zip(&oracle)
            .map(|(a, _)| (a - v[span.start]).abs())
            .fold(1e-12, f64::max);
        let worst = v[span.clone()]
            .iter()
            .zip(&oracle)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let e = report(
            &format!(
                "wheel in flight vs free wheelset on its primary suspension ({contact:?}, {} steps)",
                span.len()
            ),
            100.0 * worst / amplitude,
        );
        assert!(span.len() > 20, "{contact:?}: a flight of {} steps", span.len());
        // Measured 2.7e-3 % (one-way) and 1.7e-4 % (nonlinear); 0.03 % is 11x the larger, and
        // wider for the nonlinear law because one bound serves both.
        assert!(
            e < 0.03,
            "{contact:?}: flight differs from the free wheelset by {e:.3} % of its travel"
        );
    }
}

/// Hertz's law linearised at the static load is the two-way spring kH = 1.5 Q / δ0: over a small
/// dip the two agree, and the dip's part of their difference (quadratic in the compression) falls
/// 4x per halving. The dip's part: each law's response minus its response without the dip, so that
/// the element-passing excitation common to both runs cancels; 800 elements keep it small.
#[test]
fn nonlinear_hertz_tends_to_its_linearisation_for_small_dips() {
    let base = Config::default();
    let q = base.axle_load();
    let d0 = (q / base.ch).powf(2.0 / 3.0);
    let kh = 1.5 * q / d0;
    let fine = |c: Config| Config {
        track: TrackConfig {
            elements: 800,
            ..TrackConfig::default()
        },
        ..c
    };
    let history = |contact, kh, depth| {
        let mut sim = Simulation::new(&fine(Config {
            kh,
            ..over_a_dip(contact, depth, 30.0, 1e-4)
        }))
        .unwrap();
        (0..1600)
            .map(|_| {
                sim.step(1e-3).unwrap();
                sim.wheelset(0, 0).p
            })
            .collect::<Vec<_>>()
    };
    let (nl0, lin0) = (
        history(ContactModel::NonlinearHertz, kh, 0.0),
        history(ContactModel::TwoWayHertz, kh, 0.0),
    );
    let dip_part_difference = |depth: f64| {
        let (nl, lin) = (
            history(ContactModel::NonlinearHertz, kh, depth),
            history(ContactModel::TwoWayHertz, kh, depth),
        );
        (0..nl.len())
            .map(|k| ((nl[k] - nl0[k]) - (lin[k] - lin0[k])).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2, d3) = (
        dip_part_difference(4e-4),
        dip_part_difference(2e-4),
        dip_part_difference(1e-4),
    );
    let (r1, r2) = (d1 / d2, d2 / d3);
    println!("ORACLE nonlinear vs linearised Hertz (kH = {kh:.4e} N/m), dips 0.4/0.2/0.1 mm: peak |dP| = {d1:.4e}, {d2:.4e}, {d3:.4e} N, ratios {r1:.3}, {r2:.3}");
    for r in [r1, r2] {
        assert!(
            (3.5..4.5).contains(&r),
            "the difference must fall about 4x per halving of the dip: ratios {r1:.3}, {r2:.3}"
        );
    }
}

/// A wheel flat of length l on radius R (depth d = l²/16R), run on rigid ground slowly enough
/// (passage l/v of 50-100 ms against the 23 ms period of the wheelset on its contact spring) that
/// the wheel follows the haversine: the extra force is the unsprung mass times the profile's
/// largest acceleration, Mw 2π² d v² / l² (a P1-type estimate), doubled because the haversine's
/// acceleration starts as a step at the flat's edge and a lightly damped spring overshoots a step
/// load to twice its static response; it grows with v².
#[test]
fn wheel_flat_impact_against_the_unsprung_mass_estimate() {
    let mut peaks = vec![];
    // Measured: 1.4 % at 0.5 m/s, 5.7 % at 1 m/s. The estimate ignores the wheelset's own
    // dynamics, which matter more the closer the passage l/v comes to its 23 ms period: the
    // limit at 1 m/s is 4x the measurement, not 10x, as the model error, not round-off, sets it.
    for (speed, limit) in [(0.5, 15.0), (1.0, 25.0)] {
        let mut c = Config {
            contact: ContactModel::OneWayHertz,
            vehicles: 1,
            speed,
            x0: -10.0,
            ..Config::default()
        };
        c.rail.flat_length = 0.05;
        let (l, r) = (c.rail.flat_length, c.rail.wheel_radius);
        let depth = l * l / (16.0 * r);
        let estimate = 2.0 * c.vehicle.mw * 2.0 * std::f64::consts::PI.powi(2) * depth * speed * speed / (l * l);
        let mut sim = Simulation::new(&c).unwrap();
        let mut peak = 0.0_f64;
        let steps = (2.0 * std::f64::consts::PI * r * 1.2 / speed / 1e-3) as usize;
        for _ in 0..steps {
            sim.step(1e-3).unwrap();
            peak = peak.max(sim.wheelset(0, 0).p.abs());
        }
        let e = report(
            &format!("wheel flat {l} m at {speed} m/s: peak |P| vs 2 Mw 2 pi^2 d v^2 / l^2 = {estimate:.4e} N"),
            100.0 * (peak - estimate).abs() / estimate,
        );
        assert!(
            e < limit,
            "{speed} m/s: peak {peak:e} N vs estimate {estimate:e} N ({e:.1} %, limit {limit} %)"
        );
        peaks.push(peak);
    }
    let growth = peaks[1] / peaks[0];
    println!("ORACLE wheel flat impact growth 0.5 -> 1 m/s: {growth:.3} (v^2: 4)");
    assert!(
        (2.5..6.0).contains(&growth),
        "the impact grows about like v²: x{growth:.2} for twice the speed"
    );
}

/// Test 6: the fast and reference solvers agree over a dip that lifts the wheel off and lands it.
#[test]
fn fast_equals_reference_over_a_dip_with_lift_off() {
    // Measured: 2.6e-13 % (one-way), 1.0e-10 % (nonlinear: its contact iteration stops at a
    // change of 1e-12 Q, SolverSettings::contact_tolerance).
    for (contact, limit) in [(ContactModel::OneWayHertz, 1e-11), (ContactModel::NonlinearHertz, 5e-9)] {
        let short = |method| Config {
            track: TrackConfig {
                length: 50.0,
                elements: 100,
                ..TrackConfig::default()
            },
            probes: Probes::at(&[10.0, 20.0, 30.0]),
            solver: SolverSettings {
                method,
                ..Default::default()
            },
            ..over_a_dip(contact, 2e-3, 90.0, 1e-4)
        };
        let (mut fast, mut reference) = (
            Simulation::new(&short(SolverKind::Fast)).unwrap(),
            Simulation::new(&short(SolverKind::Reference)).unwrap(),
        );
        let (mut worst, mut off) = (0.0_f64, 0);
        let q = fast.config().axle_load();
        for _ in 0..5500 {
            fast.step(1e-4).unwrap();
            reference.step(1e-4).unwrap();
            let (a, b) = (fast.state(), reference.state());
            assert_eq!(a.in_contact, b.in_contact, "{contact:?} at t = {}", fast.time());
            off += fast.wheels_off();
            let scale = |v: &[f64]| v.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
            let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).fold(0.0_f64, |m, (p, r)| m.max((p - r).abs()));
            worst = worst
                .max(diff(&a.q, &b.q) / scale(&b.q))
                .max(diff(&a.x, &b.x) / scale(&b.x))
                .max(diff(&a.p, &b.p) / q);
        }
        let e = report(
            &format!("fast vs reference over a 2 mm dip at 90 m/s ({contact:?})"),
            100.0 * worst,
        );
        assert!(off > 0, "{contact:?}: a wheel must lift off");
        assert!(
            e < limit,
            "{contact:?}: fast vs reference differ by {e:e} % (limit {limit} %)"
        );
    }
}
