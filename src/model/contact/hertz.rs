//! The Hertz-type laws in a Newmark step: each wheel a spring P = f + k δ, linearised by the law
//! for the current iteration (two-way: k = kH, f = 0; one-way: the same or, in flight, k = 0 and
//! f = -Q; nonlinear: Newton's tangent).
//!
//! The vehicle (all its DOFs) is eliminated: with A_vv = K + a0 M + a1 C + E diag(k) Eᵀ, where E
//! selects the wheelsets, T0 = diag(k) - diag(k) Eᵀ A_vv⁻¹ E diag(k) and T1 = T2 = 0.

use super::{Matrix4, RailUnderWheels, SingularVehicle, Spring, Vector4, VehiclePrediction, VehicleStep};
use crate::model::numerics::newmark::Newmark;
use crate::model::vehicle::{VehicleMatrices, VehicleMatrix, VehicleVector, DOFS, SPRUNG, WHEELSETS};
use nalgebra::SMatrix;

type VehicleByWheels = SMatrix<f64, DOFS, WHEELSETS>;

/// The spring laws for one step length: the vehicle's step matrix B = K + a0 M + a1 C without
/// springs, inverted once, and each vehicle's current linearisation.
///
/// The springs enter as a rank-4 update, A_vv = B + E Kd Eᵀ (Kd = diag(k)), so a new
/// linearisation costs a 4x4 inverse, not an 11x11 one (push-through Woodbury, valid for k = 0):
/// A_vv⁻¹ = B⁻¹ - B⁻¹E S EᵀB⁻¹ with S = Kd (I + G Kd)⁻¹ and G = Eᵀ B⁻¹ E.
#[derive(Clone, Debug)]
pub struct SpringCoupling {
    mats: VehicleMatrices,
    /// B⁻¹, B⁻¹ E and G = Eᵀ B⁻¹ E.
    base_inv: VehicleMatrix,
    base_inv_e: VehicleByWheels,
    g: Matrix4,
    vehicles: Vec<Linked>,
}

/// One vehicle linked to the rail through the springs of its wheels.
#[derive(Clone, Debug)]
struct Linked {
    /// False until the first link.
    linked: bool,
    k: Vector4,
    f: Vector4,
    s: Matrix4,
    /// A_vv⁻¹ E: the vehicle's response to unit rail displacements under its wheels.
    a_inv_e: VehicleByWheels,
    t0: Matrix4,
}

/// E: the wheelset DOFs of a vehicle.
fn wheelset_selector() -> VehicleByWheels {
    let mut e = VehicleByWheels::zeros();
    for j in 0..WHEELSETS {
        e[(SPRUNG + j, j)] = 1.0;
    }
    e
}

impl SpringCoupling {
    pub fn new(mats: &VehicleMatrices, nm: &Newmark, vehicles: usize) -> Result<Self, SingularVehicle> {
        let base = mats.stiffness + nm.a0 * mats.mass + nm.a1 * mats.damping;
        let base_inv = base.try_inverse().ok_or(SingularVehicle)?;
        let e = wheelset_selector();
        let base_inv_e = base_inv * e;
        let unlinked = Linked {
            linked: false,
            k: Vector4::zeros(),
            f: Vector4::zeros(),
            s: Matrix4::zeros(),
            a_inv_e: VehicleByWheels::zeros(),
            t0: Matrix4::zeros(),
        };
        Ok(Self {
            mats: mats.clone(),
            g: e.transpose() * base_inv_e,
            base_inv,
            base_inv_e,
            vehicles: vec![unlinked; vehicles],
        })
    }

    /// Vehicle i's matrices for these springs; kept while the stiffnesses stay the same (the
    /// two-way law links once, the one-way law when a wheel lifts off or lands, the nonlinear law
    /// at the start of a step). True when the stiffnesses, hence the blocks, changed.
    pub fn link(&mut self, vehicle: usize, springs: &[Spring; WHEELSETS]) -> Result<bool, SingularVehicle> {
        let k = Vector4::from_fn(|j, _| springs[j].stiffness);
        let f = Vector4::from_fn(|j, _| springs[j].offset);
        let linked = &mut self.vehicles[vehicle];
        if linked.linked && linked.k == k {
            linked.f = f;
            return Ok(false);
        }
        let kd = Matrix4::from_diagonal(&k);
        let inner = (Matrix4::identity() + self.g * kd)
            .try_inverse()
            .ok_or(SingularVehicle)?;
        let s = kd * inner;
        let a_inv_e = self.base_inv_e * (Matrix4::identity() - s * self.g);
        let e_a_inv_e = self.g - self.g * s * self.g;
        *linked = Linked {
            linked: true,
            k,
            f,
            s,
            a_inv_e,
            t0: kd - kd * e_a_inv_e * kd,
        };
        Ok(true)
    }

    pub fn blocks(&self, vehicle: usize) -> [Matrix4; 3] {
        [self.vehicles[vehicle].t0, Matrix4::zeros(), Matrix4::zeros()]
    }

    /// The increment with the rail held at its prediction is A_vv⁻¹ (F - C ẋ* - K x* - E (f + k (V* - W*)))
    /// with F the external forces; then P = f + k (V* + that increment - W*) - T0 d.
    pub fn predict(
        &self,
        vehicle: usize,
        x: VehicleVector,
        v: VehicleVector,
        rail: &RailUnderWheels,
        force: &VehicleVector,
    ) -> VehiclePrediction {
        let l = &self.vehicles[vehicle];
        let squeeze = x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w();
        let push = l.f + l.k.component_mul(&squeeze);
        let mut load = force - self.mats.damping * v - self.mats.stiffness * x;
        let mut wheels = load.fixed_rows_mut::<WHEELSETS>(SPRUNG);
        wheels -= push;
        let b_inv_load = self.base_inv * load;
        let free = b_inv_load - self.base_inv_e * (l.s * b_inv_load.fixed_rows::<WHEELSETS>(SPRUNG));
        let p_known = l.f + l.k.component_mul(&(squeeze + free.fixed_rows::<WHEELSETS>(SPRUNG)));
        VehiclePrediction { x, v, free, p_known }
    }

    pub fn recover(
        &self,
        vehicle: usize,
        nm: &Newmark,
        pred: &VehiclePrediction,
        rail: &RailUnderWheels,
    ) -> VehicleStep {
        let l = &self.vehicles[vehicle];
        let d = pred.free + l.a_inv_e * l.k.component_mul(&rail.d());
        let x = pred.x + d;
        let p = l.f
            + l.k
                .component_mul(&(x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w() - rail.d()));
        VehicleStep {
            x,
            xd: pred.v + nm.a1 * d,
            xdd: nm.a0 * d,
            p,
        }
    }
}
