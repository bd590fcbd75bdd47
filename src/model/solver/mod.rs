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
    /// recent one): the same numbers as a new cache, without allocating its workspace again (nor,
    /// on demand, its band). On an error the cache is left empty, to be rebuilt before the next
    /// step.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::Config;
    use crate::model::track::{Support, TrackExtent};
    use crate::model::Simulation;

    /// Two vehicles at 60 m/s in their window on two layers over a route whose pad stiffness
    /// changes at every sleeper (`path`), the front at `x0`: the window's data do not repeat.
    fn changing_window(path: &std::path::Path, x0: f64) -> Config {
        let mut c = Config {
            vehicles: 2,
            speed: 60.0,
            x0,
            ..Config::default()
        };
        c.track.extent = TrackExtent::Endless;
        c.track.support = Support::TwoLayer;
        c.track.route = path.to_string_lossy().into_owned();
        c
    }

    /// The route of [`changing_window`], from 200 m behind the origin to 600 m past it.
    fn changing_route(name: &str) -> std::path::PathBuf {
        let c = Config::default();
        let (spacing, k) = (c.track.sleepers.spacing, c.track.sleepers.pad_k);
        let mut text = String::from("x,pad.k\n");
        for i in -320..960 {
            text += &format!("{},{}\n", i as f64 * spacing, k * (1.0 + 0.2 * (0.7 * i as f64).sin()));
        }
        let path = std::env::temp_dir().join(format!("traintrack-steppers-{}-{name}.csv", std::process::id()));
        std::fs::write(&path, text).unwrap();
        path
    }

    /// Steps of lengths `hs` as the simulation takes them, the step in use dt (the train stays
    /// within its window: no shift).
    fn take_steps(steppers: &mut Steppers, sys: &System, state: &mut State, hs: &[f64]) {
        let mut contacts = ContactSet::new(sys.law, sys.train.axles(), sys.train.axle_load);
        for &h in hs {
            let motion = state.motion.advanced(h, state.inputs.train_acceleration);
            state.update_contacts(sys, &mut contacts, &motion);
            steppers
                .advance(sys, h, sys.config.solver.dt, &mut contacts, state)
                .unwrap();
            state.motion = motion;
            for (flag, contact) in state.in_contact.iter_mut().zip(&contacts.axles) {
                *flag = contact.in_contact;
            }
        }
    }

    fn bits(state: &State) -> Vec<u64> {
        [&state.q, &state.qd, &state.qdd, &state.x, &state.xd, &state.p]
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    }

    /// 200 steps of dt with a shortened step of 0.37 dt every 50th (a second, on-demand stepper).
    fn steps(dt: f64) -> Vec<f64> {
        (0..200).map(|i| if i % 50 == 49 { 0.37 * dt } else { dt }).collect()
    }

    /// A cache rebuilt for another window's track in the buffers of one that has stepped there
    /// (its band's rows filled, a shortened step's stepper cached) steps as a cache built new for
    /// that track, bit for bit, with either band for the step in use; and holds as many bytes.
    #[test]
    fn a_cache_rebuilt_in_its_old_buffers_steps_as_a_new_one_bit_for_bit() {
        let path = changing_route("rebuilt");
        let (before, after) = (
            Simulation::new(&changing_window(&path, 100.0)).unwrap(),
            Simulation::new(&changing_window(&path, 103.75)).unwrap(),
        );
        assert_ne!(before.window_x0(), after.window_x0(), "two windows");
        let dt = before.config().solver.dt;
        for band in [Band::Whole, Band::OnDemand] {
            let mut reused = Steppers::new(before.system(), band).unwrap();
            take_steps(&mut reused, before.system(), &mut before.state().clone(), &steps(dt));
            reused.rebuild(after.system(), band).unwrap();
            let mut fresh = Steppers::new(after.system(), band).unwrap();
            assert_eq!(reused.inverse_bytes(), fresh.inverse_bytes(), "{band:?}");
            let (mut a, mut b) = (after.state().clone(), after.state().clone());
            take_steps(&mut reused, after.system(), &mut a, &steps(dt));
            take_steps(&mut fresh, after.system(), &mut b, &steps(dt));
            assert!(bits(&a) == bits(&b), "{band:?}");
        }
        std::fs::remove_file(path).unwrap();
    }

    /// The memory check reads the stepper's own factorization at dt: the reserve it computes is
    /// exactly the budget it accepts, at set-up and at a rebuild alike, and one byte less is
    /// refused by both with the same numbers (the dt band's width, the window's DOFs, the bytes
    /// reserved).
    #[test]
    fn the_memory_check_refuses_the_same_budget_with_the_same_numbers_at_set_up_and_at_a_rebuild() {
        let path = changing_route("memory");
        let sim = Simulation::new(&changing_window(&path, 100.0)).unwrap();
        let budget = |bytes: usize| {
            let mut sys = sim.system().clone();
            sys.config.solver.max_inverse_bytes = bytes;
            sys
        };
        let Err(SetupError::InverseTooLarge { width, dofs, bytes, .. }) = Steppers::new(&budget(1), Band::Whole) else {
            panic!("a budget of one byte is refused")
        };
        let dt = Factored::new(
            sim.system(),
            &Newmark::new(sim.config().solver.dt),
            &sim.config().solver,
        )
        .unwrap();
        assert_eq!(
            (width, dofs),
            ((dt.bytes() / 8 / dofs - 1) / 2, sim.system().track.dofs())
        );
        for band in [Band::Whole, Band::OnDemand] {
            let set_up = |sys: &System| Steppers::new(sys, band).map(|_| ());
            let rebuilt = |sys: &System| Steppers::new(sim.system(), band).unwrap().rebuild(sys, band);
            for check in [&set_up as &dyn Fn(&System) -> Result<(), SetupError>, &rebuilt] {
                assert_eq!(check(&budget(bytes)), Ok(()), "{band:?}");
                let refused = SetupError::InverseTooLarge {
                    width,
                    dofs,
                    bytes,
                    limit: bytes - 1,
                };
                assert_eq!(check(&budget(bytes - 1)), Err(refused), "{band:?}");
            }
        }
        std::fs::remove_file(path).unwrap();
    }

    /// Over a window whose data do not repeat, the step in use with its band of A⁻¹ on demand
    /// against the whole band: the track's state to 1e-13 of its peak and the wheel forces to
    /// 1e-13 Q after 200 steps (measured 4.4e-15 and 1.8e-15), and not bit for bit (the rows are solved over a
    /// truncated range).
    #[test]
    fn the_band_on_demand_steps_as_the_whole_band_to_a_rounding() {
        let path = changing_route("on-demand");
        let sim = Simulation::new(&changing_window(&path, 100.0)).unwrap();
        let (sys, dt, q) = (sim.system(), sim.config().solver.dt, sim.config().axle_load());
        let (mut whole, mut on_demand) = (sim.state().clone(), sim.state().clone());
        take_steps(
            &mut Steppers::new(sys, Band::Whole).unwrap(),
            sys,
            &mut whole,
            &steps(dt),
        );
        take_steps(
            &mut Steppers::new(sys, Band::OnDemand).unwrap(),
            sys,
            &mut on_demand,
            &steps(dt),
        );
        let peak = whole.q.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let worst =
            |a: &[f64], b: &[f64], scale: f64| a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max);
        let (track, forces) = (worst(&whole.q, &on_demand.q, peak), worst(&whole.p, &on_demand.p, q));
        eprintln!("on demand vs whole: track {track:e} of peak, forces {forces:e} Q");
        assert!(
            bits(&whole) != bits(&on_demand),
            "the two bands are not the same computation"
        );
        assert!(track < 1e-13 && forces < 1e-13, "{track:e}, {forces:e}");
        std::fs::remove_file(path).unwrap();
    }
}
