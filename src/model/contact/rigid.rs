//! The rigid moving constraint in a Newmark step: V = W under every wheel (V = 0 on rigid ground),
//! with V̇ = W_t and V̈ = W_tt from [`crate::model::rail`]. The bogies and body are eliminated;
//! P is the constraint force, recovered from the wheelset equation.

use super::{Matrix4, RailUnderWheels, SingularVehicle, Vector4, VehiclePrediction, VehicleStep};
use crate::model::numerics::newmark::Newmark;
use crate::model::rail::RailMotion;
use crate::model::train::TrainMotion;
use crate::model::validation::number;
use crate::model::vehicle::{VehicleMatrices, VehicleVector, DOFS, SPRUNG, WHEELSETS};
use nalgebra::{SMatrix, SVector};

type SprungMatrix = SMatrix<f64, SPRUNG, SPRUNG>;
type SprungVector = SVector<f64, SPRUNG>;
type SprungByWheels = SMatrix<f64, SPRUNG, WHEELSETS>;
type WheelsBySprung = SMatrix<f64, WHEELSETS, SPRUNG>;

/// The longest internal step with which the moving constraint stays stable at speed v, s.
///
/// Average acceleration is unconditionally stable for a fixed linear system, but the rigid
/// constraint moves: its convective terms (2 v Mw N' and v² Mw N'') make the step matrix
/// time-dependent and non-symmetric, and a long step lets the response grow without bound.
/// Measured with `cargo run --release --example rigid_stability` (the paper's train on 100 m,
/// elements of 0.125 to 1 m, 30 to 300 m/s): the first unbounded dt is about 5e-3 s at 30 m/s,
/// 2e-3 s at 90 m/s, 6e-4 to 2e-3 s at 200 m/s and 2e-4 to 3e-4 s at 300 m/s. This envelope stays
/// below every bounded dt measured (by 1.5 to 3x); a standing train (v = 0) has no limit.
pub fn max_stable_dt(speed: f64) -> Option<f64> {
    if speed == 0.0 {
        return None;
    }
    Some(
        STABLE_DT_CAP
            .min(STABLE_TRAVEL_PER_STEP / speed)
            .min(STABLE_V2_DT / (speed * speed)),
    )
}

/// The envelope's three parts: a cap (s), the travel per step (m), and v² dt (m²/s).
pub const STABLE_DT_CAP: f64 = 2e-3;
pub const STABLE_TRAVEL_PER_STEP: f64 = 0.05;
pub const STABLE_V2_DT: f64 = 8.0;

/// The envelope as a formula for messages: "min(0.002 s, 0.05 m / v, 8 m2/s / v2)".
pub fn stable_dt_rule() -> String {
    format!(
        "min({} s, {} m / v, {} m2/s / v2)",
        number(STABLE_DT_CAP),
        number(STABLE_TRAVEL_PER_STEP),
        number(STABLE_V2_DT)
    )
}

#[derive(Clone, Debug)]
pub struct RigidCoupling {
    mw: f64,
    mats: VehicleMatrices,
    /// A_rr⁻¹ of the sprung part (body and bogies), A_rr = K_rr + a0 M_rr + a1 C_rr.
    a_rr_inv: SprungMatrix,
    c_rv: SprungByWheels,
    k_rv: SprungByWheels,
    c_vr: WheelsBySprung,
    k_vr: WheelsBySprung,
    /// H = a1 C_Vr + K_Vr: how the sprung part loads the wheelsets.
    h_vr: WheelsBySprung,
    /// The wheelsets' damping and stiffness with the sprung part eliminated.
    d_v: Matrix4,
    d_k: Matrix4,
}

impl RigidCoupling {
    pub fn new(mats: &VehicleMatrices, nm: &Newmark) -> Result<Self, SingularVehicle> {
        let sprung = |m: &SMatrix<f64, DOFS, DOFS>| m.fixed_view::<SPRUNG, SPRUNG>(0, 0).into_owned();
        let to_wheels = |m: &SMatrix<f64, DOFS, DOFS>| m.fixed_view::<SPRUNG, WHEELSETS>(0, SPRUNG).into_owned();
        let from_wheels = |m: &SMatrix<f64, DOFS, DOFS>| m.fixed_view::<WHEELSETS, SPRUNG>(SPRUNG, 0).into_owned();
        let wheels = |m: &SMatrix<f64, DOFS, DOFS>| m.fixed_view::<WHEELSETS, WHEELSETS>(SPRUNG, SPRUNG).into_owned();
        let (m, c, k) = (&mats.mass, &mats.damping, &mats.stiffness);
        let a_rr = sprung(k) + nm.a0 * sprung(m) + nm.a1 * sprung(c);
        let a_rr_inv = a_rr.try_inverse().ok_or(SingularVehicle)?;
        let (c_rv, k_rv, c_vr, k_vr) = (to_wheels(c), to_wheels(k), from_wheels(c), from_wheels(k));
        let h_vr = nm.a1 * c_vr + k_vr;
        let d_v = wheels(c) - h_vr * a_rr_inv * c_rv;
        let d_k = wheels(k) - h_vr * a_rr_inv * k_rv;
        let mw = mats.mass[(SPRUNG, SPRUNG)];
        Ok(Self {
            mw,
            mats: mats.clone(),
            a_rr_inv,
            c_rv,
            k_rv,
            c_vr,
            k_vr,
            h_vr,
            d_v,
            d_k,
        })
    }

    /// The wheelset equation with V = N q: its inertia (Mw V̈), damping and stiffness, written in
    /// the increment d of the track and its x-derivatives (see [`RailMotion::of_increment`]).
    pub fn blocks(&self, nm: &Newmark, motion: &TrainMotion) -> [Matrix4; 3] {
        let (v, a, mw) = (motion.speed, motion.acceleration, self.mw);
        let id = Matrix4::identity();
        [
            nm.a0 * mw * id + nm.a1 * self.d_v + self.d_k,
            2.0 * v * nm.a1 * mw * id + v * self.d_v + a * mw * id,
            v * v * mw * id,
        ]
    }

    /// The sprung part's increment with the wheelsets held at rest, A_rr⁻¹ (F_r - C_rr ṙ* - K_rr r*)
    /// with F_r the external forces on it, and what the sprung part then pushes on the wheelsets.
    /// (External forces act on the sprung part only: the actuators sit between bogies and body.)
    pub fn predict(
        &self,
        x: VehicleVector,
        v: VehicleVector,
        rail: &RailUnderWheels,
        force: &VehicleVector,
    ) -> VehiclePrediction {
        let (r, r_t) = (x.fixed_rows::<SPRUNG>(0), v.fixed_rows::<SPRUNG>(0));
        let c = self.mats.damping.fixed_view::<SPRUNG, SPRUNG>(0, 0);
        let k = self.mats.stiffness.fixed_view::<SPRUNG, SPRUNG>(0, 0);
        let free_r: SprungVector = self.a_rr_inv * (force.fixed_rows::<SPRUNG>(0) - c * r_t - k * r);
        let sprung_push = self.c_vr * r_t + self.k_vr * r + self.h_vr * free_r;
        let p_known = -(self.mw * rail.w_tt() + self.d_v * rail.w_t() + self.d_k * rail.w()) - sprung_push;
        let mut free = VehicleVector::zeros();
        free.fixed_rows_mut::<SPRUNG>(0).copy_from(&free_r);
        VehiclePrediction { x, v, free, p_known }
    }

    pub fn recover(
        &self,
        nm: &Newmark,
        motion: &TrainMotion,
        pred: &VehiclePrediction,
        rail: &RailUnderWheels,
    ) -> VehicleStep {
        // Every wheel follows the rail: on rigid ground the increment is zero.
        let mut wheel = [Vector4::zeros(); 3];
        for (j, (predicted, increment)) in rail.predicted.iter().zip(&rail.increment).enumerate() {
            let full = predicted.plus(RailMotion::of_increment(*increment, nm.a0, nm.a1, motion));
            (wheel[0][j], wheel[1][j], wheel[2][j]) = (full.w, full.w_t, full.w_tt);
        }
        let [vw, vw_t, vw_tt] = wheel;
        let dr = pred.free.fixed_rows::<SPRUNG>(0) - self.a_rr_inv * (self.c_rv * vw_t + self.k_rv * vw);
        let r = pred.x.fixed_rows::<SPRUNG>(0) + dr;
        let r_t = pred.v.fixed_rows::<SPRUNG>(0) + nm.a1 * dr;
        let r_tt = nm.a0 * dr;
        let stack = |r: SprungVector, w: Vector4| VehicleVector::from_iterator(r.iter().chain(w.iter()).copied());
        let (x, xd, xdd) = (stack(r, vw), stack(r_t, vw_t), stack(r_tt, vw_tt));
        VehicleStep {
            x,
            xd,
            xdd,
            p: constraint_force(&self.mats, &x, &xd, &xdd),
        }
    }
}

/// The rail's dynamic push on the wheels when they are held to it: from the wheelset rows of
/// M ẍ + C ẋ + K x = -E P.
pub fn constraint_force(mats: &VehicleMatrices, x: &VehicleVector, xd: &VehicleVector, xdd: &VehicleVector) -> Vector4 {
    let residual = mats.mass * xdd + mats.damping * xd + mats.stiffness * x;
    -residual.fixed_rows::<WHEELSETS>(SPRUNG).into_owned()
}
