//! What a host may change between steps (co-simulation inputs), held constant over a step:
//! the actuator forces of the active suspension and the train's longitudinal acceleration.

use super::limits::{MAX_ACTUATOR_FORCE, MAX_TRAIN_ACCELERATION, MAX_VEHICLES};
use super::validation::{within, ConfigError};
use super::vehicle::VehicleVector;

/// Checks a train acceleration from the host (`field` is its name there).
pub fn check_train_acceleration(field: &str, a: f64) -> Result<(), ConfigError> {
    within(field, a, MAX_TRAIN_ACCELERATION, "m/s2")
}

/// Checks an actuator force from the host.
pub fn check_actuator_force(field: &str, f: f64) -> Result<(), ConfigError> {
    within(field, f, MAX_ACTUATOR_FORCE, "N")
}
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Actuator force between bogie k and the body of vehicle i, at the secondary suspension, N;
    /// positive extends the actuator: it pushes the body up and the bogie down.
    #[serde(with = "super::serde_bits::pairs")]
    pub actuator: Vec<[f64; 2]>,
    /// The train's longitudinal acceleration, m/s².
    #[serde(with = "super::serde_bits")]
    pub train_acceleration: f64,
}

impl Inputs {
    /// No force, no acceleration: for every vehicle a train may have, so that a host's inputs
    /// have one home whatever the train's length (the physics reads those of its vehicles).
    pub fn zero() -> Self {
        Self {
            actuator: vec![[0.0; 2]; MAX_VEHICLES],
            train_acceleration: 0.0,
        }
    }

    /// These inputs with `given`'s in place of as many vehicles as it has (at most
    /// [`MAX_VEHICLES`]), the others' unchanged.
    pub fn overwrite(&mut self, given: &Inputs) {
        for (to, from) in self.actuator.iter_mut().zip(&given.actuator) {
            *to = *from;
        }
        self.train_acceleration = given.train_acceleration;
    }

    /// Vehicle i's generalized forces from its actuators, which sit in parallel with the secondary
    /// suspensions: an actuator force f extending the one at bogie k loads the vehicle with f
    /// times that suspension's elongation per unit DOF, `secondary[k]` (virtual work).
    pub fn vehicle_forces(&self, vehicle: usize, secondary: &[VehicleVector; 2]) -> VehicleVector {
        let mut f = VehicleVector::zeros();
        for (k, g) in secondary.iter().enumerate() {
            f += self.actuator[vehicle][k] * g;
        }
        f
    }
}
