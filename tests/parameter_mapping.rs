//! Every parameter of modelDescription/variables.json reaches its own field of the model's
//! configuration, and validation messages carry the FMU's variable names.

use fmi2::{Model, Phase};
use traintrack::traintrack::{Binding, IntegerVariable, RealVariable, StringVariable, TrainTrack, VarType, VARIABLES};

/// train.x0 is a position too, but within 1e8 m of the route's origin (issue 27).
const ANY_POSITION: [&str; 2] = ["rail.dip.x", "rail.joint.x"];

/// The positions of probes 4..16, which the default `probes` = 3 does not read (nor check).
fn unread_probe(name: &str) -> bool {
    (4..=16).any(|i| name == format!("probe[{i}].x"))
}

fn parameters(var_type: VarType) -> Vec<(u32, &'static str)> {
    VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            let parameter = matches!(
                v.binding,
                Binding::Real(RealVariable::Parameter(_))
                    | Binding::Integer(IntegerVariable::Parameter(_))
                    | Binding::String(StringVariable::Parameter(_))
            );
            parameter && v.var_type() == var_type
        })
        .map(|(i, v)| (i as u32 + 1, v.name))
        .collect()
}

/// Setting one parameter to a value no other has changes that one only: no two variables share
/// a field, and every variable reads back the field it wrote.
#[test]
fn each_real_parameter_writes_and_reads_its_own_field() {
    let reals = parameters(VarType::Real);
    assert!(reals.len() >= 25, "{} Real parameters", reals.len());
    let mut model = TrainTrack::new();
    let before: Vec<f64> = reals.iter().map(|&(vr, _)| model.get_real(vr).unwrap()).collect();
    for (k, &(vr, name)) in reals.iter().enumerate() {
        let marker = 1234.5 + k as f64;
        model.set_real(vr, marker, Phase::Instantiated).unwrap();
        for (l, &(other, other_name)) in reals.iter().enumerate() {
            let expected = if l <= k { 1234.5 + l as f64 } else { before[l] };
            assert_eq!(
                model.get_real(other).unwrap(),
                expected,
                "after setting {name}, {other_name} reads wrong"
            );
        }
    }
}

#[test]
fn each_integer_parameter_writes_and_reads_its_own_field() {
    let integers = parameters(VarType::Integer);
    let mut model = TrainTrack::new();
    // Values each parameter accepts and that differ from every default.
    let value = |name: &str| match name {
        "contact" | "track.ends" | "solver.method" | "wheel.flat.axle" | "track.support" | "track.extent"
        | "wheel.flat.kind" | "track.rail" => 2,
        "track.sleeper.elements" => 4,
        "vehicles" | "rail.psd" => 3,
        "probes" => 5,
        "track.elements" => 123,
        "rail.psd.seed" => 77,
        other => panic!("no test value for Integer parameter {other}"),
    };
    for &(vr, name) in &integers {
        model.set_integer(vr, value(name), Phase::Instantiated).unwrap();
        assert_eq!(model.get_integer(vr).unwrap(), value(name), "{name}");
    }
    let mut fresh = TrainTrack::new();
    for &(vr, name) in &integers {
        assert_ne!(
            fresh.get_integer(vr).unwrap(),
            value(name),
            "{name}: the test value must differ from the default"
        );
    }
}

/// A value out of range is refused at initialization with the parameter's FMU name. Only
/// positions along the route accept any finite number (and a seed any integer), and the positions
/// of probes beyond `probes`, which are not read.
#[test]
fn validation_messages_name_the_fmu_variable() {
    let mut refused = 0;
    for (vr, name) in parameters(VarType::Real) {
        let mut model = TrainTrack::new();
        model.set_real(vr, -1e9, Phase::Instantiated).unwrap();
        match model.exit_initialization() {
            Ok(()) => assert!(
                ANY_POSITION.contains(&name) || unread_probe(name),
                "{name} = -1e9 was accepted"
            ),
            Err(message) => {
                assert!(message.starts_with(&format!("invalid {name} = ")), "{name}: {message}");
                refused += 1;
            }
        }
    }
    assert_eq!(refused, parameters(VarType::Real).len() - ANY_POSITION.len() - 13);
    for (vr, name) in parameters(VarType::Integer)
        .into_iter()
        .filter(|(_, name)| *name != "rail.psd.seed")
    {
        let message = TrainTrack::new().set_integer(vr, -7, Phase::Instantiated).err();
        let message = message.unwrap_or_else(|| {
            let mut model = TrainTrack::new();
            model.set_integer(vr, -7, Phase::Instantiated).unwrap();
            model.exit_initialization().unwrap_err()
        });
        assert!(message.contains(name), "{name}: {message}");
    }
}
