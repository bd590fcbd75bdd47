//! The FMU state with a `track.route` (model.md 2e) through the C ABI: the route's rows are
//! carried in the state as data, so a state restores bit-identically once the file is gone, into
//! the instance that read it and into a fresh one that never did.

mod abi;

use abi::*;
use fmi2::ffi::*;
use std::ffi::CString;
use traintrack::fmi2_exports::*;

/// The outputs compared: the rail and the voided sleeper's layer at probe 2, the wheel force.
const OUTPUTS: [&str; 6] = [
    "probe[1].w",
    "probe[2].sleeper.z",
    "probe[2].sleeper.F",
    "probe[2].sleeper.gap",
    "probe[3].railseat.F",
    "vehicle[1].wheelset[1].P",
];

fn outputs(c: Fmi2Component) -> Vec<u64> {
    OUTPUTS.iter().map(|n| get_real(c, n).to_bits()).collect()
}

/// The small vehicle on a 20 m section of support 2 with probes at 5 m, the voided sleeper
/// (9.6875 m) and 15 m; `route` (if any) set as `track.route`; initialized at t = 0.
fn initialized_on_sleepers(log: &Log, route: Option<&str>) -> Fmi2Component {
    let c = instantiate(log);
    configure_small(c);
    assert_eq!(set_integer(c, "track.support", 2), Fmi2Status::Ok);
    assert_eq!(set_real(c, "track.length", 20.0), Fmi2Status::Ok);
    for (i, x) in [5.0, 9.6875, 15.0].into_iter().enumerate() {
        assert_eq!(set_real(c, &format!("probe[{}].x", i + 1), x), Fmi2Status::Ok);
    }
    unsafe {
        if let Some(path) = route {
            let text = CString::new(path).unwrap();
            assert_eq!(fmi2SetString(c, &vr("track.route"), 1, &text.as_ptr()), Fmi2Status::Ok);
        }
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
    }
    c
}

/// A route with two voided sleepers (14 and 15, at 9.0625 and 9.6875 m; gap 1.6 mm) and softer
/// pads from 12 m on. Saved at t = 0.05 s (front axle at 9 m), the state is restored after the
/// file is deleted: the run from it, 0.05 s over the voids (they close under the front bogie and
/// open again behind it), is the run that never left, outputs and serialized state bit for bit, in
/// the instance and in a fresh one initialized without a route.
#[test]
fn a_state_with_a_route_and_a_void_restores_bit_identically_without_the_file() {
    let path = std::env::temp_dir().join(format!("traintrack-abi-route-{}.csv", std::process::id()));
    std::fs::write(&path, "x,gap,pad.k\n0,0,2e8\n8.8,1.6e-3,2e8\n10,0,2e8\n12,0,1.2e8\n").unwrap();
    let log = Log::default();
    let c = initialized_on_sleepers(&log, path.to_str());
    let (mut closed, mut opened) = (false, false);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.05, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        let saved = serialized_state(c);
        let mut first = Vec::new();
        for k in 0..50 {
            assert_eq!(fmi2DoStep(c, 0.05 + 1e-3 * k as f64, 1e-3, FMI2_TRUE), Fmi2Status::Ok);
            first.push(outputs(c));
            let gap = get_real(c, "probe[2].sleeper.gap");
            closed |= gap == 0.0;
            opened |= gap > 0.0;
        }
        let after = serialized_state(c);
        std::fs::remove_file(&path).unwrap();

        let fresh = initialized_on_sleepers(&log, None);
        for instance in [c, fresh] {
            assert_eq!(deserialize_and_set(instance, &saved), Fmi2Status::Ok, "{}", log.dump());
            assert_eq!(instance_time(instance), 0.05);
            for (k, expected) in first.iter().enumerate() {
                let t = 0.05 + 1e-3 * k as f64;
                assert_eq!(
                    fmi2DoStep(instance, t, 1e-3, FMI2_TRUE),
                    Fmi2Status::Ok,
                    "{}",
                    log.dump()
                );
                assert_eq!(&outputs(instance), expected, "outputs at t = {t} s");
            }
            assert!(serialized_state(instance) == after, "the state after the restored run");
        }
        fmi2FreeInstance(c);
        fmi2FreeInstance(fresh);
    }
    assert!(
        closed && opened,
        "the void under probe 2 is open and closes during the run"
    );
}
