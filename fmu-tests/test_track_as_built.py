"""The track-as-built study (study/track_as_built/run.py, make run stage 3): its P2 predictions against
closed forms, the British Rail track's fit, the worker pool's determinism, and what it publishes."""

import math
import re

import numpy as np
import pytest
from conftest import ROOT
from test_study import WALL_TIME

from study.core.fmu import CONTINUOUS, TWO_LAYER, Model
from study.track_as_built import fe
from study.track_as_built import run as tab

M_W, M_T, K = 1780.0, 432.0, 1.8e8


def kink(angle, at, s):
    """r'' of one rounded kink where the rail's slope drops by `angle` (the joint's middle kink)."""
    def f(x):
        u = (x - at) / s + 0.5
        return np.where((u >= 0) & (u <= 1), -angle * 6 * u * (1 - u) / s, 0.0)
    return f


@pytest.mark.parametrize("speed", [20.0, 60.0])
def test_undamped_single_mass_peak_is_the_kink_impulse_closed_form(speed):
    """A kink of angle a gives the wheel and track mass the velocity M_w a v / (M_w + M_t); the
    contact force then swings to M_w w u, w = sqrt(K / (M_w + M_t)); Jenkins' undamped P2 - Q is
    the spring force K u / w, larger by (M_w + M_t) / M_w."""
    angle = 0.01
    w = math.sqrt(K / (M_W + M_T))
    u = M_W * angle * speed / (M_W + M_T)
    simulated = fe.single_mass_p2(K, M_T, 0.0, M_W, kink(angle, 50.0, 0.005), speed, 50.0, 2.0 * math.pi / w)
    assert simulated == pytest.approx(M_W * w * u, rel=2e-3)
    jenkins = fe.jenkins_p2(0.0, angle, speed, M_W, K, M_T, 0.0)
    assert jenkins == pytest.approx(K * u / w, rel=1e-12)


def test_the_british_rail_track_reaches_its_single_mass():
    # A 50 m section with the study's element length (0.5 m): the dense solves stay cheap, and the
    # joint 25 m from the ends (40 / beta) sits on what is an infinite beam to its static stiffness.
    md = {"track.length": 50.0, "track.elements": 100, "track.EI": 9.88e6, "track.m": 112.8, "track.mu": 2.1e-5,
          "track.k": 1.1e8, "track.c": 2.8667e5}
    target = (3.0e8, 490.0, 1.102e5)
    fitted, (k, m_t, c, f2) = fe.fit_continuous_track(md, 25.0, M_W, target)
    assert (k, m_t, c) == pytest.approx(target, rel=1e-6)
    # A beam on a Winkler layer has K = 8 EI beta^3 (infinite beam), beta = (k / 4 EI)^(1/4); the
    # cubic elements (beta h = 0.78) miss it by about 0.1 %.
    beta = (fitted["track.k"] / (4 * fitted["track.EI"])) ** 0.25
    assert 8 * fitted["track.EI"] * beta ** 3 == pytest.approx(target[0], rel=1.5e-2)
    assert f2 == pytest.approx(math.sqrt(k / (M_W + m_t)) / (2 * math.pi), rel=1e-9)


def test_the_pool_returns_the_same_results_for_one_and_two_workers(fmu_path):
    from study.track_as_built.run import Runner
    cfg = tab.FULL.with_codes(Model.load(fmu_path, None))
    flat = {"wheel.flat.length": 0.05, "train.x0": 30.0, "contact": cfg.law()}
    jobs = [(dict(flat, **{"vehicles": 1, "speed": v, "track.support": cfg.code("track.support", s)}), 0.05, 1e-4,
             ("vehicle[1].wheelset[1].R",))
            for s in (CONTINUOUS, TWO_LAYER) for v in (20.0, 40.0)]
    results = []
    for workers in (1, 2):
        runner = Runner(fmu_path, workers)
        results.append(runner.collect("test", runner.submit(jobs)))
        runner.pool.shutdown()
    for a, b in zip(*results):
        assert np.array_equal(a["vehicle[1].wheelset[1].R"], b["vehicle[1].wheelset[1].R"])
    assert not np.array_equal(results[0][0]["vehicle[1].wheelset[1].R"], results[0][2]["vehicle[1].wheelset[1].R"])


def asbuilt_block():
    text = (ROOT / "docs" / "results.md").read_text()
    return re.search(r"<!-- asbuilt:begin -->(.*?)<!-- asbuilt:end -->", text, re.S).group(1)


def test_the_published_report_and_block_carry_no_wall_time():
    for text in ((ROOT / "docs" / "track-as-built-report.md").read_text(), asbuilt_block()):
        assert len(text) > 500
        for line in text.splitlines():
            assert not WALL_TIME.search(line), line


def test_every_published_figure_exists_and_is_in_the_figure_table():
    names = re.findall(r"\(figures/(asbuilt_[^)]+\.png)\)", asbuilt_block())
    table = (ROOT / "docs" / "figures.md").read_text()
    assert len(names) == 3, names
    for name in names:
        assert (ROOT / "docs" / "figures" / name).is_file(), name
        assert f"| {name[:-4]} |" in table, name


def test_the_pinned_pinned_frequencies_are_model_md_s():
    """The report's pinned-pinned closed forms at model.md's stated points: 1.42 kHz Euler-Bernoulli
    at 0.6 m (2b), 1.07 kHz Timoshenko at 0.6 m (2f), 1.31 kHz Euler-Bernoulli at 0.625 m; the
    Timoshenko root is the smaller of the quadratic's, checked by putting it back in."""
    from study.track_as_built import report
    p = {"track.EI": 1.2831e7, "track.m": 121.0, "track.rail.kGA": 4.97e8, "track.rail.rhoI": 0.480}
    at = lambda spacing, t: report.pinned_pinned(dict(p, **{"track.sleeper.spacing": spacing}), t)   # noqa: E731
    assert at(0.6, False) == pytest.approx(1420.9, abs=0.1)
    assert at(0.625, False) == pytest.approx(1309.5, abs=0.1)
    assert at(0.6, True) == pytest.approx(1067.05, abs=0.1)
    w2, k2, m, ei, kga, rhoi = (2 * math.pi * at(0.6, True)) ** 2, (math.pi / 0.6) ** 2, 121.0, 1.2831e7, 4.97e8, 0.48
    residual = rhoi * m / kga * w2 ** 2 - (m + (rhoi + m * ei / kga) * k2) * w2 + ei * k2 ** 2
    assert abs(residual) < 1e-9 * ei * k2 ** 2


def test_the_report_compares_the_two_rails_on_every_support_and_speed():
    """Section 4 of the published report: a passing row per support and passing speed, a joint row per
    support and joint speed, each with both rails' values."""
    text = (ROOT / "docs" / "track-as-built-report.md").read_text()
    section = text.split("## 4. The Timoshenko rail", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ") and not line.startswith(("| support", "| ---"))]
    passing = [r for r in rows if r.count("|") == 6]
    joints = [r for r in rows if r.count("|") == 7]
    assert len(passing) == 3 * len(tab.FULL.passing_speeds), passing
    assert len(joints) == 3 * len(tab.FULL.joint_speeds), joints
    for r in passing:   # the ratio column is the ratio of the two RMS columns (printed to 1 N and 0.01)
        eb, t, ratio = (float(c) for c in r.strip("|").split("|")[2:5])
        assert (t - 0.5) / (eb + 0.5) - 0.005 <= ratio <= (t + 0.5) / (eb - 0.5) + 0.005, r
    assert "Timoshenko rail" in asbuilt_block()
