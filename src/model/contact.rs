//! The wheel-rail contact laws (model.md section 4), as they enter one Newmark step.
//!
//! Both laws are written in one form: after the vehicle is eliminated, the dynamic contact
//! forces of a vehicle's four wheelsets are
//!
//!   P = p_known - (T0 d + T1 d' + T2 d''),
//!
//! where d, d', d'' are the increments of the step's track solution interpolated under the
//! wheels (N dq, N' dq, N'' dq; zero for a wheel off the compliant section), p_known depends
//! only on the predicted state, and the 4x4 blocks T0, T1, T2 are constant for a given step
//! length and speed. The track then sees R = Q + P at every axle: a moving low-rank term.
//!
//! - Two-way Hertz: P = kH (V - W). T0 = kH I - kH² Eᵀ A_vv⁻¹ E, T1 = T2 = 0.
//! - Rigid: V = W (V = 0 on rigid ground) with dV/dt = N q̇ + v N' q and
//!   d²V/dt² = N q̈ + 2 v N' q̇ + v² N'' q; the bogies and body are eliminated, P is the
//!   constraint force recovered from the wheelset equation.

use super::config::ContactModel;
use super::newmark::Newmark;
use super::vehicle::{VehicleMatrices, Vector10, DOFS, SPRUNG, WHEELSETS};
use nalgebra::{SMatrix, SVector};

pub type Matrix4 = SMatrix<f64, WHEELSETS, WHEELSETS>;
pub type Vector4 = SVector<f64, WHEELSETS>;
type Matrix6 = SMatrix<f64, SPRUNG, SPRUNG>;
type Vector6 = SVector<f64, SPRUNG>;
type Matrix6x4 = SMatrix<f64, SPRUNG, WHEELSETS>;
type Matrix4x6 = SMatrix<f64, WHEELSETS, SPRUNG>;
type Matrix10x4 = SMatrix<f64, DOFS, WHEELSETS>;

/// What the rail does under the four wheelsets of one vehicle during a step.
#[derive(Clone, Copy, Debug, Default)]
pub struct RailUnderWheels {
    pub on_track: [bool; WHEELSETS],
    /// The rail under the wheel from the predicted track state q*, q̇*:
    /// W* = N q*, its time rate N q̇* + v N' q*, and 2 v N' q̇* + v² N'' q*.
    pub w: Vector4,
    pub w_t: Vector4,
    pub w_tt: Vector4,
    /// The track increment under the wheel: N dq, N' dq, N'' dq.
    pub d: Vector4,
    pub d_slope: Vector4,
    pub d_curvature: Vector4,
}

/// One vehicle at the start of a step: its predictors, its increment with the rail held at
/// its prediction (the part of the solution that does not depend on the track), and p_known.
#[derive(Clone, Copy, Debug, Default)]
pub struct VehiclePrediction {
    pub x: Vector10,
    pub v: Vector10,
    free: Vector10,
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

/// A contact law prepared for one step length and speed.
#[derive(Clone, Debug)]
pub enum Coupling {
    Hertz(HertzCoupling),
    Rigid(RigidCoupling),
}

#[derive(Clone, Debug)]
pub struct HertzCoupling {
    kh: f64,
    mats: VehicleMatrices,
    /// A_vv⁻¹ with A_vv = K + kH EEᵀ + a0 M + a1 C.
    a_inv: SMatrix<f64, DOFS, DOFS>,
    /// A_vv⁻¹ E: the vehicle's response to unit rail displacements under its wheels.
    a_inv_e: Matrix10x4,
    t0: Matrix4,
}

#[derive(Clone, Debug)]
pub struct RigidCoupling {
    speed: f64,
    mw: f64,
    mats: VehicleMatrices,
    /// A_rr⁻¹ of the sprung part (body and bogies), A_rr = K_rr + a0 M_rr + a1 C_rr.
    a_rr_inv: Matrix6,
    c_rv: Matrix6x4,
    k_rv: Matrix6x4,
    c_vr: Matrix4x6,
    k_vr: Matrix4x6,
    /// H = a1 C_Vr + K_Vr: how the sprung part loads the wheelsets.
    h_vr: Matrix4x6,
    d_v: Matrix4,
    d_k: Matrix4,
    blocks: [Matrix4; 3],
}

/// The step could not be prepared: a vehicle matrix is singular for these data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularVehicle;

impl Coupling {
    pub fn new(model: ContactModel, kh: f64, speed: f64, mats: &VehicleMatrices, nm: &Newmark) -> Result<Self, SingularVehicle> {
        match model {
            ContactModel::Rigid => RigidCoupling::new(speed, mats, nm).map(Coupling::Rigid),
            _ => HertzCoupling::new(kh, mats, nm).map(Coupling::Hertz),
        }
    }

    /// [T0, T1, T2]: P = p_known - (T0 u + T1 u' + T2 u'').
    pub fn blocks(&self) -> [Matrix4; 3] {
        match self {
            Coupling::Hertz(c) => [c.t0, Matrix4::zeros(), Matrix4::zeros()],
            Coupling::Rigid(c) => c.blocks,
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
    pub fn recover(&self, nm: &Newmark, pred: &VehiclePrediction, rail: &RailUnderWheels) -> VehicleStep {
        match self {
            Coupling::Hertz(c) => c.recover(nm, pred, rail),
            Coupling::Rigid(c) => c.recover(nm, pred, rail),
        }
    }
}

fn wheelset_selector() -> Matrix10x4 {
    let mut e = Matrix10x4::zeros();
    for j in 0..WHEELSETS {
        e[(SPRUNG + j, j)] = 1.0;
    }
    e
}

impl HertzCoupling {
    fn new(kh: f64, mats: &VehicleMatrices, nm: &Newmark) -> Result<Self, SingularVehicle> {
        let e = wheelset_selector();
        let a = mats.stiffness + kh * e * e.transpose() + nm.a0 * mats.mass + nm.a1 * mats.damping;
        let a_inv = a.try_inverse().ok_or(SingularVehicle)?;
        let a_inv_e = a_inv * e;
        let t0 = kh * Matrix4::identity() - kh * kh * e.transpose() * a_inv_e;
        Ok(Self { kh, mats: mats.clone(), a_inv, a_inv_e, t0 })
    }

    /// The increment with the rail held at its prediction is A_vv⁻¹ (F - C ẋ* - K x*),
    /// F = -kH E (V* - W*); then P = kH (V* + that increment - W*) - T0 d.
    fn predict(&self, x: Vector10, v: Vector10, rail: &RailUnderWheels) -> VehiclePrediction {
        let squeeze = x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w;
        let free = self.a_inv * (-(self.mats.damping * v) - self.mats.stiffness * x) - self.kh * self.a_inv_e * squeeze;
        let p_known = self.kh * (squeeze + free.fixed_rows::<WHEELSETS>(SPRUNG));
        VehiclePrediction { x, v, free, p_known }
    }

    fn recover(&self, nm: &Newmark, pred: &VehiclePrediction, rail: &RailUnderWheels) -> VehicleStep {
        let d = pred.free + self.kh * self.a_inv_e * rail.d;
        let x = pred.x + d;
        let p = self.kh * (x.fixed_rows::<WHEELSETS>(SPRUNG) - rail.w - rail.d);
        VehicleStep { x, xd: pred.v + nm.a1 * d, xdd: nm.a0 * d, p }
    }
}

impl RigidCoupling {
    fn new(speed: f64, mats: &VehicleMatrices, nm: &Newmark) -> Result<Self, SingularVehicle> {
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
        let id = Matrix4::identity();
        let blocks = [
            nm.a0 * mw * id + nm.a1 * d_v + d_k,
            2.0 * speed * nm.a1 * mw * id + speed * d_v,
            speed * speed * mw * id,
        ];
        Ok(Self { speed, mw, mats: mats.clone(), a_rr_inv, c_rv, k_rv, c_vr, k_vr, h_vr, d_v, d_k, blocks })
    }

    /// The sprung part's increment with the wheelsets held at rest, A_rr⁻¹ (-C_rr ṙ* - K_rr r*),
    /// and what the sprung part then pushes on the wheelsets.
    fn predict(&self, x: Vector10, v: Vector10, rail: &RailUnderWheels) -> VehiclePrediction {
        let (r, r_t) = (x.fixed_rows::<SPRUNG>(0), v.fixed_rows::<SPRUNG>(0));
        let c = self.mats.damping.fixed_view::<SPRUNG, SPRUNG>(0, 0);
        let k = self.mats.stiffness.fixed_view::<SPRUNG, SPRUNG>(0, 0);
        let free_r: Vector6 = self.a_rr_inv * (-(c * r_t) - k * r);
        let sprung_push = self.c_vr * r_t + self.k_vr * r + self.h_vr * free_r;
        let p_known = -(self.mw * rail.w_tt + self.d_v * rail.w_t + self.d_k * rail.w) - sprung_push;
        let mut free = Vector10::zeros();
        free.fixed_rows_mut::<SPRUNG>(0).copy_from(&free_r);
        VehiclePrediction { x, v, free, p_known }
    }

    fn recover(&self, nm: &Newmark, pred: &VehiclePrediction, rail: &RailUnderWheels) -> VehicleStep {
        let v = self.speed;
        let mut wheel = [Vector4::zeros(); 3];
        for j in 0..WHEELSETS {
            if rail.on_track[j] {
                wheel[0][j] = rail.w[j] + rail.d[j];
                wheel[1][j] = rail.w_t[j] + nm.a1 * rail.d[j] + v * rail.d_slope[j];
                wheel[2][j] = rail.w_tt[j] + nm.a0 * rail.d[j] + 2.0 * v * nm.a1 * rail.d_slope[j] + v * v * rail.d_curvature[j];
            }
        }
        let [vw, vw_t, vw_tt] = wheel;
        let dr = pred.free.fixed_rows::<SPRUNG>(0) - self.a_rr_inv * (self.c_rv * vw_t + self.k_rv * vw);
        let r = pred.x.fixed_rows::<SPRUNG>(0) + dr;
        let r_t = pred.v.fixed_rows::<SPRUNG>(0) + nm.a1 * dr;
        let r_tt = nm.a0 * dr;
        let stack = |r: Vector6, w: Vector4| Vector10::from_iterator(r.iter().chain(w.iter()).copied());
        let (x, xd, xdd) = (stack(r, vw), stack(r_t, vw_t), stack(r_tt, vw_tt));
        VehicleStep { x, xd, xdd, p: constraint_force(&self.mats, &x, &xd, &xdd) }
    }
}

/// The rail's dynamic push on the wheels when they are held to it: from the wheelset rows of
/// M ẍ + C ẋ + K x = -E P.
pub fn constraint_force(mats: &VehicleMatrices, x: &Vector10, xd: &Vector10, xdd: &Vector10) -> Vector4 {
    let residual = mats.mass * xdd + mats.damping * xd + mats.stiffness * x;
    -residual.fixed_rows::<WHEELSETS>(SPRUNG).into_owned()
}
