//! The wheel-rail contact law (model.md section 4): one concept, one enum, exhaustive matches.
//!
//! [`ContactModel`] is the parameter a user chooses; [`ContactLaw`] is a law the model can run,
//! built from it in one place ([`ContactLaw::new`]). Everything a law means lives here: its force,
//! whether a wheel is in contact, the mass it puts on the rail at rest, its energy, and (in
//! [`hertz`] and [`rigid`]) the blocks it adds to a Newmark step.
//!
//! Each step first fills a [`ContactSet`]: where every axle is, which axles are on the compliant
//! track, and which are in contact. Both solvers consume it. After the vehicles are eliminated,
//! the dynamic contact forces of a vehicle's four wheelsets are, in every law,
//!
//!   P = p_known - (T0 d + T1 d' + T2 d''),
//!
//! where d, d', d'' are the step's track increment under the wheels (N dq, N' dq, N'' dq; zero for
//! a wheel off the compliant section), p_known depends only on the predicted state, and the 4x4
//! blocks T0, T1, T2 depend on the step length and the train's motion. The track sees R = Q + P at
//! every axle: a moving low-rank term.

pub mod hertz;
pub mod rigid;

use super::newmark::Newmark;
use super::rail::{AtWheel, RailMotion};
use super::track::{Shape, Track};
use super::train::{Axle, Train, TrainMotion};
use super::validation::{number, positive, reject, ConfigError};
use super::vehicle::{VehicleMatrices, Vector10, WHEELSETS};
use hertz::HertzCoupling;
use nalgebra::{SMatrix, SVector};
use rigid::RigidCoupling;
use serde::{Deserialize, Serialize};

pub type Matrix4 = SMatrix<f64, WHEELSETS, WHEELSETS>;
pub type Vector4 = SVector<f64, WHEELSETS>;

/// The FMU's `contact` parameter (its codes are the FMU's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactModel {
    TwoWayHertz = 1,
    Rigid = 2,
    OneWayHertz = 3,
    NonlinearHertz = 4,
}

impl ContactModel {
    pub const ALL: [ContactModel; 4] = [Self::TwoWayHertz, Self::Rigid, Self::OneWayHertz, Self::NonlinearHertz];

    pub fn from_index(i: i64) -> Option<Self> {
        Self::ALL.into_iter().find(|m| *m as i64 == i)
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::TwoWayHertz => "two-way Hertz",
            Self::Rigid => "rigid",
            Self::OneWayHertz => "one-way Hertz",
            Self::NonlinearHertz => "nonlinear Hertz",
        }
    }
}

/// A contact law the model runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactLaw {
    /// P = kH (V - W - r): a linear spring that also carries tension, so a wheel never lifts off.
    TwoWayHertz { kh: f64 },
    /// V = W + r on the compliant section and V = r on rigid ground; P is the constraint force.
    Rigid,
}

impl ContactLaw {
    /// The law of a model with stiffness kH, or why it cannot run.
    pub fn new(model: ContactModel, kh: f64) -> Result<Self, ConfigError> {
        positive("kH", kh)?;
        match model {
            ContactModel::TwoWayHertz => Ok(Self::TwoWayHertz { kh }),
            ContactModel::Rigid => Ok(Self::Rigid),
            ContactModel::OneWayHertz | ContactModel::NonlinearHertz => Err(reject(
                "contact",
                format!("{} ({})", model as i32, model.name()),
                "1 (two-way Hertz) or 2 (rigid); the one-way and nonlinear laws are not implemented yet",
            )),
        }
    }

    /// Whether a wheel with this law touches the rail. Both laws hold every wheel to the rail
    /// (the two-way spring carries tension, the constraint is two-sided).
    pub fn in_contact(self) -> bool {
        match self {
            Self::TwoWayHertz { .. } | Self::Rigid => true,
        }
    }

    /// Mass that moves with the rail under a wheel: the wheelset's when it is held to the rail.
    pub fn mass_on_rail(self, wheelset_mass: f64) -> f64 {
        match self {
            Self::TwoWayHertz { .. } => 0.0,
            Self::Rigid => wheelset_mass,
        }
    }

    /// Elastic energy stored in the contact of a wheel at V over the rail at W.
    pub fn energy(self, v: f64, w: f64) -> f64 {
        match self {
            Self::TwoWayHertz { kh } => 0.5 * kh * (v - w) * (v - w),
            Self::Rigid => 0.0,
        }
    }

    /// The law prepared for one step length (everything that does not depend on the train's motion).
    pub fn coupling(self, mats: &VehicleMatrices, nm: &Newmark) -> Result<Coupling, SingularVehicle> {
        match self {
            Self::TwoWayHertz { kh } => HertzCoupling::new(kh, mats, nm).map(Coupling::Hertz),
            Self::Rigid => RigidCoupling::new(mats, nm).map(Coupling::Rigid),
        }
    }

    /// The longest internal step the law is stable with at this speed (None: no limit).
    pub fn max_stable_dt(self, speed: f64) -> Option<f64> {
        match self {
            Self::TwoWayHertz { .. } => None,
            Self::Rigid => rigid::max_stable_dt(speed),
        }
    }

    pub fn describe(self) -> String {
        match self {
            Self::TwoWayHertz { kh } => format!("two-way Hertz, kH = {} N/m", number(kh)),
            Self::Rigid => "rigid".into(),
        }
    }
}

/// One axle during one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxleContact {
    pub axle: Axle,
    /// s_j at the end of the step, m.
    pub position: f64,
    /// Shape functions under the wheel; None on rigid ground (off the compliant section).
    pub shape: Option<Shape>,
    pub in_contact: bool,
}

/// Every axle's contact for one step, in train order, and the on-track ones in track order.
#[derive(Clone, Debug)]
pub struct ContactSet {
    pub law: ContactLaw,
    /// The train's motion at the end of the step (the rail kinematics depend on it).
    pub motion: TrainMotion,
    pub axles: Vec<AxleContact>,
    /// The axles on the compliant track with their shapes, in train order (so in track order).
    pub on_track: Vec<(Axle, Shape)>,
}

impl ContactSet {
    pub fn new(law: ContactLaw, axles: usize) -> Self {
        Self { law, motion: TrainMotion::default(), axles: vec![AxleContact::default(); axles], on_track: Vec::with_capacity(axles) }
    }

    /// The set for a train whose motion at the end of the step is `motion`.
    pub fn update(&mut self, track: &Track, train: &Train, motion: &TrainMotion) {
        self.motion = *motion;
        self.on_track.clear();
        for (j, contact) in self.axles.iter_mut().enumerate() {
            let position = train.axle_position(j, motion.x_front);
            let shape = track.shape_at(position);
            let axle = Axle::new(j);
            *contact = AxleContact { axle, position, shape, in_contact: self.law.in_contact() };
            if let Some(s) = shape {
                self.on_track.push((axle, s));
            }
        }
    }

    /// The on-track axles with their shapes, in track order.
    pub fn on_track(&self) -> impl Iterator<Item = (Axle, Shape)> + '_ {
        self.on_track.iter().copied()
    }
}

/// What the rail does under the four wheelsets of one vehicle during a step.
#[derive(Clone, Copy, Debug, Default)]
pub struct RailUnderWheels {
    pub on_track: [bool; WHEELSETS],
    /// The rail under the wheels from the predicted track state (q*, q̇*, q̈* = 0).
    pub predicted: [RailMotion; WHEELSETS],
    /// The step's track increment under the wheels.
    pub increment: [AtWheel; WHEELSETS],
}

impl RailUnderWheels {
    pub fn w(&self) -> Vector4 {
        Vector4::from_fn(|j, _| self.predicted[j].w)
    }
    pub fn w_t(&self) -> Vector4 {
        Vector4::from_fn(|j, _| self.predicted[j].w_t)
    }
    pub fn w_tt(&self) -> Vector4 {
        Vector4::from_fn(|j, _| self.predicted[j].w_tt)
    }
    pub fn d(&self) -> Vector4 {
        Vector4::from_fn(|j, _| self.increment[j].value)
    }
}

/// One vehicle at the start of a step: its predictors, its increment with the rail held at
/// its prediction (the part of the solution that does not depend on the track), and p_known.
#[derive(Clone, Copy, Debug, Default)]
pub struct VehiclePrediction {
    pub x: Vector10,
    pub v: Vector10,
    pub free: Vector10,
    pub p_known: Vector4,
}

/// One vehicle's new state and its contact forces.
#[derive(Clone, Copy, Debug, Default)]
pub struct VehicleStep {
    pub x: Vector10,
    pub xd: Vector10,
    pub xdd: Vector10,
    pub p: Vector4,
}

/// A contact law prepared for one step length.
#[derive(Clone, Debug)]
pub enum Coupling {
    Hertz(HertzCoupling),
    Rigid(RigidCoupling),
}

/// The step could not be prepared: a vehicle matrix is singular for these data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularVehicle;

impl Coupling {
    /// [T0, T1, T2]: P = p_known - (T0 u + T1 u' + T2 u''), for the train's motion in this step.
    pub fn blocks(&self, nm: &Newmark, motion: &TrainMotion) -> [Matrix4; 3] {
        match self {
            Coupling::Hertz(c) => c.blocks(),
            Coupling::Rigid(c) => c.blocks(nm, motion),
        }
    }

    /// The vehicle's prediction and p_known, from its predictors (x*, ẋ*) and the predicted rail.
    pub fn predict(&self, x: Vector10, v: Vector10, rail: &RailUnderWheels) -> VehiclePrediction {
        match self {
            Coupling::Hertz(c) => c.predict(x, v, rail),
            Coupling::Rigid(c) => c.predict(x, v, rail),
        }
    }

    /// The vehicle at the end of the step, once the track increment under it is known.
    pub fn recover(&self, nm: &Newmark, motion: &TrainMotion, pred: &VehiclePrediction, rail: &RailUnderWheels) -> VehicleStep {
        match self {
            Coupling::Hertz(c) => c.recover(nm, pred, rail),
            Coupling::Rigid(c) => c.recover(nm, motion, pred, rail),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_code_round_trips_and_only_the_paper_laws_run() {
        for m in ContactModel::ALL {
            assert_eq!(ContactModel::from_index(m as i64), Some(m));
        }
        assert_eq!(ContactModel::from_index(0), None);
        assert_eq!(ContactLaw::new(ContactModel::TwoWayHertz, 1.4e8), Ok(ContactLaw::TwoWayHertz { kh: 1.4e8 }));
        assert_eq!(ContactLaw::new(ContactModel::Rigid, 1.4e8), Ok(ContactLaw::Rigid));
        let e = ContactLaw::new(ContactModel::OneWayHertz, 1.4e8).unwrap_err();
        assert_eq!(e.field, "contact");
        assert!(e.to_string().contains("not implemented"), "{e}");
        assert_eq!(ContactLaw::new(ContactModel::TwoWayHertz, -1.0).unwrap_err().field, "kH");
    }

    #[test]
    fn a_spring_stores_half_k_delta_squared_and_a_constraint_nothing() {
        assert_eq!(ContactLaw::TwoWayHertz { kh: 2.0 }.energy(3.0, 1.0), 4.0);
        assert_eq!(ContactLaw::Rigid.energy(3.0, 1.0), 0.0);
        assert_eq!(ContactLaw::Rigid.mass_on_rail(1780.0), 1780.0);
        assert_eq!(ContactLaw::TwoWayHertz { kh: 2.0 }.mass_on_rail(1780.0), 0.0);
    }
}
