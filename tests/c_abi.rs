//! The C ABI called directly, as an importer would: instantiation checks, the state machine,
//! NULL pointers, argument errors with logged messages, FMU states, and panics kept inside.

mod abi;

use abi::*;
use fmi2::exports::guarded;
use fmi2::ffi::*;
use fmi2::instance::Instance;
use libc::c_char;
use std::ffi::{CStr, CString};
use std::ptr;
use traintrack::fmi2_exports::*;
use traintrack::traintrack::{TrainTrack, GUID};

#[test]
fn instantiate_refuses_wrong_guid_type_name_and_missing_callbacks() {
    let log = Log::default();
    assert!(instantiate_with(&log, "x", FMI2_CO_SIMULATION, "{wrong}", None).is_null());
    assert!(
        log.contains("logStatusError", &["fmi2Instantiate", "fmuGUID", "{wrong}", GUID]),
        "{}",
        log.dump()
    );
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
        let c = fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        );
        assert!(c.is_null());
        let c = fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            &no_logger,
            0,
            0,
        );
        assert!(c.is_null());
        let c = fmi2Instantiate(
            ptr::null(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            ptr::null(),
            &callbacks(&log),
            0,
            0,
        );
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
    assert!(
        log.contains("logStatusError", &["fmi2DoStep", "Instantiated", "StepComplete"]),
        "{}",
        log.dump()
    );
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn calls_out_of_order_are_errors_that_name_function_and_states() {
    let log = Log::default();
    let c = instantiate(&log);
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains(
            "logStatusError",
            &["fmi2ExitInitializationMode", "state Instantiated", "InitializationMode"]
        ));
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
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, ptr::null_mut()),
            Fmi2Status::Error
        );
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
        assert!(log.contains(
            "logStatusError",
            &["currentCommunicationPoint = 0.5", "instance time 0"]
        ));
        assert_eq!(fmi2DoStep(c, 0.0, 1.5e-4, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        // Within the tolerance (256 ulps of t plus 1e-9 h) the importer's time is accepted and adopted.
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
    assert!(
        log.contains("logStatusError", &["fmi2SetReal", "track.k = NaN", "finite"]),
        "{}",
        log.dump()
    );
    assert_eq!(set_integer(c, "vehicles", 17), Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["vehicles = 17", "0..=16"]));
    assert_eq!(set_integer(c, "contact", 5), Fmi2Status::Error);
    assert_eq!(unsafe { fmi2SetInteger(c, &vr("speed"), 1, &3) }, Fmi2Status::Error);
    assert!(log.contains(
        "logStatusError",
        &["(speed) is a Real variable", "fmi2GetReal/fmi2SetReal"]
    ));
    assert_eq!(set_real(c, "train.speed", 1.0), Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["train.speed", "is an output"]));
    assert_eq!(unsafe { fmi2SetReal(c, &100_000, 1, &1.0) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["unknown value reference vr = 100000"]));

    assert_eq!(
        set_real(c, "track.k", -1.0),
        Fmi2Status::Ok,
        "range checks happen at initialization"
    );
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains(
            "logStatusError",
            &["fmi2ExitInitializationMode", "track.k = -1", "within [1e-6, "]
        ));
        // Still in initialization mode: the importer may correct the value and go on.
        assert_eq!(set_real(c, "track.k", 1.1e8), Fmi2Status::Ok);
        assert_eq!(set_integer(c, "contact", 4), Fmi2Status::Ok);
        assert_eq!(set_real(c, "CH", -1.0), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(log.contains("logStatusError", &["CH = -1", "within [100000000, "]));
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
    assert_eq!(
        unsafe { fmi2SetDebugLogging(c, 1, 1, categories.as_ptr()) },
        Fmi2Status::Error
    );
    assert!(
        log.contains("logStatusError", &["unknown log category \"log%%s%%n\""]),
        "{}",
        log.dump()
    );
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
        assert!(
            !log.contains("logCalls", &["fmi2EnterInitializationMode"]),
            "logCalls is still off"
        );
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
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 1e-3, 1e-3, FMI2_TRUE), Fmi2Status::Ok);

        let mut restored: Fmi2FmuState = ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored),
            Fmi2Status::Ok,
            "{}",
            log.dump()
        );
        assert_eq!(fmi2SetFMUstate(c, restored), Fmi2Status::Ok);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t), Fmi2Status::Ok);
        assert_eq!(t, 1e-3);
        // The front position is integrated step by step: equal to x0 + v t up to round-off.
        assert!((get_real(c, "train.x_front") - (10.0 + 30.0 * 1e-3)).abs() < 1e-12);

        bytes[size / 2] ^= 1;
        let mut rejected: Fmi2FmuState = ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut rejected),
            Fmi2Status::Error
        );
        assert!(rejected.is_null());
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size - 9, &mut rejected),
            Fmi2Status::Error
        );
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
    assert!(
        log.contains("logStatusFatal", &["fmi2DoStep", "panic: 100%% broken"]),
        "{}",
        log.dump()
    );
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE) }, Fmi2Status::Error);
    assert!(log.contains("logStatusError", &["state Fatal"]));
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn unsupported_functions_log_why_and_return_error() {
    let log = Log::default();
    let c = initialized(&log);
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(c, ptr::null(), 0, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            Fmi2Status::Error
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null()),
            Fmi2Status::Error
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(c, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            Fmi2Status::Error
        );
        assert_eq!(fmi2CancelStep(c), Fmi2Status::Error);
        assert_eq!(fmi2GetStatus(c, 0, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetIntegerStatus(c, 0, ptr::null_mut()), Fmi2Status::Error);
        assert_eq!(fmi2GetStringStatus(c, 1, ptr::null_mut()), Fmi2Status::Error);
        let mut terminated = FMI2_TRUE;
        assert_eq!(
            fmi2GetBooleanStatus(c, FMI2_TERMINATED, &mut terminated),
            Fmi2Status::Ok
        );
        assert_eq!(terminated, FMI2_FALSE);
        for function in [
            "fmi2GetDirectionalDerivative",
            "fmi2SetRealInputDerivatives",
            "fmi2CancelStep",
            "fmi2GetStatus",
        ] {
            assert!(
                log.contains("logStatusError", &[function]),
                "{function}: {}",
                log.dump()
            );
        }
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str(), Ok("default"));
        assert_eq!(fmi2Terminate(c), Fmi2Status::Ok);
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        fmi2FreeInstance(c);
    }
}

/// What an importer can observe of an instance in initialization mode or later: a few
/// parameters, outputs and the whole serialized FMU state.
fn observe(c: Fmi2Component) -> (f64, f64, i32, f64, Vec<u8>) {
    let values = (
        get_real(c, "speed"),
        get_real(c, "track.k"),
        get_integer(c, "vehicles"),
        get_real(c, "train.x_front"),
    );
    (values.0, values.1, values.2, values.3, serialized_state(c))
}

#[test]
fn a_refused_set_array_applies_none_of_its_values() {
    let log = Log::default();
    let c = instantiate(&log);
    configure_small(c);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        let before = observe(c);
        let reals = [vr("speed"), vr("track.k"), 100_000];
        assert_eq!(
            fmi2SetReal(c, reals.as_ptr(), 3, [12.0, 3e7, 1.0].as_ptr()),
            Fmi2Status::Error
        );
        assert!(
            log.contains("logStatusError", &["fmi2SetReal", "vr = 100000"]),
            "{}",
            log.dump()
        );
        assert_eq!(
            fmi2SetReal(c, reals.as_ptr(), 2, [12.0, f64::NAN].as_ptr()),
            Fmi2Status::Error
        );
        assert!(log.contains("logStatusError", &["fmi2SetReal", "track.k = NaN"]));
        let integers = [vr("vehicles"), vr("contact")];
        assert_eq!(
            fmi2SetInteger(c, integers.as_ptr(), 2, [2, 9].as_ptr()),
            Fmi2Status::Error
        );
        assert!(log.contains("logStatusError", &["fmi2SetInteger", "contact = 9"]));
        let mixed = [vr("vehicles"), vr("speed")];
        assert_eq!(fmi2SetInteger(c, mixed.as_ptr(), 2, [2, 3].as_ptr()), Fmi2Status::Error);
        assert!(observe(c) == before, "a refused call changed the instance");
        // The same arrays without the bad element are applied whole.
        assert_eq!(fmi2SetReal(c, reals.as_ptr(), 2, [12.0, 3e7].as_ptr()), Fmi2Status::Ok);
        assert_eq!((get_real(c, "speed"), get_real(c, "track.k")), (12.0, 3e7));
        fmi2FreeInstance(c);
    }
}

#[test]
fn debug_logging_with_an_unknown_category_switches_nothing() {
    let log = Log::default();
    let c = instantiate(&log);
    let (events, unknown) = (
        CString::new("logEvents").unwrap(),
        CString::new("logEverything").unwrap(),
    );
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(c, FMI2_TRUE, 2, [events.as_ptr(), unknown.as_ptr()].as_ptr()),
            Fmi2Status::Error
        );
        assert!(log.contains("logStatusError", &["unknown log category \"logEverything\""]));
        configure_small(c);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        assert!(
            !log.contains("logEvents", &["initialized"]),
            "logEvents was switched on by a refused call"
        );
        fmi2FreeInstance(c);
    }
}

const FATAL: u8 = 5;

#[test]
fn a_crafted_state_whose_phase_does_not_fit_is_refused() {
    let log = Log::default();
    let c = initialized(&log);
    let stepped = serialized_state(c);
    let fresh = {
        let c = instantiate(&log);
        let bytes = serialized_state(c);
        unsafe { fmi2FreeInstance(c) };
        bytes
    };
    let (instantiated, initialization, step_complete, terminated, error) = (0u8, 1u8, 2u8, 3u8, 4u8);
    let refused = [
        (&stepped, FATAL, "phase Fatal"),
        (&stepped, instantiated, "Instantiated"),
        (&fresh, step_complete, "StepComplete"),
        (&fresh, terminated, "Terminated"),
        (&fresh, error, "Error"),
    ];
    for (bytes, phase, why) in refused {
        log.clear();
        assert_eq!(
            deserialize_and_set(c, &crafted(bytes, PHASE_AT, &[phase])),
            Fmi2Status::Error,
            "phase {phase}"
        );
        assert!(
            log.contains("logStatusError", &["fmi2DeSerializeFMUstate", why]),
            "phase {phase}: {}",
            log.dump()
        );
    }
    assert!(serialized_state(c) == stepped, "a refused state changed the instance");
    for bytes in [&stepped, &fresh] {
        assert_eq!(
            deserialize_and_set(c, &crafted(bytes, PHASE_AT, &[initialization])),
            Fmi2Status::Ok,
            "{}",
            log.dump()
        );
    }
    assert_eq!(unsafe { fmi2Reset(c) }, Fmi2Status::Ok);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_crafted_state_with_bad_times_is_refused() {
    let log = Log::default();
    let c = initialized(&log);
    let bytes = serialized_state(c);
    let refused = [
        (crafted(&bytes, TIME_AT, &f64::NAN.to_le_bytes()), "time = NaN"),
        (
            crafted(&bytes, START_AT, &f64::INFINITY.to_le_bytes()),
            "startTime = inf",
        ),
        (crafted(&bytes, STOP_AT, &f64::NAN.to_le_bytes()), "stopTime = NaN"),
        (crafted(&bytes, STOP_AT, &(-1.0f64).to_le_bytes()), "stopTime = -1"),
        (crafted(&bytes, START_AT, &1.0f64.to_le_bytes()), "time = 0"),
    ];
    for (bad, why) in refused {
        assert_eq!(deserialize_and_set(c, &bad), Fmi2Status::Error, "{why}");
        assert!(
            log.contains("logStatusError", &["fmi2DeSerializeFMUstate", why]),
            "{why}: {}",
            log.dump()
        );
    }
    let no_stop = crafted(&bytes, STOP_DEFINED_AT, &[0]);
    assert_eq!(deserialize_and_set(c, &no_stop), Fmi2Status::Ok, "{}", log.dump());
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_step_that_needs_too_many_substeps_is_refused_and_changes_nothing() {
    let log = Log::default();
    let c = initialized_at(&log, 0.0, None);
    let before = serialized_state(c);
    unsafe {
        for h in [1e300, 1e4, 100.0 + 1e-3] {
            assert_eq!(fmi2DoStep(c, 0.0, h, FMI2_TRUE), Fmi2Status::Error, "h = {h}");
            assert!(serialized_state(c) == before, "h = {h} changed the instance");
        }
        assert!(
            log.contains(
                "logStatusError",
                &[
                    "fmi2DoStep",
                    "h = 10000 s",
                    "solver.dt = 0.0001",
                    "100000000 internal steps",
                    "at most 1000000"
                ]
            ),
            "{}",
            log.dump()
        );
        assert_eq!(
            fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE),
            Fmi2Status::Ok,
            "still in StepComplete at t = 0"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn the_communication_point_must_match_closely_at_any_magnitude() {
    let log = Log::default();
    let c = initialized_at(&log, 1e10, None);
    unsafe {
        for point in [1e10 + 1.0, 1e10 - 1.0, 1e10 + 1e-3] {
            assert_eq!(
                fmi2DoStep(c, point, 10.0, FMI2_TRUE),
                Fmi2Status::Error,
                "point {point}"
            );
        }
        assert!(
            log.contains(
                "logStatusError",
                &["currentCommunicationPoint = 10000000001", "instance time 10000000000"]
            ),
            "{}",
            log.dump()
        );
        assert_eq!(fmi2DoStep(c, 1e10, 10.0, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(instance_time(c), 1e10 + 10.0);
        fmi2FreeInstance(c);
    }
}

#[test]
fn floating_point_drift_of_an_importer_is_accepted() {
    let log = Log::default();
    let c = initialized_at(&log, 0.0, None);
    unsafe {
        // Ten seconds in one step put the instance exactly at 10; ECOS, having added 1 ms ten
        // thousand times, calls the same point 9.999999999999831 (95 ulps below).
        assert_eq!(fmi2DoStep(c, 0.0, 10.0, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(
            fmi2DoStep(c, 9.999999999999831, 1e-3, FMI2_TRUE),
            Fmi2Status::Ok,
            "{}",
            log.dump()
        );
        assert_eq!(
            instance_time(c),
            9.999999999999831 + 1e-3,
            "the instance adopts the importer's time"
        );
        fmi2FreeInstance(c);
    }
    // An importer computing t0 + n h while the instance adds h to the previous point.
    let c = initialized_at(&log, 1000.0, None);
    let h = 1e-3;
    for n in 0..200 {
        let point = 1000.0 + n as f64 * h;
        assert_eq!(
            unsafe { fmi2DoStep(c, point, h, FMI2_TRUE) },
            Fmi2Status::Ok,
            "step {n}: {}",
            log.dump()
        );
    }
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_start_time_that_cannot_advance_is_refused_and_any_step_is_taken() {
    let log = Log::default();
    let c = instantiate(&log);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 1e300, FMI2_FALSE, 0.0),
            Fmi2Status::Error
        );
        assert!(
            log.contains("logStatusError", &["fmi2SetupExperiment", "startTime = 1e300"]),
            "{}",
            log.dump()
        );
        assert_eq!(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 1e10, FMI2_TRUE, 1e10 + 1e-6),
            Fmi2Status::Error
        );
        assert!(
            log.contains("logStatusError", &["fmi2SetupExperiment", "stopTime"]),
            "{}",
            log.dump()
        );
        fmi2FreeInstance(c);
    }
    let c = initialized_at(&log, 1e10, None);
    unsafe {
        // ulp(1e10) = 1.9e-6 s: any h > 0 is legal (FMI 2.0); a step of 1e-7 s leaves the time
        // where it is (t + h rounds to t), one of 1e-3 s moves it to t + h as rounded.
        for h in [1e-7, 1e-3] {
            let t = instance_time(c);
            assert_eq!(
                fmi2DoStep(c, t, h, FMI2_TRUE),
                Fmi2Status::Ok,
                "h = {h}: {}",
                log.dump()
            );
            assert_eq!(instance_time(c), t + h);
        }
        fmi2FreeInstance(c);
    }
}

/// A state whose parameters differ from the instance's and whose vectors do not fit them: the
/// model rebuilds its simulation for the new parameters, then refuses the vectors; the layer
/// puts the instance back as it was.
#[test]
fn a_state_the_model_refuses_while_restoring_changes_nothing() {
    use fmi2::state::{self, FmuState};
    use fmi2::{Model, Phase};
    let log = Log::default();
    let c = initialized(&log);
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, FMI2_TRUE) }, Fmi2Status::Ok);
    let bytes = serialized_state(c);
    let (layer, model_bytes) = state::deserialize(&bytes, GUID).unwrap();
    let mut snapshot = TrainTrack::deserialize(model_bytes).unwrap();
    snapshot.config.speed = 31.0;
    snapshot.simulation.as_mut().unwrap().q.pop();
    let crafted_state = FmuState {
        phase: Phase::StepComplete,
        time: layer.time,
        start_time: 0.0,
        stop_time: layer.stop_time,
        model: (),
    };
    let crafted_bytes = state::serialize(&crafted_state, GUID, TrainTrack::serialize(&snapshot));
    assert_eq!(deserialize_and_set(c, &crafted_bytes), Fmi2Status::Error);
    assert!(serialized_state(c) == bytes, "a refused state changed the instance");
    unsafe { fmi2FreeInstance(c) };
}

/// The String parameter rail.profile: set through fmi2SetString, read back through fmi2GetString
/// (valid until the next call), its file read at initialization; a missing file is refused there
/// with its name.
#[test]
fn the_measured_profile_is_a_string_parameter() {
    let dir = std::env::temp_dir().join(format!("traintrack-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("profile.csv");
    std::fs::write(&good, "x,r\n0,0\n10,0.001\n20,0\n").unwrap();
    let log = Log::default();
    let c = instantiate(&log);
    let set = |path: &str| {
        let text = std::ffi::CString::new(path).unwrap();
        unsafe { fmi2SetString(c, &vr("rail.profile"), 1, &text.as_ptr()) }
    };
    unsafe {
        assert_eq!(set(dir.join("missing.csv").to_str().unwrap()), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Error);
        assert!(
            log.contains("logStatusError", &["rail.profile", "missing.csv"]),
            "{}",
            log.dump()
        );
        assert_eq!(set(good.to_str().unwrap()), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
        let mut value: Fmi2String = ptr::null();
        assert_eq!(fmi2GetString(c, &vr("rail.profile"), 1, &mut value), Fmi2Status::Ok);
        assert_eq!(
            std::ffi::CStr::from_ptr(value).to_str().unwrap(),
            good.to_str().unwrap()
        );
        assert_eq!(set("other.csv"), Fmi2Status::Error, "a parameter after initialization");
        assert_eq!(fmi2SetString(c, &vr("speed"), 1, &c"x".as_ptr()), Fmi2Status::Error);
        fmi2FreeInstance(c);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The discrete supports through the FMU: set by their Integer code and data, stepped, saved,
/// restored and stepped again: the outputs (sleeper ones included) and the serialized state are
/// bit-identical to the run that never left.
#[test]
fn discrete_support_fmu_state_round_trips_bit_for_bit() {
    for support in [2, 3] {
        let log = Log::default();
        let c = instantiate(&log);
        configure_small(c);
        assert_eq!(set_integer(c, "track.support", support), Fmi2Status::Ok);
        assert_eq!(set_real(c, "track.length", 20.0), Fmi2Status::Ok);
        assert_eq!(set_real(c, "track.pad.k", 3.0e8), Fmi2Status::Ok);
        for (i, x) in [5.0, 10.0, 15.0].into_iter().enumerate() {
            assert_eq!(set_real(c, &format!("probe[{}].x", i + 1), x), Fmi2Status::Ok);
        }
        let outputs = [
            "probe[1].w",
            "probe[1].sleeper.z",
            "probe[1].railseat.F",
            "probe[1].ballast.z",
            "vehicle[1].wheelset[1].P",
        ];
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
                Fmi2Status::Ok
            );
            assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok, "{}", log.dump());
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
            let saved = serialized_state(c);
            assert_eq!(fmi2DoStep(c, 0.1, 0.05, FMI2_TRUE), Fmi2Status::Ok);
            let first: Vec<u64> = outputs.iter().map(|n| get_real(c, n).to_bits()).collect();
            let after = serialized_state(c);
            assert_eq!(deserialize_and_set(c, &saved), Fmi2Status::Ok, "{}", log.dump());
            assert_eq!(fmi2DoStep(c, 0.1, 0.05, FMI2_TRUE), Fmi2Status::Ok);
            let again: Vec<u64> = outputs.iter().map(|n| get_real(c, n).to_bits()).collect();
            assert_eq!(first, again, "support {support}: outputs after the round trip");
            assert!(
                serialized_state(c) == after,
                "support {support}: state after the round trip"
            );
            assert!(
                get_real(c, "probe[2].railseat.F") > 1e4,
                "axle 2 at 9.5 m loads the pad near probe 2"
            );
            assert_eq!(get_real(c, "probe[2].ballast.z") != 0.0, support == 3);
            fmi2FreeInstance(c);
        }
    }
}

/// Issue 18, fault 12: a path that is not UTF-8 is refused naming rail.profile.
#[test]
fn a_profile_path_that_is_not_utf8_is_refused_naming_rail_profile() {
    let log = Log::default();
    let c = instantiate(&log);
    let bad = std::ffi::CString::new(vec![b'/', b't', 0xff, b'.', b'c']).unwrap();
    unsafe {
        assert_eq!(
            fmi2SetString(c, &vr("rail.profile"), 1, &bad.as_ptr()),
            Fmi2Status::Error
        );
        fmi2FreeInstance(c);
    }
    assert!(
        log.contains("logStatusError", &["fmi2SetString", "rail.profile", "UTF-8"]),
        "{}",
        log.dump()
    );
}

/// Issue 18, fault 13: a host that sums its steps (3000 x 1e-3 s = 2.9999999999997806) lands on
/// stopTime = 3 with a step of 2.2e-13 s, below the step resolution: accepted, the time moves to
/// stopTime and the state is untouched.
#[test]
fn a_sliver_step_to_stop_time_moves_the_time_and_leaves_the_state() {
    let log = Log::default();
    let c = initialized_at(&log, 0.0, Some(3.0));
    let mut t = 0.0;
    unsafe {
        for _ in 0..3000 {
            assert_eq!(fmi2DoStep(c, t, 1e-3, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
            t += 1e-3;
        }
        assert_eq!(t, 2.9999999999997806);
        let before = serialized_state(c);
        let w = get_real(c, "vehicle[1].wheelset[1].z");
        assert_eq!(fmi2DoStep(c, t, 3.0 - t, FMI2_TRUE), Fmi2Status::Ok, "{}", log.dump());
        assert_eq!(instance_time(c), 3.0);
        assert_eq!(get_real(c, "vehicle[1].wheelset[1].z"), w, "the state is untouched");
        // Only the layer's time differs (bytes 29..37) and the checksum.
        let after = serialized_state(c);
        assert_eq!(after.len(), before.len());
        assert_eq!(
            after[TIME_AT + 8..after.len() - 8],
            before[TIME_AT + 8..before.len() - 8]
        );
        fmi2FreeInstance(c);
    }
}

/// Issue 27: the time of a restored state is within the clock's range and equals the model's
/// clock (a wrapper time that disagrees with the simulation is refused), and nothing changes.
#[test]
fn a_crafted_state_whose_time_is_not_the_models_is_refused() {
    let log = Log::default();
    let c = initialized_at(&log, 1.0, None);
    unsafe {
        for k in 0..3 {
            assert_eq!(fmi2DoStep(c, 1.0 + k as f64 * 1e-3, 1e-3, FMI2_TRUE), Fmi2Status::Ok);
        }
    }
    let bytes = serialized_state(c);
    let refused = [
        (1e300, "a run reaches at most 2^41 s"),
        (1.0 + 2f64.powi(42), "a run reaches at most 2^41 s"),
        (6.0, "its model has run 0.003"),
        (1.0035, "its model has run 0.003"),
    ];
    for (time, why) in refused {
        log.clear();
        let bad = crafted(&bytes, TIME_AT, &time.to_le_bytes());
        assert_eq!(deserialize_and_set(c, &bad), Fmi2Status::Error, "time = {time}");
        assert!(
            log.contains("logStatusError", &["fmi2DeSerializeFMUstate", why]),
            "time = {time}: {}",
            log.dump()
        );
        assert!(
            serialized_state(c) == bytes,
            "time = {time}: a refused state changed the instance"
        );
    }
    // A host's summed points miss the model's by a few ulps: accepted.
    let summed = crafted(&bytes, TIME_AT, &(1.003f64 + 4e-16).to_le_bytes());
    assert_eq!(deserialize_and_set(c, &summed), Fmi2Status::Ok, "{}", log.dump());
    unsafe { fmi2FreeInstance(c) };
}
