//! The internal step follows the train (model.md 5): `solver.dt` is the largest internal step, and
//! the step in use is dt / 2^k with the smallest k for which one step moves the train at most
//! 1/[`STEPS_PER_IRREGULARITY`] of the shortest irregularity at the current speed, re-chosen as the
//! speed changes, with hysteresis so that a speed near a threshold does not flip it every step.
//!
//! The clock keeps counting whole steps of dt: a step of dt is taken as 2^k internal steps of
//! dt / 2^k (a power of two, so every internal step and their sum are exact), and a shortened
//! last step of a call as the fewest halvings that are no longer than the step in use.

use super::irregularity::{RailConfig, STEPS_PER_IRREGULARITY};

/// The comparison "v h <= l / 10" in floating point: a relative slack of 8 ulps, so that rounding
/// in l / 10 / v (at most a few ulps: 0.06 / 10 / 60 = 9.999999999999999e-5 < 1e-4) does not halve
/// a step that meets the rule exactly. It is compared as v h 10 <= l (1 + 8 ulps).
const RULE_SLACK: f64 = 8.0 * f64::EPSILON;

/// How the step in use is chosen for one system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement {
    /// The largest internal step, `solver.dt`, s.
    pub dt: f64,
    /// The shortest irregularity that is on: its parameter's name and length, m (None: any step
    /// resolves the rail, k = 0 always).
    pub shortest: Option<(&'static str, f64)>,
    /// A finer step is taken as soon as the speed needs it; a coarser one only once the speed has
    /// fallen to this fraction of the coarser step's threshold (`SolverSettings::refinement_hysteresis`).
    pub hysteresis: f64,
    /// The most halvings of dt (`SolverSettings::max_refinement`).
    pub max: u32,
}

impl Refinement {
    pub fn new(dt: f64, rail: &RailConfig, hysteresis: f64, max: u32) -> Self {
        Self {
            dt,
            shortest: rail.shortest(),
            hysteresis,
            max,
        }
    }

    /// The rule also counting an irregularity known only once built (a measured profile's
    /// shortest wavelength, `rail.profile`).
    pub fn counting(self, field: &'static str, length: Option<f64>) -> Self {
        let shortest = match (self.shortest, length) {
            (Some(s), Some(l)) if s.1 <= l => Some(s),
            (_, Some(l)) => Some((field, l)),
            (s, None) => s,
        };
        Self { shortest, ..self }
    }

    /// dt / 2^k, exact.
    pub fn step(&self, k: u32) -> f64 {
        self.dt * 0.5f64.powi(k as i32)
    }

    /// Whether h is one of the steps in use, dt / 2^k for some k <= max.
    pub fn is_halving(&self, h: f64) -> bool {
        (0..=self.max).any(|k| self.step(k) == h)
    }

    /// Whether a step of h moves a train at `speed` at most 1/10 of the shortest irregularity.
    fn resolves(&self, h: f64, speed: f64) -> bool {
        self.shortest
            .is_none_or(|(_, l)| speed * h * STEPS_PER_IRREGULARITY <= l * (1.0 + RULE_SLACK))
    }

    /// The smallest k whose step resolves the shortest irregularity at `speed`; None if even
    /// dt / 2^max does not.
    pub fn needed(&self, speed: f64) -> Option<u32> {
        (0..=self.max).find(|&k| self.resolves(self.step(k), speed))
    }

    /// The k to use at `speed` after `current`: finer at once when the speed needs it, coarser
    /// only down to the k the speed would need were it 1/hysteresis higher. None if no step of at
    /// least dt / 2^max resolves the irregularity at this speed.
    pub fn choose(&self, current: u32, speed: f64) -> Option<u32> {
        let finest_needed = self.needed(speed)?;
        let coarsest_allowed = self.needed(speed / self.hysteresis).unwrap_or(self.max);
        Some(current.clamp(finest_needed, coarsest_allowed))
    }

    /// Whether `k` is one that [`Self::choose`] can hold at `speed` (for a restored state): fine
    /// enough, and not finer than the hysteresis keeps, give or take one level for the speed's
    /// change within the step it was chosen for.
    pub fn holds(&self, k: u32, speed: f64) -> bool {
        match self.needed(speed) {
            Some(finest) => {
                let coarsest = self.needed(speed / self.hysteresis).unwrap_or(self.max);
                k >= finest && k <= (coarsest + 1).min(self.max)
            }
            None => false,
        }
    }

    /// Into how many equal internal steps (a power of two) a step of h <= dt is cut so that none
    /// is longer than the step in use, dt / 2^k: 2^k for h = dt.
    pub fn pieces(&self, h: f64, k: u32) -> u64 {
        let longest = self.step(k);
        let mut j = 0;
        while j < k && h * 0.5f64.powi(j as i32) > longest {
            j += 1;
        }
        1 << j
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(length: f64) -> Refinement {
        let rail = RailConfig {
            flat_length: length,
            ..RailConfig::default()
        };
        Refinement::new(1e-4, &rail, 0.8, 20)
    }

    #[test]
    fn the_flat_at_60_m_per_s_runs_with_the_default_step() {
        // l / (10 v) = 0.06 / 600 = 9.999999999999999e-5 < 1e-4 in floating point: the rule is
        // compared as v h 10 <= l (1 + 8 ulps), which this meets.
        let (length, speed) = (0.06, 60.0);
        assert!(length / (10.0 * speed) < 1e-4, "the rule at 60 m/s rounds below 1e-4 s");
        assert_eq!(flat(0.06).needed(60.0), Some(0));
        // A speed 1e-12 above the threshold is beyond the slack: the step halves.
        assert_eq!(flat(0.06).needed(60.0 * (1.0 + 1e-12)), Some(1));
    }

    #[test]
    fn the_step_is_the_largest_halving_that_resolves_the_irregularity() {
        let r = flat(0.02);
        // l / 10 / v = 2e-3 / v: 1e-4 s up to 20 m/s, 5e-5 up to 40, 2.5e-5 up to 80.
        for (speed, k) in [
            (0.0, 0),
            (19.9, 0),
            (20.1, 1),
            (39.9, 1),
            (40.1, 2),
            (79.9, 2),
            (80.1, 3),
            (250.0, 4),
        ] {
            assert_eq!(r.needed(speed), Some(k), "at {speed} m/s");
            assert!(speed * r.step(k) * 10.0 <= 0.02 * (1.0 + RULE_SLACK));
        }
        let none = Refinement::new(1e-4, &RailConfig::default(), 0.8, 20);
        assert_eq!(none.needed(1e6), Some(0), "a smooth rail never refines");
        assert_eq!(flat(0.02).needed(1e12), None, "beyond dt / 2^20");
    }

    #[test]
    fn a_coarser_step_waits_until_the_speed_has_fallen_by_the_hysteresis() {
        let r = flat(0.02);
        assert_eq!(r.choose(0, 30.0), Some(1), "finer at once");
        assert_eq!(
            r.choose(1, 19.0),
            Some(1),
            "19 m/s is within 0.8 of the 20 m/s threshold"
        );
        assert_eq!(r.choose(1, 15.9), Some(0), "coarser below 0.8 x 20 m/s");
        assert_eq!(r.choose(3, 15.9), Some(0), "several levels at once");
        assert!(r.holds(1, 19.0) && r.holds(0, 15.9) && !r.holds(0, 30.0) && !r.holds(4, 30.0));
    }

    #[test]
    fn a_short_step_is_cut_into_the_fewest_halvings_no_longer_than_the_step_in_use() {
        let r = flat(0.02);
        assert_eq!(r.pieces(1e-4, 3), 8);
        assert_eq!(r.pieces(0.3e-4, 3), 4, "0.3e-4 / 4 <= 1.25e-5 < 0.3e-4 / 2");
        assert_eq!(r.pieces(0.3e-4, 0), 1);
        assert_eq!(r.pieces(1.25e-5, 3), 1);
    }

    /// The memory reservation covers every step the solver takes (`SolverSettings::shortest_step`):
    /// the finest step in use, dt / 2^20 (below the 1e-6 dt it once covered), the shortened last
    /// steps a call's plan leaves and their pieces, each retried as substeps.
    #[test]
    fn the_memory_reservation_covers_the_finest_step_in_use_and_its_pieces() {
        use crate::model::settings::SolverSettings;
        let s = SolverSettings::default();
        let r = Refinement::new(
            s.dt,
            &RailConfig {
                flat_length: 0.02,
                ..RailConfig::default()
            },
            0.8,
            s.max_refinement,
        );
        let finest = r.step(r.max);
        let mut shortest = finest;
        for m in 1..=1000 {
            let rest = s.plan(s.dt * (1.0 + m as f64 * s.step_resolution)).rest;
            assert!(rest > 0.0, "{m}");
            shortest = shortest.min(rest / r.pieces(rest, r.max) as f64);
        }
        assert!(
            shortest < 0.6 * finest,
            "a piece of 1025 dt / 2^20 cut in 2^11: {shortest:e}"
        );
        let retried = shortest / f64::from(s.retry_substeps);
        let reserved = s.dt * s.shortest_step();
        assert!(
            reserved <= retried,
            "reserved down to {reserved:e} s, a step of {retried:e} s taken"
        );
        assert!(reserved >= 0.5 * retried, "and not far below it: {reserved:e} s");
    }
}
