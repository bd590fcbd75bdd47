//! The planar vehicle: body, two bogies, four wheelsets (model.md section 3), and the body's
//! first bending mode.
//!
//! DOF order: [zc, phic, zt1, phit1, zt2, phit2, z_b, V1, V2, V3, V4]. Displacements are positive
//! down, pitch positive nose down; a point of the body at forward offset xi moves down by
//! zc + xi phic + phi(xi) z_b ([`bending`]). A rigid body (`vehicle.body.bending.f` = 0, the
//! paper's) holds z_b at zero: its rows are the identity's and couple to nothing, so the ten
//! DOFs of the paper's vehicle move exactly as they would without it (the way the track holds a
//! clamped DOF).

use super::defaults;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

pub mod bending;
mod suspension;

pub use bending::BodyBending;
pub use suspension::{matrices, VehicleMatrices};

/// One vehicle (Shinkansen data, model.md section 3): ten DOFs, and the body's bending.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleConfig {
    /// Body mass Mc, kg.
    pub mc: f64,
    /// Body pitch inertia Jc, kg m^2.
    pub jc: f64,
    /// Bogie mass Mt, kg.
    pub mt: f64,
    /// Bogie pitch inertia Jt, kg m^2.
    pub jt: f64,
    /// Wheelset mass Mw, kg.
    pub mw: f64,
    /// Primary stiffness per axle k1, N/m.
    pub k1: f64,
    /// Primary damping per axle c1, N s/m.
    pub c1: f64,
    /// Secondary stiffness per bogie k2, N/m.
    pub k2: f64,
    /// Secondary damping per bogie c2, N s/m.
    pub c2: f64,
    /// Half distance between bogie centres a, m.
    pub a: f64,
    /// Half wheelbase of a bogie b, m.
    pub b: f64,
    /// Vehicle length (coupling pitch), m; also the length of the body as a free-free beam.
    pub length: f64,
    /// First bending frequency of the body f_b, Hz; 0 = a rigid body.
    pub bending_f: f64,
    /// Damping ratio of the body's bending mode.
    pub bending_zeta: f64,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self {
            mc: defaults::MC,
            jc: defaults::JC,
            mt: defaults::MT,
            jt: defaults::JT,
            mw: defaults::MW,
            k1: defaults::K1,
            c1: defaults::C1,
            k2: defaults::K2,
            c2: defaults::C2,
            a: defaults::A,
            b: defaults::B,
            length: defaults::VEHICLE_LENGTH,
            bending_f: defaults::BODY_BENDING_F,
            bending_zeta: defaults::BODY_BENDING_ZETA,
        }
    }
}

pub const DOFS: usize = 11;
/// DOFs of the suspended parts (body, its bending and the bogies), the first seven.
pub const SPRUNG: usize = 7;
pub const WHEELSETS: usize = 4;

/// A matrix and a vector over one vehicle's DOFs.
pub type VehicleMatrix = SMatrix<f64, DOFS, DOFS>;
pub type VehicleVector = SVector<f64, DOFS>;

pub const BODY_Z: usize = 0;
pub const BODY_PHI: usize = 1;
/// (bounce, pitch) DOF of bogie k (0 = front, 1 = rear).
pub const BOGIE: [(usize, usize); 2] = [(2, 3), (4, 5)];
/// The body's bending coordinate z_b (its centre's deflection relative to its rigid motion).
pub const BODY_BENDING: usize = 6;
/// DOF of wheelset j (0..4, front to rear).
pub const fn wheelset_dof(j: usize) -> usize {
    SPRUNG + j
}

/// Distances of the four axles behind the vehicle's front, front to rear.
pub fn axle_offsets(v: &VehicleConfig) -> [f64; WHEELSETS] {
    let centre = v.length / 2.0;
    [
        centre - v.a - v.b,
        centre - v.a + v.b,
        centre + v.a - v.b,
        centre + v.a + v.b,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_axles_sit_where_model_md_says() {
        let d = axle_offsets(&VehicleConfig::default());
        for (got, want) in d.iter().zip([2.5, 5.0, 20.0, 22.5]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}
