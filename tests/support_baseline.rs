//! Support 1 (the paper's continuous foundation) is bit-identical to what it was before the
//! discrete supports: hashes of the full state bits after runs that exercise every law, a dip, a
//! joint, a flat, both solvers and clamped ends, recorded on main at 768d44a and re-recorded once after the start in static equilibrium
//! (model.md 2d) landed: this train stands on the section at t = 0, so its start is no longer the zero state.

use traintrack::model::vehicle::{BODY_BENDING, DOFS};
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings, TrackConfig, TrackEnds};

/// The hash of the state's bits; the vehicles' without the bending coordinate, which the rigid
/// body (every run here) holds at exactly zero, so that the paper's ten DOFs hash as they did.
fn hash(sim: &Simulation) -> u64 {
    let s = sim.state();
    let mut h: u64 = 0xcbf29ce484222325;
    let (track, vehicle) = (false, true);
    for (v, of) in [
        (&s.q, track),
        (&s.qd, track),
        (&s.qdd, track),
        (&s.x, vehicle),
        (&s.xd, vehicle),
        (&s.xdd, vehicle),
        (&s.p, track),
    ] {
        for (i, x) in v.iter().enumerate() {
            if of == vehicle && i % DOFS == BODY_BENDING {
                assert_eq!(*x, 0.0, "a rigid body's bending coordinate moved");
                continue;
            }
            h ^= x.to_bits();
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

fn run(contact: ContactModel, method: SolverKind, ends: TrackEnds, steps: usize) -> u64 {
    let mut c = Config {
        contact,
        vehicles: 2,
        speed: 40.0,
        x0: 20.0,
        solver: SolverSettings {
            method,
            ..Default::default()
        },
        track: TrackConfig {
            length: 40.0,
            elements: 80,
            ends,
            ..Default::default()
        },
        probes: Probes::at(&[10.0, 20.0, 30.0]),
        ..Default::default()
    };
    c.rail.dip_depth = 2e-3;
    c.rail.dip_length = 1.0;
    c.rail.dip_x = 25.0;
    c.rail.flat_length = 0.05;
    c.rail.flat_axle = 2;
    let mut sim = Simulation::new(&c).unwrap();
    for _ in 0..steps {
        sim.step(1e-4).unwrap();
    }
    hash(&sim)
}

const EXPECTED: [(ContactModel, SolverKind, TrackEnds, u64); 16] = [
    (
        ContactModel::TwoWayHertz,
        SolverKind::Fast,
        TrackEnds::SimplySupported,
        0x130cb0999b82a881,
    ),
    (
        ContactModel::TwoWayHertz,
        SolverKind::Fast,
        TrackEnds::Clamped,
        0x34ccedb9a3d6b850,
    ),
    (
        ContactModel::TwoWayHertz,
        SolverKind::Reference,
        TrackEnds::SimplySupported,
        0xf1cccf5e32951da0,
    ),
    (
        ContactModel::TwoWayHertz,
        SolverKind::Reference,
        TrackEnds::Clamped,
        0x83e173bfb0ec3741,
    ),
    (
        ContactModel::Rigid,
        SolverKind::Fast,
        TrackEnds::SimplySupported,
        0x3595d7527d1242f6,
    ),
    (
        ContactModel::Rigid,
        SolverKind::Fast,
        TrackEnds::Clamped,
        0xbb7c75823b64c02c,
    ),
    (
        ContactModel::Rigid,
        SolverKind::Reference,
        TrackEnds::SimplySupported,
        0x8a82035bbea4be6d,
    ),
    (
        ContactModel::Rigid,
        SolverKind::Reference,
        TrackEnds::Clamped,
        0x3bba748afa71e68c,
    ),
    (
        ContactModel::OneWayHertz,
        SolverKind::Fast,
        TrackEnds::SimplySupported,
        0x6d0b0116d8500195,
    ),
    (
        ContactModel::OneWayHertz,
        SolverKind::Fast,
        TrackEnds::Clamped,
        0x2d31fbf055f2c0c4,
    ),
    (
        ContactModel::OneWayHertz,
        SolverKind::Reference,
        TrackEnds::SimplySupported,
        0xf1cccf5e32951da0,
    ),
    (
        ContactModel::OneWayHertz,
        SolverKind::Reference,
        TrackEnds::Clamped,
        0x83e173bfb0ec3741,
    ),
    (
        ContactModel::NonlinearHertz,
        SolverKind::Fast,
        TrackEnds::SimplySupported,
        0x8cdab2470ec7def3,
    ),
    (
        ContactModel::NonlinearHertz,
        SolverKind::Fast,
        TrackEnds::Clamped,
        0x26704976d91e211f,
    ),
    (
        ContactModel::NonlinearHertz,
        SolverKind::Reference,
        TrackEnds::SimplySupported,
        0x16879a271d5a81dc,
    ),
    (
        ContactModel::NonlinearHertz,
        SolverKind::Reference,
        TrackEnds::Clamped,
        0x343a138059c34e28,
    ),
];

#[test]
fn support_1_is_bit_identical_to_main() {
    let mut lines = Vec::new();
    for contact in ContactModel::ALL {
        for method in [SolverKind::Fast, SolverKind::Reference] {
            for ends in [TrackEnds::SimplySupported, TrackEnds::Clamped] {
                let steps = if method == SolverKind::Fast { 3000 } else { 400 };
                let h = run(contact, method, ends, steps);
                lines.push(format!(
                    "(ContactModel::{contact:?}, SolverKind::{method:?}, TrackEnds::{ends:?}, {h:#018x}),"
                ));
                let e = EXPECTED
                    .iter()
                    .find(|e| e.0 == contact && e.1 == method && e.2 == ends)
                    .unwrap();
                assert_eq!(e.3, h, "{contact:?} {method:?} {ends:?}: support 1 changed");
            }
        }
    }
    println!("BASELINE\n{}", lines.join("\n"));
}
