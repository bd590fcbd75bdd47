//! The per-step linear algebra: the fast moving-low-rank solver and the plain reference solve.
//! Both advance the same Newmark step from the same [`ContactSet`]; `fast` is the production
//! path, `reference` checks it. [`Steppers`] keeps the machinery of recurring step lengths.

pub mod fast;
mod open_layers;
pub mod reference;

use super::contact::ContactSet;
use super::numerics::newmark::Newmark;
use super::settings::{SolverKind, SolverSettings};
use super::state::{State, TrackScreen};
use super::system::System;
pub use fast::Band;
use fast::{Factored, FastStepper};
use std::fmt;

/// Why the machinery of a step length could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SetupError {
    /// The track's step matrix lost positive definiteness (data far outside the physical range).
    TrackNotPositiveDefinite { dof: usize, pivot: f64 },
    /// The stored band of A⁻¹ would take more memory than the instance may use.
    InverseTooLarge {
        width: usize,
        dofs: usize,
        bytes: usize,
        limit: usize,
    },
    /// A vehicle's step matrix is singular for these data.
    SingularVehicle,
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TrackNotPositiveDefinite { dof, pivot } => write!(f, "track step matrix not positive definite at DOF {dof} (pivot {pivot:e})"),
            Self::InverseTooLarge { width, dofs, bytes, limit } => write!(
                f,
                "the track's influence band of {width} DOFs over {dofs} DOFs needs {:.1} MiB (limit {:.1} MiB for all cached steppers): use fewer elements or a shorter step",
                *bytes as f64 / MIB,
                *limit as f64 / MIB
            ),
            Self::SingularVehicle => write!(f, "a vehicle's step matrix is singular"),
        }
    }
}

/// Route positions as "x = 50.4, 51 m".
pub fn sleepers_at(sleepers_x: &[f64]) -> String {
    let xs: Vec<String> = sleepers_x.iter().map(|&x| super::validation::number(x)).collect();
    format!("x = {} m", xs.join(", "))
}

const MIB: f64 = (1 << 20) as f64;

/// Why a step could not be taken.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The machinery for this step length could not be built.
    Setup(SetupError),
    /// The contact law's iteration did not converge within the limit; `axle` (0-based) fit worst.
    NotConverged { axle: usize },
    /// The set of bearing layers under voided sleepers (model.md 2e) still changed after
    /// `iterations` solves of the step; `sleepers_x` are the route positions of the voided
    /// sleepers whose layer opened or closed in the last of them.
    BearingNotConverged { sleepers_x: Vec<f64>, iterations: usize },
    /// A vehicle's step matrix is singular for its wheels' linearisation.
    SingularVehicle { vehicle: usize },
    /// The small axle system is singular at this on-track axle.
    SingularAxles { axle: usize },
    /// The reference solver's sparse factorization failed.
    Reference(String),
    /// The law is not stable with this step at the train's speed (it accelerated out of the range).
    Unstable { speed: f64, limit: f64 },
}

impl fmt::Display for StepFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Setup(e) => write!(f, "{e}"),
            Self::NotConverged { axle } => write!(f, "the contact iteration did not converge at axle {}", axle + 1),
            Self::BearingNotConverged { sleepers_x, iterations } => write!(
                f,
                "the bearing set of the voided sleepers did not converge in {iterations} solves: the layers under the sleepers at {} kept opening and closing",
                sleepers_at(sleepers_x)
            ),
            Self::SingularVehicle { vehicle } => write!(f, "vehicle {}'s step matrix is singular", vehicle + 1),
            Self::SingularAxles { axle } => write!(f, "the axle system is singular at axle {}", axle + 1),
            Self::Reference(what) => write!(f, "{what}"),
            Self::Unstable { speed, limit } => write!(f, "unstable at {speed} m/s with steps over {limit} s"),
        }
    }
}

/// The machinery of one step length.
#[derive(Clone, Debug)]
enum Stepper {
    Fast(Box<FastStepper>),
    Reference(Newmark),
}

impl Stepper {
    fn inverse_bytes(&self) -> usize {
        match self {
            Self::Fast(f) => f.inverse_bytes(),
            Self::Reference(_) => 0,
        }
    }
}

/// Steppers by step length, least recently used first: the step in use (dt / 2^k, model.md 5)
/// and the latest other lengths (a shortened last step, the previous step in use). A length
/// seen again costs nothing; a new one costs one set-up, which evicts the least recently used
/// stepper but never the step in use. Their inverse bands together stay within
/// `settings.max_inverse_bytes`.
#[derive(Clone, Debug)]
pub struct Steppers {
    cache: Vec<(u64, Stepper)>,
    /// How a step in use computes its band of A⁻¹ (any other length: on demand).
    in_use: Band,
}

impl Steppers {
    /// The cache with the stepper for dt built (a set-up error is a configuration error), a step
    /// in use computing its band as `in_use` says. The memory for the other steps is reserved up
    /// front, so that no later step can fail for it: the band of A⁻¹ narrows from dt down to some
    /// shorter step and widens again towards the mass matrix's own decay as h -> 0, so no step
    /// shorter than dt needs more than the wider of the bands at dt and at the shortest step the
    /// solver takes (`SolverSettings::shortest_step`).
    pub fn new(sys: &System, in_use: Band) -> Result<Self, SetupError> {
        let mut cache = Vec::with_capacity(sys.config.solver.stepper_cache);
        cache.push((sys.config.solver.dt.to_bits(), stepper_for_dt(sys, in_use, None)?));
        Ok(Self { cache, in_use })
    }

    /// The cache of [`Self::new`] for the track `sys` now has (assembled again under a shifted
    /// window), the stepper for dt set up in the buffers of the cached one for dt (else the most
    /// recent one): the same numbers as a new cache, without allocating its workspace and band
    /// again. On an error the cache is left empty, to be rebuilt before the next step.
    pub fn rebuild(&mut self, sys: &System, in_use: Band) -> Result<(), SetupError> {
        let key = sys.config.solver.dt.to_bits();
        let reused = self.take_buffers(key);
        self.in_use = in_use;
        self.cache.push((key, stepper_for_dt(sys, in_use, reused)?));
        Ok(())
    }

    /// The cached fast stepper for `key`, else the most recent one, taken out of the cache, which
    /// is left empty.
    fn take_buffers(&mut self, key: u64) -> Option<Box<FastStepper>> {
        let i = (self.cache.iter().position(|(k, _)| *k == key)).or(self.cache.len().checked_sub(1))?;
        let (_, stepper) = self.cache.swap_remove(i);
        self.cache.clear();
        match stepper {
            Stepper::Fast(fast) => Some(fast),
            Stepper::Reference(_) => None,
        }
    }

    /// Bytes the cached steppers' inverse bands hold together.
    pub fn inverse_bytes(&self) -> usize {
        self.cache.iter().map(|(_, s)| s.inverse_bytes()).sum()
    }

    /// One Newmark step of length h to the contact set's instant; `in_use` is the step in use,
    /// whose stepper stays cached.
    pub fn advance(
        &mut self,
        sys: &System,
        h: f64,
        in_use: f64,
        contacts: &mut ContactSet,
        state: &mut State,
    ) -> Result<TrackScreen, StepFailure> {
        let i = self.index_for(sys, h, in_use).map_err(StepFailure::Setup)?;
        match &mut self.cache[i].1 {
            Stepper::Fast(fast) => fast.advance(sys, contacts, state),
            Stepper::Reference(nm) => reference::advance(sys, nm, contacts, state).map(|()| TrackScreen::Pending),
        }
    }

    /// Where the stepper for h is, built if it is not cached, moved to the most recent end.
    fn index_for(&mut self, sys: &System, h: f64, in_use: f64) -> Result<usize, SetupError> {
        let key = h.to_bits();
        let last = self.cache.len() - 1;
        if self.cache[last].0 == key {
            return Ok(last);
        }
        if let Some(i) = self.cache.iter().position(|(k, _)| *k == key) {
            self.cache[i..].rotate_left(1);
            return Ok(last);
        }
        let settings = &sys.config.solver;
        let evicted = (self.cache.len() == settings.stepper_cache).then(|| {
            let keep = in_use.to_bits();
            let oldest = self.cache.iter().position(|(k, _)| *k != keep).unwrap_or(0);
            self.cache.remove(oldest).1
        });
        let limit = settings.max_inverse_bytes.saturating_sub(self.inverse_bytes());
        // A step in use (dt / 2^k) runs for many steps: its band as `in_use` says. Any other
        // length (a shortened last step, its pieces, a retry's substeps) computes only the rows
        // it reads. An on-demand band is set up in the buffers of the one it replaces when that
        // was one too.
        let band = if sys.refinement.is_halving(h) {
            self.in_use
        } else {
            Band::OnDemand
        };
        let stepper = match evicted {
            Some(Stepper::Fast(mut fast)) if band == Band::OnDemand && fast.on_demand() => {
                fast.renew(sys, Newmark::new(h), settings, limit)?;
                Stepper::Fast(fast)
            }
            _ => build(sys, Newmark::new(h), settings, limit, band)?,
        };
        self.cache.push((key, stepper));
        Ok(self.cache.len() - 1)
    }
}

/// The stepper for dt, set up in `reused`'s buffers when given; its factorization is the one the
/// memory check reads.
fn stepper_for_dt(sys: &System, in_use: Band, reused: Option<Box<FastStepper>>) -> Result<Stepper, SetupError> {
    let settings = &sys.config.solver;
    let nm = Newmark::new(settings.dt);
    if settings.method == SolverKind::Reference {
        return Ok(Stepper::Reference(nm));
    }
    let at_dt = Factored::new(sys, &nm, settings)?;
    reserve_memory(sys, settings, at_dt.bytes())?;
    // The dt stepper's band (no more than `first` in reserve_memory) fits once the reserve does.
    let fast = match reused {
        Some(mut fast) => {
            fast.renew_with(sys, nm, at_dt, in_use)?;
            fast
        }
        None => Box::new(FastStepper::with_factor(sys, nm, at_dt, in_use)?),
    };
    Ok(Stepper::Fast(fast))
}

/// The memory every cached stepper may need: the dt stepper's (`at_dt` bytes) and, for each other
/// slot, the widest band of a shorter step; when the step in use may be shorter than dt (an
/// irregularity to resolve, model.md 5), the dt stepper may be evicted too, so every slot gets the
/// widest.
fn reserve_memory(sys: &System, settings: &SolverSettings, at_dt: usize) -> Result<(), SetupError> {
    let shortest = Factored::new(sys, &Newmark::new(settings.dt * settings.shortest_step()), settings)?.bytes();
    let widest = at_dt.max(shortest);
    let first = if sys.refinement.shortest.is_some() {
        widest
    } else {
        at_dt
    };
    let needed = first.saturating_add(widest.saturating_mul(settings.stepper_cache - 1));
    if needed > settings.max_inverse_bytes {
        let dofs = sys.track.dofs();
        return Err(SetupError::InverseTooLarge {
            width: (at_dt / 8 / dofs).saturating_sub(1) / 2,
            dofs,
            bytes: needed,
            limit: settings.max_inverse_bytes,
        });
    }
    Ok(())
}

fn build(
    sys: &System,
    nm: Newmark,
    settings: &SolverSettings,
    max_inverse_bytes: usize,
    band: Band,
) -> Result<Stepper, SetupError> {
    Ok(match settings.method {
        SolverKind::Fast => Stepper::Fast(Box::new(FastStepper::new(sys, nm, settings, max_inverse_bytes, band)?)),
        SolverKind::Reference => Stepper::Reference(nm),
    })
}
