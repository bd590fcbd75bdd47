#!/usr/bin/env python3
"""Where the track changes (issue 24, model.md 2e): hanging sleepers and transition zones, written as
`track.route` files, through the TrainTrack FMU on the endless track (track.extent = 2, the window).

    python -m study.track_changes.run --fmu target/fmu/TrainTrack.fmu --out out [--quick] [--jobs N]
    python -m study.track_changes.run --out out --from-results      (rewrite the report and figures only)

1. Hanging sleepers: 1, 2 and 3 consecutive voided sleepers with gaps of 0.5, 1 and 2 mm, on the two-
   and three-layer supports, one vehicle at 20-80 m/s, against the fully supported track (no route).
   The three probes watch the sleeper before the void, a voided sleeper and the sleeper after it.
2. A transition zone: the layer under the sleepers (support 2: track.substructure.k; support 3:
   track.ballast.k) stiffened x4 and x10 over a linear ramp of 0, 5, 10 and 20 m, onto the stiff track
   and off it, at 30-90 m/s, against the uniform soft and stiff tracks.
3. A mesh and step check of the hanging sleeper's numbers (1 void, 1 mm) at one speed.

Forces: the FMU's R is per axle (both wheels); per wheel is half (the detectors' and the literature's
unit). A sleeper's force (probe[i].sleeper.F) is the force in the layer under the whole sleeper (both
rail seats). Runs go to `--jobs` worker processes (default 2, study/core/parallel.py); the results come
back in the order of the runs, so the report does not depend on the scheduling. Writes
DIR/track_changes.md (the report), DIR/track_changes_findings.md (docs/results.md's block) and
DIR/changes_*.png; the route files go to DIR/track_changes_routes/."""

import math
import os
import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np

from study.core.cli import rewritten_from_results, save_and_write, study_arguments
from study.core.fmu import ENDLESS, NONLINEAR, THREE_LAYER, TWO_LAYER, Model, code_of
from study.core.parallel import FmuRun, map_in_order, simulate
from study.core.progress import Heartbeat

SUPPORTS = (TWO_LAYER, THREE_LAYER)
# The layer a transition stiffens, by support: its route column (model.md 2e) is the parameter's
# name without "track.".
LAYER = {TWO_LAYER: "substructure.k", THREE_LAYER: "ballast.k"}
ONTO, OFF = "onto", "off"          # soft -> stiff and stiff -> soft, the train running in +x
AXLES = 4
RESULTS_PICKLE = "track_changes_results.pkl"   # (parameters, config, results) of the last run
ROUTES = "track_changes_routes"


@dataclass(frozen=True)
class Config:
    """The run set; lengths in m, speeds in m/s, gaps in m. `codes`: the FMU's code tables."""
    name: str
    hanging_speeds: tuple
    counts: tuple                   # consecutive voided sleepers
    gaps: tuple
    transition_speeds: tuple
    factors: tuple                  # the stiff track's layer stiffness over the soft one's
    ramps: tuple                    # m; 0 is a step
    check_speed: float = 60.0       # the mesh and step check's speed
    figure_speed: float = 60.0      # the hanging sleeper's time history
    check_per_bay: tuple = (2, 4, 8)
    per_bay: int = 2                # track.sleeper.elements of every run but the check's (the default)
    dt: float = 1e-4                # solver.dt, also the output interval (every step recorded)
    void_sleeper: int = 80          # the first voided sleeper (index from x = 0: at (i + 1/2) spacing)
    hanging_lead: float = 10.0      # axle 1 starts this far before the first voided sleeper ...
    hanging_tail: float = 5.0       # ... and the run ends when axle 4 is this far past the last one
    wheel_zone: float = 3.0         # the wheel peak: axles within this of the voided sleepers
    transition_x: float = 60.0      # where the ramp starts
    transition_lead: float = 20.0   # axle 1 starts this far before it ...
    transition_tail: float = 10.0   # ... and the run ends when axle 4 is this far past the ramp's end
    zone_before: float = 5.0        # the transition's peak: axles from this before the ramp start ...
    zone_after: float = 10.0        # ... to this past its end
    codes: dict = field(default_factory=dict)

    def with_codes(self, model):
        for support in SUPPORTS:
            model.code("track.support", support)
        model.code("track.extent", ENDLESS)
        return replace(self, codes=model.codes)

    def code(self, variable, name):
        return code_of(self.codes, variable, name)


FULL = Config("full", hanging_speeds=(20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0), counts=(1, 2, 3),
              gaps=(0.5e-3, 1e-3, 2e-3),
              # 5 m/s steps up to 60: the uniform tracks' peaks (sleeper passing) lie at 40-50 m/s
              transition_speeds=(30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 70.0, 80.0, 90.0),
              factors=(4.0, 10.0), ramps=(0.0, 5.0, 10.0, 20.0))
QUICK = Config("quick", hanging_speeds=(40.0,), counts=(1,), gaps=(1e-3,), transition_speeds=(60.0,),
               factors=(10.0,), ramps=(0.0, 10.0), check_per_bay=(2, 4), figure_speed=40.0)


def sleeper_x(i, spacing):
    """Route position of sleeper i (model.md 2b: the first sleeper half a spacing from x = 0)."""
    return (i + 0.5) * spacing


def x0_for_axle1(p, axle1_x):
    """train.x0 that puts axle 1 at axle1_x at t = 0 (model.md 3: axle 1 sits 2.5 m behind the front,
    the front bogie's pivot half a vehicle minus a ahead of the centre, its axle b ahead of that)."""
    return axle1_x + p["vehicle.length"] / 2 - p["vehicle.a"] - p["vehicle.b"]


def axle_spread(p):
    """Axle 4's distance behind axle 1 (2 a + 2 b)."""
    return 2 * p["vehicle.a"] + 2 * p["vehicle.b"]


OUTPUTS = (tuple(f"vehicle[1].wheelset[{j}].{q}" for j in range(1, AXLES + 1) for q in ("R", "z", "r", "x"))
           + tuple(f"probe[{i}].{q}" for i in (1, 2, 3) for q in ("w", "sleeper.F", "sleeper.z", "sleeper.gap")))


def columns(series):
    """{output: column} of a run's array (time first)."""
    return {name: series[:, k] for k, name in enumerate(("time",) + OUTPUTS)}


# ---- the route files ---------------------------------------------------------------------------

def void_rows(first, count, gap, spacing):
    """The rows that void sleepers first .. first + count - 1 with `gap` (model.md 2e: each row holds
    from its x on; rows between sleepers, so each sleeper reads the value meant for it)."""
    return [(first * spacing, gap), ((first + count) * spacing, 0.0)]


def ramp_rows(x_start, ramp, factor, direction, k0, spacing):
    """The rows of a transition: the layer's stiffness from k0 (soft) to factor k0 (stiff) over
    [x_start, x_start + ramp), linear in the stiffness, a row per sleeper (rows half a spacing before
    it); `off` runs from stiff to soft (its first row, far behind the window, sets the stiff track)."""
    def k(fraction):
        stiff = fraction if direction == ONTO else 1.0 - fraction
        return k0 * (1.0 + (factor - 1.0) * stiff)
    rows = [(-1e3, k(0.0))] if direction == OFF else []
    i = math.ceil(x_start / spacing - 0.5)
    while True:
        x = sleeper_x(i, spacing)
        fraction = 1.0 if ramp == 0 or x >= x_start + ramp else (x - x_start) / ramp
        rows.append((i * spacing, k(fraction)))
        if fraction >= 1.0:
            return rows
        i += 1


def write_route(directory, name, column, rows):
    """A route CSV (header x and `column`); its path. Values written with repr: the FMU reads the
    same doubles."""
    path = os.path.join(directory, f"{name}.csv")
    with open(path, "w") as f:
        f.write(f"x,{column}\n" + "".join(f"{x!r},{v!r}\n" for x, v in rows))
    return os.path.abspath(path)


# ---- the runs ---------------------------------------------------------------------------------

def base_params(p, cfg, support, speed, axle1_x, probes, per_bay=None, dt=None):
    return {"contact": cfg.code("contact", NONLINEAR), "vehicles": 1, "speed": speed,
            "track.extent": cfg.code("track.extent", ENDLESS), "track.support": cfg.code("track.support", support),
            "track.sleeper.elements": per_bay or cfg.per_bay, "solver.dt": dt or cfg.dt,
            "train.x0": x0_for_axle1(p, axle1_x), **{f"probe[{i}].x": x for i, x in enumerate(probes, start=1)}}


def hanging_probes(cfg, count, spacing):
    """The sleeper before the void, a voided one (the middle one of three), the sleeper after it."""
    first = cfg.void_sleeper
    return tuple(sleeper_x(i, spacing) for i in (first - 1, first + (count - 1) // 2, first + count))


def hanging_run(p, cfg, support, speed, count, route, per_bay=None, dt=None):
    spacing = p["track.sleeper.spacing"]
    x_void = sleeper_x(cfg.void_sleeper, spacing)
    start = x_void - cfg.hanging_lead
    end = sleeper_x(cfg.void_sleeper + count - 1, spacing) + cfg.hanging_tail + axle_spread(p)
    params = dict(base_params(p, cfg, support, speed, start, hanging_probes(cfg, count, spacing), per_bay, dt),
                  **{"track.route": route})
    return FmuRun(params, (end - start) / speed, dt or cfg.dt, OUTPUTS)


def hanging_cases(p, cfg, routes):
    """((support, count, gap, speed), run) of every hanging-sleeper run; gap 0 is the fully supported
    track (no route) watched by the same probes."""
    spacing = p["track.sleeper.spacing"]
    cases = []
    for s in SUPPORTS:
        for v in cfg.hanging_speeds:
            for n in cfg.counts:
                cases.append(((s, n, 0.0, v), hanging_run(p, cfg, s, v, n, "")))
                for g in cfg.gaps:
                    route = write_route(routes, f"void_{n}_{g * 1e3:g}mm", "gap",
                                        void_rows(cfg.void_sleeper, n, g, spacing))
                    cases.append(((s, n, g, v), hanging_run(p, cfg, s, v, n, route)))
    return cases


def check_cases(p, cfg, routes):
    """((support, per_bay, dt, gap), run): 1 void of 1 mm and the supported track at the check speed on
    every mesh at dt, and on the study's mesh at dt / 2."""
    spacing = p["track.sleeper.spacing"]
    route = write_route(routes, "void_1_1mm", "gap", void_rows(cfg.void_sleeper, 1, 1e-3, spacing))
    meshes = [(m, cfg.dt) for m in cfg.check_per_bay] + [(cfg.per_bay, cfg.dt / 2)]
    return [((s, m, dt, g), hanging_run(p, cfg, s, cfg.check_speed, 1, r, m, dt))
            for s in SUPPORTS for m, dt in meshes for g, r in ((0.0, ""), (1e-3, route))]


def transition_probes(cfg, ramp):
    """Before the ramp, at its middle, past its end (10 m either side)."""
    x = cfg.transition_x
    return (x - 10.0, x + ramp / 2, x + ramp + 10.0)


def transition_run(p, cfg, support, speed, ramp, route, overrides=None):
    start = cfg.transition_x - cfg.transition_lead
    end = cfg.transition_x + ramp + cfg.transition_tail + axle_spread(p)
    params = dict(base_params(p, cfg, support, speed, start, transition_probes(cfg, ramp)),
                  **{"track.route": route}, **(overrides or {}))
    return FmuRun(params, (end - start) / speed, cfg.dt, OUTPUTS)


def transition_cases(p, cfg, routes):
    """((support, factor, ramp, direction, speed), run): every transition, then the uniform tracks
    (factor 1: soft; direction None) on the longest ramp's span."""
    spacing = p["track.sleeper.spacing"]
    cases = []
    for s in SUPPORTS:
        column = LAYER[s]
        k0 = p[f"track.{column}"]
        for v in cfg.transition_speeds:
            for f in cfg.factors:
                for ramp in cfg.ramps:
                    for d in (ONTO, OFF):
                        route = write_route(routes, f"{column}_x{f:g}_{ramp:g}m_{d}", column,
                                            ramp_rows(cfg.transition_x, ramp, f, d, k0, spacing))
                        cases.append(((s, f, ramp, d, v), transition_run(p, cfg, s, v, ramp, route)))
            for f in (1.0,) + cfg.factors:
                cases.append(((s, f, max(cfg.ramps), None, v),
                              transition_run(p, cfg, s, v, max(cfg.ramps), "", {f"track.{column}": f * k0})))
    return cases


# ---- what the runs give -----------------------------------------------------------------------

def contact_constant(p):
    """C_H per wheelset of the nonlinear Hertz law (model.md 4): 2 / G^(3/2), G = 4.57 R^-0.149 1e-8."""
    g = 4.57 * p["wheel.radius"] ** -0.149 * 1e-8
    return 2.0 / g ** 1.5


def rail_under_wheel(c, j, p, q):
    """The rail deflection W under axle j (down), from the nonlinear Hertz law (model.md 4) inverted:
    R = C_H (delta0 + V - W - r)^(3/2), delta0 = (Q / C_H)^(2/3), so W = V - r + delta0 - (R / C_H)^(2/3)
    while the wheel is on the rail (R > 0)."""
    c_h = contact_constant(p)
    ws = f"vehicle[1].wheelset[{j}]."
    return c[ws + "z"] - c[ws + "r"] + (q / c_h) ** (2 / 3) - (np.maximum(c[ws + "R"], 0.0) / c_h) ** (2 / 3)


def wheel_peak(c, lo, hi):
    """The largest contact force per wheel (R / 2) of any axle while it is within [lo, hi]."""
    peaks = []
    for j in range(1, AXLES + 1):
        x = c[f"vehicle[1].wheelset[{j}].x"]
        inside = (x >= lo) & (x <= hi)
        peaks.append(float(np.max(c[f"vehicle[1].wheelset[{j}].R"][inside])) / 2)
    return max(peaks)


def probe_check(c, p, q):
    """The largest |W under axle 1 - probe[i].w| when axle 1 passes probe i: the inverted contact law
    against the rail's own output (a check of rail_under_wheel)."""
    x, t = c["vehicle[1].wheelset[1].x"], c["time"]
    w = rail_under_wheel(c, 1, p, q)
    errors = []
    for i in (1, 2, 3):
        x_probe = p_probe(c, i)
        if x[0] < x_probe < x[-1]:
            t_pass = np.interp(x_probe, x, t)
            errors.append(abs(np.interp(t_pass, t, w) - np.interp(t_pass, t, c[f"probe[{i}].w"])))
    return max(errors) if errors else 0.0


def p_probe(c, i):
    return c["_probes"][i - 1]


def hanging_measures(c, p, cfg, count):
    spacing = p["track.sleeper.spacing"]
    lo = sleeper_x(cfg.void_sleeper, spacing) - cfg.wheel_zone
    hi = sleeper_x(cfg.void_sleeper + count - 1, spacing) + cfg.wheel_zone
    return {"wheel": wheel_peak(c, lo, hi),
            "F": [float(np.max(c[f"probe[{i}].sleeper.F"])) for i in (1, 2, 3)],
            "z": [float(np.max(c[f"probe[{i}].sleeper.z"])) for i in (1, 2, 3)],
            "gap_min": float(np.min(c["probe[2].sleeper.gap"]))}


def relative(voided, supported):
    """The voided run's numbers against the supported run's (ratios - 1 of the probes' peaks)."""
    return {"wheel": voided["wheel"], "wheel_supported": supported["wheel"],
            "dF": [a / b - 1 for a, b in zip(voided["F"], supported["F"])],
            "dz": [a / b - 1 for a, b in zip(voided["z"], supported["z"])],
            "F": voided["F"], "z": voided["z"], "F_supported": supported["F"], "z_supported": supported["z"],
            "closes": voided["gap_min"] == 0.0, "F_void": voided["F"][1]}


def with_probes(series, run):
    c = columns(series)
    c["_probes"] = [run.params[f"probe[{i}].x"] for i in (1, 2, 3)]
    return c


def hanging_results(cases, measured):
    """A row per voided case against the supported track at its support, count and speed."""
    by_key = {key: m for (key, _), m in zip(cases, measured)}
    return [dict(support=s, count=n, gap=g, speed=v, **relative(by_key[(s, n, g, v)], by_key[(s, n, 0.0, v)]))
            for (s, n, g, v), _ in cases if g > 0]


def check_results(cases, measured):
    by_key = {key: m for (key, _), m in zip(cases, measured)}
    return [dict(support=s, per_bay=m, dt=dt, **relative(by_key[(s, m, dt, 1e-3)], by_key[(s, m, dt, 0.0)]))
            for (s, m, dt, g), _ in cases if g > 0]


def profile(c, p, q, x_ref, spacing, lo, hi):
    """Along the route, per sleeper bay from lo to hi (relative to x_ref): the largest force per
    wheel of any axle in the bay, and the rail deflection under axle 1 (its bay mean)."""
    edges = np.arange(lo, hi + spacing / 2, spacing)
    force, deflection = np.full(len(edges) - 1, np.nan), np.full(len(edges) - 1, np.nan)
    w1 = rail_under_wheel(c, 1, p, q)
    for j in range(1, AXLES + 1):
        x = c[f"vehicle[1].wheelset[{j}].x"] - x_ref
        bay = np.searchsorted(edges, x, side="right") - 1
        inside = (bay >= 0) & (bay < len(force))
        np.fmax.at(force, bay[inside], c[f"vehicle[1].wheelset[{j}].R"][inside] / 2)
        if j == 1:
            total = np.bincount(bay[inside], weights=w1[inside], minlength=len(force))
            count = np.bincount(bay[inside], minlength=len(force))
            deflection = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return {"x": 0.5 * (edges[1:] + edges[:-1]), "force": force, "w": deflection}


def transition_measures(c, p, cfg, key):
    """A transition run's peaks in its zone, its profile along the route and its probe check."""
    support, factor, ramp, direction, speed = key
    spacing, q, x_t = p["track.sleeper.spacing"], axle_load(p), cfg.transition_x
    lo, hi = x_t - cfg.zone_before, x_t + ramp + cfg.zone_after
    w = [rail_under_wheel(c, j, p, q) for j in range(1, AXLES + 1)]
    zone = [(xj >= lo) & (xj <= hi) for xj in (c[f"vehicle[1].wheelset[{j}].x"] for j in range(1, AXLES + 1))]
    return {"row": {"support": support, "factor": factor, "ramp": ramp, "direction": direction, "speed": speed,
                    "wheel": wheel_peak(c, lo, hi),
                    "w_max": max(float(np.max(wj[z])) for wj, z in zip(w, zone))},
            "profile": profile(c, p, q, x_t, spacing, -cfg.transition_lead, ramp + cfg.transition_tail),
            "probe_check": probe_check(c, p, q)}


def transition_results(cases, measured):
    return {"rows": [m["row"] for m in measured],
            "profiles": {key: m["profile"] for (key, _), m in zip(cases, measured)},
            "probe_check": max(m["probe_check"] for m in measured)}


def trace(c, p, cfg):
    """The figure's signals of a hanging-sleeper run against axle 1's position from the first voided
    sleeper, every 5th sample (5e-4 s: 3 cm at 60 m/s, a twentieth of a sleeper bay)."""
    x0 = sleeper_x(cfg.void_sleeper, p["track.sleeper.spacing"])
    keep = slice(None, None, 5)
    out = {"x": c["vehicle[1].wheelset[1].x"][keep] - x0, "R": c["vehicle[1].wheelset[1].R"][keep] / 2}
    for i in (1, 2, 3):
        out[f"F{i}"] = c[f"probe[{i}].sleeper.F"][keep]
    return out


def measure(job):
    """One run in a worker process, reduced there to what the report uses (a run's samples are
    megabytes; 400 of them would not fit in memory together)."""
    kind, key, run, p, cfg, fmu = job
    started = time.process_time()
    c = with_probes(simulate(fmu, run), run)
    if kind == "transition":
        measured = transition_measures(c, p, cfg, key)
    else:
        count = key[1] if kind == "hanging" else 1
        measured = hanging_measures(c, p, cfg, count)
        if kind == "hanging" and count == 1 and key[2] in (0.0, 1e-3) and key[3] == cfg.figure_speed:
            measured["trace"] = trace(c, p, cfg)
    measured["cpu"] = time.process_time() - started     # the console's line only, never a file
    return measured


def axle_load(p):
    """Q = g (Mc / 4 + Mt / 2 + Mw) per axle (model.md 3)."""
    return p["g"] * (p["vehicle.Mc"] / 4 + p["vehicle.Mt"] / 2 + p["vehicle.Mw"])


def run_all(fmu, p, cfg, out, jobs):
    routes = os.path.join(out, ROUTES)
    os.makedirs(routes, exist_ok=True)
    parts = {"hanging": hanging_cases(p, cfg, routes), "check": check_cases(p, cfg, routes),
             "transition": transition_cases(p, cfg, routes)}
    fmu = os.path.abspath(fmu)
    jobs_list = [(kind, key, run, p, cfg, fmu) for kind, cases in parts.items() for key, run in cases]
    with Heartbeat("[track changes] runs", total=len(jobs_list),
                   start=f"[track changes] {len(jobs_list)} runs in {jobs} worker processes") as hb:
        measured = map_in_order(measure, jobs_list, jobs, on_done=lambda *_: hb.done())
    n_h, n_c = len(parts["hanging"]), len(parts["check"])
    hanging = measured[:n_h]
    traces = {key: m["trace"] for (key, _), m in zip(parts["hanging"], hanging) if "trace" in m}
    return {"hanging": hanging_results(parts["hanging"], hanging), "traces": traces,
            "check": check_results(parts["check"], measured[n_h:n_h + n_c]),
            "transition": transition_results(parts["transition"], measured[n_h + n_c:]),
            "runs": len(jobs_list)}, sum(m["cpu"] for m in measured)


def main():
    a = study_arguments(__doc__, RESULTS_PICKLE).parse_args()
    from study.track_changes import report
    if rewritten_from_results(a, RESULTS_PICKLE, report.write, "[track changes]", "track_changes.md"):
        return 0
    started = time.time()
    model = Model.load(a.fmu, None)
    cfg, p = (QUICK if a.quick else FULL).with_codes(model), model.start
    results, cpu = run_all(a.fmu, p, cfg, a.out, a.jobs)
    save_and_write(a.out, RESULTS_PICKLE, (p, cfg, results), report.write, "[track changes]")
    print(f"[track changes] {a.out}/track_changes.md written: {results['runs']} runs in "
          f"{time.time() - started:.0f} s ({a.jobs} worker processes, their runs {cpu:.0f} s of CPU time)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
