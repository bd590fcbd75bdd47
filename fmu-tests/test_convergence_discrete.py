"""The discrete track's convergence table (study/convergence/discrete.py): the quick run's cells
against independent runs of the published job, the refinement of the mesh and dt moving the flat's
peak by little, and the committed page holding every number with the published value of
docs/results.md's track-as-built table."""

import pathlib
import re

import numpy as np
import pytest
from fmpy import simulate_fmu

from study.convergence import discrete as cd
from study.core.fmu import TWO_LAYER, Model
from study.track_as_built import run as tab

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def quick(fmu_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("convergence") / "page.md"
    return cd.main(["--fmu", fmu_path, "--out", str(out), "--quick", "--jobs", "1"])[0], out.read_text()


def test_the_published_cell_is_the_published_run(quick, fmu_path):
    grid, _ = quick
    model = Model.load(fmu_path, None)
    params, stop, dt, outputs = cd.published_job(tab.FULL.with_codes(model), model.start, "flat", TWO_LAYER)
    r = simulate_fmu(fmu_path, start_values=dict(params, **{"solver.dt": dt}), stop_time=stop, output_interval=dt,
                     output=list(outputs))
    x, R = np.asarray(r["vehicle[1].wheelset[1].x"]), np.asarray(r["vehicle[1].wheelset[1].R"])
    lo, hi = tab.FULL.flat_window
    assert grid[(2, 1)] == pytest.approx(R[(x > lo) & (x < hi)].max(), rel=1e-12)


def test_refining_moves_the_flats_peak_by_little_and_less_each_time(quick):
    grid, page = quick
    # Measured: 580.1 kN published, 575.9 kN at 8 elements per bay and dt0/4 (-0.7 %); the mesh's
    # last step 0.35 %, dt's last step 0.03 %.
    finest = grid[(8, 4)]
    assert abs(grid[(2, 1)] - finest) < 0.02 * finest
    assert abs(grid[(8, 4)] - grid[(4, 4)]) < abs(grid[(4, 4)] - grid[(2, 4)])
    assert abs(grid[(8, 4)] - grid[(8, 2)]) < 0.002 * finest
    assert "support 2" in page and "| 8 |" in page


def test_the_committed_page_has_every_number_and_the_published_values():
    page = (ROOT / "docs" / "convergence-discrete.md").read_text()
    rows = re.findall(r"^\| (peak R|P2)[^|]*\| ([\d.]+) \| ([\d.]+) \| ([-+][\d.]+) % \|$", page, re.M)
    assert len(rows) == 4
    results = (ROOT / "docs" / "results.md").read_text()
    assert "584 kN per axle" in results and any(r[1] == "583.9" for r in rows)
    assert all(abs(float(r[3])) < 2.0 for r in rows)
    # sleeper passing (published at 8 per bay) and P1 are in the table too
    passing = re.findall(r"^\| P RMS, sleeper passing[^|]*support (\d)[^|]*\| (\d+) \| (\d+) \| ([-+][\d.]+) % \|$", page, re.M)
    p1 = re.findall(r"^\| P1, 10 mrad[^|]*\| ([\d.]+) \| ([\d.]+) \| ([-+][\d.]+) % \|$", page, re.M)
    assert len(passing) == 2 and len(p1) == 2


def test_the_published_sleeper_passing_is_the_convergence_tables_published_cell():
    # The track-as-built report's P RMS at 30 m/s on supports 2 and 3 is the page's published value
    # (8 elements per bay, dt0), to the N both print.
    page = (ROOT / "docs" / "convergence-discrete.md").read_text()
    report = (ROOT / "docs" / "track-as-built-report.md").read_text()
    assert "discrete tracks 8 elements per bay" in report and ": mesh effect | " in report
    for support, name in ((2, "two-layer"), (3, "three-layer")):
        published = re.search(rf"^\| P RMS, sleeper passing[^|]*support {support}[^|]*\| (\d+) \|", page, re.M)[1]
        assert re.search(rf"^\| {name} [^|]*\| 30 \| 48 \| {published} \|", report, re.M), (support, published)


def test_the_timoshenko_rails_numbers_are_in_the_table_at_the_reports_values():
    # The Timoshenko rail's P1, P2 (60 m/s) and sleeper passing (30 m/s) on supports 2 and 3, each at
    # its published mesh (2 elements per bay, each split into 4) and dt0: the track-as-built report's
    # section 4 values, to the unit both print (kN for the impacts, N for sleeper passing).
    page = (ROOT / "docs" / "convergence-discrete.md").read_text()
    report = (ROOT / "docs" / "track-as-built-report.md").read_text()
    report = report.split("## 4. The Timoshenko rail", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| Timoshenko rail: (P1|P2|P RMS)[^|]*support (\d)[^|]*\| ([\d.]+) \| ([\d.]+) \| "
                      r"([-+][\d.]+) % \|$", page, re.M)
    assert len(rows) == 6
    names = {"2": "two-layer", "3": "three-layer"}
    for kind, support, published, _, _ in rows:
        if kind == "P RMS":
            line = re.search(rf"^\| {names[support]} [^|]*\| 30 \| \d+ \| (\d+) \|", report, re.M)
            assert line and line[1] == published, (kind, support, published)
        else:
            line = re.search(rf"^\| {names[support]} [^|]*\| 60 \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|$", report, re.M)
            reported = float(line[2] if kind == "P1" else line[4])
            assert abs(float(published) - reported) <= 0.5 + 1e-9, (kind, support, published, reported)
