//! The physics of the coupled train-track system. No FMI types, no C types, no logging here.

pub mod config;
pub mod simulation;

pub use config::{Config, ConfigError, ContactModel, SolverKind, TrackEnds};
pub use simulation::{BodyResponse, Simulation, SimState, StepError, TrackPoint, VehicleResponse, WheelsetResponse};
