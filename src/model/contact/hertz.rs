//! The two-way Hertz spring in a Newmark step: P = kH (V - W).
//!
//! The vehicle (all ten DOFs) is eliminated: with A_vv = K + kH E Eᵀ + a0 M + a1 C, where E selects
//! the wheelsets, T0 = kH I - kH² Eᵀ A_vv⁻¹ E and T1 = T2 = 0.

use super::{Matrix4, RailUnderWheels, SingularVehicle, VehiclePrediction, VehicleStep};
use crate::model::newmark::Newmark;
use crate::model::vehicle::{VehicleMatrices, Vector10, DOFS, SPRUNG, WHEELSETS};
use nalgebra::SMatrix;

type Matrix10x4 = SMatrix<f64, DOFS, WHEELSETS>;

#[derive(Clone, Debug)]
pub struct HertzCoupling {
    kh: f64,
    mats: VehicleMatrices,
    /// A_vv⁻¹.
    a_inv: SMatrix<f64, DOFS, DOFS>,
    /// A_vv⁻¹ E: the vehicle's response to unit rail displacements under its wheels.
    a_inv_e: Matrix10x4,
    t0: Matrix4,
}

/// E: the wheelset DOFs of a vehicle.
fn wheelset_selector() -> Matrix10x4 {
    let mut e = Matrix10x4::zeros();
    for j in 0..WHEELSETS {
        e[(SPRUNG + j, j)] = 1.0;
    }
    e
}

impl HertzCoupling {
    pub fn new(kh: f64, mats: &VehicleMatrices, nm: &Newmark) -> Result<Self, SingularVehicle> {
        let e = wheelset_selector();
        let a = mats.stiffness + kh * e * e.transpose() + nm.a0 * mats.mass + nm.a1 * mats.damping;
        let a_inv = a.try_inverse().ok_or(SingularVehicle)?;
        let a_inv_e = a_inv * e;
        let t0 = kh * Matrix4::identity() - kh * kh * e.transpose() * a_inv_e;
        Ok(Self { kh, mats: mats.clone(), a_inv, a_inv_e, t0 })
    }

    pub fn blocks(&self) -> [Matrix4; 3] {
        [self.t0, Matrix4::zeros(), Matrix4::zeros()]
    }

    /// The increment with the rail held at its prediction is A_vv⁻¹ (F - C ẋ* - K x*),
    /// F = -kH E (V* - W*); then P = kH (V* + that increment - W*) - T0 d.
    pub fn predict(&self, x: Vector10, v: Vector10, rail: &RailUnderWheels) -> VehiclePrediction {
        let squeeze = x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w();
        let free = self.a_inv * (-(self.mats.damping * v) - self.mats.stiffness * x) - self.kh * self.a_inv_e * squeeze;
        let p_known = self.kh * (squeeze + free.fixed_rows::<WHEELSETS>(SPRUNG));
        VehiclePrediction { x, v, free, p_known }
    }

    pub fn recover(&self, nm: &Newmark, pred: &VehiclePrediction, rail: &RailUnderWheels) -> VehicleStep {
        let d = pred.free + self.kh * self.a_inv_e * rail.d();
        let x = pred.x + d;
        let p = self.kh * (x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w() - rail.d());
        VehicleStep { x, xd: pred.v + nm.a1 * d, xdd: nm.a0 * d, p }
    }
}
