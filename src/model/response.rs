//! The responses a user reads from a state: the rail at any point, each body, bogie and wheelset,
//! and the total energy (a conserved quantity for the oracles).

use super::state::State;
use super::system::System;
use super::track::Support;
use super::train::{vehicle_dof, Axle};
use super::vehicle::{self, BodyBending, BODY_BENDING, BODY_PHI, BODY_Z, BOGIE, WHEELSETS};

/// Rail deflection and its time derivatives at one position (positive down).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackPoint {
    pub w: f64,
    pub v: f64,
    pub a: f64,
}

/// Bounce z (m, down) and pitch phi (rad, nose down) of a body or bogie, with rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyResponse {
    pub z: f64,
    pub z_t: f64,
    pub z_tt: f64,
    pub phi: f64,
    pub phi_t: f64,
    pub phi_tt: f64,
}

/// One wheelset: displacement V (down), its rates, the dynamic contact force P,
/// the total reaction R = Q + P on the rail and whether the wheel is on the rail.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelsetResponse {
    pub z: f64,
    pub z_t: f64,
    pub z_tt: f64,
    pub p: f64,
    pub r: f64,
    pub in_contact: bool,
    /// Position s_j of the axle along the track, m.
    pub position: f64,
    /// Rail irregularity r under the wheel (the wheel flat included), m.
    pub irregularity: f64,
}

/// All responses of one vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleResponse {
    pub body: BodyResponse,
    pub bogies: [BodyResponse; 2],
    pub wheelsets: [WheelsetResponse; WHEELSETS],
}

/// Track response at route position x (Hermite interpolation); zero off the computed track (the
/// section [0, L], or the window: the endless track beyond it is at rest in the model).
pub fn track_point(sys: &System, s: &State, x: f64) -> TrackPoint {
    match sys.track.shape_at(x - sys.origin(s.window_start)) {
        Some(n) => TrackPoint {
            w: n.interpolate(&s.q),
            v: n.interpolate(&s.qd),
            a: n.interpolate(&s.qdd),
        },
        None => TrackPoint::default(),
    }
}

/// A sleeper of the discrete supports: its displacement z (down) and velocity, the force in its
/// pad (both rail seats together, compression positive: k_p (W - z) + c_p (W_t - z_t)) and the
/// displacement of the ballast mass under it (support 3). All zero where the support lacks them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SleeperResponse {
    pub z: f64,
    pub z_t: f64,
    pub railseat_force: f64,
    pub ballast_z: f64,
    /// The force in the layer under the sleeper (support 2: to the ground; 3: to its ballast
    /// mass), compression positive; 0 while a void is open.
    pub layer_force: f64,
    /// The open gap under the sleeper, m (0 while it bears).
    pub gap: f64,
}

/// Sleeper i (0-based); zero for the continuous support.
pub fn sleeper(sys: &System, s: &State, i: usize) -> SleeperResponse {
    let layout = &sys.track.layout;
    let Some(z) = layout.sleeper_dof(i).filter(|_| i < sys.track.sleepers()) else {
        return SleeperResponse::default();
    };
    let w = sys.track.rail_dof_at_sleeper(i);
    let base = &sys.config.track.sleepers;
    // The sleeper's own data: the route's there, else the parameters.
    let c = sys.route.as_ref().map_or_else(
        || base.clone(),
        |r| r.sleeper(base, sys.origin(s.window_start) + sys.track.sleeper_x(i)),
    );
    let ballast = layout.ballast_dof(i);
    let (below, below_t) = ballast.map_or((0.0, 0.0), |b| (s.q[b], s.qd[b]));
    let (k, damping) = match layout.support {
        Support::ThreeLayer => (c.ballast_k, c.ballast_c),
        Support::TwoLayer | Support::Continuous => (c.substructure_k, c.substructure_c),
    };
    let void = sys
        .voids
        .as_ref()
        .and_then(|(v, _)| v.of_sleeper(i).map(|j| v.force_and_gap(j, &s.q, &s.qd)));
    let (layer_force, gap) = void.unwrap_or((k * (s.q[z] - below) + damping * (s.qd[z] - below_t), 0.0));
    SleeperResponse {
        z: s.q[z],
        z_t: s.qd[z],
        railseat_force: c.pad_k * (s.q[w] - s.q[z]) + c.pad_c * (s.qd[w] - s.qd[z]),
        ballast_z: below,
        layer_force,
        gap,
    }
}

/// The sleeper nearest route position x (the right-hand one on a tie); zero without sleepers,
/// and in the endless track's window for x outside it (the track beyond is at rest in the model).
/// On the section a position beyond an end reads the end sleeper.
pub fn sleeper_near(sys: &System, s: &State, x: f64) -> SleeperResponse {
    let local = x - sys.origin(s.window_start);
    let outside = sys.window.is_some() && !(0.0..=sys.track.length).contains(&local);
    (sys.track.nearest_sleeper(local))
        .filter(|_| !outside)
        .map_or(SleeperResponse::default(), |i| sleeper(sys, s, i))
}

/// The rail at probe i (0-based); zero for a probe beyond `probes` (one not read).
pub fn probe(sys: &System, s: &State, i: usize) -> TrackPoint {
    let read = sys.config.probes.read().get(i);
    read.map_or_else(TrackPoint::default, |&x| track_point(sys, s, x))
}

/// The sleeper nearest probe i (0-based); zero for a probe beyond `probes`.
pub fn probe_sleeper(sys: &System, s: &State, i: usize) -> SleeperResponse {
    let read = sys.config.probes.read().get(i);
    read.map_or_else(SleeperResponse::default, |&x| sleeper_near(sys, s, x))
}

/// Body of vehicle i; zero for a vehicle that does not exist.
pub fn body(sys: &System, s: &State, i: usize) -> BodyResponse {
    rigid_body(sys, s, i, BODY_Z, BODY_PHI)
}

/// The vertical accelerations of the body of a vehicle where passengers feel them (model.md 3):
/// at its centre and above its front and rear bogie (xi = +a, -a), bending included, m/s² (down).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyAccelerations {
    pub centre: f64,
    pub front: f64,
    pub rear: f64,
}

/// The body of vehicle i at its centre and above its bogies, zc_tt + xi phic_tt + phi(xi) z_b,tt
/// (phi(0) = 1); zero for a vehicle that does not exist.
pub fn body_accelerations(sys: &System, s: &State, i: usize) -> BodyAccelerations {
    let body = body(sys, s, i);
    let a = sys.config.vehicle.a;
    let (front, rear) = (body.z_tt + a * body.phi_tt, body.z_tt - a * body.phi_tt);
    match sys.vehicle.bending {
        BodyBending::Rigid => BodyAccelerations {
            centre: body.z_tt,
            front,
            rear,
        },
        BodyBending::Flexible(mode) => {
            let z_b_tt = body_bending(sys, s, i).2;
            BodyAccelerations {
                centre: body.z_tt + z_b_tt,
                front: front + mode.at_bogies[0] * z_b_tt,
                rear: rear + mode.at_bogies[1] * z_b_tt,
            }
        }
    }
}

/// The bending coordinate z_b of vehicle i's body and its rates (zero for a rigid body, which
/// holds it there, and for a vehicle that does not exist).
pub fn body_bending(sys: &System, s: &State, i: usize) -> (f64, f64, f64) {
    if i >= sys.train.vehicles {
        return (0.0, 0.0, 0.0);
    }
    dof(s, vehicle_dof(i, BODY_BENDING))
}

/// Elongation of the secondary suspension at bogie k of vehicle i, zt_k - (zc + xi_k phic +
/// phi(xi_k) z_b) with xi = +a (front) or -a (rear); zero for a vehicle that does not exist.
pub fn stroke(sys: &System, s: &State, i: usize, k: usize) -> f64 {
    let (body, bogie) = (body(sys, s, i), bogie(sys, s, i, k));
    let xi = [sys.config.vehicle.a, -sys.config.vehicle.a][k];
    let rigid = body.z + xi * body.phi;
    match sys.vehicle.bending {
        BodyBending::Rigid => bogie.z - rigid,
        BodyBending::Flexible(mode) => bogie.z - (rigid + mode.at_bogies[k] * body_bending(sys, s, i).0),
    }
}

/// Bogie k (0 = front) of vehicle i; zero for a vehicle that does not exist.
pub fn bogie(sys: &System, s: &State, i: usize, k: usize) -> BodyResponse {
    rigid_body(sys, s, i, BOGIE[k].0, BOGIE[k].1)
}

/// Wheelset j (0 = front) of vehicle i; zero (and not in contact) for a vehicle that does not exist.
pub fn wheelset(sys: &System, s: &State, i: usize, j: usize) -> WheelsetResponse {
    if i >= sys.train.vehicles {
        return WheelsetResponse::default();
    }
    let axle = Axle::of(i, j);
    let (z, z_t, z_tt) = dof(s, axle.dof());
    let p = s.p[axle.index];
    let position = sys.train.axle_position(axle.index, s.motion.x_front);
    let irregularity = sys.irregularity.under_axle(axle.index, position).r;
    WheelsetResponse {
        z,
        z_t,
        z_tt,
        p,
        r: sys.train.axle_load + p,
        in_contact: s.in_contact[axle.index],
        position,
        irregularity,
    }
}

pub fn vehicle(sys: &System, s: &State, i: usize) -> VehicleResponse {
    VehicleResponse {
        body: body(sys, s, i),
        bogies: [bogie(sys, s, i, 0), bogie(sys, s, i, 1)],
        wheelsets: std::array::from_fn(|j| wheelset(sys, s, i, j)),
    }
}

fn rigid_body(sys: &System, s: &State, i: usize, z: usize, phi: usize) -> BodyResponse {
    if i >= sys.train.vehicles {
        return BodyResponse::default();
    }
    let ((z, z_t, z_tt), (phi, phi_t, phi_tt)) = (dof(s, vehicle_dof(i, z)), dof(s, vehicle_dof(i, phi)));
    BodyResponse {
        z,
        z_t,
        z_tt,
        phi,
        phi_t,
        phi_tt,
    }
}

fn dof(s: &State, k: usize) -> (f64, f64, f64) {
    (s.x[k], s.xd[k], s.xdd[k])
}

/// Total mechanical energy: kinetic + elastic (beam, foundation, suspension, contact springs)
/// minus the potential of the constant loads (axle loads Q and moving forces) on the track.
/// Conserved by the undamped, standing system.
pub fn energy(sys: &System, s: &State) -> f64 {
    let track = sys.matrices.energy(&s.q, &s.qd);
    let mut vehicles = 0.0;
    for i in 0..sys.train.vehicles {
        let range = super::train::vehicle_dofs(i);
        let x = vehicle::VehicleVector::from_column_slice(&s.x[range.clone()]);
        let xd = vehicle::VehicleVector::from_column_slice(&s.xd[range]);
        vehicles += 0.5 * xd.dot(&(sys.vehicle.mass * xd)) + 0.5 * x.dot(&(sys.vehicle.stiffness * x));
    }
    let mut loads = 0.0;
    for j in 0..sys.train.axles() {
        let position = sys.train.axle_position(j, s.motion.x_front);
        let w = track_point(sys, s, position).w;
        let r = sys.irregularity.under_axle(j, position).r;
        let q = sys.train.axle_load;
        let law = sys
            .law
            .in_series(sys.track.shape_at(position - sys.origin(s.window_start)).as_ref());
        loads += law.energy(s.x[Axle::new(j).dof()] - w - r, q) - q * w;
    }
    for (shape, f) in sys.moving_loads(s.motion.x_front, sys.origin(s.window_start)) {
        loads -= f * shape.interpolate(&s.q);
    }
    track + vehicles + loads
}
