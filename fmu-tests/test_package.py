"""The archive and its modelDescription as importers see them."""

import os
import subprocess
import sys
import zipfile

from fmpy.validation import validate_fmu


def test_validate_fmu_finds_no_problem(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_fmu_manipulation_toolbox_check_finds_no_problem(fmu_path):
    """A second, independent validator: fmutool's conformity (XSD) and semantic checks."""
    fmutool = os.path.join(os.path.dirname(sys.executable), "fmutool")
    done = subprocess.run([fmutool, "-input", fmu_path, "-check"], capture_output=True, text=True, timeout=120)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log
    assert "seems to be compliant with FMI-2.0" in log and "No semantic error" in log, log
    assert "ERROR" not in log and "WARNING" not in log, log


def test_archive_layout(fmu_path):
    names = zipfile.ZipFile(fmu_path).namelist()
    assert sorted(names) == ["binaries/linux64/TrainTrack.so", "documentation/index.html", "modelDescription.xml"]
    assert all(not n.startswith(("/", ".")) and "\\" not in n for n in names)


def test_capabilities_and_default_experiment(model_description):
    cs = model_description.coSimulation
    assert model_description.modelExchange is None
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    e = model_description.defaultExperiment
    assert (float(e.startTime), float(e.stopTime), float(e.stepSize)) == (0.0, 10.0, 1e-3)


def test_interface_names_exist(model_description):
    names = {v.name for v in model_description.modelVariables}
    required = ["speed", "contact", "kH", "vehicles", "train.x0", "track.length", "track.elements", "track.EI",
                "track.m", "track.k", "track.c", "track.mu", "track.ends", "solver.dt", "solver.method", "g",
                "probe[3].x", "probe[2].a", "vehicle[16].body.phi", "vehicle[16].bogie[2].a",
                "vehicle[16].wheelset[4].contact", "vehicle[1].wheelset[1].R", "train.x_front", "train.speed"]
    assert not [n for n in required if n not in names]
    # Integer codes with min/max (libcosim, ECOS and SSP parameter sets ignore Enumerations).
    for name, codes in [("contact", (1, 4)), ("track.ends", (1, 2)), ("solver.method", (1, 2))]:
        v = next(v for v in model_description.modelVariables if v.name == name)
        assert v.type == "Integer" and (int(v.min), int(v.max)) == codes, (name, v.type, v.min, v.max)
