"""A study: the FMU, the cases to run (start values and stop time each), what to record and which
metrics to compute. Read from and written to TOML (format: docs/sweep.md)."""

import hashlib
import itertools
import json
import math
import os
import tomllib
from dataclasses import dataclass, field

import tomli_w
from fmpy import read_model_description

from .metrics import KINDS

TOP_LEVEL_KEYS = {"fmu", "outputs", "timeseries", "simulation", "parameters", "grid", "cases",
                  "metrics", "plots"}
SIMULATION_KEYS = {"output_interval", "stop_time", "travel", "settle"}
# What a [[cases]] entry may set besides start values.
CASE_KEYS = {"name", "stop_time", "output_interval", "outputs"}
METRIC_KEYS = {"output", "kind", "threshold", "abs", "within", "name"}
WITHIN_KEYS = {"output", "min", "max"}
PLOT_KEYS = {"x", "y", "curves", "where", "logx", "logy", "name"}


class StudyError(ValueError):
    """The study description is inconsistent (unknown name, missing value, duplicate case)."""


@dataclass(frozen=True)
class Metric:
    output: str
    kind: str
    threshold: float = None
    absolute: bool = False
    within: tuple = None    # (output, lo, hi): only the samples from the first to the last with lo <= output <= hi
    name: str = ""

    @property
    def column(self):
        if self.name:
            return self.name
        args = [f"|{self.output}|" if self.absolute else self.output]
        if self.threshold is not None:
            args.append(f"{self.threshold:g}")
        window = f"; {self.within[0]} in [{self.within[1]:g}, {self.within[2]:g}]" if self.within else ""
        return f"{self.kind}({', '.join(args)}{window})"


@dataclass(frozen=True)
class Plot:
    x: str
    y: str
    curves: tuple = ()
    where: dict = field(default_factory=dict)
    logx: bool = False
    logy: bool = False
    name: str = ""


@dataclass(frozen=True)
class Case:
    name: str
    params: dict          # FMU start values by variable name
    stop_time: float
    output_interval: float = None   # None: the study's
    outputs: tuple = None           # None: the study's (the metrics' outputs are recorded anyway)


@dataclass
class Study:
    fmu: str              # path of the FMU file
    cases: list
    output_interval: float
    outputs: list = field(default_factory=list)    # recorded for the time series (metrics add theirs)
    metrics: list = field(default_factory=list)
    timeseries: bool = False
    plots: list = field(default_factory=list)

    @property
    def recorded(self):
        """Every output a run records: the declared ones, then those the metrics need, once each."""
        return self._with_metric_outputs(self.outputs)

    def recorded_for(self, case):
        """What this case records: its own outputs if it has them, and those the metrics need."""
        return self._with_metric_outputs(self.outputs if case.outputs is None else list(case.outputs))

    def interval_of(self, case):
        return self.output_interval if case.output_interval is None else case.output_interval

    def _with_metric_outputs(self, outputs):
        needed = [name for m in self.metrics for name in (m.output, *(m.within or ())[:1])]
        return list(dict.fromkeys(outputs + needed))


def fmu_digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def case_key(study, case, digest):
    """Identifies a run by everything that determines its row: a table row with this key is done."""
    spec = {"name": case.name, "params": case.params, "stop_time": case.stop_time,
            "output_interval": study.interval_of(case), "outputs": study.recorded_for(case),
            "metrics": [m.column for m in study.metrics], "fmu": digest}
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:20]


# ---- reading ------------------------------------------------------------------------------------

def load_study(path, fmu=None):
    """Reads a study file; relative paths in it are relative to the file. `fmu` overrides its FMU."""
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    base = os.path.dirname(os.path.abspath(path))
    study = study_from_dict(raw, base, fmu)
    check_study(study)
    return study


def study_from_dict(raw, base, fmu=None):
    _reject_unknown(raw, TOP_LEVEL_KEYS, "the study")
    fmu = fmu or os.path.join(base, _required(raw, "fmu", "the study"))
    if not os.path.isfile(fmu):
        raise StudyError(f"FMU not found: {fmu}")
    types = _parameter_types(read_model_description(fmu))
    sim = raw.get("simulation", {})
    _reject_unknown(sim, SIMULATION_KEYS, "[simulation]")
    return Study(fmu=fmu, cases=_expand_cases(raw, sim, types),
                 output_interval=float(_required(sim, "output_interval", "[simulation]")),
                 outputs=list(raw.get("outputs", [])),
                 metrics=[_metric(m) for m in raw.get("metrics", [])],
                 timeseries=bool(raw.get("timeseries", False)),
                 plots=[_plot(p) for p in raw.get("plots", [])])


def _required(table, key, where):
    if key not in table:
        raise StudyError(f"{where} needs `{key}`")
    return table[key]


def _reject_unknown(table, allowed, where):
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise StudyError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")


def _parameter_types(md):
    return {v.name: (v.type, v.start) for v in md.modelVariables if v.causality == "parameter"}


def _typed(name, value, types):
    """The start value as the FMU variable's type, so that table columns have one type each."""
    if name not in types:
        raise StudyError(f"`{name}` is not a parameter of the FMU")
    kind = types[name][0]
    if kind == "Real":
        return float(value)
    if kind == "Boolean":
        return bool(value)
    if isinstance(value, float) and not value.is_integer():
        raise StudyError(f"`{name}` is an {kind}: {value} is not an integer")
    return int(value)


def _expand_cases(raw, sim, types):
    """[parameters] for every case, each [[cases]] entry combined with each point of [grid]."""
    fixed = raw.get("parameters", {})
    grid = raw.get("grid", {})
    listed = raw.get("cases", [{}]) or [{}]
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise StudyError(f"[grid] `{name}` must be a non-empty list")
    points = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    cases = []
    for entry in listed:
        own = {k: v for k, v in entry.items() if k not in CASE_KEYS}
        for point in points:
            _reject_overlap(fixed, own, point)
            params = {k: _typed(k, v, types) for k, v in {**fixed, **own, **point}.items()}
            stop = entry.get("stop_time", sim.get("stop_time"))
            interval = entry.get("output_interval")
            outputs = entry.get("outputs")
            cases.append(Case(_case_name(entry, own, point), params,
                              float(stop) if stop is not None else _travel_time(sim, params, types),
                              float(interval) if interval is not None else None,
                              tuple(outputs) if outputs is not None else None))
    _check_unique([c.name for c in cases])
    return cases


def _case_name(entry, own, point):
    """The case's own name (or its own values), then the grid point's values: `rigid_speed=30`."""
    parts = [entry.get("name") or _label(own), _label(point)]
    return "_".join(p for p in parts if p) or "default"


def _reject_overlap(*tables):
    for a, b in itertools.combinations(tables, 2):
        both = sorted(set(a) & set(b))
        if both:
            raise StudyError(f"{both} set twice (in [parameters], a case and the grid)")


def _label(values):
    """`speed=30,kH=1.4e7`: short; two cases that it cannot tell apart are refused by name."""
    def short(v):
        return f"{v:g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-") if isinstance(v, float) else v
    return ",".join(f"{k}={short(v)}" for k, v in values.items())


def _travel_time(sim, params, types):
    """stop_time = travel / speed + settle: the time for the train to cover `travel` metres."""
    if "travel" not in sim:
        raise StudyError("[simulation] needs `stop_time` or `travel` (or every case a `stop_time`)")
    speed = params.get("speed", float(types["speed"][1]))
    return float(sim["travel"]) / speed + float(sim.get("settle", 0.0))


def _check_unique(names):
    seen = set()
    for name in names:
        if name in seen:
            raise StudyError(f"two cases are named {name!r}: give the [[cases]] names")
        seen.add(name)


def _metric(raw):
    _reject_unknown(raw, METRIC_KEYS, "[[metrics]]")
    kind = _required(raw, "kind", "[[metrics]]")
    if kind not in KINDS:
        raise StudyError(f"unknown metric kind {kind!r}; known: {sorted(KINDS)}")
    takes_threshold = KINDS[kind][1]
    if takes_threshold != ("threshold" in raw):
        raise StudyError(f"metric {kind!r} {'needs' if takes_threshold else 'takes no'} `threshold`")
    threshold = float(raw["threshold"]) if takes_threshold else None
    return Metric(_required(raw, "output", "[[metrics]]"), kind, threshold, bool(raw.get("abs", False)),
                  _within(raw["within"]) if "within" in raw else None, raw.get("name", ""))


def _within(raw):
    _reject_unknown(raw, WITHIN_KEYS, "[[metrics]] within")
    lo, hi = float(raw.get("min", -math.inf)), float(raw.get("max", math.inf))
    return (_required(raw, "output", "[[metrics]] within"), lo, hi)


def _plot(raw):
    _reject_unknown(raw, PLOT_KEYS, "[[plots]]")
    curves = raw.get("curves", [])
    return Plot(_required(raw, "x", "[[plots]]"), _required(raw, "y", "[[plots]]"),
                tuple([curves] if isinstance(curves, str) else curves), dict(raw.get("where", {})),
                bool(raw.get("logx", False)), bool(raw.get("logy", False)), raw.get("name", ""))


def check_study(study):
    """Names against the FMU and the table's columns, before anything runs."""
    md = read_model_description(study.fmu)
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    if not study.cases:
        raise StudyError("the study has no cases")
    for case in study.cases:
        unknown = [name for name in study.recorded_for(case) if name not in outputs]
        if unknown:
            raise StudyError(f"not outputs of the FMU: {unknown}")
        interval = study.interval_of(case)
        if not (interval > 0 and math.isfinite(interval)):
            raise StudyError(f"output_interval must be > 0, not {interval}")
    columns = {k for c in study.cases for k in c.params} | {m.column for m in study.metrics} | {"stop_time"}
    for plot in study.plots:
        missing = [c for c in (plot.x, plot.y, *plot.curves, *plot.where) if c not in columns]
        if missing:
            raise StudyError(f"plot {plot.y} vs {plot.x}: no column(s) {missing} in the table")


# ---- writing ------------------------------------------------------------------------------------

def write_study(study, path, header=""):
    """Writes the study as a list of cases; values common to all cases go to [parameters]."""
    base = os.path.dirname(os.path.abspath(path))
    common = _common_values([c.params for c in study.cases])
    stops = {c.stop_time for c in study.cases}
    simulation = {"output_interval": study.output_interval}
    if len(stops) == 1:
        simulation["stop_time"] = stops.pop()
    doc = {"fmu": os.path.relpath(study.fmu, base), "timeseries": study.timeseries,
           "outputs": study.outputs, "simulation": simulation, "parameters": common,
           "metrics": [_metric_table(m) for m in study.metrics],
           "plots": [_plot_table(p) for p in study.plots],
           "cases": [_case_table(c, common, "stop_time" not in simulation) for c in study.cases]}
    text = tomli_w.dumps({k: v for k, v in doc.items() if v != []}, multiline_strings=False)
    with open(path, "w") as f:
        f.write(header + text)


def _common_values(dicts):
    first = dicts[0]
    return {k: v for k, v in first.items() if all(k in d and d[k] == v for d in dicts)}


def _metric_table(m):
    table = {"output": m.output, "kind": m.kind}
    if m.threshold is not None:
        table["threshold"] = m.threshold
    if m.absolute:
        table["abs"] = True
    if m.within:
        output, lo, hi = m.within
        table["within"] = {"output": output, "min": lo, "max": hi}
    if m.name:
        table["name"] = m.name
    return table


def _plot_table(p):
    table = {"x": p.x, "y": p.y, "curves": list(p.curves), "where": p.where, "logx": p.logx,
             "logy": p.logy, "name": p.name}
    return {k: v for k, v in table.items() if v not in ([], {}, False, "")}


def _case_table(case, common, with_stop):
    table = {"name": case.name}
    if with_stop:
        table["stop_time"] = case.stop_time
    if case.output_interval is not None:
        table["output_interval"] = case.output_interval
    if case.outputs is not None:
        table["outputs"] = list(case.outputs)
    table.update({k: v for k, v in case.params.items() if k not in common})
    return table
