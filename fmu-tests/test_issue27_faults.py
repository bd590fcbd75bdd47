"""Issue 27's faults re-run as a hostile importer would, through fmpy's FMU2Slave on the packaged
FMU: one test per fault the issue lists, each asserting what the FMU now does (a run, or an
fmi2Error with a logged reason that names the variable and its range, the instance left as it was).

The Rust tests check the same rules inside the model (tests/reliability.rs, tests/c_abi.rs, named
at each test); these check them at the binary's C interface, with the messages as a host's logger
receives them. Every message any instance logs here is checked for an integer's maximum or an
infinite length (the last fault)."""

import json
import math
import pathlib
import struct

import numpy as np
import pytest
from conftest import SMALL, Slave
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

ROOT = pathlib.Path(__file__).resolve().parent.parent
SKYHOOK_FMU = ROOT / "target" / "fmu" / "Skyhook.fmu"
FMI2_ERROR = 3
WHEELS = [f"vehicle[1].wheelset[{j}].P" for j in range(1, 5)]
ABSURD = ("18446744073709551615", "inf m")


@pytest.fixture
def slave(new_slave):
    """new_slave, whose instances' messages are checked for absurd numbers after the test."""
    made = []

    def make(**kwargs):
        s = new_slave(**kwargs)
        made.append(s)
        return s

    yield make
    for s in made:
        for _, _, message in s.messages:
            assert not any(a in message for a in ABSURD), message


def expect_error(call, *args, **kwargs):
    with pytest.raises(FMICallException) as raised:
        call(*args, **kwargs)
    assert raised.value.status == FMI2_ERROR


def refused_at_initialization(s, values):
    """`values` set in initialization mode; fmi2ExitInitializationMode must fail."""
    s.instantiate()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(values)
    expect_error(s.fmu.exitInitializationMode)


def peak_p(s, stop, h=1e-3, acceleration=None):
    """Steps to `stop` in steps of h (train.acceleration set first if given): the largest contact
    force over the four wheels of vehicle 1, N, and the solver.dt_used values seen, in order."""
    if acceleration is not None:
        s.fmu.setReal([s.vr["train.acceleration"]], [acceleration])
    peak, used = 0.0, [float(s.get(["solver.dt_used"])[0])]
    for n in range(int(round(stop / h))):
        s.fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
        peak = max(peak, s.get(WHEELS).max())
        dt_used = float(s.get(["solver.dt_used"])[0])
        if dt_used != used[-1]:
            used.append(dt_used)
    return peak, used


# ---- The regression: a step that follows the train, never a refusal -----------------------------

def flat_at_60(s, dt=None):
    values = dict(SMALL, contact=3, speed=60.0, **{"wheel.flat.length": 0.06})
    if dt is not None:
        values["solver.dt"] = dt
    return s.instantiate().initialize(values)


def test_the_60_mm_flat_at_60_m_per_s_runs_with_the_default_step(slave):
    # 0.06 / 10 / 60 = 9.999999999999999e-5 s < 1e-4 s by rounding only: it once was refused.
    # Inside the model: reliability.rs a_step_that_meets_the_rule_up_to_rounding_is_not_halved.
    default = flat_at_60(slave())
    peak, used = peak_p(default, 0.2)
    assert used == [1e-4], "the default step meets the rule: no halving"
    fine, fine_used = peak_p(flat_at_60(slave(name="fine"), dt=2.5e-5), 0.2)
    assert fine_used == [2.5e-5]
    q = axle_load(default)
    print(f"flat 60 mm at 60 m/s: peak P {peak / q:.4f} Q with 1e-4 s, {fine / q:.4f} Q with 2.5e-5 s, "
          f"off by {abs(peak / fine - 1):.2e}")
    assert fine > 0.1 * q, "the flat's impact loads the wheel"
    assert abs(peak / fine - 1.0) < 1e-3


def axle_load(s):
    """Q = g (Mc / 4 + Mt / 2 + Mw), from the instance's parameters (model.md 3)."""
    g, mc, mt, mw = s.get(["g", "vehicle.Mc", "vehicle.Mt", "vehicle.Mw"])
    return g * (mc / 4.0 + mt / 2.0 + mw)


def accelerating_over_a_dip(s, dt):
    # From rest at 10 m/s2 over a 10 mm dip 0.06 m long whose start is 17.5 m ahead of the front
    # axle (reached at 18.7 m/s); it needs steps of at most 0.006 / v: 1e-3 s up to 6 m/s, 5e-4 s
    # up to 12 m/s, 2.5e-4 s up to 24 m/s.
    x0 = SMALL["train.x0"]
    values = dict(SMALL, contact=3, speed=0.0, **{"solver.dt": dt, "rail.dip.depth": 0.01,
                                                   "rail.dip.length": 0.06, "rail.dip.x": x0 + 17.5})
    return s.instantiate().initialize(values)


def test_an_accelerating_train_gets_the_peak_of_a_fine_step_with_a_coarse_one(slave):
    # The fault: 0.022 Q with solver.dt = 1e-3 s against 1.395 Q with 1e-4 s, all fmi2OK. Inside
    # the model, with braking and the hysteresis: reliability.rs the_step_follows_an_accelerating_train.
    # 2.1 s: the front axle (1.87 s) and the second (2.0 s) cross the dip.
    coarse = accelerating_over_a_dip(slave(), 1e-3)
    peak, used = peak_p(coarse, 2.1, acceleration=10.0)
    fine, fine_used = peak_p(accelerating_over_a_dip(slave(name="fine"), 1e-4), 2.1, acceleration=10.0)
    q = axle_load(coarse)
    print(f"accelerating over the dip: peak P {peak / q:.4f} Q with solver.dt = 1e-3 s (steps {used}), "
          f"{fine / q:.4f} Q with 1e-4 s, off by {abs(peak / fine - 1):.2e}")
    assert used == [1e-3, 5e-4, 2.5e-4], "finer from 6 and from 12 m/s"
    assert fine_used == [1e-4]
    assert fine > 0.5 * q, "the dip loads the wheel"
    assert abs(peak / fine - 1.0) < 0.03


# ---- Bounds that make every accepted value run within the work bound -----------------------------

def endless(values=None):
    return dict(SMALL, **{"track.extent": 2}, **(values or {}))


@pytest.mark.parametrize("speed", [250.0 * (1 + 2**-52), 251.0, 1e9, 1e12])
def test_a_speed_above_250_m_per_s_is_refused_naming_the_range(slave, speed):
    # Inside the model: reliability.rs the_speed_and_the_route_are_bounded (251 and 1e12 m/s).
    s = slave()
    refused_at_initialization(s, endless({"speed": speed}))
    assert s.logged("fmi2ExitInitializationMode", "invalid speed", "[0, 250]"), s.messages


def test_1_ms_steps_at_the_highest_speed_return_their_result(slave):
    # The fault: a 1 ms DoStep took 2 s at 1e9 m/s and never returned at 1e12 m/s on the endless
    # track. At 250 m/s, the most it accepts, each step is taken: 200 of them move the train 50 m,
    # the window follows it, every output finite.
    s = slave().instantiate().initialize(endless({"speed": 250.0}))
    x_start, window_start = s.get(["train.x_front", "track.window.x0"])
    for n in range(200):
        s.fmu.doStep(currentCommunicationPoint=n * 1e-3, communicationStepSize=1e-3)
    x_front, window = s.get(["train.x_front", "track.window.x0"])
    assert x_front == pytest.approx(x_start + 50.0, rel=1e-12)
    assert window > window_start + 40.0, "the window followed the train"
    assert np.isfinite(s.get(WHEELS + ["probe[1].w", "vehicle[1].body.a"])).all()


def test_a_call_past_the_work_bound_counting_window_shifts_is_refused_and_changes_nothing(slave):
    # At 250 m/s with solver.dt = 0.1 s a step moves the train 25 m, 50 shifts of the window's
    # 0.5 m period: a call of 1e4 s takes 1e5 steps (within the 1e6 substeps a call may take) but
    # 5e6 shifts, and is refused before any work. Inside the model:
    # reliability.rs window_shifts_count_in_the_work_of_a_call. (On SMALL's short window the same
    # call is within the bound, and runs: 2.5e6 m in about 3 s.)
    s = slave().instantiate().initialize({"vehicles": 1, "track.extent": 2, "speed": 250.0, "solver.dt": 0.1})
    before = state_bytes(s)
    expect_error(s.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=1e4)
    assert s.logged("fmi2DoStep", "h = 10000 s", "units of work", "split it into steps of at most"), s.messages
    assert state_bytes(s) == before, "a refused call changes nothing"
    s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    assert s.get(["train.x_front"])[0] == pytest.approx(25.0, rel=1e-12), "and the instance goes on"


def state_bytes(s):
    """The instance's serialized FMU state."""
    state = s.fmu.getFMUstate()
    data = bytes(s.fmu.serializeFMUstate(state))
    s.fmu.freeFMUstate(state)
    return data


@pytest.mark.parametrize("x0", [1e8 * (1 + 2**-52), -1.0001e8, 4.7e18, -4.6e18])
def test_a_train_beyond_1e8_m_along_the_route_is_refused_naming_the_range(slave, x0):
    # The faults: past 4.6e18 m the first DoStep hung (the window's period count saturated); a
    # negative huge x0 ran with every response 0. Inside the model:
    # reliability.rs the_speed_and_the_route_are_bounded.
    s = slave()
    refused_at_initialization(s, endless({"train.x0": x0}))
    assert s.logged("fmi2ExitInitializationMode", "invalid train.x0", "[-100000000, 100000000]"), s.messages


def run_from(s, x0):
    """One vehicle on the endless track at 30 m/s from x0 over a 2 mm dip 20 m ahead, probe 1 10 m
    ahead: the front wheel's P and the probe's deflection every 5 ms for 1 s."""
    values = {"vehicles": 1, "track.extent": 2, "train.x0": x0, "rail.dip.depth": 2e-3, "rail.dip.length": 1.0,
              "rail.dip.x": x0 + 20.0, "probe[1].x": x0 + 10.0, "probe[2].x": x0 + 20.0, "probe[3].x": x0 + 30.0}
    return s.instantiate().initialize(values).run(1.0, 5e-3, ["vehicle[1].wheelset[1].P", "probe[1].w"])[1:, 1:]


@pytest.mark.parametrize("x0", [1e8, -1e8])
def test_the_run_at_the_end_of_the_route_equals_the_run_at_its_start(slave, x0):
    # The faults: from 1e12 m results drifted from the identical run at 0 (1 % at 1e13 m, 100x at
    # 1e16 m), and a negative huge x0 gave 0 everywhere. Inside the model (same case):
    # reliability.rs the_run_at_the_end_of_the_route_equals_the_run_at_its_start.
    near, far = run_from(slave(), 0.0), run_from(slave(name="far"), x0)
    peak = np.abs(near).max(axis=0)
    worst = np.abs(far - near).max(axis=0)
    print(f"x0 = {x0:g}: off by {worst / peak} of the peaks {peak}")
    assert (peak > [1e3, 1e-5]).all(), "the dip loads the wheel and the probe sees the train"
    assert (worst <= 1e-6 * peak).all()


# ---- States that cannot lie ----------------------------------------------------------------------
# A serialized state (fmi2/src/state.rs): a 28-byte header (magic, format version, the guid's hash,
# the payload's length), the payload (phase u8, time f64, startTime f64, stop defined u8, stopTime
# f64, then the model's bytes: JSON for TrainTrack, its floats as their u64 bits; five f64 for
# Skyhook), and the FNV-1a 64 checksum of all that. A crafted state is well formed: its checksum is
# recomputed, so only the FMU's checks of what it says can refuse it.

HEADER, LAYER, TIME_AT = 28, 26, 29


def fnv1a_64(data):
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def sealed(header_and_layer, model):
    """The bytes with their payload length and checksum made right."""
    body = bytearray(header_and_layer) + model
    body[20:28] = struct.pack("<Q", len(body) - HEADER)
    return bytes(body + struct.pack("<Q", fnv1a_64(body)))


def with_time(data, time):
    out = bytearray(data[:-8])
    out[TIME_AT:TIME_AT + 8] = struct.pack("<d", time)
    return sealed(out[:HEADER + LAYER], bytes(out[HEADER + LAYER:]))


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def with_simulation(data, edit):
    """`data` with `edit` applied to the JSON of its simulation state."""
    model = json.loads(data[HEADER + LAYER:-8])
    edit(model["simulation"])
    return sealed(data[:HEADER + LAYER], json.dumps(model).encode())


def refused_state(s, crafted, *reason):
    """Restoring `crafted` fails with fmi2Error (at fmi2DeSerializeFMUstate or fmi2SetFMUstate),
    logs `reason`, and leaves the instance as it was."""
    before = state_bytes(s)
    with pytest.raises(FMICallException) as raised:
        state = s.fmu.deSerializeFMUstate(crafted)
        try:
            s.fmu.setFMUstate(state)
        finally:
            s.fmu.freeFMUstate(state)
    assert raised.value.status == FMI2_ERROR
    assert s.logged(*reason), s.messages[-3:]
    assert state_bytes(s) == before, "a refused state changes nothing"


def stepped_one_way(s):
    """One vehicle under one-way Hertz, 50 ms run: the state to craft from, and its wheels' P."""
    s.instantiate().initialize(dict(SMALL, contact=3))
    for n in range(50):
        s.fmu.doStep(currentCommunicationPoint=n * 1e-3, communicationStepSize=1e-3)
    return state_bytes(s)


CRAFTS = {
    "a contact force of 1e9 N": (lambda sim: sim["p"].__setitem__(0, bits(1e9)), "axle loads from what"),
    # R = Q + P = -Q: the wheel marked in contact pulls the rail up.
    "tension under a one-way law": (lambda sim: sim["p"].__setitem__(2, bits(-2.0 * 134_764.875)),
                                    "pulls on it"),
    "a rail velocity of 1e3 m/s": (lambda sim: sim["qd"].__setitem__(50, bits(1e3)), "rate at x ="),
}


@pytest.mark.parametrize("what", CRAFTS)
def test_a_crafted_state_the_law_or_the_bounds_forbid_is_refused_and_changes_nothing(slave, what):
    # Inside the model (the snapshot, not its bytes): reliability.rs
    # a_crafted_state_must_be_one_the_laws_and_the_bounds_allow.
    s = slave()
    good = stepped_one_way(s)
    edit, reason = CRAFTS[what]
    refused_state(s, with_simulation(good, edit), reason)
    # The untouched state, sealed the same way, is accepted: the refusal is the edit's.
    state = s.fmu.deSerializeFMUstate(with_simulation(good, lambda sim: None))
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    s.fmu.doStep(currentCommunicationPoint=0.05, communicationStepSize=1e-3)


def test_a_crafted_state_whose_time_is_not_the_models_is_refused_and_changes_nothing(slave):
    # Through the C ABI in Rust: c_abi.rs a_crafted_state_whose_time_is_not_the_models_is_refused.
    s = slave()
    good = stepped_one_way(s)
    refused_state(s, with_time(good, 1e300), "a run reaches at most 2^41 s")
    # The model's clock has run 0.05 s; a wrapper time of 1.05 s (or 0.0505 s) is not its time.
    for time in [1.05, 0.0505]:
        refused_state(s, with_time(good, time), "its model has run 0.05")
    state = s.fmu.deSerializeFMUstate(with_time(good, 0.05))
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    assert state_bytes(s) == good, "the state's own time is accepted"


def test_a_crafted_skyhook_state_at_1e300_s_is_refused_and_changes_nothing(slave, tmp_path):
    # Skyhook has no clock of its own: the layer's bound (2^41 s after startTime) is all there is.
    # Inside the layer: skyhook/tests/bounds.rs a_restored_state_s_time_is_within_the_clock_s_range.
    md = read_model_description(str(SKYHOOK_FMU))
    sky = Slave(md, extract(str(SKYHOOK_FMU), unzipdir=str(tmp_path)), name="skyhook")
    try:
        sky.instantiate().initialize({"c_sky": 1e5})
        sky.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
        good = state_bytes(sky)
        refused_state(sky, with_time(good, 1e300), "a run reaches at most 2^41 s")
        state = sky.fmu.deSerializeFMUstate(with_time(good, 10.0))
        sky.fmu.setFMUstate(state)
        sky.fmu.freeFMUstate(state)
        assert state_bytes(sky) == with_time(good, 10.0), "10 s into a run is a time it can have"
        assert not any(a in m for _, _, m in sky.messages for a in ABSURD)
    finally:
        sky.free()


# ---- Physical lower bounds -------------------------------------------------------------------------

def rust_number(x):
    """A number as the FMU's messages print it (validation.rs number): plain from 1e-4 to 1e15,
    in exponent form beyond."""
    if 1e-4 <= abs(x) < 1e15:
        return str(int(x)) if x == int(x) else repr(x)
    mantissa, exponent = repr(x).split("e")
    return f"{mantissa}e{int(exponent)}"


def stiffnesses_and_masses(model_description):
    """The Real parameters that are a stiffness or a mass (and g, the load's scale), with their
    lower bounds, and the support that uses each."""
    units = ("N/m", "N/m1.5", "N/m2", "N.m2", "N", "kg", "kg/m", "kg.m2", "m/s2")
    for v in model_description.modelVariables:
        if v.causality == "parameter" and v.type == "Real" and v.unit in units and float(v.min) > 0:
            part = v.name.split(".")[1] if v.name.startswith("track.") else ""
            support = {"substructure": 2, "sleeper": 3, "pad": 3, "ballast": 3, "subgrade": 3}.get(part, 1)
            yield v.name, float(v.min), support


def test_tiny_and_denormal_stiffnesses_and_masses_are_refused_at_initialization(slave, model_description):
    # The fault: they passed initialization and the first step failed with "reached 0, beyond the
    # physical bound inf". Inside the model (the same list): reliability.rs
    # stiffnesses_and_masses_below_their_physical_bound_are_refused.
    data = list(stiffnesses_and_masses(model_description))
    assert len(data) == 20, data
    for name, smallest, support in data:
        for bad in [5e-324, 1e-300, 0.99 * smallest]:
            s = slave(name=f"{name}={bad:g}")
            refused_at_initialization(s, dict(SMALL, **{"track.support": support, name: bad}))
            assert s.logged("fmi2ExitInitializationMode", f"invalid {name} = ",
                            f"within [{rust_number(smallest)}, "), (name, bad, s.messages)
        s = slave(name=f"{name} at its bound")
        s.instantiate().initialize(dict(SMALL, **{"track.support": support, name: smallest}))
        for n in range(20):
            s.fmu.doStep(currentCommunicationPoint=n * 1e-3, communicationStepSize=1e-3)
        assert np.isfinite(s.get(WHEELS)).all(), name


# ---- Messages in numbers ---------------------------------------------------------------------------

def test_no_message_names_an_integers_maximum_or_an_infinite_length(slave, model_description):
    # The fault: "18446744073709551615 bays" and "inf m". Every Real parameter at its ends, beyond
    # them and at a double's extremes, on each support and extent: whatever initialization or a
    # first step logs, as the host's logger receives it (the slave fixture checks every message).
    # Inside the model, with the same values: reliability.rs
    # no_message_names_an_integers_maximum_or_an_infinity.
    runs = refusals = 0
    for v in model_description.modelVariables:
        if v.causality != "parameter" or v.type != "Real":
            continue
        low, high = float(v.min), float(v.max)
        values = {low, high, low - 1.0, high * 1.5, 5e-324, 1e-300, 1e308, -1e308}
        for value in sorted(x for x in values if math.isfinite(x)):
            for support, extent in [(1, 1), (2, 1), (3, 2), (1, 2)]:
                s = slave(name=f"{v.name}={value:g}")
                s.instantiate()
                s.fmu.setupExperiment(startTime=0.0)
                s.fmu.enterInitializationMode()
                try:
                    s.set(dict(SMALL, **{"track.support": support, "track.extent": extent, v.name: value}))
                    s.fmu.exitInitializationMode()
                    runs += 1
                    s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=2e-3)
                except FMICallException:
                    refusals += 1
                    assert s.messages, f"{v.name} = {value:g}: refused without a message"
                s.fmu.freeInstance()
                s.freed = True
    print(f"{runs} initialized, {refusals} refused")
    assert runs > 100 and refusals > 100
