//! The host's inputs: the actuator forces of the active suspension and the train's acceleration.

use traintrack::model::{Config, ContactModel, Simulation, StepError};

/// A constant actuator force F at bogie 1 of a vehicle standing on rigid ground: an internal force
/// pair, so the wheels and bogies do not move; the secondary suspension there takes the stroke
/// e = F / k2, so the body point above bogie 1 rises by F / k2 and the rear one stays:
/// zc = -F / (2 k2), phic = -F / (2 a k2) (up is negative).
#[test]
fn a_constant_actuator_force_gives_the_static_stroke_f_over_k2() {
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let c = Config {
            contact,
            vehicles: 1,
            speed: 0.0,
            x0: -10.0,
            ..Config::default()
        };
        let mut sim = Simulation::new(&c).unwrap();
        let f = 5e3;
        sim.inputs_mut().actuator[0][0] = f;
        sim.step(30.0).unwrap();
        let (k2, a) = (c.vehicle.k2, c.vehicle.a);
        let body = sim.body(0);
        let (zc, phic) = (-f / (2.0 * k2), -f / (2.0 * a * k2));
        let err = |x: f64, y: f64| (x - y).abs() / y.abs();
        println!(
            "ORACLE static actuator ({contact:?}): body z error = {:.3e} %, pitch {:.3e} %, bogie z {:.3e} of zc, wheel load change {:.3e} of F",
            100.0 * err(body.z, zc),
            100.0 * err(body.phi, phic),
            sim.bogie(0, 0).z.abs() / zc.abs(),
            sim.wheelset(0, 0).p.abs() / f
        );
        // Measured: 1.3e-13 (z) and 1.5e-13 (pitch) relative.
        assert!(
            err(body.z, zc) < 1e-11 && err(body.phi, phic) < 1e-11,
            "{contact:?}: body z {} vs {zc}, phi {} vs {phic}",
            body.z,
            body.phi
        );
        assert!(
            sim.bogie(0, 0).z.abs() < 1e-9 * zc.abs() * 1e3,
            "the bogie stays: {}",
            sim.bogie(0, 0).z
        );
        assert!(sim.wheelset(0, 0).p.abs() < 1e-6 * f, "the wheel loads do not change");
    }
}

/// Braking from 60 m/s at -1 m/s²: speed and position follow v0 + a t and v0 t + a t²/2, and the
/// train stops after v0 / |a| and stands (it never runs backwards).
#[test]
fn braking_follows_the_closed_form_kinematics_and_stops() {
    let c = Config {
        vehicles: 1,
        speed: 60.0,
        x0: -30.0,
        ..Config::default()
    };
    let mut sim = Simulation::new(&c).unwrap();
    sim.inputs_mut().train_acceleration = -1.0;
    for k in 1..=70 {
        sim.step(1.0).unwrap();
        let t = k as f64;
        let (v, x) = if t < 60.0 {
            (60.0 - t, -30.0 + 60.0 * t - 0.5 * t * t)
        } else {
            (0.0, -30.0 + 1800.0)
        };
        assert!((sim.speed() - v).abs() < 1e-9, "t = {t}: speed {} vs {v}", sim.speed());
        assert!(
            (sim.x_front() - x).abs() < 1e-7,
            "t = {t}: x_front {} vs {x}",
            sim.x_front()
        );
    }
}

/// Rigid contact is validated against its stable step at the start speed; a train that
/// accelerates out of that range is stopped with an error, and the failed call is undone.
#[test]
fn an_accelerating_rigid_train_stops_at_the_edge_of_its_stable_range() {
    // At dt = 1.4e-4 rigid contact is stable up to sqrt(8 / 1.4e-4) = 239 m/s, below the
    // largest speed, 250 m/s.
    let c = Config {
        contact: ContactModel::Rigid,
        vehicles: 1,
        speed: 230.0,
        x0: -30.0,
        solver: traintrack::model::SolverSettings {
            dt: 1.4e-4,
            ..Default::default()
        },
        ..Config::default()
    };
    let mut sim = Simulation::new(&c).unwrap();
    sim.inputs_mut().train_acceleration = 10.0;
    let before = sim.state().clone();
    let e = sim.step(1.0).unwrap_err();
    assert!(matches!(e, StepError::Unstable { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("m/s, where rigid contact is stable only with steps up to"),
        "{e}"
    );
    assert_eq!(sim.state(), &before, "the failed call changes nothing");
}

/// A train that would accelerate past 250 m/s (speed's max) is refused before the call
/// changes anything, naming the speeds and the range; a call that ends at 250 m/s runs.
#[test]
fn a_train_cannot_accelerate_past_the_largest_speed() {
    let c = Config {
        vehicles: 1,
        speed: 245.0,
        x0: -30.0,
        ..Config::default()
    };
    let mut sim = Simulation::new(&c).unwrap();
    sim.inputs_mut().train_acceleration = 10.0;
    sim.step(0.5).expect("245 + 10 x 0.5 = 250 m/s: at the bound");
    assert!((sim.speed() - 250.0).abs() < 1e-9, "{}", sim.speed());
    let before = sim.state().clone();
    let e = sim.step(1e-3).unwrap_err();
    let StepError::TooFast { from, to, limit, .. } = e else {
        panic!("{e}")
    };
    assert!((from - 250.0).abs() < 1e-9 && limit == 250.0, "{from} {limit}");
    assert!((to - 250.01).abs() < 1e-8, "{to}");
    assert!(
        e.to_string().contains(" m/s to 250.01") && e.to_string().contains("speed's range [0, 250]"),
        "{e}"
    );
    assert_eq!(sim.state(), &before, "the refused call changes nothing");
    sim.inputs_mut().train_acceleration = 0.0;
    sim.step(1e-3).expect("held at 250 m/s, it runs on");
}

/// The inputs' bounds and their messages, through the FMU's setters.
#[test]
fn inputs_out_of_range_are_refused_with_their_name() {
    use fmi2::{Model, Phase};
    use traintrack::traintrack::{value_reference, TrainTrack};
    let mut model = TrainTrack::new();
    let (a, f) = (
        value_reference("train.acceleration").unwrap(),
        value_reference("vehicle[2].bogie[1].actuator.F").unwrap(),
    );
    let e = model.set_real(a, 50.0, Phase::StepComplete).unwrap_err();
    assert!(e.contains("train.acceleration = 50") && e.contains("10 m/s2"), "{e}");
    let e = model.set_real(f, -2e6, Phase::StepComplete).unwrap_err();
    assert!(
        e.contains("vehicle[2].bogie[1].actuator.F = -2000000") && e.contains("1000000 N"),
        "{e}"
    );
    model.set_real(a, -3.0, Phase::StepComplete).unwrap();
    assert_eq!(model.get_real(a).unwrap(), -3.0);
    assert!(model
        .set_real(a, 1.0, Phase::Terminated)
        .unwrap_err()
        .contains("is an input"));
}
