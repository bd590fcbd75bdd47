//! The generated modelDescription.xml agrees with the binary: start values equal
//! Config::default() as the FMU reports it, log categories equal the layer's, structure is complete.

use fmi2::instance::CATEGORIES;
use fmi2::{Model, Phase, VarType};
use std::collections::BTreeMap;
use traintrack::traintrack::variables::{ContactCode, RailPsdCode, SolverMethodCode, TrackEndsCode};
use traintrack::traintrack::{value_reference, TrainTrack, GUID, MODEL_DESCRIPTION_XML, VARIABLES};

/// The value of `attribute="..."` inside `element`, if present.
fn attribute<'a>(element: &'a str, attribute: &str) -> Option<&'a str> {
    let key = format!(" {attribute}=\"");
    let start = element.find(&key)? + key.len();
    Some(&element[start..start + element[start..].find('"')?])
}

/// Each element `<tag ...` of the description, from the space before its first attribute.
fn elements(tag: &str) -> Vec<&'static str> {
    elements_in(MODEL_DESCRIPTION_XML, tag)
}

/// The text after each `<tag` in `xml`.
fn elements_in(xml: &'static str, tag: &str) -> Vec<&'static str> {
    let open = format!("<{tag}");
    let mut found = Vec::new();
    let mut rest = xml;
    while let Some(at) = rest.find(&open) {
        rest = &rest[at + open.len()..];
        found.push(rest);
    }
    found
}

/// Each ScalarVariable element including its type child.
fn scalar_variables() -> Vec<&'static str> {
    elements("ScalarVariable")
        .into_iter()
        .map(|s| &s[..s.find("</ScalarVariable>").expect("closed element")])
        .collect()
}

#[test]
fn parameter_start_values_equal_the_defaults_the_binary_uses() {
    let mut model = TrainTrack::new();
    let mut checked = 0;
    for element in scalar_variables()
        .into_iter()
        .filter(|e| attribute(e, "causality") == Some("parameter"))
    {
        let name = attribute(element, "name").unwrap();
        let vr: u32 = attribute(element, "valueReference").unwrap().parse().unwrap();
        let start = attribute(element, "start").unwrap_or_else(|| panic!("{name} has no start"));
        if element.contains("<String") {
            assert_eq!(model.get_string(vr).unwrap(), start, "{name}");
        } else {
            let start: f64 = start.parse().unwrap();
            let actual = if element.contains("<Real") {
                model.get_real(vr).unwrap()
            } else {
                model.get_integer(vr).unwrap() as f64
            };
            assert_eq!(actual, start, "{name}: binary default {actual}, XML start {start}");
        }
        assert_eq!(value_reference(name), Some(vr), "{name}");
        checked += 1;
    }
    // 47 + track.support and its 14 data (model.md 2b) + track.extent, track.window.margin,
    // rail.psd.length (model.md 2c) + wheel.flat.kind (model.md 4b, issue 16) + track.rail,
    // track.rail.kGA, track.rail.rhoI (model.md 2f) + vehicle.body.bending.f and .zeta
    // (model.md 3, issue 25) + track.route (2e) + probes and probe[4..16].x (issue 24).
    assert_eq!(checked, 86, "every parameter of interface.md and model.md section 3");
}

#[test]
fn integer_limits_in_the_xml_are_the_ones_the_binary_enforces() {
    let limits = |name: &str| {
        let element = scalar_variables()
            .into_iter()
            .find(|e| attribute(e, "name") == Some(name))
            .unwrap();
        (
            attribute(element, "min").unwrap().parse::<usize>().unwrap(),
            attribute(element, "max").unwrap().parse::<usize>().unwrap(),
        )
    };
    assert_eq!(limits("track.elements"), (2, traintrack::model::config::MAX_ELEMENTS));
    assert_eq!(limits("vehicles"), (0, traintrack::model::config::MAX_VEHICLES));
    assert_eq!(limits("probes"), (1, traintrack::model::config::MAX_PROBES));
}

/// Bounds no value reaches because a relation to another parameter comes first (the model's
/// relational error applies; the XML declares the field's own range, a superset).
const LIMITED_BY_A_RELATION: [(&str, &str); 5] = [
    ("vehicle.a", "min"),         // vehicle.b < vehicle.a, and b > 0
    ("vehicle.a", "max"),         // a + b <= vehicle.length / 2 <= max / 2
    ("vehicle.b", "max"),         // b < a <= max / 2
    ("vehicle.length", "min"),    // >= 2 (a + b) > 0
    ("wheel.flat.length", "max"), // <= 0.5 wheel.radius
];

/// Other parameters set so that a relational check lets `name` at its `which` bound through.
fn context(name: &str, which: &str, model: &mut TrainTrack) {
    let mut set = |other: &str, value: f64| {
        let vr = value_reference(other).unwrap();
        model.set_real(vr, value, Phase::Instantiated).unwrap();
    };
    match (name, which) {
        ("track.length", _) => (1..=16).for_each(|i| set(&format!("probe[{i}].x"), 0.0)),
        // Any route position on the endless track (track.extent = 2).
        (probe, _) if probe.starts_with("probe[") && probe.ends_with("].x") => model
            .set_integer(value_reference("track.extent").unwrap(), 2, Phase::Instantiated)
            .unwrap(),
        // The longest profile: the 2^20-point table at the longest lambda_min.
        ("rail.psd.length", "max") => {
            set("rail.psd.lambda_max", 1000.0);
            set("rail.psd.lambda_min", 800.0);
        }
        ("rail.joint.length", _) => set("rail.joint.smoothing", f64::from_bits(1)),
        ("rail.joint.smoothing", _) => set("rail.joint.length", f64::MAX),
        ("rail.psd.lambda_min", "max") => set("rail.psd.lambda_max", 1000.0),
        ("rail.psd.lambda_max", "min") => set("rail.psd.lambda_min", 0.1),
        _ => {}
    }
}

/// Every Real parameter declares min and max (FMI: inclusive), and they are the binary's: each
/// bound is accepted by Config::validate (with the other parameters set so that a relation lets it
/// through) and the next double beyond it is refused. 5e-324 stands for "> 0" and
/// 1.7976931348623157e308 for "finite" (fmi2SetReal refuses infinities and NaN).
#[test]
fn real_limits_in_the_xml_are_the_ones_the_binary_accepts() {
    let mut checked = 0;
    for element in scalar_variables()
        .into_iter()
        .filter(|e| attribute(e, "causality") == Some("parameter") && e.contains("<Real"))
    {
        let name = attribute(element, "name").unwrap();
        let vr: u32 = attribute(element, "valueReference").unwrap().parse().unwrap();
        for (which, outward) in [("min", f64::NEG_INFINITY), ("max", f64::INFINITY)] {
            let bound: f64 = attribute(element, which)
                .unwrap_or_else(|| panic!("{name} has no {which}"))
                .parse()
                .unwrap();
            let mut model = TrainTrack::new();
            context(name, which, &mut model);
            model.set_real(vr, bound, Phase::Instantiated).unwrap();
            let accepted = model.config().validate();
            if LIMITED_BY_A_RELATION.contains(&(name, which)) {
                assert!(
                    accepted.is_err(),
                    "{name} {which} = {bound} is accepted: declare it exactly"
                );
            } else {
                accepted.unwrap_or_else(|e| panic!("{name} {which} = {bound:e} is refused: {e}"));
            }
            let beyond = if outward > 0.0 {
                bound.next_up()
            } else {
                bound.next_down()
            };
            let mut model = TrainTrack::new();
            context(name, which, &mut model);
            if model.set_real(vr, beyond, Phase::Instantiated).is_ok() {
                let e = model
                    .config()
                    .validate()
                    .expect_err(&format!("{name} = {beyond:e}, beyond its {which}, is accepted"));
                // Beyond 800 m, lambda_min leaves no room for lambda_max (>= 1.25 lambda_min <= 1000 m).
                let partner = (name == "rail.psd.lambda_min" && which == "max").then_some("rail.psd.lambda_max");
                assert!(
                    e.field == name || Some(e.field.as_str()) == partner,
                    "{name} = {beyond:e}: {e}"
                );
            }
            checked += 1;
        }
    }
    assert!(
        checked >= 2 * 38,
        "min and max of every Real parameter: {checked} bounds"
    );
}

#[test]
fn defaults_match_model_md() {
    // Independent of the XML: the numbers of model.md sections 2-5.
    let mut model = TrainTrack::new();
    let mut real = |name: &str| model.get_real(value_reference(name).unwrap()).unwrap();
    for (name, expected) in [
        ("speed", 30.0),
        ("kH", 1.4e8),
        ("track.EI", 1.2831e7),
        ("track.k", 1.1e8),
        ("vehicle.Mc", 41_750.0),
        ("solver.dt", 1e-4),
    ] {
        assert_eq!(real(name), expected, "{name}");
    }
}

#[test]
fn discrete_support_defaults_match_interface_md() {
    let mut model = TrainTrack::new();
    assert_eq!(model.get_integer(value_reference("track.support").unwrap()).unwrap(), 1);
    assert_eq!(
        model
            .get_integer(value_reference("track.sleeper.elements").unwrap())
            .unwrap(),
        2
    );
    let mut real = |name: &str| model.get_real(value_reference(name).unwrap()).unwrap();
    for (name, expected) in [
        ("track.sleeper.spacing", 0.625),
        ("track.sleeper.m", 300.0),
        ("track.pad.k", 2.4e8),
        ("track.pad.c", 1.0e5),
        ("track.substructure.k", 9.6e7),
        ("track.substructure.c", 1.2e5),
        ("track.ballast.k", 3.6e8),
        ("track.ballast.c", 1.2e5),
        ("track.ballast.m", 1360.0),
        ("track.subgrade.k", 1.3e8),
        ("track.subgrade.c", 6.2e4),
        ("track.ballast.shear.k", 1.6e8),
        ("track.ballast.shear.c", 1.6e5),
    ] {
        assert_eq!(real(name), expected, "{name}");
    }
}

#[test]
fn outputs_are_listed_in_model_structure_and_calculated() {
    let elements = scalar_variables();
    let outputs: Vec<usize> = (1..=elements.len())
        .filter(|&i| attribute(elements[i - 1], "causality") == Some("output"))
        .collect();
    // 16 probes x 3 + 16 vehicles x (9 body: 6 + front.a, rear.a, bending.z + 2 x 7 bogie + 4 x 8
    // wheelset) + 3 train outputs + 16 probes x 5 sleeper outputs (sleeper.z, railseat.F,
    // ballast.z, sleeper.F, sleeper.gap) + track.window.x0 + solver.dt_used.
    assert_eq!(outputs.len(), 16 * 3 + 16 * 55 + 3 + 16 * 5 + 1 + 1);
    let structure = &MODEL_DESCRIPTION_XML[MODEL_DESCRIPTION_XML.find("<ModelStructure>").unwrap()..];
    let unknowns: Vec<usize> = structure
        .split("<Unknown index=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].parse().unwrap())
        .collect();
    assert_eq!(
        unknowns,
        [outputs.clone(), outputs.clone()].concat(),
        "Outputs then InitialUnknowns"
    );
    for &i in &outputs {
        assert!(
            attribute(elements[i - 1], "start").is_none(),
            "calculated output {i} must not have a start"
        );
    }
    assert_eq!(elements.len(), VARIABLES.len());
    // No output feeds through from an input at the same instant (inputs act over the next step).
    let (outputs_block, initial_block) = structure.split_at(structure.find("</Outputs>").unwrap());
    assert_eq!(outputs_block.matches("dependencies=\"\"").count(), outputs.len());
    // The start is the static equilibrium under the actuator forces set during initialization
    // (model.md 2d). It is declared as computed: the wheel loads the actuators redistribute (zero
    // but for round-off, as a vehicle is statically determinate) load the track, which carries
    // every wheel, so what the start sets depends on all 32 actuators. The velocities of
    // the sprung masses and of the track start at zero and the train's position at its
    // parameters (body.v, omega, bogie.v, omega, wheelset.x, r; probe.v; the train; the step in
    // use, solver.dt_used, which the initial speed and the irregularity set), so a Skyhook
    // (direct feedthrough from body.v and omega) forms no loop at initialization. Checked against
    // the model in `initial_dependencies_are_what_the_start_depends_on`.
    let independent = initial_block.matches("dependencies=\"\"").count();
    assert_eq!(independent, 16 * (2 + 2 * 2 + 4 * 2) + 16 + 3 + 1);
    let actuators: Vec<String> = (1..=elements.len())
        .filter(|&i| attribute(elements[i - 1], "name").is_some_and(|n| n.ends_with("actuator.F")))
        .map(|i| i.to_string())
        .collect();
    let all = format!("dependencies=\"{}\"", actuators.join(" "));
    assert_eq!(initial_block.matches(&all).count(), outputs.len() - independent);
    let inputs: Vec<&&str> = elements
        .iter()
        .filter(|e| attribute(e, "causality") == Some("input"))
        .collect();
    assert_eq!(
        inputs.len(),
        1 + 16 * 2,
        "train.acceleration and two actuators per vehicle"
    );
    // Each input's start is the value the binary holds before a host sets it, and it has a unit.
    let mut model = TrainTrack::new();
    for element in inputs {
        let (name, vr) = (
            attribute(element, "name").unwrap(),
            attribute(element, "valueReference").unwrap().parse().unwrap(),
        );
        let start: f64 = attribute(element, "start")
            .unwrap_or_else(|| panic!("{name} has no start"))
            .parse()
            .unwrap();
        assert_eq!(model.get_real(vr).unwrap(), start, "{name}");
        assert!(attribute(element, "unit").is_some(), "{name} has no unit");
    }
}

#[test]
fn guid_and_log_categories_agree_with_the_binary() {
    assert_eq!(attribute(MODEL_DESCRIPTION_XML, "guid"), Some(GUID));
    let declared: Vec<&str> = elements("Category")
        .iter()
        .map(|c| attribute(c, "name").unwrap())
        .collect();
    let layer: Vec<&str> = CATEGORIES.iter().map(|c| c.c_name().to_str().unwrap()).collect();
    assert_eq!(declared, layer);
}

/// The code tables of the vendor annotation are the generated Rust ones, within the variables'
/// min..max, and each code is one the binary accepts.
#[test]
fn code_tables_in_the_xml_are_the_ones_the_binary_uses() {
    let table = |variable: &str| -> Vec<(i32, String)> {
        let start = MODEL_DESCRIPTION_XML
            .find(&format!("<variable name=\"{variable}\">"))
            .unwrap_or_else(|| panic!("no code table for {variable}"));
        let block = &MODEL_DESCRIPTION_XML[start..start + MODEL_DESCRIPTION_XML[start..].find("</variable>").unwrap()];
        block
            .split("<code ")
            .skip(1)
            .map(|c| {
                let c = format!(" {c}");
                (
                    attribute(&c, "value").unwrap().parse().unwrap(),
                    attribute(&c, "name").unwrap().to_string(),
                )
            })
            .collect()
    };
    let generated: [(&str, Vec<(i32, String)>); 4] = [
        (
            "contact",
            ContactCode::ALL.map(|c| (c.code(), c.name().to_string())).to_vec(),
        ),
        (
            "track.ends",
            TrackEndsCode::ALL.map(|c| (c.code(), c.name().to_string())).to_vec(),
        ),
        (
            "solver.method",
            SolverMethodCode::ALL.map(|c| (c.code(), c.name().to_string())).to_vec(),
        ),
        (
            "rail.psd",
            RailPsdCode::ALL.map(|c| (c.code(), c.name().to_string())).to_vec(),
        ),
    ];
    let mut model = TrainTrack::new();
    for (name, codes) in generated {
        assert_eq!(table(name), codes, "{name}");
        let vr = value_reference(name).unwrap();
        for (code, _) in &codes {
            model
                .set_integer(vr, *code, fmi2::Phase::Instantiated)
                .unwrap_or_else(|e| panic!("{name} = {code}: {e}"));
            assert_eq!(model.get_integer(vr).unwrap(), *code, "{name}");
        }
        let beyond = codes.iter().map(|c| c.0).max().unwrap() + 1;
        let refused = model.set_integer(vr, beyond, fmi2::Phase::Instantiated).unwrap_err();
        assert!(refused.contains(&codes[0].1), "{name} = {beyond}: {refused}");
    }
}

/// The InitialUnknowns' dependencies of each output, by value reference (vr = index here).
fn initial_dependencies() -> BTreeMap<u32, Vec<u32>> {
    let initial = &MODEL_DESCRIPTION_XML[MODEL_DESCRIPTION_XML.find("<InitialUnknowns>").unwrap()..];
    elements_in(initial, "Unknown")
        .into_iter()
        .map(|e| {
            let index = attribute(e, "index").unwrap().parse().unwrap();
            let deps = attribute(e, "dependencies").unwrap();
            (index, deps.split_whitespace().map(|d| d.parse().unwrap()).collect())
        })
        .collect()
}

/// Every output at the start, as f64, of a model with `parameters` and one actuator force set in
/// initialization mode.
fn start_outputs(parameters: &[(&str, f64)], actuator: f64) -> BTreeMap<u32, f64> {
    let mut model = TrainTrack::new();
    let vr = |name: &str| value_reference(name).unwrap();
    for &(name, value) in parameters {
        match name {
            "contact" | "vehicles" | "track.support" => model.set_integer(vr(name), value as i32, Phase::Instantiated),
            _ => model.set_real(vr(name), value, Phase::Instantiated),
        }
        .unwrap();
    }
    let input = vr("vehicle[1].bogie[1].actuator.F");
    model.set_real(input, actuator, Phase::InitializationMode).unwrap();
    (scalar_variables().into_iter().zip(1u32..))
        .filter(|(e, _)| attribute(e, "causality") == Some("output"))
        .map(|(_, vr)| {
            let value = match VARIABLES[vr as usize - 1].var_type() {
                VarType::Real => model.get_real(vr).unwrap(),
                VarType::Integer => model.get_integer(vr).unwrap() as f64,
                VarType::Boolean => model.get_boolean(vr).unwrap() as u8 as f64,
                VarType::String => panic!("vr {vr}: no String outputs"),
            };
            (vr, value)
        })
        .collect()
}

/// The declared InitialUnknowns' dependencies against the model: an output that the actuator
/// force set in initialization mode moves is declared to depend on it, and one declared
/// independent does not move, for every law, moving and standing, on the paper's track and on
/// three layers with the probes under the train.
#[test]
fn initial_dependencies_are_what_the_start_depends_on() {
    let declared = initial_dependencies();
    let input = value_reference("vehicle[1].bogie[1].actuator.F").unwrap();
    let stroke = value_reference("vehicle[1].bogie[1].stroke").unwrap();
    for contact in 1..=4 {
        for support in [1.0, 3.0] {
            for speed in [0.0, 30.0] {
                let parameters = [
                    ("contact", contact as f64),
                    ("vehicles", 2.0),
                    ("speed", speed),
                    ("train.x0", 60.0),
                    ("track.support", support),
                    ("probe[1].x", 57.5),
                    ("probe[2].x", 50.0),
                    ("probe[3].x", 35.0),
                ];
                let (free, pushed) = (start_outputs(&parameters, 0.0), start_outputs(&parameters, 2e4));
                let moved: Vec<u32> = (free.keys())
                    .copied()
                    .filter(|vr| free[vr].to_bits() != pushed[vr].to_bits())
                    .collect();
                let case = format!("contact {contact}, support {support}, speed {speed}");
                assert!(
                    moved.contains(&stroke),
                    "{case}: the actuator starts at its static stroke"
                );
                for vr in moved {
                    assert!(
                        declared[&vr].contains(&input),
                        "{case}: {} moves with the actuator but declares no dependency on it",
                        VARIABLES[vr as usize - 1].name
                    );
                }
            }
        }
    }
}
