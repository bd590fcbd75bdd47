//! The C ABI called directly, as an importer would: instantiation checks, the state machine,
//! NULL pointers, argument errors with logged messages, FMU states, and panics kept inside.

use libc::{c_char, c_void};
use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Mutex;
use traintrack::fmi2::exports::*;
use traintrack::fmi2::ffi::*;
use traintrack::fmi2::instance::Instance;
use traintrack::traintrack::{value_reference, TrainTrack, GUID};

#[derive(Default)]
struct Log {
    messages: Mutex<Vec<(Fmi2Status, String, String)>>,
}

impl Log {
    fn contains(&self, category: &str, parts: &[&str]) -> bool {
        let messages = self.messages.lock().unwrap();
        messages.iter().any(|(_, c, m)| c == category && parts.iter().all(|p| m.contains(p)))
    }
    fn dump(&self) -> String {
        format!("{:#?}", self.messages.lock().unwrap())
    }
}

/// Stable Rust cannot define a variadic function. With the System V calling convention a
/// function with the fixed parameters receives the fixed arguments of a variadic call unchanged,
/// and the FMU passes no variadic arguments (its messages are escaped printf formats).
unsafe extern "C" fn record(env: *mut c_void, _name: Fmi2String, status: Fmi2Status, category: Fmi2String, message: Fmi2String) {
    assert!(!category.is_null(), "a NULL category crashes some importers");
    let log = &*(env as *const Log);
    let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.messages.lock().unwrap().push((status, text(category), text(message)));
}

fn callbacks(log: &Log) -> Fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(*mut c_void, Fmi2String, Fmi2Status, Fmi2String, Fmi2String);
    // SAFETY: see `record`.
    let logger: Fmi2CallbackLogger = unsafe { std::mem::transmute::<Fixed, Fmi2CallbackLogger>(record) };
    Fmi2CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const Log as *mut c_void,
    }
}

fn instantiate_with(log: &Log, name: &str, fmu_type: i32, guid: &str, resources: Option<&str>) -> Fmi2Component {
    let (name, guid) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
    let resources = resources.map(|r| CString::new(r).unwrap());
    let functions = callbacks(log);
    let resources_ptr = resources.as_ref().map_or(ptr::null(), |r| r.as_ptr());
    unsafe { fmi2Instantiate(name.as_ptr(), fmu_type, guid.as_ptr(), resources_ptr, &functions, FMI2_FALSE, FMI2_FALSE) }
}

fn instantiate(log: &Log) -> Fmi2Component {
    let c = instantiate_with(log, "abi", FMI2_CO_SIMULATION, GUID, Some("file:///tmp/res%20dir"));
    assert!(!c.is_null(), "{}", log.dump());
    c
}

fn vr(name: &str) -> u32 {
    value_reference(name).unwrap_or_else(|| panic!("no variable {name}"))
}

fn set_real(c: Fmi2Component, name: &str, value: f64) -> Fmi2Status {
    unsafe { fmi2SetReal(c, &vr(name), 1, &value) }
}

fn set_integer(c: Fmi2Component, name: &str, value: i32) -> Fmi2Status {
    unsafe { fmi2SetInteger(c, &vr(name), 1, &value) }
}

fn get_real(c: Fmi2Component, name: &str) -> f64 {
    let mut value = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &vr(name), 1, &mut value) }, Fmi2Status::Ok);
    value
}

/// A small, fast configuration: one vehicle on 20 elements.
fn initialized(log: &Log) -> Fmi2Component {
    let c = instantiate(log);
    assert_eq!(set_integer(c, "vehicles", 1), Fmi2Status::Ok);
    assert_eq!(set_integer(c, "track.elements", 20), Fmi2Status::Ok);
    assert_eq!(set_real(c, "train.x0", 10.0), Fmi2Status::Ok);
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 1.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
    }
    c
}

#[test]
fn instantiate_refuses_wrong_guid_type_name_and_missing_callbacks() {
    let log = Log::default();
    assert!(instantiate_with(&log, "x", FMI2_CO_SIMULATION, "{wrong}", None).is_null());
    assert!(log.contains("logStatusError", &["fmi2Instantiate", "fmuGUID", "{wrong}", GUID]), "{}", log.dump());
    assert!(instantiate_with(&log, "x", 0, GUID, None).is_null());
    assert!(log.contains("logStatusError", &["fmuType = 0", "Co-Simulation only"]));
    assert!(instantiate_with(&log, "", FMI2_CO_SIMULATION, GUID, None).is_null());
    assert!(log.contains("logStatusError", &["instanceName"]));
    let name = CString::new("x").unwrap();
    let guid = CString::new(GUID).unwrap();
    let no_logger = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    };
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), ptr::null(), ptr::null(), 0, 0);
        assert!(c.is_null());
        let c = fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), ptr::null(), &no_logger, 0, 0);
        assert!(c.is_null());
        let c = fmi2Instantiate(ptr::null(), FMI2_CO_SIMULATION, guid.as_ptr(), ptr::null(), &callbacks(&log), 0, 0);
        assert!(c.is_null());
    }
}

#[test]
fn null_resource_location_is_accepted_and_the_environment_comes_back_unchanged() {
    let log = Log::default();
    let c = instantiate_with(&log, "n", FMI2_CO_SIMULATION, GUID, None);
    assert!(!c.is_null());
    // `record` dereferences the environment, so every logged message proves it came back intact.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["fmi2DoStep", "Instantiated", "StepComplete"]), "{}", log.dump());
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn calls_out_of_order_are_errors_that_name_function_and_states() {
    let log = Log::default();
    let c = instantiate(&log);
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["fmi2ExitInitializationMode", "state Instantiated", "InitializationMode"]));
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, &vr("train.x_front"), 1, &mut x), Fmi2Status::Error);
        assert_eq!(fmi2Terminate(c), Fmi2Status::Error);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["fmi2SetupExperiment", "InitializationMode"]));
        fmi2FreeInstance(c);
    }
}

#[test]
fn null_pointers_are_errors_except_with_zero_count() {
    let log = Log::default();
    let c = initialized(&log);
    unsafe {
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, ptr::null(), 1, &mut x), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["fmi2GetReal", "NULL", "nvr = 1"]));
        assert_eq!(fmi2GetReal(c, &vr("speed"), 1, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetReal(c, ptr::null(), 0, ptr::null_mut()), Fmi2Status::Ok);
        assert_eq!(fmi2SetInteger(c, ptr::null(), 0, ptr::null()), Fmi2Status::Ok);
        assert_eq!(fmi2GetFMUstate(c, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2SetFMUstate(c, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2SetDebugLogging(c, 1, 2, ptr::null()), Fmi2Status::Error);
        assert_eq!(fmi2DoStep(ptr::null_mut(), 0.0, 1e-3, 0), Fmi2Status::Error);
        fmi2FreeInstance(ptr::null_mut());
        fmi2FreeInstance(c);
    }
}

#[test]
fn do_step_checks_step_size_and_communication_point_and_snaps_time() {
    let log = Log::default();
    let c = initialized(&log);
    unsafe {
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(fmi2DoStep(c, 0.0, h, FMI2_TRUE), Fmi2Status::Error, "h = {h}");
        }
        assert!(log.contains("logStatusError", &["fmi2DoStep", "communicationStepSize = 0", "> 0"]));
        assert_eq!(fmi2DoStep(c, 0.5, 1e-3, FMI2_TRUE), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["currentCommunicationPoint = 0.5", "instance time 0"]));
        assert_eq!(fmi2DoStep(c, 0.0, 1.5e-4, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        // Within the relative tolerance of 1e-9 the importer's time is accepted and adopted.
        assert_eq!(fmi2DoStep(c, 1.5e-4 + 1e-13, 0.7e-3, FMI2_TRUE), Fmi2Status::Ok);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t), Fmi2Status::Ok);
        assert_eq!(t, 1.5e-4 + 1e-13 + 0.7e-3);
        // x_front = x0 + v t with the model's own time (the sum of the step sizes).
        assert!((get_real(c, "train.x_front") - (10.0 + 30.0 * 8.5e-4)).abs() < 1e-12);
        assert_eq!(fmi2DoStep(c, t, 2.0, FMI2_TRUE), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["stopTime = 1"]));
        fmi2FreeInstance(c);
    }
}

#[test]
fn bad_parameters_are_refused_with_the_variable_named() {
    let log = Log::default();
    let c = instantiate(&log);
    assert_eq!(set_real(c, "track.k", f64::NAN), Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["fmi2SetReal", "track.k = NaN", "finite"]), "{}", log.dump());
    assert_eq!(set_integer(c, "vehicles", 17), Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["vehicles = 17", "0..=16"]));
    assert_eq!(set_integer(c, "contact", 5), Fmi2Status::Error);
    assert_eq!(unsafe { fmi2SetInteger(c, &vr("speed"), 1, &3) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["(speed) is a Real variable", "fmi2GetReal/fmi2SetReal"]));
    assert_eq!(set_real(c, "train.speed", 1.0), Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["train.speed", "is an output"]));
    assert_eq!(unsafe { fmi2SetReal(c, &100_000, 1, &1.0) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["unknown value reference vr = 100000"]));

    assert_eq!(set_real(c, "track.k", -1.0), Fmi2Status::Ok, "range checks happen at initialization");
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["fmi2ExitInitializationMode", "track.k = -1", "> 0"]));
        // Still in initialization mode: the importer may correct the value and go on.
        assert_eq!(set_real(c, "track.k", 1.1e8), Fmi2Status::Ok);
        assert_eq!(set_integer(c, "contact", 4), Fmi2Status::Ok);
        assert_eq!(set_real(c, "CH", -1.0), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["CH = -1", "> 0"]));
        assert_eq!(set_real(c, "CH", 1.695e11), Fmi2Status::Ok);
        assert_eq!(set_integer(c, "contact", 1), Fmi2Status::Ok);
        assert_eq!(set_integer(c, "vehicles", 1), Fmi2Status::Ok);
        assert_eq!(set_integer(c, "track.elements", 20), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(set_real(c, "speed", 10.0), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["speed is a fixed parameter", "StepComplete"]));
        fmi2FreeInstance(c);
    }
}

#[test]
fn percent_signs_reach_the_logger_escaped_for_printf() {
    let log = Log::default();
    let c = instantiate(&log);
    let category = CString::new("log%s%n").unwrap();
    let categories = [category.as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(c, 1, 1, categories.as_ptr()) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["unknown log category \"log%%s%%n\""]), "{}", log.dump());
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn debug_logging_switches_categories() {
    let log = Log::default();
    let c = instantiate(&log);
    let events = CString::new("logEvents").unwrap();
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, [events.as_ptr()].as_ptr()), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert!(!log.contains("logCalls", &["fmi2EnterInitializationMode"]), "logCalls is still off");
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, ptr::null()), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        assert!(log.contains("logCalls", &["fmi2ExitInitializationMode"]));
        fmi2FreeInstance(c);
    }
}

#[test]
fn serialized_state_round_trips_and_corruption_is_rejected() {
    let log = Log::default();
    let c = initialized(&log);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE), Fmi2Status::Ok);
        let mut state: Fmi2FmuState = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), Fmi2Status::Ok);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Fmi2Status::Ok);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), Fmi2Status::Ok);
        assert_eq!(fmi2DoStep(c, 1e-3, 1e-3, FMI2_TRUE), Fmi2Status::Ok);

        let mut restored: Fmi2FmuState = ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(fmi2SetFMUstate(c, restored), Fmi2Status::Ok);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t), Fmi2Status::Ok);
        assert_eq!(t, 1e-3);
        // The front position is integrated step by step: equal to x0 + v t up to round-off.
        assert!((get_real(c, "train.x_front") - (10.0 + 30.0 * 1e-3)).abs() < 1e-12);

        bytes[size / 2] ^= 1;
        let mut rejected: Fmi2FmuState = ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut rejected), Fmi2Status::Error);
        assert!(rejected.is_null());
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size - 9, &mut rejected), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["fmi2DeSerializeFMUstate"]));

        for s in [&mut state, &mut restored] {
            assert_eq!(fmi2FreeFMUstate(c, s), Fmi2Status::Ok);
            assert!(s.is_null());
        }
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_panic_is_caught_logged_as_fatal_and_closes_the_instance() {
    let log = Log::default();
    let c = initialized(&log);
    let status = guarded::<TrainTrack>(c, "fmi2DoStep", |_: &mut Instance<TrainTrack>| panic!("100% broken"));
    assert_eq!(status, Fmi2Status::Fatal);
    assert!(log.contains("logStatusFatal", &["fmi2DoStep", "panic: 100%% broken"]), "{}", log.dump());
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["state Fatal"]));
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn unsupported_functions_log_why_and_return_error() {
    let log = Log::default();
    let c = initialized(&log);
    unsafe {
        assert_eq!(fmi2GetDirectionalDerivative(c, ptr::null(), 0, ptr::null(), 0, ptr::null(), ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null()), Fmi2Status::Error);
        assert_eq!(fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2CancelStep(c), Fmi2Status::Error);
        assert_eq!(fmi2GetStatus(c, 0, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetIntegerStatus(c, 0, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetStringStatus(c, 1, ptr::null_mut()), Fmi2Status::Error);
        let mut terminated = FMI2_TRUE;
        assert_eq!(fmi2GetBooleanStatus(c, FMI2_TERMINATED, &mut terminated), Fmi2Status::Ok);
        assert_eq!(terminated, FMI2_FALSE);
        for function in ["fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2CancelStep", "fmi2GetStatus"] {
            assert!(log.contains("logStatusError", &[function]), "{function}: {}", log.dump());
        }
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str(), Ok("default"));
        assert_eq!(fmi2Terminate(c), Fmi2Status::Ok);
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        fmi2FreeInstance(c);
    }
}
