//! The model-side faults found by attacking the FMU: no wrong answer with a success, no cliff,
//! no half-applied call. Each test failed on the code before its fix.

use fmi2::{Model, Phase};
use traintrack::model::{Config, ContactModel, Simulation, SolverSettings, StepError, TrackConfig};
use traintrack::traintrack::{value_reference, TrainTrack};

/// The two runs that diverged silently: refused at initialization, naming the limit.
#[test]
fn rigid_contact_with_a_step_beyond_its_stable_range_is_refused() {
    for (speed, dt, limit) in [(200.0, 5e-3, "0.0002 s"), (30.0, 1e-2, "0.0016666666666666668 s")] {
        let config = Config {
            contact: ContactModel::Rigid,
            speed,
            solver: SolverSettings {
                dt,
                ..Default::default()
            },
            ..Config::default()
        };
        let e = Simulation::new(&config).expect_err("an unstable step must be refused");
        assert_eq!(e.field, "solver.dt", "{e}");
        assert!(e.expected.contains(limit), "speed {speed}: {e}");
    }
}

/// A response beyond the physical bounds is an error that names the time, the quantity and the
/// likely cause, and the failed call leaves the simulation where it was. (No accepted input or
/// state diverges: the bound is lowered to half the static deflection under one axle, which
/// the rail passes as the first bogie enters the section.)
#[test]
fn a_diverging_response_is_an_error_and_the_step_is_undone() {
    let mut config = Config {
        contact: ContactModel::Rigid,
        vehicles: 1,
        ..Config::default()
    };
    config.solver.displacement_bound = 0.5;
    let mut sim = Simulation::new(&config).unwrap();
    let before = sim.state().clone();
    let e = sim.step(0.2).unwrap_err();
    let StepError::Diverged { time, ref quantity, .. } = e else {
        panic!("expected a divergence, got {e}")
    };
    assert!(time > 0.0 && time < 0.2, "within the call: t = {time}");
    assert!(quantity.contains("rail") && quantity.contains(" at x = "), "{e}");
    assert!(e.to_string().contains("solver.dt"), "the likely cause: {e}");
    assert_eq!(sim.state(), &before, "a failed step leaves the state as it was");
}

/// The track's free vibration after the train has left decays towards zero; it must not pass
/// through subnormal numbers, on which every operation is about 100x slower.
#[test]
fn a_decaying_track_holds_no_subnormal_numbers() {
    let config = Config {
        vehicles: 1,
        speed: 60.0,
        track: TrackConfig {
            length: 20.0,
            elements: 40,
            ..TrackConfig::default()
        },
        probes: Probes::at(&[5.0, 10.0, 15.0]),
        ..Config::default()
    };
    let mut sim = Simulation::new(&config).unwrap();
    let (mut subnormal, mut nonzero_seen) = (0, false);
    for _ in 0..1500 {
        sim.step(1e-3).unwrap();
        let s = sim.state();
        subnormal += [&s.q, &s.qd, &s.qdd]
            .iter()
            .flat_map(|v| v.iter())
            .filter(|x| x.is_subnormal())
            .count();
        nonzero_seen |= s.q.iter().any(|x| *x != 0.0);
    }
    assert!(nonzero_seen, "the train deflected the track");
    assert_eq!(subnormal, 0, "{subnormal} subnormal track values over the run");
    assert!(
        sim.state().q.iter().all(|x| *x == 0.0),
        "the free vibration has decayed to zero after 1.1 s off the track"
    );
}

#[test]
fn a_step_of_too_many_substeps_is_refused_before_any_work() {
    let mut sim = Simulation::new(&Config {
        vehicles: 1,
        ..Config::default()
    })
    .unwrap();
    for h in [1e300, 1e4, 100.0 + 1e-3] {
        // The check first: were it missing, step(h) below would run for ever instead of failing.
        assert!(sim.check_step(h).is_err(), "h = {h} must be refused");
        let e = sim.step(h).unwrap_err();
        assert!(matches!(e, StepError::TooManySubsteps { .. }), "h = {h}: {e}");
        assert!(e.to_string().contains("at most 1000000"), "{e}");
    }
    assert_eq!(sim.time(), 0.0);
    sim.step(1.0).expect("10000 substeps are fine");
}

/// The memory limit counts every cached stepper: a mesh whose dt stepper would leave no room for
/// the stepper of a shortened step is refused at initialization.
#[test]
fn the_memory_limit_counts_every_cached_stepper() {
    // 10000 elements at dt = 5e-5: its inverse band of 224 MiB fitted the old per-stepper limit of
    // 256 MiB, and a second stepper took the instance to 455-482 MB.
    let fine = Config {
        track: TrackConfig {
            elements: 10_000,
            ..TrackConfig::default()
        },
        solver: SolverSettings {
            dt: 5e-5,
            ..Default::default()
        },
        vehicles: 1,
        ..Config::default()
    };
    let e = Simulation::new(&fine).expect_err("two such steppers exceed 256 MiB");
    assert!(e.to_string().contains("all cached steppers"), "{e}");
    // The band for a very short last step is about twice the band for dt (the mass matrix's own
    // decay): a budget of two dt bands is refused, one of four holds every shortened step.
    let small = Simulation::new(&Config {
        vehicles: 1,
        ..Config::default()
    })
    .unwrap()
    .solver_bytes();
    let with_budget = |max_inverse_bytes| Config {
        vehicles: 1,
        solver: SolverSettings {
            max_inverse_bytes,
            ..Default::default()
        },
        ..Config::default()
    };
    assert!(
        Simulation::new(&with_budget(2 * small)).is_err(),
        "no room reserved for a shortened step"
    );
    let budget = 4 * small;
    let mut sim = Simulation::new(&with_budget(budget)).unwrap();
    for h in [1.5e-4, 1.3e-4, 1e-4 + 1e-10, 1.9e-4, 1.05e-4] {
        sim.step(h).unwrap();
        assert!(
            sim.solver_bytes() <= budget,
            "{} bytes held, budget {budget}",
            sim.solver_bytes()
        );
    }
}

/// A refused fmi2SetFMUstate leaves the parameters and the state as they were.
#[test]
fn a_refused_restore_changes_nothing() {
    let speed = value_reference("speed").unwrap();
    let mut model = TrainTrack::new();
    model.set_real(speed, 10.0, Phase::Instantiated).unwrap();
    model.exit_initialization().unwrap();
    model.do_step(0.01).unwrap();
    let good = model.snapshot();
    let mut bad = good.clone();
    bad.config.speed = 30.0;
    bad.config.gravity = 1e308;
    bad.simulation.as_mut().unwrap().q.pop();
    assert!(model.restore(&bad).is_err());
    assert_eq!(model.get_real(speed).unwrap(), 10.0);
    assert_eq!(model.snapshot(), good);
    let mut nan = good.clone();
    nan.simulation.as_mut().unwrap().qd[3] = f64::NAN;
    assert!(model.restore(&nan).unwrap_err().contains("non-finite"));
    assert_eq!(model.snapshot(), good);
}

/// A state with a valid checksum is still checked as strictly as parameters from setters.
#[test]
fn a_crafted_state_is_validated_like_parameters_from_setters() {
    let mut model = TrainTrack::new();
    model.exit_initialization().unwrap();
    let good = model.snapshot();
    let mut crafted = good.clone();
    crafted.config.vehicles = 64;
    assert!(model.restore(&crafted).unwrap_err().contains("at most 16"));
    let mut crafted = good.clone();
    crafted.config.moving_forces = vec![(0.0, 1e6)];
    assert!(model.restore(&crafted).unwrap_err().contains("moving forces"));
    let mut crafted = good.clone();
    crafted.config.solver.max_substeps_per_call = u64::MAX;
    assert!(model.restore(&crafted).unwrap_err().contains("solver settings"));
    assert_eq!(model.snapshot(), good);
}

/// Every value a state can hold survives serialization, non-finite ones included.
#[test]
fn a_serialized_state_round_trips_every_bit() {
    let mut model = TrainTrack::new();
    model.exit_initialization().unwrap();
    model.do_step(0.05).unwrap();
    let mut snapshot = model.snapshot();
    let state = snapshot.simulation.as_mut().unwrap();
    state.q[5] = f64::NAN;
    state.x[0] = f64::NEG_INFINITY;
    state.p[1] = -0.0;
    let back = TrainTrack::deserialize(&TrainTrack::serialize(&snapshot)).expect("reads back");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (a, b) = (snapshot.simulation.as_ref().unwrap(), back.simulation.as_ref().unwrap());
    assert_eq!(
        (bits(&a.q), bits(&a.x), bits(&a.p)),
        (bits(&b.q), bits(&b.x), bits(&b.p))
    );
    assert_eq!(back.config, snapshot.config);
}

// ---- Issue 18: accepted means it runs, and answers are never absurd ----

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;
use traintrack::model::irregularity::{Irregularity, RailConfig, Spectrum};

/// A fresh scratch directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("traintrack-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `f` run in a thread, or an error if it does not return within `seconds`: a hang fails the
/// test instead of hanging it.
fn within<T: Send + 'static>(seconds: u64, f: impl FnOnce() -> T + Send + 'static) -> Result<T, String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(seconds))
        .map_err(|_| format!("did not return within {seconds} s"))
}

const LAWS: [ContactModel; 4] = [
    ContactModel::TwoWayHertz,
    ContactModel::Rigid,
    ContactModel::OneWayHertz,
    ContactModel::NonlinearHertz,
];

/// One vehicle under `contact` at `speed`, its front at x0.
fn one_vehicle(contact: ContactModel, speed: f64, x0: f64) -> Config {
    Config {
        contact,
        speed,
        x0,
        vehicles: 1,
        ..Config::default()
    }
}

/// `config` runs for `seconds` in steps of 0.1 s.
fn runs(config: &Config, seconds: f64) -> Result<Simulation, String> {
    let mut sim = Simulation::new(config).map_err(|e| e.to_string())?;
    for _ in 0..(seconds / 0.1).round() as usize {
        sim.step(0.1).map_err(|e| e.to_string())?;
    }
    Ok(sim)
}

/// A rail.profile file of (x, r) points, with a header line.
fn profile_file(dir: &Path, name: &str, points: impl Iterator<Item = (f64, f64)>) -> String {
    let mut text = String::from("x,r\n");
    for (x, r) in points {
        text += &format!("{x:?},{r:?}\n");
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn with_profile(path: &str) -> Config {
    let mut c = one_vehicle(ContactModel::TwoWayHertz, 10.0, 0.0);
    c.rail.profile = path.to_string();
    c
}

/// Fault 1: in-range actuator forces on a standing vehicle run under every law: a vehicle DOF is
/// bounded by its suspension travel, not by 100 static rail deflections (7.4 cm).
#[test]
fn in_range_actuator_forces_on_a_standing_vehicle_run() {
    for law in LAWS {
        for force in [3e4, 1e6] {
            let mut config = one_vehicle(law, 0.0, 50.0);
            config.solver.dt = 1e-3;
            let mut sim = Simulation::new(&config).unwrap();
            sim.inputs_mut().actuator[0] = [force, force];
            for _ in 0..10 {
                sim.step(0.1)
                    .unwrap_or_else(|e| panic!("{law:?}, {force} N per actuator: {e}"));
            }
            let body = sim.body(0);
            assert!(body.z < -0.05, "{law:?}: the actuators lift the body: z = {}", body.z);
        }
    }
}

/// Fault 1: a divergence of a standing train under rigid contact does not blame solver.dt and
/// the moving constraint (there is no motion). The bound is lowered below the static deflection.
#[test]
fn a_divergence_at_standstill_names_the_real_cause() {
    let mut config = one_vehicle(ContactModel::Rigid, 0.0, 50.0);
    config.solver.displacement_bound = 0.5;
    let mut sim = Simulation::new(&config).unwrap();
    let e = sim.step(1e-3).unwrap_err();
    assert!(matches!(e, StepError::Diverged { .. }), "{e}");
    assert!(!e.to_string().contains("moving rigid constraint"), "{e}");
}

/// Fault 2: irregularities inside their documented ranges run (the vehicle follows a 10 cm dip).
#[test]
fn irregularities_inside_their_ranges_run() {
    let dir = scratch("irregularities-in-range");
    let mut cases: Vec<(&str, Config)> = Vec::new();
    for depth in [0.075, 0.1] {
        let mut c = one_vehicle(ContactModel::TwoWayHertz, 10.0, 0.0);
        (c.rail.dip_depth, c.rail.dip_length, c.rail.dip_x) = (depth, 20.0, 2.0);
        cases.push(("dip 20 m at 10 m/s", c));
    }
    let mut c = one_vehicle(ContactModel::TwoWayHertz, 10.0, 0.0);
    (c.rail.joint_angle, c.rail.joint_length, c.rail.joint_x) = (0.02, 10.0, 12.0);
    cases.push(("joint 0.02 rad, 10 m ramps", c));
    let smooth = profile_file(
        &dir,
        "smooth.csv",
        (0..=80).map(|i| {
            let x = 2.0 + 0.25 * i as f64;
            (x, 0.05 * (1.0 - (2.0 * std::f64::consts::PI * (x - 2.0) / 20.0).cos()))
        }),
    );
    cases.push(("smooth 10 cm profile", with_profile(&smooth)));
    let mut c = one_vehicle(ContactModel::TwoWayHertz, 10.0, 0.0);
    (c.rail.dip_depth, c.rail.dip_length, c.rail.dip_x) = (0.02, 20.0, 2.0);
    c.track.k = 1e9;
    cases.push(("2 cm dip on track.k = 1e9", c));
    for (name, config) in &cases {
        runs(config, 4.6).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// Faults 3 and 4: only regular files are opened as rail.profile; a FIFO, a device or a
/// directory is refused at once, naming rail.profile, and a file over the size cap is refused
/// before it is read.
#[test]
fn only_regular_files_of_bounded_size_are_read_as_a_profile() {
    let dir = scratch("profile-files");
    let fifo = dir.join("fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = dir.join("big.csv");
    std::fs::File::create(&big).unwrap().set_len(100 << 20).unwrap();
    let paths = [
        fifo.to_str().unwrap().to_string(),
        "/dev/zero".into(),
        "/dev/urandom".into(),
        dir.to_str().unwrap().to_string(),
        big.to_str().unwrap().to_string(),
    ];
    for path in paths {
        let config = with_profile(&path);
        let result = within(5, move || Simulation::new(&config).map(|_| ()));
        let e = result.unwrap_or_else(|hang| panic!("{path}: {hang}")).expect_err(&path);
        assert_eq!(e.field, "rail.profile", "{e}");
        let why = e.to_string();
        if path.ends_with("big.csv") {
            assert!(why.contains("MiB"), "names the size cap: {why}");
        } else {
            assert!(why.contains("regular file"), "{why}");
        }
    }
}

/// Fault 5: the profile's data are part of the FMU state: a restore reads no file, so a changed
/// or deleted file does not change the trajectory.
#[test]
fn a_restore_uses_the_profile_data_in_the_state_and_reads_no_file() {
    let dir = scratch("profile-state");
    let bump = |scale: f64| {
        move |i: usize| {
            let x = 2.0 + 0.25 * i as f64;
            (x, scale * (1.0 - (2.0 * std::f64::consts::PI * (x - 2.0) / 10.0).cos()))
        }
    };
    let path = profile_file(&dir, "p.csv", (0..=40).map(bump(0.002)));
    let vr = |name: &str| value_reference(name).unwrap();
    let mut model = TrainTrack::new();
    model.set_integer(vr("vehicles"), 1, Phase::Instantiated).unwrap();
    model.set_real(vr("speed"), 10.0, Phase::Instantiated).unwrap();
    model
        .set_string(vr("rail.profile"), &path, Phase::Instantiated)
        .unwrap();
    model.exit_initialization().unwrap();
    model.do_step(0.3).unwrap();
    let bytes = TrainTrack::serialize(&model.snapshot());
    // Another file at the same path, then none.
    profile_file(&dir, "p.csv", (0..=40).map(bump(0.004)));
    let mut changed = TrainTrack::new();
    changed.restore(&TrainTrack::deserialize(&bytes).unwrap()).unwrap();
    std::fs::remove_file(&path).unwrap();
    let mut restored = TrainTrack::new();
    restored.restore(&TrainTrack::deserialize(&bytes).unwrap()).unwrap();
    let p = vr("vehicle[1].wheelset[1].P");
    for _ in 0..10 {
        for m in [&mut model, &mut changed, &mut restored] {
            m.do_step(0.1).unwrap();
        }
        let expected = model.get_real(p).unwrap();
        assert_eq!(changed.get_real(p).unwrap(), expected, "a changed file");
        assert_eq!(restored.get_real(p).unwrap(), expected, "a deleted file");
    }
}

/// Largest |r| over [from, to] in steps of 1 mm.
fn largest_r(irr: &Irregularity, from: f64, to: f64) -> f64 {
    let n = ((to - from) / 1e-3) as usize;
    (0..=n)
        .map(|i| irr.at(from + 1e-3 * i as f64).r.abs())
        .fold(0.0, f64::max)
}

/// Fault 6: the spline and its blend beyond the record's ends stay within the knots' range (and
/// 0) widened by a quarter of it; a file whose curve would not is refused.
#[test]
fn a_profile_never_leaves_its_knots_range_by_more_than_a_quarter() {
    let dir = scratch("profile-overshoot");
    // Noisy data, |r| <= 4.5 mm every 0.25 m (a deterministic generator).
    let mut seed = 12345u64;
    let mut noise = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 9e-3
    };
    let points: Vec<(f64, f64)> = (0..400).map(|i| (10.0 + 0.25 * i as f64, noise())).collect();
    let (lo, hi) = points
        .iter()
        .fold((0.0f64, 0.0f64), |(l, h), p| (l.min(p.1), h.max(p.1)));
    let path = profile_file(&dir, "noisy.csv", points.iter().copied());
    let irr = Irregularity::new(&RailConfig {
        profile: path,
        ..RailConfig::default()
    })
    .expect("realistic noisy data are accepted");
    let largest = largest_r(&irr, 0.0, 125.0);
    let bound = hi.max(-lo) + 0.25 * (hi - lo);
    assert!(largest <= bound, "|r| reaches {largest:e} m; bound {bound:e} m");
    // Crafted knots whose spline swings far beyond them.
    let crafted = profile_file(
        &dir,
        "crafted.csv",
        [(0.0, 0.0), (1e-6, 0.1), (1.0, -0.1), (2.0, 0.1)].into_iter(),
    );
    let e = Irregularity::new(&RailConfig {
        profile: crafted,
        ..RailConfig::default()
    })
    .expect_err("a curve far outside its knots is refused");
    assert_eq!(e.field, "rail.profile", "{e}");
}

/// Fault 10: every irregularity's depth and extent is bounded; nothing non-finite comes out.
#[test]
fn irregularities_of_absurd_size_are_refused() {
    let dir = scratch("absurd-irregularities");
    let mut deep_joint = RailConfig {
        joint_angle: 0.1,
        joint_length: 1e4,
        ..RailConfig::default()
    };
    assert_eq!(Irregularity::new(&deep_joint).unwrap_err().field, "rail.joint.length");
    deep_joint.joint_length = 2.0;
    Irregularity::new(&deep_joint).expect("0.1 rad over 2 m ramps: a 10 cm deep joint");
    let huge_wheel = RailConfig {
        flat_length: 0.05,
        wheel_radius: 1e308,
        ..RailConfig::default()
    };
    assert_eq!(Irregularity::new(&huge_wheel).unwrap_err().field, "wheel.radius");
    let far = profile_file(&dir, "far.csv", [(-1.7e308, 0.0), (1.7e308, 0.0)].into_iter());
    let e = Irregularity::new(&RailConfig {
        profile: far,
        ..RailConfig::default()
    })
    .unwrap_err();
    assert_eq!(e.field, "rail.profile", "{e}");
}

/// Fault 11: a crafted FMU state is checked as strictly as the setters and against the laws'
/// invariants.
#[test]
fn a_crafted_state_is_checked_against_the_laws_invariants() {
    let mut model = TrainTrack::new();
    model.exit_initialization().unwrap();
    model.do_step(0.01).unwrap();
    let good = model.snapshot();
    type Craft = fn(&mut traintrack::traintrack::Snapshot);
    let crafts: [(&str, Craft); 8] = [
        ("train.acceleration 1e12", |s| {
            s.simulation.as_mut().unwrap().inputs.train_acceleration = 1e12
        }),
        ("actuator 1e9 N", |s| {
            s.simulation.as_mut().unwrap().inputs.actuator[0][0] = 1e9
        }),
        ("inputs for 17 vehicles", |s| {
            s.simulation.as_mut().unwrap().inputs.actuator.push([0.0; 2])
        }),
        ("pending inputs beside the simulation", |s| {
            s.pending = Some(s.simulation.as_ref().unwrap().inputs.clone())
        }),
        ("speed -30", |s| s.simulation.as_mut().unwrap().motion.speed = -30.0),
        ("speed 1e9", |s| s.simulation.as_mut().unwrap().motion.speed = 1e9),
        ("a wheel off under the two-way law", |s| {
            s.simulation.as_mut().unwrap().in_contact[3] = false
        }),
        ("a clock at 2^64 - 1", |s| {
            s.simulation.as_mut().unwrap().clock.steps = u64::MAX
        }),
    ];
    for (what, craft) in crafts {
        let mut crafted = good.clone();
        craft(&mut crafted);
        assert!(model.restore(&crafted).is_err(), "{what} was accepted");
        assert_eq!(model.snapshot(), good, "{what}: a refused state changes nothing");
    }
    model.restore(&good).expect("the state itself is accepted");
}

/// Fault 12: a UTF-8 byte-order mark is not part of the first number.
#[test]
fn a_profile_with_a_byte_order_mark_is_read() {
    let dir = scratch("profile-bom");
    let path = dir.join("bom.csv");
    std::fs::write(&path, "\u{feff}0,0\n1,0.001\n2,0\n").unwrap();
    Irregularity::new(&RailConfig {
        profile: path.to_str().unwrap().into(),
        ..RailConfig::default()
    })
    .expect("a BOM is skipped");
}

/// Issue 27: a solver.dt that would step over a short irregularity is halved until a step moves
/// the train at most 1/10 of it (model.md 5), and the run equals, bit for bit, the run whose
/// solver.dt is that step.
#[test]
fn a_step_that_would_skip_over_a_short_irregularity_is_halved() {
    let mut dip = one_vehicle(ContactModel::TwoWayHertz, 30.0, 45.0);
    (dip.rail.dip_depth, dip.rail.dip_length, dip.rail.dip_x) = (1e-3, 0.01, 44.0);
    let mut flat = one_vehicle(ContactModel::TwoWayHertz, 30.0, 0.0);
    flat.rail.flat_length = 0.02;
    // l / 10 / v: 0.01 / 10 / 30 = 3.3e-5 s (1e-4 / 4), 0.02 / 10 / 30 = 6.7e-5 s (1e-4 / 2).
    for (what, config, used) in [("rail.dip.length", dip, 2.5e-5), ("wheel.flat.length", flat, 5e-5)] {
        let mut coarse = Simulation::new(&config).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(coarse.dt_used(), used, "{what}");
        let mut fine_config = config.clone();
        fine_config.solver.dt = used;
        let mut fine = Simulation::new(&fine_config).unwrap();
        assert_eq!(fine.dt_used(), used);
        let mut peak = 0.0f64;
        for _ in 0..150 {
            coarse.step(1e-3).unwrap();
            fine.step(1e-3).unwrap();
            for j in 0..4 {
                let (a, b) = (coarse.wheelset(0, j).p, fine.wheelset(0, j).p);
                assert_eq!(a.to_bits(), b.to_bits(), "{what}, axle {}: {a} against {b}", j + 1);
                peak = peak.max(a.abs());
            }
        }
        let q = coarse.system().train.axle_load;
        assert!(peak > 0.05 * q, "{what}: the wheel felt it: {:.3} Q", peak / q);
    }
}

/// Issue 27: the flat at 60 m/s with the default step: 0.06 / 10 / 60 = 9.999999999999999e-5 s,
/// below 1e-4 s by rounding only; it runs with the default step.
#[test]
fn a_step_that_meets_the_rule_up_to_rounding_is_not_halved() {
    let mut config = one_vehicle(ContactModel::OneWayHertz, 60.0, 0.0);
    config.rail.flat_length = 0.06;
    let mut sim = Simulation::new(&config).expect("runs");
    sim.step(0.05).unwrap();
    assert_eq!(sim.dt_used(), 1e-4);
}

/// Issue 27: the step follows the speed. A train accelerating from rest over a 10 mm dip with a
/// coarse solver.dt gets the peak contact force of a fine step; braked again, it goes back to the
/// coarse step once, not at every flicker of the speed (hysteresis), and each change is told once.
#[test]
fn the_step_follows_an_accelerating_train() {
    // The dip lies 20 m ahead of the front axle: reached at 20 m/s with 10 m/s2; 0.06 m long, it
    // needs steps of at most 0.006 / v: 1e-3 s up to 6 m/s, 5e-4 s up to 12, 2.5e-4 s up to 24.
    let run = |dt: f64| {
        let mut config = one_vehicle(ContactModel::OneWayHertz, 0.0, 0.0);
        (config.rail.dip_depth, config.rail.dip_length, config.rail.dip_x) = (0.01, 0.06, 17.5);
        config.solver.dt = dt;
        let mut sim = Simulation::new(&config).unwrap();
        sim.inputs_mut().train_acceleration = 10.0;
        let (mut peak, mut used, mut notes) = (0.0f64, vec![sim.dt_used()], 0);
        for i in 0..4000 {
            if i == 2200 {
                sim.inputs_mut().train_acceleration = -10.0;
            }
            sim.step(1e-3).unwrap();
            peak = (0..4).map(|j| sim.wheelset(0, j).p).fold(peak, f64::max);
            notes += sim.step_change_note().is_some() as usize;
            if used.last() != Some(&sim.dt_used()) {
                used.push(sim.dt_used());
            }
        }
        (peak / sim.system().train.axle_load, used, notes)
    };
    let (coarse, used, notes) = run(1e-3);
    let (fine, fine_used, _) = run(1e-4);
    assert_eq!(fine_used, [1e-4], "1e-4 s resolves the dip up to 120 m/s");
    assert_eq!(
        used,
        [1e-3, 5e-4, 2.5e-4, 5e-4, 1e-3],
        "finer from 6 and 12 m/s, coarser again below 0.8 x 12 and 0.8 x 6 m/s"
    );
    assert_eq!(notes, 4, "each change told once");
    assert!(fine > 0.5, "the fine step's peak: {fine:.3} Q");
    assert!(
        (coarse / fine - 1.0).abs() < 0.03,
        "peak {coarse:.3} Q with the coarse step, {fine:.3} Q with the fine one"
    );
}

/// Fault 9: the work of one call is bounded (substeps x track DOFs x the solver's cost), and a
/// refused call says how to split the step.
#[test]
fn the_work_of_one_call_is_bounded() {
    let reference = Config {
        solver: SolverSettings {
            method: traintrack::model::SolverKind::Reference,
            ..Default::default()
        },
        ..Config::default()
    };
    let sim = Simulation::new(&reference).unwrap();
    let e = sim
        .check_step(50.0)
        .expect_err("5e5 reference steps of 8 vehicles are hours");
    assert!(e.to_string().contains("split"), "{e}");
    sim.check_step(1.0).expect("a second is fine");
}

/// Fault 7 (the equilibrium start): a standing train on an irregular rail stays at rest, for
/// every law.
#[test]
fn a_standing_train_on_an_irregular_rail_is_not_shaken() {
    let mut psd = one_vehicle(ContactModel::TwoWayHertz, 0.0, 50.0);
    psd.rail.psd = Spectrum::GermanHigh;
    let mut dip = one_vehicle(ContactModel::TwoWayHertz, 0.0, 50.0);
    // The front wheelset (at x = 47.5 m) sits in the middle of a 2 mm dip.
    (dip.rail.dip_depth, dip.rail.dip_length, dip.rail.dip_x) = (2e-3, 2.0, 46.5);
    for (what, base) in [("rail.psd = 2", psd), ("a dip", dip)] {
        for law in LAWS {
            let config = Config {
                contact: law,
                ..base.clone()
            };
            let mut sim = Simulation::new(&config).unwrap();
            let q = sim.system().train.axle_load;
            let mut worst = 0.0f64;
            for _ in 0..100 {
                sim.step(0.01).unwrap();
                worst = (0..4).map(|j| sim.wheelset(0, j).p.abs()).fold(worst, f64::max);
            }
            assert!(worst <= 0.02 * q, "{what}, {law:?}: |P| reaches {:.3} Q", worst / q);
        }
    }
}

/// The property of the fuzz target fuzz/parse_profile on its seeds: an accepted profile is
/// finite, within its stated largest |r| and the slope bound everywhere (so the target's code and
/// the API it uses stay in step with the model).
#[test]
fn the_profile_fuzz_seeds_hold_the_fuzz_targets_property() {
    use traintrack::model::irregularity::{MeasuredProfile, MAX_SLOPE};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/parse_profile");
    let mut accepted = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let Ok(profile) = MeasuredProfile::parse(&std::fs::read(&path).unwrap()) else {
            continue;
        };
        accepted += 1;
        let (first, last) = (profile.points().first_x(), profile.points().last_x());
        for i in 0..=6400 {
            let x = first - 6.0 + (last - first + 12.0) * i as f64 / 6400.0;
            let p = profile.at(x);
            assert!(p.r.abs() <= profile.largest() * (1.0 + 1e-9), "{path:?} x = {x}: {p:?}");
            assert!(
                p.r_x.abs() <= MAX_SLOPE * (1.0 + 1e-9) && p.r_xx.is_finite(),
                "{path:?} x = {x}: {p:?}"
            );
        }
    }
    assert_eq!(
        accepted, 2,
        "the two well-formed seeds are accepted, the regressions refused"
    );
}

// ---- Issue 27: every accepted value runs within the work bound ----

use traintrack::model::limits::range;
use traintrack::model::track::TrackExtent;
use traintrack::model::validation::number;
use traintrack::model::Probes;

/// The stiffnesses and masses with a physical lower bound, and the support that uses each.
const PHYSICAL: [(&str, i32); 19] = [
    ("kH", 1),
    ("CH", 1),
    ("track.EI", 1),
    ("track.m", 1),
    ("track.k", 1),
    ("vehicle.Mc", 1),
    ("vehicle.Jc", 1),
    ("vehicle.Mt", 1),
    ("vehicle.Jt", 1),
    ("vehicle.Mw", 1),
    ("vehicle.k1", 1),
    ("vehicle.k2", 1),
    ("g", 1),
    ("track.sleeper.m", 3),
    ("track.pad.k", 3),
    ("track.substructure.k", 2),
    ("track.ballast.k", 3),
    ("track.ballast.m", 3),
    ("track.subgrade.k", 3),
];

/// The FMU with `name` set to `value` (and `track.support` to `support`, one vehicle), initialized.
fn initialized(name: &str, value: f64, support: i32) -> Result<TrainTrack, String> {
    let vr = |n: &str| value_reference(n).unwrap();
    let mut model = TrainTrack::new();
    model.set_integer(vr("vehicles"), 1, Phase::Instantiated).unwrap();
    model
        .set_integer(vr("track.support"), support, Phase::Instantiated)
        .unwrap();
    model.set_real(vr(name), value, Phase::Instantiated).unwrap();
    model.exit_initialization().map(|()| model)
}

/// Issue 27: a denormal, a tiny or a just-too-small stiffness or mass is refused at
/// initialization, naming the variable and its range; at its lower bound it runs.
#[test]
fn stiffnesses_and_masses_below_their_physical_bound_are_refused() {
    for (name, support) in PHYSICAL {
        let (min, _, _) = range(name).unwrap();
        // track.k's bound is a negligible foundation (1e-6 N/m2: a beam on its end supports
        // alone, as the beam oracles use it); the others are physical ones.
        assert!(min >= 1e-6, "{name}: a lower bound, not only > 0: {min:e}");
        for bad in [5e-324, 1e-300, 0.99 * min] {
            let e = initialized(name, bad, support)
                .err()
                .unwrap_or_else(|| panic!("{name} = {bad:e} accepted"));
            assert!(
                e.contains(name) && e.contains(&format!("within [{}, ", number(min))),
                "{name} = {bad:e}: {e}"
            );
        }
        let mut model = initialized(name, min, support).unwrap_or_else(|e| panic!("{name} at its bound: {e}"));
        model.do_step(0.02).unwrap_or_else(|e| panic!("{name} = {min:e}: {e}"));
        let p = model
            .get_real(value_reference("vehicle[1].wheelset[1].P").unwrap())
            .unwrap();
        assert!(p.is_finite(), "{name} = {min:e}: P = {p}");
    }
}

/// Issue 27: speed at most 250 m/s, |train.x0| at most 1e8 m.
#[test]
fn the_speed_and_the_route_are_bounded() {
    for (name, bad, expected) in [
        ("speed", 251.0, "[0, 250]"),
        ("speed", 1e12, "[0, 250]"),
        ("train.x0", 1.0001e8, "[-100000000, 100000000]"),
        ("train.x0", -4.6e18, "[-100000000, 100000000]"),
    ] {
        let e = initialized(name, bad, 1)
            .err()
            .unwrap_or_else(|| panic!("{name} = {bad:e} accepted"));
        assert!(e.contains(name) && e.contains(expected), "{e}");
    }
    for (name, edge) in [("speed", 250.0), ("train.x0", 1e8), ("train.x0", -1e8)] {
        let mut model = initialized(name, edge, 1).unwrap();
        model.do_step(0.01).unwrap_or_else(|e| panic!("{name} = {edge}: {e}"));
    }
}

/// One vehicle on the endless track at 30 m/s from x0 over a 2 mm dip 20 m ahead, probe 10 m
/// ahead: its front wheel's P and the probe's deflection every 5 ms for 1 s.
fn endless_run_from(x0: f64) -> Vec<[f64; 2]> {
    let mut c = one_vehicle(ContactModel::TwoWayHertz, 30.0, x0);
    c.track.extent = TrackExtent::Endless;
    (c.rail.dip_depth, c.rail.dip_length, c.rail.dip_x) = (2e-3, 1.0, x0 + 20.0);
    c.probes = Probes::at(&[x0 + 10.0, x0 + 20.0, x0 + 30.0]);
    let mut sim = Simulation::new(&c).unwrap();
    (0..200)
        .map(|_| {
            sim.step(5e-3).unwrap();
            [sim.wheelset(0, 0).p, sim.probe(0).w]
        })
        .collect()
}

/// Issue 27: at |train.x0| = 1e8 m the run is the run at 0 to 1e-6 of its peak (route positions
/// of 1e8 m hold 1.5e-8 m).
#[test]
fn the_run_at_the_end_of_the_route_equals_the_run_at_its_start() {
    let near = endless_run_from(0.0);
    for x0 in [1e8, -1e8] {
        let far = endless_run_from(x0);
        for k in 0..2 {
            let peak = near.iter().map(|v| v[k].abs()).fold(0.0, f64::max);
            let worst = near
                .iter()
                .zip(&far)
                .map(|(a, b)| (a[k] - b[k]).abs())
                .fold(0.0, f64::max);
            assert!(peak > 0.0, "the run loads the track");
            assert!(
                worst <= 1e-6 * peak,
                "x0 = {x0:e}, output {k}: off by {:.2e} of peak",
                worst / peak
            );
        }
    }
}

/// Issue 27: window shifts count in the work of a call. At 250 m/s with solver.dt = 0.1 s a step
/// moves the train 25 m, 50 shifts of the window's 0.5 m period: a call of 1e4 s takes 1e5 steps
/// (3e7 units of work) but 5e6 shifts (1.7e9 units), and is refused before it starts.
#[test]
fn window_shifts_count_in_the_work_of_a_call() {
    let mut c = one_vehicle(ContactModel::TwoWayHertz, 250.0, 0.0);
    c.track.extent = TrackExtent::Endless;
    c.solver.dt = 0.1;
    let mut sim = Simulation::new(&c).unwrap();
    let before = sim.state().clone();
    let e = sim.step(1e4).unwrap_err();
    assert!(matches!(e, StepError::TooMuchWork { .. }), "{e}");
    assert_eq!(sim.state(), &before, "a refused call changes nothing");
    let StepError::TooMuchWork { longest, .. } = e else {
        unreachable!()
    };
    assert!(longest < 1e4 && longest > 100.0, "longest {longest}");
    sim.check_step(longest).expect("the longest step it names is accepted");
}

/// Issue 27: a restored state passes the laws' invariants and the bounds a step checks: contact
/// forces the law gives at the displacements, no tension on a wheel on the rail under a one-way
/// law, velocities within the divergence bounds, the step in use its speed gives. Each refused
/// state changes nothing; the state itself is accepted.
#[test]
fn a_crafted_state_must_be_one_the_laws_and_the_bounds_allow() {
    let vr = |n: &str| value_reference(n).unwrap();
    let mut model = TrainTrack::new();
    model.set_integer(vr("contact"), 3, Phase::Instantiated).unwrap();
    model.set_integer(vr("vehicles"), 1, Phase::Instantiated).unwrap();
    model.set_real(vr("train.x0"), 45.0, Phase::Instantiated).unwrap();
    model.exit_initialization().unwrap();
    model.do_step(0.05).unwrap();
    let good = model.snapshot();
    type Craft = fn(&mut traintrack::traintrack::Snapshot);
    let crafts: [(&str, &str, Craft); 6] = [
        ("a contact force of 1e9 N", "axle loads from what", |s| {
            s.simulation.as_mut().unwrap().p[0] = 1e9
        }),
        ("P off the law by 1e-6 Q", "axle loads from what", |s| {
            s.simulation.as_mut().unwrap().p[1] += 1e-6 * 134_800.0
        }),
        ("tension on a wheel on the rail", "pulls on it", |s| {
            // R = Q + P = -Q: the wheel pulls the rail up.
            s.simulation.as_mut().unwrap().p[2] = -2.0 * 134_800.0
        }),
        ("a rail velocity of 1e3 m/s", "rate at x =", |s| {
            s.simulation.as_mut().unwrap().qd[100] = 1e3
        }),
        (
            "a vehicle bounce rate of 1e6 m/s",
            "the rate of DOF 1 of vehicle 1",
            |s| s.simulation.as_mut().unwrap().xd[0] = 1e6,
        ),
        ("a step finer than its speed keeps", "internal step", |s| {
            s.simulation.as_mut().unwrap().refinement = 3
        }),
    ];
    for (what, why, craft) in crafts {
        let mut crafted = good.clone();
        craft(&mut crafted);
        let e = model.restore(&crafted).expect_err(what);
        assert!(e.contains(why), "{what}: {e}");
        assert_eq!(model.snapshot(), good, "{what}: a refused state changes nothing");
    }
    let mut fast_rail = good.clone();
    fast_rail.simulation.as_mut().unwrap().qd[100] = 500.0;
    model
        .restore(&fast_rail)
        .expect("500 m/s is within the bound of 741 m/s (100 static deflections per step)");
    model.restore(&good).expect("the state itself is accepted");
    model.do_step(0.01).unwrap();
}

/// Whether a message names an integer's maximum (19 digits or more), an infinite length ("inf m")
/// or an undefined number.
fn absurd(message: &str) -> bool {
    let words: Vec<&str> = message
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.'))
        .filter(|w| !w.is_empty())
        .collect();
    words.windows(2).any(|w| w[0] == "inf" && w[1] == "m")
        || words
            .iter()
            .any(|&w| w == "NaN" || (w.len() >= 19 && w.bytes().all(|b| b.is_ascii_digit())))
}

/// Issue 27: no message names an integer's maximum ("18446744073709551615 bays") or "inf m".
/// Every Real parameter at its ends, just beyond them and at the extremes of a double, on each
/// support and extent: whatever initialization or the first step says, it says in numbers.
#[test]
fn no_message_names_an_integers_maximum_or_an_infinity() {
    use traintrack::traintrack::{Binding, RealVariable, VARIABLES};
    assert!(absurd("18446744073709551615 bays") && absurd("a train of inf m") && !absurd("information: 1e308 m"));
    let vr = |n: &str| value_reference(n).unwrap();
    let (mut runs, mut refusals) = (0, 0);
    for v in VARIABLES.iter() {
        let Binding::Real(RealVariable::Parameter(_)) = v.binding else {
            continue;
        };
        let (min, max, _) = range(v.name).unwrap();
        let values = [min, max, min - 1.0, max * 1.5, 5e-324, 1e-300, 1e308, -1e308];
        for value in values.into_iter().filter(|x| x.is_finite()) {
            for (support, extent) in [(1, 1), (2, 1), (3, 2), (1, 2)] {
                let mut model = TrainTrack::new();
                model.set_integer(vr("vehicles"), 2, Phase::Instantiated).unwrap();
                model
                    .set_integer(vr("track.support"), support, Phase::Instantiated)
                    .unwrap();
                model
                    .set_integer(vr("track.extent"), extent, Phase::Instantiated)
                    .unwrap();
                model.set_real(vr(v.name), value, Phase::Instantiated).unwrap();
                let message = match model.exit_initialization() {
                    Ok(()) => {
                        runs += 1;
                        match model.do_step(2e-3) {
                            Ok(_) => continue,
                            Err(e) => e,
                        }
                    }
                    Err(e) => e,
                };
                refusals += 1;
                assert!(
                    !absurd(&message),
                    "{} = {value:e}, support {support}, extent {extent}: {message}",
                    v.name
                );
            }
        }
    }
    assert!(runs > 100 && refusals > 100, "{runs} runs, {refusals} refusals");
}

/// A measured profile counts in "the shortest irregularity" (model.md 5) with its shortest
/// wavelength, twice its smallest knot spacing: 2 mm samples (4 mm) at 30 m/s need steps of at
/// most 4e-3 / 10 / 30 = 1.33e-5 s, dt / 8; 0.25 m samples (0.5 m, and blends to zero of 0.19 m,
/// which count as a dip's length does) need none. A profile no step
/// of dt / 2^max resolves at the initial speed is refused naming rail.profile.
#[test]
fn a_measured_profile_sets_the_step_by_its_shortest_wavelength() {
    let dir = scratch("profile-wavelength");
    let sine = |spacing: f64, n: usize| {
        let path = format!("s{n}.csv");
        let points = (0..=n).map(move |i| {
            let x = 10.0 + spacing * i as f64;
            (x, 1e-4 * (2.0 * std::f64::consts::PI * (x - 10.0) / 0.5).sin())
        });
        profile_file(&dir, &path, points)
    };
    for (spacing, n, dt_used) in [(0.002, 1000, 1.25e-5), (0.25, 8, 1e-4)] {
        let mut config = with_profile(&sine(spacing, n));
        config.speed = 30.0;
        let mut sim = Simulation::new(&config).unwrap();
        sim.step(1e-3).unwrap();
        assert_eq!(sim.dt_used(), dt_used, "{spacing} m samples");
        let (field, length) = sim.system().refinement.shortest.expect("the profile counts");
        assert_eq!(field, "rail.profile");
        // The blends to zero count too: the 0.25 m record ends on a slope, its blends are 0.19 m.
        let blends = if spacing < 0.01 { 2.0 * spacing } else { 0.19 };
        assert!(
            (length - blends).abs() < 1e-2 * blends,
            "{length} m for {spacing} m samples"
        );
    }
    let mut config = with_profile(&sine(1e-7, 10));
    config.solver.max_refinement = 4;
    let e = Simulation::new(&config).expect_err("2e-7 m at 10 m/s needs dt / 2^9");
    assert_eq!(e.field, "rail.profile");
    let shown = e.to_string();
    assert!(
        shown.contains("(shortest wavelength 1.99999") && shown.contains("expected at least 0.000625 m"),
        "{e}"
    );
}
