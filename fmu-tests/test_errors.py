"""Misuse through fmpy's low-level FMU2Slave: each is an fmi2Error with a logged reason, and the
process survives. FMU states round-trip bit for bit; instances are independent across threads."""

import threading

import numpy as np
import pytest
from conftest import SMALL
from fmpy.fmi1 import FMICallException

FMI2_ERROR = 3
NAMES = ["probe[1].w", "probe[1].a", "vehicle[1].body.z", "vehicle[1].wheelset[1].P", "train.x_front"]


def expect_error(call, *args, **kwargs):
    with pytest.raises(FMICallException) as raised:
        call(*args, **kwargs)
    assert raised.value.status == FMI2_ERROR


def test_wrong_guid_fails_instantiation_with_a_message(new_slave):
    slave = new_slave(guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate()
    assert slave.logged("fmi2Instantiate", "fmuGUID", "does not match")


def test_do_step_before_initialization_is_an_error(new_slave):
    slave = new_slave().instantiate()
    expect_error(slave.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert slave.logged("fmi2DoStep", "state Instantiated", "expected state StepComplete")
    expect_error(slave.fmu.exitInitializationMode)
    assert slave.logged("fmi2ExitInitializationMode", "state Instantiated")


def test_nan_parameter_is_refused_at_set(new_slave):
    slave = new_slave().instantiate()
    expect_error(slave.set, {"track.EI": float("nan")})
    assert slave.logged("fmi2SetReal", "track.EI = NaN", "finite")


@pytest.mark.parametrize("name, value, expected", [
    ("track.m", -121.0, "within [1, "), ("vehicle.k1", -1.0, "within [1000, "),
    ("track.c", -5.0, "0 or a finite number within [1e-6, "),
    ("speed", -30.0, "[0, 250]")])
def test_negative_parameter_is_refused_at_exit_initialization(new_slave, name, value, expected):
    slave = new_slave().instantiate()
    slave.fmu.setupExperiment(startTime=0.0)
    slave.fmu.enterInitializationMode()
    slave.set({name: value})
    expect_error(slave.fmu.exitInitializationMode)
    assert slave.logged("fmi2ExitInitializationMode", f"invalid {name} = {value:g}", expected), slave.messages


def test_too_many_vehicles_and_a_bad_hertz_constant_are_refused(new_slave):
    slave = new_slave().instantiate()
    expect_error(slave.set, {"vehicles": 17})
    assert slave.logged("vehicles = 17", "0..=16")
    expect_error(slave.set, {"contact": 5})
    slave.set({"contact": 4, "CH": 0.0})
    slave.fmu.enterInitializationMode()
    expect_error(slave.fmu.exitInitializationMode)
    assert slave.logged("CH = 0", "within [100000000, ")


def test_do_step_with_wrong_point_or_size_is_an_error(new_slave):
    slave = new_slave().instantiate().initialize(SMALL)
    expect_error(slave.fmu.doStep, currentCommunicationPoint=0.1, communicationStepSize=1e-3)
    assert slave.logged("currentCommunicationPoint = 0.1", "differs from the instance time 0")
    for h in [0.0, -1e-3, float("nan")]:
        expect_error(slave.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=h)
    assert slave.logged("communicationStepSize = -0.001", "finite number > 0")
    # The instance is still usable after rejected calls.
    slave.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert slave.get(["train.x_front"])[0] == pytest.approx(5.03, rel=1e-14)
    slave.free()


def continue_run(slave, t0, steps, h=1e-3):
    rows = []
    for n in range(steps):
        t = t0 + n * h
        slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        rows.append(slave.get(NAMES))
    return np.array(rows)


def test_fmu_state_get_set_and_serialization_round_trip_bit_identically(new_slave):
    slave = new_slave().instantiate().initialize(SMALL)
    continue_run(slave, 0.0, 50)
    state = slave.fmu.getFMUstate()
    first = continue_run(slave, 0.05, 50)
    assert np.abs(first[:, 0]).max() > 1e-6, "the train loads the track: a nontrivial trajectory"

    slave.fmu.setFMUstate(state)
    assert np.array_equal(continue_run(slave, 0.05, 50), first)

    serialized = slave.fmu.serializeFMUstate(state)
    slave.fmu.freeFMUstate(state)
    other = new_slave(name="other").instantiate().initialize(SMALL)
    restored = other.fmu.deSerializeFMUstate(serialized)
    other.fmu.setFMUstate(restored)
    assert np.array_equal(continue_run(other, 0.05, 50), first)
    other.fmu.freeFMUstate(restored)
    slave.free()
    other.free()


@pytest.mark.parametrize("damage", ["flip", "truncate", "garbage"])
def test_corrupted_serialized_state_is_rejected(new_slave, damage):
    slave = new_slave().instantiate().initialize(SMALL)
    continue_run(slave, 0.0, 5)
    state = slave.fmu.getFMUstate()
    data = bytearray(slave.fmu.serializeFMUstate(state))
    if damage == "flip":
        data[len(data) // 2] ^= 0x10
    elif damage == "truncate":
        data = data[: len(data) - 100]
    else:
        data = bytearray(b"not a state at all" * 4)
    expect_error(slave.fmu.deSerializeFMUstate, bytes(data))
    assert slave.logged("fmi2DeSerializeFMUstate")
    # The instance goes on as if nothing happened.
    continue_run(slave, 5e-3, 5)
    slave.fmu.freeFMUstate(state)
    slave.free()


def simulate(new_slave, speed, name):
    slave = new_slave(name=name).instantiate().initialize(dict(SMALL, speed=speed))
    rows = slave.run(0.3, 1e-3, NAMES)
    slave.free()
    return rows


def test_two_instances_in_two_threads_equal_sequential_runs(new_slave):
    sequential = [simulate(new_slave, v, f"seq{v}") for v in (20.0, 40.0)]
    parallel = {}
    threads = [threading.Thread(target=lambda v=v: parallel.__setitem__(v, simulate(new_slave, v, f"par{v}")))
               for v in (20.0, 40.0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert np.array_equal(parallel[20.0], sequential[0]) and np.array_equal(parallel[40.0], sequential[1])
    assert not np.array_equal(sequential[0], sequential[1])
