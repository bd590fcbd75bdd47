//! The train: N_v identical vehicles in a row, their axle layout and static loads, and the
//! train's longitudinal motion (front position, speed, acceleration), which is state.

use super::vehicle::{axle_offsets, wheelset_dof, VehicleConfig, DOFS, WHEELSETS};
use serde::{Deserialize, Serialize};

/// Axle j of the train (vehicle-major, front to rear) and where it sits in the vehicles' state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Axle {
    pub index: usize,
    pub vehicle: usize,
    /// 0..4, front to rear within its vehicle.
    pub wheelset: usize,
}

impl Axle {
    pub fn new(index: usize) -> Self {
        Self {
            index,
            vehicle: index / WHEELSETS,
            wheelset: index % WHEELSETS,
        }
    }

    pub fn of(vehicle: usize, wheelset: usize) -> Self {
        Self::new(WHEELSETS * vehicle + wheelset)
    }

    /// Index of this wheelset's DOF V_j in the train's vehicle vector (DOFS per vehicle).
    pub fn dof(&self) -> usize {
        vehicle_dof(self.vehicle, wheelset_dof(self.wheelset))
    }
}

/// Index of DOF `dof` (0..DOFS) of vehicle i in the train's vehicle vector.
pub fn vehicle_dof(vehicle: usize, dof: usize) -> usize {
    DOFS * vehicle + dof
}

/// The range of vehicle i's DOFs in the train's vehicle vector.
pub fn vehicle_dofs(vehicle: usize) -> std::ops::Range<usize> {
    DOFS * vehicle..DOFS * (vehicle + 1)
}

/// The range of vehicle i's axles in the train's axle vectors.
pub fn vehicle_axles(vehicle: usize) -> std::ops::Range<usize> {
    WHEELSETS * vehicle..WHEELSETS * (vehicle + 1)
}

#[derive(Clone, Debug)]
pub struct Train {
    pub vehicles: usize,
    /// d_j: distance of axle j (vehicle-major, front to rear) behind the train front.
    pub axle_distances: Vec<f64>,
    /// Q: static load per axle, N.
    pub axle_load: f64,
}

impl Train {
    /// `vehicles` vehicles of data `vehicle`, each axle carrying `axle_load`.
    pub fn new(vehicles: usize, vehicle: &VehicleConfig, axle_load: f64) -> Self {
        let offsets = axle_offsets(vehicle);
        let axle_distances = (0..vehicles)
            .flat_map(|i| offsets.map(|d| i as f64 * vehicle.length + d))
            .collect();
        Self {
            vehicles,
            axle_distances,
            axle_load,
        }
    }

    pub fn axles(&self) -> usize {
        self.vehicles * WHEELSETS
    }

    /// s_j = x_front - d_j
    pub fn axle_position(&self, j: usize, x_front: f64) -> f64 {
        x_front - self.axle_distances[j]
    }
}

/// The train's longitudinal motion at one instant. All vehicles share it (rigid coupling).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainMotion {
    /// Front position x_front, m.
    #[serde(with = "crate::model::serde_bits")]
    pub x_front: f64,
    /// The low-order part of x_front that its f64 cannot hold (compensated summation), m: the
    /// position after a hundred thousand steps is then as exact as x0 + v t, not off by the sum of
    /// the steps' rounding errors (which would move a wheel from one element to the next).
    #[serde(with = "crate::model::serde_bits")]
    pub x_carry: f64,
    /// Speed v >= 0, m/s.
    #[serde(with = "crate::model::serde_bits")]
    pub speed: f64,
    /// Acceleration a, m/s², held over a step.
    #[serde(with = "crate::model::serde_bits")]
    pub acceleration: f64,
}

impl TrainMotion {
    pub fn start(x_front: f64, speed: f64) -> Self {
        Self {
            x_front,
            x_carry: 0.0,
            speed,
            acceleration: 0.0,
        }
    }

    /// The motion after h with the acceleration a held: exact for a constant a. The train never
    /// runs backwards: braked to a stop within the step, it stands (speed and acceleration 0).
    pub fn advanced(&self, h: f64, a: f64) -> Self {
        let v = self.speed;
        let stops = a < 0.0 && v + a * h <= 0.0;
        let (moving, a) = if stops { (-v / a, a) } else { (h, a) };
        // Kahan: add the travel and the carried rounding error, keep the new rounding error.
        let travel = (v * moving + 0.5 * a * moving * moving) - self.x_carry;
        let x_front = self.x_front + travel;
        let x_carry = (x_front - self.x_front) - travel;
        if stops {
            Self {
                x_front,
                x_carry,
                speed: 0.0,
                acceleration: 0.0,
            }
        } else {
            Self {
                x_front,
                x_carry,
                speed: v + a * h,
                acceleration: a,
            }
        }
    }

    /// Whether the train stands still while braked (a stop the host should hear about).
    pub fn standing(&self) -> bool {
        self.speed == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axles_map_to_their_vehicle_and_wheelset_dof() {
        let a = Axle::new(9);
        assert_eq!((a.vehicle, a.wheelset, a.dof()), (2, 1, 30));
        assert_eq!(Axle::of(2, 1), a);
        assert_eq!(vehicle_dofs(2), 22..33);
        assert_eq!(vehicle_axles(2), 8..12);
    }

    #[test]
    fn constant_acceleration_moves_the_front_by_v_t_plus_half_a_t_squared() {
        let m = TrainMotion::start(1.0, 10.0);
        let later = m.advanced(0.5, -2.0).advanced(0.5, -2.0);
        assert!((later.x_front - (1.0 + 10.0 - 1.0)).abs() < 1e-12);
        assert!((later.speed - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_braked_train_stops_where_v_squared_over_2a_says_and_stands() {
        let mut m = TrainMotion::start(0.0, 30.0);
        for _ in 0..4000 {
            m = m.advanced(0.01, -1.0);
        }
        assert!((m.x_front - 450.0).abs() < 1e-9, "x = {}", m.x_front);
        assert_eq!((m.speed, m.acceleration), (0.0, 0.0));
    }

    #[test]
    fn a_hundred_thousand_steps_land_where_x0_plus_v_t_does() {
        let mut m = TrainMotion::start(0.0, 30.0);
        for _ in 0..100_000 {
            m = m.advanced(1e-4, 0.0);
        }
        assert!(
            (m.x_front - 300.0).abs() <= 300.0 * f64::EPSILON,
            "x_front = {:.17e}",
            m.x_front
        );
    }
}
