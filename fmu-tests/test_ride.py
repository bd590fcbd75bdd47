"""The ride study of `make run` (study/ride/run.py) in its --quick form (400 m, seed 1): its tables hold
passive and both skyhook runs with numbers that obey independent bounds, and the settling stretch it
skips is long enough (two runs that start at different points agree on the stretch it keeps)."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from study.ride import run as ride
from study.ride import wb

MODULE = "study.ride.run"
SKYHOOK = ROOT / "target" / "fmu" / "Skyhook.fmu"
# model.md section 3: Q = g (Mc/4 + Mt/2 + Mw) for the Shinkansen defaults
Q = 9.81 * (41750 / 4 + 3040 / 2 + 1780)


@pytest.fixture(scope="module")
def quick(fmu_path, tmp_path_factory):
    assert SKYHOOK.exists(), "run `make fmu` first"
    out = tmp_path_factory.mktemp("ride")
    proc = subprocess.run([sys.executable, "-m", MODULE, "--fmu", fmu_path, "--skyhook", str(SKYHOOK), "--out", str(out),
                           "--quick"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return out


def table_rows(text, title):
    """The numeric rows of the table that follows the line starting with `title`, as floats."""
    block = text.split(title, 1)[1].split("\n\n", 2)[1]
    return [[float(x) for x in line.strip("|").split("|")] for line in block.splitlines() if re.match(r"\| \d", line)]


def test_the_tables_hold_passive_and_both_skyhook_runs(quick):
    text = (quick / "ride.md").read_text()
    means, seeds = table_rows(text, "Mean over"), table_rows(text, "Per seed")
    assert [r[0] for r in means] == list(ride.C_SKY)
    assert [(r[0], r[1]) for r in seeds] == [(1, c) for c in ride.C_SKY]
    assert [r[1:] for r in seeds] == means           # one seed: the mean is that seed
    assert f"{Q / 1e3:.1f} kN" in text               # the Q of the ratios is model.md's
    # the static start (model.md 2d): every wheel carries Q at t = 0
    assert float(re.search(r"\|R/Q - 1\| at t = 0 is at most ([-+.e\d]+)", text).group(1)) < 1e-9
    assert (quick / "ride_wb_distance.png").stat().st_size > 20_000


def test_skyhook_lowers_the_body_velocity_and_the_weighted_acceleration(quick):
    rows = table_rows((quick / "ride.md").read_text(), "Mean over")
    v_ratio, wb_ratio = [r[5] for r in rows], [r[6] for r in rows]
    assert v_ratio[0] == wb_ratio[0] == 1.0
    assert v_ratio[2] < v_ratio[1] < 0.9, v_ratio
    assert wb_ratio[2] < wb_ratio[1] < 1.0, wb_ratio
    forces = [r[11] for r in rows]
    assert forces[0] == 0.0 and 0.0 < forces[1] < forces[2] < ride.F_MAX / 1e3


def test_the_weighted_rms_lies_below_the_raw_rms_and_within_the_weighting_bounds(quick):
    """By Parseval, Wb RMS / raw RMS lies between the smallest and the largest |Wb| over the
    signal's band; the body's bounce (about 1 Hz, |Wb| = 0.39) dominates this profile's response,
    so the ratio is below 1."""
    peak = float(wb.analog_gain(np.linspace(0.1, 400.0, 40001)).max())
    for r in table_rows((quick / "ride.md").read_text(), "Mean over"):
        assert r[2] < r[1]
        assert 0.3 < r[3] < 1.0 < peak < 1.06
        assert r[3] == pytest.approx(r[2] / r[1], abs=2e-3)


def test_the_comfort_tables_hold_the_centre_the_bogies_and_the_bending_body(quick):
    """The rigid body's Wb RMS at its centre is the mean table's; the bending table holds the
    rigid body (ratios 1) and each bending case; bending (phi(0) = 1, phi(+-a) = -0.51) raises
    the centre's Wb RMS far more than the bogies'. Measured at 10 Hz, 400 m: 1.93 at the centre,
    1.04 and 1.07 above the bogies."""
    text = (quick / "ride.md").read_text()
    means, places = table_rows(text, "Mean over"), table_rows(text, "Wb RMS at the rigid body's centre")
    assert [r[0] for r in places] == list(ride.C_SKY)
    assert [p[1] for p in places] == [m[2] for m in means]
    bending = table_rows(text, "Wb RMS with the car body bending")
    cases = [(f, c) for f in (0.0, *ride.QUICK_BENDING) for c in ride.QUICK_BENDING_C_SKY]
    assert [(r[0], r[1]) for r in bending] == cases
    assert bending[0][5:] == [1.0] * 6
    centre, bogies = bending[1][5], bending[1][6:8]
    assert centre > 1.5 and max(bogies) < 1.2 < centre, bending[1]


def test_the_wheel_load_ratios_are_ordered_around_one(quick):
    for r in table_rows((quick / "ride.md").read_text(), "Mean over"):
        lo, hi, low, high = r[7:11]
        assert 0.0 < low <= lo < 1.0 < hi <= high < 2.0, r


def test_the_skipped_stretch_is_long_enough(fmu_path, tmp_path):
    """A run whose train starts PRE m earlier has settled by the time it reaches the route stretch
    the study keeps. Measured (seed 1, passive, 400 m): on the kept stretch the two runs' body a,
    Wb-weighted a, v and R/Q - 1 of wheelsets 1 and 4 differ by 0.02-0.5 % of their RMS (v the
    most); on the first 0.5 s by 27-93 %, so the static start does need the skip."""
    pre, distance = 240.0, 400.0
    a, _, q = ride.closed_loop(fmu_path, str(SKYHOOK), 1, 0.0, distance, str(tmp_path))
    b, _, _ = ride.closed_loop(fmu_path, str(SKYHOOK), 1, 0.0, distance + pre, str(tmp_path), x0=-pre)
    b = b[int(round(pre / ride.SPEED / ride.STEP)):]
    assert np.abs(a[:, ride.X] - b[:, ride.X]).max() < 1e-9          # the same route positions
    t = np.arange(len(a)) * ride.STEP
    kept, start = t >= ride.SETTLE, t < 0.5
    for name, (x, y) in signals(a, b, q).items():
        assert relative(x, y, kept) < 0.02, name
        assert relative(x, y, start) > 0.2, name


def signals(a, b, q):
    r = ride.R0
    return {"body a": (a[:, ride.A], b[:, ride.A]),
            "Wb a": (wb.weight(a[:, ride.A], ride.FS), wb.weight(b[:, ride.A], ride.FS)),
            "body v": (a[:, ride.V], b[:, ride.V]),
            "R1/Q - 1": (a[:, r] / q - 1, b[:, r] / q - 1),
            "R4/Q - 1": (a[:, r + 3] / q - 1, b[:, r + 3] / q - 1)}


def relative(x, y, mask):
    return math.sqrt(np.mean((x[mask] - y[mask]) ** 2) / np.mean(y[mask] ** 2))


def test_the_committed_block_has_every_run_and_its_figure():
    """docs/results.md's ride block is the full study's (make run): every c_sky, every seed."""
    text = (ROOT / "docs" / "results.md").read_text()
    block = text.split("<!-- ride:begin -->")[1].split("<!-- ride:end -->")[0]
    assert [r[0] for r in table_rows(block, "Mean over")] == list(ride.C_SKY)
    assert [(r[0], r[1]) for r in table_rows(block, "Per seed")] == [(s, c) for s in ride.SEEDS for c in ride.C_SKY]
    assert f"over {ride.DISTANCE / 1e3:g} km" in block
    cases = [(f, c) for f in (0.0, *ride.BENDING) for c in ride.BENDING_C_SKY]
    assert [(r[0], r[1]) for r in table_rows(block, "Wb RMS with the car body bending")] == cases
    assert (ROOT / "docs" / "figures" / "ride_wb_distance.png").exists()
    assert "](figures/ride_wb_distance.png)" in block
