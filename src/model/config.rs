//! Every model input with its default (model.md sections 2-5) and its validation.
//!
//! A `Config` that passed [`Config::validate`] builds a [`crate::model::Simulation`];
//! nothing downstream re-checks these invariants.

use super::contact::{rigid, ContactLaw, ContactModel};
use super::defaults;
use super::irregularity::{RailConfig, STEPS_PER_IRREGULARITY};
use super::refinement::Refinement;
use super::settings::SolverSettings;
use super::validation::{finite, in_range, number, reject, ConfigError};
use serde::{Deserialize, Serialize};

pub use super::limits::{MAX_ELEMENTS, MAX_PROBES, MAX_TRACK_LENGTH, MAX_VEHICLES};
pub use super::track::{SleeperConfig, Support, TrackConfig, TrackEnds, TrackExtent};
pub use super::vehicle::VehicleConfig;

/// The lowest bending frequency of a flexible car body, Hz (0 is the rigid body).
pub const MIN_BENDING_F: f64 = 1.0;

/// The whole model input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Train speed v, m/s.
    pub speed: f64,
    pub contact: ContactModel,
    /// Linear Hertz stiffness kH, N/m.
    pub kh: f64,
    /// Nonlinear Hertz constant C_H per wheelset, N/m^1.5 (contact = nonlinear Hertz).
    pub ch: f64,
    /// Number of vehicles N_v (0 = bare track).
    pub vehicles: usize,
    /// Train front position at t = 0, m.
    pub x0: f64,
    pub track: TrackConfig,
    pub vehicle: VehicleConfig,
    /// Rail irregularity along the route and the wheel flat (all off by default).
    pub rail: RailConfig,
    pub solver: SolverSettings,
    /// The track probes: how many are read and where.
    pub probes: Probes,
    /// Gravity g, m/s^2 (static axle load Q = g (Mc/4 + Mt/2 + Mw)).
    pub gravity: f64,
    /// Constant extra forces moving with the train (no vehicle): (distance behind the front, N).
    /// Used for the moving-load oracles; empty for a train.
    pub moving_forces: Vec<(f64, f64)>,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            speed: defaults::SPEED,
            contact: ContactModel::default(),
            kh: defaults::KH,
            ch: defaults::CH,
            vehicles: defaults::VEHICLES,
            x0: defaults::X0,
            track: TrackConfig::default(),
            vehicle: VehicleConfig::default(),
            rail: RailConfig::default(),
            solver: SolverSettings::default(),
            probes: Probes::default(),
            gravity: defaults::GRAVITY,
            moving_forces: Vec::new(),
        }
    }
}

/// The track probes (`probes`, `probe[i].x`): the first `count` of the MAX_PROBES positions are
/// read; the outputs of the others are 0 and their positions are not used (nor checked).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probes {
    /// How many probes are read, 1..=MAX_PROBES.
    pub count: usize,
    /// Route positions of probes 1..=MAX_PROBES, m.
    pub x: [f64; MAX_PROBES],
}

impl Default for Probes {
    fn default() -> Self {
        Self {
            count: defaults::PROBES,
            x: defaults::PROBE_X,
        }
    }
}

impl Probes {
    /// `positions.len()` probes (at most MAX_PROBES) read at `positions` (the others at their
    /// defaults).
    pub fn at(positions: &[f64]) -> Self {
        let mut probes = Self {
            count: positions.len(),
            ..Self::default()
        };
        probes.x[..positions.len()].copy_from_slice(positions);
        probes
    }

    /// The positions of the probes read.
    pub fn read(&self) -> &[f64] {
        &self.x[..self.count.min(MAX_PROBES)]
    }
}

impl Config {
    /// Checks every field; the first bad one is reported.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_range("speed", self.speed)?;
        let law = self.contact_law()?;
        if self.vehicles > MAX_VEHICLES {
            return Err(reject("vehicles", self.vehicles, &format!("0..={MAX_VEHICLES}")));
        }
        in_range("train.x0", self.x0)?;
        self.validate_track()?;
        self.validate_vehicle()?;
        self.rail.validate()?;
        self.rail.check_flat_axle(self.vehicles * super::vehicle::WHEELSETS)?;
        self.solver.validate()?;
        self.validate_stability(law)?;
        self.validate_resolution()?;
        in_range("g", self.gravity)?;
        if !(1..=MAX_PROBES).contains(&self.probes.count) {
            return Err(reject("probes", self.probes.count, &format!("1..={MAX_PROBES}")));
        }
        for (i, &x) in self.probes.read().iter().enumerate() {
            let field = format!("probe[{}].x", i + 1);
            finite(&field, x)?;
            // On the endless track a probe is any route position (outside the window it reads 0).
            if self.track.extent == TrackExtent::Section && !(0.0..=self.track.length).contains(&x) {
                return Err(reject(
                    &field,
                    number(x),
                    &format!("a position on the track, 0..={}", number(self.track.length)),
                ));
            }
        }
        for (i, &(d, p)) in self.moving_forces.iter().enumerate() {
            finite(&format!("moving_forces[{i}].distance"), d)?;
            finite(&format!("moving_forces[{i}].force"), p)?;
        }
        Ok(())
    }

    /// The contact law these parameters choose, or why it cannot run.
    pub fn contact_law(&self) -> Result<ContactLaw, ConfigError> {
        ContactLaw::new(self.contact, self.kh, self.ch, self.axle_load())
    }

    fn validate_stability(&self, law: ContactLaw) -> Result<(), ConfigError> {
        match law.max_stable_dt(self.speed) {
            Some(limit) if self.solver.dt > limit => Err(reject(
                "solver.dt",
                number(self.solver.dt),
                &format!(
                    "at most {} s for {} contact at speed = {} m/s, its measured stable range ({}; docs/fmu.md)",
                    number(limit),
                    law.describe(),
                    number(self.speed),
                    rigid::stable_dt_rule()
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The internal step follows the train (model.md 5): at the initial speed some dt / 2^k, k at
    /// most `solver.max_refinement`, must move the train at most 1/STEPS_PER_IRREGULARITY of the
    /// shortest irregularity (only an irregularity far below any physical length fails this).
    fn validate_resolution(&self) -> Result<(), ConfigError> {
        self.check_resolution(&self.refinement())
    }

    /// Whether `refinement` resolves its shortest irregularity at the initial speed (with a
    /// measured profile, System::new checks again once the profile is read).
    pub fn check_resolution(&self, refinement: &Refinement) -> Result<(), ConfigError> {
        let Some((field, length)) = refinement.shortest else {
            return Ok(());
        };
        if refinement.needed(self.speed).is_some() {
            return Ok(());
        }
        let finest = refinement.step(refinement.max);
        let shown = if field == "rail.profile" {
            format!("\"{}\" (shortest wavelength {} m)", self.rail.profile, number(length))
        } else {
            number(length)
        };
        Err(reject(
            field,
            shown,
            &format!(
                "at least {} m at speed = {} m/s, so that the finest internal step, solver.dt / 2^{} = {} s, moves the train at most 1/{STEPS_PER_IRREGULARITY} of it",
                number(STEPS_PER_IRREGULARITY * self.speed * finest),
                number(self.speed),
                refinement.max,
                number(finest)
            ),
        ))
    }

    fn validate_track(&self) -> Result<(), ConfigError> {
        let t = &self.track;
        in_range("track.length", t.length)?;
        if t.elements < 2 || t.elements > MAX_ELEMENTS {
            return Err(reject("track.elements", t.elements, &format!("2..={MAX_ELEMENTS}")));
        }
        in_range("track.EI", t.ei)?;
        in_range("track.m", t.mass)?;
        // Checked whatever the support, as every other parameter is: the discrete supports have
        // no Winkler layer and do not use k and c, but a value out of range is still a mistake.
        in_range("track.k", t.k)?;
        in_range("track.c", t.c)?;
        in_range("track.mu", t.mu)?;
        // Checked whatever the rail, as the sleepers' data are whatever the support.
        in_range("track.rail.kGA", t.rail_shear)?;
        in_range("track.rail.rhoI", t.rail_rotary_inertia)?;
        // The window's own checks (at least one period, within the element limit) need the
        // period and the train: System::new makes them.
        in_range("track.window.margin", t.window_margin)?;
        let section = match t.extent {
            TrackExtent::Section => Some(t.length),
            TrackExtent::Endless => None,
        };
        t.sleepers.validate(t.support, section, MAX_ELEMENTS)?;
        Ok(())
    }

    fn validate_vehicle(&self) -> Result<(), ConfigError> {
        let v = &self.vehicle;
        // Masses, stiffnesses and lengths within their physical ranges (variables.json).
        for (name, x) in [
            ("vehicle.Mc", v.mc),
            ("vehicle.Jc", v.jc),
            ("vehicle.Mt", v.mt),
            ("vehicle.Jt", v.jt),
            ("vehicle.Mw", v.mw),
            ("vehicle.k1", v.k1),
            ("vehicle.k2", v.k2),
        ] {
            in_range(name, x)?;
        }
        for (name, x) in [("vehicle.a", v.a), ("vehicle.b", v.b), ("vehicle.length", v.length)] {
            in_range(name, x)?;
        }
        in_range("vehicle.c1", v.c1)?;
        in_range("vehicle.c2", v.c2)?;
        in_range("vehicle.body.bending.f", v.bending_f)?;
        in_range("vehicle.body.bending.zeta", v.bending_zeta)?;
        // Below the rigid body's own modes (about 1 Hz) a "first bending mode" is no car body's,
        // and as f_b goes to 0 the body becomes a mechanism on its two bogies.
        if v.bending_f > 0.0 && v.bending_f < MIN_BENDING_F {
            return Err(reject(
                "vehicle.body.bending.f",
                number(v.bending_f),
                &format!(
                    "0 (a rigid body) or {}..={} Hz",
                    number(MIN_BENDING_F),
                    number(super::limits::range("vehicle.body.bending.f").map_or(f64::MAX, |r| r.1))
                ),
            ));
        }
        if v.b >= v.a {
            return Err(reject(
                "vehicle.b",
                number(v.b),
                &format!("less than vehicle.a = {}", number(v.a)),
            ));
        }
        if v.a + v.b > v.length / 2.0 {
            return Err(reject(
                "vehicle.a",
                number(v.a),
                &format!(
                    "a + b <= vehicle.length / 2 = {} so the axles lie within the vehicle",
                    number(v.length / 2.0)
                ),
            ));
        }
        Ok(())
    }

    /// How the internal step follows the train (model.md 5): solver.dt, the shortest irregularity
    /// and the solver's knobs.
    pub fn refinement(&self) -> Refinement {
        let s = &self.solver;
        Refinement::new(s.dt, &self.rail, s.refinement_hysteresis, s.max_refinement)
    }

    /// Static load per axle Q = g (Mc/4 + Mt/2 + Mw), N.
    pub fn axle_load(&self) -> f64 {
        let v = &self.vehicle;
        self.gravity * (v.mc / 4.0 + v.mt / 2.0 + v.mw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_hertz_constant_follows_the_model_md_formula() {
        let g = 4.57 * 0.43_f64.powf(-0.149) * 1e-8;
        let ch = 2.0 / g.powf(1.5);
        assert!((ch / defaults::CH - 1.0).abs() < 1e-3, "C_H = {ch:e}");
    }

    #[test]
    fn defaults_are_valid_and_axle_load_matches_model_md() {
        let c = Config::default();
        c.validate().unwrap();
        assert!((c.axle_load() - 134.8e3).abs() < 0.1e3, "Q = {}", c.axle_load());
    }

    #[test]
    fn errors_name_field_and_value() {
        let mut c = Config::default();
        c.vehicle.mw = -1.0;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "vehicle.Mw");
        assert!(e.to_string().contains("-1"), "{e}");
        let mut c = Config::default();
        c.track.elements = 1;
        assert_eq!(c.validate().unwrap_err().field, "track.elements");
        let mut c = Config::default();
        c.solver.dt = f64::NAN;
        assert_eq!(c.validate().unwrap_err().field, "solver.dt");
        let mut c = Config::default();
        c.probes.x[2] = 150.0;
        assert_eq!(c.validate().unwrap_err().field, "probe[3].x");
        c.probes.count = 2;
        c.validate().expect("a probe beyond `probes` is not checked");
        c.probes.count = MAX_PROBES + 1;
        assert_eq!(c.validate().unwrap_err().field, "probes");
        c.probes.count = 0;
        assert_eq!(c.validate().unwrap_err().field, "probes");
        let c = Config {
            speed: -1.0,
            ..Config::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "speed");
        let c = Config {
            gravity: 0.0,
            ..Config::default()
        };
        assert_eq!(
            c.validate().unwrap_err().field,
            "g",
            "fields carry the FMU's variable names"
        );
        let mut c = Config {
            contact: ContactModel::NonlinearHertz,
            ..Config::default()
        };
        c.ch = -1.0;
        assert_eq!(c.validate().unwrap_err().field, "CH");
        let mut c = Config {
            contact: ContactModel::Rigid,
            speed: 200.0,
            ..Config::default()
        };
        c.solver.dt = 5e-3;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "solver.dt");
        assert!(e.expected.contains("0.0002 s for rigid contact"), "{e}");
        c.solver.dt = 2e-4;
        c.validate().expect("the limit itself is accepted");
        c.speed = 0.0;
        c.solver.dt = 0.1;
        c.validate().expect("a standing train has no limit");
        let mut c = Config::default();
        c.vehicle.bending_f = 0.5;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "vehicle.body.bending.f", "{e}");
        assert!(e.expected.contains("0 (a rigid body) or 1..=100 Hz"), "{e}");
        c.vehicle.bending_f = 1.0;
        c.validate().expect("the lowest bending frequency is accepted");
        let mut c = Config::default();
        c.track.length = 1e308;
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "track.length", "{e}");
        assert!(e.to_string().contains("1e308") && e.to_string().len() < 120, "{e}");
    }
}
