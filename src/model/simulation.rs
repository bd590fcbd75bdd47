//! `Simulation`: the door between the physics and the FMI layer. A thin driver: it builds the
//! [`System`] and the initial [`State`], advances by any h > 0 (whole internal steps of dt, then
//! one shortened step), answers the responses, and saves and restores the state.
//!
//! Each internal step: the train's motion at the end of the step, then the [`ContactSet`] there,
//! then the solver; a step whose result leaves the physical bounds is an error, and a failed call
//! leaves the simulation exactly as it was before it.

use super::config::Config;
use super::contact::ContactSet;
use super::inputs::Inputs;
use super::irregularity::ProfilePoints;
use super::response::{self, BodyResponse, SleeperResponse, TrackPoint, VehicleResponse, WheelsetResponse};
use super::solver::{Band, SetupError, StepFailure, Steppers};
use super::state::{Bounded, Clock, ContactMisfit, OutOfBounds, State, TrackScreen, Unsettled};
use super::system::System;
use super::track::window::RouteUnderWindow;
use super::track::Support;
use super::track::{RouteTable, TrackMatrices, Voids};
use super::validation::{number, ConfigError};
use super::vehicle::DOFS;
use std::fmt;

/// A step that could not be taken.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// h was not a finite positive number.
    BadStepSize(f64),
    /// h would take more internal steps (of dt, the finest step the call uses) than one call may.
    TooManySubsteps {
        h: f64,
        steps: f64,
        dt_used: f64,
        dt: f64,
        limit: u64,
    },
    /// h would take more work (internal steps x track DOFs x cost factor) than one call may.
    TooMuchWork {
        h: f64,
        work: f64,
        limit: f64,
        longest: f64,
    },
    /// The train would accelerate past the largest speed the model runs at (`speed`'s max).
    TooFast {
        h: f64,
        acceleration: f64,
        from: f64,
        to: f64,
        limit: f64,
    },
    /// The state became non-finite (NaN or infinity) at time t.
    NonFinite { time: f64 },
    /// The linear system of the step is singular (data far outside the physical range).
    Singular { time: f64, what: String },
    /// The contact law's iteration did not converge, not even in `substeps` substeps.
    NotConverged {
        time: f64,
        axle: usize,
        substeps: u32,
        cause: String,
    },
    /// The set of bearing layers under voided sleepers kept changing within a step, not even
    /// settling in `substeps` substeps (model.md 2e).
    BearingNotConverged {
        time: f64,
        sleepers_x: Vec<f64>,
        iterations: usize,
        substeps: u32,
        dt: f64,
    },
    /// The train's speed left the range in which the contact law is stable with this step.
    Unstable { time: f64, speed: f64, dt: f64, limit: f64 },
    /// The train reached a speed at which even the finest internal step, dt / 2^max_refinement,
    /// moves it more than 1/10 of the shortest irregularity.
    Unresolved {
        time: f64,
        speed: f64,
        field: &'static str,
        length: f64,
        finest: f64,
    },
    /// A response left the physical bounds at time t: the integration has diverged.
    Diverged {
        time: f64,
        quantity: String,
        value: f64,
        bound: f64,
        cause: String,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadStepSize(h) => write!(f, "step size h = {} must be a finite number > 0", number(*h)),
            Self::TooManySubsteps {
                h,
                steps,
                dt_used,
                dt,
                limit,
            } => write!(
                f,
                "step size h = {} s needs {} internal steps of solver.dt_used = {} s (solver.dt = {} s); at most {limit} are taken in one call: use shorter communication steps",
                number(*h),
                number(*steps),
                number(*dt_used),
                number(*dt)
            ),
            Self::TooMuchWork { h, work, limit, longest } => write!(
                f,
                "step size h = {} s needs {} units of work (internal steps x track DOFs x the solver's cost factor); at most {} are done in one call (about 40 s on a typical machine): split it into steps of at most {} s",
                number(*h),
                number(*work),
                number(*limit),
                number(*longest)
            ),
            Self::TooFast {
                h,
                acceleration,
                from,
                to,
                limit,
            } => write!(
                f,
                "step size h = {} s with train.acceleration = {} m/s2 would take the train from {} m/s to {} m/s, beyond the largest speed the model runs at, {} m/s (speed's range [0, {}]): hold the speed there with train.acceleration = 0",
                number(*h),
                number(*acceleration),
                number(*from),
                number(*to),
                number(*limit),
                number(*limit)
            ),
            Self::NonFinite { time } => write!(f, "the solution became non-finite at t = {} s", number(*time)),
            Self::Singular { time, what } => write!(f, "singular step system at t = {} s: {what}", number(*time)),
            Self::NotConverged {
                time,
                axle,
                substeps,
                cause,
            } => {
                write!(f, "the contact law did not converge at t = {} s at axle {} (also in {substeps} substeps): {cause}", number(*time), axle + 1)
            }
            Self::BearingNotConverged {
                time,
                sleepers_x,
                iterations,
                substeps,
                dt,
            } => write!(
                f,
                "the voided sleepers' bearing set did not converge at t = {} s in {iterations} solves of the step (also in {substeps} substeps): the layers under the sleepers at {} (track.route's gap) keep opening and closing within the step; likely cause: a layer damping so large that it stops the sleeper within a step of solver.dt = {} s (use a shorter solver.dt or a smaller damping)",
                number(*time),
                super::solver::sleepers_at(sleepers_x),
                number(*dt)
            ),
            Self::Unstable { time, speed, dt, limit } => write!(
                f,
                "at t = {} s the train reached {} m/s, where rigid contact is stable only with steps up to {} s (solver.dt = {} s): use a shorter solver.dt or a lower speed",
                number(*time),
                number(*speed),
                number(*limit),
                number(*dt)
            ),
            Self::Unresolved {
                time,
                speed,
                field,
                length,
                finest,
            } => write!(
                f,
                "at t = {} s the train reached {} m/s, where even the finest internal step, {} s, moves it more than 1/{} of {field} = {} m: use a longer irregularity or a lower speed",
                number(*time),
                number(*speed),
                number(*finest),
                super::irregularity::STEPS_PER_IRREGULARITY,
                number(*length)
            ),
            Self::Diverged { time, quantity, value, bound, cause } => write!(
                f,
                "the response diverged at t = {} s: {quantity} reached {}, beyond the physical bound {}; likely cause: {cause}",
                number(*time),
                number(*value),
                number(*bound)
            ),
        }
    }
}

impl std::error::Error for StepError {}

/// How far above `speed`'s max a step may end, relative (rounding of the accelerated speed).
const SPEED_SLACK: f64 = 1e-9;

#[derive(Clone, Debug)]
pub struct Simulation {
    system: System,
    state: State,
    /// The state at the start of the current call, to return to when a step fails.
    saved: State,
    contacts: ContactSet,
    steppers: Steppers,
    /// Whether the host has heard that the train passed the random profile's period.
    repeat_told: bool,
    /// When and at what speed the step in use last changed during the current call (told once).
    step_change: Option<(f64, f64)>,
    /// The route's data under the endless track's window, which its matrices were assembled
    /// from (None without a route or on the section).
    route_window: Option<RouteUnderWindow>,
    /// Whether the steppers were built for matrices the window has since left (rebuilt before
    /// the next step: the one set-up a shift onto a changing stretch costs).
    stale_steppers: bool,
    /// The state at the start of an internal step over voided sleepers, to solve it again from
    /// with another set of bearing layers; and the set a solve ends with.
    void_start: State,
    bearing_found: Vec<bool>,
}

impl Simulation {
    /// The simulation of `config` at its initial state (a measured profile read from its file).
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        Self::with(config, System::new(config)?)
    }

    /// The simulation of `config` with the measured profile's points and the route's rows of an
    /// FMU state, to restore that state into: no file is read.
    pub fn from_state(
        config: &Config,
        points: Option<&ProfilePoints>,
        route: Option<&RouteTable>,
    ) -> Result<Self, ConfigError> {
        Self::with(config, System::from_state(config, points, route)?)
    }

    fn with(config: &Config, mut system: System) -> Result<Self, ConfigError> {
        let mut contacts = ContactSet::new(system.law, system.train.axles(), system.train.axle_load);
        let state = start_over_voids(&mut system, &mut contacts, &Inputs::zero())?;
        let route_window = match (&system.window, &system.route) {
            (Some(window), Some(route)) => {
                Some(RouteUnderWindow::new(window, route, &config.track, state.window_start))
            }
            _ => None,
        };
        let steppers =
            Steppers::new(&system, in_use_band(route_window.as_ref())).map_err(|e| setup_error(config, e))?;
        Ok(Self {
            route_window,
            stale_steppers: false,
            void_start: state.clone(),
            bearing_found: Vec::with_capacity(system.track.sleepers()),
            saved: state.clone(),
            system,
            state,
            contacts,
            steppers,
            repeat_told: false,
            step_change: None,
        })
    }

    pub fn config(&self) -> &Config {
        &self.system.config
    }

    pub fn system(&self) -> &System {
        &self.system
    }

    pub fn time(&self) -> f64 {
        self.state.clock.time(self.system.config.solver.dt)
    }

    /// Whether a step of h would be taken (checked before anything changes): at most
    /// `max_substeps_per_call` internal steps of the finest size the call will use, and at most
    /// `max_work_per_call` units of work, the internal steps' and the window shifts'.
    pub fn check_step(&self, h: f64) -> Result<(), StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::BadStepSize(h));
        }
        let settings = &self.system.config.solver;
        let (speed, end) = self.speeds_over(h);
        // The internal steps' speeds round (1e-13 of it after 5000 steps), so a train
        // accelerated to the bound may stand a few ulps above it: a relative slack of 1e-9.
        let (_, fastest, _) = super::limits::range("speed").expect("speed is a Real parameter");
        if end > fastest * (1.0 + SPEED_SLACK) {
            return Err(StepError::TooFast {
                h,
                acceleration: self.state.inputs.train_acceleration,
                from: speed,
                to: end,
                limit: fastest,
            });
        }
        let k = self.finest_over(speed.max(end), self.time())?;
        let pieces = (1u64 << k) as f64;
        let steps = settings.substeps(h) * pieces;
        if steps > settings.max_substeps_per_call as f64 {
            return Err(StepError::TooManySubsteps {
                h,
                steps,
                dt_used: self.system.refinement.step(k),
                dt: settings.dt,
                limit: settings.max_substeps_per_call,
            });
        }
        let dofs = self.system.track.dofs() as f64;
        let per_step = dofs * settings.cost_factor(self.system.law.iterates());
        // A shift moves three track vectors by one period: about one DOF step's work per DOF.
        let shift_work = dofs * self.window_shifts(h);
        let work = steps * per_step + shift_work;
        if work > settings.max_work_per_call {
            let per_dt = pieces * per_step + shift_work / settings.substeps(h).max(1.0);
            return Err(StepError::TooMuchWork {
                h,
                work,
                limit: settings.max_work_per_call,
                longest: (settings.max_work_per_call / per_dt).floor() * settings.dt,
            });
        }
        Ok(())
    }

    /// The train's speed now and after h with the input acceleration held (the speeds between
    /// lie between them).
    fn speeds_over(&self, h: f64) -> (f64, f64) {
        let motion = &self.state.motion;
        (
            motion.speed,
            motion.advanced(h, self.state.inputs.train_acceleration).speed,
        )
    }

    /// The finest refinement a call can use whose fastest speed is `fastest`: the one in use, or
    /// the one that speed needs (hysteresis only coarsens).
    fn finest_over(&self, fastest: f64, time: f64) -> Result<u32, StepError> {
        let needed = self
            .system
            .refinement
            .needed(fastest)
            .ok_or_else(|| self.unresolved(time, fastest))?;
        Ok(needed.max(self.state.refinement))
    }

    /// How many times the endless track's window shifts, at most, in a call of h (0 for the
    /// section): one per period travelled, and one more for where the train stands in a period.
    fn window_shifts(&self, h: f64) -> f64 {
        let Some(window) = &self.system.window else { return 0.0 };
        let motion = &self.state.motion;
        let travel = motion.advanced(h, self.state.inputs.train_acceleration).x_front - motion.x_front;
        (travel / window.period).ceil() + 1.0
    }

    /// Advances by h > 0: whole internal steps of dt and one shortened last step if needed.
    /// On an error the simulation is left as it was before the call.
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        self.check_step(h)?;
        self.saved.copy_from(&self.state);
        self.step_change = None;
        let result = self.take_steps(h);
        if result.is_err() {
            self.state.copy_from(&self.saved);
            self.carry_route(self.state.window_start);
            self.sync_voids();
            self.step_change = None;
        }
        result
    }

    /// Advances like [`Simulation::step`] and tells whether the train came to a stand during it
    /// (braked by a negative `train.acceleration`, it stands; it never runs backwards).
    pub fn step_noting_stop(&mut self, h: f64) -> Result<Option<Stop>, StepError> {
        let moving = !self.state.motion.standing();
        self.step(h)?;
        Ok((moving && self.state.motion.standing()).then(|| Stop {
            x_front: self.x_front(),
            acceleration: self.state.inputs.train_acceleration,
        }))
    }

    fn take_steps(&mut self, h: f64) -> Result<(), StepError> {
        let settings = &self.system.config.solver;
        let (dt, plan) = (settings.dt, settings.plan(h));
        let start = self.time();
        for _ in 0..plan.whole {
            self.advance_refined(dt)?;
            self.state.clock.steps += 1;
        }
        if plan.rest > 0.0 {
            self.advance_refined(plan.rest)?;
            // A point off the dt grid: the clock counts whole steps from here on.
            self.state.clock = Clock {
                origin: start + h,
                steps: 0,
            };
        }
        Ok(())
    }

    /// A step of h <= dt (a whole one, or the shortened last one of a call) as internal steps of
    /// the size in use (model.md 5), that size chosen first for the speeds over this step. With
    /// no refinement it is one internal step of h, as it always was.
    fn advance_refined(&mut self, h: f64) -> Result<(), StepError> {
        let start = self.time();
        self.follow_speed(h, start)?;
        let pieces = self.system.refinement.pieces(h, self.state.refinement);
        let piece = h / pieces as f64;
        for i in 1..=pieces {
            self.advance(piece, start + i as f64 * piece)?;
        }
        Ok(())
    }

    /// The step in use re-chosen for the faster of the speeds at the start and the end of the
    /// coming step of h (an accelerating train is resolved before it gets there).
    fn follow_speed(&mut self, h: f64, time: f64) -> Result<(), StepError> {
        let motion = &self.state.motion;
        let speed = motion
            .speed
            .max(motion.advanced(h, self.state.inputs.train_acceleration).speed);
        let refinement = &self.system.refinement;
        let k = refinement
            .choose(self.state.refinement, speed)
            .ok_or_else(|| self.unresolved(time, speed))?;
        if k != self.state.refinement {
            self.state.refinement = k;
            self.step_change = Some((time, speed));
        }
        Ok(())
    }

    fn unresolved(&self, time: f64, speed: f64) -> StepError {
        let refinement = &self.system.refinement;
        let (field, length) = refinement.shortest.unwrap_or(("", 0.0));
        StepError::Unresolved {
            time,
            speed,
            field,
            length,
            finest: refinement.step(refinement.max),
        }
    }

    /// One internal step of length h ending at `time`: the train's motion, the contact set, then
    /// the solver. A step whose contact iteration does not converge is retried as shorter substeps.
    fn advance(&mut self, h: f64, time: f64) -> Result<(), StepError> {
        self.follow_train(h);
        let track = match self.solve_over_voids(h) {
            Err(StepFailure::NotConverged { .. } | StepFailure::BearingNotConverged { .. }) => {
                self.substeps(h, time)?;
                TrackScreen::Pending
            }
            other => other.map_err(|e| self.failure(time, e))?,
        };
        match self.state.settle(&self.system, h, track) {
            Ok(()) => Ok(()),
            Err(Unsettled::NonFinite) => Err(StepError::NonFinite { time }),
            Err(Unsettled::Beyond(out)) => Err(self.diverged(time, out)),
        }
    }

    /// `retry_substeps` steps of h / retry_substeps (from the state at the start of the step,
    /// which a failed solve leaves untouched).
    fn substeps(&mut self, h: f64, time: f64) -> Result<(), StepError> {
        let n = self.system.config.solver.retry_substeps;
        for _ in 0..n {
            self.solve_over_voids(h / n as f64).map_err(|e| self.failure(time, e))?;
            self.state.flush_tiny(self.system.config.solver.flush_below);
        }
        Ok(())
    }

    /// The endless track's window moved forward by whole periods, between internal steps, while
    /// the front axle would end the next step within the margin of its front end (model.md 2c).
    /// Inside the call's rollback: a failed call restores the window with the rest of the state.
    fn follow_train(&mut self, h: f64) {
        let Some(window) = &self.system.window else { return };
        let end = self
            .state
            .motion
            .advanced(h, self.state.inputs.train_acceleration)
            .x_front;
        while window.must_shift(self.state.window_start, end) {
            self.state.shift_window(window, &self.system.track.free);
        }
        self.carry_route(self.state.window_start);
    }

    /// The window's track assembled again for the window at `start` when the route's data under
    /// it differ from those its matrices have (model.md 2e); where more than the gaps differ, the
    /// steppers follow before the next step (where only the voids moved, the fast stepper's
    /// low-rank correction follows them). Over a stretch whose data repeat nothing is done.
    fn carry_route(&mut self, start: i64) {
        let sys = &mut self.system;
        let (Some(under), Some(window), Some(route)) = (&mut self.route_window, &sys.window, &sys.route) else {
            return;
        };
        let changed = under.follow(window, route, &sys.config.track, start);
        let origin = window.origin(start);
        if changed.support && sys.all_bearing.is_some() {
            sys.all_bearing = Some(TrackMatrices::new(
                &sys.track,
                &sys.config.track,
                Some(route),
                origin,
                None,
            ));
        }
        if changed.any() {
            sys.voids = sys.route.as_ref().and_then(|route| {
                Voids::new(&sys.track, &sys.config.track, route, origin).map(|v| {
                    let mut bearing = vec![false; v.voids.len()];
                    v.bearing(&self.state.q, &self.state.qd, &mut bearing);
                    (v, bearing)
                })
            });
            assemble(sys, origin);
        }
        self.stale_steppers |= changed.support;
    }

    /// The voided layers the matrices hold as bearing set to those the state gives (after a
    /// restore or a rolled-back call, so that the instance is as the state says).
    fn sync_voids(&mut self) {
        let Some((voids, bearing)) = &mut self.system.voids else {
            return;
        };
        self.bearing_found.resize(voids.voids.len(), false);
        voids.bearing(&self.state.q, &self.state.qd, &mut self.bearing_found);
        if *bearing != self.bearing_found {
            bearing.copy_from_slice(&self.bearing_found);
            let origin = self.system.matrices.origin;
            assemble(&mut self.system, origin);
        }
    }

    /// One internal step over voided sleepers (model.md 2e): solved for the bearing layers of
    /// the step's start, then again from the start for the set the end state gives, until the
    /// two agree (each solve iterates the wheels' contact set inside it).
    fn solve_over_voids(&mut self, h: f64) -> Result<TrackScreen, StepFailure> {
        let Some((voids, bearing)) = &self.system.voids else {
            return self.solve_step(h);
        };
        self.void_start.copy_from(&self.state);
        self.bearing_found.resize(voids.voids.len(), false);
        voids.bearing(&self.state.q, &self.state.qd, &mut self.bearing_found);
        let mut changed = *bearing != self.bearing_found;
        for _ in 0..MAX_BEARING_ITERATIONS {
            if changed {
                if let Some((_, bearing)) = &mut self.system.voids {
                    bearing.copy_from_slice(&self.bearing_found);
                }
                let origin = self.system.matrices.origin;
                assemble(&mut self.system, origin);
            }
            let track = self.solve_step(h)?;
            let Some((voids, bearing)) = &self.system.voids else {
                unreachable!("voids are kept")
            };
            voids.bearing(&self.state.q, &self.state.qd, &mut self.bearing_found);
            changed = *bearing != self.bearing_found;
            if !changed {
                return Ok(track);
            }
            self.state.copy_from(&self.void_start);
        }
        Err(self.bearing_not_converged())
    }

    /// The failure of a bearing set that kept changing: the voided sleepers whose layer the last
    /// solve opened or closed, by route position.
    fn bearing_not_converged(&self) -> StepFailure {
        let Some((voids, bearing)) = &self.system.voids else {
            unreachable!("only a step over voids iterates a bearing set")
        };
        let origin = self.system.matrices.origin;
        let changing = (voids.voids.iter().zip(bearing.iter().zip(&self.bearing_found)))
            .filter(|(_, (assumed, found))| assumed != found);
        StepFailure::BearingNotConverged {
            sleepers_x: changing
                .map(|(v, _)| origin + self.system.track.sleeper_x(v.sleeper))
                .collect(),
            iterations: MAX_BEARING_ITERATIONS,
        }
    }

    fn solve_step(&mut self, h: f64) -> Result<TrackScreen, StepFailure> {
        if self.stale_steppers {
            let band = in_use_band(self.route_window.as_ref());
            self.steppers.rebuild(&self.system, band).map_err(StepFailure::Setup)?;
            self.stale_steppers = false;
        }
        let motion = self.state.motion.advanced(h, self.state.inputs.train_acceleration);
        // The speed was checked against the law's stable step at initialization; an accelerating
        // train may leave that range.
        if let Some(limit) = self.system.law.max_stable_dt(motion.speed).filter(|&limit| h > limit) {
            return Err(StepFailure::Unstable {
                speed: motion.speed,
                limit,
            });
        }
        let (sys, state) = (&self.system, &mut self.state);
        state.update_contacts(sys, &mut self.contacts, &motion);
        let in_use = sys.refinement.step(state.refinement);
        let track = self.steppers.advance(sys, h, in_use, &mut self.contacts, state)?;
        state.motion = motion;
        for (flag, contact) in state.in_contact.iter_mut().zip(&self.contacts.axles) {
            *flag = contact.in_contact;
        }
        Ok(track)
    }

    fn failure(&self, time: f64, e: StepFailure) -> StepError {
        match e {
            StepFailure::NotConverged { axle } => StepError::NotConverged {
                time,
                axle,
                substeps: self.system.config.solver.retry_substeps,
                cause: format!(
                    "the contact state keeps changing within the step ({}); likely cause: a wheel bouncing on the rail faster than solver.dt = {} s resolves (use a shorter step)",
                    self.system.law.describe(),
                    number(self.system.config.solver.dt)
                ),
            },
            StepFailure::BearingNotConverged { sleepers_x, iterations } => StepError::BearingNotConverged {
                time,
                sleepers_x,
                iterations,
                substeps: self.system.config.solver.retry_substeps,
                dt: self.system.config.solver.dt,
            },
            StepFailure::Unstable { speed, limit } => StepError::Unstable { time, speed, dt: self.system.config.solver.dt, limit },
            other => StepError::Singular { time, what: other.to_string() },
        }
    }

    /// What left its bound, with its unit: "the rail deflection at x = 50 m [m]".
    fn bounded_quantity(&self, out: &OutOfBounds) -> String {
        let sys = &self.system;
        let (at, value) = (out.index, out.value);
        let (quantity, unit) = match out.quantity {
            Bounded::ContactForce => (
                format!(
                    "the contact force P of axle {} ({} axle loads)",
                    at + 1,
                    number(value / sys.train.axle_load)
                ),
                "N",
            ),
            Bounded::RailDeflection | Bounded::RailVelocity => {
                let slope = sys.track.layout.is_rail_slope(at);
                let what = if slope {
                    "rail slope"
                } else {
                    sys.track.layout.dof_kind(at)
                };
                let rate = out.quantity == Bounded::RailVelocity;
                (
                    format!(
                        "the {what}{} at x = {} m",
                        if rate { "'s rate" } else { "" },
                        number(sys.origin(self.state.window_start) + sys.track.layout.dof_position(at))
                    ),
                    match (slope, rate) {
                        (true, false) => "rad",
                        (false, false) => "m",
                        (true, true) => "rad/s",
                        (false, true) => "m/s",
                    },
                )
            }
            Bounded::VehicleDisplacement => (
                format!("DOF {} of vehicle {}", at % DOFS + 1, at / DOFS + 1),
                "m or rad",
            ),
            Bounded::VehicleVelocity => (
                format!("the rate of DOF {} of vehicle {}", at % DOFS + 1, at / DOFS + 1),
                "m/s or rad/s",
            ),
        };
        format!("{quantity} [{unit}]")
    }

    fn diverged(&self, time: f64, out: OutOfBounds) -> StepError {
        let sys = &self.system;
        let dt = sys.config.solver.dt;
        let speed = self.state.motion.speed;
        // Every accepted input and irregularity stays far inside the bounds, and every law but
        // the moving rigid constraint is unconditionally stable: only that constraint at speed can
        // make an accepted step diverge; otherwise the data are outside any physical range.
        let cause = if sys.law.is_constraint() && speed > 0.0 {
            format!(
                "solver.dt = {} s is too long for the moving rigid constraint at {} m/s (use a shorter step)",
                number(dt),
                number(speed)
            )
        } else {
            format!(
                "the data are far outside the physical range ({}, solver.dt = {} s, at {} m/s)",
                sys.law.describe(),
                number(dt),
                number(speed)
            )
        };
        StepError::Diverged {
            time,
            quantity: self.bounded_quantity(&out),
            value: out.value,
            bound: out.bound,
            cause,
        }
    }

    /// Once, when the train has travelled past the random profile's period (`rail.psd.length`):
    /// the wheels run over the same profile again from there (model.md 2c).
    pub fn profile_repeat_note(&mut self) -> Option<String> {
        let period = self.system.irregularity.random_period()?;
        let travelled = self.state.motion.x_front - self.system.config.x0;
        if self.repeat_told || travelled < period {
            return None;
        }
        self.repeat_told = true;
        Some(format!(
            "the train has travelled {} m, past rail.psd.length = {} m: the random profile repeats from here on",
            number(travelled),
            number(period)
        ))
    }

    /// Once per call in which it changed: the internal step now in use, and why (model.md 5).
    pub fn step_change_note(&mut self) -> Option<String> {
        let (time, speed) = self.step_change.take()?;
        let refinement = &self.system.refinement;
        let (field, length) = refinement.shortest.unwrap_or(("", 0.0));
        Some(format!(
            "from t = {} s the internal step is solver.dt_used = {} s (solver.dt / 2^{}): at {} m/s it moves the train at most 1/{} of {field} = {} m",
            number(time),
            number(self.dt_used()),
            self.state.refinement,
            number(speed),
            super::irregularity::STEPS_PER_IRREGULARITY,
            number(length)
        ))
    }

    /// The internal step in use now, s (model.md 5).
    pub fn dt_used(&self) -> f64 {
        self.system.refinement.step(self.state.refinement)
    }

    /// The route's rows, which an FMU state carries.
    pub fn route_table(&self) -> Option<&RouteTable> {
        self.system.route.as_ref().map(|r| r.table())
    }

    /// The measured profile's points, which an FMU state carries.
    pub fn profile_points(&self) -> Option<&ProfilePoints> {
        self.system.irregularity.profile_points()
    }

    /// Memory the solver's budget counts for the cached steppers' inverse bands, bytes (at most
    /// `solver.max_inverse_bytes`): each band at its full size, which bounds what it holds (a
    /// band whose rows repeat with the track's period holds one period's rows and its ends').
    pub fn solver_bytes(&self) -> usize {
        self.steppers.inverse_bytes()
    }

    /// Elongation of the secondary suspension at bogie k of vehicle i: zt_k - (zc + xi_k phic +
    /// phi(xi_k) z_b), xi = +a (front) or -a (rear); zero for a vehicle that does not exist.
    pub fn stroke(&self, i: usize, k: usize) -> f64 {
        response::stroke(&self.system, &self.state, i, k)
    }

    /// The body of vehicle i's vertical accelerations at its centre and above its bogies, bending
    /// included; zero for a vehicle that does not exist.
    pub fn body_accelerations(&self, i: usize) -> response::BodyAccelerations {
        response::body_accelerations(&self.system, &self.state, i)
    }

    /// The bending coordinate z_b of vehicle i's body, m (0 when rigid).
    pub fn body_bending(&self, i: usize) -> f64 {
        response::body_bending(&self.system, &self.state, i).0
    }

    /// Wheelsets off the rail now.
    pub fn wheels_off(&self) -> usize {
        self.state.in_contact.iter().filter(|&&c| !c).count()
    }

    /// Route position of the endless track window's rear end, m (0 for the section).
    pub fn window_x0(&self) -> f64 {
        self.system.origin(self.state.window_start)
    }

    pub fn x_front(&self) -> f64 {
        self.state.motion.x_front
    }

    pub fn speed(&self) -> f64 {
        self.state.motion.speed
    }

    pub fn track_point(&self, x: f64) -> TrackPoint {
        response::track_point(&self.system, &self.state, x)
    }

    /// Track response at probe i (0-based, 0..MAX_PROBES; zero beyond `probes`).
    pub fn probe(&self, i: usize) -> TrackPoint {
        response::probe(&self.system, &self.state, i)
    }

    /// The sleeper nearest probe i (0-based): its displacement, pad force and ballast mass (zero
    /// where the support has none, and beyond `probes`).
    pub fn probe_sleeper(&self, i: usize) -> SleeperResponse {
        response::probe_sleeper(&self.system, &self.state, i)
    }

    /// The sleeper nearest x.
    pub fn sleeper_near(&self, x: f64) -> SleeperResponse {
        response::sleeper_near(&self.system, &self.state, x)
    }

    pub fn vehicle(&self, i: usize) -> VehicleResponse {
        response::vehicle(&self.system, &self.state, i)
    }

    pub fn body(&self, i: usize) -> BodyResponse {
        response::body(&self.system, &self.state, i)
    }

    pub fn bogie(&self, i: usize, k: usize) -> BodyResponse {
        response::bogie(&self.system, &self.state, i, k)
    }

    pub fn wheelset(&self, i: usize, j: usize) -> WheelsetResponse {
        response::wheelset(&self.system, &self.state, i, j)
    }

    pub fn energy(&self) -> f64 {
        response::energy(&self.system, &self.state)
    }

    /// Inputs set before the first step, the start then the equilibrium under them (model.md 2d:
    /// a constant actuator force starts at its static deflection instead of jolting the train).
    /// `inputs` has one pair of actuator forces per vehicle, for the first vehicles of the train
    /// or more; the vehicles it leaves out keep theirs.
    /// A start that cannot settle over voided sleepers is an error, and the run's state stays.
    pub fn start_with(&mut self, inputs: &Inputs) -> Result<(), ConfigError> {
        let mut held = self.state.inputs.clone();
        held.overwrite(inputs);
        if let Some(window) = &self.system.window {
            self.carry_route(window.centred(self.system.config.x0));
        }
        self.state = start_over_voids(&mut self.system, &mut self.contacts, &held)?;
        self.saved.copy_from(&self.state);
        Ok(())
    }

    /// The start again from the equilibrium under the inputs held now ([`Self::start_with`]).
    pub fn restart(&mut self) -> Result<(), ConfigError> {
        let held = self.state.inputs.clone();
        self.start_with(&held)
    }

    /// The host's inputs (for every vehicle a train may have; the physics reads those of its
    /// vehicles), held over the following steps.
    pub fn inputs_mut(&mut self) -> &mut Inputs {
        &mut self.state.inputs
    }

    pub fn inputs(&self) -> &Inputs {
        &self.state.inputs
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// [`State::contact_misfit`] of the state now.
    pub fn contact_misfit(&self) -> ContactMisfit {
        self.state.contact_misfit(&self.system, &mut self.contacts.clone())
    }

    /// A restored state's contact forces are the law's at its displacements (to 1e-8 Q, ten
    /// thousand times the nonlinear law's iteration tolerance), its wheels under the rigid law on
    /// the rail (to 1e-6 of the static deflection), and no wheel on the rail under a one-way law
    /// pulls on it.
    fn check_contact(&self, state: &State) -> Result<(), String> {
        let sys = &self.system;
        let m = state.contact_misfit(sys, &mut self.contacts.clone());
        let (q, law) = (sys.train.axle_load, sys.law.describe());
        let tolerance = 1e-8;
        if m.tension.0 > tolerance {
            return Err(format!(
                "the state's wheelset {} is on the rail and pulls on it with {} N under {law} contact, which carries no tension",
                m.tension.1 + 1,
                number(m.tension.0 * q)
            ));
        }
        if m.force.0 > tolerance {
            return Err(format!(
                "the state's contact force of axle {} is {} axle loads from what {law} contact gives at its wheel's compression",
                m.force.1 + 1,
                number(m.force.0)
            ));
        }
        if m.gap.0 > 1e-6 * sys.bounds.static_deflection {
            return Err(format!(
                "the state's wheelset {} is {} m off the rail under rigid contact",
                m.gap.1 + 1,
                number(m.gap.0)
            ));
        }
        Ok(())
    }

    /// Restores a state taken from a simulation of the same configuration; a state that does not
    /// fit is refused and nothing changes.
    pub fn restore(&mut self, state: &State) -> Result<(), String> {
        state.fits(&self.system)?;
        // A failed step leaves the state it started from, so no state this simulation can hold
        // has a NaN or an infinity in it.
        if !state.is_finite() {
            return Err("state holds non-finite values".into());
        }
        match &self.system.window {
            Some(window) => window.check(state.window_start, state.motion.x_front)?,
            None if state.window_start != 0 => {
                return Err("the state has a track window, but track.extent = 1 (the section) has none".into())
            }
            None => {}
        }
        state.check(&self.system)?;
        if !self.system.refinement.holds(state.refinement, state.motion.speed) {
            return Err(format!(
                "the state's internal step solver.dt / 2^{} is not the one its speed of {} m/s gives (model.md 5)",
                state.refinement,
                number(state.motion.speed)
            ));
        }
        let in_use = self.system.refinement.step(state.refinement);
        if let Some(out) = state.beyond_bounds(&self.system, in_use) {
            return Err(format!(
                "the state is beyond the physical bounds: {} = {} beyond {}",
                self.bounded_quantity(&out),
                number(out.value),
                number(out.bound)
            ));
        }
        self.check_contact(state)?;
        self.state.copy_from(state);
        self.carry_route(state.window_start);
        self.sync_voids();
        Ok(())
    }
}

/// Most solves of one internal step over voided sleepers (each a set of bearing layers), and most
/// static solves of the start: a set is found in two or three.
const MAX_BEARING_ITERATIONS: usize = 16;

/// How the step in use computes its band of A⁻¹: whole where the route's support data under the
/// window repeat from period to period (the band serves until they change: the uniform window's
/// bits), on demand where they do not (the stepper is rebuilt at every shift that brings new
/// data, and a step reads only the rows under its axles). A function of the data under the
/// window alone, so that a restored state steps with the bands of the run it was taken from.
fn in_use_band(route_window: Option<&RouteUnderWindow>) -> Band {
    match route_window {
        Some(under) if !under.support_repeats() => Band::OnDemand,
        _ => Band::Whole,
    }
}

/// The window's (or section's) matrices assembled again for the route under it and the voided
/// layers that bear.
fn assemble(sys: &mut System, origin: f64) {
    sys.matrices = TrackMatrices::new(
        &sys.track,
        &sys.config.track,
        sys.route.as_ref(),
        origin,
        sys.voids.as_ref().map(|(v, b)| (v, &b[..])),
    );
}

/// The start of model.md 2d over voided sleepers: the static equilibrium for an assumed set of
/// bearing layers (first: none), then again for the set it gives (closed: e >= g), until the two
/// agree. Without voids, the start as it always was.
fn start_over_voids(sys: &mut System, contacts: &mut ContactSet, inputs: &Inputs) -> Result<State, ConfigError> {
    let mut state = State::at_start(sys, contacts, inputs);
    let mut found = Vec::new();
    for solves in 0..=MAX_BEARING_ITERATIONS {
        let Some((voids, bearing)) = &mut sys.voids else {
            return Ok(state);
        };
        found.resize(voids.voids.len(), false);
        voids.bearing(&state.q, &state.qd, &mut found);
        if *bearing == found {
            return Ok(state);
        }
        if solves == MAX_BEARING_ITERATIONS {
            return Err(start_not_settled(sys, &found));
        }
        bearing.copy_from_slice(&found);
        let origin = sys.matrices.origin;
        assemble(sys, origin);
        state = State::at_start(sys, contacts, inputs);
    }
    unreachable!("the loop returns at its last pass")
}

/// A start whose bearing set still changed after the last static solve: a configuration the
/// model cannot start, named by the voided sleepers that kept opening and closing.
fn start_not_settled(sys: &System, found: &[bool]) -> ConfigError {
    let changing: Vec<f64> = sys
        .voids
        .iter()
        .flat_map(|(voids, bearing)| voids.voids.iter().zip(bearing.iter().zip(found)))
        .filter(|(_, (assumed, found))| assumed != found)
        .map(|(v, _)| sys.matrices.origin + sys.track.sleeper_x(v.sleeper))
        .collect();
    ConfigError {
        field: "track.route".into(),
        value: format!("gaps under the sleepers at {}", super::solver::sleepers_at(&changing)),
        expected: format!(
            "a start in equilibrium (model.md 2d) whose voided layers' bearing set settles within {MAX_BEARING_ITERATIONS} static solves"
        ),
    }
}

/// A step solver that cannot be set up is a configuration the model cannot run: name the fields.
fn setup_error(config: &Config, e: SetupError) -> ConfigError {
    let (field, value) = match e {
        SetupError::InverseTooLarge { .. } => match config.track.support {
            Support::Continuous => ("track.elements", config.track.elements.to_string()),
            Support::TwoLayer | Support::ThreeLayer => (
                "track.sleeper.elements",
                config.track.sleepers.elements_per_bay.to_string(),
            ),
        },
        SetupError::TrackNotPositiveDefinite { .. } => (
            "track",
            "EI, m, k, c, mu, rail.kGA, rail.rhoI, length and elements".to_string(),
        ),
        SetupError::SingularVehicle => ("vehicle", "Mc, Jc, Mt, Jt, Mw, k1, c1, k2, c2, a, b".to_string()),
    };
    ConfigError {
        field: field.into(),
        value,
        expected: format!(
            "a model the step solver can set up with solver.dt = {}: {e}",
            number(config.solver.dt)
        ),
    }
}

/// The train came to a stand during a step: where, and braked by what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// train.x_front where it stands, m.
    pub x_front: f64,
    /// The train acceleration that braked it, m/s2.
    pub acceleration: f64,
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the train stopped (train.x_front = {} m): braked by train.acceleration = {} m/s2 it stands; it never runs backwards",
            number(self.x_front),
            number(self.acceleration)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::TrackConfig;

    /// A start whose bearing set would still change names the voided sleepers that changed, at
    /// their route positions, and only those (the error is not reachable from accepted input in
    /// any case found so far: the static iteration settles in two or three solves).
    #[test]
    fn a_start_that_does_not_settle_names_the_changing_sleepers() {
        let route = std::env::temp_dir().join(format!("traintrack-start-voids-{}.csv", std::process::id()));
        // Sleepers 4, 5 (at 2.8125 and 3.4375 m) and 10 (6.5625 m) voided.
        std::fs::write(&route, "x,gap\n2.7,0.001\n3.5,0\n6.5,0.002\n6.6,0\n").unwrap();
        let config = Config {
            speed: 0.0,
            x0: 30.0,
            track: TrackConfig {
                length: 40.0,
                support: Support::TwoLayer,
                route: route.to_string_lossy().into_owned(),
                ..Default::default()
            },
            probes: crate::model::config::Probes::at(&[10.0, 20.0, 30.0]),
            ..Default::default()
        };
        let sys = System::new(&config).unwrap();
        std::fs::remove_file(&route).unwrap();
        let (voids, bearing) = sys.voids.as_ref().unwrap();
        assert_eq!(voids.voids.len(), 3);
        // The last solve would flip the first and the last void.
        let mut found = bearing.clone();
        found[0] = !found[0];
        found[2] = !found[2];
        let e = start_not_settled(&sys, &found);
        assert_eq!(e.field, "track.route");
        assert_eq!(e.value, "gaps under the sleepers at x = 2.8125, 6.5625 m");
        assert!(e.expected.contains("16 static solves"), "{}", e.expected);
    }
}
