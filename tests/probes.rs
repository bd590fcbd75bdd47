//! The track probes (`probes`, 1..16, and `probe[i].x`; interface.md): the first `probes` are
//! read, the others read 0 and their positions are neither used nor checked.
//!
//! Oracles: a probe reads its own position whatever its index (probes 12..14 of a 16-probe run
//! equal probes 1..3 of a run with those three positions, bit for bit); the probes watch the
//! track and change nothing in it (the state of a 16-probe run is the 3-probe run's, bit for
//! bit); through the FMI the count is an Integer parameter refused outside 1..16 with its range
//! named, and probes beyond it read 0.

mod abi;
mod common;

use abi::*;
use common::sim::new_sim;
use fmi2::ffi::*;
use traintrack::fmi2_exports::*;
use traintrack::model::config::MAX_PROBES;
use traintrack::model::response::{SleeperResponse, TrackPoint};
use traintrack::model::{Config, Probes, Simulation, Support, TrackConfig};

/// One vehicle at 30 m/s on a 60 m section of sleepers (support 2), with `probes`.
fn on_sleepers(probes: Probes) -> Config {
    Config {
        vehicles: 1,
        speed: 30.0,
        x0: 30.0,
        track: TrackConfig {
            length: 60.0,
            support: Support::TwoLayer,
            ..Default::default()
        },
        probes,
        ..Default::default()
    }
}

/// Sixteen positions along the section, the last ones under the train.
fn sixteen() -> Vec<f64> {
    (0..MAX_PROBES).map(|i| 2.0 + 3.3 * i as f64).collect()
}

fn state_bits(sim: &Simulation) -> Vec<u64> {
    let s = sim.state();
    [&s.q, &s.qd, &s.x, &s.xd, &s.p]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

fn readings(sim: &Simulation, i: usize) -> (TrackPoint, SleeperResponse) {
    (sim.probe(i), sim.probe_sleeper(i))
}

#[test]
fn a_probe_reads_its_position_whatever_its_index_and_changes_nothing() {
    let xs = sixteen();
    let mut all = new_sim(&on_sleepers(Probes::at(&xs)));
    // Three read, the other positions on the loaded track all the same.
    let mut three = new_sim(&on_sleepers(Probes {
        count: 3,
        ..Probes::at(&xs)
    }));
    let mut last = new_sim(&on_sleepers(Probes::at(&xs[11..14])));
    let (mut compared, mut loaded) = (0, 0.0_f64);
    for _ in 0..40 {
        for sim in [&mut all, &mut three, &mut last] {
            sim.step(1e-3).unwrap();
        }
        assert!(state_bits(&all) == state_bits(&three), "the probes change the run");
        for (i, &x) in xs.iter().enumerate() {
            let (w, sleeper) = readings(&all, i);
            assert_eq!(w, all.track_point(x), "probe {}", i + 1);
            assert_eq!(sleeper, all.sleeper_near(x), "probe {}", i + 1);
            if i < 3 {
                assert_eq!(readings(&three, i), (w, sleeper), "probe {}", i + 1);
            } else {
                let zero = (TrackPoint::default(), SleeperResponse::default());
                assert_eq!(readings(&three, i), zero, "probe {} of 3 reads 0", i + 1);
            }
            if (11..14).contains(&i) {
                assert_eq!(readings(&last, i - 11), (w, sleeper), "probe {}", i + 1);
                compared += 1;
            }
            loaded = loaded.max(sleeper.railseat_force);
        }
    }
    assert_eq!(compared, 40 * 3);
    // The train (axles at 7.5..28 m behind its front, from x = 30 m on) loads probes 4..16.
    assert!(loaded > 1e4, "the probes watch a loaded track: pad force {loaded} N");
}

#[test]
fn probes_beyond_the_count_are_not_checked_and_a_count_outside_1_to_16_is_refused() {
    let mut c = on_sleepers(Probes::at(&[10.0]));
    c.probes.x[1] = 1e6;
    c.validate().expect("probe 2 is not read");
    c.probes.count = 2;
    assert_eq!(c.validate().unwrap_err().field, "probe[2].x");
    for count in [0, MAX_PROBES + 1] {
        c.probes.count = count;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "probes");
        assert!(e.to_string().contains("1..=16"), "{e}");
    }
}

/// Through the C ABI: `probes` is an Integer parameter (default 3), refused outside 1..16 with the
/// range named and the value kept; probes beyond it read 0; all 16 read on the endless track,
/// where any position is a probe's; on the default 100 m section the default positions of probes
/// 5..16 (125..400 m) are off the track, so 16 probes there need positions.
#[test]
fn probes_through_the_fmi() {
    let log = Log::default();
    let c = instantiate(&log);
    configure_small(c);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        // Positions under the front axle (at 7.5 m) for the probes that are not read.
        for i in 4..=16 {
            assert_eq!(set_real(c, &format!("probe[{i}].x"), 7.5), Fmi2Status::Ok);
        }
        assert_eq!(get_integer(c, "probes"), 3);
        for bad in [0, 17, -1] {
            assert_eq!(set_integer(c, "probes", bad), Fmi2Status::Error);
            assert!(
                log.contains("logStatusError", &["probes", &bad.to_string(), "1..=16"]),
                "{}",
                log.dump()
            );
            assert_eq!(get_integer(c, "probes"), 3, "a refused value changes nothing");
        }
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        assert!(get_real(c, "probe[1].w") != 0.0 && get_real(c, "probe[3].w") != 0.0);
        for i in 4..=16 {
            assert_eq!(get_real(c, &format!("probe[{i}].w")), 0.0, "probe {i} is not read");
        }
        fmi2FreeInstance(c);
    }

    let c = instantiate(&log);
    configure_small(c);
    assert_eq!(set_integer(c, "probes", 16), Fmi2Status::Ok);
    log.clear();
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["probe[5].x", "125"]), "{}", log.dump());
        fmi2FreeInstance(c);
    }

    let c = instantiate(&log);
    configure_small(c);
    assert_eq!(set_integer(c, "probes", 16), Fmi2Status::Ok);
    assert_eq!(set_integer(c, "track.extent", 2), Fmi2Status::Ok);
    // Probe i at 4 + 0.25 i m: all under the front bogie (its axles at 7.5 and 5 m).
    for i in 1..=16 {
        assert_eq!(
            set_real(c, &format!("probe[{i}].x"), 4.0 + 0.25 * i as f64),
            Fmi2Status::Ok
        );
    }
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, FMI2_TRUE), Fmi2Status::Ok);
        for i in 1..=16 {
            assert!(
                get_real(c, &format!("probe[{i}].w")) > 0.0,
                "probe {i} reads the loaded rail"
            );
        }
        // A crafted state (checksum and all) with a count no setter gives is refused.
        let bytes = serialized_state(c);
        let count = b"\"probes\":{\"count\":16";
        let at = bytes
            .windows(count.len())
            .position(|w| w == count)
            .expect("the state holds the count");
        for (bad, shown) in [(b"0 ", "0"), (b"17", "17")] {
            let crafted = crafted(&bytes, at + count.len() - 2, bad);
            assert_eq!(deserialize_and_set(c, &crafted), Fmi2Status::Error);
            let message = format!("reads {shown} probes");
            assert!(log.contains("logStatusError", &[&message, "1..=16"]), "{}", log.dump());
        }
        assert_eq!(deserialize_and_set(c, &bytes), Fmi2Status::Ok);
        fmi2FreeInstance(c);
    }
}
