//! What a validated [`Config`] builds once and never changes while the simulation runs: the
//! track and its matrices, the train's layout, the vehicle matrices and the contact law.

use super::config::Config;
use super::contact::ContactLaw;
use super::track::{Shape, Track, TrackMatrices};
use super::train::Train;
use super::validation::ConfigError;
use super::vehicle::{self, VehicleMatrices};

#[derive(Clone, Debug)]
pub struct System {
    pub config: Config,
    pub law: ContactLaw,
    pub track: Track,
    pub matrices: TrackMatrices,
    pub train: Train,
    pub vehicle: VehicleMatrices,
}

impl System {
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.validate()?;
        let track = Track::new(&config.track);
        Ok(Self {
            config: config.clone(),
            law: config.contact_law()?,
            matrices: TrackMatrices::new(&track, &config.track),
            track,
            train: Train::new(config),
            vehicle: vehicle::matrices(&config.vehicle),
        })
    }

    /// The moving forces (no vehicle) that stand on the compliant track with the train front at
    /// `x_front`: their shapes and sizes.
    pub fn moving_loads(&self, x_front: f64) -> impl Iterator<Item = (Shape, f64)> + '_ {
        self.config.moving_forces.iter().filter_map(move |&(d, f)| self.track.shape_at(x_front - d).map(|s| (s, f)))
    }
}
