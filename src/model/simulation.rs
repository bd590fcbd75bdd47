//! `Simulation`: the door between the physics and the FMI layer.
//! (API skeleton; the integrator is filled in by the model-core work.)

use super::config::{Config, ConfigError};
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
    pub track: [Vec<f64>; 3],
    pub vehicles: [Vec<f64>; 3],
}

/// A step that could not be taken.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// h was not a finite positive number.
    BadStepSize(f64),
    /// The state became non-finite (NaN or infinity) at time t.
    NonFinite { time: f64 },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadStepSize(h) => write!(f, "step size h = {h} must be a finite number > 0"),
            Self::NonFinite { time } => write!(f, "the solution became non-finite at t = {time} s"),
        }
    }
}

impl std::error::Error for StepError {}

pub struct Simulation {
    config: Config,
    time: f64,
}

impl Simulation {
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self { config: config.clone(), time: 0.0 })
    }
    pub fn config(&self) -> &Config {
        &self.config
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Advances by h > 0: whole internal steps of dt and one shorter last step if needed.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::BadStepSize(h));
        }
        self.time += h;
        Ok(())
    }
    pub fn x_front(&self) -> f64 {
        self.config.x0 + self.config.speed * self.time
    }
    pub fn speed(&self) -> f64 {
        self.config.speed
    }
    /// Track response at any x in [0, L] (Hermite interpolation); zero outside.
    pub fn track_point(&self, _x: f64) -> TrackPoint {
        TrackPoint::default()
    }
    /// Track response at probe i (0-based, 0..3).
    pub fn probe(&self, i: usize) -> TrackPoint {
        self.track_point(self.config.probes[i])
    }
    /// Responses of vehicle i (0-based, i < config.vehicles).
    pub fn vehicle(&self, _i: usize) -> VehicleResponse {
        VehicleResponse::default()
    }
    pub fn state(&self) -> SimState {
        SimState { time: self.time, steps: 0, track: Default::default(), vehicles: Default::default() }
    }
    /// Restores a state taken from a simulation of the same configuration.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        self.time = s.time;
        Ok(())
    }
}
