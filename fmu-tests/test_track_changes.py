"""The track-changes study (study/track_changes/run.py, make run stage 5): its route files void and ramp
exactly the sleepers they mean (read by model.md 2e's rule, and through the FMU), its rail deflection
under the wheel (the nonlinear Hertz law inverted) against the FMU's own probe, and what it publishes."""

import os
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from test_study import WALL_TIME

from study.core.fmu import TWO_LAYER, Model
from study.core.parallel import simulate
from study.track_changes import run as tc

SPACING = 0.625


def value_at(rows, x, default):
    """model.md 2e: a sleeper at x takes the value of the last row with row x <= x, else the parameter."""
    found = [v for row_x, v in rows if row_x <= x]
    return found[-1] if found else default


@pytest.mark.parametrize("direction", [tc.ONTO, tc.OFF])
@pytest.mark.parametrize("ramp", [0.0, 5.0, 20.0])
def test_a_ramp_is_linear_in_the_stiffness_from_its_start_to_its_end(ramp, direction):
    """Each sleeper's stiffness read from the rows equals k0 (1 + (f - 1) u), u = (x - x_t) / L clipped
    to [0, 1] (1 - u off the stiff track), and a step (L = 0) changes at the first sleeper past x_t."""
    k0, f, x_t = 9.6e7, 4.0, 60.0
    rows = tc.ramp_rows(x_t, ramp, f, direction, k0, SPACING)
    for i in range(80, 150):
        x = tc.sleeper_x(i, SPACING)
        u = 1.0 if x >= x_t + ramp else max(0.0, (x - x_t) / ramp) if ramp else float(x >= x_t)
        stiff = u if direction == tc.ONTO else 1.0 - u
        assert value_at(rows, x, k0) == pytest.approx(k0 * (1 + (f - 1) * stiff), rel=1e-12), (i, x)


def run_columns(fmu_path, run):
    return tc.with_probes(simulate(fmu_path, run), run)


def test_a_void_route_voids_exactly_its_sleepers(fmu_path, tmp_path):
    """Two sleepers voided by a gap larger than any deflection: under the train the first voided one never
    bears (its layer force is 0 and its gap open at every step), its neighbours on both sides bear."""
    model = Model.load(fmu_path, None)
    cfg, p = tc.FULL.with_codes(model), model.start
    route = tc.write_route(str(tmp_path), "void", "gap", tc.void_rows(cfg.void_sleeper, 2, 5e-3, SPACING))
    run = tc.hanging_run(p, cfg, TWO_LAYER, 20.0, 2, route)
    c = run_columns(fmu_path, tc.FmuRun(run.params, cfg.hanging_lead / 20.0 + 0.05, run.interval, run.outputs))
    assert np.all(c["probe[2].sleeper.F"] == 0.0)
    assert np.all(c["probe[2].sleeper.gap"] > 2e-3)         # measured: at least 3.8 mm of the 5 mm
    for i in (1, 3):
        assert np.all(c[f"probe[{i}].sleeper.gap"] == 0.0)
        assert np.max(c[f"probe[{i}].sleeper.F"]) > 3e4, i     # about 60 kN with axle 1 over the void


def test_the_rail_under_the_wheel_is_the_probes_deflection_where_the_wheel_passes(fmu_path, tmp_path):
    """W = V - r + delta0 - (R / C_H)^(2/3) (model.md 4 inverted) against probe[i].w when axle 1 passes
    probe i, on a step onto a stiffer track: measured 8e-9 m on a deflection of 0.3-0.7 mm."""
    model = Model.load(fmu_path, None)
    cfg, p = tc.FULL.with_codes(model), model.start
    rows = tc.ramp_rows(cfg.transition_x, 0.0, 4.0, tc.ONTO, p["track.substructure.k"], SPACING)
    run = tc.transition_run(p, cfg, TWO_LAYER, 40.0, 0.0, tc.write_route(str(tmp_path), "step", "substructure.k", rows))
    c = run_columns(fmu_path, tc.FmuRun(run.params, 31.0 / 40.0, run.interval, run.outputs))
    assert 2e-4 < float(np.max(c["probe[1].w"])) < 2e-3
    assert tc.probe_check(c, p, tc.axle_load(p)) < 1e-7


def changes_block():
    text = (ROOT / "docs" / "results.md").read_text()
    return re.search(r"<!-- changes:begin -->(.*?)<!-- changes:end -->", text, re.S).group(1)


def test_the_published_report_and_block_carry_no_wall_time():
    for text in ((ROOT / "docs" / "track-changes-report.md").read_text(), changes_block()):
        assert len(text) > 500
        for line in text.splitlines():
            assert not WALL_TIME.search(line), line


def test_every_published_figure_exists_and_is_in_the_figure_table():
    report = (ROOT / "docs" / "track-changes-report.md").read_text()
    names = re.findall(r"\(figures/(changes_[^)]+\.png)\)", report)
    table = (ROOT / "docs" / "figures.md").read_text()
    assert len(names) == 4, names
    for name in names:
        assert (ROOT / "docs" / "figures" / name).is_file(), name
        assert f"| {name[:-4]} |" in table, name


def test_publish_puts_the_report_figures_and_block_in_place(tmp_path):
    """tools.publish changes: DIR/changes_*.png to docs/figures/, the report's image links made relative
    to docs/, the findings between the block's markers and nothing else of results.md touched."""
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "docs").mkdir()
    (out / "changes_a.png").write_bytes(b"\x89PNG a")
    (out / "other.png").write_bytes(b"\x89PNG b")
    (out / "track_changes.md").write_text("# report\n\n![a](changes_a.png)\n")
    (out / "track_changes_findings.md").write_text("- a finding\n")
    (tmp_path / "docs" / "results.md").write_text("before\n<!-- changes:begin -->\nold\n<!-- changes:end -->\nafter\n")
    subprocess.run([sys.executable, "-m", "tools.publish", "changes", "--out", str(out)], cwd=tmp_path, check=True,
                   capture_output=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert (tmp_path / "docs" / "results.md").read_text() == \
        "before\n<!-- changes:begin -->\n- a finding\n<!-- changes:end -->\nafter\n"
    assert (tmp_path / "docs" / "track-changes-report.md").read_text() == "# report\n\n![a](figures/changes_a.png)\n"
    assert sorted(p.name for p in (tmp_path / "docs" / "figures").iterdir()) == ["changes_a.png"]
