"""traintrack_sweep: studies on a Dask LocalCluster against the same runs done directly with fmpy,
failing runs, resume after an interruption, the metrics against hand answers, the committed
example study against the command that writes it."""

import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from distributed import Client, LocalCluster
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "TrainTrack.fmu"
sys.path.insert(0, str(ROOT))
from traintrack_sweep import StudyError, load_study, run_study  # noqa: E402
from traintrack_sweep.study import check_study  # noqa: E402
from traintrack_sweep.metrics import evaluate  # noqa: E402

BODY_A, FRONT_R = "vehicle[1].body.a", "vehicle[1].wheelset[1].R"

# One vehicle on a 20 m track of 20 elements: a run takes about 0.1 s.
STUDY = f"""
fmu = "{FMU}"
timeseries = true
outputs = ["probe[1].w"]

[simulation]
output_interval = 1e-3
travel = 30.0
settle = 0.2

[parameters]
vehicles = 1
"track.length" = 20.0
"track.elements" = 20
"train.x0" = 5.0
"probe[1].x" = 5.0
"probe[2].x" = 10.0
"probe[3].x" = 15.0

[[metrics]]
output = "{BODY_A}"
kind = "peak"

[[metrics]]
output = "{BODY_A}"
kind = "rms"

[[metrics]]
output = "{FRONT_R}"
kind = "min"

[[metrics]]
output = "{BODY_A}"
kind = "time_above"
threshold = 0.01
abs = true

[[metrics]]
output = "{FRONT_R}"
kind = "min"
within = {{ output = "train.x_front", min = 12.0, max = 18.0 }}
"""

GRID = """
[grid]
speed = [40.0, 80.0]
kH = [1.4e7, 1.4e8]

[[cases]]
name = "hertz"
contact = 1

[[cases]]
name = "rigid"
contact = 2
"""


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


def write_study(tmp_path, cases_toml):
    path = tmp_path / "study.toml"
    path.write_text(STUDY + cases_toml)
    return load_study(path)


def direct_run(case):
    """The oracle: the case simulated here with fmpy, without the sweep."""
    return simulate_fmu(str(FMU), start_time=0.0, stop_time=case.stop_time, output_interval=1e-3,
                        start_values=case.params, output=[BODY_A, FRONT_R, "probe[1].w", "train.x_front"])


def fine_time_above(t, x, threshold, refine=1000):
    """Time above the threshold by the midpoint rule on a grid `refine` times finer than the samples
    (x linear between them), another route than the metric's own. Each crossing of the threshold
    costs at most half a fine interval: returns the value and that bound."""
    fine_t = np.linspace(t[0], t[-1], (len(t) - 1) * refine + 1)
    dt = fine_t[1] - fine_t[0]
    above = np.interp(fine_t[:-1] + dt / 2, t, x) > threshold
    crossings = np.count_nonzero(np.diff((x > threshold).astype(int)))
    return np.sum(above) * dt, (crossings + 1) * dt / 2


def test_cluster_equals_serial_runs(client, tmp_path):
    study = write_study(tmp_path, GRID)
    assert len(study.cases) == 8
    table = run_study(study, tmp_path / "runs.parquet", client=client, timeseries_dir=tmp_path / "ts",
                      progress=False)
    assert list(table["case"]) == [c.name for c in study.cases]
    assert (table["status"] == "ok").all(), table["error"].tolist()
    assert table.equals(pd.read_parquet(tmp_path / "runs.parquet"))
    for case, row in zip(study.cases, table.to_dict("records")):
        r = direct_run(case)
        a, t = r[BODY_A], r["time"]
        assert row["speed"] == case.params["speed"] and row["kH"] == case.params["kH"]
        assert row["stop_time"] == 30.0 / case.params["speed"] + 0.2
        assert row[f"peak({BODY_A})"] == np.max(np.abs(a))
        assert row[f"rms({BODY_A})"] == np.sqrt(np.mean(a ** 2))
        assert row[f"min({FRONT_R})"] == np.min(r[FRONT_R])
        mid = (r["train.x_front"] >= 12.0) & (r["train.x_front"] <= 18.0)
        assert mid.sum() > 10 and row[f"min({FRONT_R}; train.x_front in [12, 18])"] == np.min(r[FRONT_R][mid])
        above, bound = fine_time_above(t, np.abs(a), 0.01)
        assert above > 0.05 and row[f"time_above(|{BODY_A}|, 0.01)"] == pytest.approx(above, abs=bound)
        series = np.loadtxt(tmp_path / "ts" / f"{case.name}.csv", delimiter=",", skiprows=1)
        np.testing.assert_allclose(series[:, 0], t, rtol=1e-9)
        np.testing.assert_allclose(series[:, 1], r["probe[1].w"], rtol=1e-8, atol=1e-15)
    # The contact law and kH matter: the runs are not copies of each other.
    assert table[f"peak({BODY_A})"].nunique() >= 6


def test_failing_case_is_recorded_and_the_others_run(client, tmp_path):
    study = write_study(tmp_path, """
[grid]
speed = [40.0]

[[cases]]
name = "hertz"
contact = 1

[[cases]]
name = "bad_kH"
contact = 1
kH = -1.0

[[cases]]
name = "rigid"
contact = 2
""")
    table = run_study(study, tmp_path / "runs.parquet", client=client, progress=False).set_index("case")
    failed = table.loc["bad_kH_speed=40"]
    assert failed["status"] == "failed"
    assert "invalid kH = -1" in failed["error"] and "fmi2ExitInitializationMode" in failed["error"]
    assert math.isnan(failed[f"peak({BODY_A})"])
    for case in study.cases:
        if case.params.get("kH", 1.0) > 0:
            row = table.loc[case.name]
            assert row["status"] == "ok" and row["error"] == ""
            assert row[f"peak({BODY_A})"] == np.max(np.abs(direct_run(case)[BODY_A]))


def test_interrupted_study_resumes_with_the_missing_cases(client, tmp_path):
    study = write_study(tmp_path, GRID.replace("[40.0, 80.0]", "[40.0]"))   # 4 cases
    path = tmp_path / "runs.parquet"
    ran = []

    def interrupt_after_two(outcome, done, total):
        ran.append(outcome.case.name)
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, path, client=client, on_outcome=interrupt_after_two, progress=False)
    first = pd.read_parquet(path)          # a valid table holding exactly the runs that finished
    assert sorted(first["case"]) == sorted(ran) and len(ran) == 2

    rerun = []
    table = run_study(study, path, client=client, progress=False,
                      on_outcome=lambda outcome, done, total: rerun.append(outcome.case.name))
    assert sorted(rerun) == sorted(set(c.name for c in study.cases) - set(ran))
    assert list(table["case"]) == [c.name for c in study.cases]
    assert (table["status"] == "ok").all()
    kept = table.set_index("case").loc[first["case"], "wall_s"]
    assert list(kept) == list(first["wall_s"])     # the done runs were not run again

    nothing = []
    run_study(study, path, client=client, progress=False, on_outcome=lambda *a: nothing.append(a))
    assert nothing == []
    # Reproducible: the resumed table is the table of one uninterrupted run, wall times aside.
    fresh = run_study(study, tmp_path / "fresh.parquet", client=client, progress=False)
    pd.testing.assert_frame_equal(table.drop(columns="wall_s"), fresh.drop(columns="wall_s"))


def test_metrics_against_hand_answers():
    # Triangle wave 0 -> 1 -> 0 with period 1 s over 3 s: linear between samples, so the linearly
    # interpolated time above 0.75 is exact: 2 * 0.25 * 0.5 s per period.
    t = np.linspace(0.0, 3.0, 61)
    tri = 1.0 - np.abs(2.0 * (t % 1.0) - 1.0)
    assert evaluate("time_above", t, tri, threshold=0.75) == pytest.approx(0.75, abs=1e-12)
    assert evaluate("time_above", t, tri, threshold=1.5) == 0.0
    assert evaluate("time_above", t, tri, threshold=-1.0) == pytest.approx(3.0, abs=1e-12)
    # A sine of amplitude 2 sampled over whole periods (end excluded): RMS = 2 / sqrt(2).
    ts = np.arange(400) / 100.0
    sine = 2.0 * np.sin(2 * np.pi * ts)
    assert evaluate("rms", ts, sine) == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert evaluate("peak", ts, -3.0 + 0 * ts) == 3.0
    assert evaluate("peak", ts, sine) == pytest.approx(2.0, rel=1e-12)
    assert evaluate("min", ts, sine) == pytest.approx(-2.0, rel=1e-12)
    assert evaluate("time_above", ts, sine, threshold=1.0, absolute=True) == pytest.approx(4 * 2 / 3, abs=0.01)
    contact = np.array([True, True, True, False, True])
    assert evaluate("liftoff", np.arange(5) * 0.5, contact) == 1.5
    assert math.isnan(evaluate("liftoff", np.arange(5) * 0.5, np.ones(5, bool)))


def test_study_file_errors_name_the_problem(tmp_path):
    with pytest.raises(StudyError, match="`spead` is not a parameter"):
        write_study(tmp_path, "[grid]\nspead = [30.0]\n")
    with pytest.raises(StudyError, match="two cases are named"):
        write_study(tmp_path, '[[cases]]\nname = "a"\n[[cases]]\nname = "a"\n')
    with pytest.raises(StudyError, match="time_above' needs `threshold`"):
        write_study(tmp_path, '[[metrics]]\noutput = "probe[1].a"\nkind = "time_above"\n')


def test_committed_paper_study_is_what_the_command_writes(tmp_path):
    # Same layout as the repository (studies/ next to target/), so the relative FMU path matches.
    (tmp_path / "target" / "fmu").mkdir(parents=True)
    os.symlink(FMU, tmp_path / "target" / "fmu" / "TrainTrack.fmu")
    written = tmp_path / "studies" / "paper.toml"
    written.parent.mkdir()
    subprocess.run([sys.executable, str(ROOT / "study" / "paper_study.py"), "--fmu",
                    str(tmp_path / "target" / "fmu" / "TrainTrack.fmu"), "--write-study", str(written)],
                   check=True, capture_output=True)
    committed = ROOT / "studies" / "paper.toml"
    assert written.read_text() == committed.read_text(), \
        "studies/paper.toml is stale: run study/paper_study.py --fmu target/fmu/TrainTrack.fmu " \
        "--write-study studies/paper.toml"
    study = load_study(committed)
    assert len(study.cases) == 32
    v90 = next(c for c in study.cases if c.name == "v90_rigid_e200")
    assert v90.params["contact"] == 2 and v90.params["vehicles"] == 8
    assert v90.stop_time == pytest.approx((100.0 + 8 * 25.0) / 90.0 + 1.0, rel=1e-15)
    # A section-end run records its own outputs at every step of its own dt.
    kink = next(c for c in study.cases if c.name.startswith("kink_v90") and c.params["solver.dt"] == 5e-5)
    assert kink.output_interval == 5e-5 and "vehicle[1].wheelset[4].P" in kink.outputs


def test_sensitivity_example_is_a_valid_study():
    study = load_study(ROOT / "studies" / "sensitivity.toml")
    check_study(study)        # outputs and plot columns exist
    assert len(study.cases) == 7 * 5
    rigid = [c for c in study.cases if c.params["contact"] == 2]
    assert len(rigid) == 7 and all("kH" not in c.params for c in rigid)
    slowest = next(c for c in study.cases if c.name == "rigid_speed=30")
    assert slowest.stop_time == 150.0 / 30.0 + 1.0
