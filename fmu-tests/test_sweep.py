"""traintrack_sweep: studies on a Dask LocalCluster against the same runs done directly with fmpy,
failing runs, resume after an interruption, the metrics against hand answers, the committed
example study against the command that writes it; broken study files against the command's exit
status and messages; plot labels and file names."""

import dataclasses
import math
import os
import pathlib
import socket
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu

from traintrack_sweep import Case, StudyError, dask_client, draw_plots, load_study, run_study
from traintrack_sweep import plots as sweep_plots
from traintrack_sweep.metrics import evaluate
from traintrack_sweep.study import check_study, plot_file_name
from traintrack_sweep.variables import IGNORED, variables

ROOT = pathlib.Path(__file__).resolve().parent.parent

BODY_A, FRONT_R = "vehicle[1].body.a", "vehicle[1].wheelset[1].R"

# One vehicle on a 20 m track of 20 elements: a run takes about 0.1 s.
STUDY = f"""
fmu = "@FMU@"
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
    with dask_client(workers=2) as c:       # the command's LocalCluster: 2 processes, no dashboard
        yield c


@pytest.fixture
def study_file(fmu_path, tmp_path):
    """study_file(toml) -> the path of STUDY + toml (the FMU under test) in tmp_path."""
    def write(cases_toml, name="study.toml"):
        path = tmp_path / name
        path.write_text(STUDY.replace("@FMU@", fmu_path) + cases_toml)
        return path
    return write


@pytest.fixture
def write_study(study_file):
    return lambda cases_toml: load_study(study_file(cases_toml))


def direct_run(fmu_path, case):
    """The oracle: the case simulated here with fmpy, without the sweep."""
    return simulate_fmu(fmu_path, start_time=0.0, stop_time=case.stop_time, output_interval=1e-3,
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


def test_cluster_equals_serial_runs(client, tmp_path, write_study, fmu_path):
    study = write_study(GRID)
    assert len(study.cases) == 8
    table = run_study(study, tmp_path / "runs.parquet", client=client, timeseries_dir=tmp_path / "ts",
                      progress=False)
    assert list(table["case"]) == [c.name for c in study.cases]
    assert (table["status"] == "ok").all(), table["error"].tolist()
    assert table.equals(pd.read_parquet(tmp_path / "runs.parquet"))
    for case, row in zip(study.cases, table.to_dict("records")):
        r = direct_run(fmu_path, case)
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


def test_failing_case_is_recorded_and_the_others_run(client, tmp_path, write_study, fmu_path):
    # vehicle.b = 9 m lies within its declared range but not below vehicle.a = 8.75 m: the
    # relational check is the model's own, so the run fails (the table records why).
    study = write_study("""
[grid]
speed = [40.0]

[[cases]]
name = "hertz"
contact = 1

[[cases]]
name = "bad_b"
contact = 1
"vehicle.b" = 9.0

[[cases]]
name = "rigid"
contact = 2
""")
    table = run_study(study, tmp_path / "runs.parquet", client=client, progress=False).set_index("case")
    failed = table.loc["bad_b_speed=40"]
    assert failed["status"] == "failed"
    assert "invalid vehicle.b = 9" in failed["error"] and "fmi2ExitInitializationMode" in failed["error"]
    assert math.isnan(failed[f"peak({BODY_A})"])
    for case in study.cases:
        if "vehicle.b" not in case.params:
            row = table.loc[case.name]
            assert row["status"] == "ok" and row["error"] == ""
            assert row[f"peak({BODY_A})"] == np.max(np.abs(direct_run(fmu_path, case)[BODY_A]))


def test_interrupted_study_resumes_with_the_missing_cases(client, tmp_path, write_study):
    study = write_study(GRID.replace("[40.0, 80.0]", "[40.0]"))   # 4 cases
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


def test_study_file_errors_name_the_problem(write_study):
    with pytest.raises(StudyError, match="`spead` is not a parameter"):
        write_study("[grid]\nspead = [30.0]\n")
    with pytest.raises(StudyError, match="two cases are named"):
        write_study('[[cases]]\nname = "a"\n[[cases]]\nname = "a"\n')
    with pytest.raises(StudyError, match="time_above' needs `threshold`"):
        write_study('[[metrics]]\noutput = "probe[1].a"\nkind = "time_above"\n')


def test_committed_paper_study_is_what_the_command_writes(tmp_path, fmu_path):
    # Same layout as the repository (study/cases/ next to target/), so the relative FMU path matches.
    (tmp_path / "target" / "fmu").mkdir(parents=True)
    os.symlink(fmu_path, tmp_path / "target" / "fmu" / "TrainTrack.fmu")
    written = tmp_path / "study" / "cases" / "paper.toml"
    written.parent.mkdir(parents=True)
    subprocess.run([sys.executable, "-m", "study.paper.run", "--fmu",
                    str(tmp_path / "target" / "fmu" / "TrainTrack.fmu"), "--write-study", str(written)],
                   check=True, capture_output=True)
    committed = ROOT / "study" / "cases" / "paper.toml"
    assert written.read_text() == committed.read_text(), \
        "study/cases/paper.toml is stale: run python -m study.paper.run --fmu target/fmu/TrainTrack.fmu " \
        "--write-study study/cases/paper.toml"
    study = load_study(committed, fmu=fmu_path)
    assert len(study.cases) == 32
    v90 = next(c for c in study.cases if c.name == "v90_rigid_e200")
    assert v90.params["contact"] == 2 and v90.params["vehicles"] == 8
    assert v90.stop_time == pytest.approx((100.0 + 8 * 25.0) / 90.0 + 1.0, rel=1e-15)
    # A section-end run records its own outputs at every step of its own dt.
    kink = next(c for c in study.cases if c.name.startswith("kink_v90") and c.params["solver.dt"] == 5e-5)
    assert kink.output_interval == 5e-5 and "vehicle[1].wheelset[4].P" in kink.outputs


def test_sensitivity_example_is_a_valid_study(fmu_path):
    study = load_study(ROOT / "study" / "cases" / "sensitivity.toml", fmu=fmu_path)
    check_study(study)        # outputs and plot columns exist
    assert len(study.cases) == 7 * 5
    rigid = [c for c in study.cases if c.params["contact"] == 2]
    assert len(rigid) == 7 and all("kH" not in c.params for c in rigid)
    slowest = next(c for c in study.cases if c.name == "rigid_speed=30")
    assert slowest.stop_time == 150.0 / 30.0 + 1.0


# Zhai, Wang and Lin (2004) per rail seat (one rail, half a sleeper), as docs/track.md quotes them.
ZHAI_2004_PER_RAIL_SEAT = {"track.sleeper.m": 125.5, "track.pad.k": 6.5e7, "track.pad.c": 7.5e4,
                           "track.ballast.m": 531.4, "track.ballast.k": 1.3775e8, "track.ballast.c": 5.88e4,
                           "track.subgrade.k": 7.75e7, "track.subgrade.c": 3.115e4,
                           "track.ballast.shear.k": 7.84e7, "track.ballast.shear.c": 8.0e4}


def test_the_zhai_2004_example_is_the_published_set_doubled_for_both_rails(fmu_path):
    """model.md 2b: the FMU's track is both rails on whole sleepers, so every per-rail-seat value
    doubles; the rail is two UIC60 rails (E I and mass per length of one rail, doubled) and the
    section a whole number of 0.6 m bays."""
    study = load_study(ROOT / "study" / "cases" / "zhai2004.toml", fmu=fmu_path)
    check_study(study)
    zhai = [c for c in study.cases if c.name.startswith("zhai2004")]
    assert len(zhai) == 2 * 3 and len(study.cases) == 4 * 3
    for case in zhai:
        p = case.params
        for name, per_seat in ZHAI_2004_PER_RAIL_SEAT.items():
            assert p[name] == pytest.approx(2 * per_seat, rel=1e-9), name
        assert p["track.EI"] == pytest.approx(2 * 2.059e11 * 3.217e-5, rel=1e-4)
        assert p["track.m"] == pytest.approx(2 * 60.64, rel=1e-9)
        assert p["track.support"] == 3 and p["track.sleeper.spacing"] == 0.6
        bays = p["track.length"] / p["track.sleeper.spacing"]
        assert abs(bays - round(bays)) < 1e-9
    defaults = [c for c in study.cases if c.name.startswith("project_defaults")]
    assert all(not set(ZHAI_2004_PER_RAIL_SEAT) & set(c.params) for c in defaults)



# ---- the command on broken study files ---------------------------------------------------------

def sweep(study, *args, cwd=None):
    """python -m traintrack_sweep STUDY --out <next to it>/out --workers 1 --no-progress ARGS."""
    out = pathlib.Path(study).parent / "out"
    return subprocess.run([sys.executable, "-m", "traintrack_sweep", str(study), "--out", str(out),
                           "--workers", "1", "--no-progress", *args],
                          capture_output=True, text=True, timeout=300, cwd=cwd)


TWO_CASES = """
[[cases]]
name = "hertz"
contact = 1
speed = 40.0

[[cases]]
name = "rigid"
contact = 2
speed = 40.0
"""

# (TOML appended to STUDY, what the message must name besides the file): every one is refused
# before anything runs, with exit status 2.
INVALID = [
    ('[[cases]]\ncontact = 7\n', ["[[cases]] 1", "contact = 7", "out of range",
                                  "1..4 (1 two-way Hertz, 2 rigid, 3 one-way Hertz, 4 nonlinear Hertz)"]),
    ('[grid]\nspeed = [40.0]\n[[cases]]\nname = "long"\nvehicles = 40\n',
     ['[[cases]] 1 (name = \'long\')', "vehicles = 40", "an integer in 0..16"]),
    ('[grid]\nkH = [1.4e8, -1.0]\n', ["[grid]", "kH = -1", "a number in [100000, 1e+12] N/m"]),
    ('[grid]\nkH = [0.0]\n', ["[grid]", "kH = 0 is out of range", "[100000, 1e+12] N/m"]),
    ('[[cases]]\n"solver.dt" = 0.5\n', ["solver.dt = 0.5", "a number in (0, 0.1] s"]),
    ('[[cases]]\n"rail.psd.lambda_min" = 900.0\n', ["rail.psd.lambda_min = 900", "[0.1, 800] m"]),
    ('[[cases]]\n"rail.dip.depth" = -0.2\n', ["rail.dip.depth = -0.2", "[-0.1, 0.1] m"]),
    ('[[cases]]\nspeed = nan\n', ["speed = nan is not a number", "a number in [0, 250] m/s"]),
    ('[[cases]]\n"train.x0" = inf\n', ["train.x0 = inf", "a number in [-1e+08, 1e+08] m"]),
    ('[[cases]]\nkH = "abc"\n', ["[[cases]] 1", 'kH = "abc" is a string, not a number', "without quotes"]),
    ('[[cases]]\nkH = "1.4e7"\n', ["[[cases]] 1", 'kH = "1.4e7" is a string, not a number']),
    ('[[cases]]\nvehicles = "2"\n', ['vehicles = "2" is a string, not a number', "0..16"]),
    ('[[cases]]\ncontact = 1.5\n', ["contact = 1.5 is not an integer"]),
    ('[[cases]]\nkH = true\n', ["kH = true is not a number"]),
    ('[[cases]]\nstop_time = "2"\n', ['[[cases]] 1 stop_time = "2": expected a number']),
    ('[[metrics]]\noutput = "probe[1].a"\nkind = "time_above"\nthreshold = "0.1"\n',
     ['[[metrics]] threshold = "0.1": expected a number']),
    ('[grid]\nspeed = [0.0]\n', ["case 'speed=0': speed = 0 m/s never covers [simulation] travel"]),
    ('[[cases]]\nkH = \n', ["not valid TOML"]),
]


@pytest.mark.parametrize("toml, expected", INVALID, ids=[t.strip().splitlines()[-1] for t, _ in INVALID])
def test_invalid_study_exits_2_naming_file_key_and_range(study_file, toml, expected):
    path = study_file(toml)
    proc = sweep(path)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.startswith(f"traintrack_sweep: {path}: "), proc.stderr
    for part in expected:
        assert part in proc.stderr, f"{part!r} not in {proc.stderr!r}"
    assert "Traceback" not in proc.stderr and len(proc.stderr.splitlines()) == 1, proc.stderr
    assert not (path.parent / "out").exists(), "nothing runs, nothing is written"


def test_the_sensitivity_example_with_bad_values_exits_2(tmp_path, fmu_path):
    # The examples of the issue: these gave 35 failed rows (exit status 0) before.
    text = (ROOT / "study" / "cases" / "sensitivity.toml").read_text()
    for old, new, key in [("contact = 2", "contact = 7", "contact = 7"),
                          ("vehicles = 2", "vehicles = 40", "vehicles = 40")]:
        path = tmp_path / f"{key.split()[0]}.toml"
        path.write_text(text.replace(old, new, 1))
        proc = sweep(path, "--fmu", fmu_path)
        assert proc.returncode == 2 and key in proc.stderr and str(path) in proc.stderr, proc.stderr


def test_values_set_through_the_api_are_checked_too(write_study):
    study = write_study(TWO_CASES)
    bad = dataclasses.replace(study, cases=[Case("mine", {"contact": 9}, 1.0)])
    with pytest.raises(StudyError, match=r"case 'mine': contact = 9 is out of range: expected an integer in 1\.\.4"):
        check_study(bad)


def test_every_real_parameter_has_a_declared_range(fmu_path):
    found = variables(fmu_path)
    reals = [v for v in found.values() if v.causality == "parameter" and v.type == "Real"]
    assert len(reals) >= 38
    for v in reals:
        assert v.min is not None and v.max is not None and v.min < v.max, v
        assert v.min <= float(v.start) <= v.max, v
    assert found["contact"].codes == {1: "two-way Hertz", 2: "rigid", 3: "one-way Hertz", 4: "nonlinear Hertz"}
    assert found["track.ends"].codes == {1: "simply supported", 2: "clamped"}
    assert found["vehicles"].codes == {}


def test_failed_runs_exit_1_and_an_all_failed_study_writes_no_plots(study_file):
    plot = '\n[[plots]]\nx = "speed"\ny = "peak(vehicle[1].body.a)"\ncurves = ["contact"]\n'
    # vehicle.b = 9 is within its declared range but not below vehicle.a = 8.75: the model refuses it.
    path = study_file(TWO_CASES.replace("speed = 40.0", 'speed = 40.0\n"vehicle.b" = 9.0') + plot)
    proc = sweep(path)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "traintrack_sweep: 2 of 2 runs failed" in proc.stderr
    assert "invalid vehicle.b = 9" in proc.stdout
    assert "0 plot(s)" in proc.stdout and "1 not drawn: no successful run to show" in proc.stdout
    assert not list((path.parent / "out").glob("plots/*.png"))
    assert "Warning" not in proc.stderr and "warn" not in proc.stderr.lower(), proc.stderr
    # One failed run of two: still exit status 1, and the plot of the good one is drawn.
    proc = sweep(study_file(TWO_CASES.replace('name = "rigid"', 'name = "rigid"\n"vehicle.b" = 9.0') + plot,
                            "half.toml"), "--fresh")
    assert proc.returncode == 1 and "traintrack_sweep: 1 of 2 runs failed" in proc.stderr, proc.stderr
    assert "1 plot(s)" in proc.stdout and "Warning" not in proc.stderr, proc.stdout + proc.stderr


def test_no_dashboard_unless_asked_and_resume_says_what_it_skipped(study_file):
    path = study_file(TWO_CASES)
    # Hold the dashboard's default port: a dashboard would move elsewhere and warn about it.
    with socket.socket() as held:
        try:
            held.bind(("127.0.0.1", 8787))
            held.listen()
        except OSError:
            pass                       # taken already: the same situation
        proc = sweep(path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    output = proc.stdout + proc.stderr
    assert "8787" not in output and "already in use" not in output and "Warning" not in output, output
    assert "Dask dashboard" not in output and "http://" not in output, output
    assert "resumed" not in proc.stdout
    again = sweep(path)
    assert again.returncode == 0
    assert "[sweep] resumed: 2 case(s) already in the table skipped, 0 to run" in again.stdout, again.stdout
    one_more = sweep(study_file(TWO_CASES + '\n[[cases]]\nname = "one-way"\ncontact = 3\nspeed = 40.0\n'))
    assert one_more.returncode == 0
    assert "[sweep] resumed: 2 case(s) already in the table skipped, 1 to run" in one_more.stdout
    asked = sweep(path, "--fresh", "--dashboard")
    assert asked.returncode == 0 and "[sweep] Dask dashboard: http://" in asked.stdout, asked.stdout + asked.stderr


def test_resume_counts_the_failed_rows_it_keeps(study_file):
    path = study_file(TWO_CASES.replace('name = "rigid"', 'name = "rigid"\n"vehicle.b" = 9.0'))
    assert sweep(path).returncode == 1
    again = sweep(path)
    assert again.returncode == 1
    assert ("resumed: 2 case(s) already in the table skipped, 1 of them failed runs (--retry-failed reruns "
            "those), 0 to run") in again.stdout, again.stdout


# ---- plots: names and units of the model description, file names ------------------------------

def test_plot_labels_name_the_codes_and_units_and_leave_out_what_a_law_ignores(write_study, monkeypatch, tmp_path):
    study = write_study(GRID + '\n[[plots]]\nx = "speed"\ny = "peak(vehicle[1].body.a)"\ncurves = ["contact", "kH"]\n'
                        '\n[[plots]]\nx = "kH"\ny = "time_above(|vehicle[1].body.a|, 0.01)"\ncurves = ["speed"]\n'
                        'where = { contact = 1 }\nlogx = true\n')
    column = "peak(vehicle[1].body.a)"
    rows = [{"case": c.name, **c.params, "stop_time": c.stop_time, column: 0.1 * c.params["speed"] / 40.0
             + (c.params["kH"] / 1e9 if c.params["contact"] == 1 else 0.0),
             "time_above(|vehicle[1].body.a|, 0.01)": c.params["kH"] / 1e8, "status": "ok"} for c in study.cases]
    figures = []
    monkeypatch.setattr(sweep_plots.plt, "close", figures.append)
    paths = draw_plots(study, pd.DataFrame(rows), tmp_path / "plots")
    assert [os.path.basename(p) for p in paths] == [
        "peak(vehicle[1].body.a)_vs_speed.png", "time_above(abs(vehicle[1].body.a),0.01)_vs_kH.png"]
    first, second = (f.axes[0] for f in figures)
    legend = [t.get_text() for t in first.get_legend().get_texts()]
    # The rigid runs at kH = 1.4e7 and 1.4e8 are the same runs: one curve, kH not named.
    assert legend == ["two-way Hertz contact, kH = 1.4e7 N/m", "two-way Hertz contact, kH = 1.4e8 N/m",
                      "rigid contact"]
    assert [len(line.get_xdata()) for line in first.get_lines()] == [2, 2, 2]
    assert first.get_xlabel() == "speed [m/s]" and first.get_ylabel() == "peak(vehicle[1].body.a) [m/s2]"
    # The title says what the plot holds fixed: its filter and the parameters every run shares.
    title = first.get_title().replace("\n", " ")
    assert title.startswith("peak(vehicle[1].body.a) against speed: probe[1].x = 5 m;"), title
    assert "track.elements = 20; track.length = 20 m; train.x0 = 5 m; vehicles = 1;" in title, title
    assert "contact" not in title and "kH" not in title, title
    assert second.get_title().replace("\n", " ").startswith(
        "time_above(|vehicle[1].body.a|, 0.01) against kH: two-way Hertz contact; probe[1].x = 5 m;")
    # The legend sits beside the axes (anchored right of them), never over the data.
    assert first.get_legend().get_bbox_to_anchor().x0 > first.get_window_extent().x1
    assert second.get_xlabel() == "kH [N/m]" and second.get_ylabel() == "time_above(|vehicle[1].body.a|, 0.01) [s]"
    assert [t.get_text() for t in second.get_legend().get_texts()] == ["speed = 40 m/s", "speed = 80 m/s"]
    # No successful run: no plot at all.
    assert draw_plots(study, pd.DataFrame(rows).assign(status="failed"), tmp_path / "none") == []
    assert not (tmp_path / "none").exists()


def test_ignored_names_exactly_the_parameters_a_contact_law_does_not_read(fmu_path):
    """IGNORED against the FMU: for every law of its code table, a tenfold kH or CH leaves every
    sample bit-identical exactly when IGNORED says the law does not read it (the static start
    already compresses a Hertz spring by Q / kH, so a parameter the law reads moves the wheel)."""
    found = variables(fmu_path)
    laws = {name: code for code, name in found["contact"].codes.items()}
    assert set(IGNORED["contact"]) == set(laws)
    outputs = ["vehicle[1].wheelset[1].z", "vehicle[1].wheelset[1].R", "probe[1].w"]

    def run(law, **changed):
        start = {"vehicles": 1, "track.length": 20.0, "track.elements": 20, "train.x0": 5.0, "speed": 40.0,
                 **{f"probe[{i}].x": 5.0 * i for i in (1, 2, 3)}, "contact": laws[law], **changed}
        r = simulate_fmu(fmu_path, start_values=start, stop_time=0.02, output_interval=1e-3, output=outputs)
        return np.array([r[name] for name in outputs])

    for law in laws:
        reference = run(law)
        for name in ("kH", "CH"):
            same = np.array_equal(run(law, **{name: 10.0 * float(found[name].start)}), reference)
            assert same == (name in IGNORED["contact"][law]), (law, name)


def test_plot_file_names_keep_the_column_names(write_study):
    study = write_study(GRID + '\n[[plots]]\nx = "speed"\ny = "min(vehicle[1].wheelset[1].R; train.x_front in [12, 18])"\n')
    assert plot_file_name(study.plots[0]) == "min(vehicle[1].wheelset[1].R_train.x_front_in_[12,18])_vs_speed.png"
    with pytest.raises(StudyError, match="would both be written to peak_vs_speed.png: give one of them a `name`"):
        write_study(GRID + '\n[[plots]]\nx = "speed"\ny = "peak(vehicle[1].body.a)"\nname = "peak_vs_speed"\n'
                    '\n[[plots]]\nx = "speed"\ny = "rms(vehicle[1].body.a)"\nname = "peak vs speed"\n')


def test_plot_axes_show_forces_in_kilo_or_mega_newton_and_small_displacements_in_mm(write_study, monkeypatch,
                                                                                    tmp_path):
    column = f"min({FRONT_R})"
    study = write_study(GRID + f'\n[[plots]]\nx = "speed"\ny = "{column}"\n')
    rows = [{"case": c.name, **c.params, "stop_time": c.stop_time, column: 1.2e5 + c.params["speed"],
             "status": "ok"} for c in study.cases]
    figures = []
    monkeypatch.setattr(sweep_plots.plt, "close", figures.append)
    draw_plots(study, pd.DataFrame(rows), tmp_path / "plots")
    ax = figures[0].axes[0]
    assert ax.get_ylabel() == f"{column} [kN]"
    assert sorted({float(y) for line in ax.get_lines() for y in line.get_ydata()}) == [120.04, 120.08]
    readable = sweep_plots._readable_unit
    assert readable("N", pd.Series([1.3e6, -2.0e5])) == (1e3, "kN")     # no bare 1e6 offset beside [N]
    assert readable("N", pd.Series([2.0e7])) == (1e6, "MN")
    assert readable("N", pd.Series([950.0, -20.0])) == (1.0, "N")
    assert readable("m", pd.Series([7.2e-4])) == (1e-3, "mm")
    assert readable("m", pd.Series([0.5])) == (1.0, "m")
    assert readable("m/s2", pd.Series([0.05])) == (1.0, "m/s2")
