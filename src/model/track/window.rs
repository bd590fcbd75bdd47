//! The endless track (extent 2, model.md 2c), computed in a window that travels with the train.
//!
//! The window is a whole number of the track's periods p ([`super::Track::period`]) long, its ends
//! at whole multiples of p along the route, and it moves by whole periods: every track DOF moves
//! back by [`super::Track::dofs_per_period`], the period that leaves at the rear is dropped, the one
//! that enters at the front is undeformed and at rest. The track is uniform (or periodic with p),
//! so the window's matrices, their factorization and the band of the inverse are the same after a
//! shift: the solver sees one constant banded system and a shift of its state vectors. Nothing here
//! depends on what carries the rail beyond p and the DOFs per period.
//!
//! Over a route (model.md 2e) the window carries the route's data ([`RouteUnderWindow`]): where a
//! shift leaves the data under the window as they were (a uniform stretch), nothing changes; where
//! it brings in different data, the window's track is assembled and factored again, once for that
//! shift; where only the gaps differ (voids moving through the window), it is assembled again but
//! not refactored (the fast stepper factors the track with every voided layer bearing).

use super::route::{Field, Route};
use super::TrackConfig;
use crate::model::validation::{number, reject, ConfigError};

/// Where the window lies and how it follows the train (built once from the configuration).
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// The period p, m.
    pub period: f64,
    /// Track DOFs per period, in the track's DOF order.
    pub dofs_per_period: usize,
    /// Periods in the window: L_w = periods p.
    pub periods: usize,
    /// Track kept ahead of the front axle and behind the last one, m.
    pub margin: f64,
    /// Distances of the front-most and rear-most load (axle or moving force) behind the train
    /// front, m.
    front: f64,
    rear: f64,
}

impl Window {
    /// L_w = (ceil((span + 2 m) / p) + 1) p for loads from `front` to `rear` behind the train front
    /// (model.md 2c): after a shift at least m stays on each side. `max_periods` is the element
    /// limit in periods.
    pub fn new(
        period: f64,
        dofs_per_period: usize,
        margin: f64,
        (front, rear): (f64, f64),
        max_periods: usize,
    ) -> Result<Self, ConfigError> {
        if !(margin.is_finite() && margin >= period) {
            return Err(reject(
                "track.window.margin",
                number(margin),
                &format!("at least one period of the track, {} m", number(period)),
            ));
        }
        let span = rear - front;
        let periods = ((span + 2.0 * margin) / period).ceil() + 1.0;
        if periods > max_periods as f64 {
            return Err(reject(
                "track.window.margin",
                number(margin),
                &format!(
                    "a window within the element limit: {} periods of {} m for a train of {} m between its end axles, at most {max_periods} (track.elements' maximum)",
                    number(periods),
                    number(period),
                    number(span)
                ),
            ));
        }
        Ok(Self {
            period,
            dofs_per_period,
            periods: periods as usize,
            margin,
            front,
            rear,
        })
    }

    /// L_w, m.
    pub fn length(&self) -> f64 {
        self.periods as f64 * self.period
    }

    /// The section the window computes: the track's data over L_w (its ends take the track's end
    /// condition), meshed as the route is.
    pub fn section(&self, cfg: &TrackConfig) -> TrackConfig {
        TrackConfig {
            length: self.length(),
            elements: self.periods * cfg.elements_per_period(),
            ..cfg.clone()
        }
    }

    /// Route position of the rear end of a window that starts `start` periods along the route, m
    /// (exact for the usual p: a product of an integer and p).
    pub fn origin(&self, start: i64) -> f64 {
        start as f64 * self.period
    }

    /// The window with the train centred in it, the train front at `x_front` (model.md 2c).
    pub fn centred(&self, x_front: f64) -> i64 {
        let centre = x_front - 0.5 * (self.front + self.rear);
        ((centre - 0.5 * self.length()) / self.period).round() as i64
    }

    /// Route position of the midpoint of period k of the window at `start` (a sleeper, or an
    /// element's midpoint), m.
    pub fn midpoint(&self, start: i64, k: usize) -> f64 {
        self.origin(start) + (k as f64 + 0.5) * self.period
    }

    /// Track ahead of the front axle, m.
    pub fn ahead(&self, start: i64, x_front: f64) -> f64 {
        self.origin(start) + self.length() - (x_front - self.front)
    }

    /// Track behind the last axle, m.
    pub fn behind(&self, start: i64, x_front: f64) -> f64 {
        (x_front - self.rear) - self.origin(start)
    }

    /// Whether the window must move forward before a step that ends with the train front at
    /// `x_front`: the front axle would come within the margin of its front end.
    pub fn must_shift(&self, start: i64, x_front: f64) -> bool {
        self.ahead(start, x_front) < self.margin
    }

    /// One track vector moved back by one period: the rear period dropped, the entering one zero,
    /// the DOFs that the end conditions fix (`free` false) zero. In place, no allocation.
    pub fn shift(&self, free: &[bool], v: &mut [f64]) {
        let (n, d) = (v.len(), self.dofs_per_period);
        v.copy_within(d.., 0);
        v[n - d..].fill(0.0);
        for (x, &free) in v.iter_mut().zip(free) {
            if !free {
                *x = 0.0;
            }
        }
    }

    /// Whether a window starting `start` periods along the route can hold the train with its front
    /// at `x_front`: at least the margin on each side (a window always starts on a whole period).
    pub fn check(&self, start: i64, x_front: f64) -> Result<(), String> {
        // Round-off of route positions far along the route, far below any element.
        let slack = 1e-6 * self.period;
        let (ahead, behind) = (self.ahead(start, x_front), self.behind(start, x_front));
        if ahead + slack >= self.margin && behind + slack >= self.margin {
            return Ok(());
        }
        Err(format!(
            "the state's track window (rear end at {} m, {} m long) does not hold the train (front at {} m) within its margins of {} m: {} m ahead, {} m behind",
            number(self.origin(start)),
            number(self.length()),
            number(x_front),
            number(self.margin),
            number(ahead),
            number(behind)
        ))
    }
}

/// The route's data under the window's periods (model.md 2e: the window carries the route), for
/// the window at `start`: what the window's matrices were assembled from. A shift over a stretch
/// whose data repeat leaves them equal, so the track is not reassembled there and a uniform
/// stretch steps at the uniform window's cost.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteUnderWindow {
    start: i64,
    /// Per period, every field's value at its midpoint ([`Route::local`]).
    data: Vec<[f64; 13]>,
}

impl RouteUnderWindow {
    pub fn new(window: &Window, route: &Route, cfg: &TrackConfig, start: i64) -> Self {
        let data = (0..window.periods)
            .map(|k| route.local(cfg, window.midpoint(start, k)))
            .collect();
        Self { start, data }
    }

    pub fn start(&self) -> i64 {
        self.start
    }

    /// Whether every period has the same data but the gaps (the track with every voided layer
    /// bearing repeats with the period).
    pub fn support_repeats(&self) -> bool {
        let support = |d: &[f64; 13]| {
            let mut d = *d;
            d[Changed::GAP] = 0.0;
            d
        };
        let first = self.data.first().map(support);
        self.data.iter().all(|d| Some(support(d)) == first)
    }

    /// Moves to the window at `start`: what of the data under it differs from before (its track
    /// must be assembled again). No allocation.
    pub fn follow(&mut self, window: &Window, route: &Route, cfg: &TrackConfig, start: i64) -> Changed {
        let mut changed = Changed::default();
        if start == self.start {
            return changed;
        }
        let keep = match start - self.start {
            // Periods still in the window move back; only the entering ones are read.
            d @ 1.. if (d as usize) < self.data.len() => {
                let d = d as usize;
                for k in 0..self.data.len() - d {
                    changed.add(&self.data[k], &self.data[k + d]);
                    self.data[k] = self.data[k + d];
                }
                self.data.len() - d
            }
            _ => 0,
        };
        for k in keep..self.data.len() {
            let local = route.local(cfg, window.midpoint(start, k));
            changed.add(&self.data[k], &local);
            self.data[k] = local;
        }
        self.start = start;
        changed
    }
}

/// What a shift changed of the route's data under the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Changed {
    /// Any field but the gap: the track with every voided layer bearing changes (refactored).
    pub support: bool,
    /// The gaps: which sleepers are voided (the matrices and the voids, no refactorization).
    pub gaps: bool,
}

impl Changed {
    const GAP: usize = Field::Gap as usize;
    const _GAP_IS_THE_GAP: () = assert!(matches!(Field::ALL[Self::GAP], Field::Gap));

    fn add(&mut self, before: &[f64; 13], after: &[f64; 13]) {
        for (f, (a, b)) in before.iter().zip(after).enumerate() {
            if a != b {
                match f {
                    Self::GAP => self.gaps = true,
                    _ => self.support = true,
                }
            }
        }
    }

    pub fn any(self) -> bool {
        self.support || self.gaps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_keeps_the_margin_on_both_sides_of_a_centred_train() {
        let w = Window::new(0.5, 2, 30.0, (2.5, 22.5), 10_000).unwrap();
        assert_eq!(w.periods, (80.0_f64 / 0.5).ceil() as usize + 1);
        for x0 in [0.0, 0.3, 1e6 + 0.1] {
            let start = w.centred(x0);
            w.check(start, x0).unwrap();
            assert!(w.ahead(start, x0) >= 30.0 && w.behind(start, x0) >= 30.0);
        }
        let mut v: Vec<f64> = (0..8).map(|i| i as f64 + 1.0).collect();
        let free = [false, true, true, true, true, true, false, true];
        w.shift(&free, &mut v);
        assert_eq!(v, [0.0, 4.0, 5.0, 6.0, 7.0, 8.0, 0.0, 0.0]);
        assert_eq!(
            Window::new(0.5, 2, 0.4, (0.0, 0.0), 100).unwrap_err().field,
            "track.window.margin"
        );
        assert_eq!(
            Window::new(0.5, 2, 60.0, (0.0, 0.0), 100).unwrap_err().field,
            "track.window.margin"
        );
    }

    /// The data under the window repeat but for the gaps: a uniform stretch and one whose
    /// sleepers are voided here and there do (their all-bearing track repeats: its band of A⁻¹ is
    /// computed whole), one where any other field changes does not (its band is computed on
    /// demand, rebuilt at every shift).
    #[test]
    fn the_support_repeats_whatever_the_gaps() {
        let under = |data: Vec<[f64; 13]>| RouteUnderWindow { start: 0, data };
        let uniform = [1.0; 13];
        let mut voided = uniform;
        voided[Changed::GAP] = 5e-4;
        assert!(under(vec![uniform; 4]).support_repeats());
        assert!(under(vec![uniform, voided, uniform, voided]).support_repeats());
        for field in (0..13).filter(|&f| f != Changed::GAP) {
            let mut changed = uniform;
            changed[field] = 1.2;
            assert!(
                !under(vec![uniform, uniform, changed, uniform]).support_repeats(),
                "field {field}"
            );
        }
    }
}
