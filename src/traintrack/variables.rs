//! The generated bindings (`variables.rs` of fmi2-gen: one enum per type and causality, the value
//! references, the code tables) and where each variant goes: a `Config` field, an input, an
//! output of the simulation. Every match is exhaustive: a variable added to variables.json does
//! not compile until it is bound here.

use crate::model::config::TrackExtent;
use crate::model::config::{MAX_PROBES, MAX_VEHICLES};
use crate::model::inputs;
use crate::model::irregularity::{FlatKind, Spectrum};
use crate::model::track::Rail;
use crate::model::{Config, ContactModel, Inputs, Simulation, SolverKind, Support, TrackEnds};

mod generated {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use generated::*;

/// The `Config` field of a Real parameter.
pub fn real_parameter(c: &mut Config, p: RealParameter) -> &mut f64 {
    let v = &mut c.vehicle;
    match p {
        RealParameter::Speed => &mut c.speed,
        RealParameter::KH => &mut c.kh,
        RealParameter::CH => &mut c.ch,
        RealParameter::X0 => &mut c.x0,
        RealParameter::TrackLength => &mut c.track.length,
        RealParameter::TrackEI => &mut c.track.ei,
        RealParameter::TrackMass => &mut c.track.mass,
        RealParameter::TrackK => &mut c.track.k,
        RealParameter::TrackC => &mut c.track.c,
        RealParameter::TrackMu => &mut c.track.mu,
        RealParameter::WindowMargin => &mut c.track.window_margin,
        RealParameter::RailShear => &mut c.track.rail_shear,
        RealParameter::RailRotaryInertia => &mut c.track.rail_rotary_inertia,
        RealParameter::Dt => &mut c.solver.dt,
        RealParameter::ProbeX(i) => &mut c.probes.x[i],
        RealParameter::Mc => &mut v.mc,
        RealParameter::Jc => &mut v.jc,
        RealParameter::Mt => &mut v.mt,
        RealParameter::Jt => &mut v.jt,
        RealParameter::Mw => &mut v.mw,
        RealParameter::K1 => &mut v.k1,
        RealParameter::C1 => &mut v.c1,
        RealParameter::K2 => &mut v.k2,
        RealParameter::C2 => &mut v.c2,
        RealParameter::A => &mut v.a,
        RealParameter::B => &mut v.b,
        RealParameter::VehicleLength => &mut v.length,
        RealParameter::BodyBendingF => &mut v.bending_f,
        RealParameter::BodyBendingZeta => &mut v.bending_zeta,
        RealParameter::Gravity => &mut c.gravity,
        RealParameter::DipDepth => &mut c.rail.dip_depth,
        RealParameter::DipLength => &mut c.rail.dip_length,
        RealParameter::DipX => &mut c.rail.dip_x,
        RealParameter::JointAngle => &mut c.rail.joint_angle,
        RealParameter::JointX => &mut c.rail.joint_x,
        RealParameter::JointLength => &mut c.rail.joint_length,
        RealParameter::JointSmoothing => &mut c.rail.joint_smoothing,
        RealParameter::PsdLambdaMin => &mut c.rail.psd_lambda_min,
        RealParameter::PsdLambdaMax => &mut c.rail.psd_lambda_max,
        RealParameter::PsdLength => &mut c.rail.psd_length,
        RealParameter::FlatLength => &mut c.rail.flat_length,
        RealParameter::WheelRadius => &mut c.rail.wheel_radius,
        RealParameter::SleeperSpacing => &mut c.track.sleepers.spacing,
        RealParameter::SleeperMass => &mut c.track.sleepers.sleeper_mass,
        RealParameter::PadK => &mut c.track.sleepers.pad_k,
        RealParameter::PadC => &mut c.track.sleepers.pad_c,
        RealParameter::SubstructureK => &mut c.track.sleepers.substructure_k,
        RealParameter::SubstructureC => &mut c.track.sleepers.substructure_c,
        RealParameter::BallastK => &mut c.track.sleepers.ballast_k,
        RealParameter::BallastC => &mut c.track.sleepers.ballast_c,
        RealParameter::BallastMass => &mut c.track.sleepers.ballast_mass,
        RealParameter::SubgradeK => &mut c.track.sleepers.subgrade_k,
        RealParameter::SubgradeC => &mut c.track.sleepers.subgrade_c,
        RealParameter::ShearK => &mut c.track.sleepers.shear_k,
        RealParameter::ShearC => &mut c.track.sleepers.shear_c,
    }
}

/// The `Config` field of a String parameter.
pub fn string_parameter(c: &mut Config, p: StringParameter) -> &mut String {
    match p {
        StringParameter::RailProfile => &mut c.rail.profile,
        StringParameter::TrackRoute => &mut c.track.route,
    }
}

/// The value of an Integer parameter.
pub fn integer_parameter(c: &Config, p: IntegerParameter) -> i32 {
    match p {
        IntegerParameter::Contact => ContactCode::from(c.contact).code(),
        IntegerParameter::Vehicles => c.vehicles as i32,
        IntegerParameter::Probes => c.probes.count as i32,
        IntegerParameter::TrackElements => c.track.elements as i32,
        IntegerParameter::TrackEnds => TrackEndsCode::from(c.track.ends).code(),
        IntegerParameter::TrackExtent => TrackExtentCode::from(c.track.extent).code(),
        IntegerParameter::SolverMethod => SolverMethodCode::from(c.solver.method).code(),
        IntegerParameter::RailPsd => RailPsdCode::from(c.rail.psd).code(),
        IntegerParameter::RailPsdSeed => c.rail.psd_seed as i32,
        IntegerParameter::FlatAxle => c.rail.flat_axle as i32,
        IntegerParameter::FlatKind => WheelFlatKindCode::from(c.rail.flat_kind).code(),
        IntegerParameter::TrackSupport => TrackSupportCode::from(c.track.support).code(),
        IntegerParameter::SleeperElements => c.track.sleepers.elements_per_bay as i32,
        IntegerParameter::TrackRail => TrackRailCode::from(c.track.rail).code(),
    }
}

/// An accepted Integer parameter value, ready to be written into `Config`.
pub enum IntegerValue {
    Contact(ContactModel),
    Vehicles(usize),
    Probes(usize),
    TrackElements(usize),
    TrackEnds(TrackEnds),
    TrackExtent(TrackExtent),
    Solver(SolverKind),
    RailPsd(Spectrum),
    RailPsdSeed(i64),
    FlatAxle(usize),
    FlatKind(FlatKind),
    TrackSupport(Support),
    SleeperElements(usize),
    TrackRail(Rail),
}

/// The Integer value `value` of parameter `p`, or why it is refused. The ranges the model checks
/// in `Config::validate` (track.elements, wheel.flat.axle) are checked there; here only the codes,
/// the numbers of vehicles and probes with outputs and what fits a usize.
pub fn integer_value(p: IntegerParameter, value: i32) -> Result<IntegerValue, String> {
    let refused = |name: &str, expected: &str| format!("{name} = {value}: expected {expected}");
    Ok(match p {
        IntegerParameter::Contact => {
            IntegerValue::Contact(decode("contact", value, ContactCode::from_code, ContactCode::EXPECTED)?)
        }
        IntegerParameter::Vehicles => {
            if !(0..=MAX_VEHICLES as i32).contains(&value) {
                let expected = format!("0..={MAX_VEHICLES} (the FMU has outputs for {MAX_VEHICLES} vehicles)");
                return Err(refused("vehicles", &expected));
            }
            IntegerValue::Vehicles(value as usize)
        }
        IntegerParameter::Probes => {
            if !(1..=MAX_PROBES as i32).contains(&value) {
                let expected = format!("1..={MAX_PROBES} (the FMU has outputs for {MAX_PROBES} probes)");
                return Err(refused("probes", &expected));
            }
            IntegerValue::Probes(value as usize)
        }
        IntegerParameter::TrackElements => IntegerValue::TrackElements(
            usize::try_from(value).map_err(|_| refused("track.elements", "a number of elements >= 2"))?,
        ),
        IntegerParameter::TrackEnds => IntegerValue::TrackEnds(decode(
            "track.ends",
            value,
            TrackEndsCode::from_code,
            TrackEndsCode::EXPECTED,
        )?),
        IntegerParameter::TrackExtent => IntegerValue::TrackExtent(decode(
            "track.extent",
            value,
            TrackExtentCode::from_code,
            TrackExtentCode::EXPECTED,
        )?),
        IntegerParameter::SolverMethod => IntegerValue::Solver(decode(
            "solver.method",
            value,
            SolverMethodCode::from_code,
            SolverMethodCode::EXPECTED,
        )?),
        IntegerParameter::RailPsd => IntegerValue::RailPsd(decode(
            "rail.psd",
            value,
            RailPsdCode::from_code,
            RailPsdCode::EXPECTED,
        )?),
        IntegerParameter::RailPsdSeed => IntegerValue::RailPsdSeed(value.into()),
        IntegerParameter::FlatAxle => IntegerValue::FlatAxle(
            usize::try_from(value).map_err(|_| refused("wheel.flat.axle", "an axle number >= 1"))?,
        ),
        IntegerParameter::FlatKind => IntegerValue::FlatKind(decode(
            "wheel.flat.kind",
            value,
            WheelFlatKindCode::from_code,
            WheelFlatKindCode::EXPECTED,
        )?),
        IntegerParameter::TrackSupport => IntegerValue::TrackSupport(decode(
            "track.support",
            value,
            TrackSupportCode::from_code,
            TrackSupportCode::EXPECTED,
        )?),
        // Even and within the element limit is Config::validate's; here only what fits a usize.
        IntegerParameter::SleeperElements => IntegerValue::SleeperElements(
            usize::try_from(value)
                .map_err(|_| refused("track.sleeper.elements", "an even number of elements per bay >= 2"))?,
        ),
        IntegerParameter::TrackRail => IntegerValue::TrackRail(decode(
            "track.rail",
            value,
            TrackRailCode::from_code,
            TrackRailCode::EXPECTED,
        )?),
    })
}

/// The model's choice for a coded parameter's `value`, or why it is refused (naming the codes).
fn decode<Code, Choice: From<Code>>(
    name: &str,
    value: i32,
    from_code: fn(i32) -> Option<Code>,
    expected: &str,
) -> Result<Choice, String> {
    from_code(value)
        .map(Choice::from)
        .ok_or_else(|| format!("{name} = {value}: expected {expected}"))
}

pub fn set_integer_parameter(c: &mut Config, value: IntegerValue) {
    match value {
        IntegerValue::Contact(contact) => c.contact = contact,
        IntegerValue::Vehicles(n) => c.vehicles = n,
        IntegerValue::Probes(n) => c.probes.count = n,
        IntegerValue::TrackElements(n) => c.track.elements = n,
        IntegerValue::TrackEnds(ends) => c.track.ends = ends,
        IntegerValue::TrackExtent(extent) => c.track.extent = extent,
        IntegerValue::Solver(solver) => c.solver.method = solver,
        IntegerValue::RailPsd(spectrum) => c.rail.psd = spectrum,
        IntegerValue::RailPsdSeed(seed) => c.rail.psd_seed = seed,
        IntegerValue::FlatAxle(axle) => c.rail.flat_axle = axle,
        IntegerValue::FlatKind(kind) => c.rail.flat_kind = kind,
        IntegerValue::TrackSupport(support) => c.track.support = support,
        IntegerValue::SleeperElements(n) => c.track.sleepers.elements_per_bay = n,
        IntegerValue::TrackRail(rail) => c.track.rail = rail,
    }
}

/// Where an input is held (indices 0-based: vehicle, bogie).
pub fn input_field(inputs: &mut Inputs, i: RealInput) -> &mut f64 {
    match i {
        RealInput::Actuator(vehicle, bogie) => &mut inputs.actuator[vehicle][bogie],
        RealInput::TrainAcceleration => &mut inputs.train_acceleration,
    }
}

/// An input's value (indices 0-based: vehicle, bogie).
pub fn input_value(inputs: &Inputs, i: RealInput) -> f64 {
    match i {
        RealInput::Actuator(vehicle, bogie) => inputs.actuator[vehicle][bogie],
        RealInput::TrainAcceleration => inputs.train_acceleration,
    }
}

/// Whether `value` is within the input's range (the XML's min and max).
pub fn check_input(name: &str, i: RealInput, value: f64) -> Result<(), String> {
    match i {
        RealInput::TrainAcceleration => inputs::check_train_acceleration(name, value),
        RealInput::Actuator(..) => inputs::check_actuator_force(name, value),
    }
    .map_err(|e| e.to_string())
}

/// A Real output; those of vehicles the train does not have are 0 (the Simulation answers zero).
pub fn real_output(sim: &Simulation, o: RealOutput) -> f64 {
    match o {
        RealOutput::ProbeW(i) => sim.probe(i).w,
        RealOutput::ProbeV(i) => sim.probe(i).v,
        RealOutput::ProbeA(i) => sim.probe(i).a,
        RealOutput::BodyZ(i) => sim.body(i).z,
        RealOutput::BodyPhi(i) => sim.body(i).phi,
        RealOutput::BodyA(i) => sim.body_accelerations(i).centre,
        RealOutput::BodyFrontA(i) => sim.body_accelerations(i).front,
        RealOutput::BodyRearA(i) => sim.body_accelerations(i).rear,
        RealOutput::BodyBendingZ(i) => sim.body_bending(i),
        RealOutput::BodyAlpha(i) => sim.body(i).phi_tt,
        RealOutput::BodyV(i) => sim.body(i).z_t,
        RealOutput::BodyOmega(i) => sim.body(i).phi_t,
        RealOutput::BogieZ(i, k) => sim.bogie(i, k).z,
        RealOutput::BogiePhi(i, k) => sim.bogie(i, k).phi,
        RealOutput::BogieA(i, k) => sim.bogie(i, k).z_tt,
        RealOutput::BogieAlpha(i, k) => sim.bogie(i, k).phi_tt,
        RealOutput::BogieV(i, k) => sim.bogie(i, k).z_t,
        RealOutput::BogieOmega(i, k) => sim.bogie(i, k).phi_t,
        RealOutput::BogieStroke(i, k) => sim.stroke(i, k),
        RealOutput::WheelsetZ(i, j) => sim.wheelset(i, j).z,
        RealOutput::WheelsetA(i, j) => sim.wheelset(i, j).z_tt,
        RealOutput::WheelsetV(i, j) => sim.wheelset(i, j).z_t,
        RealOutput::WheelsetX(i, j) => sim.wheelset(i, j).position,
        RealOutput::WheelsetP(i, j) => sim.wheelset(i, j).p,
        RealOutput::WheelsetR(i, j) => sim.wheelset(i, j).r,
        RealOutput::WheelsetIrregularity(i, j) => sim.wheelset(i, j).irregularity,
        RealOutput::WindowX0 => sim.window_x0(),
        RealOutput::XFront => sim.x_front(),
        RealOutput::Speed => sim.speed(),
        RealOutput::DtUsed => sim.dt_used(),
        RealOutput::SleeperZ(i) => sim.probe_sleeper(i).z,
        RealOutput::RailseatF(i) => sim.probe_sleeper(i).railseat_force,
        RealOutput::BallastZ(i) => sim.probe_sleeper(i).ballast_z,
        RealOutput::SleeperF(i) => sim.probe_sleeper(i).layer_force,
        RealOutput::SleeperGap(i) => sim.probe_sleeper(i).gap,
    }
}

pub fn integer_output(sim: &Simulation, o: IntegerOutput) -> i32 {
    match o {
        IntegerOutput::WheelsOff => sim.wheels_off() as i32,
    }
}

pub fn boolean_output(sim: &Simulation, o: BooleanOutput) -> bool {
    match o {
        BooleanOutput::WheelsetContact(i, j) => sim.wheelset(i, j).in_contact,
    }
}
