//! The solver settings: every knob of the time stepping in one struct, each with its default.
//!
//! The FMU exposes `dt` (`solver.dt`) and `method` (`solver.method`); the other fields keep their
//! defaults there and exist so that no limit or tolerance is a loose constant in a solver file.

use super::defaults;
use super::limits::MAX_DT;
use super::validation::{number, positive, reject, ConfigError};
use serde::{Deserialize, Serialize};

/// Which linear solver advances the Newmark step. Both give the same trajectory;
/// `Reference` assembles and factors the whole system every step (for tests and benchmarks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolverKind {
    Fast,
    Reference,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverSettings {
    /// Internal Newmark step, s. Default 1e-4 (model.md section 5).
    pub dt: f64,
    /// Default `Fast`.
    pub method: SolverKind,
    /// Entries of the inverse track matrix below this fraction of its largest entry are dropped
    /// from its stored band. Default 1e-17: below round-off of the step's solution.
    pub inverse_tolerance: f64,
    /// Memory the stored bands of the inverse track matrix may take, summed over every stepper an
    /// instance caches, bytes. Default 256 MiB: a mesh too fine for its step is refused rather
    /// than take the host's memory.
    pub max_inverse_bytes: usize,
    /// A communication step within this fraction of dt of a whole number of internal steps is that
    /// whole number (no sliver step; a step shorter than it takes no internal step at all and leaves
    /// the state as it is), and a shortened last step is rounded to this fraction of dt, so that the
    /// last bits of a host's h = (k+1)H - kH do not ask for a new stepper every call. Default 2^-20
    /// (about 1e-6, so 9.5e-11 s at the default dt): above the 1e-13 to 1e-11 s by which hosts that
    /// sum their steps miss a point (OMSimulator lands on stopTime = 3 s with a step of 2.2e-13 s).
    pub step_resolution: f64,
    /// Steppers (factorization and inverse band for one step length) an instance keeps: one for
    /// dt and one for the most recent shortened last step. Default 2.
    pub stepper_cache: usize,
    /// Internal steps one call may take; a longer communication step is refused before any work.
    /// Default 1e6 (100 s of simulated time at the default dt).
    pub max_substeps_per_call: u64,
    /// The work one call may do, in track-DOF steps weighted by the solver's and the law's cost
    /// ([`SolverSettings::cost_factor`]): internal steps x track DOFs x cost factor. Default 1e9:
    /// at about 4e-8 s per unit (the fast solver, README's bench table) a call takes at most about
    /// 40 s; a longer communication step is refused before any work, saying how to split it.
    pub max_work_per_call: f64,
    /// State values smaller than this in magnitude are set to zero after every step. A track left
    /// to vibrate freely decays into subnormal numbers, on which every operation is about a
    /// hundred times slower; in SI units 1e-150 is far below any response and far above the
    /// subnormal range (below 2.2e-308). Default 1e-150.
    pub flush_below: f64,
    /// Iterations of the contact-state solution within one step (one-way and nonlinear laws).
    /// Default 30.
    pub contact_iterations: usize,
    /// Convergence of that iteration: change of a contact force, relative to the axle load.
    /// Default 1e-12: the iterations after the first reuse the factored matrices (chord steps), so
    /// a tight tolerance costs little.
    pub contact_tolerance: f64,
    /// A step whose contact iteration does not converge is retried from its start as this many
    /// substeps of h / retry_substeps. Default 4.
    pub retry_substeps: u32,
    /// Rail deflections beyond this many static point-load deflections of the track's support are
    /// refused as a diverged step (rail slopes beyond it times β). Default 100 (a steady load of
    /// 100 axle loads).
    pub displacement_bound: f64,
    /// Vehicle bounces beyond this many times their suspension travel under the largest loads
    /// (plus the largest irregularity and the rail's bound) are refused as a diverged step, and
    /// pitch angles beyond it over their lever arm. Default 10: a dynamic response overshoots a
    /// static one by at most 2 in a linear system, 10 leaves room for resonance and lift-off
    /// flights.
    pub travel_bound: f64,
    /// Contact forces beyond this many axle loads are refused as a diverged step. Default 1e4: far
    /// above the one-step impulse of rigid contact at a section end (a few hundred Q at 300 m/s).
    pub force_bound: f64,
    /// The internal step follows the train (model.md 5, `refinement`): a coarser step is
    /// taken again only once the speed has fallen to this fraction of the speed at which it would
    /// just resolve the shortest irregularity. Default 0.8: a train near a threshold (a speed
    /// that varies by a few per cent) keeps one step size.
    pub refinement_hysteresis: f64,
    /// The most halvings of dt the step in use may take, dt / 2^max_refinement. Default 20, the
    /// step resolution (2^-20 dt): a finer step would be below the resolution of the time.
    pub max_refinement: u32,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            dt: defaults::DT,
            method: SolverKind::default(),
            inverse_tolerance: 1e-17,
            max_inverse_bytes: 256 << 20,
            step_resolution: 1.0 / (1u64 << 20) as f64,
            stepper_cache: 2,
            max_substeps_per_call: 1_000_000,
            max_work_per_call: 1e9,
            flush_below: 1e-150,
            contact_iterations: 30,
            contact_tolerance: 1e-12,
            retry_substeps: 4,
            displacement_bound: 100.0,
            travel_bound: 10.0,
            force_bound: 1e4,
            refinement_hysteresis: 0.8,
            max_refinement: 20,
        }
    }
}

/// How a communication step of length h is taken: `whole` steps of dt, then one shortened step
/// of `rest` (zero if none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPlan {
    pub whole: u64,
    pub rest: f64,
}

impl SolverSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("solver.dt", self.dt)?;
        if self.dt > MAX_DT {
            return Err(reject("solver.dt", number(self.dt), &format!("at most {MAX_DT} s")));
        }
        positive("solver.inverse_tolerance", self.inverse_tolerance)?;
        positive("solver.step_resolution", self.step_resolution)?;
        if self.step_resolution > 1e-3 {
            return Err(reject(
                "solver.step_resolution",
                number(self.step_resolution),
                "at most 1e-3",
            ));
        }
        positive("solver.contact_tolerance", self.contact_tolerance)?;
        positive("solver.max_work_per_call", self.max_work_per_call)?;
        positive("solver.flush_below", self.flush_below)?;
        positive("solver.displacement_bound", self.displacement_bound)?;
        positive("solver.travel_bound", self.travel_bound)?;
        positive("solver.force_bound", self.force_bound)?;
        if !(self.refinement_hysteresis > 0.0 && self.refinement_hysteresis <= 1.0) {
            return Err(reject(
                "solver.refinement_hysteresis",
                number(self.refinement_hysteresis),
                "a fraction in (0, 1]",
            ));
        }
        if self.max_refinement > 52 {
            return Err(reject("solver.max_refinement", self.max_refinement, "at most 52"));
        }
        for (field, count) in [
            ("solver.max_inverse_bytes", self.max_inverse_bytes as u64),
            ("solver.stepper_cache", self.stepper_cache as u64),
            ("solver.max_substeps_per_call", self.max_substeps_per_call),
            ("solver.contact_iterations", self.contact_iterations as u64),
            ("solver.retry_substeps", u64::from(self.retry_substeps)),
        ] {
            if count == 0 {
                return Err(reject(field, 0, "at least 1"));
            }
        }
        Ok(())
    }

    /// The shortest internal step any stepper takes, as a fraction of dt (the memory reservation
    /// covers steps down to it): the finest step in use, dt / 2^max_refinement (model.md 5), or a
    /// piece of a shortened last step cut to fit it (more than half of it), or a shortened last
    /// step itself (at least step_resolution of dt); any of them retried as retry_substeps
    /// substeps.
    pub fn shortest_step(&self) -> f64 {
        let finest_piece = 0.5f64.powi(self.max_refinement as i32 + 1);
        finest_piece.min(self.step_resolution) / f64::from(self.retry_substeps)
    }

    /// Splits h > 0 into whole internal steps and a shortened last one, the rest rounded to
    /// `step_resolution` of dt (so a repeated h reuses one stepper whatever its last bits).
    pub fn plan(&self, h: f64) -> StepPlan {
        let ratio = h / self.dt;
        let nearest = ratio.round();
        if (ratio - nearest).abs() < self.step_resolution {
            // The sliver beyond a whole number of steps is dropped, not rounded up to a step of
            // one resolution: it is the host's rounding, and it is not carried to the next call.
            return StepPlan {
                whole: nearest as u64,
                rest: 0.0,
            };
        }
        let whole = ratio.floor();
        let fraction = ((ratio - whole) / self.step_resolution).round() * self.step_resolution;
        StepPlan {
            whole: whole as u64,
            rest: fraction * self.dt,
        }
    }

    /// The cost of one internal step per track DOF, relative to the fast solver with a linear law:
    /// the reference solver assembles and factors the whole system every step (55x, README's bench
    /// table; 60 with margin), and the one-way and nonlinear laws iterate the contact (1.39x).
    pub fn cost_factor(&self, iterates: bool) -> f64 {
        let solver = match self.method {
            SolverKind::Fast => 1.0,
            SolverKind::Reference => 60.0,
        };
        solver * if iterates { 1.5 } else { 1.0 }
    }

    /// Internal steps a communication step of h needs (saturating: h / dt may exceed u64).
    pub fn substeps(&self, h: f64) -> f64 {
        (h / self.dt).ceil()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_near_a_multiple_of_dt_takes_only_whole_steps() {
        let s = SolverSettings::default();
        assert_eq!(s.plan(1e-3), StepPlan { whole: 10, rest: 0.0 });
        assert_eq!(s.plan(1e-3 * (1.0 + 1e-12)), StepPlan { whole: 10, rest: 0.0 });
        assert_eq!(s.plan(1e-4), StepPlan { whole: 1, rest: 0.0 });
    }

    #[test]
    fn a_step_below_the_resolution_takes_no_internal_step() {
        let s = SolverSettings::default();
        for h in [2.2e-13, 0.7 * s.step_resolution * s.dt, 1e-300] {
            assert_eq!(s.plan(h), StepPlan { whole: 0, rest: 0.0 }, "h = {h}");
        }
        assert_eq!(
            s.plan(1e-3 + 0.7 * s.step_resolution * s.dt),
            StepPlan { whole: 10, rest: 0.0 },
            "a sliver beyond whole steps is not rounded up to a step"
        );
    }

    #[test]
    fn the_rest_of_a_step_ignores_the_last_bits_of_h() {
        let s = SolverSettings::default();
        // fmpy's h = (k+1) H - k H for H = 1.5e-4: the last bits differ from step to step.
        let rests: Vec<f64> = (0..1000)
            .map(|k| s.plan((k + 1) as f64 * 1.5e-4 - k as f64 * 1.5e-4).rest)
            .collect();
        assert!(
            rests.iter().all(|r| r.to_bits() == rests[0].to_bits()),
            "one rest for every h"
        );
        assert!(
            (rests[0] - 0.5e-4).abs() < 1e-9 * 1e-4,
            "rest {} is half of dt",
            rests[0]
        );
        assert_eq!(s.plan(1.5e-4).whole, 1);
    }
}
