//! The endless track (track.extent = 2, model.md 2c) on the track as built (track.support 2 and
//! 3): a window of whole sleeper bays that travels with the train, checked against an extent-1
//! section three windows long with the train in its middle, on the same route positions, mesh and
//! sleepers. The margin table of docs/window.md for these supports is the ignored test
//! `margin_table_on_sleepers` (`cargo test --release --test window_sleepers -- --ignored
//! --nocapture`): it runs for minutes, so CI runs the default margin on the hardest cases only.

mod common;

use common::sim::{assert_fast_equals_reference_in_window, record, worst_relative};
use traintrack::model::track::{Support, TrackExtent};
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, State};
use traintrack::traintrack::variables::TrackSupportCode;

/// The default sleeper spacing, m: the window's period on sleepers.
const SPACING: f64 = 0.625;

/// What runs over the rail in a comparison.
#[derive(Clone, Copy, Debug)]
enum Case {
    Smooth,
    Dip,
    Flat,
}

/// One vehicle on `support`; its front at x0 on the route, the rail's feature 15 m ahead of it.
fn vehicle(support: Support, case: Case, speed: f64, x0: f64) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed,
        x0,
        ..Config::default()
    };
    c.track.support = support;
    match case {
        Case::Smooth => {}
        Case::Dip => {
            c.rail.dip_depth = 1e-3;
            c.rail.dip_length = 1.0;
            c.rail.dip_x = x0 + 15.0;
        }
        Case::Flat => {
            // A 50 mm flat needs v dt <= l / 10: dt = 2.5e-5 s covers 120 m/s.
            c.rail.flat_length = 0.05;
            c.rail.flat_axle = 1;
            c.solver.dt = 2.5e-5;
        }
    }
    c
}

fn window_config(support: Support, case: Case, speed: f64, x0: f64, margin: f64) -> Config {
    let mut c = vehicle(support, case, speed, x0);
    c.track.extent = TrackExtent::Endless;
    c.track.window_margin = margin;
    c.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
    c
}

/// The reference: an extent-1 section of `bays` sleeper bays with the train front at x0 in its
/// middle. Its sleepers lie at (i + 1/2) l_s from route 0, as the window's do.
fn section_config(support: Support, case: Case, speed: f64, x0: f64, bays: usize) -> Config {
    let mut c = vehicle(support, case, speed, x0);
    c.track.length = bays as f64 * SPACING;
    c.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
    c
}

/// Bays in the window of `margin` for one vehicle (axles 2.5 to 22.5 m behind its front).
fn window_bays(margin: f64) -> usize {
    (((20.0 + 2.0 * margin) / SPACING).ceil() + 1.0) as usize
}

/// The train front that puts the vehicle's centre (12.5 m behind its front) mid-section.
fn centred_front(bays: usize) -> f64 {
    0.5 * bays as f64 * SPACING + 12.5
}

/// The signals compared: the rail under each axle, the vehicle's bounces and accelerations, the
/// contact forces, and the sleeper, rail seat and ballast under the probe ahead of the train.
fn signals(sim: &Simulation) -> Vec<f64> {
    let v = sim.vehicle(0);
    let mut out = vec![v.body.z, v.body.phi, v.body.z_tt, v.bogies[0].z, v.bogies[1].z];
    out.extend(v.bogies.iter().map(|b| b.z_tt));
    for w in v.wheelsets {
        out.extend([sim.track_point(w.position).w, w.z, w.p]);
    }
    let sleeper = sim.sleeper_near(v.wheelsets[0].position);
    out.extend([sleeper.z, sleeper.railseat_force, sleeper.ballast_z]);
    out
}

/// max |window - section| / peak for one case over `travel` m at each margin, the section three
/// windows of `largest` margin long.
fn window_errors(support: Support, case: Case, speed: f64, margins: &[f64], largest: f64, travel: f64) -> Vec<f64> {
    let bays = 3 * window_bays(largest);
    let x0 = centred_front(bays);
    let t = travel / speed;
    let reference = record(
        &mut Simulation::new(&section_config(support, case, speed, x0, bays)).unwrap(),
        t,
        signals,
    );
    (margins.iter())
        .map(|&margin| {
            let mut window = Simulation::new(&window_config(support, case, speed, x0, margin)).unwrap();
            let start = window.window_x0();
            let e = worst_relative(&record(&mut window, t, signals), &reference);
            assert!(
                window.window_x0() >= start + travel - 2.0 * SPACING,
                "the window must have travelled with the train"
            );
            e
        })
        .collect()
}

/// At the default margin the window equals the section on both supports: the lightly damped
/// track's hardest cases of the table in docs/window.md (the flat at 120 m/s, the dip at 120 m/s,
/// the smooth start at 30 m/s), over 30 m of travel.
#[test]
fn the_window_on_sleepers_equals_a_section_three_windows_long_at_the_default_margin() {
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        for (case, speed) in [(Case::Flat, 120.0), (Case::Dip, 120.0), (Case::Smooth, 30.0)] {
            let e = window_errors(support, case, speed, &[30.0], 30.0, 30.0)[0];
            println!("ORACLE window vs section on {support:?}, {case:?} at {speed} m/s, margin 30 m: {e:.3e}");
            // The contract's criterion is 1e-3 of peak; measured at most 1.3e-6 (support 3's
            // smooth start), so 1e-4 catches a window that loses what it should hold.
            assert!(e <= 1e-4, "{support:?} {case:?} {speed}: {e}");
        }
    }
}

/// The table of docs/window.md for supports 2 and 3 (minutes: run by hand, see the module doc).
#[test]
#[ignore]
fn margin_table_on_sleepers() {
    let margins = [5.0, 10.0, 15.0, 20.0, 30.0];
    println!(
        "| support | case | speed m/s | {} |",
        margins.map(|m| format!("margin {m} m")).join(" | ")
    );
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        for case in [Case::Smooth, Case::Dip, Case::Flat] {
            for speed in [30.0, 60.0, 120.0] {
                let errors: Vec<String> = (window_errors(support, case, speed, &margins, 30.0, 60.0).iter())
                    .map(|e| format!("{e:.1e}"))
                    .collect();
                println!(
                    "| {} | {case:?} | {speed} | {} |",
                    TrackSupportCode::from(support).code(),
                    errors.join(" | ")
                );
            }
        }
    }
}

/// Fast and reference solvers agree with the window moving over sleepers (shifts included), for
/// every law: the states to 1e-10 of their largest entries, the contact forces to 1e-10 Q.
#[test]
fn fast_equals_reference_in_the_window_on_sleepers() {
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        for contact in ContactModel::ALL {
            let mut c = window_config(support, Case::Dip, 60.0, 10.0, 10.0);
            c.contact = contact;
            assert_fast_equals_reference_in_window(&c, 1000, 4.0 * SPACING, &format!("{support:?} {contact:?}"));
        }
    }
}

/// A state saved before shifts over sleepers continues bit for bit; the window moves by whole
/// bays; a crafted window is refused.
#[test]
fn a_restored_state_on_sleepers_continues_bit_for_bit_across_shifts() {
    let c = window_config(Support::ThreeLayer, Case::Dip, 90.0, 40.0, 30.0);
    let mut a = Simulation::new(&c).unwrap();
    a.step(0.05).unwrap();
    let x0 = a.window_x0();
    let saved: State = serde_json::from_slice(&serde_json::to_vec(a.state()).unwrap()).unwrap();
    a.step(0.1).unwrap();
    assert!(
        a.window_x0() >= x0 + 8.0,
        "the window must have moved: {x0} -> {}",
        a.window_x0()
    );
    let bays = a.window_x0() / SPACING;
    assert_eq!(bays, bays.round(), "whole bays: {bays}");
    let mut b = Simulation::new(&c).unwrap();
    b.restore(&saved).unwrap();
    b.step(0.1).unwrap();
    let bits = |s: &State| {
        s.q.iter()
            .chain(&s.qd)
            .chain(&s.x)
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(a.state()), bits(b.state()));
    let mut crafted = saved.clone();
    crafted.window_start += 200;
    assert!(b.restore(&crafted).unwrap_err().contains("does not hold the train"));
}

/// Far along the route: a run starting at train.x0 = 1e6 m (a whole number of bays from 0 plus
/// the same offset) gives what the same run near 0 gives.
#[test]
fn a_run_a_thousand_kilometres_along_on_sleepers_keeps_its_precision() {
    let far_x0 = (1e6 / SPACING).round() * SPACING;
    let near = record(
        &mut Simulation::new(&window_config(Support::TwoLayer, Case::Dip, 90.0, 0.0, 30.0)).unwrap(),
        0.3,
        signals,
    );
    let far = record(
        &mut Simulation::new(&window_config(Support::TwoLayer, Case::Dip, 90.0, far_x0, 30.0)).unwrap(),
        0.3,
        signals,
    );
    let e = worst_relative(&far, &near);
    println!("ORACLE on sleepers, x0 = {far_x0} m vs x0 = 0: {e:.3e}");
    // Measured 4e-10: the far run's positions carry 1e6 m in their leading digits.
    assert!(e < 1e-8, "{e}");
}

/// The sleeper outputs are route positions too: under the standing train they read the loaded
/// sleeper (support 3: its ballast mass deflects too); outside the window, 0.
#[test]
fn probes_read_sleepers_inside_the_window_and_zero_outside() {
    let mut c = window_config(Support::ThreeLayer, Case::Smooth, 0.0, 500.0, 30.0);
    c.probes = Probes::at(&[497.5, 1e4, -3.0]);
    let sim = Simulation::new(&c).unwrap();
    let under = sim.probe_sleeper(0);
    assert!(
        under.z > 1e-5 && under.ballast_z > 1e-6 && under.railseat_force > 1e3,
        "under the front wheelset: {under:?}"
    );
    assert_eq!(sim.probe_sleeper(1), Default::default());
    assert_eq!(sim.probe_sleeper(2), Default::default());
    // The endless track's length plays no part: one that is no whole number of bays is accepted.
    c.track.length = 100.1;
    Simulation::new(&c).expect("extent 2 ignores track.length");
}
