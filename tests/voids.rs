//! Voided sleepers (model.md 2e: a `gap` column of `track.route`): the layer under a sleeper bears
//! only when its compression reaches the gap.
//!
//! Oracles: a standing train over a void against an independent static solve (a dense assembly
//! of the same Hermite rail on pads and sleepers, written here) with its closing condition; a gap
//! larger than any deflection is the layer removed, whatever its size; a train passing a void
//! keeps the closing condition at every step (no tension, no penetration) with the fast and the
//! reference solver agreeing; a state restored over a void continues bit for bit.

mod common;

use common::sim::new_sim;
use std::path::{Path, PathBuf};
use traintrack::model::Probes;
use traintrack::model::{
    Config, ContactModel, Simulation, SolverKind, SolverSettings, StepError, Support, TrackConfig,
};

fn route_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("traintrack-voids-{}-{name}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

/// Sleeper spacing and rail elements per bay of these tests (the defaults).
const SPACING: f64 = 0.625;

fn sleeper_x(i: usize) -> f64 {
    (i as f64 + 0.5) * SPACING
}

/// A route voiding sleepers `first..=last` with gap g.
fn voids(first: usize, last: usize, g: f64) -> String {
    format!("x,gap\n{},{g}\n{},0\n", sleeper_x(first) - 0.1, sleeper_x(last) + 0.1)
}

/// One vehicle on a section of `bays` sleeper bays of support 2, its front axle over sleeper
/// `front_sleeper` (the axles are 2.5, 5, 20 and 22.5 m behind the train front).
fn standing(bays: usize, front_sleeper: usize, route: &Path) -> Config {
    Config {
        vehicles: 1,
        speed: 0.0,
        x0: sleeper_x(front_sleeper) + 2.5,
        track: TrackConfig {
            length: bays as f64 * SPACING,
            support: Support::TwoLayer,
            route: route.to_string_lossy().into_owned(),
            ..Default::default()
        },
        probes: Probes::at(&[1.0, 2.0, 3.0]),
        ..Default::default()
    }
}

/// Dense Gaussian elimination with partial pivoting: A x = b.
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, p);
        b.swap(col, p);
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            if f != 0.0 {
                let pivot_row = a[col].clone();
                for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * p;
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
}

/// The static deflection of the support-2 section (simply supported rail of `bays` bays, 2
/// elements per bay, pads and layers under each sleeper) under point loads on rail nodes, with
/// the voided sleepers' layers bearing where `bears` says (a bearing layer pushes with
/// k_s (z - g)). Returns (rail w per node, sleeper z per sleeper).
fn dense_static(c: &Config, loads: &[(usize, f64)], voided: &[(usize, f64)], bears: &[bool]) -> (Vec<f64>, Vec<f64>) {
    let (t, s) = (&c.track, &c.track.sleepers);
    let bays = (t.length / SPACING).round() as usize;
    let nodes = 2 * bays + 1;
    let n = 2 * nodes + bays;
    let h = SPACING / 2.0;
    let mut a = vec![vec![0.0; n]; n];
    let mut f = vec![0.0; n];
    let ke = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
    ];
    for e in 0..nodes - 1 {
        for p in 0..4 {
            for q in 0..4 {
                a[2 * e + p][2 * e + q] += t.ei / (h * h * h) * ke[p][q];
            }
        }
    }
    for i in 0..bays {
        let (w, z) = (2 * (2 * i + 1), 2 * nodes + i);
        a[w][w] += s.pad_k;
        a[z][z] += s.pad_k;
        a[w][z] -= s.pad_k;
        a[z][w] -= s.pad_k;
        match voided.iter().position(|&(j, _)| j == i) {
            None => a[z][z] += s.substructure_k,
            Some(v) if bears[v] => {
                a[z][z] += s.substructure_k;
                f[z] += s.substructure_k * voided[v].1;
            }
            Some(_) => {}
        }
    }
    for &(node, load) in loads {
        f[2 * node] += load;
    }
    for fixed in [0, 2 * (nodes - 1)] {
        a[fixed].fill(0.0);
        for row in a.iter_mut() {
            row[fixed] = 0.0;
        }
        a[fixed][fixed] = 1.0;
        f[fixed] = 0.0;
    }
    let x = solve_dense(a, f);
    ((0..nodes).map(|k| x[2 * k]).collect(), x[2 * nodes..].to_vec())
}

/// The dense model's active set found by the closing condition: start open, close what reaches its
/// gap, repeat until it holds.
fn dense_equilibrium(c: &Config, loads: &[(usize, f64)], voided: &[(usize, f64)]) -> (Vec<f64>, Vec<f64>, Vec<bool>) {
    let mut bears = vec![false; voided.len()];
    for _ in 0..10 {
        let (w, z) = dense_static(c, loads, voided, &bears);
        let found: Vec<bool> = voided.iter().map(|&(i, g)| z[i] >= g).collect();
        if found == bears {
            return (w, z, bears);
        }
        bears = found;
    }
    panic!("the dense active set did not settle");
}

/// The standing train of [`standing`] (axles over sleepers 12 and 8) against the dense static solve
/// with the same voids: its rail deflections w, sleeper displacements z, which voided layers bear,
/// and the FMU's largest difference from them over the 20 sleepers, over the peak |w|.
fn against_the_dense_start(
    c: &Config,
    sim: &Simulation,
    voided: &[(usize, f64)],
) -> (Vec<f64>, Vec<f64>, Vec<bool>, f64) {
    let q = c.axle_load();
    let loads = [(2 * 12 + 1, q), (2 * 8 + 1, q)];
    let (w, z, bears) = dense_equilibrium(c, &loads, voided);
    let scale = w.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut worst = 0.0_f64;
    for i in 0..20 {
        worst = worst.max((sim.sleeper_near(sleeper_x(i)).z - z[i]).abs() / scale);
        worst = worst.max((sim.track_point(sleeper_x(i)).w - w[2 * i + 1]).abs() / scale);
    }
    (w, z, bears, worst)
}

/// A standing vehicle's front bogie on a 20-bay section, its front axle over sleeper 12 and its
/// second axle over sleeper 8 (the rear bogie off the section, on rigid ground). Voids: sleeper 12
/// alone with a gap that the load closes (0.2 mm) and one it does not (3 mm); sleepers 11..=13 with
/// 0.3 mm (the neighbours close, some may not). The FMU's start (model.md 2d) against the dense
/// static solve with the same active set, and the closing condition of each voided sleeper.
#[test]
fn a_standing_train_over_a_void_is_the_independent_static_solve_with_its_closing_condition() {
    for (first, last, g) in [(12, 12, 2e-4), (12, 12, 3e-3), (11, 13, 3e-4), (10, 14, 1.2e-3)] {
        let path = route_file(&format!("standing-{first}-{last}-{g}"), &voids(first, last, g));
        let c = standing(20, 12, &path);
        let sim = new_sim(&c);
        let q = c.axle_load();
        let voided: Vec<(usize, f64)> = (first..=last).map(|i| (i, g)).collect();
        let (_, z, bears, worst) = against_the_dense_start(&c, &sim, &voided);
        let (fmu_voids, fmu_bears) = sim.system().voids.as_ref().expect("the route voids sleepers");
        assert_eq!(fmu_voids.voids.len(), voided.len());
        assert_eq!(fmu_bears, &bears, "the same layers bear (gap {g})");
        for (v, &(i, g)) in voided.iter().enumerate() {
            let e = z[i];
            assert_eq!(bears[v], e >= g, "closing condition at sleeper {i}");
            let (force, open) = fmu_voids.force_and_gap(v, &sim.state().q, &sim.state().qd);
            if bears[v] {
                let expected = c.track.sleepers.substructure_k * (e - g);
                assert!(
                    (force - expected).abs() < 1e-6 * q && open == 0.0,
                    "sleeper {i}: F {force} vs {expected}"
                );
            } else {
                assert!(
                    force == 0.0 && (open - (g - e)).abs() < 1e-9 * g,
                    "sleeper {i}: open gap {open}"
                );
            }
        }
        // The outputs probe[i].sleeper.F and .gap: each sleeper's layer force and open gap.
        let mut carried = 0.0;
        for (i, &zi) in z.iter().enumerate() {
            let out = sim.sleeper_near(sleeper_x(i));
            let (force, open) = match voided.iter().position(|&(j, _)| j == i) {
                Some(v) if bears[v] => (c.track.sleepers.substructure_k * (zi - g), 0.0),
                Some(_) => (0.0, g - zi),
                None => (c.track.sleepers.substructure_k * zi, 0.0),
            };
            assert!(
                (out.layer_force - force).abs() < 1e-9 * q && (out.gap - open).abs() < 1e-12,
                "sleeper {i}"
            );
            carried += out.layer_force;
        }
        // The rest of the two axle loads goes to the rail's pinned ends, 5 m from the rear axle.
        assert!(
            carried < 2.0 * q && carried > 0.99 * 2.0 * q,
            "the layers carry {carried} N"
        );
        common::report_value(
            &format!("void standing {first}..={last} gap {g}"),
            "max |FMU - dense| / peak w",
            worst,
        );
        println!(
            "  bearing: {bears:?}, voided sleeper z {:?} mm",
            voided.iter().map(|&(i, _)| 1e3 * z[i]).collect::<Vec<_>>()
        );
        // Measured at most 2.1e-14: the same discretization solved two ways, to round-off.
        assert!(worst < 1e-12, "{first}..={last} gap {g}: {worst:e}");
        std::fs::remove_file(path).unwrap();
    }
}

/// The standing train over voids under the rigid and the nonlinear Hertz laws: statically each
/// axle presses with its load Q whatever the law, so the track is the dense static solve's (the
/// same active set, to round-off), and each wheel rests on the rail with P = 0: z_w = w under the
/// wheel (model.md 3 measures the wheels' compression from the static one, delta0 = (Q/C_H)^(2/3)
/// for the nonlinear law) and R = Q.
#[test]
fn a_standing_train_over_a_void_under_the_rigid_and_nonlinear_laws_is_the_static_solve() {
    for contact in [ContactModel::Rigid, ContactModel::NonlinearHertz] {
        for (first, last, g) in [(12, 12, 2e-4), (11, 13, 3e-4), (10, 14, 1.2e-3)] {
            let path = route_file(&format!("standing-{contact:?}-{first}-{g}"), &voids(first, last, g));
            let c = Config {
                contact,
                ..standing(20, 12, &path)
            };
            let sim = new_sim(&c);
            let q = c.axle_load();
            let voided: Vec<(usize, f64)> = (first..=last).map(|i| (i, g)).collect();
            let (w, _, bears, worst) = against_the_dense_start(&c, &sim, &voided);
            let scale = w.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let (_, fmu_bears) = sim.system().voids.as_ref().expect("the route voids sleepers");
            assert_eq!(fmu_bears, &bears, "{contact:?}: the same layers bear (gap {g})");
            let (mut wheel, mut force) = (0.0_f64, 0.0_f64);
            for (j, sleeper) in [(0, 12), (1, 8)] {
                let wheelset = sim.wheelset(0, j);
                wheel = wheel.max((wheelset.z - w[2 * sleeper + 1]).abs() / scale);
                force = force.max((wheelset.r - q).abs() / q);
                assert!(wheelset.in_contact, "{contact:?}: axle {}", j + 1);
            }
            common::report_value(
                &format!("void standing {contact:?} {first}..={last} gap {g}"),
                "max |FMU - dense| / peak w (track and wheels)",
                worst.max(wheel),
            );
            // Measured at most 1.8e-14 (track and wheels) and 1.7e-14 for |R - Q| / Q, both laws.
            assert!(
                worst < 1e-12 && wheel < 1e-12 && force < 1e-12,
                "{contact:?} {first}..={last} gap {g}: {worst:e} {wheel:e} {force:e}"
            );
            std::fs::remove_file(path).unwrap();
        }
    }
}

fn bits(sim: &Simulation) -> Vec<u64> {
    let s = sim.state();
    [&s.q, &s.qd, &s.x, &s.xd, &s.p]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

/// A vehicle at 40 m/s over a dip onto three voided sleepers of support `support`.
fn passing(support: Support, path: &Path, method: SolverKind, contact: ContactModel) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 40.0,
        x0: 30.0,
        contact,
        track: TrackConfig {
            length: 60.0,
            support,
            route: path.to_string_lossy().into_owned(),
            ..Default::default()
        },
        solver: SolverSettings {
            method,
            ..Default::default()
        },
        probes: Probes::at(&[10.0, 30.0, 50.0]),
        ..Default::default()
    };
    c.rail.dip_depth = 1e-3;
    c.rail.dip_x = 33.0;
    c
}

/// Gaps of 2 cm and 5 cm are both beyond any deflection: the layer is removed either way, so the
/// runs agree bit for bit (and differ from the supported track).
#[test]
fn a_gap_larger_than_any_deflection_is_the_layer_removed() {
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        let runs: Vec<Vec<u64>> = [0.02, 0.05, 0.0]
            .iter()
            .map(|&g| {
                let path = route_file(&format!("large-{support:?}-{g}"), &voids(60, 62, g));
                let mut sim = new_sim(&passing(support, &path, SolverKind::Fast, ContactModel::TwoWayHertz));
                for _ in 0..1500 {
                    sim.step(1e-4).unwrap();
                }
                if g > 0.0 {
                    let (voids, bearing) = sim.system().voids.as_ref().unwrap();
                    assert!(bearing.iter().all(|b| !b) && voids.voids.len() == 3);
                }
                std::fs::remove_file(path).unwrap();
                bits(&sim)
            })
            .collect();
        assert!(runs[0] == runs[1], "{support:?}: 2 cm and 5 cm gaps differ");
        assert!(runs[0] != runs[2], "{support:?}: the void changed nothing");
        // Standing over it, the hanging sleeper carries nothing: with no layer below, its pad is
        // unloaded in the static equilibrium (it sinks with the rail), and its neighbours carry more.
        let path = route_file(&format!("hanging-{support:?}"), &voids(12, 12, 0.02));
        let none = route_file(
            &format!("hanging-none-{support:?}"),
            "x,gap
0,0
",
        );
        let seats = [&path, &none].map(|p| {
            let mut c = standing(20, 12, p);
            c.track.support = support;
            let sim = new_sim(&c);
            [11, 12, 13].map(|i| sim.sleeper_near(sleeper_x(i)).railseat_force)
        });
        let q = Config::default().axle_load();
        common::report_value(
            &format!("hanging sleeper {support:?}"),
            "pad force / Q",
            seats[0][1] / q,
        );
        assert!(
            seats[0][1].abs() < 4e-14 * q,
            "{support:?}: the hanging sleeper's pad carries {}",
            seats[0][1]
        );
        assert!(seats[1][1] > 0.2 * q && seats[0][0] > seats[1][0] && seats[0][2] > seats[1][2]);
        std::fs::remove_file(path).unwrap();
        std::fs::remove_file(none).unwrap();
    }
}

/// A train passing a void that closes under it: after every step each voided layer either bears
/// (open gap 0, force >= 0) or is open (force 0, gap > 0), the fast and reference solvers agree,
/// and the layers do close under the wheels and open again behind them. One-way contact, so that
/// the wheels' contact set is iterated together with the voids'.
#[test]
fn a_train_over_a_void_keeps_the_closing_condition_and_both_solvers_agree() {
    for support in [Support::TwoLayer, Support::ThreeLayer] {
        let worst_p = passing_over_voids(support, ContactModel::OneWayHertz);
        // Measured 5e-15 on both supports.
        assert!(worst_p < 5e-13, "{support:?}: {worst_p:e}");
    }
}

/// The same passage under the rigid law (the wheel on the rail, a constraint; with lift-off) and
/// the nonlinear Hertz law (one-way, its Newton tangent iterated with the voids' bearing set).
#[test]
fn a_train_over_a_void_under_the_rigid_and_nonlinear_laws_keeps_the_closing_condition_and_both_solvers_agree() {
    for contact in [ContactModel::Rigid, ContactModel::NonlinearHertz] {
        for support in [Support::TwoLayer, Support::ThreeLayer] {
            let worst_p = passing_over_voids(support, contact);
            // Measured 6.4e-14 (rigid) and 9.9e-13 (nonlinear: the Newton iteration's tolerance).
            let tolerance = match contact {
                ContactModel::Rigid => 5e-12,
                ContactModel::NonlinearHertz => 5e-11,
                ContactModel::TwoWayHertz | ContactModel::OneWayHertz => unreachable!("not this test's"),
            };
            assert!(worst_p < tolerance, "{contact:?} {support:?}: {worst_p:e}");
        }
    }
}

/// The vehicle of [`passing`] over sleepers 52 and 53 voided by 0.5 mm with the fast and the
/// reference solver: the closing condition after every step, the layers seen closing and opening
/// again, and the largest difference of the front wheel's P between the solvers, / Q.
fn passing_over_voids(support: Support, contact: ContactModel) -> f64 {
    let path = route_file(&format!("passing-{support:?}-{contact:?}"), &voids(52, 53, 5e-4));
    let mut sims = [SolverKind::Fast, SolverKind::Reference].map(|m| new_sim(&passing(support, &path, m, contact)));
    let q = sims[0].config().axle_load();
    let (mut closed_seen, mut reopened, mut worst_p) = (false, false, 0.0_f64);
    for step in 0..2500 {
        for sim in &mut sims {
            sim.step(1e-4).unwrap();
        }
        let sim = &sims[0];
        let (voids, bearing) = sim.system().voids.as_ref().unwrap();
        // The layers the step was solved with are those its end state closes: never lagged.
        let mut now = vec![false; bearing.len()];
        voids.bearing(&sim.state().q, &sim.state().qd, &mut now);
        assert_eq!(&now, bearing, "step {step}");
        for (v, &bears) in bearing.iter().enumerate() {
            let (force, open) = voids.force_and_gap(v, &sim.state().q, &sim.state().qd);
            assert!(
                force >= 0.0 && open >= 0.0 && (force == 0.0 || open == 0.0),
                "step {step}"
            );
            if bears {
                assert_eq!(open, 0.0, "a bearing layer has no open gap (step {step})");
            }
            closed_seen |= bears;
            reopened |= closed_seen && !bears;
        }
        worst_p = worst_p.max((sims[0].wheelset(0, 0).p - sims[1].wheelset(0, 0).p).abs() / q);
    }
    assert!(
        closed_seen && reopened,
        "{support:?} {contact:?}: the void closed and opened again"
    );
    common::report_value(
        &format!("void passing fast vs reference {support:?} {contact:?}"),
        "max |dP| / Q",
        worst_p,
    );
    std::fs::remove_file(path).unwrap();
    worst_p
}

/// A state taken while the train is over the void, restored into a fresh simulation, continues
/// bit for bit (the bearing layers follow the state).
#[test]
fn a_state_restored_over_a_void_continues_bit_for_bit() {
    let path = route_file("restore", &voids(52, 53, 5e-4));
    let c = passing(Support::ThreeLayer, &path, SolverKind::Fast, ContactModel::TwoWayHertz);
    let mut sim = new_sim(&c);
    for _ in 0..1200 {
        sim.step(1e-4).unwrap();
    }
    let mut fresh = new_sim(&c);
    fresh.restore(sim.state()).unwrap();
    assert_eq!(fresh.energy().to_bits(), sim.energy().to_bits());
    for _ in 0..800 {
        sim.step(1e-4).unwrap();
        fresh.step(1e-4).unwrap();
    }
    assert!(bits(&sim) == bits(&fresh));
    std::fs::remove_file(path).unwrap();
}

/// The window over voids (extent 2): voided sleepers ahead of the train enter the window with a
/// shift and close under the wheels; the run equals an extent-1 section three windows long with the
/// train in its middle, far within the window's criterion (1e-3 of peak).
#[test]
fn the_window_over_voids_equals_a_section_three_windows_long() {
    let bays = 3 * ((80.0 / SPACING) as usize + 1);
    let x0 = 0.5 * bays as f64 * SPACING + 12.5;
    let first = (x0 / SPACING) as usize + 20;
    let path = route_file("window", &voids(first, first + 2, 5e-4));
    let mut section = passing(Support::TwoLayer, &path, SolverKind::Fast, ContactModel::OneWayHertz);
    section.x0 = x0;
    section.rail.dip_depth = 0.0;
    section.speed = 60.0;
    section.track.length = bays as f64 * SPACING;
    section.probes = Probes::at(&[x0 - 10.0, x0 + 5.0, x0 + 40.0]);
    let mut window = section.clone();
    window.track.extent = traintrack::model::track::TrackExtent::Endless;
    window.track.length = 100.0;
    let signals = |sim: &Simulation| {
        let v = sim.vehicle(0);
        let mut out: Vec<f64> = v.wheelsets.iter().map(|w| w.p).collect();
        out.extend((first - 1..=first + 3).map(|i| sim.sleeper_near(sleeper_x(i)).z));
        out
    };
    let reference = common::sim::record(&mut new_sim(&section), 0.5, signals);
    let mut sim = new_sim(&window);
    let e = common::sim::worst_relative(&common::sim::record(&mut sim, 0.5, signals), &reference);
    common::report_value("void window vs section", "worst relative to peak", e);
    assert!(sim.system().voids.is_some(), "the window holds the voids at the end");
    // Measured 5.4e-12.
    assert!(e < 5e-10, "{e}");
    std::fs::remove_file(path).unwrap();
}

/// A void whose layer is so heavily damped (substructure.c = 1e9 N.s/m, its range's top) that a
/// sleeper closing it stops within the step: solved open the sleeper passes the gap, solved bearing
/// it stops short of it, so the bearing set alternates and never settles, not even in substeps.
/// The call fails with its own error naming the sleeper's route position and the solves, and
/// leaves the simulation as it was.
#[test]
fn a_bearing_set_that_does_not_converge_is_an_error_naming_the_voided_sleepers() {
    let (first, last) = (52, 53);
    let text = format!(
        "x,gap,substructure.c\n{},5e-4,1e9\n{},0,1.2e5\n",
        sleeper_x(first) - 0.1,
        sleeper_x(last) + 0.1
    );
    let path = route_file("chatter", &text);
    let mut sim = new_sim(&passing(
        Support::TwoLayer,
        &path,
        SolverKind::Fast,
        ContactModel::TwoWayHertz,
    ));
    let mut failure = None;
    for step in 0..2500 {
        let before = bits(&sim);
        if let Err(e) = sim.step(1e-4) {
            assert!(bits(&sim) == before, "a failed step leaves the state as it was");
            failure = Some((step, e));
            break;
        }
    }
    let (step, e) = failure.expect("the bearing set chatters");
    println!("step {step}: {e}");
    let StepError::BearingNotConverged {
        sleepers_x, iterations, ..
    } = &e
    else {
        panic!("step {step}: {e:?}")
    };
    assert_eq!(*iterations, 16);
    let voided = [sleeper_x(first), sleeper_x(last)];
    assert!(
        !sleepers_x.is_empty() && sleepers_x.iter().all(|x| voided.contains(x)),
        "{sleepers_x:?}"
    );
    let message = e.to_string();
    for part in [
        "bearing set did not converge",
        "in 16 solves",
        &format!("x = {} m", sleepers_x[0]),
    ] {
        assert!(message.contains(part), "{message}");
    }
    std::fs::remove_file(path).unwrap();
}
