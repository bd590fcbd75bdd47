//! The track along the route (model.md 2e, `track.route`), on the section and in the endless
//! track's window.
//!
//! Oracles: a route whose every row equals the parameters (gap 0) gives the run without a route bit
//! for bit; a route that changes every field from the first sleeper on gives the uniform track
//! with those values as parameters; far (> 20 m) from a change the response is the uniform track
//! with the local values; a restored state carries the route's rows (no file is read). The window
//! over a transition equals a section three windows long; over a uniform stretch it is the run
//! without a route bit for bit. And the file's errors through the model (a directory, a missing
//! file, a bad row).

mod common;

use common::sim::*;
use std::path::PathBuf;
use traintrack::model::track::Rail;
use traintrack::model::Probes;
use traintrack::model::{Config, Simulation, Support, TrackConfig};

const SUPPORTS: [Support; 3] = [Support::Continuous, Support::TwoLayer, Support::ThreeLayer];

/// A route file in the temporary directory, unique to this test process and `name`.
fn route_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("traintrack-route-{}-{name}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

/// One vehicle at 40 m/s on a 60 m section over a dip, on `support`.
fn case(support: Support) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 40.0,
        x0: 35.0,
        track: TrackConfig {
            length: 60.0,
            elements: 120,
            support,
            ..Default::default()
        },
        probes: Probes::at(&[10.0, 30.0, 50.0]),
        ..Default::default()
    };
    c.rail.dip_depth = 1e-3;
    c.rail.dip_x = 30.0;
    c
}

/// The route's columns for `support` with `value(parameter)` in each: (header, one row's cells).
fn columns(c: &Config, value: impl Fn(f64) -> f64) -> (String, String) {
    let (t, s) = (&c.track, &c.track.sleepers);
    let fields: Vec<(&str, f64)> = match t.support {
        Support::Continuous => vec![("k", t.k), ("c", t.c)],
        Support::TwoLayer => vec![
            ("substructure.c", s.substructure_c),
            ("pad.k", s.pad_k),
            ("substructure.k", s.substructure_k),
            ("sleeper.m", s.sleeper_mass),
            ("pad.c", s.pad_c),
        ],
        Support::ThreeLayer => vec![
            ("subgrade.c", s.subgrade_c),
            ("ballast.m", s.ballast_mass),
            ("pad.k", s.pad_k),
            ("ballast.k", s.ballast_k),
            ("subgrade.k", s.subgrade_k),
            ("sleeper.m", s.sleeper_mass),
            ("ballast.c", s.ballast_c),
            ("pad.c", s.pad_c),
        ],
    };
    let names: Vec<&str> = fields.iter().map(|f| f.0).collect();
    let values: Vec<String> = fields.iter().map(|f| format!("{:e}", value(f.1))).collect();
    (names.join(","), values.join(","))
}

fn bits(sim: &Simulation) -> Vec<u64> {
    let s = sim.state();
    [&s.q, &s.qd, &s.x, &s.xd, &s.p]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

fn run_steps(mut sim: Simulation, steps: usize) -> Simulation {
    for _ in 0..steps {
        sim.step(1e-4).unwrap();
    }
    sim
}

/// Rows at several x, x not the first column, every value the parameter's (written in exponent
/// form, which parses to the same double), some cells empty, and a gap of 0 where the support has
/// one: the same run as without the route, bit for bit.
#[test]
fn a_route_equal_to_the_parameters_gives_the_run_without_a_route_bit_for_bit() {
    for support in SUPPORTS {
        let plain = case(support);
        let (header, row) = columns(&plain, |p| p);
        let empty = ",".repeat(row.matches(',').count());
        let (gap_header, gap) = match support {
            Support::Continuous => ("", ""),
            Support::TwoLayer | Support::ThreeLayer => (",gap", ",0"),
        };
        let text = format!(
            "# a survey equal to the parameters\n{header},x{gap_header}\n{row},-5{gap}\n{empty},12.5{gap}\n{row},30.3{gap}\n"
        );
        let path = route_file(&format!("equal-{support:?}"), &text);
        let mut routed = plain.clone();
        routed.track.route = path.to_string_lossy().into_owned();
        let a = run_steps(new_sim(&plain), 1500);
        let b = run_steps(new_sim(&routed), 1500);
        assert_eq!(b.route_table().map(|t| t.rows()), Some(3));
        assert!(
            bits(&a) == bits(&b),
            "{support:?}: the route equal to the parameters changed the run"
        );
        std::fs::remove_file(path).unwrap();
    }
}

/// A route that sets every field from before the first sleeper (element) on is the uniform track
/// with those values as parameters: bit for bit on the discrete supports (the same doubles enter
/// the same assembly), to round-off on the continuous one (k M + (k_route - k) M there).
#[test]
fn a_route_changing_every_field_everywhere_is_the_uniform_track_with_its_values() {
    for support in SUPPORTS {
        let plain = case(support);
        let scale = |p: f64| 1.7 * p + 1.0;
        let (header, row) = columns(&plain, scale);
        let path = route_file(&format!("everywhere-{support:?}"), &format!("x,{header}\n0,{row}\n"));
        let mut routed = plain.clone();
        routed.track.route = path.to_string_lossy().into_owned();
        let mut local = plain.clone();
        let t = &mut local.track;
        let s = &mut t.sleepers;
        match support {
            Support::Continuous => (t.k, t.c) = (scale(t.k), scale(t.c)),
            Support::TwoLayer | Support::ThreeLayer => {
                for x in [
                    &mut s.pad_k,
                    &mut s.pad_c,
                    &mut s.sleeper_mass,
                    &mut s.substructure_k,
                    &mut s.substructure_c,
                    &mut s.ballast_k,
                    &mut s.ballast_c,
                    &mut s.ballast_mass,
                    &mut s.subgrade_k,
                    &mut s.subgrade_c,
                ] {
                    *x = scale(*x);
                }
                // Support 2 has no ballast columns and support 3 no substructure ones: undo those.
                let p = &plain.track.sleepers;
                match support {
                    Support::TwoLayer => {
                        (s.ballast_k, s.ballast_c, s.ballast_mass, s.subgrade_k, s.subgrade_c) =
                            (p.ballast_k, p.ballast_c, p.ballast_mass, p.subgrade_k, p.subgrade_c)
                    }
                    _ => (s.substructure_k, s.substructure_c) = (p.substructure_k, p.substructure_c),
                }
            }
        }
        let a = run_steps(new_sim(&local), 1500);
        let b = run_steps(new_sim(&routed), 1500);
        let (pa, pb) = (a.wheelset(0, 0).p, b.wheelset(0, 0).p);
        let (wa, wb) = (a.probe(1).w, b.probe(1).w);
        let off = run_steps(new_sim(&plain), 1500).wheelset(0, 0).p;
        match support {
            Support::Continuous => {
                let (dp, dw) = ((pa - pb).abs() / pa.abs(), (wa - wb).abs() / wa.abs());
                common::report_value("route everywhere, continuous", "P and w rel diff", dp.max(dw));
                assert!(dp < 1e-12 && dw < 1e-12, "{support:?}: P {pa} vs {pb}, w {wa} vs {wb}");
            }
            _ => assert!(bits(&a) == bits(&b), "{support:?}: P {pa} vs {pb}"),
        }
        assert!(
            (pa - off).abs() > 1e-3 * off.abs(),
            "{support:?}: the route changed the run ({pa} vs {off})"
        );
        std::fs::remove_file(path).unwrap();
    }
}

/// The same on a Timoshenko rail (model.md 2f): the route's changes to the continuous foundation
/// are assembled with that rail element's own kernel, so they equal the uniform track's to
/// round-off (a Hermite kernel under the Timoshenko element misses by 2.6e-3 of P).
#[test]
fn a_route_changing_the_foundation_everywhere_on_a_timoshenko_rail_is_the_uniform_track_with_its_values() {
    let mut plain = case(Support::Continuous);
    plain.track.rail = Rail::Timoshenko;
    let scale = |p: f64| 1.7 * p + 1.0;
    let (header, row) = columns(&plain, scale);
    let path = route_file("everywhere-timoshenko", &format!("x,{header}\n0,{row}\n"));
    let mut routed = plain.clone();
    routed.track.route = path.to_string_lossy().into_owned();
    let mut local = plain.clone();
    (local.track.k, local.track.c) = (scale(local.track.k), scale(local.track.c));
    let (a, b) = (run_steps(new_sim(&local), 1500), run_steps(new_sim(&routed), 1500));
    let (pa, pb) = (a.wheelset(0, 0).p, b.wheelset(0, 0).p);
    let (wa, wb) = (a.probe(1).w, b.probe(1).w);
    let (dp, dw) = ((pa - pb).abs() / pa.abs(), (wa - wb).abs() / wa.abs());
    common::report_value("route everywhere, Timoshenko rail", "P and w rel diff", dp.max(dw));
    assert!(dp < 1e-12 && dw < 1e-12, "P {pa} vs {pb}, w {wa} vs {wb}");
    std::fs::remove_file(path).unwrap();
}

/// A section of 140 m, stiffer from x = 70 m (every stiffness x 3, every damping x 2): a train
/// whose nearest axle is over 20 m from the change sees the uniform track of the data it stands
/// on, in its static start (model.md 2d) and after 0.1 s at 40 m/s (4 m, still over 20 m away).
#[test]
fn far_from_a_change_the_response_is_the_uniform_track_with_the_local_values() {
    for support in SUPPORTS {
        let mut base = case(support);
        base.track.length = 140.0;
        base.track.elements = 280;
        base.rail.dip_x = 10.0;
        base.speed = 40.0;
        let stiffer = |p: f64, name: &str| {
            if name.ends_with(".c") || name == "c" {
                2.0 * p
            } else {
                3.0 * p
            }
        };
        let (header, _) = columns(&base, |p| p);
        let names: Vec<&str> = header.split(',').collect();
        let row = {
            let (_, plain_row) = columns(&base, |p| p);
            let cells: Vec<f64> = plain_row.split(',').map(|v| v.parse().unwrap()).collect();
            let out: Vec<String> = names
                .iter()
                .zip(cells)
                .map(|(n, v)| format!("{:e}", if n.ends_with(".m") { v } else { stiffer(v, n) }))
                .collect();
            out.join(",")
        };
        let path = route_file(&format!("far-{support:?}"), &format!("x,{header}\n70,{row}\n"));
        let mut local = base.clone();
        {
            let t = &mut local.track;
            (t.k, t.c) = (3.0 * t.k, 2.0 * t.c);
            let s = &mut t.sleepers;
            (s.pad_k, s.pad_c) = (3.0 * s.pad_k, 2.0 * s.pad_c);
            (s.substructure_k, s.substructure_c) = (3.0 * s.substructure_k, 2.0 * s.substructure_c);
            (s.ballast_k, s.ballast_c) = (3.0 * s.ballast_k, 2.0 * s.ballast_c);
            (s.subgrade_k, s.subgrade_c) = (3.0 * s.subgrade_k, 2.0 * s.subgrade_c);
        }
        // The train (axles from x0 back to x0 - 20 m) behind the change, then beyond it.
        for (x0, uniform) in [(45.0, &base), (115.0, &local)] {
            let mut routed = base.clone();
            routed.track.route = path.to_string_lossy().into_owned();
            routed.x0 = x0;
            let mut reference = uniform.clone();
            reference.x0 = x0;
            reference.rail.dip_x = routed.rail.dip_x;
            let (mut a, mut b) = (new_sim(&reference), new_sim(&routed));
            let w = |s: &Simulation| s.track_point(x0 - 1.25).w;
            let start = (w(&a) - w(&b)).abs() / w(&a).abs();
            a = run_steps(a, 1000);
            b = run_steps(b, 1000);
            let (pa, pb) = (a.wheelset(0, 0).r, b.wheelset(0, 0).r);
            let moving = (pa - pb).abs() / pa.abs();
            common::report_value(
                &format!("route far {support:?} x0 {x0}"),
                "static w, R after 0.1 s rel diff",
                start.max(moving),
            );
            assert!(
                start < 5e-13 && moving < 5e-13,
                "{support:?} at {x0}: static {start:e}, moving {moving:e}"
            );
        }
        std::fs::remove_file(path).unwrap();
    }
}

/// The FMU state carries the route's rows: a simulation rebuilt from them after the file is gone
/// continues the run bit for bit; without the rows a named route is refused.
#[test]
fn a_restored_state_carries_the_routes_rows_and_reads_no_file() {
    let mut c = case(Support::ThreeLayer);
    let path = route_file("state", "x,pad.k,ballast.k\n20,1.2e8,\n31.25,,9e8\n");
    c.track.route = path.to_string_lossy().into_owned();
    let mut sim = run_steps(new_sim(&c), 300);
    std::fs::remove_file(&path).unwrap();
    let table = sim.route_table().cloned();
    let mut rebuilt = Simulation::from_state(&c, None, table.as_ref()).unwrap();
    rebuilt.restore(sim.state()).unwrap();
    sim = run_steps(sim, 300);
    rebuilt = run_steps(rebuilt, 300);
    assert!(bits(&sim) == bits(&rebuilt));
    let e = Simulation::from_state(&c, None, None).unwrap_err();
    assert_eq!(e.field, "track.route", "{e}");
    assert!(Simulation::new(&c).unwrap_err().expected.contains("cannot be read"));
}

#[test]
fn a_bad_route_is_a_configuration_error_naming_track_route() {
    let dir = std::env::temp_dir();
    let mut c = case(Support::TwoLayer);
    c.track.route = dir.to_string_lossy().into_owned();
    let e = Simulation::new(&c).unwrap_err();
    assert!(
        e.field == "track.route" && e.expected.contains("not a regular file"),
        "{e}"
    );
    let path = route_file("bad-row", "x,pad.k\n0,1e8\n10,-1\n");
    c.track.route = path.to_string_lossy().into_owned();
    let e = Simulation::new(&c).unwrap_err();
    assert!(e.expected.contains("line 3 (row 2): column pad.k"), "{e}");
    std::fs::remove_file(path).unwrap();
}

// ---------------------------------------------------------------------------------------------
// The window carries the route (extent 2, model.md 2c and 2e)

/// The period of the window on `support` at the defaults: an element (0.5 m) or a sleeper bay.
fn period(support: Support) -> f64 {
    match support {
        Support::Continuous => 0.5,
        Support::TwoLayer | Support::ThreeLayer => 0.625,
    }
}

/// Periods in the window of one vehicle (axles 2.5 to 22.5 m behind its front) at the default
/// margin of 30 m.
fn window_periods(support: Support) -> usize {
    (((20.0 + 60.0) / period(support)).ceil() + 1.0) as usize
}

/// A transition ahead of the train: from x1 the support stiffens over a 4 m ramp of rows to
/// three times its stiffness (dampers twice), and 10 m on it softens to half the parameters' at
/// one step. Every column of the support changes.
fn transition(support: Support, x1: f64) -> String {
    let base = case(support);
    let (header, plain) = columns(&base, |p| p);
    let names: Vec<&str> = header.split(',').collect();
    let values: Vec<f64> = plain.split(',').map(|v| v.parse().unwrap()).collect();
    let row = |stiff: f64, damp: f64| {
        let cells: Vec<String> = names
            .iter()
            .zip(&values)
            .map(|(n, v)| match n {
                n if n.ends_with(".m") => format!("{:e}", v * (0.5 + 0.5 * stiff)),
                n if n.ends_with(".c") || *n == "c" => format!("{:e}", v * damp),
                _ => format!("{:e}", v * stiff),
            })
            .collect();
        cells.join(",")
    };
    let mut text = format!("x,{header}\n");
    for (k, s) in [1.5, 2.0, 2.5, 3.0].iter().enumerate() {
        text += &format!("{},{}\n", x1 + k as f64, row(*s, 1.0 + (s - 1.0) / 2.0));
    }
    text += &format!("{},{}\n", x1 + 14.0, row(0.5, 0.5));
    text
}

/// What a comparison records: the vehicle's bounces, every wheel's force and the rail under it,
/// and the sleeper under the front wheel.
fn signals(sim: &Simulation) -> Vec<f64> {
    let v = sim.vehicle(0);
    let mut out = vec![v.body.z, v.bogies[0].z, v.bogies[1].z];
    for w in v.wheelsets {
        out.extend([sim.track_point(w.position).w, w.p]);
    }
    let sleeper = sim.sleeper_near(v.wheelsets[0].position);
    out.extend([sleeper.z, sleeper.railseat_force]);
    out
}

/// A shift onto a changing stretch reassembles the window's track: the window over the transition
/// equals an extent-1 section three windows long with the train in its middle, on the same route
/// positions, to the window's criterion (1e-3 of peak, model.md 2c), over 30 m at 60 m/s.
#[test]
fn the_window_over_a_transition_equals_a_section_three_windows_long() {
    for support in SUPPORTS {
        let periods = 3 * window_periods(support);
        let x0 = 0.5 * periods as f64 * period(support) + 12.5;
        let path = route_file(&format!("window-{support:?}"), &transition(support, x0 + 8.0));
        let mut section = case(support);
        section.rail.dip_depth = 0.0;
        section.speed = 60.0;
        section.x0 = x0;
        section.track.route = path.to_string_lossy().into_owned();
        section.track.length = periods as f64 * period(support);
        section.track.elements = periods;
        section.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
        let mut window = section.clone();
        window.track.extent = traintrack::model::track::TrackExtent::Endless;
        window.track.length = 100.0;
        window.track.elements = 200;
        let t = 30.0 / 60.0;
        let reference = common::sim::record(&mut new_sim(&section), t, signals);
        let mut sim = new_sim(&window);
        let start = sim.window_x0();
        let e = common::sim::worst_relative(&common::sim::record(&mut sim, t, signals), &reference);
        assert!(sim.window_x0() >= start + 28.0, "the window travelled with the train");
        let uniform = common::sim::record(
            &mut new_sim(&Config {
                track: TrackConfig {
                    route: String::new(),
                    ..section.track.clone()
                },
                ..section.clone()
            }),
            t,
            signals,
        );
        let effect = common::sim::worst_relative(&uniform, &reference);
        common::report_value(
            &format!("route window vs section {support:?}"),
            "worst relative to peak",
            e,
        );
        common::report_value(
            &format!("route transition effect {support:?}"),
            "worst relative to peak",
            effect,
        );
        assert!(effect > 0.05, "{support:?}: the transition changes the run ({effect})");
        // The contract's criterion is 1e-3 of peak; measured at most 4.7e-9 (support 3), so 5e-7
        // catches a window that keeps a stretch's track after leaving it.
        assert!(e < 5e-7, "{support:?}: {e}");
        std::fs::remove_file(path).unwrap();
    }
}

/// A route whose rows lie beyond the window's reach over the run, and one whose rows equal the
/// parameters, give the endless track's run without a route bit for bit: the window's data
/// repeat, so nothing is reassembled (the uniform window's cost).
#[test]
fn the_window_over_a_uniform_stretch_is_the_run_without_a_route_bit_for_bit() {
    for support in SUPPORTS {
        let mut plain = case(support);
        plain.track.extent = traintrack::model::track::TrackExtent::Endless;
        plain.x0 = 1000.0;
        plain.rail.dip_x = 1010.0;
        let (header, row) = columns(&plain, |p| p);
        let far = transition(support, 1300.0);
        let equal = format!("x,{header}\n900,{row}\n1020.2,{row}\n1040.7,{row}\n");
        for (name, text) in [("beyond", far), ("equal", equal)] {
            let path = route_file(&format!("uniform-{name}-{support:?}"), &text);
            let mut routed = plain.clone();
            routed.track.route = path.to_string_lossy().into_owned();
            let start = new_sim(&routed).window_x0();
            let (a, b) = (run_steps(new_sim(&plain), 3000), run_steps(new_sim(&routed), 3000));
            assert!(b.window_x0() >= start + 10.0, "the window shifted");
            assert!(bits(&a) == bits(&b), "{support:?} {name}");
            std::fs::remove_file(path).unwrap();
        }
    }
}

/// A state taken over the transition and restored into a simulation whose window is still at the
/// start (its matrices those of the stretch there) continues bit for bit: the restore reassembles
/// the window's track for the state's window.
#[test]
fn a_state_restored_over_a_transition_continues_bit_for_bit() {
    let support = Support::ThreeLayer;
    let mut c = case(support);
    c.track.extent = traintrack::model::track::TrackExtent::Endless;
    c.x0 = 500.0;
    c.rail.dip_depth = 0.0;
    c.speed = 60.0;
    let path = route_file("window-restore", &transition(support, 508.0));
    c.track.route = path.to_string_lossy().into_owned();
    let mut sim = run_steps(new_sim(&c), 2000);
    let taken = sim.state().clone();
    let mut fresh = new_sim(&c);
    fresh.restore(&taken).unwrap();
    // The energy reads the window's matrices: those of the restored window at once.
    assert_eq!(fresh.energy().to_bits(), sim.energy().to_bits());
    sim = run_steps(sim, 2000);
    fresh = run_steps(fresh, 2000);
    assert!(bits(&sim) == bits(&fresh));
    std::fs::remove_file(path).unwrap();
}

/// A state taken where the window's data change at every sleeper, restored into a simulation that
/// has since travelled on (its window several shifts ahead), continues as the run it was taken
/// from, bit for bit: the step's band of A⁻¹ (on demand where the data under the window do not
/// repeat) depends on those data alone, not on how the instance came to that window. Taken at the
/// start (before any shift) and after some.
#[test]
fn a_state_restored_back_onto_a_changing_stretch_continues_bit_for_bit() {
    let mut c = case(Support::TwoLayer);
    c.track.extent = traintrack::model::track::TrackExtent::Endless;
    c.x0 = 500.0;
    c.rail.dip_depth = 0.0;
    c.speed = 60.0;
    let (spacing, k) = (c.track.sleepers.spacing, c.track.sleepers.pad_k);
    let mut text = String::from("x,pad.k\n");
    for i in 600..1000 {
        text += &format!(
            "{},{:e}\n",
            i as f64 * spacing,
            k * (1.0 + 0.2 * (0.7 * i as f64).sin())
        );
    }
    let path = route_file("window-changing-restore", &text);
    c.track.route = path.to_string_lossy().into_owned();
    for taken_after in [0, 1500] {
        let mut sim = run_steps(new_sim(&c), taken_after);
        let taken = sim.state().clone();
        let mut travelled = run_steps(new_sim(&c), 4000);
        assert!(travelled.window_x0() >= sim.window_x0() + 10.0, "the window shifted on");
        travelled.restore(&taken).unwrap();
        sim = run_steps(sim, 1500);
        travelled = run_steps(travelled, 1500);
        assert!(bits(&sim) == bits(&travelled), "taken after {taken_after} steps");
    }
    std::fs::remove_file(path).unwrap();
}

/// The rail seat and layer outputs read the sleeper's own data: on a 25 m section whose route
/// stiffens the pads and the substructure from x = 11.5 m, a standing vehicle's front bogie over
/// both stretches (its rear bogie off the section); each pad's force is its own k_p (w - z) and each
/// layer's k_s z, and together they carry the two axles (the rail's pinned ends, over 10 m away,
/// carry a negligible part).
#[test]
fn the_sleeper_outputs_read_the_routes_data_there() {
    let path = route_file("outputs", "x,pad.k,substructure.k\n11.5,4.8e8,1.5e8\n");
    let mut c = case(Support::TwoLayer);
    c.track.length = 25.0;
    c.speed = 0.0;
    c.x0 = 12.8125 + 2.5;
    c.rail.dip_depth = 0.0;
    c.probes = Probes::at(&[1.0, 2.0, 3.0]);
    c.track.route = path.to_string_lossy().into_owned();
    let sim = new_sim(&c);
    let (mut pads, mut layers) = (0.0, 0.0);
    for i in 0..40 {
        let x = (i as f64 + 0.5) * 0.625;
        let (kp, ks) = if x >= 11.5 { (4.8e8, 1.5e8) } else { (2.4e8, 9.6e7) };
        let s = sim.sleeper_near(x);
        let w = sim.track_point(x).w;
        assert!(
            (s.railseat_force - kp * (w - s.z)).abs() <= 1e-6 * s.railseat_force.abs().max(1.0),
            "pad {i}"
        );
        assert!(
            (s.layer_force - ks * s.z).abs() <= 1e-9 * s.layer_force.abs().max(1.0),
            "layer {i}"
        );
        pads += s.railseat_force;
        layers += s.layer_force;
    }
    let q = c.axle_load();
    // Measured: the ends carry 1.9e-6 of it.
    assert!(
        (pads - 2.0 * q).abs() < 2e-5 * q && (layers - pads).abs() < 1e-9 * q,
        "{pads} {layers} {q}"
    );
    std::fs::remove_file(path).unwrap();
}

/// A soft stretch is run, not refused as diverged: the divergence bounds scale with the softest
/// support along the route (here pads of 1e5 N/m, the least accepted, over the whole section: a
/// static deflection far beyond the parameters' bound).
#[test]
fn a_soft_route_runs_within_its_bounds() {
    let path = route_file("soft", "x,pad.k\n0,1e5\n");
    let mut c = case(Support::TwoLayer);
    c.track.route = path.to_string_lossy().into_owned();
    let mut sim = new_sim(&c);
    for _ in 0..300 {
        sim.step(1e-4).unwrap();
    }
    let stiff = new_sim(&case(Support::TwoLayer));
    assert!(sim.track_point(32.5).w > 100.0 * stiff.track_point(32.5).w);
    std::fs::remove_file(path).unwrap();
}
