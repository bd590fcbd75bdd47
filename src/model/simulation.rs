//! `Simulation`: the door between the physics and the FMI layer.
//!
//! It owns the assembled model ([`System`]), the dynamic [`State`] and the step machinery,
//! advances by any h > 0 (whole internal steps of dt, then one shorter step), and reports
//! the responses at the current time.

use super::banded::SymBand;
use super::config::{Config, ConfigError, ContactModel, SolverKind};
use super::contact::{Coupling, SingularVehicle};
use super::newmark::Newmark;
use super::solver::{fast::FastStepper, reference};
use super::track::Track;
use super::train::Train;
use super::vehicle::{self, VehicleMatrices, BOGIE, BODY_PHI, BODY_Z, DOFS, WHEELSETS};
use serde::{Deserialize, Serialize};
use std::fmt;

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
}

/// All responses of one vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleResponse {
    pub body: BodyResponse,
    pub bogies: [BodyResponse; 2],
    pub wheelsets: [WheelsetResponse; 4],
}

/// Everything that determines the future of a simulation built from a given `Config`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    pub time: f64,
    pub steps: u64,
    /// Track DOFs q, q̇, q̈ (2 per node).
    pub track: [Vec<f64>; 3],
    /// Vehicle DOFs x, ẋ, ẍ (10 per vehicle).
    pub vehicles: [Vec<f64>; 3],
    /// Dynamic contact force P per axle.
    pub contact_forces: Vec<f64>,
}

/// A step that could not be taken.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// h was not a finite positive number.
    BadStepSize(f64),
    /// The state became non-finite (NaN or infinity) at time t.
    NonFinite { time: f64 },
    /// The linear system of the step is singular (data far outside the physical range).
    Singular { time: f64, what: String },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadStepSize(h) => write!(f, "step size h = {h} must be a finite number > 0"),
            Self::NonFinite { time } => write!(f, "the solution became non-finite at t = {time} s"),
            Self::Singular { time, what } => write!(f, "singular step system at t = {time} s: {what}"),
        }
    }
}

impl std::error::Error for StepError {}

/// The assembled model: what does not change while the simulation runs.
#[derive(Clone, Debug)]
pub struct System {
    pub config: Config,
    pub track: Track,
    pub train: Train,
    pub vehicle: VehicleMatrices,
    /// C_tt = c M + mu EI Kb and K_tt = EI Kb + k M.
    pub track_damping: SymBand,
    pub track_stiffness: SymBand,
}

impl System {
    /// Track effective matrix of a Newmark step: K_tt + a0 B_tt + a1 C_tt, eliminated DOFs
    /// replaced by identity rows.
    pub fn track_effective(&self, nm: &Newmark) -> SymBand {
        let t = &self.config.track;
        let mut a = SymBand::combine(
            t.ei * (1.0 + nm.a1 * t.mu),
            &self.track.bending,
            t.k + nm.a0 * t.mass + nm.a1 * t.c,
            &self.track.mass,
        );
        for (i, free) in self.track.free.iter().enumerate() {
            if !free {
                a.make_identity_row(i);
            }
        }
        a
    }

    /// The track's Newmark load from its predictors: -C_tt q̇* - K_tt q*.
    pub fn track_predicted_load(&self, q_pred: &[f64], v_pred: &[f64], rhs: &mut [f64]) {
        rhs.fill(0.0);
        SymBand::mul_add_pair(-1.0, &self.track_damping, v_pred, &self.track_stiffness, q_pred, rhs);
    }

    pub fn coupling(&self, nm: &Newmark) -> Result<Coupling, SingularVehicle> {
        let c = &self.config;
        Coupling::new(c.contact, c.kh, c.speed, &self.vehicle, nm)
    }
}

/// Dynamic state, see [`SimState`].
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub time: f64,
    pub steps: u64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub x: Vec<f64>,
    pub xd: Vec<f64>,
    pub xdd: Vec<f64>,
    pub p: Vec<f64>,
}

/// The machinery of one step length, kept while steps of that length recur.
#[derive(Clone, Debug)]
enum Stepper {
    Fast(Box<FastStepper>),
    Reference(Newmark),
}

/// Steppers for the internal dt and for the most recent shorter last step.
const STEPPER_CACHE: usize = 2;

#[derive(Clone, Debug)]
pub struct Simulation {
    system: System,
    state: State,
    steppers: Vec<(u64, Stepper)>,
}

impl Simulation {
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.validate()?;
        let track = Track::new(&config.track);
        let t = &config.track;
        let system = System {
            config: config.clone(),
            track_damping: SymBand::combine(t.c, &track.mass, t.mu * t.ei, &track.bending),
            track_stiffness: SymBand::combine(t.k, &track.mass, t.ei, &track.bending),
            track,
            train: Train::new(config),
            vehicle: vehicle::matrices(&config.vehicle),
        };
        let state = initial_state(&system);
        let mut sim = Self { system, state, steppers: Vec::with_capacity(STEPPER_CACHE) };
        sim.stepper(config.dt).map_err(|e| ConfigError {
            field: "track.elements".into(),
            value: config.track.elements.to_string(),
            expected: format!("a model the step solver can set up with solver.dt = {}: {e}", config.dt),
        })?;
        Ok(sim)
    }

    pub fn config(&self) -> &Config {
        &self.system.config
    }

    pub fn system(&self) -> &System {
        &self.system
    }

    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Advances by h > 0: whole internal steps of dt and one shorter last step if needed.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::BadStepSize(h));
        }
        let dt = self.system.config.dt;
        let ratio = h / dt;
        // A step within 1e-9 dt of a whole number of dt is that whole number: no sliver step.
        let whole = if (ratio - ratio.round()).abs() < 1e-9 { ratio.round() } else { ratio.floor() };
        let start = self.state.time;
        for _ in 0..whole as u64 {
            self.advance(dt)?;
        }
        let rest = h - whole * dt;
        if rest > 1e-9 * dt {
            self.advance(rest)?;
        }
        self.state.time = start + h;
        Ok(())
    }

    fn advance(&mut self, h: f64) -> Result<(), StepError> {
        let time = self.state.time;
        let stepper_index = self.stepper(h).map_err(|what| StepError::Singular { time, what })?;
        let (system, state) = (&self.system, &mut self.state);
        match &mut self.steppers[stepper_index].1 {
            Stepper::Fast(fast) => fast.advance(system, state),
            Stepper::Reference(nm) => reference::advance(system, nm, state),
        }
        .map_err(|what| StepError::Singular { time, what })?;
        state.time = time + h;
        state.steps += 1;
        if !state_is_finite(state) {
            return Err(StepError::NonFinite { time: state.time });
        }
        Ok(())
    }

    /// Index of the stepper for step length h, built on first use.
    fn stepper(&mut self, h: f64) -> Result<usize, String> {
        let key = h.to_bits();
        if let Some(i) = self.steppers.iter().position(|(k, _)| *k == key) {
            return Ok(i);
        }
        let nm = Newmark::new(h);
        let stepper = match self.system.config.solver {
            SolverKind::Fast => Stepper::Fast(Box::new(FastStepper::new(&self.system, nm)?)),
            SolverKind::Reference => Stepper::Reference(nm),
        };
        // Slot 0 keeps the internal dt; the other slot holds the latest shorter step.
        if self.steppers.len() == STEPPER_CACHE {
            self.steppers.pop();
        }
        self.steppers.push((key, stepper));
        Ok(self.steppers.len() - 1)
    }

    pub fn x_front(&self) -> f64 {
        self.system.train.front(self.state.time)
    }

    pub fn speed(&self) -> f64 {
        self.system.config.speed
    }

    /// Track response at any x in [0, L] (Hermite interpolation); zero outside.
    pub fn track_point(&self, x: f64) -> TrackPoint {
        match self.system.track.shape_at(x) {
            Some(s) => TrackPoint { w: s.interpolate(&self.state.q), v: s.interpolate(&self.state.qd), a: s.interpolate(&self.state.qdd) },
            None => TrackPoint::default(),
        }
    }

    /// Track response at probe i (0-based, 0..3).
    pub fn probe(&self, i: usize) -> TrackPoint {
        self.track_point(self.system.config.probes[i])
    }

    /// Responses of vehicle i (0-based, i < config.vehicles); zero for a vehicle that does not exist.
    pub fn vehicle(&self, i: usize) -> VehicleResponse {
        VehicleResponse {
            body: self.body(i),
            bogies: [self.bogie(i, 0), self.bogie(i, 1)],
            wheelsets: std::array::from_fn(|j| self.wheelset(i, j)),
        }
    }

    /// Body of vehicle i; zero for a vehicle that does not exist.
    pub fn body(&self, i: usize) -> BodyResponse {
        self.rigid_body(i, BODY_Z, BODY_PHI)
    }

    /// Bogie k (0 = front) of vehicle i; zero for a vehicle that does not exist.
    pub fn bogie(&self, i: usize, k: usize) -> BodyResponse {
        self.rigid_body(i, BOGIE[k].0, BOGIE[k].1)
    }

    /// Wheelset j (0 = front) of vehicle i; zero (not in contact) for a vehicle that does not exist.
    pub fn wheelset(&self, i: usize, j: usize) -> WheelsetResponse {
        if i >= self.system.train.vehicles {
            return WheelsetResponse::default();
        }
        let (z, z_t, z_tt) = self.vehicle_dof(i, vehicle::wheelset_dof(j));
        let axle = WHEELSETS * i + j;
        let p = self.state.p[axle];
        let position = self.system.train.axle_position(axle, self.state.time);
        WheelsetResponse { z, z_t, z_tt, p, r: self.system.train.axle_load + p, in_contact: true, position }
    }

    fn rigid_body(&self, i: usize, z: usize, phi: usize) -> BodyResponse {
        if i >= self.system.train.vehicles {
            return BodyResponse::default();
        }
        let ((z, z_t, z_tt), (phi, phi_t, phi_tt)) = (self.vehicle_dof(i, z), self.vehicle_dof(i, phi));
        BodyResponse { z, z_t, z_tt, phi, phi_t, phi_tt }
    }

    fn vehicle_dof(&self, i: usize, d: usize) -> (f64, f64, f64) {
        let (s, k) = (&self.state, DOFS * i + d);
        (s.x[k], s.xd[k], s.xdd[k])
    }

    /// Total mechanical energy: kinetic + elastic (beam, foundation, suspension, Hertz springs)
    /// minus the potential of the constant loads (axle loads Q and moving forces) on the track.
    /// Conserved by the undamped, standing system.
    pub fn energy(&self) -> f64 {
        let (sys, s) = (&self.system, &self.state);
        let t = &sys.config.track;
        let track = 0.5 * t.mass * sys.track.mass.quadratic_form(&s.qd)
            + 0.5 * t.ei * sys.track.bending.quadratic_form(&s.q)
            + 0.5 * t.k * sys.track.mass.quadratic_form(&s.q);
        let mut vehicles = 0.0;
        for i in 0..sys.train.vehicles {
            let x = vehicle::Vector10::from_column_slice(&s.x[DOFS * i..DOFS * (i + 1)]);
            let xd = vehicle::Vector10::from_column_slice(&s.xd[DOFS * i..DOFS * (i + 1)]);
            vehicles += 0.5 * xd.dot(&(sys.vehicle.mass * xd)) + 0.5 * x.dot(&(sys.vehicle.stiffness * x));
        }
        let mut contact = 0.0;
        for j in 0..sys.train.axles() {
            let w = self.rail_under_axle(j);
            let v = s.x[DOFS * (j / WHEELSETS) + vehicle::wheelset_dof(j % WHEELSETS)];
            if sys.config.contact == ContactModel::TwoWayHertz {
                contact += 0.5 * sys.config.kh * (v - w) * (v - w);
            }
            contact -= sys.train.axle_load * w;
        }
        for &(d, f) in &sys.config.moving_forces {
            contact -= f * self.track_point(sys.train.front(s.time) - d).w;
        }
        track + vehicles + contact
    }

    fn rail_under_axle(&self, j: usize) -> f64 {
        self.track_point(self.system.train.axle_position(j, self.state.time)).w
    }

    pub fn state(&self) -> SimState {
        let s = &self.state;
        SimState {
            time: s.time,
            steps: s.steps,
            track: [s.q.clone(), s.qd.clone(), s.qdd.clone()],
            vehicles: [s.x.clone(), s.xd.clone(), s.xdd.clone()],
            contact_forces: s.p.clone(),
        }
    }

    /// Restores a state taken from a simulation of the same configuration.
    pub fn restore(&mut self, snapshot: &SimState) -> Result<(), String> {
        let (nq, nx, np) = (self.state.q.len(), self.state.x.len(), self.state.p.len());
        let lengths_ok = snapshot.track.iter().all(|v| v.len() == nq)
            && snapshot.vehicles.iter().all(|v| v.len() == nx)
            && snapshot.contact_forces.len() == np;
        if !lengths_ok {
            return Err(format!("state does not fit this configuration: expected {nq} track, {nx} vehicle and {np} axle values"));
        }
        if !snapshot.time.is_finite() {
            return Err(format!("state time {} is not finite", snapshot.time));
        }
        let [q, qd, qdd] = snapshot.track.clone();
        let [x, xd, xdd] = snapshot.vehicles.clone();
        let restored = State { time: snapshot.time, steps: snapshot.steps, q, qd, qdd, x, xd, xdd, p: snapshot.contact_forces.clone() };
        if !state_is_finite(&restored) {
            return Err("state holds non-finite values".into());
        }
        self.state = restored;
        Ok(())
    }
}

/// Everything at rest: the vehicles in static equilibrium on rigid track, the track undeformed.
/// The initial accelerations follow from the equations at t = 0, which are zero except where a
/// static load already stands on the undeformed compliant track; one settling step of the
/// average-acceleration scheme is exact for that case only if they are consistent, so they are
/// computed here from the track equation with the loads present at t = 0.
fn initial_state(sys: &System) -> State {
    let n = sys.track.dofs();
    let nx = DOFS * sys.train.vehicles;
    let mut state = State {
        time: 0.0,
        steps: 0,
        q: vec![0.0; n],
        qd: vec![0.0; n],
        qdd: vec![0.0; n],
        x: vec![0.0; nx],
        xd: vec![0.0; nx],
        xdd: vec![0.0; nx],
        p: vec![0.0; sys.train.axles()],
    };
    super::solver::initial_accelerations(sys, &mut state);
    state
}

/// A NaN or an infinity anywhere makes the sum non-finite (finite values that overflow the
/// sum are far outside any physical state, and are refused too).
fn state_is_finite(s: &State) -> bool {
    [&s.q, &s.qd, &s.qdd, &s.x, &s.xd, &s.xdd, &s.p].iter().all(|v| sum_is_finite(v))
}

/// Four running sums, so that the additions do not wait on each other.
fn sum_is_finite(v: &[f64]) -> bool {
    let mut acc = [0.0; 4];
    let chunks = v.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    (acc[0] + acc[1] + acc[2] + acc[3] + tail).is_finite()
}
