"""The targets block of docs/performance.md: judged on the bench table's rows, never typed by hand."""

import pathlib
import re

from tools import publish

ROOT = pathlib.Path(__file__).resolve().parents[1]

TABLE = """| measurement | value |
| --- | --- |
| fast vs reference solver, paper scenario, two-way Hertz | 19.9x (1 us vs 19.9 us per step) |
| fast vs reference solver, paper scenario, rigid | 20.0x (1 us vs 20 us per step) |
| full step vs floor (predictors) | 2.5x (5 us vs 2 us) |
| track.support = 2 (802 DOFs) vs the continuous step | 2.70x (27 us vs 10 us; goal <= DOF ratio x band ratio = 2.66x) |
| track.support = 3 (962 DOFs) vs the continuous step | 2.67x (41.31 us vs 15.50 us; goal <= DOF ratio x band ratio = 4.79x) |
| endless track: simulated time / wall time, the default 8-car train in its 255.5 m window, dt = 1e-4 | 5.0x |
""".splitlines()


def status(block, start):
    row = next(line for line in block.splitlines() if line.startswith(f"| {start}"))
    return row.rsplit("|", 2)[-2].strip()


def test_each_target_is_judged_on_its_row_with_the_goal_at_its_edge():
    block = publish.targets(publish.bench_rows(TABLE))
    assert status(block, "fast vs reference solver, paper scenario, two-way Hertz") == "**not met**"   # 19.9 < 20
    assert status(block, "fast vs reference solver, paper scenario, rigid") == "met"                   # 20 >= 20
    assert status(block, "full step vs floor") == "**not met**"
    # the discrete supports' goal is the one their row prints
    assert "<= 2.66 |" in block and status(block, "track.support = 2") == "**not met**"
    assert "<= 4.79 |" in block and status(block, "track.support = 3") == "met"
    assert status(block, "endless track: simulated time / wall time, the default 8-car train in") == "met"
    # a target whose row the table lacks says so, it is not judged met
    assert status(block, "fitted exponent in elements") == "not measured"


def test_the_committed_targets_are_those_of_the_committed_table():
    text = (ROOT / "docs" / "performance.md").read_text()
    table = re.search(r"<!-- bench:begin -->(.*?)<!-- bench:end -->", text, re.S).group(1)
    committed = re.search(r"<!-- targets:begin -->\n(.*?)\n<!-- targets:end -->", text, re.S).group(1)
    rows = [line for line in table.splitlines() if line.startswith("|")]
    assert committed == publish.targets(publish.bench_rows(rows))


def test_the_varying_steps_row_as_the_bench_prints_it_feeds_its_target():
    # benches/performance.rs, varying_steps(): the row's text up to the value (issue 27's goal 1.3)
    row = ("| varying against constant communication steps (uniform in 1-2 ms against 1.5 ms, paper scenario;"
           " goal <= 1.3x) | {} (0.180 s vs 0.139 s per simulated second) |")
    for value, expected in (("1.30x", "met"), ("1.31x", "**not met**")):
        block = publish.targets(publish.bench_rows(TABLE + [row.format(value)]))
        assert status(block, "varying against constant communication steps") == expected, value
        assert f"| issue 27 | {value} (0.180 s" in block
