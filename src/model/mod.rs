//! The physics of the coupled train-track system. No FMI types, no C types, no logging here.

pub mod banded;
pub mod config;
pub mod contact;
pub mod dense_lu;
pub mod newmark;
pub mod simulation;
pub mod solver;
pub mod track;
pub mod train;
pub mod vehicle;

pub use config::{Config, ConfigError, ContactModel, SolverKind, TrackConfig, TrackEnds, VehicleConfig};
pub use simulation::{BodyResponse, SimState, Simulation, StepError, TrackPoint, VehicleResponse, WheelsetResponse};
