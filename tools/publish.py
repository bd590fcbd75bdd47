"""Keeps the generated blocks of docs/results.md and docs/performance.md in step with the commands
that make them (the README links to both and carries no generated block).

  python -m tools.publish findings --out DIR   figures of a `make run` to docs/figures/,
        DIR/report.md to docs/study-report.md, and DIR/findings.md into docs/results.md's block
        <!-- findings:begin --> ... <!-- findings:end -->
  python -m tools.publish liftoff --out DIR    the lift-off study's figures (DIR/liftoff_*.png)
        to docs/figures/, DIR/liftoff.md to docs/liftoff-report.md, and DIR/liftoff_findings.md into
        docs/results.md's <!-- liftoff:begin --> ... <!-- liftoff:end -->
  python -m tools.publish ride --out DIR       the ride study (study/ride/run.py): DIR/ride_wb_distance.png
        to docs/figures/, DIR/ride_findings.md into docs/results.md's <!-- ride:begin --> ... <!-- ride:end -->
  python -m tools.publish asbuilt --out DIR    the track-as-built study's figures (DIR/asbuilt_*.png)
        to docs/figures/, DIR/track_as_built.md to docs/track-as-built-report.md, and
        DIR/track_as_built_findings.md into docs/results.md's <!-- asbuilt:begin --> ... <!-- asbuilt:end -->
  python -m tools.publish daf --out DIR        the lift-off amplification study (study/liftoff/amplification.py):
        DIR/amplification.png to docs/figures/, DIR/amplification.md to docs/liftoff-amplification-report.md,
        DIR/amplification_findings.md into docs/results.md's <!-- daf:begin --> ... <!-- daf:end -->
  python -m tools.publish changes --out DIR    the track-changes study (study/track_changes/run.py): its
        figures (DIR/changes_*.png) to docs/figures/, DIR/track_changes.md to docs/track-changes-report.md,
        DIR/track_changes_findings.md into docs/results.md's <!-- changes:begin --> ... <!-- changes:end -->
  python -m tools.publish bench --table FILE   the table printed by `make bench` into
        docs/performance.md's <!-- bench:begin --> ... <!-- bench:end -->, and the targets judged
        on it into its <!-- targets:begin --> ... <!-- targets:end -->

Links and images inside the blocks are relative to docs/ (figures/..., study-report.md)."""
import argparse
import glob
import os
import platform
import re
import shutil
import time

RESULTS = "docs/results.md"          # the findings, liftoff, asbuilt, daf, ride and changes blocks
PERFORMANCE = "docs/performance.md"  # the bench block
FIGURES = "docs/figures"
FIGURES_FROM_DOCS = "figures"        # FIGURES as linked from a file in docs/
REPORT = "docs/study-report.md"
LIFTOFF_REPORT = "docs/liftoff-report.md"
ASBUILT_REPORT = "docs/track-as-built-report.md"
AMPLIFICATION_REPORT = "docs/liftoff-amplification-report.md"
CHANGES_REPORT = "docs/track-changes-report.md"


def replace_block(name, content, readme):
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    with open(readme) as f:
        text = f.read()
    if begin not in text or end not in text:
        raise SystemExit(f"publish: {readme} has no {begin} ... {end} block")
    block = f"{begin}\n{content.strip()}\n{end}"
    text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    with open(readme, "w") as f:
        f.write(text)


def copy_figures(out, pattern, key=None):
    """The study's PNGs in `out` matching `pattern`, copied to docs/figures/; their names, sorted."""
    os.makedirs(FIGURES, exist_ok=True)
    names = sorted((os.path.basename(p) for p in glob.glob(os.path.join(out, pattern))), key=key)
    for name in names:
        shutil.copyfile(os.path.join(out, name), os.path.join(FIGURES, name))
    return names


def publish_report(source, target, prefix):
    """A study's report to docs/, its image links (to PNGs named `prefix`...) made relative to docs/."""
    with open(source) as f:
        report = f.read()
    with open(target, "w") as f:                      # the reports sit beside docs/figures/
        f.write(re.sub(rf"\]\(({re.escape(prefix)}[^)/]*\.png)\)", rf"]({FIGURES_FROM_DOCS}/\1)", report))


def findings_with(path, names):
    """A block's text from `path`, with the images `names` below it (none: the text alone)."""
    with open(path) as f:
        text = f.read()
    if not names:
        return text
    images = "\n".join(f"![{n[:-4]}]({FIGURES_FROM_DOCS}/{n})" for n in names)
    return f"{text.strip()}\n\n{images}"


def findings(out):
    names = copy_figures(out, "fig*.png", key=lambda n: int(re.match(r"fig(\d+)", n).group(1)))
    publish_report(os.path.join(out, "report.md"), REPORT, "fig")
    replace_block("findings", findings_with(os.path.join(out, "findings.md"), names), RESULTS)
    print(f"[publish] {len(names)} figures to {FIGURES}, the report to {REPORT}, findings into {RESULTS}")


def liftoff(out):
    names = copy_figures(out, "liftoff_*.png")
    publish_report(os.path.join(out, "liftoff.md"), LIFTOFF_REPORT, "liftoff_")
    replace_block("liftoff", findings_with(os.path.join(out, "liftoff_findings.md"), []), RESULTS)
    print(f"[publish] {len(names)} figures to {FIGURES}, the table to {LIFTOFF_REPORT}, lift-off findings into {RESULTS}")


def asbuilt(out):
    names = copy_figures(out, "asbuilt_*.png")
    publish_report(os.path.join(out, "track_as_built.md"), ASBUILT_REPORT, "asbuilt_")
    replace_block("asbuilt", findings_with(os.path.join(out, "track_as_built_findings.md"), []), RESULTS)
    print(f"[publish] {len(names)} figures to {FIGURES}, the report to {ASBUILT_REPORT}, its findings into {RESULTS}")


def daf(out):
    names = copy_figures(out, "amplification.png")
    publish_report(os.path.join(out, "amplification.md"), AMPLIFICATION_REPORT, "amplification")
    replace_block("daf", findings_with(os.path.join(out, "amplification_findings.md"), names), RESULTS)
    print(f"[publish] the amplification table to {AMPLIFICATION_REPORT}, its findings into {RESULTS}")


def changes(out):
    names = copy_figures(out, "changes_*.png")
    publish_report(os.path.join(out, "track_changes.md"), CHANGES_REPORT, "changes_")
    replace_block("changes", findings_with(os.path.join(out, "track_changes_findings.md"), []), RESULTS)
    print(f"[publish] {len(names)} figures to {FIGURES}, the report to {CHANGES_REPORT}, its findings into {RESULTS}")


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or "unknown CPU"


# The performance targets of the issues, judged on the bench table's rows: (the start of the row's
# measurement, ">=" or "<=", the goal or None for the goal the row prints itself, where it comes from).
TARGETS = (
    ("fast vs reference solver, paper scenario, two-way Hertz", ">=", 20.0, "issue 5"),
    ("fast vs reference solver, paper scenario, rigid", ">=", 20.0, "issue 5"),
    ("fitted exponent in elements", "<=", 1.1, "issue 5"),
    ("fitted exponent in vehicles", "<=", 1.1, "issue 5"),
    ("full step vs floor", "<=", 2.0, "issue 5"),
    ("nonlinear Hertz vs two-way Hertz step", "<=", 1.5, "issue 11"),
    ("track.support = 2", "<=", None, "issue 16"),
    ("track.support = 3", "<=", None, "issue 16"),
    ("endless track: wall time per simulated second, 10 km vs 1 km", "<=", 1.05, "issue 17"),
    ("endless track: a window step vs a fixed-section step", "<=", 1.05, "issue 17"),
    ("endless track: simulated time / wall time, the default 8-car train in its", ">=", 5.0, "issue 17"),
    ("endless track: simulated time / wall time, the default 8-car train on three layers", ">=", 1.5, "issue 17"),
    ("varying against constant communication steps", "<=", 1.3, "issue 27"),
    ("track.rail = 2 vs 1 step, track.support = 1", "<=", None, "issue 25"),
    ("track.rail = 2 vs 1 step, track.support = 2", "<=", None, "issue 25"),
    ("track.rail = 2 vs 1 step, track.support = 3", "<=", None, "issue 25"),
    ("route: a route file equal to the parameters", "<=", 1.05, "issue 24"),
    ("route: 10 voided sleepers in the window", "<=", 1.3, "issue 24"),
    ("route: 10 km whose pad stiffness changes at every sleeper", "<=", 1.5, "issue 24"),
)


def bench_rows(table):
    """{measurement: value} of the table printed by `make bench` (its header rows left out)."""
    rows = {}
    for line in table:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 2 and cells[0] not in ("measurement", "---"):
            rows[cells[0]] = cells[1]
    return rows


def targets(rows):
    """The targets block: each target, the row's value and whether it is met, from the table."""
    lines = ["| target | from | measured | status |", "| --- | --- | --- | --- |"]
    for start, op, goal, source in TARGETS:
        found = [(m, v) for m, v in rows.items() if m.startswith(start)]
        if not found:
            stated = "its row's goal" if goal is None else f"{goal:g}"
            lines.append(f"| {start} {op} {stated} | {source} | not in this table | not measured |")
            continue
        measurement, value = found[0]
        measured = float(re.match(r"[-+0-9.e]+", value).group())
        if goal is None:     # the row states its own goal: "...; goal <= ... = 2.66x)"
            goal = float(re.search(r"goal <= [^=]*= ([0-9.]+)", value).group(1))
        met = measured >= goal if op == ">=" else measured <= goal
        status = "met" if met else "**not met**"
        lines.append(f"| {measurement} {op} {goal:g} | {source} | {value} | {status} |")
    return "\n".join(lines)


def bench(table):
    with open(table) as f:
        rows = [line.rstrip() for line in f if line.startswith("|")]
    header = (f"Measured by `make bench` on {time.strftime('%Y-%m-%d')}: {os.cpu_count()} cores, "
              f"{cpu_name()}. Every figure is a ratio or a rate from the same run.\n")
    replace_block("bench", header + "\n" + "\n".join(rows), PERFORMANCE)
    replace_block("targets", targets(bench_rows(rows)), PERFORMANCE)
    print(f"[publish] {len(rows)} table lines and {len(TARGETS)} targets into {PERFORMANCE}")


def ride(out):
    names = copy_figures(out, "ride_wb_distance.png")
    replace_block("ride", findings_with(os.path.join(out, "ride_findings.md"), names), RESULTS)
    print(f"[publish] the ride study's tables into {RESULTS}, its figure to {FIGURES}/{names[0]}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    sub.add_parser("findings").add_argument("--out", required=True)
    sub.add_parser("liftoff").add_argument("--out", required=True)
    sub.add_parser("asbuilt").add_argument("--out", required=True)
    sub.add_parser("daf").add_argument("--out", required=True)
    sub.add_parser("ride").add_argument("--out", required=True)
    sub.add_parser("changes").add_argument("--out", required=True)
    sub.add_parser("bench").add_argument("--table", required=True)
    a = p.parse_args()
    if a.what == "bench":
        bench(a.table)
    else:
        {"findings": findings, "liftoff": liftoff, "asbuilt": asbuilt, "daf": daf, "ride": ride,
         "changes": changes}[a.what](a.out)


if __name__ == "__main__":
    main()
