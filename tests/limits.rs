//! Inputs at the edges of what validation lets through: the simulation answers with an error or
//! with finite numbers, never with a panic, a NaN output or an unbounded allocation.

use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverSettings, TrackConfig, VehicleConfig};

#[test]
fn a_mesh_too_fine_for_the_step_is_refused_before_allocating() {
    let cfg = Config {
        track: TrackConfig {
            elements: 10_000,
            ..TrackConfig::default()
        },
        solver: SolverSettings {
            dt: 0.05,
            ..Default::default()
        },
        ..Config::default()
    };
    let err = Simulation::new(&cfg).expect_err("an inverse band of gigabytes must be refused");
    assert_eq!(err.field, "track.elements");
    assert!(err.to_string().contains("MiB"), "{err}");
}

/// Extreme but valid data (each at the edge of its range in variables.json): each run either
/// steps with finite outputs or stops with an error.
#[test]
fn extreme_valid_inputs_never_panic_or_leak_nan() {
    let short = TrackConfig {
        length: 20.0,
        elements: 20,
        ..TrackConfig::default()
    };
    let base = Config {
        vehicles: 1,
        x0: 15.0,
        track: short,
        probes: Probes::at(&[5.0, 10.0, 15.0]),
        ..Config::default()
    };
    let cases = [
        Config {
            speed: 250.0,
            ..base.clone()
        },
        Config {
            kh: 1e12,
            ..base.clone()
        },
        Config {
            kh: 1e5,
            ..base.clone()
        },
        Config {
            contact: ContactModel::Rigid,
            speed: 250.0,
            solver: SolverSettings {
                dt: 5e-7,
                ..Default::default()
            },
            ..base.clone()
        },
        Config {
            solver: SolverSettings {
                dt: 0.1,
                ..Default::default()
            },
            ..base.clone()
        },
        Config {
            vehicle: VehicleConfig {
                mw: 10.0,
                mt: 10.0,
                jt: 1.0,
                ..VehicleConfig::default()
            },
            ..base.clone()
        },
        Config {
            track: TrackConfig {
                k: 1e5,
                c: 0.0,
                mu: 0.0,
                ..base.track.clone()
            },
            ..base.clone()
        },
        Config {
            x0: -1e8,
            ..base.clone()
        },
        Config {
            track: TrackConfig {
                length: 1.0,
                elements: 2,
                ..base.track.clone()
            },
            probes: Probes::at(&[0.0, 0.5, 1.0]),
            ..base.clone()
        },
    ];
    let (mut built, mut stepped) = (0, 0);
    for cfg in &cases {
        cfg.validate().expect("the case must pass validation");
        let Ok(mut sim) = Simulation::new(cfg) else { continue };
        built += 1;
        for _ in 0..200 {
            if sim.step(cfg.solver.dt * 0.7).is_err() {
                break;
            }
            stepped += 1;
            let v = sim.vehicle(0);
            let outputs = [
                sim.probe(0).w,
                sim.probe(1).a,
                v.body.z_tt,
                v.wheelsets[0].p,
                v.bogies[1].phi,
            ];
            assert!(
                outputs.iter().all(|x| x.is_finite()),
                "non-finite output without an error: {cfg:?}"
            );
        }
    }
    println!("LIMITS {built} of {} cases built, {stepped} steps taken", cases.len());
    // The test proves something only about the cases that run. Measured: all 9 build and take
    // their 200 steps (1800 steps; before the physical lower bounds of issue 27, one case of a
    // nearly massless bogie stopped with an error after one step).
    assert_eq!(built, cases.len(), "every case must build");
    assert_eq!(stepped, 9 * 200, "only {stepped} steps in {built} cases");
}

mod through_the_fmu {
    use fmi2::{Model, Phase};
    use traintrack::model::limits::{range, smallest_positive};
    use traintrack::traintrack::{Binding, RealVariable, TrainTrack, VARIABLES};

    fn vr(name: &str) -> u32 {
        VARIABLES.iter().position(|v| v.name == name).expect("a variable") as u32 + 1
    }

    /// The Real parameters that are a stiffness, damping, mass or inertia (and g, the load's
    /// scale): the physical data whose upper bounds issue 27 made finite.
    fn physical_data() -> Vec<(&'static str, f64, f64)> {
        VARIABLES
            .iter()
            .filter(|v| matches!(v.binding, Binding::Real(RealVariable::Parameter(_))))
            .filter_map(|v| range(v.name).map(|(min, max, unit)| (v.name, min, max, unit)))
            .filter(|(name, _, _, unit)| {
                ["N/m", "N.m2", "N.s/m", "kg", "m/s2"]
                    .iter()
                    .any(|u| unit.starts_with(u))
                    || *name == "track.mu"
            })
            .map(|(name, min, max, _)| (name, min, max))
            .collect()
    }

    /// Initializes with `name` = x on `support` and takes 5 steps of 1 ms: the error, or the
    /// largest |output| (every output finite).
    fn run(support: i32, name: &str, x: f64) -> Result<f64, String> {
        let mut m = TrainTrack::new();
        m.set_integer(vr("track.support"), support, Phase::Instantiated)?;
        m.set_real(vr(name), x, Phase::Instantiated)?;
        m.exit_initialization()?;
        for _ in 0..5 {
            m.do_step(1e-3)?;
        }
        let mut largest = 0.0f64;
        for (i, v) in VARIABLES.iter().enumerate() {
            if matches!(v.binding, Binding::Real(RealVariable::Output(_))) {
                let y = m.get_real(i as u32 + 1)?;
                assert!(y.is_finite(), "{name} = {x:e} on support {support}: {} = {y}", v.name);
                largest = largest.max(y.abs());
            }
        }
        Ok(largest)
    }

    /// Every value the FMU accepts, it runs: each stiffness, damping and mass at the largest
    /// value variables.json accepts initializes and steps on every support (at f64::MAX they
    /// overflowed the step matrix, "pivot inf", or the first step).
    #[test]
    fn every_stiffness_damping_and_mass_runs_at_its_largest_value() {
        let data = physical_data();
        assert!(data.len() >= 28, "{} physical parameters", data.len());
        for support in 1..=3 {
            for &(name, _, max) in &data {
                assert!(max < 1e20, "{name}: max {max:e} is not a physical bound");
                let largest =
                    run(support, name, max).unwrap_or_else(|e| panic!("{name} = {max:e}, support {support}: {e}"));
                assert!(
                    largest < 1e12,
                    "{name} = {max:e}, support {support}: an output of {largest:e}"
                );
            }
        }
    }

    /// A damping may be 0 (undamped) but not a denormal-small positive number: 0 and its
    /// smallest positive value run, half of that is refused naming the variable and the rule.
    #[test]
    fn a_damping_is_zero_or_at_least_its_smallest_positive_value() {
        let dampings: Vec<_> = physical_data()
            .into_iter()
            .filter_map(|(name, _, _)| smallest_positive(name).map(|s| (name, s)))
            .collect();
        assert!(dampings.len() >= 9, "{dampings:?}");
        for (name, smallest) in dampings {
            let support = if name.starts_with("track.") && !matches!(name, "track.c" | "track.mu") {
                3
            } else {
                1
            };
            for x in [0.0, smallest] {
                run(support, name, x).unwrap_or_else(|e| panic!("{name} = {x:e}: {e}"));
            }
            for x in [0.5 * smallest, 5e-324] {
                let e = run(support, name, x).expect_err("below the smallest positive value");
                assert!(
                    e.contains(name) && e.contains("0 or a finite number within ["),
                    "{name} = {x:e}: {e}"
                );
            }
        }
    }
}
