//! The start in static equilibrium (model.md 2d): every wheel on the rail as it is, the track
//! deflected under the train as it stands, the actuators' static deflection; the paper's start
//! (the train on rigid ground, a level rail) the exact zero state.

mod common;

use common::beam::Beam;
use traintrack::model::irregularity::Spectrum;
use traintrack::model::{Config, ContactModel, Inputs, Simulation};

/// A standing train (speed 0) with its front half on the compliant track.
fn standing(contact: ContactModel) -> Config {
    Config {
        contact,
        speed: 0.0,
        vehicles: 2,
        x0: 70.0,
        ..Config::default()
    }
}

/// The largest |P| / Q over `t` seconds of a simulation.
fn largest_force(sim: &mut Simulation, t: f64) -> f64 {
    let (q, axles) = (sim.system().train.axle_load, sim.system().train.axles());
    let mut largest = 0.0_f64;
    let steps = (t / 1e-3).round() as usize;
    for _ in 0..steps {
        sim.step(1e-3).unwrap();
        for p in &sim.state().p[..axles] {
            largest = largest.max(p.abs() / q);
        }
    }
    largest
}

/// Before model.md 2d the wheels started at V = 0 whatever the rail under them: a train standing
/// on rail.psd = 2 saw |P| up to 2.9 Q and lifted wheels. Now it stays still, every law.
#[test]
fn a_standing_train_on_a_random_rail_and_on_a_dip_stays_still() {
    for contact in ContactModel::ALL {
        let mut random = standing(contact);
        random.rail.psd = Spectrum::GermanHigh;
        let mut dip = standing(contact);
        dip.rail.dip_depth = 2e-3;
        dip.rail.dip_length = 1.0;
        // Under the front wheelset of the first vehicle: 70 - 2.5 = 67.5 m.
        dip.rail.dip_x = 67.0;
        for (what, c) in [("rail.psd = 2", random), ("a dip", dip)] {
            let mut sim = Simulation::new(&c).unwrap();
            let r_max = (0..8)
                .map(|j| sim.wheelset(j / 4, j % 4).irregularity.abs())
                .fold(0.0, f64::max);
            assert!(
                r_max > 1e-4,
                "{what}: the wheels must stand on an irregularity ({r_max})"
            );
            let p = largest_force(&mut sim, 1.0);
            println!("ORACLE standing train, {contact:?} on {what}: max |P| / Q = {p:.3e} over 1 s");
            assert!(p <= 0.02, "{contact:?} on {what}: |P| reached {p} Q");
            assert_eq!(sim.wheels_off(), 0, "{contact:?} on {what}");
        }
    }
}

/// The rail under a standing vehicle in the middle of the section starts at the static deflection
/// of the infinite beam under its four axle loads (model.md 7), and stays there.
#[test]
fn a_standing_train_starts_at_the_static_deflection() {
    for contact in ContactModel::ALL {
        let c = Config {
            vehicles: 1,
            x0: 62.5,
            ..standing(contact)
        };
        let mut sim = Simulation::new(&c).unwrap();
        let t = &c.track;
        let beam = Beam {
            ei: t.ei,
            m: t.mass,
            k: t.k,
            c: t.c,
            mu: t.mu,
        };
        let q = sim.system().train.axle_load;
        let loads: Vec<(f64, f64)> = (0..4).map(|j| (sim.wheelset(0, j).position, q)).collect();
        let peak = beam.static_w_sum(&loads, loads[0].0);
        let mut worst = 0.0_f64;
        for &(x, _) in &loads {
            let (w, want) = (sim.track_point(x).w, beam.static_w_sum(&loads, x));
            worst = worst.max((w - want).abs() / peak);
        }
        let start: Vec<f64> = (0..4).map(|j| sim.wheelset(0, j).z).collect();
        for (j, z) in start.iter().enumerate() {
            let w = sim.track_point(loads[j].0).w;
            assert!(
                (z - w).abs() <= 1e-12 * peak,
                "{contact:?}: V = W at axle {j}: {z} vs {w}"
            );
        }
        println!(
            "ORACLE static start ({contact:?}): rail under the axles vs the infinite beam: {:.3e} %",
            100.0 * worst
        );
        assert!(worst < 2e-3, "{contact:?}: {worst}");
        sim.step(0.5).unwrap();
        let drift = (0..4)
            .map(|j| (sim.wheelset(0, j).z - start[j]).abs() / peak)
            .fold(0.0, f64::max);
        println!("ORACLE static start ({contact:?}): drift of the wheelsets over 0.5 s: {drift:.3e} of W");
        assert!(drift < 1e-6, "{contact:?}: the standing train moved by {drift} of W");
    }
}

/// A constant actuator force set before the first step starts at its static deflection: no jolt.
#[test]
fn a_constant_actuator_force_starts_still() {
    for contact in ContactModel::ALL {
        for x0 in [-10.0, 62.5] {
            let c = Config {
                vehicles: 1,
                x0,
                ..standing(contact)
            };
            let mut sim = Simulation::new(&c).unwrap();
            let f = 2e4;
            sim.start_with(&Inputs {
                actuator: vec![[f, 0.5 * f]],
                train_acceleration: 0.0,
            })
            .unwrap();
            let stroke = sim.stroke(0, 0);
            let mut largest = 0.0_f64;
            for _ in 0..500 {
                sim.step(1e-3).unwrap();
                largest = largest.max(sim.body(0).z_tt.abs()).max(sim.bogie(0, 0).z_tt.abs());
            }
            println!("ORACLE actuator start ({contact:?}, x0 = {x0}): max body/bogie |a| = {largest:.3e} m/s2");
            assert!(largest < 1e-6, "{contact:?}, x0 = {x0}: |a| = {largest}");
            // The vehicle is statically determinate: the secondary spring at bogie 1 extends by
            // f / k2 whatever the other actuator does (tests/inputs.rs has the body's part).
            let want = f / c.vehicle.k2;
            assert!(
                (stroke - want).abs() < 1e-9 * want,
                "{contact:?}: stroke {stroke} vs {want}"
            );
            assert!(
                (sim.stroke(0, 0) - stroke).abs() < 1e-9,
                "{contact:?}: the stroke stays"
            );
        }
    }
}

/// The paper's start (the train on rigid ground before the section, a level rail): the zero
/// state, bit for bit, so its runs keep their numbers.
#[test]
fn the_paper_start_is_the_exact_zero_state() {
    for contact in ContactModel::ALL {
        let sim = Simulation::new(&Config {
            contact,
            ..Config::default()
        })
        .unwrap();
        let s = sim.state();
        for v in [&s.q, &s.qd, &s.qdd, &s.x, &s.xd, &s.xdd, &s.p] {
            assert!(v.iter().all(|x| x.to_bits() == 0), "{contact:?}: not the +0 state");
        }
    }
}

/// Through the FMU: an actuator force set in initialization mode enters the start.
#[test]
fn an_input_set_during_initialization_enters_the_equilibrium() {
    use fmi2::{Model, Phase};
    use traintrack::traintrack::{value_reference, TrainTrack};
    let mut model = TrainTrack::new();
    let vr = |name: &str| value_reference(name).unwrap();
    model.set_integer(vr("vehicles"), 1, Phase::Instantiated).unwrap();
    model.set_real(vr("speed"), 0.0, Phase::Instantiated).unwrap();
    let before = model.get_real(vr("vehicle[1].bogie[1].stroke")).unwrap();
    model
        .set_real(vr("vehicle[1].bogie[1].actuator.F"), 1e4, Phase::InitializationMode)
        .unwrap();
    let after = model.get_real(vr("vehicle[1].bogie[1].stroke")).unwrap();
    assert!(
        after > before + 1e-3,
        "the start has the actuator's stroke: {before} -> {after}"
    );
    model.exit_initialization().unwrap();
    model.do_step(0.1).unwrap();
    let a = model.get_real(vr("vehicle[1].body.a")).unwrap();
    assert!(a.abs() < 1e-6, "no jolt: body a = {a}");
}
