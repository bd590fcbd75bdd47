"""TrainTrack's inputs driven from fmpy: train.acceleration from an input signal (braking against
the closed-form kinematics), an actuator force set between steps (against Newton's second law),
and a parameter set after initialization (still refused)."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

# Braking from 60 m/s at -1 m/s² for 30 s, then coasting at 30 m/s. The train leaves the short
# track after a second; the kinematics do not depend on it, so a coarse solver.dt keeps this fast.
V0, A_BRAKE, T_BRAKE, STOP, STEP = 60.0, -1.0, 30.0, 40.0, 0.1
X0 = -5.0
BRAKING = {"vehicles": 1, "track.length": 50.0, "track.elements": 50, "train.x0": X0, "speed": V0,
           "solver.dt": 1e-3, "probe[1].x": 10.0, "probe[2].x": 20.0, "probe[3].x": 30.0}


def closed_form(t):
    """Speed and front position: v0 + a t, x0 + v0 t + a t²/2 while braking, then constant speed."""
    tb = np.minimum(t, T_BRAKE)
    v_end, x_end = V0 + A_BRAKE * T_BRAKE, X0 + V0 * T_BRAKE + 0.5 * A_BRAKE * T_BRAKE**2
    v = np.where(t <= T_BRAKE, V0 + A_BRAKE * tb, v_end)
    x = np.where(t <= T_BRAKE, X0 + V0 * tb + 0.5 * A_BRAKE * tb**2, x_end + v_end * (t - T_BRAKE))
    return v, x


def test_braking_from_an_input_signal_follows_the_closed_form_kinematics(fmu_path):
    # The repeated time 30 s makes the signal a step (fmpy interpolates linearly between rows and
    # takes the later row at a repeated time), so exactly 300 steps of 0.1 s are braked.
    signal = np.array([(0.0, A_BRAKE), (T_BRAKE, A_BRAKE), (T_BRAKE, 0.0), (STOP, 0.0)],
                      dtype=[("time", float), ("train.acceleration", float)])
    result = simulate_fmu(fmu_path, start_values=BRAKING, input=signal, stop_time=STOP, step_size=STEP,
                          output_interval=STEP, output=["train.speed", "train.x_front"])
    t = result["time"]
    assert len(t) == round(STOP / STEP) + 1
    v, x = closed_form(t)
    np.testing.assert_allclose(result["train.speed"], v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(result["train.x_front"], x, rtol=0, atol=1e-7)
    # The numbers the oracle gives: 30 m/s after the braking, 1345 m + 300 m at the end.
    assert result["train.speed"][-1] == pytest.approx(30.0, abs=1e-9)
    assert result["train.x_front"][-1] == pytest.approx(X0 + 1350.0 + 300.0, abs=1e-7)


STANDING = {"vehicles": 1, "speed": 0.0, "train.x0": -10.0, "track.length": 50.0, "track.elements": 50,
            "probe[1].x": 10.0, "probe[2].x": 20.0, "probe[3].x": 30.0}
MC = 41750.0  # vehicle.Mc's start value


def test_an_actuator_force_set_between_steps_accelerates_the_body_up(new_slave):
    # The vehicle stands in static equilibrium off the track. Between two steps both actuators are
    # given F: in the first millisecond the springs have not yet moved, so the body's acceleration
    # is Newton's -2F/Mc (upward: accelerations are positive down), within the few per cent the
    # secondary damper picks up.
    slave = new_slave().instantiate().initialize(STANDING)
    names = ["vehicle[1].body.a", "vehicle[1].bogie[1].actuator.F"]
    h = 1e-3
    slave.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)
    assert abs(slave.get(names)[0]) < 1e-9  # at rest before the force
    force = 20_000.0
    slave.set({"vehicle[1].bogie[1].actuator.F": force, "vehicle[1].bogie[2].actuator.F": force})
    slave.fmu.doStep(currentCommunicationPoint=h, communicationStepSize=h)
    body_a, read_back = slave.get(names)
    assert read_back == force
    assert body_a == pytest.approx(-2.0 * force / MC, rel=0.05)
    slave.free()


def test_a_parameter_set_after_initialization_is_refused_and_the_run_goes_on(new_slave):
    slave = new_slave().instantiate().initialize(STANDING)
    slave.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    with pytest.raises(FMICallException):
        slave.set({"speed": 10.0})
    assert slave.logged("speed is a fixed parameter", "StepComplete")
    slave.set({"train.acceleration": 2.0})  # an input still is accepted in the same state
    slave.fmu.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)
    speed, = slave.get(["train.speed"])
    assert speed == pytest.approx(2.0 * 1e-3, abs=1e-12)  # 0 + a h: the refused 10 m/s never applied
    slave.free()
