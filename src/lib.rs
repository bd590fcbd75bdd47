//! TrainTrack: the coupled train-track vibration model of "Two-way Hertzian spring in numerical
//! analysis of coupled train-track system vibrations", shipped as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`model`]: the physics (track FEM, vehicles, contact, Newmark, solvers); no FMI in it.
//! - [`fmi2`]: the generic FMI 2.0 Co-Simulation layer (C API, state machine, logging).
//! - [`traintrack`]: the one seam, mapping value references to the model.

pub mod fmi2;
pub mod model;
pub mod traintrack;

// The C API of TrainTrack.so, in `traintrack::fmi2_exports`. A crate that links this one for the
// FMI layer only (the Skyhook controller) turns the feature off: one cdylib, one set of symbols.
#[cfg(feature = "fmi2-exports")]
export_fmi2!(crate::traintrack::TrainTrack);
