//! The fast step: a constant banded factorization of the track plus a small correction on the
//! axles that are on the track.
//!
//! With the vehicles eliminated (see `contact`), the track equation of a Newmark step is
//!
//!   (A + Φᵀ Z) q = b,   Z = T0 Φ + T1 Φ' + T2 Φ''
//!
//! where A is the constant banded track matrix, Φ (Φ', Φ'') holds the shape functions (and
//! their x-derivatives) of the axles on the track, one sparse row of 4 entries each, and the
//! T blocks couple the wheelsets of one vehicle. Woodbury's identity gives
//!
//!   z = A⁻¹ b,  (I + Z A⁻¹ Φᵀ) y = Z z,  q = A⁻¹ (b - Φᵀ y),
//!
//! so a step costs one banded solve and one dense solve of the size of the axles on the
//! track. The entries of A⁻¹ needed in Z A⁻¹ Φᵀ, and the columns of A⁻¹ Φᵀ y, are read from a
//! band of the inverse computed once; beyond that band A⁻¹ has decayed below 1e-17 of its
//! diagonal (the Newmark matrix is dominated by a0 m M, so the beam's dynamic influence length
//! is a few metres: about 7.5 m at dt = 1e-4 s).
//! The one-way and nonlinear laws (a contact-state iteration) only change which axles enter
//! the small system and their blocks: each iteration is a new small solve, not a new
//! factorization.

use super::SetupError;
use crate::model::banded::{BandLdlt, InverseBand};
use crate::model::banded_lu::BandedLu;
use crate::model::contact::{ContactSet, Coupling, Matrix4, RailUnderWheels, VehiclePrediction};
use crate::model::newmark::Newmark;
use crate::model::rail::{AtWheel, RailMotion};
use crate::model::settings::SolverSettings;
use crate::model::state::State;
use crate::model::system::System;
use crate::model::track::Shape;
use crate::model::train::{vehicle_axles, vehicle_dof, vehicle_dofs, Axle};
use crate::model::vehicle::{Vector10, DOFS};

#[derive(Clone, Debug)]
pub struct FastStepper {
    nm: Newmark,
    coupling: Coupling,
    factor: BandLdlt,
    inverse: InverseBand,
    lu: BandedLu,
    ws: Workspace,
}

/// Every buffer a step needs, sized once.
#[derive(Clone, Debug)]
struct Workspace {
    /// Track predictors q*, q̇*.
    q_pred: Vec<f64>,
    v_pred: Vec<f64>,
    rhs: Vec<f64>,
    z: Vec<f64>,
    rails: Vec<RailUnderWheels>,
    vehicles: Vec<VehiclePrediction>,
    /// The contact law's blocks [T0, T1, T2] for this step's train motion.
    blocks: [Matrix4; 3],
    /// [F0, F1, F2] = [Φ_l, Φ'_l, Φ''_l] A⁻¹ Φ_kᵀ for on-track axles l, k (row-major).
    flexibility: Vec<[f64; 3]>,
    /// For each on-track axle, the range of on-track axles within its band of A⁻¹.
    reach: Vec<(usize, usize)>,
    small_rhs: Vec<f64>,
}

impl FastStepper {
    /// The stepper for step length nm.h, if its band of A⁻¹ fits in `max_inverse_bytes`.
    pub fn new(sys: &System, nm: Newmark, settings: &SolverSettings, max_inverse_bytes: usize) -> Result<Self, SetupError> {
        let (factor, width, bytes) = factor_and_band(sys, &nm, settings)?;
        if bytes > max_inverse_bytes {
            return Err(SetupError::InverseTooLarge { width, dofs: factor.dim(), bytes, limit: max_inverse_bytes });
        }
        let inverse = factor.inverse_band(width);
        let coupling = sys.law.coupling(&sys.vehicle, &nm).map_err(|_| SetupError::SingularVehicle)?;
        let (n, axles, vehicles) = (sys.track.dofs(), sys.train.axles(), sys.train.vehicles);
        let ws = Workspace {
            q_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            rhs: vec![0.0; n],
            z: vec![0.0; n],
            rails: vec![RailUnderWheels::default(); vehicles],
            vehicles: vec![VehiclePrediction::default(); vehicles],
            blocks: [Matrix4::zeros(); 3],
            flexibility: vec![[0.0; 3]; axles * axles],
            reach: vec![(0, 0); axles],
            small_rhs: vec![0.0; axles],
        };
        Ok(Self { nm, coupling, factor, inverse, lu: BandedLu::with_capacity(axles), ws })
    }

    /// Bytes held by the stored band of A⁻¹ (the stepper's dominant memory).
    pub fn inverse_bytes(&self) -> usize {
        self.inverse.bytes()
    }

    /// One Newmark step of length nm.h to the contact set's instant.
    pub fn advance(&mut self, sys: &System, contacts: &ContactSet, state: &mut State) -> Result<(), String> {
        self.ws.blocks = self.coupling.blocks(&self.nm, &contacts.motion);
        self.load_track(sys, contacts, state);
        self.solve_track(contacts, state)?;
        self.recover_vehicles(sys, contacts, state);
        Ok(())
    }

    /// Predictors, the rail under the wheels, the vehicles' known forces and the track load b.
    fn load_track(&mut self, sys: &System, contacts: &ContactSet, state: &State) {
        let (nm, ws) = (&self.nm, &mut self.ws);
        nm.predict_all(&state.q, &state.qd, &state.qdd, &mut ws.q_pred, &mut ws.v_pred);
        sys.matrices.predicted_load(&ws.q_pred, &ws.v_pred, &mut ws.rhs);
        ws.rails.fill(RailUnderWheels::default());
        for (axle, s) in contacts.on_track() {
            let rail = &mut ws.rails[axle.vehicle];
            rail.on_track[axle.wheelset] = true;
            let (q, qd) = (AtWheel::sample(&s, &ws.q_pred), AtWheel::sample(&s, &ws.v_pred));
            rail.predicted[axle.wheelset] = RailMotion::of(q, qd, AtWheel::default(), &contacts.motion);
        }
        for iv in 0..sys.train.vehicles {
            let mut xp = Vector10::zeros();
            let mut vp = Vector10::zeros();
            for k in 0..DOFS {
                let i = vehicle_dof(iv, k);
                (xp[k], vp[k]) = nm.predict(state.x[i], state.xd[i], state.xdd[i]);
            }
            ws.vehicles[iv] = self.coupling.predict(xp, vp, &ws.rails[iv]);
        }
        let q = sys.train.axle_load;
        for (axle, s) in contacts.on_track() {
            s.spread(q + ws.vehicles[axle.vehicle].p_known[axle.wheelset], &mut ws.rhs);
        }
        for (s, f) in sys.moving_loads(contacts.motion.x_front) {
            s.spread(f, &mut ws.rhs);
        }
    }

    /// Solves (A + Φᵀ Z) dq = b by Woodbury and applies the Newmark corrector to the track.
    /// dq ends up in `ws.z`.
    fn solve_track(&mut self, contacts: &ContactSet, state: &mut State) -> Result<(), String> {
        let ws = &mut self.ws;
        ws.z.copy_from_slice(&ws.rhs);
        self.factor.solve_in_place(&mut ws.z);
        let on_track = &contacts.on_track;
        if !on_track.is_empty() {
            let (kl, ku) = self.assemble_axle_system(on_track);
            let ws = &mut self.ws;
            let m = on_track.len();
            self.lu.factor(kl, ku).map_err(|e| format!("axle system singular at axle {}", on_track[e.column].0.index + 1))?;
            self.lu.solve_in_place(&mut ws.small_rhs[..m]);
            self.subtract_axle_responses(on_track);
        }
        let ws = &mut self.ws;
        self.nm.correct_all(&ws.q_pred, &ws.v_pred, &ws.z, &mut state.q, &mut state.qd, &mut state.qdd);
        Ok(())
    }

    /// (I + Z A⁻¹ Φᵀ) y = Z z on the axles on the track: row j couples through the blocks
    /// T_jl to the axles l of the same vehicle, and through A⁻¹ to the axles k within the
    /// band of A⁻¹ of axle l. Axles are in track order, so each of these sets is a contiguous
    /// range and the system is banded. Returns (kl, ku), its lower and upper bandwidth.
    fn assemble_axle_system(&mut self, on_track: &[(Axle, Shape)]) -> (usize, usize) {
        let ws = &mut self.ws;
        let m = on_track.len();
        let reach_dofs = self.inverse.width() + 3;
        // reach[c] = range of axles b with F[c][b] possibly nonzero; first DOFs are non-increasing.
        let mut lo = 0;
        for c in 0..m {
            let fc = on_track[c].1.first_dof;
            while on_track[lo].1.first_dof > fc + reach_dofs {
                lo += 1;
            }
            let hi = (c..m).take_while(|&b| fc - on_track[b].1.first_dof <= reach_dofs).last().unwrap_or(c);
            ws.reach[c] = (lo, hi);
            let sc = &on_track[c].1;
            for b in lo..=hi {
                ws.flexibility[c * m + b] = flexibility(&self.inverse, sc, &on_track[b].1);
            }
        }
        self.lu.reset(m);
        let (mut kl, mut ku) = (0, 0);
        for (a, &(j, _)) in on_track.iter().enumerate() {
            self.lu.add(a, a, 1.0);
            let mut zz = 0.0;
            for (c, (l, sl)) in on_track.iter().enumerate().filter(|(_, (l, _))| l.vehicle == j.vehicle) {
                let t = ws.blocks.map(|b| b[(j.wheelset, l.wheelset)]);
                zz += t[0] * sl.interpolate(&ws.z) + t[1] * sl.slope(&ws.z) + t[2] * sl.curvature(&ws.z);
                let (lo, hi) = ws.reach[c];
                for b in lo..=hi {
                    let f = ws.flexibility[c * m + b];
                    self.lu.add(a, b, t[0] * f[0] + t[1] * f[1] + t[2] * f[2]);
                }
                (kl, ku) = (kl.max(a.saturating_sub(lo)), ku.max(hi.saturating_sub(a)));
            }
            ws.small_rhs[a] = zz;
        }
        (kl, ku)
    }

    /// z -= A⁻¹ Φᵀ y, one column of the band of A⁻¹ per shape-function entry: the response
    /// of the track to the axle forces y is local, so no second banded solve is needed.
    fn subtract_axle_responses(&mut self, on_track: &[(Axle, Shape)]) {
        let ws = &mut self.ws;
        for (a, (_, s)) in on_track.iter().enumerate() {
            for (b, &nb) in s.n.iter().enumerate() {
                let coefficient = nb * ws.small_rhs[a];
                if coefficient == 0.0 {
                    continue;
                }
                let (first, column) = self.inverse.column(s.first_dof + b);
                for (zi, ci) in ws.z[first..first + column.len()].iter_mut().zip(column) {
                    *zi -= coefficient * ci;
                }
            }
        }
    }

    /// The vehicles at the end of the step, from the rail under their wheels.
    fn recover_vehicles(&mut self, sys: &System, contacts: &ContactSet, state: &mut State) {
        let ws = &mut self.ws;
        for (axle, s) in contacts.on_track() {
            ws.rails[axle.vehicle].increment[axle.wheelset] = AtWheel::sample(&s, &ws.z);
        }
        for iv in 0..sys.train.vehicles {
            let step = self.coupling.recover(&self.nm, &contacts.motion, &ws.vehicles[iv], &ws.rails[iv]);
            state.x[vehicle_dofs(iv)].copy_from_slice(step.x.as_slice());
            state.xd[vehicle_dofs(iv)].copy_from_slice(step.xd.as_slice());
            state.xdd[vehicle_dofs(iv)].copy_from_slice(step.xdd.as_slice());
            state.p[vehicle_axles(iv)].copy_from_slice(step.p.as_slice());
        }
    }
}

/// The track's step matrix factored, the width of the band of its inverse that the step needs,
/// and the bytes that band takes (computed before it is allocated).
fn factor_and_band(sys: &System, nm: &Newmark, settings: &SolverSettings) -> Result<(BandLdlt, usize, usize), SetupError> {
    let a = sys.matrices.effective(nm, &sys.track.free);
    let factor = BandLdlt::factor(&a).map_err(|e| SetupError::TrackNotPositiveDefinite { dof: e.row, pivot: e.pivot })?;
    let width = decay_width(&factor, &sys.track.free, settings.inverse_tolerance);
    let bytes = factor.dim().saturating_mul(2 * width + 1).saturating_mul(std::mem::size_of::<f64>());
    Ok((factor, width, bytes))
}

/// Bytes of the band of A⁻¹ for a step of nm.h.
pub fn inverse_bytes(sys: &System, nm: &Newmark, settings: &SolverSettings) -> Result<usize, SetupError> {
    factor_and_band(sys, nm, settings).map(|(_, _, bytes)| bytes)
}

/// [N_l, N'_l, N''_l] A⁻¹ N_kᵀ from the stored band of A⁻¹ (zero when the elements are farther
/// apart than the band).
fn flexibility(inverse: &InverseBand, l: &Shape, k: &Shape) -> [f64; 3] {
    if l.first_dof.abs_diff(k.first_dof) > inverse.width() + 3 {
        return [0.0; 3];
    }
    let mut f = [0.0; 3];
    for a in 0..4 {
        let mut zn = 0.0;
        for b in 0..4 {
            zn += inverse.get(l.first_dof + a, k.first_dof + b) * k.n[b];
        }
        f[0] += l.n[a] * zn;
        f[1] += l.dn[a] * zn;
        f[2] += l.ddn[a] * zn;
    }
    f
}

/// Distance (in DOFs) beyond which every column of A⁻¹ has decayed below `tolerance` of its
/// peak, probed at both ends and the middle of the track.
fn decay_width(factor: &BandLdlt, free: &[bool], tolerance: f64) -> usize {
    let n = factor.dim();
    let first = free.iter().position(|&f| f).unwrap_or(0);
    let last = free.iter().rposition(|&f| f).unwrap_or(n - 1);
    let mut width = 0;
    let mut column = vec![0.0; n];
    for probe in [first, n / 2, last] {
        column.fill(0.0);
        column[probe] = 1.0;
        factor.solve_in_place(&mut column);
        let peak = column.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let reach = column
            .iter()
            .enumerate()
            .filter(|(_, x)| x.abs() > tolerance * peak)
            .map(|(i, _)| i.abs_diff(probe))
            .max()
            .unwrap_or(0);
        width = width.max(reach);
    }
    width + 4
}
