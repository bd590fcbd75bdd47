"""The lift-off study (study/liftoff.py): the onset extraction and the bisection against synthetic
signals whose onset is known by construction; the quick run's table and figures; and the physics
on real runs: the two-way spring's tension grows with speed over a short dip once the wheel can
no longer follow it, a one-way wheel never pulls on the rail, and the one-way law is the two-way
law wherever the two-way spring stays in compression."""

import math
import os
import pathlib
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "study"))

import liftoff as lo  # noqa: E402
import onsets as on  # noqa: E402
from model import Model  # noqa: E402

FMU = pathlib.Path(os.environ.get("TRAINTRACK_FMU", ROOT / "target" / "fmu" / "TrainTrack.fmu"))
SCRIPT = ROOT / "study" / "liftoff.py"
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
NONFINITE = re.compile(r"\b(nan|inf|infinity)\b", re.IGNORECASE)
# what dip_case needs of the model: the axle offsets (model.md section 3) and the start position
LAYOUT = Model({"vehicle.length": 25.0, "vehicle.a": 8.75, "vehicle.b": 1.25, "train.x0": 0.0})


# ---- onset extraction on synthetic data ----------------------------------------------------------

def test_first_bracket_is_the_lowest_of_several_tension_windows():
    speeds = [10, 20, 30, 40, 50]
    min_R = [50, -10, 5, -20, -30]          # in tension at 20, back in compression at 30, again from 40
    b = on.first_bracket(speeds, [y < 0 for y in min_R], min_R)
    assert (b.lo, b.hi, b.y_lo, b.y_hi) == (10, 20, 50, -10)
    assert on.ranges(speeds, [y < 0 for y in min_R]) == [(20, 20), (40, 50)]
    assert on.ranges_text([(20, 20), (40, 50)]) == "20, 40-50"


def test_onset_outside_the_grid_is_reported_as_below_or_above():
    assert on.first_bracket([10, 20], [True, True]) == on.Onset(on.BELOW, 10)
    assert on.first_bracket([10, 20], [False, False]) == on.Onset(on.ABOVE, 20)
    assert on.Onset(on.BELOW, 10).text() == "<= 10 m/s"
    assert on.Onset(on.ABOVE, 120).text() == "> 120 m/s"


def test_zero_crossing_of_a_linear_signal_is_exact():
    # min R = 100 kN - 4 kN per m/s above 10 m/s: zero at 35 m/s
    b = on.Bracket(30.0, 40.0, 100e3 - 4e3 * 20, 100e3 - 4e3 * 30)
    assert on.zero_crossing(b) == pytest.approx(35.0, abs=1e-12)


class FakeRunner:
    """Stands in for the FMU: min R and time off of every requested run from known functions."""

    def __init__(self, min_R, time_off):
        self.min_R, self.time_off, self.speeds = min_R, time_off, []

    def run(self, stage, cases):
        rows = [{"case": c.name, "law": lo.LAW_OF_CODE[c.params["contact"]], "speed": c.params["speed"],
                 "rail.dip.length": c.params["rail.dip.length"], "min R": self.min_R(c.params["speed"]),
                 "time off": self.time_off(c.params["speed"])} for c in cases]
        self.speeds += [r["speed"] for r in rows]
        table = pd.DataFrame(rows)
        table["off"] = table["time off"] > 0
        return table


def test_bisection_and_interpolation_find_a_known_onset():
    """A curved min R with its zero at 37.3 m/s and a flight time starting at 61.7 m/s, on a
    10 m/s grid, three rounds: the two-way estimate lands within 0.05 m/s of 37.3 (linear
    interpolation over a 1.25 m/s bracket of this parabola), the lift-off midpoint within half the
    final bracket (0.625 m/s) of 61.7."""
    root, lift = 37.3, 61.7
    runner = FakeRunner(min_R=lambda v: 1e3 * (root ** 2 - v ** 2) / 10, time_off=lambda v: max(0.0, v - lift) * 1e-3)
    cfg = lo.Config("synthetic", dip_lengths=(1.0,), speeds=tuple(float(v) for v in range(10, 121, 10)),
                    refine_rounds=3, flat_speeds=(), figure_run=(1.0, 50.0))
    grid = runner.run("grid", [lo.dip_case(cfg, LAYOUT, law, 1.0, v) for law in lo.LAWS for v in cfg.speeds])
    final, _ = lo.refine(runner, cfg, LAYOUT, lo.first_brackets(cfg, grid))
    onsets = lo.find_onsets(final)
    tension, liftoff = onsets[("two-way", 1.0)], onsets[("one-way", 1.0)]
    assert tension.status == on.FOUND and abs(tension.speed - root) < 0.05
    assert tension.bracket.width == pytest.approx(1.25)
    assert liftoff.bracket.lo < lift < liftoff.bracket.hi and abs(liftoff.speed - lift) <= 0.625
    # the rounds ran the midpoints: 35, then 37.5, then 36.25 for the tension onset
    assert [v for v in runner.speeds[len(grid):] if v < 50] == [35.0, 37.5, 36.25]


def test_stop_time_lets_the_last_axle_clear_the_dip():
    cfg = lo.FULL
    case = lo.dip_case(cfg, LAYOUT, "two-way", 2.0, 40.0)
    # front at 40 + 2 + 22.5 (last axle) + 5 m at 40 m/s, from x0 = 0
    assert case.stop_time == pytest.approx((40.0 + 2.0 + 22.5 + 5.0) / 40.0)
    assert case.params["contact"] == 1 and case.params["rail.dip.depth"] == 0.002
