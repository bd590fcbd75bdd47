//! The fast step: a constant banded factorization of the track plus a small correction on the
//! axles that are on the track.
//!
//! With the vehicles eliminated (see `contact`), the track increment d of a Newmark step solves
//!
//!   A d = b0 + Φᵀ g,   g = Q + P = Q + p_known - T u,   u = (Φ d, Φ' d, Φ'' d),
//!
//! where A is the constant banded track matrix, b0 its load from the predictors (and any moving
//! forces), Φ (Φ', Φ'') holds the shape functions (and their x-derivatives) of the axles on the
//! track, one sparse row of 4 entries each, and the 4x4 blocks T of each vehicle come from the
//! contact law. With z0 = A⁻¹ b0 and the flexibility F = [Φ; Φ'; Φ''] A⁻¹ Φᵀ,
//!
//!   u = u0 + F g,  (I + T F) g = Q + p_known - T u0,  d = z0 + A⁻¹ Φᵀ g,
//!
//! so a step costs one banded solve and one small banded solve on the axles on the track. The
//! entries of A⁻¹ in F, and the columns of A⁻¹ Φᵀ g, are read from a band of the inverse computed
//! once; beyond that band A⁻¹ has decayed below 1e-17 of its diagonal (the Newmark matrix is
//! dominated by a0 m M, so the beam's dynamic influence length is a few metres: about 7.5 m at
//! dt = 1e-4 s).
//!
//! A law that is not linear (one-way: which wheels touch; nonlinear: Hertz's tangent) is iterated
//! within the step: each iteration relinks the vehicles whose springs changed and solves the small
//! axle system again, with z0 and F unchanged. The track is never refactored.
//!
//! Voided sleepers: A is the track with every voided layer bearing; the layers open in the
//! step's bearing set are a low-rank correction of z0, F and A⁻¹ Φᵀ g (`open_layers`).

use super::open_layers::OpenLayers;
use super::{SetupError, StepFailure};
use crate::model::contact::{ContactSet, Coupling, Matrix4, RailUnderWheels, VehiclePrediction, VehicleStep};
use crate::model::numerics::banded::{BandLdlt, InverseBand, INVERSE_BLOCK};
use crate::model::numerics::banded_lu::BandedLu;
use crate::model::numerics::newmark::Newmark;
use crate::model::rail::{AtWheel, RailMotion};
use crate::model::settings::SolverSettings;
use crate::model::state::{State, TrackScreen};
use crate::model::system::System;
use crate::model::track::{Shape, Track};
use crate::model::train::{vehicle_axles, vehicle_dof, vehicle_dofs, Axle};
use crate::model::vehicle::{wheelset_dof, VehicleVector, DOFS};

/// How a stepper's band of A⁻¹ is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Band {
    /// Whole, at set-up (a step length that is used for many steps).
    Whole,
    /// Row blocks as the axles reach them, to within the inverse tolerance of the whole band's
    /// values (a step length used for one step or a few).
    OnDemand,
}

#[derive(Clone, Debug)]
pub struct FastStepper {
    nm: Newmark,
    coupling: Coupling,
    factor: BandLdlt,
    inverse: InverseBand,
    lu: BandedLu,
    /// Largest distance between the first and last DOF of one rail element.
    span: usize,
    ws: Workspace,
    open_layers: OpenLayers,
}

/// Every buffer a step needs, sized once.
#[derive(Clone, Debug)]
struct Workspace {
    /// Track predictors q*, q̇*.
    q_pred: Vec<f64>,
    v_pred: Vec<f64>,
    /// z0 = A⁻¹ b0, then the increment d.
    z: Vec<f64>,
    /// u0 = (Φ z0, Φ' z0, Φ'' z0) at each on-track axle.
    u0: Vec<AtWheel>,
    rails: Vec<RailUnderWheels>,
    /// The vehicles' predictors (x*, ẋ*) and the host's forces on them.
    predictors: Vec<(VehicleVector, VehicleVector)>,
    forces: Vec<VehicleVector>,
    vehicles: Vec<VehiclePrediction>,
    /// Each vehicle's [T0, T1, T2] for this iteration.
    blocks: Vec<[Matrix4; 3]>,
    /// F0 = Φ_l A⁻¹ Φ_kᵀ for the on-track axles l and k within each other's reach, row by row
    /// (row l holds k = reach[l].0..=reach[l].1 from `row_start[l]`).
    values: Vec<f64>,
    /// [F1, F2] = [Φ'_l, Φ''_l] A⁻¹ Φ_kᵀ in the same places, for a law that reads the rail's slope
    /// and curvature (rigid contact); empty otherwise.
    derivatives: Vec<[f64; 2]>,
    row_start: Vec<usize>,
    /// For each on-track axle, the range of on-track axles within its band of A⁻¹.
    reach: Vec<(usize, usize)>,
    /// For each on-track axle, the on-track axles of its own vehicle (first, one past the last).
    own: Vec<(usize, usize)>,
    /// g = Q + P at each on-track axle.
    g: Vec<f64>,
    steps: Vec<VehicleStep>,
}

impl FastStepper {
    /// The stepper for step length nm.h, if its band of A⁻¹ fits in `max_inverse_bytes`; the
    /// band computed whole, or on demand: only the rows under the axles of each step, as it
    /// is taken (for a step length that recurs seldom, such as a call's shortened last step).
    pub fn new(
        sys: &System,
        nm: Newmark,
        settings: &SolverSettings,
        max_inverse_bytes: usize,
        band: Band,
    ) -> Result<Self, SetupError> {
        let factored = Factored::new(sys, &nm, settings)?.within(max_inverse_bytes)?;
        Self::with_factor(sys, nm, factored, band)
    }

    /// The stepper for step length nm.h from its track factor (the one a memory check made).
    pub fn with_factor(sys: &System, nm: Newmark, factored: Factored, band: Band) -> Result<Self, SetupError> {
        let Factored { factor, width, .. } = factored;
        let (span, pad) = (sys.track.layout.element_span(), band_padding(&sys.track));
        let inverse = match band {
            Band::Whole => factor.inverse_band(width, pad),
            Band::OnDemand => factor.inverse_on_demand(width, pad),
        };
        let factor = interleaved_for(sys, &nm, factor, width);
        let (n, axles, vehicles) = (sys.track.dofs(), sys.train.axles(), sys.train.vehicles);
        let coupling = sys
            .law
            .coupling(&sys.vehicle, &nm, vehicles)
            .map_err(|_| SetupError::SingularVehicle)?;
        let ws = Workspace {
            q_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            z: vec![0.0; n],
            u0: vec![AtWheel::default(); axles],
            rails: vec![RailUnderWheels::default(); vehicles],
            predictors: vec![(VehicleVector::zeros(), VehicleVector::zeros()); vehicles],
            forces: vec![VehicleVector::zeros(); vehicles],
            vehicles: vec![VehiclePrediction::default(); vehicles],
            blocks: vec![[Matrix4::zeros(); 3]; vehicles],
            values: vec![0.0; axles * axles],
            derivatives: if coupling.reads_rail_slope() {
                vec![[0.0; 2]; axles * axles]
            } else {
                Vec::new()
            },
            row_start: vec![0; axles],
            reach: vec![(0, 0); axles],
            own: vec![(0, 0); axles],
            g: vec![0.0; axles],
            steps: vec![VehicleStep::default(); vehicles],
        };
        Ok(Self {
            nm,
            coupling,
            factor,
            inverse,
            lu: BandedLu::with_capacity(axles),
            span,
            ws,
            open_layers: OpenLayers::new(),
        })
    }

    /// This stepper's buffers made the machinery of another step length whose band is computed
    /// on demand (a shortened last step replacing an earlier one: no allocation for its band when
    /// it is no wider, no workspace built again). On an error the stepper must be dropped.
    pub fn renew(
        &mut self,
        sys: &System,
        nm: Newmark,
        settings: &SolverSettings,
        max_inverse_bytes: usize,
    ) -> Result<(), SetupError> {
        let factored = Factored::new(sys, &nm, settings)?.within(max_inverse_bytes)?;
        self.renew_with(sys, nm, factored, Band::OnDemand)
    }

    /// This stepper's buffers made the machinery of `factored`'s step (another step length, or
    /// the same on a track assembled again under a shifted window; the same track size): the
    /// workspace is kept, and an on-demand band keeps its buffer, stale rows uncleared, since no
    /// row is read before it is computed (a whole band is computed into a new one: a rebuild onto
    /// a repeating stretch, which then serves until the data change). The results are those of a
    /// stepper built from `factored`, bit for bit. On an error the stepper must be dropped.
    pub fn renew_with(&mut self, sys: &System, nm: Newmark, factored: Factored, band: Band) -> Result<(), SetupError> {
        let Factored { factor, width, .. } = factored;
        self.coupling = sys
            .law
            .coupling(&sys.vehicle, &nm, sys.train.vehicles)
            .map_err(|_| SetupError::SingularVehicle)?;
        let pad = band_padding(&sys.track);
        match band {
            Band::Whole => self.inverse = factor.inverse_band(width, pad),
            Band::OnDemand => factor.reuse_on_demand(&mut self.inverse, width, pad),
        }
        // As in new: a step's factor must not depend on whether its stepper was built or renewed.
        (self.nm, self.factor) = (nm, interleaved_for(sys, &nm, factor, width));
        self.open_layers.forget();
        Ok(())
    }

    /// Whether this stepper computes its band on demand.
    pub fn on_demand(&self) -> bool {
        !self.inverse.is_complete()
    }

    /// Bytes the memory budget counts for the band of A⁻¹ (the stepper's dominant memory): its
    /// rows stored apart, a bound on what it holds (one period's rows where they repeat).
    pub fn inverse_bytes(&self) -> usize {
        self.inverse.full_bytes()
    }

    /// One Newmark step of length nm.h to the contact set's instant, the contact law iterated to
    /// convergence; the contact set ends with the converged contact states and the track's end
    /// flushed and screened.
    pub fn advance(
        &mut self,
        sys: &System,
        contacts: &mut ContactSet,
        state: &mut State,
    ) -> Result<TrackScreen, StepFailure> {
        self.fill_inverse(&contacts.on_track);
        self.open_layers
            .follow(sys, &self.nm, &self.factor, &mut self.inverse, self.span)
            .map_err(StepFailure::Setup)?;
        self.predict(sys, contacts, state);
        self.start_at_prediction(contacts);
        self.flexibility(&contacts.on_track);
        let settings = &sys.config.solver;
        let mut converged = false;
        for iteration in 0..settings.contact_iterations {
            let blocks_changed = self.link_vehicles(sys, contacts)?;
            if iteration == 0 || blocks_changed {
                self.factor_axles(contacts)?;
            }
            self.solve_axles(sys, contacts);
            self.recover_vehicles(sys, contacts);
            converged = self.relinearise(sys, contacts);
            if converged {
                break;
            }
        }
        if !converged {
            return Err(StepFailure::NotConverged {
                axle: self.worst_axle(contacts),
            });
        }
        Ok(self.finish(sys, contacts, state))
    }

    /// For a band computed on demand, its rows that this step reads (those of the on-track axles'
    /// DOFs: F's entries and the columns of A⁻¹ Φᵀ g are read from them).
    fn fill_inverse(&mut self, on_track: &[(Axle, Shape)]) {
        if self.inverse.is_complete() {
            return;
        }
        for (_, s) in on_track {
            for b in 0..4 {
                self.factor.fill_inverse_rows(&mut self.inverse, s.dof(b));
            }
        }
    }

    /// Predictors of track and vehicles, z0 = A⁻¹ b0, u0 at the axles, the rail under the wheels.
    fn predict(&mut self, sys: &System, contacts: &ContactSet, state: &State) {
        let (nm, ws) = (&self.nm, &mut self.ws);
        nm.predict_all(&state.q, &state.qd, &state.qdd, &mut ws.q_pred, &mut ws.v_pred);
        sys.stepped_matrices().predicted_load(&ws.q_pred, &ws.v_pred, &mut ws.z);
        self.open_layers.correct_load(&ws.q_pred, &ws.v_pred, &mut ws.z);
        for (s, f) in sys.moving_loads(contacts.motion.x_front, contacts.origin) {
            s.spread(f, &mut ws.z);
        }
        self.factor.solve_in_place(&mut ws.z);
        self.open_layers.take_free_response(&ws.z);
        ws.rails.fill(RailUnderWheels::default());
        for contact in &contacts.axles {
            ws.rails[contact.axle.vehicle].predicted[contact.axle.wheelset] = contact.irregularity;
        }
        for (c, &(axle, s)) in contacts.on_track.iter().enumerate() {
            ws.u0[c] = AtWheel::sample(&s, &ws.z);
            let (q, qd) = (AtWheel::sample(&s, &ws.q_pred), AtWheel::sample(&s, &ws.v_pred));
            let rail = &mut ws.rails[axle.vehicle].predicted[axle.wheelset];
            *rail = RailMotion::of(q, qd, AtWheel::default(), &contacts.motion).plus(*rail);
        }
        for iv in 0..sys.train.vehicles {
            let (mut xp, mut vp) = (VehicleVector::zeros(), VehicleVector::zeros());
            for k in 0..DOFS {
                let i = vehicle_dof(iv, k);
                (xp[k], vp[k]) = nm.predict(state.x[i], state.xd[i], state.xdd[i]);
            }
            ws.predictors[iv] = (xp, vp);
            ws.forces[iv] = state.inputs.vehicle_forces(iv, &sys.vehicle.secondary);
        }
    }

    /// The law's first linearisation at the predicted compression δ* = V* - W* - r: within O(h²) of
    /// the solution, so that Newton's first iterate usually meets the tolerance.
    fn start_at_prediction(&self, contacts: &mut ContactSet) {
        if !contacts.law.iterates() {
            return;
        }
        for j in 0..contacts.axles.len() {
            let axle = Axle::new(j);
            let v = self.ws.predictors[axle.vehicle].0[wheelset_dof(axle.wheelset)];
            contacts.linearise(j, v - self.ws.rails[axle.vehicle].predicted[axle.wheelset].w);
        }
    }

    /// F for this step's on-track axles (only pairs within the band of A⁻¹ are nonzero; axles are
    /// in track order, so each axle's partners are a contiguous range, and so are the axles of its
    /// own vehicle). A law that reads only the rail's value computes only F0, each symmetric pair
    /// once (see [`Self::value_flexibility_mirrored`]).
    fn flexibility(&mut self, on_track: &[(Axle, Shape)]) {
        self.axle_ranges(on_track);
        let ws = &mut self.ws;
        if ws.derivatives.is_empty() {
            self.value_flexibility_mirrored(on_track);
        } else {
            for (c, (_, l)) in on_track.iter().enumerate() {
                let (lo, hi) = ws.reach[c];
                for (b, (_, k)) in on_track.iter().enumerate().take(hi + 1).skip(lo) {
                    let [f0, f1, f2] = flexibility(&self.inverse, self.span, l, k);
                    ws.values[ws.row_start[c] + b - lo] = f0;
                    ws.derivatives[ws.row_start[c] + b - lo] = [f1, f2];
                }
            }
        }
        let ws = &mut self.ws;
        self.open_layers.correct_flexibility(
            &self.inverse,
            self.span,
            on_track,
            (&ws.reach, &ws.row_start),
            (&mut ws.values, &mut ws.derivatives),
            &mut ws.u0,
        );
    }

    /// For each on-track axle, its partners within the band of A⁻¹, the axles of its own vehicle,
    /// and where its row of F starts.
    fn axle_ranges(&mut self, on_track: &[(Axle, Shape)]) {
        let ws = &mut self.ws;
        let m = on_track.len();
        let reach_dofs = self.inverse.width() + self.span;
        let (mut lo, mut start, mut first_of_vehicle) = (0, 0, 0);
        for c in 0..m {
            let fc = on_track[c].1.first_dof;
            while on_track[lo].1.first_dof > fc + reach_dofs {
                lo += 1;
            }
            let hi = (c..m)
                .take_while(|&b| fc - on_track[b].1.first_dof <= reach_dofs)
                .last()
                .unwrap_or(c);
            if on_track[c].0.vehicle != on_track[first_of_vehicle].0.vehicle {
                first_of_vehicle = c;
            }
            let last_of_vehicle = (c..m)
                .take_while(|&b| on_track[b].0.vehicle == on_track[c].0.vehicle)
                .last()
                .unwrap_or(c);
            ws.own[c] = (first_of_vehicle, last_of_vehicle + 1);
            ws.reach[c] = (lo, hi);
            ws.row_start[c] = start;
            start += hi + 1 - lo;
        }
    }

    /// F0 = Φ A⁻¹ Φᵀ is symmetric: each pair of partners (c, b >= c) is summed once, in c's
    /// order, and written to both rows. It is half the work of summing every pair in its own
    /// order, and the mirrored entry differs from that order's sum by a rounding of the
    /// pair's terms (a test bounds it).
    fn value_flexibility_mirrored(&mut self, on_track: &[(Axle, Shape)]) {
        let ws = &mut self.ws;
        for (c, (_, l)) in on_track.iter().enumerate() {
            let hi = ws.reach[c].1;
            for (b, (_, k)) in on_track.iter().enumerate().take(hi + 1).skip(c) {
                let f0 = value_flexibility(&self.inverse, self.span, l, k);
                ws.values[ws.row_start[c] + b - ws.reach[c].0] = f0;
                ws.values[ws.row_start[b] + c - ws.reach[b].0] = f0;
            }
        }
    }

    /// Each vehicle linked through its wheels' current springs: its blocks and its prediction.
    /// True when any vehicle's blocks changed.
    fn link_vehicles(&mut self, sys: &System, contacts: &ContactSet) -> Result<bool, StepFailure> {
        let ws = &mut self.ws;
        let mut changed = false;
        for iv in 0..sys.train.vehicles {
            changed |= self
                .coupling
                .link(iv, &contacts.springs(iv))
                .map_err(|_| StepFailure::SingularVehicle { vehicle: iv })?;
            ws.blocks[iv] = self.coupling.blocks(iv, &self.nm, &contacts.motion);
            let (xp, vp) = ws.predictors[iv];
            ws.vehicles[iv] = self.coupling.predict(iv, xp, vp, &ws.rails[iv], &ws.forces[iv]);
        }
        Ok(changed)
    }

    /// Factors I + T F on the axles on the track (banded in track order: row a reaches the
    /// partners of its own vehicle's axles).
    fn factor_axles(&mut self, contacts: &ContactSet) -> Result<(), StepFailure> {
        let on_track = &contacts.on_track;
        let m = on_track.len();
        if m == 0 {
            return Ok(());
        }
        let ws = &self.ws;
        let (mut kl, mut ku) = (0, 0);
        for a in 0..m {
            for &(lo, hi) in &ws.reach[ws.own[a].0..ws.own[a].1] {
                (kl, ku) = (kl.max(a.saturating_sub(lo)), ku.max(hi.saturating_sub(a)));
            }
        }
        self.lu.reset(m, kl, ku);
        let derivatives = !ws.derivatives.is_empty();
        for (a, &(j, _)) in on_track.iter().enumerate() {
            self.lu.add(a, a, 1.0);
            let t_all = &ws.blocks[j.vehicle];
            let (first, end) = ws.own[a];
            for (c, (l, _)) in on_track.iter().enumerate().take(end).skip(first) {
                let t = entries(t_all, j.wheelset, l.wheelset);
                let (lo, hi) = ws.reach[c];
                let row = ws.row_start[c]..ws.row_start[c] + hi + 1 - lo;
                if derivatives {
                    for (b, (f0, [f1, f2])) in (lo..).zip(ws.values[row.clone()].iter().zip(&ws.derivatives[row])) {
                        self.lu.add(a, b, t[0] * f0 + t[1] * f1 + t[2] * f2);
                    }
                } else {
                    for (b, f0) in (lo..).zip(&ws.values[row]) {
                        self.lu.add(a, b, t[0] * f0);
                    }
                }
            }
        }
        self.lu.factor().map_err(|e| StepFailure::SingularAxles {
            axle: on_track[e.column].0.index,
        })
    }

    /// g from (I + T F) g = Q + p_known - T u0, then u = u0 + F g under the on-track wheels (its
    /// slope and curvature only for a law that reads them).
    fn solve_axles(&mut self, sys: &System, contacts: &ContactSet) {
        let on_track = &contacts.on_track;
        let m = on_track.len();
        if m == 0 {
            return;
        }
        let ws = &mut self.ws;
        let derivatives = !ws.derivatives.is_empty();
        for (a, &(j, _)) in on_track.iter().enumerate() {
            let t_all = &ws.blocks[j.vehicle];
            let mut rhs = sys.train.axle_load + ws.vehicles[j.vehicle].p_known[j.wheelset];
            let (first, end) = ws.own[a];
            for (c, (l, _)) in on_track.iter().enumerate().take(end).skip(first) {
                let t = entries(t_all, j.wheelset, l.wheelset);
                let u0 = ws.u0[c];
                rhs -= if derivatives {
                    t[0] * u0.value + t[1] * u0.slope + t[2] * u0.curvature
                } else {
                    t[0] * u0.value
                };
            }
            ws.g[a] = rhs;
        }
        self.lu.solve_in_place(&mut ws.g[..m]);
        for (c, &(axle, _)) in on_track.iter().enumerate() {
            let (lo, hi) = ws.reach[c];
            let row = ws.row_start[c]..ws.row_start[c] + hi + 1 - lo;
            let g = &ws.g[lo..=hi];
            let u = if derivatives {
                let mut u = ws.u0[c];
                for ((f0, [f1, f2]), gb) in ws.values[row.clone()].iter().zip(&ws.derivatives[row]).zip(g) {
                    u.value += f0 * gb;
                    u.slope += f1 * gb;
                    u.curvature += f2 * gb;
                }
                u
            } else {
                let mut value = ws.u0[c].value;
                for (f0, gb) in ws.values[row].iter().zip(g) {
                    value += f0 * gb;
                }
                AtWheel {
                    value,
                    ..AtWheel::default()
                }
            };
            ws.rails[axle.vehicle].increment[axle.wheelset] = u;
        }
    }

    /// The vehicles at the end of the step, from the rail under their wheels.
    fn recover_vehicles(&mut self, sys: &System, contacts: &ContactSet) {
        let ws = &mut self.ws;
        for iv in 0..sys.train.vehicles {
            ws.steps[iv] = self
                .coupling
                .recover(iv, &self.nm, &contacts.motion, &ws.vehicles[iv], &ws.rails[iv]);
        }
    }

    /// The law relinearised at every wheel's new compression; true when every wheel was consistent.
    fn relinearise(&mut self, sys: &System, contacts: &mut ContactSet) -> bool {
        if !contacts.law.iterates() {
            return true;
        }
        let tolerance = sys.config.solver.contact_tolerance;
        let mut consistent = true;
        for j in 0..contacts.axles.len() {
            let axle = Axle::new(j);
            let delta = self.compression(axle);
            consistent &= contacts.relinearise(j, delta, tolerance);
        }
        consistent
    }

    /// δ = V - W - r of a wheel from the current iterate (the rail's W + r is its predicted part
    /// plus the increment).
    fn compression(&self, axle: Axle) -> f64 {
        let ws = &self.ws;
        let rail = &ws.rails[axle.vehicle];
        let v = ws.steps[axle.vehicle].x[wheelset_dof(axle.wheelset)];
        v - rail.predicted[axle.wheelset].w - rail.increment[axle.wheelset].value
    }

    /// The axle whose law is furthest from its linearisation (for the message of a failed step).
    fn worst_axle(&self, contacts: &ContactSet) -> usize {
        let q = contacts.axle_load;
        let misfit = |j: usize| {
            let delta = self.compression(Axle::new(j));
            let s = contacts.axles[j].spring;
            (s.offset + s.stiffness * delta - contacts.law.in_series(contacts.axles[j].shape.as_ref()).force(delta, q))
                .abs()
        };
        (0..contacts.axles.len())
            .max_by(|&a, &b| misfit(a).total_cmp(&misfit(b)))
            .unwrap_or(0)
    }

    /// d = z0 + A⁻¹ Φᵀ g (one column of the band of A⁻¹ per shape-function entry: the track's
    /// response to the axle forces is local), the Newmark corrector (the track's flushed and
    /// screened as it is written), the vehicles' new state.
    fn finish(&mut self, sys: &System, contacts: &ContactSet, state: &mut State) -> TrackScreen {
        let ws = &mut self.ws;
        for (a, (_, s)) in contacts.on_track.iter().enumerate() {
            let coefficients = s.n.map(|nb| nb * ws.g[a]);
            self.inverse
                .add_columns(std::array::from_fn(|b| s.dof(b)), coefficients, &mut ws.z);
        }
        let m = contacts.on_track.len();
        self.open_layers.correct_response(&self.inverse, &ws.g[..m], &mut ws.z);
        let track = state.correct_track(sys, &self.nm, [&ws.q_pred, &ws.v_pred, &ws.z]);
        for iv in 0..sys.train.vehicles {
            let step = &ws.steps[iv];
            state.x[vehicle_dofs(iv)].copy_from_slice(step.x.as_slice());
            state.xd[vehicle_dofs(iv)].copy_from_slice(step.xd.as_slice());
            state.xdd[vehicle_dofs(iv)].copy_from_slice(step.xdd.as_slice());
            state.p[vehicle_axles(iv)].copy_from_slice(step.p.as_slice());
        }
        track
    }
}

/// The factor solving in interleaved chunks for a step length in use (dt / 2^k, which runs for
/// many steps), with a warm-up of twice the inverse's decay width (their carries' error dies
/// out); any other length (a call's shortened last step, a retry's substeps) serves a step or a
/// few, which would not pay for laying the chunks out, and keeps the one chain. The choice
/// depends on the step length alone, so a step's bits do not depend on the calls before it.
fn interleaved_for(sys: &System, nm: &Newmark, factor: BandLdlt, width: usize) -> BandLdlt {
    if sys.refinement.is_halving(nm.h) {
        factor.interleaved(2 * width)
    } else {
        factor
    }
}

/// Entry (i, k) of each of a vehicle's blocks [T0, T1, T2], read through a reference (an array's
/// `map` would copy the three 4x4 blocks first: 384 bytes per axle pair, twice a step).
#[inline(always)]
fn entries(blocks: &[Matrix4; 3], i: usize, k: usize) -> [f64; 3] {
    blocks.each_ref().map(|b| b[(i, k)])
}

/// The track's step matrix for one step length factored, the width of the band of its inverse
/// that the step needs, and the bytes that band takes (known before it is allocated): one
/// factorization serves the memory check and the stepper.
pub struct Factored {
    factor: BandLdlt,
    width: usize,
    bytes: usize,
}

impl Factored {
    pub fn new(sys: &System, nm: &Newmark, settings: &SolverSettings) -> Result<Self, SetupError> {
        let a = sys.stepped_matrices().effective(nm, &sys.track.free);
        let factor = BandLdlt::factor_periodic(&a, sys.track.dofs_per_period()).map_err(|e| {
            SetupError::TrackNotPositiveDefinite {
                dof: e.row,
                pivot: e.pivot,
            }
        })?;
        let width = decay_width(&factor, &sys.track, settings.inverse_tolerance);
        let bytes = InverseBand::full_size(factor.dim(), width, band_padding(&sys.track));
        Ok(Self { factor, width, bytes })
    }

    /// Bytes of the band of A⁻¹ for this step.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// Refused if the band of A⁻¹ would take more than `max_inverse_bytes`.
    fn within(self, max_inverse_bytes: usize) -> Result<Self, SetupError> {
        if self.bytes > max_inverse_bytes {
            return Err(SetupError::InverseTooLarge {
                width: self.width,
                dofs: self.factor.dim(),
                bytes: self.bytes,
                limit: max_inverse_bytes,
            });
        }
        Ok(self)
    }
}

/// N_l A⁻¹ N_kᵀ from the stored band of A⁻¹ (zero when the elements are farther apart than the
/// band), summed as in [`flexibility`].
pub(super) fn value_flexibility(inverse: &InverseBand, span: usize, l: &Shape, k: &Shape) -> f64 {
    if l.first_dof.abs_diff(k.first_dof) > inverse.width() + span {
        return 0.0;
    }
    let zn = inverse_times_shape(inverse, l, k);
    let mut f = 0.0;
    for (na, za) in l.n.iter().zip(zn) {
        f += na * za;
    }
    f
}

/// [N_l, N'_l, N''_l] A⁻¹ N_kᵀ from the stored band of A⁻¹ (zero when the elements are farther
/// apart than the band).
pub(super) fn flexibility(inverse: &InverseBand, span: usize, l: &Shape, k: &Shape) -> [f64; 3] {
    if l.first_dof.abs_diff(k.first_dof) > inverse.width() + span {
        return [0.0; 3];
    }
    let zn = inverse_times_shape(inverse, l, k);
    let mut f = [0.0; 3];
    for (a, za) in zn.into_iter().enumerate() {
        f[0] += l.n[a] * za;
        f[1] += l.dn[a] * za;
        f[2] += l.ddn[a] * za;
    }
    f
}

/// (A⁻¹ N_kᵀ) at element l's DOFs: Σ_b A⁻¹[l.dof(a)][k.dof(b)] N_k[b], summed over b in order.
/// The elements are within the band's width plus one element's span of each other, so every
/// entry lies within the band's padding of two spans ([`band_padding`]); an entry beyond the
/// band is a stored zero, whose term leaves the sum as it was (the sums start at +0, so none is
/// ever -0).
#[inline(always)]
fn inverse_times_shape(inverse: &InverseBand, l: &Shape, k: &Shape) -> [f64; 4] {
    let mut zn = [0.0; 4];
    for (a, za) in zn.iter_mut().enumerate() {
        for b in 0..4 {
            *za += inverse.near(l.dof(a), k.dof(b)) * k.n[b];
        }
    }
    zn
}

/// Zeros stored beyond the band of A⁻¹ on either side of its rows: two element spans, so that
/// the flexibility of two elements within the band's width plus a span of each other, and the
/// columns of one element's DOFs, read stored entries only.
fn band_padding(track: &Track) -> usize {
    2 * track.layout.element_span()
}

/// The columns [`decay_width`] probes: the first and last free DOFs and, in the middle of the
/// track, every DOF of one period when a period holds more than one node's.
fn decay_probes(track: &Track, n: usize) -> Vec<usize> {
    let free = &track.free;
    let first = free.iter().position(|&f| f).unwrap_or(0);
    let last = free.iter().rposition(|&f| f).unwrap_or(n - 1);
    let period = track.dofs_per_period();
    let middle = if period > 2 {
        n / 2..(n / 2 + period).min(n)
    } else {
        n / 2..n / 2 + 1
    };
    [first, last].into_iter().chain(middle).collect()
}

/// Distance (in DOFs) beyond which every column of A⁻¹ has decayed below `tolerance` of its
/// peak, probed at both ends and the middle of the track (there at every DOF of one period when
/// a period holds more than one node's: rail, sleeper and ballast DOFs decay differently). The
/// probes' columns are solved side by side, each as one solve of its own.
fn decay_width(factor: &BandLdlt, track: &Track, tolerance: f64) -> usize {
    let n = factor.dim();
    let probes = decay_probes(track, n);
    let mut width = 0;
    let mut columns = vec![[0.0; INVERSE_BLOCK]; n];
    for group in probes.chunks(INVERSE_BLOCK) {
        columns.fill([0.0; INVERSE_BLOCK]);
        for (lane, &probe) in group.iter().enumerate() {
            columns[probe][lane] = 1.0;
        }
        factor.solve_lanes(&mut columns);
        for (lane, &probe) in group.iter().enumerate() {
            let peak = columns.iter().fold(0.0_f64, |m, x| m.max(x[lane].abs()));
            let reach = columns
                .iter()
                .enumerate()
                .filter(|(_, x)| x[lane].abs() > tolerance * peak)
                .map(|(i, _)| i.abs_diff(probe))
                .max()
                .unwrap_or(0);
            width = width.max(reach);
        }
    }
    width + 4
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::Config;
    use crate::model::numerics::banded::same_bits;
    use crate::model::track::{Rail, Support, TrackExtent};

    /// The 8-car train in its window on `support`, with `rail`.
    fn eight_cars_in_the_window(support: Support, rail: Rail) -> Config {
        let mut c = Config {
            vehicles: 8,
            ..Config::default()
        };
        c.track.extent = TrackExtent::Endless;
        (c.track.support, c.track.rail) = (support, rail);
        c
    }

    /// The stepper's track solve (interleaved chunks on half-bands 3 to 6, each started from a
    /// wrong carry twice the inverse's decay width early, four chunks side by side in vector
    /// registers) against the one chain of a fresh factor, for right-hand sides that fill the
    /// track, sit on a chunk boundary, or are one nonzero entry: the 8-car window on the
    /// continuous, two-layer and three-layer supports and the paper's section at dt, and the
    /// windows at dt / 4 (a step in use: chunked), and the section at 0.37 dt (a call's shortened
    /// last step: the one chain). They agree to a rounding of the peak (the chunk
    /// starts' carries have decayed to 1e-34 of it; where the one chain carries a tail below a
    /// rounding of the peak into a chunk, the chunk may round it differently); a chunk started
    /// without its warm-up misses its carry by the whole response.
    #[test]
    fn the_interleaved_track_solve_gives_the_one_chains_results_to_a_rounding() {
        let cases = [
            (
                eight_cars_in_the_window(Support::Continuous, Rail::EulerBernoulli),
                1e-4,
                true,
            ),
            (
                eight_cars_in_the_window(Support::Continuous, Rail::EulerBernoulli),
                2.5e-5,
                true,
            ),
            (
                eight_cars_in_the_window(Support::TwoLayer, Rail::EulerBernoulli),
                1e-4,
                true,
            ),
            (
                eight_cars_in_the_window(Support::TwoLayer, Rail::EulerBernoulli),
                2.5e-5,
                true,
            ),
            (
                eight_cars_in_the_window(Support::ThreeLayer, Rail::EulerBernoulli),
                1e-4,
                true,
            ),
            (
                eight_cars_in_the_window(Support::ThreeLayer, Rail::EulerBernoulli),
                2.5e-5,
                true,
            ),
            (Config::default(), 1e-4, true),
            (Config::default(), 0.37e-4, false),
        ];
        for (config, h, chunked) in cases {
            let sys = System::new(&config).unwrap();
            let nm = Newmark::new(h);
            let stepper = FastStepper::new(&sys, nm, &config.solver, usize::MAX, Band::Whole).unwrap();
            assert_eq!(
                stepper.factor.is_chunked(),
                chunked,
                "{:?}, h = {h}",
                config.track.support
            );
            let one_chain = BandLdlt::factor(&sys.matrices.effective(&nm, &sys.track.free)).unwrap();
            let n = one_chain.dim();
            type Load<'a> = Box<dyn Fn(usize) -> f64 + 'a>;
            let loads: [Load; 3] = [
                Box::new(|i| (0.37 * i as f64).sin() + 0.5 * (0.011 * i as f64).cos()),
                Box::new(move |i| if (n / 4 - 8..n / 4 + 8).contains(&i) { 1e5 } else { 0.0 }),
                Box::new(move |i| if i == n / 2 { -3.0 } else { 0.0 }),
            ];
            for load in &loads {
                let b: Vec<f64> = (0..n).map(load).collect();
                let (mut chunked, mut chain) = (b.clone(), b);
                stepper.factor.solve_in_place(&mut chunked);
                one_chain.solve_in_place(&mut chain);
                let peak = chain.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                let worst = chunked
                    .iter()
                    .zip(&chain)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst <= 1e-4 * f64::EPSILON * peak,
                    "{n} DOFs, h = {h}: {worst:e} of {peak:e}"
                );
            }
        }
    }

    /// F0 summed once per symmetric pair and mirrored against every pair summed in its own order,
    /// for 32 axles at positions that share no offset within their elements, on the 8-car window
    /// (supports 1 and 3) and the paper's section: the entries summed once (b >= c) are that
    /// order's exactly, the mirrored ones (b < c) the same up to a rounding of their own, far
    /// below one of the largest entry (measured: where they differ, 2e-21 of it on the section
    /// and 4e-30 on the window: the pairs that round differently are far apart).
    #[test]
    fn mirrored_flexibility_is_each_pairs_own_sum_to_a_rounding() {
        for config in [
            eight_cars_in_the_window(Support::Continuous, Rail::EulerBernoulli),
            eight_cars_in_the_window(Support::ThreeLayer, Rail::EulerBernoulli),
            Config::default(),
        ] {
            let sys = System::new(&config).unwrap();
            let mut stepper =
                FastStepper::new(&sys, Newmark::new(1e-4), &config.solver, usize::MAX, Band::Whole).unwrap();
            let length = sys.track.length;
            let on_track: Vec<(Axle, Shape)> = (0..32)
                .map(|j| {
                    let x = length * (0.9 - 0.8 * j as f64 / 32.0) - 0.0137 * (j * j) as f64 / 7.0;
                    (Axle::new(j), sys.track.shape_at(x).unwrap())
                })
                .collect();
            stepper.flexibility(&on_track);
            let ws = &stepper.ws;
            let entry = |c: usize, b: usize| ws.values[ws.row_start[c] + b - ws.reach[c].0];
            let own_order =
                |c: usize, b: usize| value_flexibility(&stepper.inverse, stepper.span, &on_track[c].1, &on_track[b].1);
            let mut peak = 0.0_f64;
            for c in 0..32 {
                for b in ws.reach[c].0..=ws.reach[c].1 {
                    peak = peak.max(own_order(c, b).abs());
                }
            }
            let mut worst = 0.0_f64;
            for c in 0..32 {
                let (lo, hi) = ws.reach[c];
                assert!(hi > c && lo < c || c == 0 || c == 31, "axle {c}: partners {lo}..={hi}");
                for b in lo..=hi {
                    let (got, want) = (entry(c, b), own_order(c, b));
                    if b >= c {
                        assert_eq!(got.to_bits(), want.to_bits(), "pair ({c}, {b}) summed once");
                    } else {
                        worst = worst.max((got - want).abs());
                    }
                }
            }
            assert!(
                worst <= 1e-4 * f64::EPSILON * peak,
                "{:?}: {worst:e} of {peak:e}",
                config.track.support
            );
        }
    }

    /// The step matrix factored once per period (its repeated rows copied) against every row
    /// computed, on the paper's section, the 8-car window on the three supports and the
    /// Timoshenko rail, at dt and at a shortened step: the same solves, the same whole band of
    /// A⁻¹ (its repeated rows stored once, in under half the memory) and the same on-demand
    /// rows of A⁻¹ bit for bit, with most rows copied; and the width's probes solved side by side
    /// give the width of one solve per probe.
    #[test]
    fn the_factor_and_rows_computed_once_per_period_are_the_full_ones_bit_for_bit() {
        let cases = [
            Config::default(),
            eight_cars_in_the_window(Support::Continuous, Rail::EulerBernoulli),
            eight_cars_in_the_window(Support::ThreeLayer, Rail::EulerBernoulli),
            eight_cars_in_the_window(Support::TwoLayer, Rail::Timoshenko),
        ];
        for config in &cases {
            let sys = System::new(config).unwrap();
            for h in [1e-4, 0.37e-4] {
                let nm = Newmark::new(h);
                let a = sys.matrices.effective(&nm, &sys.track.free);
                let n = a.dim();
                let periodic = BandLdlt::factor_periodic(&a, sys.track.dofs_per_period()).unwrap();
                let every_row = BandLdlt::factor(&a).unwrap();
                let label = format!("{:?} {:?} {n} DOFs, h = {h}", config.track.support, config.track.rail);
                assert_eq!(every_row.copied_rows(), 0);
                assert!(
                    periodic.copied_rows() > n / 2,
                    "{label}: {} rows copied",
                    periodic.copied_rows()
                );
                for probe in [0, n / 3, n - 1] {
                    let mut b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
                    b[probe] += 1e3;
                    let mut other = b.clone();
                    periodic.solve_in_place(&mut b);
                    every_row.solve_in_place(&mut other);
                    assert!(same_bits(&b, &other), "{label}");
                }
                let width = decay_width(&periodic, &sys.track, config.solver.inverse_tolerance);
                assert_eq!(
                    width,
                    scalar_decay_width(&every_row, &sys.track, config.solver.inverse_tolerance)
                );
                let pad = band_padding(&sys.track);
                let (shared, own) = (periodic.inverse_band(width, pad), every_row.inverse_band(width, pad));
                for j in 0..n {
                    assert!(
                        same_bits(shared.column(j).1, own.column(j).1),
                        "{label}: row {j} of A⁻¹"
                    );
                }
                let (kept, all) = (shared.bytes(), own.bytes());
                assert!(kept * 2 < all, "{label}: {kept} bytes of {all} stored");
                let (mut rows, mut full) = (
                    periodic.inverse_on_demand(width, pad),
                    every_row.inverse_on_demand(width, pad),
                );
                for j in (0..n).rev() {
                    periodic.fill_inverse_rows(&mut rows, j);
                    every_row.fill_inverse_rows(&mut full, j);
                }
                for j in 0..n {
                    assert!(same_bits(rows.column(j).1, full.column(j).1), "{label}: row {j} of A⁻¹");
                }
            }
        }
    }

    /// decay_width as one solve per probe.
    fn scalar_decay_width(factor: &BandLdlt, track: &Track, tolerance: f64) -> usize {
        let n = factor.dim();
        let mut width = 0;
        for probe in decay_probes(track, n) {
            let mut column = vec![0.0; n];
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
}
