//! Oracle 7: energy. Newmark average acceleration conserves the quadratic energy
//! 1/2 v'Mv + 1/2 u'Ku - F'u of a linear time-invariant undamped system with constant load exactly
//! (up to round-off), and with damping the energy can only fall:
//! E_{n+1} - E_n = -(h/4) (v_n + v_{n+1})' C (v_n + v_{n+1}) <= 0.
//!
//! The train starts in its static equilibrium (model.md 2d), where the total potential is at its
//! minimum -1/2 Σ Q W_j; it is then given an initial vertical velocity (model.md 2b's energy
//! oracle), so that the system moves.

mod common;

use common::beam::Beam;
use common::report;
use common::sim::*;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel};

fn standing(contact: ContactModel, damped: bool) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 0.0,
        x0: 32.5,
        contact,
        ..Config::default()
    };
    c.track.length = 40.0;
    c.track.elements = 80;
    c.probes = Probes::at(&[10.0, 20.0, 30.0]);
    if !damped {
        c.track.c = 0.0;
        c.track.mu = 0.0;
        c.vehicle.c1 = 0.0;
        c.vehicle.c2 = 0.0;
    }
    c.solver.dt = 1e-4;
    c
}

/// The body and bogies given a downward velocity `v` (bounce only) from the static start: the
/// wheelsets and the track then follow through the suspension, with every law.
fn kicked(sim: &mut traintrack::model::Simulation, v: f64) {
    let mut state = sim.state().clone();
    for dof in [0, 2, 4] {
        state.xd[dof] = v;
    }
    sim.restore(&state).unwrap();
}

/// Energy scale: |minimum total potential| of the static state, 1/2 sum_j Q W_j (infinite beam).
fn energy_scale(c: &Config) -> f64 {
    let b = Beam {
        ei: c.track.ei,
        m: c.track.mass,
        k: c.track.k,
        c: c.track.c,
        mu: c.track.mu,
    };
    let q = c.axle_load();
    let pos = [30.0, 27.5, 12.5, 10.0];
    let loads: Vec<(f64, f64)> = pos.iter().map(|&s| (s, q)).collect();
    0.5 * pos.iter().map(|&s| q * b.static_w_sum(&loads, s)).sum::<f64>()
}

#[test]
fn undamped_standing_train_conserves_energy() {
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let c = standing(contact, false);
        let scale = energy_scale(&c);
        let mut sim = new_sim(&c);
        let e_static = sim.energy();
        kicked(&mut sim, 0.2);
        let e0 = sim.energy();
        let (mut worst, mut wmin, mut wmax) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
        run_with(&mut sim, 2000.0 * c.solver.dt, |s| {
            worst = worst.max((s.energy() - e0).abs() / scale);
            let w = s.track_point(30.0).w;
            wmin = wmin.min(w);
            wmax = wmax.max(w);
        });
        let tag = contact.name();
        report(
            &format!("energy conservation, undamped standing train, 2000 steps ({tag})"),
            100.0 * worst,
        );
        println!("  {tag}: E(0) = {e0:e} J, scale {scale:e} J, track w at axle 1 in [{wmin:e}, {wmax:e}] m");
        assert!(
            (e_static + scale).abs() < 1e-2 * scale,
            "{tag}: E = {e_static} J at the static start, the minimum -1/2 sum Q W = {} J",
            -scale
        );
        assert!(
            wmax - wmin > 1e-6,
            "{tag}: the track did not move (w range {wmin:e}..{wmax:e})"
        );
        // Measured: 1.4e-14 (two-way Hertz), 3.3e-14 (rigid) over 2000 steps.
        assert!(worst < 1e-12, "{tag}: max |E - E0| / E_scale = {worst:e} (limit 1e-12)");
    }
}

#[test]
fn damped_standing_train_energy_never_rises() {
    for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
        let c = standing(contact, true);
        let scale = energy_scale(&c);
        let mut sim = new_sim(&c);
        kicked(&mut sim, 0.2);
        let mut prev = sim.energy();
        let mut worst_rise = 0.0f64;
        run_with(&mut sim, 2000.0 * c.solver.dt, |s| {
            let e = s.energy();
            worst_rise = worst_rise.max((e - prev) / scale);
            prev = e;
        });
        // final energy tends to the static minimum -1/2 sum Q W
        let tag = contact.name();
        report(
            &format!("damped energy: max single-step rise / E_scale ({tag})"),
            100.0 * worst_rise,
        );
        // Measured: no rise at all (0). The limit is 100 round-offs of the energy (1e-16 of the
        // scale each), not a multiple of the measurement.
        assert!(
            worst_rise < 1e-14,
            "{tag}: energy rose by {worst_rise:e} of the scale in one step"
        );
    }
}
