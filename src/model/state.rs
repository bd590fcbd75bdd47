//! Everything that evolves: the track and vehicle vectors, the contact forces and states, the
//! train's motion, and time as a count of internal steps. A `State` and the [`System`] it was
//! built for determine the whole future of a simulation; the FMU saves and restores exactly this.
//! The state a run starts from (the static equilibrium, model.md 2d) is built in [`super::start`].

use super::contact::ContactSet;
use super::inputs::{self, Inputs};
use super::limits::{MAX_TRAIN_ACCELERATION, MAX_VEHICLES};
use super::numerics::avx::avx_twin;
use super::numerics::newmark::Newmark;
use super::system::System;
use super::track::window::Window;
use super::train::TrainMotion;
use super::vehicle::DOFS;
use serde::{Deserialize, Serialize};

/// Time as t = origin + steps dt: whole internal steps are counted, not summed, so a run lands on
/// the same instants however a host slices it into communication steps that are multiples of dt.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The start, or the end of the latest shortened step (a point off the dt grid), s.
    #[serde(with = "super::serde_bits")]
    pub origin: f64,
    /// Whole internal steps since `origin`.
    pub steps: u64,
}

impl Clock {
    pub fn time(&self, dt: f64) -> f64 {
        self.origin + self.steps as f64 * dt
    }
}

/// The furthest a restored clock may be: 2^53 steps (counted exactly in a double) and 2^41 s
/// (twice the FMU's latest startTime), beyond any run.
const MAX_CLOCK_STEPS: u64 = 1 << 53;
const MAX_CLOCK_TIME: f64 = (1u64 << 41) as f64;

/// `to` <- `from`. A forward copy whose destination lies 8 to 24 bytes past its source modulo
/// 4 KiB runs about 20 times slower on the cores measured (each load waits on the store just
/// before it, whose address matches its low 12 bits): 1.2 us instead of 50 ns for a track vector
/// of the paper's section, three of them per call. Such a pair is copied from its end, four
/// entries at a time, where the stores never precede a load of the same low address bits.
fn copy_unaliased(to: &mut [f64], from: &[f64]) {
    assert_eq!(to.len(), from.len(), "state copy: vectors of different lengths");
    let ahead = (to.as_ptr() as usize).wrapping_sub(from.as_ptr() as usize) % 4096;
    if !(1..32).contains(&ahead) {
        return to.copy_from_slice(from);
    }
    let rest = to.len() % 4;
    for (t, f) in to[rest..].rchunks_exact_mut(4).zip(from[rest..].rchunks_exact(4)) {
        let block: [f64; 4] = f.try_into().expect("chunks of four");
        t.copy_from_slice(&block);
    }
    to[..rest].copy_from_slice(&from[..rest]);
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub clock: Clock,
    pub motion: TrainMotion,
    /// Track DOFs q, q̇, q̈ (2 per node).
    #[serde(with = "super::serde_bits::vec")]
    pub q: Vec<f64>,
    #[serde(with = "super::serde_bits::vec")]
    pub qd: Vec<f64>,
    #[serde(with = "super::serde_bits::vec")]
    pub qdd: Vec<f64>,
    /// Vehicle DOFs x, ẋ, ẍ (10 per vehicle).
    #[serde(with = "super::serde_bits::vec")]
    pub x: Vec<f64>,
    #[serde(with = "super::serde_bits::vec")]
    pub xd: Vec<f64>,
    #[serde(with = "super::serde_bits::vec")]
    pub xdd: Vec<f64>,
    /// Dynamic contact force P per axle.
    #[serde(with = "super::serde_bits::vec")]
    pub p: Vec<f64>,
    /// Whether each axle's wheel is on the rail.
    pub in_contact: Vec<bool>,
    /// The host's inputs, held until it sets them again.
    pub inputs: Inputs,
    /// The endless track's window: its rear end is this many periods along the route (0 for the
    /// section). A whole number, so a restored window is always on the route's period grid.
    #[serde(default)]
    pub window_start: i64,
    /// The step in use is solver.dt / 2^refinement (model.md 5; `refinement`). It depends
    /// on the speeds the train has run at (hysteresis), so it is state.
    #[serde(default)]
    pub refinement: u32,
}

impl State {
    /// Whether this state fits the system (every vector of the right length).
    pub fn fits(&self, sys: &System) -> Result<(), String> {
        let (nq, nx, np) = (sys.track.dofs(), DOFS * sys.train.vehicles, sys.train.axles());
        let ok = [&self.q, &self.qd, &self.qdd].iter().all(|v| v.len() == nq)
            && [&self.x, &self.xd, &self.xdd].iter().all(|v| v.len() == nx)
            && self.p.len() == np
            && self.in_contact.len() == np
            && self.inputs.actuator.len() == MAX_VEHICLES;
        if ok {
            Ok(())
        } else {
            Err(format!(
                "state does not fit this configuration: expected {nq} track, {nx} vehicle and {np} axle values, and inputs for {MAX_VEHICLES} vehicles"
            ))
        }
    }

    /// No NaN or infinity anywhere (finite values whose sum overflows are far outside any
    /// physical state, and count as non-finite too).
    pub fn is_finite(&self) -> bool {
        self.all_but_track_finite() && [&self.q, &self.qd, &self.qdd].iter().all(|v| sum_is_finite(v))
    }

    /// [`Self::is_finite`] but for the track's vectors.
    fn all_but_track_finite(&self) -> bool {
        let m = &self.motion;
        let scalars = [
            self.clock.origin,
            m.x_front,
            m.x_carry,
            m.speed,
            m.acceleration,
            self.inputs.train_acceleration,
        ];
        scalars.iter().all(|x| x.is_finite())
            && self.inputs.actuator.iter().flatten().all(|x| x.is_finite())
            && [&self.x, &self.xd, &self.xdd, &self.p].iter().all(|v| sum_is_finite(v))
    }

    /// The invariants the laws keep, which a crafted state may break: the clock within reach, the
    /// inputs within the setters' ranges, a train that never runs backwards and has reached its
    /// speed and position with at most the largest acceleration, and contact flags as the law
    /// sets them (wheels lift off only under a one-way law, and then carry nothing).
    pub fn check(&self, sys: &System) -> Result<(), String> {
        let dt = sys.config.solver.dt;
        let t = self.clock.time(dt);
        if !(self.clock.origin >= 0.0 && self.clock.steps <= MAX_CLOCK_STEPS && t <= MAX_CLOCK_TIME) {
            return Err(format!(
                "the state's clock (origin {} s, {} steps of {} s) is beyond any run: at most 2^53 steps and 2^41 s",
                self.clock.origin, self.clock.steps, dt
            ));
        }
        let field = |f: &str| format!("the state's {f}");
        inputs::check_train_acceleration(&field("train.acceleration"), self.inputs.train_acceleration)
            .and_then(|()| inputs::check_train_acceleration(&field("acceleration"), self.motion.acceleration))
            .map_err(|e| e.to_string())?;
        for f in self.inputs.actuator.iter().flatten() {
            inputs::check_actuator_force(&field("actuator.F"), *f).map_err(|e| e.to_string())?;
        }
        let m = &self.motion;
        let (v0, x0, a) = (sys.config.speed, sys.config.x0, MAX_TRAIN_ACCELERATION);
        // A relative slack of 1e-9 for the rounding of a long run's sums.
        let slack = |x: f64| 1e-9 * (1.0 + x.abs());
        let fastest = v0 + a * t;
        if !(m.speed >= 0.0 && m.speed <= fastest + slack(fastest)) {
            return Err(format!(
                "the state's train speed {} m/s is outside [0, {}] m/s, what speed = {} m/s and |train.acceleration| <= {} m/s2 reach in {} s",
                m.speed, fastest, v0, a, t
            ));
        }
        let farthest = x0 + v0 * t + 0.5 * a * t * t;
        if !(m.x_front >= x0 - slack(x0) && m.x_front <= farthest + slack(farthest)) {
            return Err(format!(
                "the state's train.x_front = {} m is outside [{}, {}] m, where train.x0 = {} m, speed = {} m/s and |train.acceleration| <= {} m/s2 take it in {} s",
                m.x_front, x0, farthest, x0, v0, a, t
            ));
        }
        if m.x_carry.abs() > 4.0 * f64::EPSILON * (1.0 + m.x_front.abs()) {
            return Err(format!(
                "the state's position carry {} m is more than the rounding of train.x_front",
                m.x_carry
            ));
        }
        let q = sys.train.axle_load;
        let lifts = sys.law.lifts_off();
        for (j, (&on, &p)) in self.in_contact.iter().zip(&self.p).enumerate() {
            let carries_nothing = lifts && (p + q).abs() <= 1e-9 * q;
            if !on && !carries_nothing {
                return Err(format!(
                    "the state has wheelset {} off the rail with P = {} N; under {} contact a wheel {}",
                    j + 1,
                    p,
                    sys.law.describe(),
                    if lifts {
                        "off the rail carries nothing (P = -Q)"
                    } else {
                        "never lifts off"
                    }
                ));
            }
        }
        Ok(())
    }

    /// The wheels' contact set for a step from this state to the train's `motion`: the rail under
    /// each wheel of the track this state is on, its irregularity, and the contact flags it
    /// starts from.
    pub fn update_contacts(&self, sys: &System, contacts: &mut ContactSet, motion: &TrainMotion) {
        contacts.update(
            (&sys.track, sys.origin(self.window_start)),
            &sys.train,
            &sys.irregularity,
            motion,
            &self.in_contact,
        );
    }

    /// How far the state's contact forces are from what the law gives at its displacements, in
    /// axle loads, and its wheels from the rail under the rigid law, m (the worst axle of each):
    /// the solvers leave both at round-off (`contact_tolerance` for the nonlinear law), so a
    /// crafted state with a force its displacements do not explain shows here. `contacts` is
    /// scratch (every step rebuilds it).
    pub fn contact_misfit(&self, sys: &System, contacts: &mut ContactSet) -> ContactMisfit {
        self.update_contacts(sys, contacts, &self.motion);
        let q = sys.train.axle_load;
        let mut misfit = ContactMisfit {
            tension: (f64::NEG_INFINITY, 0),
            ..ContactMisfit::default()
        };
        for c in &contacts.axles {
            let rail = c.shape.map_or(0.0, |s| s.interpolate(&self.q)) + c.irregularity.w;
            let delta = self.x[c.axle.dof()] - rail;
            let (j, p) = (c.axle.index, self.p[c.axle.index]);
            if sys.law.is_constraint() {
                worse(&mut misfit.gap, delta.abs(), j);
            } else {
                let law = sys.law.in_series(c.shape.as_ref());
                worse(&mut misfit.force, (p - law.force(delta, q)).abs() / q, j);
            }
            if sys.law.lifts_off() && self.in_contact[j] {
                worse(&mut misfit.tension, -(q + p) / q, j);
            }
        }
        misfit
    }

    /// The end of an internal step of h: values below the solver's `flush_below` flushed to zero
    /// ([`Self::flush_tiny`]), then the state checked finite ([`Self::is_finite`]) and within its
    /// bounds ([`Self::beyond_bounds`]), with their verdicts. The track's vectors (nearly all of the
    /// state) are flushed and screened in one pass: a deflection and velocity within their
    /// (finite) bounds are finite, and so is their sum, so a step that passes the screen (every
    /// step but a failing one) needs no second look; one that does not gets the full checks.
    /// `track` says whether the stepper's end-of-step pass ([`Self::correct_track`]) has already
    /// flushed and screened the track's vectors.
    pub fn settle(&mut self, sys: &System, h: f64, track: TrackScreen) -> Result<(), Unsettled> {
        let tiny = sys.config.solver.flush_below;
        let screened = match track {
            TrackScreen::Done { within } => within,
            TrackScreen::Pending => {
                let track = [&mut self.q, &mut self.qd, &mut self.qdd];
                settle_track(track, &sys.dof_bounds.track, tiny, h)
            }
        };
        for v in [&mut self.x, &mut self.xd, &mut self.xdd, &mut self.p] {
            flush(v, tiny);
        }
        if screened && self.all_but_track_finite() && self.vehicles_within(sys, h) {
            return Ok(());
        }
        if !self.is_finite() {
            return Err(Unsettled::NonFinite);
        }
        self.beyond_bounds(sys, h)
            .map_or(Ok(()), |out| Err(Unsettled::Beyond(out)))
    }

    avx_twin! {
        /// The track's end of an internal step of nm.h from its predictors (q*, q̇*) and increment d:
        /// the Newmark corrector, flushed and screened as [`Self::settle`] would flush and screen it,
        /// in the one pass that writes it (the track's vectors are read once per step, not twice).
        pub fn correct_track / correct_track_avx => correct_track_any
            ([&mut] self, sys: &System, nm: &Newmark, predicted: [&[f64]; 3]) -> TrackScreen
    }

    #[inline(always)]
    fn correct_track_any(&mut self, sys: &System, nm: &Newmark, [q_pred, v_pred, d]: [&[f64]; 3]) -> TrackScreen {
        let (tiny, bound) = (sys.config.solver.flush_below, &sys.dof_bounds.track[..]);
        let end = |x_pred, v_pred, d| {
            let (w, v, a) = nm.correct(x_pred, v_pred, d);
            [flushed(w, tiny), flushed(v, tiny), flushed(a, tiny)]
        };
        let n = bound.len();
        let whole = n - n % 4;
        let mut screen = Screen::default();
        let from = (q_pred[..whole].chunks_exact(4))
            .zip(v_pred[..whole].chunks_exact(4))
            .zip(d[..whole].chunks_exact(4));
        let to = (self.q[..whole].chunks_exact_mut(4))
            .zip(self.qd[..whole].chunks_exact_mut(4))
            .zip(self.qdd[..whole].chunks_exact_mut(4));
        for ((((xp, vp), dk), ((w, v), a)), limit) in from.zip(to).zip(bound.chunks_exact(4)) {
            // Screened from registers, not read back from the stores (whose 8-byte writes a
            // vector load cannot forward from).
            let (mut w4, mut v4, mut a4) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            for k in 0..4 {
                [w4[k], v4[k], a4[k]] = end(xp[k], vp[k], dk[k]);
            }
            screen.add(&w4, &v4, &a4, limit, nm.h);
            for (to, from) in [(w, &w4), (v, &v4), (a, &a4)] {
                to.copy_from_slice(from);
            }
        }
        for i in whole..n {
            [self.q[i], self.qd[i], self.qdd[i]] = end(q_pred[i], v_pred[i], d[i]);
        }
        TrackScreen::Done {
            within: screen.verdict([&self.q, &self.qd, &self.qdd], bound, whole, nm.h),
        }
    }

    /// Sets every value below `tiny` in magnitude to zero (see `SolverSettings::flush_below`).
    pub fn flush_tiny(&mut self, tiny: f64) {
        for v in [
            &mut self.q,
            &mut self.qd,
            &mut self.qdd,
            &mut self.x,
            &mut self.xd,
            &mut self.xdd,
            &mut self.p,
        ] {
            flush(v, tiny);
        }
    }

    /// The first kind of response beyond the system's physical bounds (each DOF against its own),
    /// at the DOF furthest beyond its bound: displacements and contact forces, then velocities
    /// that would carry a DOF across its whole displacement bound within one internal step of h.
    pub fn beyond_bounds(&self, sys: &System, h: f64) -> Option<OutOfBounds> {
        let b = &sys.dof_bounds;
        let at = |quantity| {
            move |(index, value, bound)| OutOfBounds {
                quantity,
                index,
                value,
                bound,
            }
        };
        let (track, vehicles) = (b.track.iter().copied(), b.vehicles.iter().copied());
        worst_beyond(&self.q, track.clone(), 1.0)
            .map(at(Bounded::RailDeflection))
            .or_else(|| worst_beyond(&self.x, vehicles.clone(), 1.0).map(at(Bounded::VehicleDisplacement)))
            .or_else(|| worst_beyond(&self.p, std::iter::repeat(sys.bounds.force), 1.0).map(at(Bounded::ContactForce)))
            .or_else(|| worst_beyond(&self.qd, track, h).map(at(Bounded::RailVelocity)))
            .or_else(|| worst_beyond(&self.xd, vehicles, h).map(at(Bounded::VehicleVelocity)))
    }

    /// [`Self::beyond_bounds`] finds nothing beyond among the vehicles' DOFs and contact forces.
    fn vehicles_within(&self, sys: &System, h: f64) -> bool {
        let vehicles = sys.dof_bounds.vehicles.iter().copied();
        worst_beyond(&self.x, vehicles.clone(), 1.0).is_none()
            && worst_beyond(&self.p, std::iter::repeat(sys.bounds.force), 1.0).is_none()
            && worst_beyond(&self.xd, vehicles, h).is_none()
    }

    /// Copies `other` into this state without allocating (both fit the same system).
    pub fn copy_from(&mut self, other: &State) {
        self.clock = other.clock;
        self.motion = other.motion;
        for (to, from) in [
            (&mut self.q, &other.q),
            (&mut self.qd, &other.qd),
            (&mut self.qdd, &other.qdd),
            (&mut self.x, &other.x),
            (&mut self.xd, &other.xd),
            (&mut self.xdd, &other.xdd),
            (&mut self.p, &other.p),
        ] {
            copy_unaliased(to, from);
        }
        self.in_contact.copy_from_slice(&other.in_contact);
        self.inputs.actuator.copy_from_slice(&other.inputs.actuator);
        self.inputs.train_acceleration = other.inputs.train_acceleration;
        self.window_start = other.window_start;
        self.refinement = other.refinement;
    }

    /// Moves the endless track's window forward by one period (model.md 2c): every track vector
    /// shifted back by one period's DOFs, the entering period undeformed and at rest.
    pub fn shift_window(&mut self, window: &Window, free: &[bool]) {
        for v in [&mut self.q, &mut self.qd, &mut self.qdd] {
            window.shift(free, v);
        }
        self.window_start += 1;
    }
}

/// Keeps the larger (value, axle); a NaN value counts as the larger.
fn worse(worst: &mut (f64, usize), value: f64, axle: usize) {
    if value > worst.0 || value.is_nan() {
        *worst = (value, axle);
    }
}

/// [`State::contact_misfit`]: each the worst (value, axle).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactMisfit {
    /// |P - P_law(δ)| / Q (the Hertz laws).
    pub force: (f64, usize),
    /// |V - W - r|, m (rigid contact).
    pub gap: (f64, usize),
    /// -R / Q of a wheel marked on the rail under a one-way law (tension if > 0).
    pub tension: (f64, usize),
}

/// The quantities whose size is bounded, each indexed as in its state vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bounded {
    RailDeflection,
    VehicleDisplacement,
    ContactForce,
    RailVelocity,
    VehicleVelocity,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfBounds {
    pub quantity: Bounded,
    pub index: usize,
    pub value: f64,
    pub bound: f64,
}

/// (index, |value|, bound) of the entry of `v` furthest beyond its bound, if any is beyond. The
/// scan runs after every step, so it looks for the worst only once something is beyond. Each
/// entry is compared as |v| * scale against its bound (a velocity times the step against a
/// displacement bound: no division per entry), and reported as |v| against bound / scale.
fn worst_beyond(v: &[f64], bounds: impl Iterator<Item = f64> + Clone, scale: f64) -> Option<(usize, f64, f64)> {
    // One pass without an early exit (it vectorizes); a NaN counts as beyond.
    let beyond = v
        .iter()
        .zip(bounds.clone())
        .fold(false, |any, (x, bound)| any | (x.abs() * scale > bound) | x.is_nan());
    if !beyond {
        return None;
    }
    v.iter()
        .zip(bounds)
        .enumerate()
        .map(|(i, (x, bound))| (i, x.abs(), bound / scale))
        .max_by(|a, b| (a.1 / a.2).total_cmp(&(b.1 / b.2)))
}

/// Why [`State::settle`] refused a step's end.
#[derive(Clone, Debug, PartialEq)]
pub enum Unsettled {
    NonFinite,
    Beyond(OutOfBounds),
}

fn flush(v: &mut [f64], tiny: f64) {
    for x in v.iter_mut() {
        *x = flushed(*x, tiny);
    }
}

/// A select, not a branch: the loops vectorize.
#[inline(always)]
fn flushed(x: f64, tiny: f64) -> f64 {
    if x.abs() < tiny {
        0.0
    } else {
        x
    }
}

/// The track's vectors flushed and screened in one pass (see [`Screen`]).
fn settle_track([q, qd, qdd]: [&mut Vec<f64>; 3], bound: &[f64], tiny: f64, h: f64) -> bool {
    let n = bound.len();
    let whole = n - n % 4;
    let mut screen = Screen::default();
    let rows = q[..whole]
        .chunks_exact_mut(4)
        .zip(qd[..whole].chunks_exact_mut(4))
        .zip(qdd[..whole].chunks_exact_mut(4))
        .zip(bound.chunks_exact(4));
    for (((w, v), a), limit) in rows {
        for x in [&mut *w, &mut *v, &mut *a] {
            for xk in x.iter_mut() {
                *xk = flushed(*xk, tiny);
            }
        }
        screen.add(w, v, a, limit, h);
    }
    for i in whole..n {
        (q[i], qd[i], qdd[i]) = (flushed(q[i], tiny), flushed(qd[i], tiny), flushed(qdd[i], tiny));
    }
    screen.verdict([q, qd, qdd], bound, whole, h)
}

/// The screen of the track's flushed end-of-step values, four DOFs at a time (straight-line code
/// that vectorizes): whether every deflection and every velocity times h is within its DOF's
/// bound (a NaN is not), and the velocities' and accelerations' running sums.
#[derive(Default)]
struct Screen {
    outside: [bool; 4],
    sums: [[f64; 4]; 2],
}

impl Screen {
    #[inline(always)]
    fn add(&mut self, w: &[f64], v: &[f64], a: &[f64], limit: &[f64], h: f64) {
        for k in 0..4 {
            self.outside[k] |= !((w[k].abs() <= limit[k]) & (v[k].abs() * h <= limit[k]));
            self.sums[0][k] += v[k];
            self.sums[1][k] += a[k];
        }
    }

    /// The verdict once the chunks up to `whole` are added, the last DOFs (fewer than four)
    /// screened one by one: true when every DOF is within its bound and the velocities and
    /// accelerations sum as [`sum_is_finite`] sums them to finite numbers (the deflections' sum is
    /// at most the DOFs times their bound).
    fn verdict(&self, [q, qd, qdd]: [&[f64]; 3], bound: &[f64], whole: usize, h: f64) -> bool {
        let n = bound.len();
        let mut within = !self.outside.contains(&true);
        for i in whole..n {
            within &= (q[i].abs() <= bound[i]) & (qd[i].abs() * h <= bound[i]);
        }
        let tails: [f64; 2] = [qd[whole..n].iter().sum(), qdd[whole..n].iter().sum()];
        within
            && self
                .sums
                .iter()
                .zip(tails)
                .all(|(acc, tail)| (acc[0] + acc[1] + acc[2] + acc[3] + tail).is_finite())
    }
}

/// Whether a step's end has had its track's vectors flushed and screened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackScreen {
    /// By the stepper as it wrote them ([`State::correct_track`]), with the screen's verdict.
    Done { within: bool },
    /// Not yet: [`State::settle`] does it.
    Pending,
}

/// Four running sums, so that the additions do not wait on each other.
fn sum_is_finite(v: &[f64]) -> bool {
    let mut acc = [0.0; 4];
    let chunks = v.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    (acc[0] + acc[1] + acc[2] + acc[3] + tail).is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::numerics::avx::twins;

    /// The copy is exact whichever way it runs: destinations 0 to 40 bytes past the source modulo
    /// 4 KiB (8 to 24: copied from the end), lengths around the four-entry blocks.
    #[test]
    fn a_copy_from_its_end_copies_what_a_forward_copy_does() {
        let from: Vec<f64> = (0..402).map(|i| (0.37 * i as f64).sin()).collect();
        let mut to = vec![7.0; 402 + 1024];
        for ahead in [0, 8, 16, 24, 40] {
            for n in [0, 1, 3, 4, 5, 402] {
                to.fill(7.0);
                let past = (to.as_ptr() as usize).wrapping_sub(from.as_ptr() as usize) % 4096;
                let start = (ahead + 4096 - past) % 4096 / 8;
                copy_unaliased(&mut to[start..start + n], &from[..n]);
                assert_eq!(&to[start..start + n], &from[..n], "{ahead} bytes ahead, {n} entries");
                let others = to[..start].iter().chain(&to[start + n..]);
                assert!(
                    others.into_iter().all(|&v| v == 7.0),
                    "{ahead} bytes ahead, {n} entries"
                );
            }
        }
    }

    #[test]
    fn a_state_with_nan_and_infinity_serializes_and_reads_back_bit_for_bit() {
        let s = State {
            clock: Clock { origin: 0.5, steps: 7 },
            motion: TrainMotion {
                speed: f64::NAN,
                ..TrainMotion::start(1.0, 0.0)
            },
            q: vec![f64::NAN, f64::INFINITY, -0.0, 1e-310],
            qd: vec![],
            qdd: vec![],
            x: vec![f64::NEG_INFINITY],
            xd: vec![],
            xdd: vec![],
            p: vec![3.5],
            in_contact: vec![true],
            inputs: Inputs {
                actuator: vec![[f64::NAN, 1.0]],
                train_acceleration: -0.5,
            },
            window_start: -3,
            refinement: 2,
        };
        let back: State = serde_json::from_slice(&serde_json::to_vec(&s).unwrap()).unwrap();
        assert_eq!(
            back.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            s.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(back.motion.speed.is_nan() && back.x[0] == f64::NEG_INFINITY && back.clock == s.clock);
        assert!(!back.is_finite());
    }

    /// The paper scenario's system and its start.
    fn paper_start() -> (System, State) {
        use crate::model::config::Config;
        use crate::model::contact::ContactSet;
        let sys = System::new(&Config::default()).unwrap();
        let mut contacts = ContactSet::new(sys.law, sys.train.axles(), sys.train.axle_load);
        let start = State::at_start(&sys, &mut contacts, &Inputs::zero());
        (sys, start)
    }

    /// The three separate passes [`State::settle`] replaces: flush, finiteness, bounds.
    fn settled_by_three_passes(state: &mut State, sys: &System, h: f64) -> Result<(), Unsettled> {
        state.flush_tiny(sys.config.solver.flush_below);
        if !state.is_finite() {
            return Err(Unsettled::NonFinite);
        }
        state
            .beyond_bounds(sys, h)
            .map_or(Ok(()), |out| Err(Unsettled::Beyond(out)))
    }

    #[test]
    fn one_settling_pass_gives_the_three_passes_verdicts_and_state() {
        let (sys, start) = paper_start();
        let (n, h) = (start.q.len(), 1e-4);
        assert!(n % 4 != 0, "{n} DOFs: the last ones are a tail");
        let bound = |i: usize| sys.dof_bounds.track[i];
        type Perturbation<'a> = Box<dyn Fn(&mut State) + 'a>;
        let cases: Vec<(&str, Perturbation)> = vec![
            ("as it starts", Box::new(|_| {})),
            (
                "tiny values, flushed",
                Box::new(move |s| (s.q[5], s.qd[n - 1], s.x[2]) = (1e-160, -1e-170, 1e-155)),
            ),
            ("a NaN deflection", Box::new(|s| s.q[7] = f64::NAN)),
            ("a NaN velocity in the tail", Box::new(move |s| s.qd[n - 1] = f64::NAN)),
            ("an infinite acceleration", Box::new(|s| s.qdd[3] = f64::INFINITY)),
            (
                "finite values whose sum overflows",
                Box::new(|s| (s.qdd[4], s.qdd[8]) = (1e308, 1e308)),
            ),
            (
                "a deflection beyond its bound",
                Box::new(move |s| s.q[9] = -1.5 * bound(9)),
            ),
            (
                "two, the worst reported",
                Box::new(move |s| (s.q[9], s.q[n - 2]) = (1.5 * bound(9), 3.0 * bound(n - 2))),
            ),
            (
                "a rail velocity beyond the bound over h",
                Box::new(move |s| s.qd[10] = 2.0 * bound(10) / h),
            ),
            (
                "a velocity within it",
                Box::new(move |s| s.qd[10] = 0.5 * bound(10) / h),
            ),
            ("a vehicle beyond", Box::new(|s| s.x[1] = 1e3)),
            ("a contact force beyond", Box::new(|s| s.p[0] = 1e12)),
        ];
        for (name, perturb) in &cases {
            let (mut once, mut thrice) = (start.clone(), start.clone());
            perturb(&mut once);
            perturb(&mut thrice);
            let verdict = once.settle(&sys, h, TrackScreen::Pending);
            assert_eq!(verdict, settled_by_three_passes(&mut thrice, &sys, h), "{name}");
            let bits = |s: &State| {
                [&s.q, &s.qd, &s.qdd, &s.x, &s.p].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            };
            assert_eq!(bits(&once), bits(&thrice), "{name}");
            let expect_ok = matches!(*name, "as it starts" | "tiny values, flushed" | "a velocity within it");
            assert_eq!(verdict.is_ok(), expect_ok, "{name}: {verdict:?}");
        }
    }

    /// The fused end-of-step pass (corrector, flush, screen) against the corrector followed by
    /// settle's own track pass: the same vectors bit for bit and the same verdicts, for ends that
    /// pass, flush, are not finite or leave their bounds (in the whole chunks and in the tail).
    #[test]
    fn the_fused_corrector_gives_the_corrector_then_settle_bit_for_bit() {
        let (sys, start) = paper_start();
        let (n, h) = (start.q.len(), 1e-4);
        let nm = Newmark::new(h);
        let bound = |i: usize| sys.dof_bounds.track[i];
        let wave = |i: usize, f: f64| 1e-6 * (f * i as f64).sin();
        let ends = || {
            [
                (0..n).map(|i| wave(i, 0.3)).collect::<Vec<f64>>(),
                (0..n).map(|i| wave(i, 0.7)).collect(),
                (0..n).map(|i| 1e-3 * wave(i, 1.1)).collect(),
            ]
        };
        type Perturbation<'a> = Box<dyn Fn(&mut [Vec<f64>; 3]) + 'a>;
        let cases: Vec<(&str, Perturbation)> = vec![
            ("within", Box::new(|_| {})),
            (
                // Every input of DOF 5 (a whole chunk) and of the last DOF (the tail) tiny, so
                // that their corrected q, q̇, q̈ are below flush_below.
                "tiny, flushed",
                Box::new(move |[q, v, d]| {
                    for i in [5, n - 1] {
                        (q[i], v[i], d[i]) = (1e-160, -1e-170, 1e-166);
                    }
                }),
            ),
            ("a NaN increment", Box::new(|[_, _, d]| d[7] = f64::NAN)),
            (
                "a NaN velocity in the tail",
                Box::new(move |[_, v, _]| v[n - 1] = f64::NAN),
            ),
            (
                "accelerations whose sum overflows",
                Box::new(|[_, _, d]| (d[4], d[8]) = (1e300, 1e300)),
            ),
            ("a deflection beyond", Box::new(move |[q, _, _]| q[9] = -1.5 * bound(9))),
            (
                "a tail deflection beyond",
                Box::new(move |[q, _, _]| q[n - 2] = 3.0 * bound(n - 2)),
            ),
            (
                "a velocity beyond",
                Box::new(move |[_, v, _]| v[10] = 2.0 * bound(10) / h),
            ),
        ];
        for (name, perturb) in &cases {
            let mut from = ends();
            perturb(&mut from);
            let [q_pred, v_pred, d] = &from;
            let mut apart = start.clone();
            nm.correct_all(q_pred, v_pred, d, &mut apart.q, &mut apart.qd, &mut apart.qdd);
            let want = apart.settle(&sys, h, TrackScreen::Pending);
            let predicted = [&q_pred[..], v_pred, d];
            let corrected = |kernel: &dyn Fn(&mut State) -> TrackScreen| {
                let mut fused = start.clone();
                let track = kernel(&mut fused);
                let verdict = fused.settle(&sys, h, track);
                (fused, verdict)
            };
            for (twin, (fused, verdict)) in twins!(
                corrected(&|s| s.correct_track_any(&sys, &nm, predicted)),
                corrected(&|s| s.correct_track_avx(&sys, &nm, predicted))
            ) {
                assert_eq!(verdict, want, "{name}, {twin}");
                let bits = |s: &State| [&s.q, &s.qd, &s.qdd].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
                assert_eq!(bits(&fused), bits(&apart), "{name}, {twin}");
                if *name == "tiny, flushed" {
                    for i in [5, n - 1] {
                        assert_eq!([fused.q[i], fused.qd[i], fused.qdd[i]], [0.0; 3], "DOF {i} flushed");
                    }
                }
                assert_eq!(
                    verdict.is_ok(),
                    matches!(*name, "within" | "tiny, flushed"),
                    "{name}: {verdict:?}"
                );
            }
        }
    }

    #[test]
    fn time_counts_steps_instead_of_summing_them() {
        let c = Clock {
            origin: 0.0,
            steps: 30_000,
        };
        // 30 000 steps of 1e-4 s are 3 s: the double nearest to 3 (the product rounds once), where
        // a running sum of the steps would have drifted by 1.9e-12 s.
        assert_eq!(c.time(1e-4), 3.0);
        let summed = (0..30_000).fold(0.0_f64, |t, _| t + 1e-4);
        assert!((summed - 3.0).abs() > 1e-12, "the sum drifts: {summed}");
        // An origin (a restored or reset clock) is added once, not step by step.
        let later = Clock {
            origin: 2.0,
            steps: 10_000,
        };
        assert_eq!(later.time(1e-4), 3.0);
    }
}
