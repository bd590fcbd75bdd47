//! What a host may change between steps (co-simulation inputs), held constant over a step:
//! the actuator forces of the active suspension and the train's longitudinal acceleration.

use super::vehicle::{Vector10, BODY_PHI, BODY_Z, BOGIE};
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
    pub fn zero(vehicles: usize) -> Self {
        Self { actuator: vec![[0.0; 2]; vehicles], train_acceleration: 0.0 }
    }

    /// Vehicle i's generalized forces from its actuators (displacements positive down; a point at
    /// forward offset xi of the body moves by zc + xi phic, the actuators sit at xi = +a and -a).
    pub fn vehicle_forces(&self, vehicle: usize, a: f64) -> Vector10 {
        let mut f = Vector10::zeros();
        for (k, xi) in [(0, a), (1, -a)] {
            let force = self.actuator[vehicle][k];
            f[BODY_Z] -= force;
            f[BODY_PHI] -= force * xi;
            f[BOGIE[k].0] += force;
        }
        f
    }
}
