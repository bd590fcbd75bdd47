//! The car body's first bending mode (model.md 3): the body a uniform free-free beam of the
//! vehicle's length L_c, its modal coordinate z_b the centre's deflection relative to the rigid
//! motion, so that a point at forward offset xi moves down by zc + xi phic + phi(xi) z_b.
//!
//! The first flexural mode of a free-free beam is symmetric about the centre:
//! phi(xi) = (cos(beta xi) + c cosh(beta xi)) / (1 + c), c = cos(beta L/2) / cosh(beta L/2), with
//! beta L the first root of cos x cosh x = 1 (free ends: phi'' = phi''' = 0 at xi = +-L/2) and
//! phi(0) = 1. It is orthogonal to the rigid bounce and pitch (integral of phi and of xi phi over
//! the body are zero), so the body's mass matrix stays diagonal: M_c, J_c and the modal mass
//! m_b = M_c int phi^2 dxi / L_c. The shape does not depend on the bending stiffness, which the
//! frequency sets: k_b = m_b (2 pi f_b)^2, c_b = 2 zeta m_b 2 pi f_b.

use super::VehicleConfig;
use std::f64::consts::PI;

/// beta L of the first flexural mode of a free-free beam: the first positive root of
/// cos x cosh x = 1.
pub const FIRST_ROOT: f64 = 4.730_040_744_862_704;

/// Half of beta L, and c = cos(beta L/2) / cosh(beta L/2): the mode's two constants.
fn constants() -> (f64, f64) {
    let h = FIRST_ROOT / 2.0;
    (h, h.cos() / h.cosh())
}

/// phi(xi) for a body of length `length`, normalised to phi(0) = 1 (the centre).
pub fn shape(xi: f64, length: f64) -> f64 {
    let (_, c) = constants();
    let u = FIRST_ROOT * xi / length;
    (u.cos() + c * u.cosh()) / (1.0 + c)
}

/// int phi^2 dxi / L_c over the body, in closed form: with u = beta xi and h = beta L/2,
/// (1/h) int_0^h (cos u + c cosh u)^2 du / (1 + c)^2. The cross term's integral,
/// sin h cosh h + cos h sinh h, vanishes: the symmetric mode's free ends give tan h = -tanh h.
pub fn modal_mass_ratio() -> f64 {
    let (h, c) = constants();
    let cos2 = h / 2.0 + (2.0 * h).sin() / 4.0;
    let cosh2 = h / 2.0 + (2.0 * h).sinh() / 4.0;
    (cos2 + c * c * cosh2) / (h * (1.0 + c) * (1.0 + c))
}

/// The body's bending, as its vehicle data choose it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyBending {
    /// `vehicle.body.bending.f` = 0: a rigid body; z_b is held at zero.
    Rigid,
    Flexible(BendingMode),
}

/// The first bending mode's modal properties and its shape where the bogies carry the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BendingMode {
    /// m_b = M_c int phi^2 / L_c, kg.
    pub modal_mass: f64,
    /// k_b = m_b (2 pi f_b)^2, N/m.
    pub stiffness: f64,
    /// c_b = 2 zeta m_b 2 pi f_b, N s/m.
    pub damping: f64,
    /// phi(+a) and phi(-a): where the front and rear secondary suspensions act on it.
    pub at_bogies: [f64; 2],
}

impl BodyBending {
    pub fn of(v: &VehicleConfig) -> Self {
        if v.bending_f == 0.0 {
            return Self::Rigid;
        }
        let omega = 2.0 * PI * v.bending_f;
        let modal_mass = v.mc * modal_mass_ratio();
        Self::Flexible(BendingMode {
            modal_mass,
            stiffness: modal_mass * omega * omega,
            damping: 2.0 * v.bending_zeta * modal_mass * omega,
            at_bogies: [shape(v.a, v.length), shape(-v.a, v.length)],
        })
    }

    /// phi at the front and rear bogie; zero for a rigid body, whose z_b does not move it.
    pub fn at_bogies(&self) -> [f64; 2] {
        match self {
            Self::Rigid => [0.0; 2],
            Self::Flexible(mode) => mode.at_bogies,
        }
    }
}
