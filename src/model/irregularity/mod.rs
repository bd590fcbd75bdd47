//! The rail irregularity r(x) and the wheel flat (model.md 4b; docs/irregularity.md).
//!
//! r(x) is one line along the whole route, on and off the compliant section, positive where the
//! rail surface is lower (a dip), in metres. Its sources add up: a cosine dip ([`dip`]), a dipped
//! rail joint ([`joint`]), a random profile from a track spectrum ([`psd`]) and a measured profile
//! from a CSV file ([`measured`]). A wheel flat ([`flat`]) adds to r under its own axle only.
//!
//! [`Irregularity::new`] does all the work once (spectral sums, file reading); [`Irregularity::at`]
//! and [`Irregularity::under_axle`] are O(1) per source (O(log n) for a measured file of n points)
//! and never allocate, so they can run for every axle in every time step.

mod dip;
mod fft;
mod flat;
mod hermite;
mod joint;
mod measured;
mod prng;
mod psd;

pub use measured::{
    MeasuredProfile, ProfilePoints, BLEND_LENGTH, MAX_ABS_R, MAX_ABS_X, MAX_FILE_BYTES, MAX_OVERSHOOT, MAX_SLOPE,
};
pub use psd::{period as random_profile_period, Spectrum, MIN_PERIOD};

/// Largest table of the random profile, points: `rail.psd.length` is bounded by it.
const MAX_TABLE_POINTS: f64 = (1u64 << 20) as f64;

use super::defaults;
use super::limits::{MAX_DIP_DEPTH, MAX_FLAT_AXLE, MAX_JOINT_ANGLE, MAX_VEHICLES};
pub use super::limits::{MAX_WAVELENGTH, MAX_WHEEL_RADIUS, MIN_WAVELENGTH, MIN_WHEEL_RADIUS};
use super::validation::{finite, non_negative, number, positive, reject, within, ConfigError};
use super::vehicle::WHEELSETS;
use dip::CosineDip;
pub use flat::FlatKind;
use flat::WheelFlat;
use joint::DippedJoint;
use psd::RandomProfile;
use serde::{Deserialize, Serialize};
use std::ops::Add;

// variables.json's wheel.flat.axle max is the number of axles of the most vehicles.
const _: () = assert!(MAX_FLAT_AXLE == MAX_VEHICLES * WHEELSETS);

/// The random profile's largest and smallest λ_max / λ_min (its band, MIN_WAVELENGTH to
/// MAX_WAVELENGTH, is variables.json's): the table then has at most 2^20 points (24 MB), and
/// λ_max >= 1.25 λ_min keeps at least 16 components in the band. The XML's max of λ_min and min of
/// λ_max follow from them (checked in tests/model_description.rs).
pub const MAX_BAND_RATIO: f64 = 1000.0;
pub const MIN_BAND_RATIO: f64 = 1.25;
/// Steps per shortest irregularity: a step may move the train at most this fraction of the
/// shortest irregularity's length (a dip, the rounding of a joint's kinks, a flat, the shortest
/// wavelength of the random profile), or it would step over it.
pub const STEPS_PER_IRREGULARITY: f64 = 10.0;
/// Largest wheel-flat length as a fraction of the wheel radius, for both kinds: the depths
/// l_f²/(16 R_w) and l_f²/(8 R_w) are small-flat approximations; real flats are below 0.25 R_w
/// (about 100 mm). The depth is then at most R_w/64 (rounded) or R_w/32 (fresh), and the
/// divergence bounds scale with it (`Irregularity::largest`).
pub const MAX_FLAT_PER_RADIUS: f64 = 0.5;

/// Every irregularity parameter, with its FMU variable name. The default is a smooth rail and
/// round wheels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RailConfig {
    /// Cosine dip depth D, m (`rail.dip.depth`, 0 = none, negative = a hump).
    pub dip_depth: f64,
    /// Cosine dip length l_d, m (`rail.dip.length`).
    pub dip_length: f64,
    /// Cosine dip start x_d along the route, m (`rail.dip.x`).
    pub dip_x: f64,
    /// Dipped joint total angle α, rad (`rail.joint.angle`, 0 = none, negative = a peaked joint).
    pub joint_angle: f64,
    /// Joint position x_j along the route, m (`rail.joint.x`).
    pub joint_x: f64,
    /// Length of each of the joint's two ramps, m (`rail.joint.length`).
    pub joint_length: f64,
    /// Length over which each kink of the joint is rounded, m (`rail.joint.smoothing`).
    pub joint_smoothing: f64,
    /// Spectrum of the random profile (`rail.psd`, Integer code via [`Spectrum::from_code`]).
    pub psd: Spectrum,
    /// Seed of the random phases (`rail.psd.seed`); any value, its bits are the seed.
    pub psd_seed: i64,
    /// Shortest wavelength of the random profile, m (`rail.psd.lambda_min`).
    pub psd_lambda_min: f64,
    /// Longest wavelength of the random profile, m (`rail.psd.lambda_max`).
    pub psd_lambda_max: f64,
    /// Period after which the random profile repeats, m (`rail.psd.length`; 0 = automatic,
    /// max(4096 m, 64 λ_max), the period before the parameter existed).
    #[serde(default)]
    pub psd_length: f64,
    /// Path of a measured profile CSV file (`rail.profile`, "" = none).
    pub profile: String,
    /// Wheel flat length l_f, m (`wheel.flat.length`, 0 = none).
    pub flat_length: f64,
    /// Axle with the flat, 1-based in the train's axle order (`wheel.flat.axle`).
    pub flat_axle: usize,
    /// The flat's depth convention (`wheel.flat.kind`, Integer code); a state written before the
    /// parameter existed has the rounded flat, which was then the only one.
    #[serde(default)]
    pub flat_kind: FlatKind,
    /// Wheel radius R_w, m (`wheel.radius`).
    pub wheel_radius: f64,
}

impl Default for RailConfig {
    fn default() -> Self {
        Self {
            dip_depth: defaults::DIP_DEPTH,
            dip_length: defaults::DIP_LENGTH,
            dip_x: defaults::DIP_X,
            joint_angle: defaults::JOINT_ANGLE,
            joint_x: defaults::JOINT_X,
            joint_length: defaults::JOINT_LENGTH,
            joint_smoothing: defaults::JOINT_SMOOTHING,
            psd: Spectrum::default(),
            psd_seed: defaults::RAIL_PSD_SEED,
            psd_lambda_min: defaults::PSD_LAMBDA_MIN,
            psd_lambda_max: defaults::PSD_LAMBDA_MAX,
            psd_length: defaults::PSD_LENGTH,
            profile: defaults::RAIL_PROFILE.to_string(),
            flat_length: defaults::FLAT_LENGTH,
            flat_axle: defaults::FLAT_AXLE,
            flat_kind: FlatKind::default(),
            wheel_radius: defaults::WHEEL_RADIUS,
        }
    }
}

impl RailConfig {
    /// Checks every field (also those of sources that are off); the first bad one is reported.
    /// The profile file is checked by [`Irregularity::new`], which reads it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_dip()?;
        self.validate_joint()?;
        self.validate_band()?;
        self.validate_flat()
    }

    /// The cross-field check for a train of `axles` axles: a flat must be on one of them.
    pub fn check_flat_axle(&self, axles: usize) -> Result<(), ConfigError> {
        if self.flat_length > 0.0 && self.flat_axle > axles {
            return Err(reject(
                "wheel.flat.axle",
                self.flat_axle,
                &format!("an axle of the train, 1..={axles}"),
            ));
        }
        Ok(())
    }

    /// The shortest irregularity of the parameters that is on: its parameter's name and its
    /// length, m. A measured profile is counted once read ([`Irregularity::profile_wavelength`]).
    pub fn shortest(&self) -> Option<(&'static str, f64)> {
        [
            (self.dip_depth != 0.0).then_some(("rail.dip.length", self.dip_length)),
            (self.joint_angle != 0.0).then_some(("rail.joint.smoothing", self.joint_smoothing)),
            (self.psd != Spectrum::Off).then_some(("rail.psd.lambda_min", self.psd_lambda_min)),
            (self.flat_length > 0.0).then_some(("wheel.flat.length", self.flat_length)),
        ]
        .into_iter()
        .flatten()
        .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    fn validate_dip(&self) -> Result<(), ConfigError> {
        within("rail.dip.depth", self.dip_depth, MAX_DIP_DEPTH, "m")?;
        positive("rail.dip.length", self.dip_length)?;
        finite("rail.dip.x", self.dip_x)
    }

    fn validate_joint(&self) -> Result<(), ConfigError> {
        within("rail.joint.angle", self.joint_angle, MAX_JOINT_ANGLE, "rad")?;
        finite("rail.joint.x", self.joint_x)?;
        positive("rail.joint.length", self.joint_length)?;
        // The depth α ramp / 2 is bounded like the dip's.
        let longest = 2.0 * MAX_DIP_DEPTH / self.joint_angle.abs();
        if self.joint_length > longest {
            let expected = format!(
                "at most {} m for rail.joint.angle = {} rad, so that the joint's depth angle x length / 2 is at most {} m",
                number(longest),
                number(self.joint_angle),
                number(MAX_DIP_DEPTH)
            );
            return Err(reject("rail.joint.length", number(self.joint_length), &expected));
        }
        positive("rail.joint.smoothing", self.joint_smoothing)?;
        if self.joint_smoothing > self.joint_length {
            let expected = format!(
                "at most rail.joint.length = {} m, so the rounded kinks do not overlap",
                number(self.joint_length)
            );
            return Err(reject("rail.joint.smoothing", number(self.joint_smoothing), &expected));
        }
        Ok(())
    }

    fn validate_band(&self) -> Result<(), ConfigError> {
        let (lmin, lmax) = (self.psd_lambda_min, self.psd_lambda_max);
        if !(lmin.is_finite() && (MIN_WAVELENGTH..MAX_WAVELENGTH).contains(&lmin)) {
            let expected = format!(
                "a wavelength in [{}, {}) m",
                number(MIN_WAVELENGTH),
                number(MAX_WAVELENGTH)
            );
            return Err(reject("rail.psd.lambda_min", number(lmin), &expected));
        }
        let (low, high) = (MIN_BAND_RATIO * lmin, (MAX_BAND_RATIO * lmin).min(MAX_WAVELENGTH));
        if !(lmax.is_finite() && (low..=high).contains(&lmax)) {
            let expected = format!(
                "a wavelength in [{}, {}] m ({} to {} rail.psd.lambda_min, at most {} m)",
                number(low),
                number(high),
                number(MIN_BAND_RATIO),
                number(MAX_BAND_RATIO),
                number(MAX_WAVELENGTH)
            );
            return Err(reject("rail.psd.lambda_max", number(lmax), &expected));
        }
        let length = self.psd_length;
        let longest = MAX_TABLE_POINTS / psd::table_points(lmin, 1.0);
        if !(length == 0.0 || (length.is_finite() && (lmax..=longest).contains(&length))) {
            let expected = format!(
                "0 (automatic) or a length in [{}, {}] m (rail.psd.lambda_max to the 2^20-point table at rail.psd.lambda_min)",
                number(lmax),
                number(longest)
            );
            return Err(reject("rail.psd.length", number(length), &expected));
        }
        Ok(())
    }

    fn validate_flat(&self) -> Result<(), ConfigError> {
        let r = self.wheel_radius;
        if !(MIN_WHEEL_RADIUS..=MAX_WHEEL_RADIUS).contains(&r) {
            let expected = format!("a radius in [{MIN_WHEEL_RADIUS}, {MAX_WHEEL_RADIUS}] m");
            return Err(reject("wheel.radius", number(r), &expected));
        }
        non_negative("wheel.flat.length", self.flat_length)?;
        let longest = MAX_FLAT_PER_RADIUS * self.wheel_radius;
        if self.flat_length > longest {
            let expected = format!(
                "at most {} wheel.radius = {} m",
                number(MAX_FLAT_PER_RADIUS),
                number(longest)
            );
            return Err(reject("wheel.flat.length", number(self.flat_length), &expected));
        }
        let most = MAX_FLAT_AXLE;
        if !(1..=most).contains(&self.flat_axle) {
            return Err(reject(
                "wheel.flat.axle",
                self.flat_axle,
                &format!("1..={most} (1-based axle number)"),
            ));
        }
        Ok(())
    }
}

/// The irregularity and its first two x-derivatives at a point: r (m), r' (-), r'' (1/m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RailPoint {
    pub r: f64,
    pub r_x: f64,
    pub r_xx: f64,
}

impl RailPoint {
    pub fn scaled(self, k: f64) -> Self {
        Self {
            r: k * self.r,
            r_x: k * self.r_x,
            r_xx: k * self.r_xx,
        }
    }
}

impl Add for RailPoint {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            r: self.r + o.r,
            r_x: self.r_x + o.r_x,
            r_xx: self.r_xx + o.r_xx,
        }
    }
}

/// What a validated [`RailConfig`] builds: the sources that are on.
#[derive(Clone, Debug)]
pub struct Irregularity {
    dip: Option<CosineDip>,
    joint: Option<DippedJoint>,
    random: Option<RandomProfile>,
    measured: Option<MeasuredProfile>,
    flat: Option<WheelFlat>,
}

impl Irregularity {
    /// Validates `cfg`, sums the random profile's table and reads the profile file.
    pub fn new(cfg: &RailConfig) -> Result<Self, ConfigError> {
        Self::build(cfg, None)
    }

    /// As [`Irregularity::new`], with the measured profile's points taken from an FMU state
    /// instead of its file (a restore reads no file): `points` must be there if and only if
    /// `rail.profile` names a file.
    pub fn from_state(cfg: &RailConfig, points: Option<&ProfilePoints>) -> Result<Self, ConfigError> {
        if cfg.profile.is_empty() != points.is_none() {
            let expected = if cfg.profile.is_empty() {
                "a file name: the state holds a profile's points"
            } else {
                "no file: the state holds no profile's points for it"
            };
            return Err(reject("rail.profile", format!("\"{}\"", cfg.profile), expected));
        }
        Self::build(cfg, Some(points))
    }

    /// `points`: None to read the file, Some(points) to take them from a state.
    fn build(cfg: &RailConfig, points: Option<Option<&ProfilePoints>>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let dip = (cfg.dip_depth != 0.0).then_some(CosineDip {
            depth: cfg.dip_depth,
            length: cfg.dip_length,
            start: cfg.dip_x,
        });
        let joint = (cfg.joint_angle != 0.0).then_some(DippedJoint {
            angle: cfg.joint_angle,
            at: cfg.joint_x,
            ramp: cfg.joint_length,
            smoothing: cfg.joint_smoothing,
        });
        let random = (cfg.psd != Spectrum::Off).then(|| {
            let period = psd::period(cfg.psd_lambda_max, cfg.psd_length);
            RandomProfile::new(cfg.psd, cfg.psd_seed, cfg.psd_lambda_min, cfg.psd_lambda_max, period)
        });
        let measured = match points {
            _ if cfg.profile.is_empty() => None,
            None => Some(MeasuredProfile::read(&cfg.profile)?),
            Some(points) => Some(MeasuredProfile::from_state(
                &cfg.profile,
                points.expect("checked by from_state").clone(),
            )?),
        };
        let flat = (cfg.flat_length > 0.0)
            .then(|| WheelFlat::new(cfg.flat_axle - 1, cfg.flat_length, cfg.wheel_radius, cfg.flat_kind));
        Ok(Self {
            dip,
            joint,
            random,
            measured,
            flat,
        })
    }

    /// r, r', r'' of the rail at route position x (the sum of the rail's sources).
    pub fn at(&self, x: f64) -> RailPoint {
        let mut p = RailPoint::default();
        if let Some(s) = &self.dip {
            p = p + s.at(x);
        }
        if let Some(s) = &self.joint {
            p = p + s.at(x);
        }
        if let Some(s) = &self.random {
            p = p + s.at(x);
        }
        if let Some(s) = &self.measured {
            p = p + s.at(x);
        }
        p
    }

    /// What axle `axle` (0-based, the train's order) at route position x rolls on: the rail's
    /// irregularity plus the wheel flat if this axle has it.
    pub fn under_axle(&self, axle: usize, x: f64) -> RailPoint {
        match &self.flat {
            Some(f) if f.axle == axle => self.at(x) + f.at(x),
            Some(_) | None => self.at(x),
        }
    }

    /// The period after which the random profile repeats, m (None without one).
    pub fn random_period(&self) -> Option<f64> {
        self.random.as_ref().map(|r| r.period())
    }

    /// Points of the random profile's table (None without one): the measure of its construction's
    /// work (three FFTs of that many points) and memory.
    pub fn random_table_points(&self) -> Option<usize> {
        self.random.as_ref().map(|p| p.points())
    }

    /// The measured profile's shortest wavelength, m (None without one).
    pub fn profile_wavelength(&self) -> Option<f64> {
        self.measured.as_ref().map(|m| m.shortest_wavelength())
    }

    /// The measured profile's points (what an FMU state carries instead of the file).
    pub fn profile_points(&self) -> Option<&ProfilePoints> {
        self.measured.as_ref().map(|m| m.points())
    }

    /// A bound on |r| under any wheel, m: the sum of the sources' largest values.
    pub fn largest(&self) -> f64 {
        let dip = self.dip.as_ref().map_or(0.0, |d| d.depth.abs());
        let joint = self.joint.as_ref().map_or(0.0, |j| 0.5 * (j.angle * j.ramp).abs());
        let random = self.random.as_ref().map_or(0.0, |p| p.largest());
        let measured = self.measured.as_ref().map_or(0.0, |m| m.largest());
        let flat = self.flat.as_ref().map_or(0.0, |f| f.depth);
        dip + joint + random + measured + flat
    }

    /// True when no source is on (r = 0 everywhere, round wheels): callers may skip the work.
    pub fn is_flat(&self) -> bool {
        self.dip.is_none()
            && self.joint.is_none()
            && self.random.is_none()
            && self.measured.is_none()
            && self.flat.is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_valid_and_flat() {
        let irr = Irregularity::new(&RailConfig::default()).unwrap();
        assert!(irr.is_flat());
        assert_eq!(irr.under_axle(0, 12.3), RailPoint::default());
    }
}
