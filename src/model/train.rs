//! The train: N_v identical vehicles in a row at one speed, their axle layout and static loads.

use super::config::Config;
use super::vehicle::{axle_offsets, WHEELSETS};

#[derive(Clone, Debug)]
pub struct Train {
    pub vehicles: usize,
    pub speed: f64,
    /// Front position at t = 0.
    pub x0: f64,
    /// d_j: distance of axle j (vehicle-major, front to rear) behind the train front.
    pub axle_distances: Vec<f64>,
    /// Q: static load per axle, N.
    pub axle_load: f64,
}

impl Train {
    pub fn new(cfg: &Config) -> Self {
        let offsets = axle_offsets(&cfg.vehicle);
        let axle_distances = (0..cfg.vehicles)
            .flat_map(|i| offsets.map(|d| i as f64 * cfg.vehicle.length + d))
            .collect();
        Self { vehicles: cfg.vehicles, speed: cfg.speed, x0: cfg.x0, axle_distances, axle_load: cfg.axle_load() }
    }

    pub fn axles(&self) -> usize {
        self.vehicles * WHEELSETS
    }

    pub fn front(&self, t: f64) -> f64 {
        self.x0 + self.speed * t
    }

    /// s_j(t) = x_front(t) - d_j
    pub fn axle_position(&self, j: usize, t: f64) -> f64 {
        self.front(t) - self.axle_distances[j]
    }
}
