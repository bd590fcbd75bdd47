//! TrainTrack's FMU state: everything that determines the model's future, and the checks a
//! restored or deserialized one must pass (its bytes may be crafted even with a valid checksum).

use super::run::Run;
use crate::model::config::{MAX_PROBES, MAX_VEHICLES};
use crate::model::inputs;
use crate::model::irregularity::ProfilePoints;
use crate::model::track::RouteTable;
use crate::model::{Config, Inputs, Simulation, SolverSettings, State};
use serde::{Deserialize, Serialize};

/// The parameters, and the host's inputs or, once built, the simulation's state (which holds
/// them) with the measured profile's points (so that a restore reads no file): exactly one of
/// `pending` and `simulation`, as in [`Run`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub config: Config,
    pub pending: Option<Inputs>,
    pub simulation: Option<State>,
    /// The points read from `rail.profile` when the simulation was built (None without one).
    #[serde(default)]
    pub profile: Option<ProfilePoints>,
    /// The rows read from `track.route` when the simulation was built (None without one).
    #[serde(default)]
    pub route: Option<RouteTable>,
}

impl Snapshot {
    /// What the FMU's setters can produce: parameters valid or not yet validated, inputs within
    /// their shape, never what no setter can produce.
    pub fn check(&self) -> Result<(), String> {
        check_fmu_config(&self.config)?;
        match (&self.pending, &self.simulation) {
            (Some(inputs), None) => check_fmu_inputs(inputs),
            (None, Some(state)) => check_fmu_inputs(&state.inputs),
            (Some(_), Some(_)) => Err("the state holds inputs twice: pending ones and the simulation's".into()),
            (None, None) => Err("the state holds neither inputs nor a simulation".into()),
        }
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("Config and SimState serialize to JSON")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, String> {
        serde_json::from_slice(bytes).map_err(|e| format!("the serialized model state is invalid: {e}"))
    }
}

/// A configuration from the FMU's setters: never the oracles' moving forces or solver settings
/// the FMU does not expose.
fn check_fmu_config(config: &Config) -> Result<(), String> {
    if !config.moving_forces.is_empty() {
        return Err("the state holds moving forces, which the FMU has no parameter for".into());
    }
    let exposed = SolverSettings {
        dt: config.solver.dt,
        method: config.solver.method,
        ..Default::default()
    };
    if config.solver != exposed {
        return Err(
            "the state holds solver settings the FMU does not expose (only solver.dt and solver.method)".into(),
        );
    }
    if !(1..=MAX_PROBES).contains(&config.probes.count) {
        return Err(format!(
            "the state reads {} probes; the FMU has 1..={MAX_PROBES}",
            config.probes.count
        ));
    }
    if config.vehicles > MAX_VEHICLES {
        return Err(format!(
            "the state has {} vehicles; the FMU has at most {MAX_VEHICLES}",
            config.vehicles
        ));
    }
    Ok(())
}

/// Inputs as the setters leave them: one pair of actuator forces per vehicle with outputs, finite.
fn check_fmu_inputs(inputs: &Inputs) -> Result<(), String> {
    if inputs.actuator.len() != MAX_VEHICLES {
        return Err(format!(
            "the state has actuator inputs for {} vehicles; the FMU has {MAX_VEHICLES}",
            inputs.actuator.len()
        ));
    }
    // The setters' ranges, which also refuse non-finite values.
    inputs::check_train_acceleration("the state's train.acceleration", inputs.train_acceleration)
        .map_err(|e| e.to_string())?;
    for f in inputs.actuator.iter().flatten() {
        inputs::check_actuator_force("the state's actuator.F", *f).map_err(|e| e.to_string())?;
    }
    Ok(())
}

impl Snapshot {
    /// The FMU state of an instance with parameters `config` and inputs or simulation `run`.
    pub(super) fn of(config: &Config, run: &Run) -> Snapshot {
        let simulation = run.simulation();
        Snapshot {
            config: config.clone(),
            pending: simulation.is_none().then(|| run.inputs().clone()),
            simulation: simulation.map(|s| s.state().clone()),
            profile: simulation.and_then(|s| s.profile_points().cloned()),
            route: simulation.and_then(|s| s.route_table().cloned()),
        }
    }

    /// Restores an instance's `config` and `run` from this snapshot. Atomic: the snapshot is
    /// checked as strictly as parameters from setters (the same validation) and its state against
    /// the simulation it builds; nothing changes on an error.
    pub(super) fn load_into(&self, config: &mut Config, run: &mut Run) -> Result<(), String> {
        self.check()?;
        match (&self.pending, &self.simulation) {
            (_, Some(state)) => self.load_simulation(state, config, run),
            (Some(_), None) if self.profile.is_some() => {
                Err("the state holds a profile's points but no simulation built from them".into())
            }
            (Some(_), None) if self.route.is_some() => {
                Err("the state holds a route's rows but no simulation built from them".into())
            }
            (Some(inputs), None) => {
                *config = self.config.clone();
                *run = Run::Pending(inputs.clone());
                Ok(())
            }
            (None, None) => Err("the state holds neither inputs nor a simulation".into()),
        }
    }

    fn load_simulation(&self, state: &State, config: &mut Config, run: &mut Run) -> Result<(), String> {
        // Rebuilding costs a matrix set-up; reuse the simulation when the parameters and the
        // profile's points agree. The points come from the state: a restore reads no file. A
        // refused restore changes neither the reused simulation nor anything else.
        let reusable = run.simulation().is_some_and(|s| {
            s.config() == &self.config
                && s.profile_points() == self.profile.as_ref()
                && s.route_table() == self.route.as_ref()
        });
        match run {
            Run::Built(sim) if reusable => sim.restore(state)?,
            _ => {
                let mut rebuilt = Simulation::from_state(&self.config, self.profile.as_ref(), self.route.as_ref())
                    .map_err(|e| format!("the state's parameters are invalid: {e}"))?;
                rebuilt.restore(state)?;
                *run = Run::Built(Box::new(rebuilt));
            }
        }
        *config = self.config.clone();
        Ok(())
    }
}
