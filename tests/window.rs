//! The endless track (track.extent = 2, model.md 2c): a window of whole periods that travels with
//! the train, checked against an extent-1 section three windows long with the train in its middle.

mod common;

use common::sim::{assert_fast_equals_reference_in_window, record, worst_relative};
use traintrack::model::irregularity::Spectrum;
use traintrack::model::track::TrackExtent;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation};

/// Element length of the default track, m (the window's period for support 1).
const H: f64 = 0.5;

/// What runs over the rail in a comparison.
#[derive(Clone, Copy, Debug)]
enum Case {
    Smooth,
    Dip,
    Flat,
}

/// One vehicle; its front at x0 on the route, the rail's feature 15 m ahead of it.
fn vehicle(case: Case, speed: f64, x0: f64) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed,
        x0,
        ..Config::default()
    };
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

fn window_config(case: Case, speed: f64, x0: f64, margin: f64) -> Config {
    let mut c = vehicle(case, speed, x0);
    c.track.extent = TrackExtent::Endless;
    c.track.window_margin = margin;
    c.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
    c
}

/// The reference: an extent-1 section of `length` (a whole number of elements of H) with the
/// train front at x0 in its middle, on the same route positions and mesh.
fn section_config(case: Case, speed: f64, x0: f64, length: f64) -> Config {
    let mut c = vehicle(case, speed, x0);
    c.track.length = length;
    c.track.elements = (length / H).round() as usize;
    c.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
    c
}

/// The signals compared: the rail under each axle, the vehicle's bounces and accelerations, the
/// contact forces.
fn signals(sim: &Simulation) -> Vec<f64> {
    let v = sim.vehicle(0);
    let mut out = vec![v.body.z, v.body.phi, v.body.z_tt, v.bogies[0].z, v.bogies[1].z];
    out.extend(v.bogies.iter().map(|b| b.z_tt));
    for w in v.wheelsets {
        out.extend([sim.track_point(w.position).w, w.z, w.p]);
    }
    out
}

/// Route position of the train front so that the reference section holds it in its middle
/// (a whole number of elements, so both meshes have their nodes at the same route positions).
fn centred_front(length: f64) -> f64 {
    // The vehicle's axles lie 2.5 to 22.5 m behind its front: centre 12.5 m behind.
    ((0.5 * length + 12.5) / H).round() * H
}

/// The window against the section of three windows (the largest tested), travelling 60 m, for
/// each margin; prints the table of docs/window.md and checks the default margin meets 1e-3.
#[test]
fn the_window_equals_a_section_three_windows_long_and_sets_the_margin() {
    let margins = [5.0, 10.0, 15.0, 20.0, 30.0];
    // L_w for the largest margin: (ceil((20 + 2 m) / h) + 1) h.
    let largest = margins[margins.len() - 1];
    let length = 3.0 * (((20.0 + 2.0 * largest) / H).ceil() + 1.0) * H;
    let x0 = centred_front(length);
    println!(
        "| case | speed m/s | {} |",
        margins.map(|m| format!("margin {m} m")).join(" | ")
    );
    let mut worst_at_default = 0.0_f64;
    for case in [Case::Smooth, Case::Dip, Case::Flat] {
        for speed in [30.0, 60.0, 120.0] {
            let t = 60.0 / speed;
            let reference = record(
                &mut Simulation::new(&section_config(case, speed, x0, length)).unwrap(),
                t,
                signals,
            );
            let errors: Vec<f64> = margins
                .iter()
                .map(|&m| {
                    let mut sim = Simulation::new(&window_config(case, speed, x0, m)).unwrap();
                    worst_relative(&record(&mut sim, t, signals), &reference)
                })
                .collect();
            println!(
                "| {case:?} | {speed} | {} |",
                errors
                    .iter()
                    .map(|e| format!("{e:.1e}"))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
            worst_at_default = worst_at_default.max(errors[margins.iter().position(|&m| m == 30.0).unwrap()]);
        }
    }
    println!("ORACLE window vs section 3 L_w: worst relative error at the default margin = {worst_at_default:.3e}");
    assert!(worst_at_default <= 1e-3, "{worst_at_default}");
}

/// The window moves with the train by whole periods; its position is in the state, and a state
/// restored (through its serialized form) before a shift continues bit for bit across it.
#[test]
fn a_restored_state_continues_bit_for_bit_across_a_shift() {
    let c = window_config(Case::Dip, 90.0, 40.0, 30.0);
    let mut a = Simulation::new(&c).unwrap();
    a.step(0.05).unwrap();
    let x0 = a.window_x0();
    let saved: traintrack::model::State = serde_json::from_slice(&serde_json::to_vec(a.state()).unwrap()).unwrap();
    a.step(0.2).unwrap();
    assert!(
        a.window_x0() >= x0 + 10.0,
        "the window must have moved: {x0} -> {}",
        a.window_x0()
    );
    assert_eq!((a.window_x0() / H).fract(), 0.0, "whole periods");
    let mut b = Simulation::new(&c).unwrap();
    b.restore(&saved).unwrap();
    b.step(0.2).unwrap();
    assert!(a.state() == b.state(), "the restored run differs");
    let bits = |s: &traintrack::model::State| s.q.iter().chain(&s.x).map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a.state()), bits(b.state()));

    let mut crafted = saved.clone();
    crafted.window_start += 100;
    let e = b.restore(&crafted).unwrap_err();
    assert!(e.contains("does not hold the train"), "{e}");
    let mut section = Simulation::new(&section_config(Case::Dip, 90.0, 40.0, 100.0)).unwrap();
    let mut with_window = section.state().clone();
    with_window.window_start = 3;
    assert!(section.restore(&with_window).unwrap_err().contains("track.extent = 1"));
}

/// Fast and reference solvers agree with the window moving (shifts included): the track and
/// vehicle states to 1e-10 of their largest entries, the contact forces to 1e-10 Q (the measure of
/// tests/solver_equivalence.rs).
#[test]
fn fast_equals_reference_in_the_window() {
    for contact in [
        ContactModel::TwoWayHertz,
        ContactModel::Rigid,
        ContactModel::NonlinearHertz,
    ] {
        let mut c = window_config(Case::Dip, 60.0, 10.0, 10.0);
        c.contact = contact;
        assert_fast_equals_reference_in_window(&c, 1500, 5.0, &format!("{contact:?}"));
    }
}

/// Far along the route: a run starting at train.x0 = 1e6 m gives what the same run at 0 gives
/// (the window's origin is a whole number of periods; positions keep their precision).
#[test]
fn a_run_a_thousand_kilometres_along_the_route_keeps_its_precision() {
    let near = record(
        &mut Simulation::new(&window_config(Case::Dip, 90.0, 0.0, 30.0)).unwrap(),
        0.5,
        signals,
    );
    let mut far_sim = Simulation::new(&window_config(Case::Dip, 90.0, 1e6, 30.0)).unwrap();
    let far = record(&mut far_sim, 0.5, signals);
    let e = worst_relative(&far, &near);
    println!("ORACLE x0 = 1e6 m vs x0 = 0: {e:.3e}");
    assert!(e < 1e-6, "{e}");
    assert!(far_sim.window_x0() > 1e6 - 100.0);
}

/// Probes are route positions: inside the window they read the rail, outside 0.
#[test]
fn probes_read_route_positions_and_zero_outside_the_window() {
    let mut c = window_config(Case::Smooth, 0.0, 500.0, 30.0);
    c.probes = Probes::at(&[495.0, 1e4, -3.0]);
    let sim = Simulation::new(&c).unwrap();
    assert!(sim.probe(0).w > 1e-4, "under the standing vehicle: {}", sim.probe(0).w);
    assert_eq!((sim.probe(1).w, sim.probe(2).w), (0.0, 0.0));
}

#[test]
fn bad_windows_are_refused_naming_the_field() {
    let mut c = window_config(Case::Smooth, 30.0, 0.0, 0.3);
    assert_eq!(
        Simulation::new(&c).unwrap_err().field,
        "track.window.margin",
        "below one period"
    );
    c.track.window_margin = 3000.0;
    let e = Simulation::new(&c).unwrap_err();
    assert_eq!(e.field, "track.window.margin", "{e}");
    assert!(e.to_string().contains("element limit"), "{e}");
    c.track.window_margin = 30.0;
    c.track.ends = traintrack::model::TrackEnds::Clamped;
    Simulation::new(&c).expect("clamped window ends are supported");
}

/// The random profile repeats after rail.psd.length; passing it is told once.
#[test]
fn the_random_profile_repeats_after_its_length_and_says_so_once() {
    let mut c = window_config(Case::Smooth, 100.0, 0.0, 30.0);
    c.rail.psd = Spectrum::GermanHigh;
    c.rail.psd_length = 200.0;
    let mut sim = Simulation::new(&c).unwrap();
    let r0 = sim.wheelset(0, 0).irregularity;
    sim.step(1.0).unwrap();
    assert!(sim.profile_repeat_note().is_none(), "100 m travelled");
    sim.step(1.0).unwrap();
    let r1 = sim.wheelset(0, 0).irregularity;
    assert!((r1 - r0).abs() < 1e-9 * r0.abs().max(1e-3), "{r0} vs {r1} after 200 m");
    assert!(sim.profile_repeat_note().unwrap().contains("rail.psd.length = 200 m"));
    sim.step(0.1).unwrap();
    assert!(sim.profile_repeat_note().is_none(), "told once");
    c.rail.psd_length = 10.0;
    assert_eq!(Simulation::new(&c).unwrap_err().field, "rail.psd.length");
}

/// Every law in the window, with an actuator force held from the start, equals the section at
/// the default margin (the dip, 60 m/s).
#[test]
fn every_law_with_an_input_in_the_window_equals_the_section() {
    let length = 3.0 * (((20.0 + 2.0 * 30.0) / H).ceil() + 1.0) * H;
    let x0 = centred_front(length);
    let inputs = traintrack::model::Inputs {
        actuator: vec![[3e3, -2e3]],
        train_acceleration: 0.0,
    };
    for contact in ContactModel::ALL {
        let run = |mut c: Config| {
            c.contact = contact;
            let mut sim = Simulation::new(&c).unwrap();
            sim.start_with(&inputs).unwrap();
            record(&mut sim, 1.0, signals)
        };
        let reference = run(section_config(Case::Dip, 60.0, x0, length));
        let window = run(window_config(Case::Dip, 60.0, x0, 30.0));
        let e = worst_relative(&window, &reference);
        println!("ORACLE window vs section, {contact:?}, dip at 60 m/s with actuators: {e:.3e}");
        assert!(e <= 1e-3, "{contact:?}: {e}");
    }
}
