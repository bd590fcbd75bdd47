//! What a validated [`Config`] builds once and never changes while the simulation runs: the
//! track and its matrices, the train's layout, the vehicle matrices and the contact law. One
//! exception: the endless track's window over a route ([`super::track::Route`]) has the matrices
//! of the stretch under it, which the simulation reassembles when a shift changes that stretch
//! (model.md 2e).

use super::config::{Config, VehicleConfig};
use super::contact::ContactLaw;
use super::irregularity::{Irregularity, ProfilePoints};
use super::limits::{MAX_ACTUATOR_FORCE, MAX_ELEMENTS};
use super::refinement::Refinement;
use super::track::window::Window;
use super::track::{Route, RouteTable, Shape, Track, TrackExtent, TrackMatrices, Voids};
use super::train::Train;
use super::validation::{reject, ConfigError};
use super::vehicle::{self, VehicleMatrices};

#[derive(Clone, Debug)]
pub struct System {
    pub config: Config,
    pub law: ContactLaw,
    /// The compliant track computed: the section [0, L], or the endless track's window.
    pub track: Track,
    pub matrices: TrackMatrices,
    /// How the window follows the train (extent 2); None for the section.
    pub window: Option<Window>,
    pub train: Train,
    pub vehicle: VehicleMatrices,
    /// r(x) along the route and the wheel flat.
    pub irregularity: Irregularity,
    /// The support along the route (`track.route`), None without one.
    pub route: Option<Route>,
    /// The voided sleepers of the computed track (None without any), and which of them the
    /// matrices hold as bearing.
    pub voids: Option<(Voids, Vec<bool>)>,
    /// Over a route with voids: the matrices with every voided layer bearing and no offset, which
    /// the fast stepper factors (the open layers are its low-rank correction); they change only
    /// where the route's other data do. None without gaps on the route: `matrices` is that.
    pub all_bearing: Option<TrackMatrices>,
    pub bounds: PhysicalBounds,
    /// The bounds DOF by DOF, for the check after every step.
    pub dof_bounds: DofBounds,
    /// How the internal step follows the train (model.md 5).
    pub refinement: Refinement,
}

/// [`PhysicalBounds`] spread over the state vectors: the bound of every track DOF (a rail
/// deflection or slope; the sleepers and ballast masses take the rail's deflection bound) and of
/// every vehicle DOF, computed once so that the check after a step is a plain comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct DofBounds {
    pub track: Vec<f64>,
    pub vehicles: Vec<f64>,
}

impl DofBounds {
    fn new(bounds: &PhysicalBounds, track: &Track, config: &Config) -> Self {
        let rail = |i: usize| {
            if track.layout.is_rail_slope(i) {
                bounds.rail_slope
            } else {
                bounds.rail_deflection
            }
        };
        Self {
            track: (0..track.dofs()).map(rail).collect(),
            vehicles: (0..config.vehicles * vehicle::DOFS)
                .map(|i| bounds.vehicle_dof(&config.vehicle, i % vehicle::DOFS))
                .collect(),
        }
    }
}

/// Limits no physical response of this system comes near: a step that passes one has diverged.
/// Each DOF is bounded by its own physical scale, times a stated factor: the rail by the static
/// point-load deflection of its support, the vehicles by their suspension travel under the largest
/// loads the inputs may put on them, so that no accepted input or irregularity reaches a bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicalBounds {
    /// The track's static deflection under the largest point load, m
    /// ([`TrackConfig::point_load_deflection`]).
    pub static_deflection: f64,
    /// Rail deflections (the track's w DOFs) beyond this are refused, m.
    pub rail_deflection: f64,
    /// Rail slopes (the track's w' DOFs) beyond this are refused: the deflection bound times β, the
    /// rate at which a beam's deflection under a point load changes.
    pub rail_slope: f64,
    /// A vehicle's bounces beyond this are refused, m; its pitch angles beyond this over the lever
    /// arm of the pitching part (a for the body, b for a bogie).
    pub vehicle_travel: f64,
    /// Contact forces beyond this are refused, N. Far above the one-step impulse of rigid contact
    /// at a section end (a few hundred Q at 300 m/s).
    pub force: f64,
}

impl PhysicalBounds {
    /// A voided sleeper may sink by its gap before it bears: `largest_gap` adds to the scale.
    fn new(config: &Config, axle_load: f64, largest_r: f64, largest_gap: f64) -> Self {
        let t = &config.track;
        let train_load = if config.vehicles > 0 { axle_load } else { 0.0 };
        let load = config
            .moving_forces
            .iter()
            .fold(train_load, |m, &(_, f)| m.max(f.abs()));
        let static_deflection = t.point_load_deflection(load);
        let scale = if static_deflection > 0.0 {
            static_deflection + largest_gap
        } else {
            f64::INFINITY
        };
        let rail_deflection = config.solver.displacement_bound * scale;
        Self {
            static_deflection,
            rail_deflection,
            rail_slope: rail_deflection * t.beta(),
            // A wheel rides on the rail and its irregularity, so the vehicle's bound holds the
            // rail's on top of its own.
            vehicle_travel: config.solver.travel_bound * (suspension_travel(config) + largest_r) + rail_deflection,
            force: config.solver.force_bound * axle_load,
        }
    }

    /// The bound of vehicle DOF `dof` (0..DOFS within a vehicle): a length for bounces, an angle
    /// for pitches.
    pub fn vehicle_dof(&self, v: &VehicleConfig, dof: usize) -> f64 {
        match dof {
            vehicle::BODY_PHI => self.vehicle_travel / v.a,
            d if vehicle::BOGIE.iter().any(|&(_, phi)| phi == d) => self.vehicle_travel / v.b,
            _ => self.vehicle_travel,
        }
    }
}

/// The static deflection of both suspension stages under the largest forces they carry, m: the
/// secondary carries half the body's weight and an actuator force, the primary a quarter of the
/// body's and half the bogie's weight and half an actuator force.
fn suspension_travel(config: &Config) -> f64 {
    let (v, g, f) = (&config.vehicle, config.gravity, MAX_ACTUATOR_FORCE);
    (g * v.mc / 2.0 + f) / v.k2 + (g * (v.mc / 4.0 + v.mt / 2.0) + f / 2.0) / v.k1
}

impl System {
    /// The system of `config`, its measured profile read from the file it names.
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.validate()?;
        let route = Route::build(&config.track.route, config.track.support, None)?;
        Self::with(config, Irregularity::new(&config.rail)?, route)
    }

    /// The system of `config` with the measured profile's points and the route's rows of an FMU
    /// state (no file read).
    pub fn from_state(
        config: &Config,
        points: Option<&ProfilePoints>,
        route: Option<&RouteTable>,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        if !config.track.route.is_empty() && route.is_none() {
            return Err(reject(
                "track.route",
                format!("\"{}\"", config.track.route),
                "no file: the state holds no route's rows for it",
            ));
        }
        let route = Route::build(&config.track.route, config.track.support, route)?;
        Self::with(config, Irregularity::from_state(&config.rail, points)?, route)
    }

    fn with(config: &Config, irregularity: Irregularity, route: Option<Route>) -> Result<Self, ConfigError> {
        let train = Train::new(config.vehicles, &config.vehicle, config.axle_load());
        let (track, window) = match config.track.extent {
            TrackExtent::Section => (Track::new(&config.track), None),
            TrackExtent::Endless => {
                // The route's period and DOFs per period (an element, or a sleeper bay), which the
                // window repeats; the route's own length plays no part.
                let route = config.track.layout();
                let window = Window::new(
                    route.period,
                    route.stride,
                    config.track.window_margin,
                    load_extent(config, &train),
                    MAX_ELEMENTS / config.track.elements_per_period(),
                )?;
                (Track::new(&window.section(&config.track)), Some(window))
            }
        };
        let refinement = config
            .refinement()
            .counting("rail.profile", irregularity.profile_wavelength());
        config.check_resolution(&refinement)?;
        let largest_gap = route.as_ref().map_or(0.0, Route::largest_gap);
        // The bounds of the softest track along the route (the parameters' without one).
        let softest = Config {
            track: route
                .as_ref()
                .map_or_else(|| config.track.clone(), |r| r.softest(&config.track)),
            ..config.clone()
        };
        let bounds = PhysicalBounds::new(&softest, train.axle_load, irregularity.largest(), largest_gap);
        // The track at the start: the section, or the window with the train centred in it.
        let start_origin = window.as_ref().map_or(0.0, |w| w.origin(w.centred(config.x0)));
        // Every voided layer open at first: the start finds which bear (model.md 2d).
        let voids = route
            .as_ref()
            .and_then(|r| Voids::new(&track, &config.track, r, start_origin))
            .map(|v| {
                let n = v.voids.len();
                (v, vec![false; n])
            });
        let all_bearing =
            (largest_gap > 0.0).then(|| TrackMatrices::new(&track, &config.track, route.as_ref(), start_origin, None));
        Ok(Self {
            all_bearing,
            window,
            dof_bounds: DofBounds::new(&bounds, &track, config),
            bounds,
            refinement,
            config: config.clone(),
            law: config.contact_law()?,
            matrices: TrackMatrices::new(
                &track,
                &config.track,
                route.as_ref(),
                start_origin,
                voids.as_ref().map(|(v, b)| (v, &b[..])),
            ),
            voids,
            route,
            track,
            train,
            vehicle: vehicle::matrices(&config.vehicle),
            irregularity,
        })
    }

    /// The moving forces (no vehicle) that stand on the compliant track with the train front at
    /// `x_front` and the computed track's rear end at route position `origin`: their shapes and
    /// sizes.
    pub fn moving_loads(&self, x_front: f64, origin: f64) -> impl Iterator<Item = (Shape, f64)> + '_ {
        self.config
            .moving_forces
            .iter()
            .filter_map(move |&(d, f)| self.track.shape_at(x_front - d - origin).map(|s| (s, f)))
            .chain(self.matrices.preload.iter().copied())
    }

    /// The matrices the fast stepper factors: with every voided layer bearing.
    pub fn stepped_matrices(&self) -> &TrackMatrices {
        self.all_bearing.as_ref().unwrap_or(&self.matrices)
    }

    /// Route position of the computed track's rear end for a window `start` periods along the
    /// route; 0 for the section (whose positions are route positions).
    pub fn origin(&self, start: i64) -> f64 {
        self.window.as_ref().map_or(0.0, |w| w.origin(start))
    }
}

/// Distances behind the train front of its front-most and rear-most loads (axles and moving
/// forces); the window holds everything between them.
fn load_extent(config: &Config, train: &Train) -> (f64, f64) {
    let distances = train
        .axle_distances
        .iter()
        .copied()
        .chain(config.moving_forces.iter().map(|&(d, _)| d));
    let (front, rear) = distances.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| (lo.min(d), hi.max(d)));
    if front <= rear {
        (front, rear)
    } else {
        (0.0, 0.0)
    }
}
