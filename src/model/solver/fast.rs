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

use crate::model::banded::{BandLdlt, InverseBand};
use crate::model::contact::{Coupling, Matrix4, RailUnderWheels, VehiclePrediction};
use crate::model::dense_lu::DenseLu;
use crate::model::newmark::Newmark;
use crate::model::simulation::{State, System};
use crate::model::track::Shape;
use crate::model::vehicle::{Vector10, DOFS, WHEELSETS};

/// Entries of A⁻¹ below this fraction of its largest entry are dropped from the band.
const INVERSE_TOLERANCE: f64 = 1e-17;
/// The stored band of A⁻¹ may hold at most this many numbers (256 MiB): a finer mesh with a
/// longer step would be refused rather than take the host's memory.
const MAX_INVERSE_ENTRIES: usize = 1 << 25;

#[derive(Clone, Debug)]
pub struct FastStepper {
    nm: Newmark,
    coupling: Coupling,
    blocks: [Matrix4; 3],
    factor: BandLdlt,
    inverse: InverseBand,
    lu: DenseLu,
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
    /// The axles on the compliant track (index, shape), ascending index.
    on_track: Vec<(usize, Shape)>,
    rails: Vec<RailUnderWheels>,
    vehicles: Vec<VehiclePrediction>,
    /// [F0, F1, F2] = [Φ_l, Φ'_l, Φ''_l] A⁻¹ Φ_kᵀ for on-track axles l, k (row-major).
    flexibility: Vec<[f64; 3]>,
    /// For each on-track axle, the range of on-track axles within its band of A⁻¹.
    reach: Vec<(usize, usize)>,
    small_rhs: Vec<f64>,
}

impl FastStepper {
    pub fn new(sys: &System, nm: Newmark) -> Result<Self, String> {
        let a = sys.track_effective(&nm);
        let factor = BandLdlt::factor(&a).map_err(|e| format!("track matrix not positive definite at DOF {} (pivot {})", e.row, e.pivot))?;
        let width = decay_width(&factor, &sys.track.free);
        let entries = factor.dim().saturating_mul(2 * width + 1);
        if entries > MAX_INVERSE_ENTRIES {
            return Err(format!(
                "the track's influence band of {width} DOFs over {} DOFs needs {} MiB (limit {} MiB): use fewer elements or a shorter step",
                factor.dim(),
                (entries * 8) >> 20,
                (MAX_INVERSE_ENTRIES * 8) >> 20
            ));
        }
        let inverse = factor.inverse_band(width);
        let coupling = sys.coupling(&nm).map_err(|_| "a vehicle matrix is singular".to_string())?;
        let (n, axles, vehicles) = (sys.track.dofs(), sys.train.axles(), sys.train.vehicles);
        let ws = Workspace {
            q_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            rhs: vec![0.0; n],
            z: vec![0.0; n],
            on_track: Vec::with_capacity(axles),
            rails: vec![RailUnderWheels::default(); vehicles],
            vehicles: vec![VehiclePrediction::default(); vehicles],
            flexibility: vec![[0.0; 3]; axles * axles],
            reach: vec![(0, 0); axles],
            small_rhs: vec![0.0; axles],
        };
        Ok(Self { nm, blocks: coupling.blocks(), coupling, factor, inverse, lu: DenseLu::with_capacity(axles), ws })
    }

    /// One Newmark step of length nm.h from state.time.
    pub fn advance(&mut self, sys: &System, state: &mut State) -> Result<(), String> {
        let t1 = state.time + self.nm.h;
        self.load_track(sys, state, t1);
        self.solve_track(state)?;
        self.recover_vehicles(sys, state);
        Ok(())
    }

    /// Predictors, axle positions at t1, the vehicles' known forces and the track load b.
    fn load_track(&mut self, sys: &System, state: &State, t1: f64) {
        let (nm, ws) = (&self.nm, &mut self.ws);
        nm.predict_all(&state.q, &state.qd, &state.qdd, &mut ws.q_pred, &mut ws.v_pred);
        sys.track_predicted_load(&ws.q_pred, &ws.v_pred, &mut ws.rhs);
        let v = sys.config.speed;
        ws.on_track.clear();
        for iv in 0..sys.train.vehicles {
            let rail = &mut ws.rails[iv];
            *rail = RailUnderWheels::default();
            for w in 0..WHEELSETS {
                let j = WHEELSETS * iv + w;
                if let Some(s) = sys.track.shape_at(sys.train.axle_position(j, t1)) {
                    ws.on_track.push((j, s));
                    rail.on_track[w] = true;
                    rail.w[w] = s.interpolate(&ws.q_pred);
                    rail.w_t[w] = s.interpolate(&ws.v_pred) + v * s.slope(&ws.q_pred);
                    rail.w_tt[w] = 2.0 * v * s.slope(&ws.v_pred) + v * v * s.curvature(&ws.q_pred);
                }
            }
            let mut xp = Vector10::zeros();
            let mut vp = Vector10::zeros();
            for k in 0..DOFS {
                let i = DOFS * iv + k;
                (xp[k], vp[k]) = nm.predict(state.x[i], state.xd[i], state.xdd[i]);
            }
            ws.vehicles[iv] = self.coupling.predict(xp, vp, rail);
        }
        let q = sys.train.axle_load;
        for (j, s) in &ws.on_track {
            s.spread(q + ws.vehicles[j / WHEELSETS].p_known[j % WHEELSETS], &mut ws.rhs);
        }
        for &(d, f) in &sys.config.moving_forces {
            if let Some(s) = sys.track.shape_at(sys.train.front(t1) - d) {
                s.spread(f, &mut ws.rhs);
            }
        }
    }

    /// Solves (A + Φᵀ Z) dq = b by Woodbury and applies the Newmark corrector to the track.
    /// dq ends up in `ws.z`.
    fn solve_track(&mut self, state: &mut State) -> Result<(), String> {
        let ws = &mut self.ws;
        ws.z.copy_from_slice(&ws.rhs);
        self.factor.solve_in_place(&mut ws.z);
        if !ws.on_track.is_empty() {
            let (kl, ku) = self.assemble_axle_system();
            let ws = &mut self.ws;
            let m = ws.on_track.len();
            self.lu.factor(kl, ku).map_err(|e| format!("axle system singular at axle {}", ws.on_track[e.column].0))?;
            self.lu.solve_in_place(&mut ws.small_rhs[..m]);
            self.subtract_axle_responses();
        }
        let ws = &mut self.ws;
        self.nm.correct_all(&ws.q_pred, &ws.v_pred, &ws.z, &mut state.q, &mut state.qd, &mut state.qdd);
        Ok(())
    }

    /// (I + Z A⁻¹ Φᵀ) y = Z z on the axles on the track: row j couples through the blocks
    /// T_jl to the axles l of the same vehicle, and through A⁻¹ to the axles k within the
    /// band of A⁻¹ of axle l. Axles are in track order, so each of these sets is a contiguous
    /// range and the system is banded. Returns (kl, ku), its lower and upper bandwidth.
    fn assemble_axle_system(&mut self) -> (usize, usize) {
        let ws = &mut self.ws;
        let m = ws.on_track.len();
        let reach_dofs = self.inverse.width() + 3;
        // reach[c] = range of axles b with F[c][b] possibly nonzero; first DOFs are non-increasing.
        let mut lo = 0;
        for c in 0..m {
            let fc = ws.on_track[c].1.first_dof;
            while ws.on_track[lo].1.first_dof > fc + reach_dofs {
                lo += 1;
            }
            let hi = (c..m).take_while(|&b| fc - ws.on_track[b].1.first_dof <= reach_dofs).last().unwrap_or(c);
            ws.reach[c] = (lo, hi);
            let sc = &ws.on_track[c].1;
            for b in lo..=hi {
                ws.flexibility[c * m + b] = flexibility(&self.inverse, sc, &ws.on_track[b].1);
            }
        }
        self.lu.reset(m);
        let (mut kl, mut ku) = (0, 0);
        for (a, &(j, _)) in ws.on_track.iter().enumerate() {
            self.lu.add(a, a, 1.0);
            let mut zz = 0.0;
            for (c, (l, sl)) in ws.on_track.iter().enumerate().filter(|(_, (l, _))| l / WHEELSETS == j / WHEELSETS) {
                let t = self.blocks.map(|b| b[(j % WHEELSETS, l % WHEELSETS)]);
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
    fn subtract_axle_responses(&mut self) {
        let ws = &mut self.ws;
        for (a, (_, s)) in ws.on_track.iter().enumerate() {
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
    fn recover_vehicles(&mut self, sys: &System, state: &mut State) {
        let ws = &mut self.ws;
        for (j, s) in &ws.on_track {
            let (rail, w) = (&mut ws.rails[j / WHEELSETS], j % WHEELSETS);
            rail.d[w] = s.interpolate(&ws.z);
            rail.d_slope[w] = s.slope(&ws.z);
            rail.d_curvature[w] = s.curvature(&ws.z);
        }
        for iv in 0..sys.train.vehicles {
            let rail = &ws.rails[iv];
            let step = self.coupling.recover(&self.nm, &ws.vehicles[iv], rail);
            let range = DOFS * iv..DOFS * (iv + 1);
            state.x[range.clone()].copy_from_slice(step.x.as_slice());
            state.xd[range.clone()].copy_from_slice(step.xd.as_slice());
            state.xdd[range].copy_from_slice(step.xdd.as_slice());
            state.p[WHEELSETS * iv..WHEELSETS * (iv + 1)].copy_from_slice(step.p.as_slice());
        }
    }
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

/// Distance (in DOFs) beyond which every column of A⁻¹ has decayed below INVERSE_TOLERANCE
/// of its peak, probed at both ends and the middle of the track.
fn decay_width(factor: &BandLdlt, free: &[bool]) -> usize {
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
            .filter(|(_, x)| x.abs() > INVERSE_TOLERANCE * peak)
            .map(|(i, _)| i.abs_diff(probe))
            .max()
            .unwrap_or(0);
        width = width.max(reach);
    }
    width + 4
}
