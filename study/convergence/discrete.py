#!/usr/bin/env python3
"""How far the track-as-built study's impact numbers on the discrete track are from converged: a
track.sleeper.elements x solver.dt table (issue 16, study item 4, for supports 2 and 3).

    python -m study.convergence.discrete --fmu target/fmu/TrainTrack.fmu --out docs/convergence-discrete.md [--quick]

Each number is recomputed from its published run (study/track_as_built/run.py's jobs: the rounded 50 mm
flat and the 10 mrad dipped joint's P1 and P2, nonlinear Hertz, at 60 m/s, on 2/4/8 rail elements per
bay; sleeper passing's contact-force RMS at 30 m/s, published at 8 per bay, on 4/8/16; and the
Timoshenko rail's P1, P2 and sleeper passing, track.rail = 2, published at 2 per bay, on 2/4/8, each
split into 4) x solver.dt = dt0, dt0/2, dt0/4 (dt0: the published step), sampled at every step. The error of the published value
(its mesh, dt0) is taken against the finest cell; the page gives every cell, so the last differences
show how far the finest is from converged."""

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from fmpy import simulate_fmu

from study.core.fmu import ROUNDED, THREE_LAYER, TIMOSHENKO, TWO_LAYER, Model
from study.core.parallel import default_jobs
from study.track_as_built import run as tab

MESHES = (2, 4, 8)                 # track.sleeper.elements of the impacts (the first is the published one)
PASSING_MESHES = (4, 8, 16)        # sleeper passing, published at 8 (tab.Config.passing_per_bay)
# The Timoshenko rail's every number is published at 2 per bay (tab.Config.timoshenko_per_bay, each
# element split into 4), sleeper passing included: its meshes are the impacts'.
EULER_BERNOULLI = "Euler-Bernoulli"
DIVISORS = (1, 2, 4)               # solver.dt = dt0 / divisor
SPEED = 60.0
PASSING_SPEED = 30.0
ANGLE = 0.01
QUICK_NUMBERS = (("flat", TWO_LAYER, EULER_BERNOULLI),)
FULL_NUMBERS = (tuple((what, s, EULER_BERNOULLI) for what in ("flat", "joint", "p1", "passing")
                      for s in (TWO_LAYER, THREE_LAYER))
                + tuple((what, s, TIMOSHENKO) for what in ("joint", "p1", "passing") for s in (TWO_LAYER, THREE_LAYER)))


def meshes(what, rail=EULER_BERNOULLI):
    return PASSING_MESHES if what == "passing" and rail == EULER_BERNOULLI else MESHES


def published_mesh(what, rail=EULER_BERNOULLI):
    if rail == TIMOSHENKO:
        return tab.FULL.timoshenko_per_bay
    return tab.FULL.passing_per_bay if what == "passing" else MESHES[0]


def published_job(cfg, p, what, support, rail=EULER_BERNOULLI):
    """(params, stop, dt0, outputs) of the published run, as study/track_as_built/run.py builds it
    (cfg: tab.FULL with the FMU's codes); the Timoshenko rail's on its rail and mesh (cfg.timoshenko())."""
    params, *rest = rail_job(cfg, p, what, support)
    return (dict(params, **cfg.timoshenko()) if rail == TIMOSHENKO else params, *rest)


def rail_job(cfg, p, what, support):
    """The Euler-Bernoulli rail's published job of a number."""
    if what == "flat":
        return next(job for key, job in tab.flat_cases(p, cfg) if key == (support, ROUNDED, SPEED))
    if what == "passing":
        return next(job for key, job in tab.passing_cases(p, cfg) if key == (support, PASSING_SPEED))
    # The joint's stop is 0.6 / f2 after the joint; f2 >= 38 Hz on every support (docs/track.md).
    return tab.joint_job(p, cfg, (support, {}, (0.0, 0.0, 0.0, 38.0)), ANGLE, SPEED)


def run_kind(what):
    """The run a number is read from: P1 and P2 come from one joint run."""
    return "joint" if what == "p1" else what


def published_numbers(kind, r):
    """The published numbers of a run, {number: N}: the flat's peak R over its window, the joint's P1
    and P2, or sleeper passing's contact-force RMS."""
    cfg = tab.FULL
    if kind == "passing":
        return {kind: tab.passing_rms(r, cfg)}
    if kind == "flat":
        x, R = r["vehicle[1].wheelset[1].x"], r["vehicle[1].wheelset[1].R"]
        lo, hi = cfg.flat_window
        return {kind: float(R[(x > lo) & (x < hi)].max())}
    p1, p2 = tab.peaks(r, cfg, SPEED)
    return {"p1": p1, "joint": p2}


def cell(args):
    """One run of the grid in a worker: its numbers in N."""
    fmu, cfg, p, kind, support, rail, elements, divisor = args
    params, stop, dt, outputs = published_job(cfg, p, kind, support, rail)
    start = dict(params, **{"solver.dt": dt / divisor, "track.sleeper.elements": elements})
    r = simulate_fmu(fmu, start_values=start, stop_time=stop, output_interval=dt / divisor, output=list(outputs),
                     validate=False)
    return published_numbers(kind, {name: np.asarray(r[name]) for name in ("time",) + tuple(outputs)})


KINDS = {"flat": "peak R, 50 mm rounded flat", "joint": "P2, 10 mrad dipped joint", "p1": "P1, 10 mrad dipped joint",
         "passing": "P RMS, sleeper passing on a smooth rail"}


def unit(what):
    """(name, scale, format) of a number's unit: N for sleeper passing's RMS, kN for the impacts."""
    return ("N", 1.0, ".0f") if what == "passing" else ("kN", 1e-3, ".1f")


def label(cfg, what, support, rail=EULER_BERNOULLI):
    speed = PASSING_SPEED if what == "passing" else SPEED
    return (("Timoshenko rail: " if rail == TIMOSHENKO else "") + f"{KINDS[what]}, support {cfg.code('track.support', support)}, nonlinear Hertz, {speed:g} m/s "
            f"({unit(what)[0]})")


def page(cfg, p, numbers, grids, quick):
    lines = ["# Convergence of the track-as-built impact numbers on the discrete track: mesh x dt", "",
             "Generated by `make convergence` (`python -m study.convergence.discrete`" + (", --quick" if quick else "")
             + "); do not edit. Each number is recomputed from the run it is published from "
             "([track-as-built-report.md](track-as-built-report.md): same parameters and stop time) on "
             f"track.sleeper.elements = {'/'.join(map(str, MESHES))} x solver.dt = dt0/"
             f"{', dt0/'.join(map(str, DIVISORS))}, sampled at every step. dt0 is the published step "
             "(the flat: l_f / (20 v); the joint: min(5e-5 s, s / (10 v)) over its 0.02 m rounding; sleeper "
             f"passing: 1e-4 s, on {'/'.join(map(str, PASSING_MESHES))} elements per bay, published at "
             f"{tab.FULL.passing_per_bay}). The Timoshenko rail's (track.rail = 2, each element split into 4) are "
             f"published at {tab.FULL.timoshenko_per_bay} elements per bay, sleeper passing too, and run on "
             f"{'/'.join(map(str, MESHES))}. The error of the published value (its mesh, dt0) is against the finest "
             "cell. Forces per axle (the FMU's R); per wheel, half.", "",
             "| number | published | finest | error of the published value |", "|---|---|---|---|"]
    for (what, support, rail), grid in zip(numbers, grids):
        _, scale, fmt = unit(what)
        published, finest = grid[(published_mesh(what, rail), 1)], grid[(meshes(what, rail)[-1], DIVISORS[-1])]
        lines.append(f"| {label(cfg, what, support, rail)} | {published * scale:{fmt}} | {finest * scale:{fmt}} | "
                     f"{100 * (published - finest) / finest:+.2f} % |")
    for (what, support, rail), grid in zip(numbers, grids):
        _, scale, fmt = unit(what)
        dt = published_job(cfg, p, what, support, rail)[2]
        lines += ["", f"### {label(cfg, what, support, rail)}", "",
                  "| track.sleeper.elements | " + " | ".join(f"dt = {dt / k:.4g} s" for k in DIVISORS) + " |",
                  "|---|" + "---|" * len(DIVISORS)]
        lines += [f"| {e} | " + " | ".join(f"{grid[(e, k)] * scale:{fmt}}" for k in DIVISORS) + " |"
                  for e in meshes(what, rail)]
    return "\n".join(lines) + "\n"


def run(fmu, cfg, p, numbers, jobs):
    """{(elements, divisor): N} per number; each run once (P1 and P2 share theirs), the most expensive
    first (a Timoshenko step costs up to 16x an Euler-Bernoulli one on support 3, docs/performance.md)."""
    runs = sorted({(run_kind(what), support, rail, e, k) for what, support, rail in numbers
                   for e in meshes(what, rail) for k in DIVISORS},
                  key=lambda run: (-run[3] * run[4] * (16 if run[2] == TIMOSHENKO else 1), run))
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        found = dict(zip(runs, pool.map(cell, [(fmu, cfg, p, *run) for run in runs])))
    return [{(e, k): found[(run_kind(what), support, rail, e, k)][what] for e in meshes(what, rail) for k in DIVISORS}
            for what, support, rail in numbers]


def main(argv=None):
    a = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--fmu", required=True)
    a.add_argument("--out", required=True, help="the page to write (docs/convergence-discrete.md)")
    a.add_argument("--quick", action="store_true", help="one number (the test's run)")
    a.add_argument("--jobs", type=int, default=default_jobs())
    args = a.parse_args(argv)
    model = Model.load(args.fmu, None)
    cfg, p = tab.FULL.with_codes(model), model.start
    numbers = QUICK_NUMBERS if args.quick else FULL_NUMBERS
    started = time.perf_counter()
    grids = run(os.path.abspath(args.fmu), cfg, p, numbers, max(1, args.jobs))
    with open(args.out, "w") as f:
        f.write(page(cfg, p, numbers, grids, args.quick))
    print(f"[convergence] wrote {args.out}: {len(numbers)} numbers x {len(MESHES) * len(DIVISORS)} cells; "
          f"{time.perf_counter() - started:.0f} s", flush=True)
    return grids


if __name__ == "__main__":
    main()
    sys.exit(0)
