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

use super::irregularity::Irregularity;
use super::numerics::newmark::Newmark;
use super::rail::{AtWheel, RailMotion};
use super::track::{Shape, Track};
use super::train::{Axle, Train, TrainMotion};
use super::validation::{in_range, number, ConfigError};
use super::vehicle::{VehicleMatrices, VehicleVector, WHEELSETS};
use hertz::SpringCoupling;
use nalgebra::{SMatrix, SVector};
use rigid::RigidCoupling;
use serde::{Deserialize, Serialize};

pub type Matrix4 = SMatrix<f64, WHEELSETS, WHEELSETS>;
pub type Vector4 = SVector<f64, WHEELSETS>;

/// The law a user chooses: the FMU's `contact` parameter (its codes and `Default`, the start,
/// are the seam's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactModel {
    TwoWayHertz,
    Rigid,
    OneWayHertz,
    NonlinearHertz,
}

impl ContactModel {
    pub const ALL: [ContactModel; 4] = [Self::TwoWayHertz, Self::Rigid, Self::OneWayHertz, Self::NonlinearHertz];

    pub fn name(self) -> &'static str {
        match self {
            Self::TwoWayHertz => "two-way Hertz",
            Self::Rigid => "rigid",
            Self::OneWayHertz => "one-way Hertz",
            Self::NonlinearHertz => "nonlinear Hertz",
        }
    }
}

/// A contact law the model runs. δ = V - W - r is the compression of the contact beyond its
/// static value (V the wheelset, W the rail, r the irregularity, all positive down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactLaw {
    /// P = kH δ: a linear spring that also carries tension, so a wheel never lifts off.
    TwoWayHertz { kh: f64 },
    /// V = W + r on the compliant section and V = r on rigid ground; P is the constraint force.
    Rigid,
    /// R = max(0, Q + kH δ): a linear spring that carries no tension; the wheel lifts off when R
    /// would be negative and then flies (P = -Q) until it lands.
    OneWayHertz { kh: f64 },
    /// R = C_H max(0, δ0 + δ)^(3/2) with δ0 = (Q / C_H)^(2/3): Hertz's law, one-way. δ0 is
    /// computed once, for the axle load Q the law is built for (its methods' q): the solvers ask
    /// the law of every wheel in every iteration, and a cube root each time was 7 % of a step.
    NonlinearHertz { ch: f64, d0: f64 },
}

/// A spring law linearised at one wheel for one iteration of a step: P = offset + stiffness δ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spring {
    pub stiffness: f64,
    pub offset: f64,
}

impl ContactLaw {
    /// The law of a model with linear stiffness kH and Hertz constant C_H under the axle load Q,
    /// or why it cannot run.
    pub fn new(model: ContactModel, kh: f64, ch: f64, q: f64) -> Result<Self, ConfigError> {
        in_range("kH", kh)?;
        in_range("CH", ch)?;
        Ok(match model {
            ContactModel::TwoWayHertz => Self::TwoWayHertz { kh },
            ContactModel::Rigid => Self::Rigid,
            ContactModel::OneWayHertz => Self::OneWayHertz { kh },
            ContactModel::NonlinearHertz => Self::NonlinearHertz {
                ch,
                d0: static_compression(ch, q),
            },
        })
    }

    /// Whether the law holds the wheels to the rail (a constraint) instead of acting as a spring.
    pub fn is_constraint(self) -> bool {
        match self {
            Self::Rigid => true,
            Self::TwoWayHertz { .. } | Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => false,
        }
    }

    /// Whether a step must iterate the law: its linearisation depends on the solution (which wheels
    /// touch, Hertz's tangent). The two-way spring and the constraint are linear.
    pub fn iterates(self) -> bool {
        match self {
            Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => true,
            Self::TwoWayHertz { .. } | Self::Rigid => false,
        }
    }

    /// Whether a wheel may lift off the rail under this law (it carries no tension).
    pub fn lifts_off(self) -> bool {
        match self {
            Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => true,
            Self::TwoWayHertz { .. } | Self::Rigid => false,
        }
    }

    /// The dynamic contact force P = R - Q at compression δ under an axle load Q.
    #[inline]
    pub fn force(self, delta: f64, q: f64) -> f64 {
        match self {
            Self::TwoWayHertz { kh } => kh * delta,
            Self::OneWayHertz { kh } => (q + kh * delta).max(0.0) - q,
            Self::NonlinearHertz { ch, d0 } => {
                // x^(3/2) as x sqrt(x): this runs for every wheel in every iteration.
                let squeeze = (d0 + delta).max(0.0);
                ch * squeeze * squeeze.sqrt() - q
            }
            Self::Rigid => 0.0,
        }
    }

    /// Whether a wheel at compression δ touches the rail.
    #[inline]
    pub fn touches(self, delta: f64, q: f64) -> bool {
        match self {
            Self::TwoWayHertz { .. } | Self::Rigid => true,
            Self::OneWayHertz { kh } => q + kh * delta > 0.0,
            Self::NonlinearHertz { d0, .. } => d0 + delta > 0.0,
        }
    }

    /// [`Self::touches`] and [`Self::force`] at once, the same values, for the solvers' iteration,
    /// which asks both of every wheel.
    #[inline]
    pub fn touches_and_force(self, delta: f64, q: f64) -> (bool, f64) {
        match self {
            Self::NonlinearHertz { ch, d0 } => {
                let squeeze = d0 + delta;
                let held = squeeze.max(0.0);
                (squeeze > 0.0, ch * held * held.sqrt() - q)
            }
            Self::TwoWayHertz { .. } | Self::OneWayHertz { .. } | Self::Rigid => {
                (self.touches(delta, q), self.force(delta, q))
            }
        }
    }

    /// The law linearised at compression δ̂ (Newton's tangent; the active branch for the
    /// piecewise-linear laws).
    #[inline]
    pub fn spring(self, delta: f64, q: f64) -> Spring {
        self.touches_and_spring(delta, q).1
    }

    /// [`Self::touches`] and [`Self::spring`] at once, for the solvers' linearisation of every
    /// wheel at the start of a step.
    #[inline]
    pub fn touches_and_spring(self, delta: f64, q: f64) -> (bool, Spring) {
        let free = Spring {
            stiffness: 0.0,
            offset: -q,
        };
        match self {
            Self::TwoWayHertz { kh } => (
                true,
                Spring {
                    stiffness: kh,
                    offset: 0.0,
                },
            ),
            Self::OneWayHertz { kh } if self.touches(delta, q) => (
                true,
                Spring {
                    stiffness: kh,
                    offset: 0.0,
                },
            ),
            Self::NonlinearHertz { ch, d0 } => {
                let squeeze = d0 + delta;
                if squeeze > 0.0 {
                    let root = squeeze.sqrt();
                    let stiffness = 1.5 * ch * root;
                    // The force as Self::force computes it, ch x sqrt(x) - q.
                    let force = ch * squeeze * root - q;
                    let offset = force - stiffness * delta;
                    (true, Spring { stiffness, offset })
                } else {
                    (false, free)
                }
            }
            Self::OneWayHertz { .. } => (false, free),
            Self::Rigid => (true, Spring::default()),
        }
    }

    /// The compression δ at which the law carries the dynamic force P (the inverse of
    /// [`Self::force`] on its contact branch): where a wheel sits in a static equilibrium in which
    /// the actuators move its load to Q + P (model.md 2d). δ = 0 for P = 0 exactly, in every law.
    /// A one-way law carries no R = Q + P < 0: such a wheel sits at the point of lift-off. The
    /// constraint has no compression.
    pub fn compression_carrying(self, p: f64, q: f64) -> f64 {
        match self {
            Self::TwoWayHertz { kh } => p / kh,
            Self::OneWayHertz { kh } => p.max(-q) / kh,
            Self::NonlinearHertz { ch, d0 } => static_compression(ch, (q + p).max(0.0)) - d0,
            Self::Rigid => 0.0,
        }
    }

    /// Mass that moves with the rail under a wheel: the wheelset's when it is held to the rail.
    pub fn mass_on_rail(self, wheelset_mass: f64) -> f64 {
        match self {
            Self::Rigid => wheelset_mass,
            Self::TwoWayHertz { .. } | Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => 0.0,
        }
    }

    /// Energy stored in the contact at compression δ beyond the static state: ∫₀^δ P dδ.
    pub fn energy(self, delta: f64, q: f64) -> f64 {
        match self {
            Self::TwoWayHertz { kh } => 0.5 * kh * delta * delta,
            Self::OneWayHertz { kh } => {
                let lift = -q / kh;
                if delta > lift {
                    0.5 * kh * delta * delta
                } else {
                    0.5 * kh * lift * lift - q * (delta - lift)
                }
            }
            Self::NonlinearHertz { ch, d0 } => {
                let stored = |d: f64| 0.4 * ch * (d0 + d).max(0.0).powf(2.5) - q * d;
                stored(delta.max(-d0)) - 0.4 * ch * d0.powf(2.5) - q * (delta - delta.max(-d0))
            }
            Self::Rigid => 0.0,
        }
    }

    /// The longest internal step the law is stable with at this speed (None: no limit).
    pub fn max_stable_dt(self, speed: f64) -> Option<f64> {
        match self {
            Self::TwoWayHertz { .. } | Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => None,
            Self::Rigid => rigid::max_stable_dt(speed),
        }
    }

    /// The law prepared for one step length (everything that does not depend on the train's motion
    /// or on the wheels' linearisation).
    pub fn coupling(self, mats: &VehicleMatrices, nm: &Newmark, vehicles: usize) -> Result<Coupling, SingularVehicle> {
        if self.is_constraint() {
            RigidCoupling::new(mats, nm).map(Coupling::Rigid)
        } else {
            SpringCoupling::new(mats, nm, vehicles).map(Coupling::Springs)
        }
    }

    pub fn describe(self) -> String {
        match self {
            Self::TwoWayHertz { kh } => format!("two-way Hertz, kH = {} N/m", number(kh)),
            Self::Rigid => "rigid".into(),
            Self::OneWayHertz { kh } => format!("one-way Hertz, kH = {} N/m", number(kh)),
            Self::NonlinearHertz { ch, .. } => format!("nonlinear Hertz, CH = {} N/m^1.5", number(ch)),
        }
    }
}

/// A law as a wheel on the compliant rail feels it: through the rail element's own flexibility f
/// under the wheel in series (model.md 2f; the Timoshenko element's shear flexibility with its
/// nodes held, [`Shape::shear_flexibility`]).
/// The rail under the wheel is N q + f R, so the compression δ = V - N q - r that the solvers
/// compute from the nodes is the law's own δ_c plus f R, R = Q + P(δ_c). With f = 0 (the
/// Euler-Bernoulli rail, rigid ground, the constraint) every method is the law's own, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InSeries {
    pub law: ContactLaw,
    /// f, m/N.
    pub flexibility: f64,
}

impl InSeries {
    /// The law's own compression δ_c at nodal compression δ: the root of δ_c + f R(δ_c) = δ.
    /// A wheel off the rail (R = 0) has δ_c = δ, so contact and lift-off fall where the law's own do.
    #[inline]
    pub fn compression(self, delta: f64, q: f64) -> f64 {
        if self.flexibility == 0.0 || !self.law.touches(delta, q) {
            return delta;
        }
        self.compression_through_flexibility(delta, q)
    }

    /// [`Self::compression`] of a wheel in contact through a flexibility f > 0; kept out of line so
    /// that the Euler-Bernoulli rail's path (f = 0) stays the law's own call. By reference: with
    /// `self` by value its callers copied the series law through the stack, a 16-byte load over
    /// two 8-byte stores, which the store cannot forward (in every wheel's relinearisation: the
    /// paper's nonlinear step 14.0-14.5 -> 12.3-13.2 us).
    #[inline(never)]
    fn compression_through_flexibility(&self, delta: f64, q: f64) -> f64 {
        let f = self.flexibility;
        match self.law {
            ContactLaw::TwoWayHertz { kh } | ContactLaw::OneWayHertz { kh } => (delta - f * q) / (1.0 + kh * f),
            ContactLaw::NonlinearHertz { ch, d0 } => {
                // The squeeze x = δ0 + δ_c solves x + f C_H x^(3/2) = δ0 + δ: increasing and convex
                // in x, so Newton from x = δ0 + δ (where the left side is too large) falls
                // monotonically to the root.
                let target = d0 + delta;
                let mut x = target;
                for _ in 0..SERIES_NEWTON_ITERATIONS {
                    let root = x.sqrt();
                    let step = (x + f * ch * x * root - target) / (1.0 + 1.5 * f * ch * root);
                    x -= step;
                    if step <= SERIES_TOLERANCE * x {
                        break;
                    }
                }
                x - d0
            }
            ContactLaw::Rigid => delta,
        }
    }

    /// The dynamic force P at nodal compression δ.
    #[inline]
    pub fn force(self, delta: f64, q: f64) -> f64 {
        if self.flexibility == 0.0 {
            return self.law.force(delta, q);
        }
        self.law.force(self.compression(delta, q), q)
    }

    /// Whether a wheel at nodal compression δ touches the rail (where the law's own compression does).
    #[inline]
    pub fn touches(self, delta: f64, q: f64) -> bool {
        self.law.touches(delta, q)
    }

    /// [`Self::touches`] and [`Self::spring`] at once ([`ContactLaw::touches_and_spring`]).
    #[inline]
    pub fn touches_and_spring(self, delta: f64, q: f64) -> (bool, Spring) {
        if self.flexibility == 0.0 {
            return self.law.touches_and_spring(delta, q);
        }
        (self.touches(delta, q), self.spring(delta, q))
    }

    /// [`Self::touches`] and [`Self::force`] at once ([`ContactLaw::touches_and_force`]).
    #[inline]
    pub fn touches_and_force(self, delta: f64, q: f64) -> (bool, f64) {
        if self.flexibility == 0.0 {
            return self.law.touches_and_force(delta, q);
        }
        (self.touches(delta, q), self.force(delta, q))
    }

    /// The series combination linearised at nodal compression δ: the law's tangent k at δ_c in
    /// series with f, k / (1 + k f), and the offset that puts the linearised force on the law at δ.
    #[inline]
    pub fn spring(self, delta: f64, q: f64) -> Spring {
        if self.flexibility == 0.0 {
            return self.law.spring(delta, q);
        }
        self.spring_through_flexibility(delta, q)
    }

    /// [`Self::spring`] through a flexibility f > 0 (out of line and by reference, as
    /// [`Self::compression_through_flexibility`]).
    #[inline(never)]
    fn spring_through_flexibility(&self, delta: f64, q: f64) -> Spring {
        let f = self.flexibility;
        let own = self.compression(delta, q);
        let tangent = self.law.spring(own, q).stiffness;
        let stiffness = tangent / (1.0 + tangent * f);
        Spring {
            stiffness,
            offset: self.law.force(own, q) - stiffness * delta,
        }
    }

    /// The nodal compression at which the wheel carries the dynamic force P: the law's own plus
    /// f R (R = Q + P, none for a one-way law's wheel that carries nothing).
    pub fn compression_carrying(self, p: f64, q: f64) -> f64 {
        let own = self.law.compression_carrying(p, q);
        if self.flexibility == 0.0 {
            return own;
        }
        own + self.flexibility * (q + self.law.force(own, q))
    }

    /// Energy stored beyond the static state at nodal compression δ: the law's at δ_c, plus the
    /// element's ½ f R² less its static ½ f Q² and less the work f (R - Q) Q of the axle load on
    /// the extra deflection, = ½ f P² (the axle load's work on N q is the caller's).
    pub fn energy(self, delta: f64, q: f64) -> f64 {
        let f = self.flexibility;
        if f == 0.0 {
            return self.law.energy(delta, q);
        }
        let own = self.compression(delta, q);
        let p = self.law.force(own, q);
        self.law.energy(own, q) + 0.5 * f * p * p
    }
}

/// Newton iterations and relative tolerance for the nonlinear law's series compression (quadratic
/// convergence from a start within f R of the root: 3 to 5 iterations reach the tolerance).
const SERIES_NEWTON_ITERATIONS: usize = 30;
const SERIES_TOLERANCE: f64 = 1e-15;

impl ContactLaw {
    /// The law a wheel feels through the rail under it: in series with the rail element's own
    /// flexibility there (none on rigid ground, and none for the constraint, which holds the wheel to
    /// the rail's nodal interpolation N q: a flexibility in series would make it a spring).
    #[inline]
    pub fn in_series(self, shape: Option<&Shape>) -> InSeries {
        let flexibility = match self {
            Self::Rigid => 0.0,
            Self::TwoWayHertz { .. } | Self::OneWayHertz { .. } | Self::NonlinearHertz { .. } => {
                shape.map_or(0.0, |s| s.shear_flexibility)
            }
        };
        InSeries { law: self, flexibility }
    }
}

/// δ0 = (Q / C_H)^(2/3): the static compression of a Hertz contact under the axle load.
#[inline]
pub fn static_compression(ch: f64, q: f64) -> f64 {
    let r = q / ch;
    (r * r).cbrt()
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
    /// The law linearised at this wheel for the current iteration (unused by a constraint).
    pub spring: Spring,
    /// The irregularity along the wheel's path: r, its rate v r' and v² r'' + a r'.
    pub irregularity: RailMotion,
}

/// Every axle's contact for one step, in train order, and the on-track ones in track order.
#[derive(Clone, Debug)]
pub struct ContactSet {
    pub law: ContactLaw,
    /// Static load per axle Q, N.
    pub axle_load: f64,
    /// The train's motion at the end of the step (the rail kinematics depend on it).
    pub motion: TrainMotion,
    /// Route position of the computed track's rear end, m (0 for the section [0, L]).
    pub origin: f64,
    pub axles: Vec<AxleContact>,
    /// The axles on the compliant track with their shapes, in train order (so in track order).
    pub on_track: Vec<(Axle, Shape)>,
}

impl ContactSet {
    /// Every wheel in contact at the static state, linearised there (a law that does not iterate
    /// keeps this linearisation for good).
    pub fn new(law: ContactLaw, axles: usize, axle_load: f64) -> Self {
        let resting = AxleContact {
            in_contact: true,
            spring: law.spring(0.0, axle_load),
            ..AxleContact::default()
        };
        Self {
            law,
            axle_load,
            motion: TrainMotion::default(),
            origin: 0.0,
            axles: vec![resting; axles],
            on_track: Vec::with_capacity(axles),
        }
    }

    /// The set for a train whose motion at the end of the step is `motion`, on a computed track
    /// whose rear end is at route position `origin`; each wheel keeps the contact flag the previous
    /// step left it (the solvers then linearise the law at the predicted compression).
    pub fn update(
        &mut self,
        (track, origin): (&Track, f64),
        train: &Train,
        rail: &Irregularity,
        motion: &TrainMotion,
        in_contact: &[bool],
    ) {
        self.motion = *motion;
        self.origin = origin;
        self.on_track.clear();
        for (j, contact) in self.axles.iter_mut().enumerate() {
            let position = train.axle_position(j, motion.x_front);
            // Route positions; the track's own run from its rear end (x - 0 = x for the section).
            let shape = track.shape_at(position - origin);
            let axle = Axle::new(j);
            let irregularity = RailMotion::of_irregularity(rail.under_axle(j, position), motion);
            // A law that does not iterate is linearised here for good, through the rail under
            // the wheel's new position (its spring is the law's own unless the rail element has a
            // flexibility of its own); an iterating one is linearised by the solvers.
            let spring = if self.law.iterates() {
                contact.spring
            } else {
                self.law.in_series(shape.as_ref()).spring(0.0, self.axle_load)
            };
            *contact = AxleContact {
                axle,
                position,
                shape,
                in_contact: in_contact[j],
                spring,
                irregularity,
            };
            if let Some(s) = shape {
                self.on_track.push((axle, s));
            }
        }
    }

    /// The on-track axles with their shapes, in track order.
    pub fn on_track(&self) -> impl Iterator<Item = (Axle, Shape)> + '_ {
        self.on_track.iter().copied()
    }

    /// The springs of vehicle i's four wheels.
    pub fn springs(&self, vehicle: usize) -> [Spring; WHEELSETS] {
        std::array::from_fn(|w| self.axles[WHEELSETS * vehicle + w].spring)
    }

    /// Linearises the law at axle j's compression δ with its tangent (Newton), e.g. at the
    /// predicted compression that starts a step.
    pub fn linearise(&mut self, j: usize, delta: f64) {
        let q = self.axle_load;
        let contact = &mut self.axles[j];
        let law = self.law.in_series(contact.shape.as_ref());
        (contact.in_contact, contact.spring) = law.touches_and_spring(delta, q);
    }

    /// After a solve in which axle j's compression came out as δ: relinearise the law there.
    /// The piecewise-linear laws take the branch the wheel is on (an active-set step). For the
    /// nonlinear law, where the contact state holds, the stiffness is kept and only the offset
    /// moves, so that the linearised force meets the law at δ (a chord step: the vehicles' and the
    /// axle system's matrices stay factored); a wheel that lifts off or lands takes the tangent.
    /// True when the iterate is consistent with the law (same contact state, and the linearised
    /// force within `tolerance` of the law's force), so that no further iteration is needed for it.
    pub fn relinearise(&mut self, j: usize, delta: f64, tolerance: f64) -> bool {
        let q = self.axle_load;
        let contact = &mut self.axles[j];
        let law = self.law.in_series(contact.shape.as_ref());
        let linearised = contact.spring.offset + contact.spring.stiffness * delta;
        let (touches, exact) = law.touches_and_force(delta, q);
        let consistent_state = touches == contact.in_contact;
        let consistent = consistent_state && (linearised - exact).abs() <= tolerance * q;
        contact.in_contact = touches;
        contact.spring = match law.law {
            ContactLaw::NonlinearHertz { .. } if consistent_state => {
                let k = contact.spring.stiffness;
                Spring {
                    stiffness: k,
                    offset: exact - k * delta,
                }
            }
            ContactLaw::NonlinearHertz { .. }
            | ContactLaw::TwoWayHertz { .. }
            | ContactLaw::OneWayHertz { .. }
            | ContactLaw::Rigid => law.spring(delta, q),
        };
        consistent
    }
}

/// What the rail does under the four wheelsets of one vehicle during a step.
#[derive(Clone, Copy, Debug, Default)]
pub struct RailUnderWheels {
    /// The rail under the wheels from the predicted track state (q*, q̇*, q̈* = 0) and the
    /// irregularity; on rigid ground the irregularity alone.
    pub predicted: [RailMotion; WHEELSETS],
    /// The step's track increment under the wheels (zero on rigid ground).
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
    pub x: VehicleVector,
    pub v: VehicleVector,
    pub free: VehicleVector,
    pub p_known: Vector4,
}

/// One vehicle's new state and its contact forces.
#[derive(Clone, Copy, Debug, Default)]
pub struct VehicleStep {
    pub x: VehicleVector,
    pub xd: VehicleVector,
    pub xdd: VehicleVector,
    pub p: Vector4,
}

/// A contact law prepared for one step length.
#[derive(Clone, Debug)]
#[allow(
    clippy::large_enum_variant,
    reason = "both variants are about 4 kB (3.7 and 3.9); one per cached stepper, boxing would buy nothing"
)]
pub enum Coupling {
    Springs(SpringCoupling),
    Rigid(RigidCoupling),
}

/// The step could not be prepared: a vehicle matrix is singular for these data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularVehicle;

impl Coupling {
    /// Whether the blocks T1 and T2 act, so that a step needs the rail's slope and curvature
    /// under the wheels (the moving constraint's convective terms); zero for the springs.
    pub fn reads_rail_slope(&self) -> bool {
        match self {
            Coupling::Springs(_) => false,
            Coupling::Rigid(_) => true,
        }
    }

    /// Links vehicle i to the rail through its wheels' current springs (a constraint needs
    /// nothing). True when its blocks changed (the axle system must be factored again).
    pub fn link(&mut self, vehicle: usize, springs: &[Spring; WHEELSETS]) -> Result<bool, SingularVehicle> {
        match self {
            Coupling::Springs(c) => c.link(vehicle, springs),
            Coupling::Rigid(_) => Ok(false),
        }
    }

    /// [T0, T1, T2] of vehicle i: P = p_known - (T0 u + T1 u' + T2 u''), for the train's motion.
    pub fn blocks(&self, vehicle: usize, nm: &Newmark, motion: &TrainMotion) -> [Matrix4; 3] {
        match self {
            Coupling::Springs(c) => c.blocks(vehicle),
            Coupling::Rigid(c) => c.blocks(nm, motion),
        }
    }

    /// Vehicle i's prediction and p_known, from its predictors (x*, ẋ*), the predicted rail and
    /// the external (actuator) forces on it.
    pub fn predict(
        &self,
        vehicle: usize,
        x: VehicleVector,
        v: VehicleVector,
        rail: &RailUnderWheels,
        force: &VehicleVector,
    ) -> VehiclePrediction {
        match self {
            Coupling::Springs(c) => c.predict(vehicle, x, v, rail, force),
            Coupling::Rigid(c) => c.predict(x, v, rail, force),
        }
    }

    /// Vehicle i at the end of the step, once the track increment under it is known.
    pub fn recover(
        &self,
        vehicle: usize,
        nm: &Newmark,
        motion: &TrainMotion,
        pred: &VehiclePrediction,
        rail: &RailUnderWheels,
    ) -> VehicleStep {
        match self {
            Coupling::Springs(c) => c.recover(vehicle, nm, pred, rail),
            Coupling::Rigid(c) => c.recover(nm, motion, pred, rail),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The axle load the laws below are built for, N.
    const Q: f64 = 1.3e5;

    fn nonlinear(ch: f64) -> ContactLaw {
        ContactLaw::new(ContactModel::NonlinearHertz, 1.4e8, ch, Q).unwrap()
    }

    #[test]
    fn every_model_code_round_trips_and_every_law_refuses_a_bad_constant() {
        assert_eq!(
            ContactLaw::new(ContactModel::TwoWayHertz, 1.4e8, 1e11, Q),
            Ok(ContactLaw::TwoWayHertz { kh: 1.4e8 })
        );
        assert_eq!(
            ContactLaw::new(ContactModel::Rigid, 1.4e8, 1e11, Q),
            Ok(ContactLaw::Rigid)
        );
        assert_eq!(
            ContactLaw::new(ContactModel::OneWayHertz, 1.4e8, 1e11, Q),
            Ok(ContactLaw::OneWayHertz { kh: 1.4e8 })
        );
        assert_eq!(
            ContactLaw::new(ContactModel::NonlinearHertz, 1.4e8, 1e11, Q),
            Ok(ContactLaw::NonlinearHertz {
                ch: 1e11,
                d0: static_compression(1e11, Q)
            })
        );
        assert_eq!(
            ContactLaw::new(ContactModel::TwoWayHertz, -1.0, 1e11, Q)
                .unwrap_err()
                .field,
            "kH"
        );
        assert_eq!(
            ContactLaw::new(ContactModel::NonlinearHertz, 1.4e8, 0.0, Q)
                .unwrap_err()
                .field,
            "CH"
        );
    }

    /// The solvers' combined calls give what the separate ones give: whether the wheel touches
    /// and its force, bit for bit, on both sides of lift-off and at it.
    #[test]
    fn combined_calls_are_the_separate_ones() {
        let laws = [
            ContactLaw::TwoWayHertz { kh: 1.4e8 },
            ContactLaw::Rigid,
            ContactLaw::OneWayHertz { kh: 1.4e8 },
            nonlinear(1.695e11),
        ];
        for law in laws {
            let lift = match law {
                ContactLaw::NonlinearHertz { d0, .. } => -d0,
                ContactLaw::OneWayHertz { kh } => -Q / kh,
                ContactLaw::TwoWayHertz { .. } | ContactLaw::Rigid => -1e-3,
            };
            for delta in [-3e-3, 1.5 * lift, lift, 0.5 * lift, 0.0, 2e-4] {
                let (touches, spring) = law.touches_and_spring(delta, Q);
                assert_eq!(touches, law.touches(delta, Q), "{law:?} at {delta}");
                let (touches, force) = law.touches_and_force(delta, Q);
                assert_eq!(touches, law.touches(delta, Q), "{law:?} at {delta}");
                assert_eq!(force.to_bits(), law.force(delta, Q).to_bits(), "{law:?} at {delta}");
                if touches && law != ContactLaw::Rigid {
                    let linear = spring.offset + spring.stiffness * delta;
                    assert!(
                        (linear - force).abs() <= 1e-9 * Q,
                        "{law:?} at {delta}: {linear} vs {force}"
                    );
                }
            }
        }
    }

    #[test]
    fn energies_are_the_integrals_of_the_forces() {
        let q = Q;
        for law in [
            ContactLaw::TwoWayHertz { kh: 1.4e8 },
            ContactLaw::OneWayHertz { kh: 1.4e8 },
            nonlinear(1.695e11),
        ] {
            for delta in [-3e-3, -1e-3, -1e-4, 0.0, 2e-4, 1e-3] {
                let n = 20_000;
                let h = delta / n as f64;
                let integral: f64 = (0..n).map(|i| law.force((i as f64 + 0.5) * h, q) * h).sum();
                let e = law.energy(delta, q);
                assert!(
                    (e - integral).abs() <= 1e-6 * (q * delta.abs()).max(1e-9),
                    "{law:?} at {delta}: {e} vs {integral}"
                );
            }
        }
        assert_eq!(ContactLaw::Rigid.energy(3.0, 1.0), 0.0);
        assert_eq!(ContactLaw::Rigid.mass_on_rail(1780.0), 1780.0);
        assert_eq!(ContactLaw::TwoWayHertz { kh: 2.0 }.mass_on_rail(1780.0), 0.0);
    }

    #[test]
    fn one_way_laws_carry_no_tension_and_linearise_to_their_tangent() {
        let q = Q;
        let one_way = ContactLaw::OneWayHertz { kh: 1.4e8 };
        assert_eq!(one_way.force(-1e-2, q), -q, "in flight R = 0");
        assert!(!one_way.touches(-1e-2, q) && one_way.touches(-1e-4, q));
        let hertz = nonlinear(1.695e11);
        assert!((hertz.force(0.0, q)).abs() < 1e-9 * q, "static compression carries Q");
        let s = hertz.spring(1e-5, q);
        let tangent = (hertz.force(1e-5 + 1e-9, q) - hertz.force(1e-5 - 1e-9, q)) / 2e-9;
        assert!(
            (s.stiffness - tangent).abs() < 1e-5 * tangent,
            "{} vs {tangent}",
            s.stiffness
        );
        assert!((s.offset + s.stiffness * 1e-5 - hertz.force(1e-5, q)).abs() < 1e-9 * q);
        // The linearisation at Q is about 2.4e9 N/m for these data (model.md 4).
        let at_q = hertz.spring(0.0, q).stiffness;
        assert!((at_q / 2.4e9 - 1.0).abs() < 0.05, "{at_q}");
    }
}
