//! The per-step linear algebra: the fast moving-low-rank solver and the plain reference solve.
//! Both advance the same Newmark step; `fast` is the production path, `reference` checks it.

pub mod fast;
pub mod reference;

use super::banded::{BandLdlt, SymBand};
use super::config::ContactModel;
use super::simulation::{State, System};
use super::vehicle::{wheelset_dof, DOFS, WHEELSETS};

/// Accelerations at t = 0 from the equations of motion with the state at rest: only static
/// loads already standing on the compliant track (and moving forces on it) accelerate it.
/// With rigid contact, the wheelsets on the track move with it, so their mass joins the track's.
pub fn initial_accelerations(sys: &System, state: &mut State) {
    let mut mass = sys.track.mass.scaled(sys.config.track.mass);
    let mut load = vec![0.0; sys.track.dofs()];
    let rigid = sys.config.contact == ContactModel::Rigid;
    let mw = sys.config.vehicle.mw;
    let on_track: Vec<_> = (0..sys.train.axles()).filter_map(|j| sys.track.shape_at(sys.train.axle_position(j, 0.0)).map(|s| (j, s))).collect();
    for (_, s) in &on_track {
        s.spread(sys.train.axle_load, &mut load);
        if rigid {
            add_point_mass(&mut mass, s, mw);
        }
    }
    for &(d, f) in &sys.config.moving_forces {
        if let Some(s) = sys.track.shape_at(sys.train.front(0.0) - d) {
            s.spread(f, &mut load);
        }
    }
    for (i, free) in sys.track.free.iter().enumerate() {
        if !free {
            mass.make_identity_row(i);
        }
    }
    let Ok(factor) = BandLdlt::factor(&mass) else { return };
    factor.solve_in_place(&mut load);
    state.qdd = load;
    if rigid {
        for (j, s) in on_track {
            let wheel = DOFS * (j / WHEELSETS) + wheelset_dof(j % WHEELSETS);
            state.xdd[wheel] = s.interpolate(&state.qdd);
            state.p[j] = -mw * state.xdd[wheel];
        }
    }
}

/// mass += m N Nᵀ for a point mass riding at the point of shape N.
fn add_point_mass(mass: &mut SymBand, s: &super::track::Shape, m: f64) {
    for a in 0..4 {
        for b in a..4 {
            mass.add(s.first_dof + a, s.first_dof + b, m * s.n[a] * s.n[b]);
        }
    }
}
