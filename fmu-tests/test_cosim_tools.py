"""TrainTrack.fmu inside system-level co-simulation tools, driven as users embed it:
libcosim (OSP, through libcosimpy) and ECOS (through ecospy).

Each tool loads the packaged FMU, sets a small configuration through its own parameter API, runs
0.5 s in 1 ms communication steps, and must give the probe deflection fmpy gives for the same run
(fmpy itself is checked against the Rust model in test_reference.py). The numbers agree to round-off
(the tools differ only in how they represent time: libcosim integer nanoseconds, ECOS an accumulated
double); the 1e-6 relative bound asserted here is far inside the 5 % a user would accept.
"""

import ctypes
import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy import simulate_fmu

STOP, STEP = 0.5, 1e-3
STEPS = 500
NS = 1_000_000_000
# One vehicle running onto a 30 m track; the probes are on the track (their defaults, 25/50/75 m,
# are not, and the FMU refuses them at fmi2ExitInitializationMode).
CONFIG = {"vehicles": 1, "track.length": 30.0, "track.elements": 60, "speed": 30.0, "train.x0": 10.0,
          "probe[1].x": 20.0, "probe[2].x": 15.0, "probe[3].x": 25.0}
OUTPUTS = ["probe[1].w", "probe[2].w", "train.x_front"]
REL = 1e-6


@pytest.fixture(scope="module")
def fmu(fmu_path, tmp_path_factory):
    """A private copy, so a concurrent `make fmu` cannot swap the binary between the runs compared."""
    path = tmp_path_factory.mktemp("cosim") / "TrainTrack.fmu"
    shutil.copyfile(fmu_path, path)
    return str(path)


def fmpy_run(fmu, config):
    result = simulate_fmu(fmu, start_values=config, stop_time=STOP, step_size=STEP, output_interval=STEP,
                          output=OUTPUTS)
    assert len(result) == STEPS + 1
    return {n: result[n].astype(float) for n in OUTPUTS}


@pytest.fixture(scope="module")
def expected(fmu):
    ref = fmpy_run(fmu, CONFIG)
    # The expectation is a real number: the front bogie stands near the probe at 20 m at the end,
    # deflecting the rail by about 0.7 mm.
    assert 3e-4 < ref["probe[1].w"][-1] < 3e-3
    assert ref["train.x_front"][-1] == pytest.approx(25.0)
    return ref


# ---------------------------------------------------------------------------------------- libcosim

def libcosim():
    pytest.importorskip("libcosimpy", reason="libcosimpy (OSP libcosim) is not installed: "
                                             "pip install -r fmu-tests/requirements.txt")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(CosimLogLevel.WARNING)
    return CosimExecution, CosimLocalSlave, CosimObserver, CosimVariableType


def cosim_run(fmu, configs):
    """One execution with one slave per config; returns the probe[1].w time series of each and the
    last values of OUTPUTS. libcosim's fixed-step algorithm steps the slaves in parallel threads."""
    CosimExecution, CosimLocalSlave, CosimObserver, CosimVariableType = libcosim()
    execution = CosimExecution.from_step_size(step_size=int(round(STEP * NS)))
    last = CosimObserver.create_last_value()
    series = CosimObserver.create_time_series()
    execution.add_observer(last)
    execution.add_observer(series)
    slaves = []
    for k, config in enumerate(configs):
        index = execution.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name=f"track{k}"))
        assert index >= 0
        variables = {v.name.decode(): v for v in execution.slave_variables(index)}
        for name, value in config.items():
            v = variables[name]
            kind = CosimVariableType(v.type)
            if kind == CosimVariableType.REAL:
                assert execution.real_initial_value(index, v.reference, float(value)), name
            else:
                assert kind == CosimVariableType.INTEGER, (name, kind)
                assert execution.integer_initial_value(index, v.reference, int(value)), name
        assert series.start_time_series(index, variables["probe[1].w"].reference, CosimVariableType.REAL)
        slaves.append((index, variables))

    assert execution.simulate_until(target_time=int(round(STOP * NS)))
    status = execution.status()
    assert status.current_time == int(round(STOP * NS)), status
    assert status.error_code == 0, status  # CosimErrorCode.SUCCESS

    results = []
    for index, variables in slaves:
        refs = [variables[n].reference for n in OUTPUTS]
        values = dict(zip(OUTPUTS, last.last_real_values(index, refs)))
        times, steps, samples = series.time_series_real_samples(
            index, variables["probe[1].w"].reference, from_step=1, sample_count=STEPS)
        values["series"] = (np.array(times), np.array(samples))
        results.append(values)
    return results


def test_libcosim_runs_the_fmu_like_fmpy(fmu, expected):
    (result,) = cosim_run(fmu, [CONFIG])
    assert result["probe[1].w"] != 0.0
    assert result["probe[1].w"] == pytest.approx(expected["probe[1].w"][-1], rel=REL)
    assert result["probe[2].w"] == pytest.approx(expected["probe[2].w"][-1], rel=REL)
    assert result["train.x_front"] == pytest.approx(25.0, rel=1e-12)
    # The whole trajectory, not just the end point (steps 1..500 at 1..500 ms).
    times, samples = result["series"]
    assert len(samples) == STEPS
    assert np.array_equal(times, np.arange(1, STEPS + 1) * int(round(STEP * NS)))
    np.testing.assert_allclose(samples, expected["probe[1].w"][1:], rtol=REL,
                               atol=REL * np.abs(expected["probe[1].w"]).max())


def test_libcosim_parallel_instances_are_independent_and_identical(fmu, expected):
    # Three instances of the FMU in one execution, stepped by libcosim's worker threads: the two
    # configured alike must agree bit for bit, the third (another speed) must not be disturbed.
    other = dict(CONFIG, speed=20.0)
    a, b, c = cosim_run(fmu, [CONFIG, CONFIG, other])
    assert a["probe[1].w"] == b["probe[1].w"] != 0.0
    assert np.array_equal(a["series"][1], b["series"][1])
    assert a["probe[1].w"] == pytest.approx(expected["probe[1].w"][-1], rel=REL)
    expected_other = fmpy_run(fmu, other)
    assert c["probe[1].w"] == pytest.approx(expected_other["probe[1].w"][-1], rel=REL)
    assert c["train.x_front"] == pytest.approx(20.0, rel=1e-12)
    assert abs(c["probe[1].w"] - a["probe[1].w"]) > 1e-3 * abs(a["probe[1].w"])


def test_libcosim_reports_the_fmus_error_message(fmu):
    # A probe off the track is refused at fmi2ExitInitializationMode with fmi2Error and a logged
    # reason; libcosim must surface that text. (libcosimpy 0.0.6 then lets the cosim::error escape
    # its worker thread and the process aborts, so this runs in a child process.)
    libcosim()
    script = textwrap.dedent(f"""
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimSlave import CosimLocalSlave
        execution = CosimExecution.from_step_size(step_size=1_000_000)
        index = execution.add_local_slave(CosimLocalSlave(fmu_path={fmu!r}, instance_name="bad"))
        variables = {{v.name.decode(): v for v in execution.slave_variables(index)}}
        execution.real_initial_value(index, variables["track.length"].reference, 30.0)
        print("simulate_until:", execution.simulate_until(target_time=10_000_000), flush=True)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    out = proc.stdout + proc.stderr
    assert "simulate_until: True" not in out
    assert "invalid probe[2].x = 50: expected a position on the track" in out, out[-3000:]


# -------------------------------------------------------------------------------------------- ECOS

def ecos():
    # ECOS links libtbb.so.12. The `tbb` wheel (in requirements.txt) puts it in <venv>/lib, which is
    # not on the loader's path: load it globally first so libecosc.so finds it by its soname.
    # A system libtbb12 (apt) works as well.
    tbb = os.path.join(sys.prefix, "lib", "libtbb.so.12")
    if os.path.exists(tbb):
        ctypes.CDLL(tbb, mode=ctypes.RTLD_GLOBAL)
    ecospy = pytest.importorskip("ecospy", reason="ecospy (ECOS) is not installed: "
                                                  "pip install -r fmu-tests/requirements.txt")
    return ecospy


def test_ecos_runs_the_fmu_like_fmpy(fmu, expected):
    ecospy = ecos()
    structure = ecospy.EcosSimulationStructure()
    structure.add_model("track", fmu)
    structure.add_parameter_set("small", {f"track::{k}": v for k, v in CONFIG.items()})
    sim = ecospy.EcosSimulation(structure=structure, step_size=STEP)
    try:
        assert sim.init(parameter_set="small"), ecospy.EcosLib.get_last_error()
        assert sim.get_integer("track::vehicles") == 1
        assert sim.get_real("track::train.x0") == 10.0
        # ECOS accumulates time in floating point (0.5000000000000003 after 500 steps); the FMU
        # accepts that drift in currentCommunicationPoint.
        end = sim.step(STEPS)
        assert end == pytest.approx(STOP, rel=1e-12)
        w = sim.get_real("track::probe[1].w")
        assert w != 0.0
        assert w == pytest.approx(expected["probe[1].w"][-1], rel=REL)
        assert sim.get_real("track::probe[2].w") == pytest.approx(expected["probe[2].w"][-1], rel=REL)
        assert sim.get_real("track::train.x_front") == pytest.approx(25.0, rel=1e-12)
        sim.terminate()
    finally:
        sim.free()
        structure.free()
