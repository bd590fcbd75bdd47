//! [`TrainTrack`], the `fmi2::Model`: value references, through the typed bindings of
//! [`variables`](super::variables), to `Config` fields (parameters, settable before
//! fmi2ExitInitializationMode), the inputs and the `Simulation`'s outputs.

use super::run::Run;
use super::snapshot::Snapshot;
use super::variables::{
    boolean, boolean_output, check_input, input_field, input_value, integer, integer_output, integer_parameter,
    integer_value, real, real_output, real_parameter, set_integer_parameter, string, string_parameter, variable,
    BooleanVariable, IntegerVariable, RealInput, RealParameter, RealVariable, StringVariable, Variable, GUID,
};
use crate::model::{Config, Inputs, Simulation};
use fmi2::{Model, Phase};

/// The FMU's model: parameters, and the run they configure.
pub struct TrainTrack {
    config: Config,
    run: Run,
}

/// What a Real write goes to.
#[derive(Clone, Copy, Debug)]
enum RealTarget {
    Parameter(RealParameter),
    Input(RealInput),
}

fn is_output(vr: u32, var: &Variable) -> String {
    format!("vr = {vr} ({}) is an output; outputs cannot be set", var.name)
}

/// Parameters are fixed: settable only before the simulation exists.
fn fixed(var: &Variable, phase: Phase) -> Result<(), String> {
    match phase {
        Phase::Instantiated | Phase::InitializationMode => Ok(()),
        _ => Err(format!(
            "{} is a fixed parameter; it can be set only before fmi2ExitInitializationMode, not in state {}",
            var.name,
            phase.name()
        )),
    }
}

impl TrainTrack {
    /// The simulation of the current parameters, built on first use (outputs read in
    /// initialization mode show the initial state) and started in the equilibrium under the
    /// inputs set so far (model.md 2d). On an error the run stays as it was.
    fn simulation(&mut self) -> Result<&mut Simulation, String> {
        if let Run::Pending(inputs) = &self.run {
            let mut sim = Simulation::new(&self.config).map_err(|e| e.to_string())?;
            sim.start_with(inputs).map_err(|e| e.to_string())?;
            self.run = Run::Built(Box::new(sim));
        }
        match &mut self.run {
            Run::Built(sim) => Ok(sim),
            Run::Pending(_) => Err("the simulation was not built".into()),
        }
    }

    /// The simulation an output of `var` is read from.
    fn outputs(&mut self, var: &Variable) -> Result<&Simulation, String> {
        let name = var.name;
        self.simulation()
            .map(|sim| &*sim)
            .map_err(|e| format!("{name} cannot be computed: {e}"))
    }

    /// The Real parameter or input `vr` names, if `value` may be written to it in `phase`. Inputs
    /// are settable between steps too; parameters only before the simulation exists.
    fn real_target(vr: u32, value: f64, phase: Phase) -> Result<RealTarget, String> {
        let (var, binding) = real(vr)?;
        let target = match binding {
            RealVariable::Input(i) => match phase {
                Phase::Instantiated | Phase::InitializationMode | Phase::StepComplete => RealTarget::Input(i),
                _ => {
                    return Err(format!(
                        "{} is an input; it can be set before, during and after initialization, not in state {}",
                        var.name,
                        phase.name()
                    ))
                }
            },
            RealVariable::Parameter(p) => {
                fixed(var, phase)?;
                RealTarget::Parameter(p)
            }
            RealVariable::Output(_) => return Err(is_output(vr, var)),
        };
        if !value.is_finite() {
            return Err(format!("{} = {value}: expected a finite number", var.name));
        }
        if let RealTarget::Input(i) = target {
            check_input(var.name, i, value)?;
        }
        Ok(target)
    }

    pub fn config(&self) -> &Config {
        &self.config
    }
}

impl Model for TrainTrack {
    const GUID: &'static str = GUID;
    type Snapshot = Snapshot;

    fn new() -> Self {
        Self {
            config: Config::default(),
            run: Run::Pending(Inputs::zero()),
        }
    }

    fn variable_name(vr: u32) -> Option<&'static str> {
        variable(vr).ok().map(|v| v.name)
    }

    fn check_real(&self, vr: u32, value: f64, phase: Phase) -> Result<(), String> {
        Self::real_target(vr, value, phase).map(|_| ())
    }

    fn check_integer(&self, vr: u32, value: i32, phase: Phase) -> Result<(), String> {
        let (var, binding) = integer(vr)?;
        match binding {
            IntegerVariable::Parameter(p) => {
                fixed(var, phase)?;
                integer_value(p, value).map(|_| ())
            }
            IntegerVariable::Output(_) => Err(is_output(vr, var)),
        }
    }

    /// Every Boolean variable is an output, so this refuses them all.
    fn check_boolean(&self, vr: u32, _value: bool, _phase: Phase) -> Result<(), String> {
        let (var, binding) = boolean(vr)?;
        match binding {
            BooleanVariable::Output(_) => Err(is_output(vr, var)),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64, phase: Phase) -> Result<(), String> {
        match Self::real_target(vr, value, phase)? {
            RealTarget::Parameter(p) => {
                *real_parameter(&mut self.config, p) = value;
                self.run.discard();
            }
            RealTarget::Input(i) => match &mut self.run {
                Run::Pending(inputs) => *input_field(inputs, i) = value,
                Run::Built(sim) => {
                    // Set before the first step, an input enters the start's equilibrium; a start
                    // that cannot settle leaves the run as it was.
                    if matches!(phase, Phase::Instantiated | Phase::InitializationMode) {
                        let mut started = sim.clone();
                        *input_field(started.inputs_mut(), i) = value;
                        started.restart().map_err(|e| e.to_string())?;
                        *sim = started;
                    } else {
                        *input_field(sim.inputs_mut(), i) = value;
                    }
                }
            },
        }
        Ok(())
    }

    fn set_integer(&mut self, vr: u32, value: i32, phase: Phase) -> Result<(), String> {
        let (var, binding) = integer(vr)?;
        match binding {
            IntegerVariable::Parameter(p) => {
                fixed(var, phase)?;
                set_integer_parameter(&mut self.config, integer_value(p, value)?);
                self.run.discard();
                Ok(())
            }
            IntegerVariable::Output(_) => Err(is_output(vr, var)),
        }
    }

    fn set_boolean(&mut self, vr: u32, value: bool, phase: Phase) -> Result<(), String> {
        self.check_boolean(vr, value, phase)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, String> {
        let (var, binding) = real(vr)?;
        match binding {
            RealVariable::Parameter(p) => Ok(*real_parameter(&mut self.config, p)),
            RealVariable::Input(i) => Ok(input_value(self.run.inputs(), i)),
            RealVariable::Output(o) => Ok(real_output(self.outputs(var)?, o)),
        }
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, String> {
        let (var, binding) = integer(vr)?;
        match binding {
            IntegerVariable::Parameter(p) => Ok(integer_parameter(&self.config, p)),
            IntegerVariable::Output(o) => Ok(integer_output(self.outputs(var)?, o)),
        }
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, String> {
        let (var, binding) = boolean(vr)?;
        match binding {
            BooleanVariable::Output(o) => Ok(boolean_output(self.outputs(var)?, o)),
        }
    }

    /// The String variables are the parameters `rail.profile` and `track.route` (file paths).
    fn check_string(&self, vr: u32, _value: &str, phase: Phase) -> Result<(), String> {
        let (var, binding) = string(vr)?;
        match binding {
            StringVariable::Parameter(_) => fixed(var, phase),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str, phase: Phase) -> Result<(), String> {
        let (var, binding) = string(vr)?;
        match binding {
            StringVariable::Parameter(p) => {
                fixed(var, phase)?;
                *string_parameter(&mut self.config, p) = value.to_string();
            }
        }
        self.run.discard();
        Ok(())
    }

    fn get_string(&mut self, vr: u32) -> Result<String, String> {
        match string(vr)?.1 {
            StringVariable::Parameter(p) => Ok(string_parameter(&mut self.config, p).clone()),
        }
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        self.simulation().map(|_| ())
    }

    fn check_step(&self, h: f64) -> Result<(), String> {
        match self.run.simulation() {
            Some(sim) => sim.check_step(h).map_err(|e| format!("communicationStepSize: {e}")),
            None => Ok(()),
        }
    }

    fn do_step(&mut self, h: f64) -> Result<Option<String>, String> {
        let sim = self.simulation()?;
        let stop = sim.step_noting_stop(h).map_err(|e| e.to_string())?;
        let notes: Vec<String> = stop
            .map(|s| s.to_string())
            .into_iter()
            .chain(sim.step_change_note())
            .chain(sim.profile_repeat_note())
            .collect();
        Ok((!notes.is_empty()).then(|| notes.join("; ")))
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot::of(&self.config, &self.run)
    }

    fn check_snapshot(snapshot: &Snapshot, phase: Phase) -> Result<(), String> {
        let built = snapshot.simulation.is_some();
        let fits = match phase {
            Phase::Instantiated => !built,
            Phase::InitializationMode => true,
            Phase::StepComplete | Phase::Terminated | Phase::Error => built,
            Phase::Fatal => false,
        };
        if fits {
            return Ok(());
        }
        let has = if built { "has a simulation" } else { "has no simulation" };
        Err(format!(
            "the state is in phase {} but {has}; it does not fit that phase",
            phase.name()
        ))
    }

    fn restore(&mut self, snapshot: &Snapshot) -> Result<(), String> {
        snapshot.load_into(&mut self.config, &mut self.run)
    }

    /// The simulation's clock, to within one solver.dt (the slivers below the step resolution a
    /// host's rounded steps leave unintegrated, 2^-20 dt per call at most) and 1e-9 of the time.
    fn clock(snapshot: &Snapshot) -> Option<(f64, f64)> {
        let dt = snapshot.config.solver.dt;
        let t = snapshot.simulation.as_ref()?.clock.time(dt);
        Some((t, dt + 1e-9 * t.abs()))
    }

    fn serialize(snapshot: &Snapshot) -> Vec<u8> {
        snapshot.to_bytes()
    }

    fn deserialize(bytes: &[u8]) -> Result<Snapshot, String> {
        Snapshot::from_bytes(bytes)
    }
}
