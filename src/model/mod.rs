//! The physics of the coupled train-track system. No FMI types, no C types, no logging here.
//!
//! Data flows one way: [`config`] (validated parameters) -> [`system`] (what they build once) ->
//! per step the train's motion ([`train`]) and the [`contact`] set -> [`solver`] -> [`state`] ->
//! [`response`]. [`simulation`] drives it.
//!
//! Grouped by layer: [`track`] (the rail beam and what carries it), [`vehicle`] and [`train`],
//! [`contact`], [`irregularity`], [`numerics`] (banded algebra, Newmark) and [`solver`]; the
//! files at this level orchestrate them.

pub mod config;
pub mod contact;
pub mod data_file;
pub mod defaults;
pub mod inputs;
pub mod irregularity;
pub mod limits;
pub mod numerics;
pub mod rail;
pub mod refinement;
pub mod response;
pub mod serde_bits;
pub mod settings;
pub mod simulation;
pub mod solver;
pub mod start;
pub mod state;
pub mod system;
pub mod track;
pub mod train;
pub mod validation;
pub mod vehicle;

pub use config::{Config, Probes, SleeperConfig, Support, TrackConfig, TrackEnds, VehicleConfig};
pub use contact::{ContactLaw, ContactModel};
pub use inputs::Inputs;
pub use response::{BodyResponse, SleeperResponse, TrackPoint, VehicleResponse, WheelsetResponse};
pub use settings::{SolverKind, SolverSettings};
pub use simulation::{Simulation, StepError, Stop};
pub use state::State;
pub use validation::ConfigError;
