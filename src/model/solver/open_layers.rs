//! Voided sleepers in the fast step as a low-rank correction (model.md 2e: a few voided sleepers
//! cost a low-rank correction, not a refactorization every step).
//!
//! The stepper factors the track with every voided layer bearing, with no offset (A: the route's
//! k, c under each voided sleeper, as if it had no gap), so that its factor and band of A⁻¹ depend
//! on the route's stiffnesses under the window alone, never on which layers bear. The layers that
//! are open in the step's bearing set are taken out of it: each is a spring-damper on its
//! compression e = sᵀ q whose Newmark stiffness κ = k + a1 c is rank one, so the step's matrix is
//!
//!   A_t = A - S D Sᵀ,  D = diag(κ),  A_t⁻¹ = A⁻¹ + A⁻¹ S C⁻¹ Sᵀ A⁻¹,  C = D⁻¹ - Sᵀ A⁻¹ S
//!
//! (Woodbury; C is r x r for r open layers and banded: layers farther apart than the band of A⁻¹
//! do not couple; it is positive definite exactly when A_t is). The step reads A_t⁻¹ in three
//! places, each corrected here:
//! - the free response z0 = A_t⁻¹ b0:  z0 += A⁻¹ S C⁻¹ (Sᵀ z0) (under the axles at once, on the
//!   whole track with the next);
//! - the flexibility under the axles F = Φ A_t⁻¹ Φᵀ:  F += W C⁻¹ Wᵀ, W = Φ A⁻¹ S (and its Φ', Φ''
//!   rows for a law that reads the rail's slope and curvature);
//! - the axles' response A_t⁻¹ Φᵀ g:  += A⁻¹ S C⁻¹ Wᵀ g.
//!
//! C is formed and factored when the open set changes (r² entries of the band of A⁻¹); a step
//! costs r dot products, a solve with C, r columns of the band of A⁻¹ added to the track vector
//! and, for each axle within reach of an open layer, its W and one more solve with C: linear
//! in r. The load b0 is the all-bearing track's (whose rows repeat over a uniform stretch: the
//! periodic product), the open layers' terms taken out of it, plus the bearing ones' offsets.

use super::fast::{flexibility, value_flexibility};
use super::SetupError;
use crate::model::numerics::banded::{BandLdlt, InverseBand};
use crate::model::numerics::banded_lu::BandedLu;
use crate::model::numerics::newmark::Newmark;
use crate::model::rail::AtWheel;
use crate::model::system::System;
use crate::model::track::Shape;
use crate::model::train::Axle;

/// The open voided layers of the current bearing set and what the step needs of them.
#[derive(Clone, Debug)]
pub struct OpenLayers {
    /// The open layers C is factored for: each compression's shape, k and c.
    layers: Vec<(Shape, f64, f64)>,
    /// The layers of the step being set up, compared with `layers`.
    incoming: Vec<(Shape, f64, f64)>,
    /// Whether C is factored for `layers` with this stepper's factor.
    formed: bool,
    capacitance: BandedLu,
    /// The most layers and the widest band the capacitance's workspace holds.
    room: (usize, usize),
    /// Per on-track axle, the open layers within its reach (a range of `layers`).
    near: Vec<(usize, usize)>,
    /// W: [N, N', N''] A⁻¹ s_l of axle c and open layer l at w[c r + l] (for l in near[c]).
    w: Vec<[f64; 3]>,
    /// C⁻¹ W0ᵀ: axle c's column at y[c r..(c + 1) r] (unset for an axle with no layer near).
    y: Vec<f64>,
    /// r scratch values.
    t: Vec<f64>,
    /// C⁻¹ Sᵀ z0 of the step's free response.
    h0: Vec<f64>,
}

impl OpenLayers {
    pub fn new() -> Self {
        Self {
            layers: Vec::new(),
            incoming: Vec::new(),
            formed: false,
            capacitance: BandedLu::with_capacity(0),
            room: (0, 0),
            near: Vec::new(),
            w: Vec::new(),
            y: Vec::new(),
            t: Vec::new(),
            h0: Vec::new(),
        }
    }

    /// The stepper's factor changed (a renewed stepper): C is formed again before the next step.
    pub fn forget(&mut self) {
        self.formed = false;
    }

    /// Takes the open layers of `sys`'s bearing set for a step of nm; when they are not those C
    /// was factored for, forms and factors C (the band of A⁻¹ filled at their DOFs first when it
    /// is computed on demand). Allocates only when the open layers outnumber any set before.
    pub fn follow(
        &mut self,
        sys: &System,
        nm: &Newmark,
        factor: &BandLdlt,
        inverse: &mut InverseBand,
        span: usize,
    ) -> Result<(), SetupError> {
        self.incoming.clear();
        if let Some((voids, bearing)) = &sys.voids {
            self.incoming.extend(voids.open_layers(bearing));
        }
        if self.formed && self.incoming == self.layers {
            return Ok(());
        }
        std::mem::swap(&mut self.incoming, &mut self.layers);
        let r = self.layers.len();
        if r > self.t.len() {
            self.t.resize(r, 0.0);
            self.h0.resize(r, 0.0);
        }
        if !inverse.is_complete() {
            for (s, ..) in &self.layers {
                for b in 0..2 {
                    factor.fill_inverse_rows(inverse, s.dof(b));
                }
            }
        }
        let formed = self.form_capacitance(inverse, span, nm.a1);
        self.formed = formed.is_ok();
        formed
    }

    /// C = D⁻¹ - Sᵀ A⁻¹ S, factored (D = diag(k + a1 c)).
    fn form_capacitance(&mut self, inverse: &InverseBand, span: usize, a1: f64) -> Result<(), SetupError> {
        let r = self.layers.len();
        if r == 0 {
            return Ok(());
        }
        let reach = inverse.width() + span;
        let near = |i: usize, j: usize| self.layers[i].0.first_dof.abs_diff(self.layers[j].0.first_dof) <= reach;
        let band = (0..r)
            .map(|i| (i..r).take_while(|&j| near(i, j)).last().unwrap_or(i) - i)
            .max()
            .unwrap_or(0);
        if r > self.room.0 || band > self.room.1 {
            self.room = (r.max(self.room.0), band.max(self.room.1));
            self.capacitance = BandedLu::with_band(self.room.0, self.room.1, self.room.1);
        }
        self.capacitance.reset(r, band, band);
        for i in 0..r {
            let (si, k, c) = &self.layers[i];
            self.capacitance.add(i, i, 1.0 / (k + a1 * c));
            for j in i.saturating_sub(band)..(i + band + 1).min(r) {
                let g = value_flexibility(inverse, span, si, &self.layers[j].0);
                self.capacitance.add(i, j, -g);
            }
        }
        self.capacitance
            .factor()
            .map_err(|e| SetupError::TrackNotPositiveDefinite {
                dof: self.layers[e.column].0.first_dof,
                pivot: 0.0,
            })
    }

    /// b += S (K Sᵀ q* + C Sᵀ q̇*): the Newmark load of the track with every layer bearing made
    /// that of the bearing set (an open layer pushes on nothing).
    pub fn correct_load(&self, q_pred: &[f64], v_pred: &[f64], b: &mut [f64]) {
        for (s, k, c) in &self.layers {
            s.spread(k * s.interpolate(q_pred) + c * s.interpolate(v_pred), b);
        }
    }

    /// h0 = C⁻¹ Sᵀ z0 for z0 = A⁻¹ b0: A_t⁻¹ b0 = z0 + A⁻¹ S h0, whose columns are added in
    /// `correct_response` together with the axles' (one pass); until then the step reads z0 only
    /// under the axles, which `correct_flexibility` corrects.
    pub fn take_free_response(&mut self, z: &[f64]) {
        let r = self.layers.len();
        if r == 0 {
            return;
        }
        for (h, (s, ..)) in self.h0.iter_mut().zip(&self.layers) {
            *h = s.interpolate(z);
        }
        self.capacitance.solve_in_place(&mut self.h0[..r]);
    }

    /// F += W C⁻¹ Wᵀ on the stored pairs of the on-track axles (row c holds the axles
    /// reach[c].0..=reach[c].1 from row_start[c]; `derivatives` empty for a law that reads only
    /// the rail's value), and u0 += W h0 under them. Beyond the stored pairs the correction has
    /// decayed with A⁻¹ itself.
    pub fn correct_flexibility(
        &mut self,
        inverse: &InverseBand,
        span: usize,
        on_track: &[(Axle, Shape)],
        (reach, row_start): (&[(usize, usize)], &[usize]),
        (values, derivatives): (&mut [f64], &mut [[f64; 2]]),
        u0: &mut [AtWheel],
    ) {
        let (r, m) = (self.layers.len(), on_track.len());
        if r == 0 || m == 0 {
            return;
        }
        if self.near.len() < m || self.w.len() < m * r {
            self.near.resize(m.max(self.near.len()), (0, 0));
            self.w.resize(m * r, [0.0; 3]);
            self.y.resize(m * r, 0.0);
        }
        let distance = inverse.width() + span;
        for (c, (_, s)) in on_track.iter().enumerate() {
            let lo = self
                .layers
                .partition_point(|(l, ..)| l.first_dof + distance < s.first_dof);
            let hi = self
                .layers
                .partition_point(|(l, ..)| l.first_dof <= s.first_dof + distance);
            self.near[c] = (lo, hi.max(lo));
            let y = &mut self.y[c * r..(c + 1) * r];
            y.fill(0.0);
            let w = &mut self.w[c * r + lo..c * r + hi];
            let u = &mut u0[c];
            for (((w, y), (l, ..)), h) in w
                .iter_mut()
                .zip(&mut y[lo..hi])
                .zip(&self.layers[lo..hi])
                .zip(&self.h0[lo..hi])
            {
                *w = flexibility(inverse, span, s, l);
                *y = w[0];
                u.value += w[0] * h;
                u.slope += w[1] * h;
                u.curvature += w[2] * h;
            }
            if lo < hi {
                self.capacitance.solve_in_place(y);
            }
        }
        for c in 0..m {
            let (lo, hi) = self.near[c];
            if lo == hi {
                continue;
            }
            let (first, last) = reach[c];
            for b in first..=last {
                if self.near[b].0 == self.near[b].1 {
                    continue;
                }
                let y = &self.y[b * r..(b + 1) * r];
                let mut f = [0.0; 3];
                for (w, y) in self.w[c * r + lo..c * r + hi].iter().zip(&y[lo..hi]) {
                    f = std::array::from_fn(|k| f[k] + w[k] * y);
                }
                let at = row_start[c] + b - first;
                values[at] += f[0];
                if let Some(d) = derivatives.get_mut(at) {
                    (d[0], d[1]) = (d[0] + f[1], d[1] + f[2]);
                }
            }
        }
    }

    /// z += A⁻¹ S (h0 + C⁻¹ Wᵀ g): from z = A⁻¹ (b0 + Φᵀ g) to the response of the track without
    /// the open layers, A_t⁻¹ (b0 + Φᵀ g), to the free response and the axles' forces g (on-track
    /// order) at once.
    pub fn correct_response(&mut self, inverse: &InverseBand, g: &[f64], z: &mut [f64]) {
        let r = self.layers.len();
        if r == 0 {
            return;
        }
        // C⁻¹ Wᵀ g = Σ_c y_c g_c (y_c = C⁻¹ W0_cᵀ, formed in correct_flexibility): no solve here.
        self.t[..r].copy_from_slice(&self.h0[..r]);
        for (c, &gc) in g.iter().enumerate() {
            if self.near[c].0 == self.near[c].1 {
                continue;
            }
            for (t, y) in self.t.iter_mut().zip(&self.y[c * r..(c + 1) * r]) {
                *t += y * gc;
            }
        }
        for ((s, ..), &t) in self.layers.iter().zip(&self.t) {
            inverse.add_columns(std::array::from_fn(|b| s.dof(b)), s.n.map(|nb| nb * t), z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fast::{Band, FastStepper};
    use crate::model::config::Probes;
    use crate::model::contact::ContactSet;
    use crate::model::numerics::newmark::Newmark;
    use crate::model::state::State;
    use crate::model::{Config, ContactModel, Simulation, Support, TrackConfig};

    const SPACING: f64 = 0.625;

    /// Ten voided sleepers 50..=59, gaps 0.3 and 0.6 mm in turn (the wheels close some, not all).
    fn route() -> String {
        let mut text = String::from("x,gap\n");
        for i in 50..60 {
            let x = (i as f64 + 0.5) * SPACING;
            let g = if i % 2 == 0 { 3e-4 } else { 6e-4 };
            text += &format!("{},{g}\n{},0\n", x - 0.1, x + 0.1);
        }
        text
    }

    /// Two vehicles at 40 m/s over a dip onto the voids, on a 60 m section of `support`.
    fn passing(support: Support, contact: ContactModel, route: &str) -> Config {
        let mut c = Config {
            vehicles: 2,
            speed: 40.0,
            x0: 55.0,
            contact,
            track: TrackConfig {
                length: 75.0,
                support,
                route: route.to_string(),
                ..Default::default()
            },
            probes: Probes::at(&[10.0, 30.0, 50.0]),
            ..Default::default()
        };
        c.rail.dip_depth = 1e-3;
        c.rail.dip_x = 30.0;
        c
    }

    /// Today's reassembly path for the step the simulation just took from `before`: a stepper
    /// factored from the matrices of the bearing set it converged to (their open layers left out),
    /// with no correction.
    fn reassembled_step(sim: &Simulation, before: &State, h: f64) -> State {
        let mut sys = sim.system().clone();
        (sys.all_bearing, sys.voids) = (None, None);
        let mut stepper = FastStepper::new(&sys, Newmark::new(h), &sys.config.solver, usize::MAX, Band::Whole).unwrap();
        let mut contacts = ContactSet::new(sys.law, sys.train.axles(), sys.train.axle_load);
        let mut state = before.clone();
        let motion = state.motion.advanced(h, state.inputs.train_acceleration);
        state.update_contacts(&sys, &mut contacts, &motion);
        stepper.advance(&sys, &mut contacts, &mut state).unwrap();
        state
    }

    /// Over a passage of two vehicles across ten voids, every step of the fast solver with the
    /// open layers as a low-rank correction equals the step of a stepper refactored for the
    /// bearing set it converged to, to a rounding: the track's state to 1e-14 of its peak and the
    /// wheel forces to 1e-14 Q (measured up to 2.1e-16 and 1.1e-16; the rigid law's, from the
    /// wheelsets' accelerations, to 1e-12 Q, measured 1.8e-14); two-way and one-way contact and the
    /// rigid law (which reads the rail's slope and curvature: F's derivative rows) on supports 2
    /// and 3, the layers closing under the wheels and opening again.
    #[test]
    fn the_low_rank_step_equals_the_refactored_step_over_a_void_passage() {
        let path = std::env::temp_dir().join(format!("traintrack-open-layers-{}.csv", std::process::id()));
        std::fs::write(&path, route()).unwrap();
        for support in [Support::TwoLayer, Support::ThreeLayer] {
            for contact in [
                ContactModel::TwoWayHertz,
                ContactModel::OneWayHertz,
                ContactModel::Rigid,
            ] {
                let mut sim = Simulation::new(&passing(support, contact, &path.to_string_lossy())).unwrap();
                let q = sim.config().axle_load();
                let (mut worst_q, mut worst_p, mut changes, mut open_near) = (0.0_f64, 0.0_f64, 0, 0);
                let mut last = sim.system().voids.as_ref().unwrap().1.clone();
                for step in 0..3000 {
                    let before = sim.state().clone();
                    sim.step(1e-4).unwrap();
                    let bearing = &sim.system().voids.as_ref().unwrap().1;
                    changes += usize::from(*bearing != last);
                    last.clone_from(bearing);
                    if step % 4 != 0 || bearing.iter().all(|&b| b) {
                        continue;
                    }
                    open_near += 1;
                    let oracle = reassembled_step(&sim, &before, 1e-4);
                    let s = sim.state();
                    let peak = oracle.q.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                    for (a, b) in s.q.iter().zip(&oracle.q) {
                        worst_q = worst_q.max((a - b).abs() / peak);
                    }
                    for (a, b) in s.p.iter().zip(&oracle.p) {
                        worst_p = worst_p.max((a - b).abs() / q);
                    }
                }
                eprintln!("{support:?} {contact:?}: track {worst_q:e} of peak, forces {worst_p:e} Q; {changes} bearing changes, {open_near} steps compared");
                assert!(
                    changes >= 10 && open_near > 100,
                    "{support:?} {contact:?}: {changes} changes"
                );
                // The rigid law's force comes from the wheelset's acceleration: a0 times a rounding.
                let force_tolerance = if contact == ContactModel::Rigid { 1e-12 } else { 1e-14 };
                assert!(
                    worst_q < 1e-14 && worst_p < force_tolerance,
                    "{support:?} {contact:?}: {worst_q:e}, {worst_p:e}"
                );
            }
        }
        std::fs::remove_file(path).unwrap();
    }
}
