#!/usr/bin/env python3
"""A ride over a line (issue 17): one vehicle at 60 m/s over 5 km of the German high-interference
rail profile on the endless track, passive against skyhook damping, TrainTrack.fmu and Skyhook.fmu
in a closed loop.

    python -m study.ride.run --fmu target/fmu/TrainTrack.fmu --skyhook target/fmu/Skyhook.fmu --out out [--quick]

The master is a plain loop over fmpy's FMU2Slave (as in fmu-tests/test_cosim_skyhook.py; in the
loop it calls the FMUs' fmi2GetReal, fmi2SetReal and fmi2DoStep on preallocated buffers): every
1 ms communication step TrainTrack's vehicle[1].body.v and .omega go to Skyhook, and its bogie[k].F
to TrainTrack's vehicle[1].bogie[k].actuator.F. Runs: 3 seeds x c_sky in {0, 1e5, 2e5} N s/m with the
rigid body, and seed 1 with a body that bends (model.md 3) at 8, 10 and 12 Hz, passive and at
c_sky = 2e5 N s/m, in two worker processes (results keyed by (seed, c_sky, f_b), so their order does
not matter). Per run: body acceleration RMS raw and Wb-weighted (study/ride/wb.py, ISO 2631-4 /
EN 12299) at the body's centre and above both bogies, the wheel-load ratios R/Q of every wheelset
(0.15th and 99.85th percentiles, min and max) and the body velocity RMS.
Writes DIR/ride.md (all tables), DIR/ride_findings.md (the block of docs/results.md) and
DIR/ride_wb_distance.png. --quick: 400 m and seed 1 only, one bending case (10 Hz, passive) (the
test of fmu-tests/test_ride.py)."""

import argparse
import concurrent.futures
import ctypes
import os
import shutil
import sys
import tempfile
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from study.core.fmu import ENDLESS, GERMAN_HIGH, code_of, code_tables, coded
from study.core.progress import Heartbeat
from study.ride import wb

STEP = 1e-3                      # s, communication step (the FMU integrates at its solver.dt inside)
FS = 1.0 / STEP                  # Hz, the sampling of the recorded signals
SPEED = 60.0
DISTANCE, QUICK_DISTANCE = 5000.0, 400.0
SEEDS, QUICK_SEEDS = (1, 2, 3), (1,)
C_SKY = (0.0, 1e5, 2e5)
# The car body's first bending frequencies (Hz; typical 8-12 Hz, model.md 3), each run with seed 1
# passive and with the strongest skyhook: 6 runs beside the rigid body's 9.
BENDING, QUICK_BENDING = (8.0, 10.0, 12.0), (10.0,)
BENDING_C_SKY, QUICK_BENDING_C_SKY = (0.0, 2e5), (0.0,)
F_MAX = 5e4
# The profile repeats after rail.psd.length: longer than the route any axle covers (the last axle
# starts 22.5 m behind the front, which runs DISTANCE), a power of two for the FFT table.
PSD_LENGTH = 8192.0
ELEMENT = 0.5                    # m, element length (track.length / track.elements)
# Coded parameters by the FMU's names (closed_loop sets their codes).
TRAIN = {"vehicles": 1, "speed": SPEED, "track.extent": ENDLESS, "track.length": 100.0,
         "track.elements": int(round(100.0 / ELEMENT)), "rail.psd": GERMAN_HIGH, "rail.psd.lambda_min": 1.0,
         "rail.psd.lambda_max": 200.0, "rail.psd.length": PSD_LENGTH}
# The start is the static equilibrium on the rail as it is (model.md 2d), not the stationary random
# response: the body (bounce about 1 Hz) and the Wb filter (0.4 Hz high-pass) start at rest. The
# statistics skip the first SETTLE s (fmu-tests/test_ride.py measures that this is long enough).
SETTLE = 3.0
RUNNING_RMS = 1.0                # s, window of the running RMS in the figure
PERCENTILES = (0.15, 99.85)      # the R/Q percentiles (about -3 and +3 sigma of a normal law)

LOOP = [("vehicle[1].body.v", "vehicle.body.v"), ("vehicle[1].body.omega", "vehicle.body.omega")]
FORCES = [("bogie[1].F", "vehicle[1].bogie[1].actuator.F"), ("bogie[2].F", "vehicle[1].bogie[2].actuator.F")]
WHEELS = 4
# TrainTrack's outputs of the loop, the two Skyhook reads first (its input buffer is their start)
RECORDED = ([o for o, _ in LOOP] + ["vehicle[1].body.a", "train.x_front"]
            + [f"vehicle[1].wheelset[{j}].R" for j in range(1, WHEELS + 1)]
            + ["vehicle[1].body.front.a", "vehicle[1].body.rear.a"])
V, A, X, R0 = 0, 2, 3, 4         # columns of RECORDED: body v, body a (centre), x_front, wheelset 1's R
FRONT, REAR = R0 + WHEELS, R0 + WHEELS + 1   # the body's acceleration above bogie 1 and bogie 2
POSITIONS = (("centre", A), ("front", FRONT), ("rear", REAR))


class Slave:
    """One FMU instance with variables by name. The loop calls the FMU's C functions itself, on
    preallocated ctypes buffers: fmpy's getReal and doStep build arrays and lists and go through
    a logging wrapper at every call, which cost a third of a step here."""

    def __init__(self, fmu, directory):
        md = read_model_description(fmu)
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        unzipped = extract(fmu, unzipdir=directory)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=os.path.basename(directory))

    def start(self, values):
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in values.items():
            if self.types[name] == "Real":
                self.fmu.setReal([self.vr[name]], [float(value)])
            else:
                self.fmu.setInteger([self.vr[name]], [int(value)])
        self.fmu.exitInitializationMode()

    def refs(self, names):
        return (ctypes.c_uint * len(names))(*[self.vr[x] for x in names])

    def c_function(self, name):
        """The FMU's own function (fmpy has set its argtypes), bound to this instance."""
        f, component = getattr(self.fmu.dll, name), self.fmu.component
        return lambda *args: f(component, *args)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def static_axle_load(md):
    """Q = g (Mc/4 + Mt/2 + Mw) per axle (model.md 3), from the FMU's parameter starts."""
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None and v.type == "Real"}
    return start["g"] * (start["vehicle.Mc"] / 4 + start["vehicle.Mt"] / 2 + start["vehicle.Mw"])


def closed_loop(train_fmu, skyhook_fmu, seed, c_sky, distance, scratch, x0=0.0, f_b=0.0):
    """One run from the train front at x0 with the body's bending frequency f_b (0: rigid):
    (record, forces, Q) with record[k] the RECORDED outputs at t = k STEP, k = 0..N, and forces[k]
    Skyhook's front force held over [k STEP, (k + 1) STEP]."""
    tag = f"s{seed}c{c_sky:g}x{x0:g}f{f_b:g}"
    train, sky = Slave(train_fmu, os.path.join(scratch, "tt" + tag)), Slave(skyhook_fmu, os.path.join(scratch, "sky" + tag))
    train.start(coded(code_tables(train_fmu), {**TRAIN, "rail.psd.seed": seed, "train.x0": x0,
                                               "vehicle.body.bending.f": f_b}))
    sky.start({"c_sky": c_sky, "F_max": F_MAX})
    # One buffer per connection: TrainTrack's outputs start with the two Skyhook reads, and the
    # forces Skyhook writes are the ones TrainTrack reads.
    outputs, force = (ctypes.c_double * len(RECORDED))(), (ctypes.c_double * len(FORCES))()
    out_refs, in_refs = train.refs(RECORDED), train.refs([i for _, i in FORCES])
    sky_in, sky_out = sky.refs([i for _, i in LOOP]), sky.refs([o for o, _ in FORCES])
    tt_get, tt_set, tt_step = (train.c_function(f) for f in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
    sky_get, sky_set, sky_step = (sky.c_function(f) for f in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
    n, m = int(round(distance / SPEED / STEP)), len(RECORDED)
    record, forces, view = np.empty((n + 1, m)), np.empty(n), np.ctypeslib.as_array(outputs)
    check(tt_get(out_refs, m, outputs), 0)
    record[0] = view
    for k in range(n):
        t = k * STEP
        status = sky_set(sky_in, len(LOOP), outputs) | sky_get(sky_out, len(FORCES), force)
        status |= tt_set(in_refs, len(FORCES), force)
        status |= tt_step(t, STEP, 1) | sky_step(t, STEP, 1) | tt_get(out_refs, m, outputs)
        check(status, t)
        forces[k] = force[0]
        record[k + 1] = view
    q = static_axle_load(train.md)
    train.free()
    sky.free()
    return record, forces, q


def check(status, t):
    """fmi2OK = 0 and fmi2Warning = 1; any worse status has a bit above the lowest set, so the OR
    of a step's statuses tells whether one of its calls failed."""
    if status > 1:
        raise RuntimeError(f"an FMI call of the loop failed in the step from t = {t:.3f} s (status bits {status})")


def rms(y):
    return float(np.sqrt(np.mean(np.square(y))))


def running_rms(y, width):
    """RMS of y over a centred window of `width` s, sampled at FS; NaN where the window would run
    past either end (a zero-padded edge would show a dip that is not in the ride)."""
    n = max(1, int(round(width * FS)))
    out = np.full(len(y), np.nan)
    full = np.sqrt(np.convolve(np.square(y), np.ones(n) / n, mode="valid"))
    out[n // 2:n // 2 + len(full)] = full
    return out


def fft_weighted_rms(a):
    """RMS of a weighted in the frequency domain with the exact analogue |Wb| (a periodic extension
    of the stretch): the check of the time-domain filter on the study's own signals."""
    spectrum = np.fft.rfft(a - a.mean())
    weighted = np.fft.irfft(spectrum * wb.analog_gain(np.fft.rfftfreq(len(a), STEP)), len(a))
    return rms(weighted)


def band_rms(a, f_lo, f_hi):
    """RMS of the part of a between f_lo and f_hi (Hz), by Parseval on its FFT."""
    spectrum = np.fft.rfft(a - a.mean())
    f = np.fft.rfftfreq(len(a), STEP)
    power = np.abs(spectrum[(f >= f_lo) & (f < f_hi)]) ** 2
    return float(np.sqrt(2 * power.sum()) / len(a))


LOW_BAND, MID_BAND = (0.0, 2.0), (4.0, 16.0)   # Hz: the body's bounce and pitch; where |Wb| ~ 1


def metrics(record, forces, q):
    """The numbers of one run over the evaluated stretch (t >= SETTLE)."""
    weighted = wb.weight(record[:, A], FS)        # the filter runs from t = 0, from rest
    on = np.arange(len(record)) * STEP >= SETTLE
    ratio = record[on, R0:R0 + WHEELS] / q
    return {"a_rms": rms(record[on, A]), "wb_rms": rms(weighted[on]), "v_rms": rms(record[on, V]),
            "wb_fft": fft_weighted_rms(record[on, A]),
            "a_low": band_rms(record[on, A], *LOW_BAND), "a_mid": band_rms(record[on, A], *MID_BAND),
            "r_lo": np.percentile(ratio, PERCENTILES[0], axis=0), "r_hi": np.percentile(ratio, PERCENTILES[1], axis=0),
            "r_min": ratio.min(axis=0), "r_max": ratio.max(axis=0), "f_peak": float(np.abs(forces).max()),
            "q": q, "r0": record[0, R0:R0 + WHEELS].copy(),
            **{f"wb_{name}": rms(wb.weight(record[:, col], FS)[on]) for name, col in POSITIONS}}


def one_run(args):
    """A worker's task: (seed, c_sky, f_b) -> (key, metrics, curve); the curve (x_front in km, the
    running Wb RMS and the body velocity's running RMS) only for the figure's seed and the rigid body."""
    train_fmu, skyhook_fmu, seed, c_sky, f_b, distance, figure_seed = args
    scratch = tempfile.mkdtemp(prefix="traintrack_ride_")
    try:
        started = time.perf_counter()
        record, forces, q = closed_loop(train_fmu, skyhook_fmu, seed, c_sky, distance, scratch, f_b=f_b)
        wall = time.perf_counter() - started
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    m = metrics(record, forces, q)
    m["wall"] = wall
    curve = None
    if seed == figure_seed and f_b == 0.0:
        curve = (record[:, X] / 1e3, running_rms(wb.weight(record[:, A], FS), RUNNING_RMS),
                 running_rms(record[:, V], RUNNING_RMS))
    return (seed, c_sky, f_b), m, curve


def run_all(train_fmu, skyhook_fmu, seeds, distance, workers, bending):
    """Every (seed, c_sky) run with the rigid body and every (f_b, c_sky) of `bending` with the
    first seed, in `workers` processes; results by (seed, c_sky, f_b). The bending runs go first:
    the pool then ends on the rigid runs, which are as long and more."""
    frequencies, sky = bending
    tasks = ([(train_fmu, skyhook_fmu, seeds[0], c, f, distance, seeds[0]) for f in frequencies for c in sky]
             + [(train_fmu, skyhook_fmu, s, c, 0.0, distance, seeds[0]) for s in seeds for c in C_SKY])
    results, curves = {}, {}
    with Heartbeat("[ride] closed loop", total=len(tasks)) as hb:
        hb.say(f"[ride] {len(tasks)} runs of {distance:g} m ({distance / SPEED:.1f} s in {STEP:g} s steps) "
               f"in {workers} processes ...")
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
            for k, (key, m, curve) in enumerate(pool.map(one_run, tasks), 1):
                results[key] = m
                if curve is not None:
                    curves[key[1]] = curve
                body = f"bending at {key[2]:g} Hz" if key[2] else "rigid body"
                hb.say(f"[ride] run {k}/{len(tasks)}: seed {key[0]}, c_sky = {key[1]:g} N s/m, {body}: "
                       f"Wb RMS {m['wb_rms']:.4f} m/s2 ({m['wall']:.0f} s)")
                hb.done(k)
    return results, curves


def row(c, m, v_ratio, wb_ratio):
    return (f"| {c:g} | {m['a_rms']:.4f} | {m['wb_rms']:.4f} | {m['wb_rms'] / m['a_rms']:.3f} | "
            f"{1e3 * m['v_rms']:.3f} | {v_ratio:.3f} | {wb_ratio:.3f} | "
            f"{m['r_lo'].min():.3f} | {m['r_hi'].max():.3f} | {m['r_min'].min():.3f} | {m['r_max'].max():.3f} | "
            f"{m['f_peak'] / 1e3:.1f} |")


HEADER = ("| c_sky (N s/m) | body a RMS (m/s2) | Wb-weighted RMS (m/s2) | Wb / raw | body v RMS (mm/s) | "
          "v RMS / passive | Wb RMS / passive | R/Q 0.15 % | R/Q 99.85 % | R/Q min | R/Q max | peak actuator force (kN) |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|")


def mean_over_seeds(results, seeds):
    """Per c_sky: every number averaged over the seeds (ratios to passive taken per seed first)."""
    out = {}
    for c in C_SKY:
        runs = [results[(s, c, 0.0)] for s in seeds]
        m = {k: np.mean([r[k] for r in runs], axis=0) for k in ("a_rms", "wb_rms", "v_rms", "r_lo", "r_hi", "r_min", "r_max", "f_peak", "a_low", "a_mid", "wb_centre", "wb_front", "wb_rear")}
        m["v_ratio"] = np.mean([results[(s, c, 0.0)]["v_rms"] / results[(s, 0.0, 0.0)]["v_rms"] for s in seeds])
        m["wb_ratio"] = np.mean([results[(s, c, 0.0)]["wb_rms"] / results[(s, 0.0, 0.0)]["wb_rms"] for s in seeds])
        out[c] = m
    return out


def mean_table(means):
    lines = [HEADER]
    for c, m in means.items():
        lines.append(row(c, m, m["v_ratio"], m["wb_ratio"]))
    return "\n".join(lines)


def seed_table(results, seeds):
    lines = [HEADER.replace("| c_sky", "| seed | c_sky").replace("|---|", "|---|---|", 1)]
    for s in seeds:
        for c in C_SKY:
            m, passive = results[(s, c, 0.0)], results[(s, 0.0, 0.0)]
            lines.append(f"| {s} " + row(c, m, m["v_rms"] / passive["v_rms"], m["wb_rms"] / passive["wb_rms"]))
    return "\n".join(lines)


def wheel_table(means):
    """R/Q percentiles per wheelset (mean over seeds)."""
    lines = ["| c_sky (N s/m) | " + " | ".join(f"wheelset {j}: 0.15 % / 99.85 %" for j in range(1, WHEELS + 1)) + " |",
             "|---|" + "---|" * WHEELS]
    for c, m in means.items():
        lines.append(f"| {c:g} | " + " | ".join(f"{lo:.3f} / {hi:.3f}" for lo, hi in zip(m["r_lo"], m["r_hi"])) + " |")
    return "\n".join(lines)


def position_table(means):
    """The rigid body's Wb RMS at its centre and above its bogies (mean over seeds)."""
    lines = ["| c_sky (N s/m) | Wb RMS centre (m/s2) | Wb RMS above bogie 1 (m/s2) | Wb RMS above bogie 2 (m/s2) | "
             "above bogie 1 / centre | above bogie 2 / centre |", "|---|---|---|---|---|---|"]
    for c, m in means.items():
        lines.append(f"| {c:g} | {m['wb_centre']:.4f} | {m['wb_front']:.4f} | {m['wb_rear']:.4f} | "
                     f"{m['wb_front'] / m['wb_centre']:.3f} | {m['wb_rear'] / m['wb_centre']:.3f} |")
    return "\n".join(lines)


def bending_table(results, seed, bending):
    """Seed `seed`'s Wb RMS at the three places, rigid and bending, with ratios to the rigid body at
    the same c_sky and, for skyhook, to the same body passive."""
    frequencies, sky = bending
    lines = ["| f_b (Hz) | c_sky (N s/m) | Wb RMS centre (m/s2) | above bogie 1 (m/s2) | above bogie 2 (m/s2) | "
             "centre / rigid | bogie 1 / rigid | bogie 2 / rigid | centre / passive | bogie 1 / passive | bogie 2 / passive |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for f in (0.0, *frequencies):
        for c in sky:
            m, rigid, passive = results[(seed, c, f)], results[(seed, c, 0.0)], results[(seed, 0.0, f)]
            wb_at = [m[f"wb_{name}"] for name, _ in POSITIONS]
            to_rigid = [m[f"wb_{name}"] / rigid[f"wb_{name}"] for name, _ in POSITIONS]
            to_passive = [m[f"wb_{name}"] / passive[f"wb_{name}"] for name, _ in POSITIONS]
            lines.append(f"| {f:g} | {c:g} | " + " | ".join(f"{x:.4f}" for x in wb_at) + " | "
                         + " | ".join(f"{x:.3f}" for x in to_rigid + to_passive) + " |")
    return "\n".join(lines)


def bending_summary(means, results, seed, bending):
    """What the body's bending changes, in words, from the tables' numbers."""
    frequencies, sky = bending
    p = means[0.0]
    bogies = max(p["wb_front"], p["wb_rear"]) / p["wb_centre"]
    text = (f" At the places passengers sit: the rigid body's Wb RMS above the bogies is up to {bogies:.2f}x its "
            f"centre's (passive), where pitch adds to bounce.")
    ratio = {name: [results[(seed, 0.0, f)][f"wb_{name}"] / results[(seed, 0.0, 0.0)][f"wb_{name}"] for f in frequencies]
             for name, _ in POSITIONS}
    listed = " / ".join(f"{f:g}" for f in frequencies)
    def join(xs):
        return " / ".join(f"{x:.2f}" for x in xs)
    text += (f" With the body bending at f_b = {listed} Hz (seed {seed}, zeta = 0.02) the passive Wb RMS at the "
             f"centre is {join(ratio['centre'])} times the rigid body's, above bogie 1 {join(ratio['front'])} and above "
             f"bogie 2 {join(ratio['rear'])} times: the mode has phi = 1 at the centre and phi(+-a) = -0.51 above the "
             f"bogies, so its motion shows at the centre, in the band where |Wb| is about 1, and hardly above the bogies")
    centre = ratio["centre"]
    if len(centre) > 1:
        falling = all(a > b for a, b in zip(centre, centre[1:]))
        text += ("; the lower f_b, the larger the centre's increase." if falling else
                 "; the centre's increase is not monotonic in f_b.")
    else:
        text += "."
    c = sky[-1]
    if c:
        sky_centre = [results[(seed, c, f)]["wb_centre"] / results[(seed, 0.0, f)]["wb_centre"] for f in frequencies]
        rigid_centre = results[(seed, c, 0.0)]["wb_centre"] / results[(seed, 0.0, 0.0)]["wb_centre"]
        text += (f" Skyhook at c_sky = {c:g} N s/m lowers the centre's Wb RMS to {rigid_centre:.2f} of passive for the "
                 f"rigid body and to {join(sky_centre)} with bending: it senses the rigid motion only (body.v, "
                 f"body.omega) and pushes where phi = -0.51, so the bending it adds at the centre stays less damped.")
    return text


def figure(curves, results, seed, distance, path):
    """Running RMS against distance for every c_sky: the Wb-weighted body acceleration (top), the
    body velocity (middle), and both as ratios to passive (bottom). The acceleration's effect is
    about 10 %, the velocity's about 50 %: lines on one scale would hide the first, and a figure of
    the acceleration alone would hide the second. The legends give each run's RMS."""
    from study.core import plotting as pl
    fig, (top, middle, bottom) = pl.figure(3, 1, width=13, height=10.0, sharex=True)
    colours = dict(zip(C_SKY, ("black", "tab:blue", "tab:red")))
    _, passive_wb, passive_v = curves[0.0]
    on = np.arange(len(passive_wb)) * STEP >= SETTLE
    since = f"from {SETTLE * SPEED:g} m"
    for c in C_SKY:
        name = "passive (c_sky = 0)" if c == 0.0 else f"skyhook, c_sky = {c:g} N s/m"
        xs, wb_run, v_run = curves[c]
        m = results[(seed, c, 0.0)]
        lw = 1.2 if c == 0.0 else 0.8
        top.plot(xs[on], wb_run[on], color=colours[c], lw=lw, label=f"{name}: Wb RMS {m['wb_rms']:.4f} m/s$^2$ {since}")
        middle.plot(xs[on], 1e3 * v_run[on], color=colours[c], lw=lw,
                    label=f"{name}: v RMS {1e3 * m['v_rms']:.1f} mm/s {since}")
        if c:
            bottom.plot(xs[on], wb_run[on] / passive_wb[on], color=colours[c], lw=0.8,
                        label=f"{name}: Wb-weighted a / passive")
            bottom.plot(xs[on], v_run[on] / passive_v[on], color=colours[c], lw=0.8, ls="--",
                        label=f"{name}: body v / passive")
    bottom.axhline(1.0, color="black", lw=1.0, label="passive (c_sky = 0)")
    top.set_ylabel(f"Wb-weighted body a,\nrunning RMS over {RUNNING_RMS:g} s, m/s$^2$")
    middle.set_ylabel(f"body velocity v,\nrunning RMS over {RUNNING_RMS:g} s, mm/s")
    bottom.set_ylabel("running RMS / passive (-)")
    bottom.set_xlabel("train front position along the line, km")
    for ax in (top, middle, bottom):
        pl.legend_outside(ax)
    pl.caption(fig, f"A ride over {distance / 1e3:g} km: Wb-weighted (ISO 2631-4) acceleration and velocity of the "
               "body of vehicle 1, passive vs skyhook (TrainTrack.fmu + Skyhook.fmu)", SPEED,
               "two-way Hertz, kH = 1.4e8 N/m", f"endless track: window with 30 m margins, {ELEMENT:g} m elements",
               f"\nGerman high-interference profile 1-200 m, seed {seed}; running RMS over {RUNNING_RMS:g} s "
               f"({RUNNING_RMS * SPEED:g} m), centred, {since} on")
    pl.savefig(fig, path)


def intro(seeds, distance, q, extent):
    return (f"One vehicle at {SPEED:g} m/s over {distance / 1e3:g} km of the German high-interference rail profile "
            f"(wavelengths 1-200 m, rail.psd.length = {PSD_LENGTH:g} m so nothing repeats; seeds "
            f"{', '.join(map(str, seeds))}) on the endless track (track.extent = {extent}: a window of {ELEMENT:g} m elements "
            f"with the default 30 m margins travels with the train; continuous support), two-way Hertz contact. "
            f"TrainTrack.fmu + Skyhook.fmu in a plain fmpy loop, 1 ms communication steps; Skyhook "
            f"F = c_sky (v_body above the bogie), |F| <= {F_MAX / 1e3:g} kN. Statistics from t = {SETTLE:g} s "
            f"({SETTLE * SPEED:g} m) on: the start is the static equilibrium, the body and the Wb filter start at rest. "
            f"Wb: ISO 2631-4 / EN 12299 with ISO 8041's parameters, bilinear biquads prewarped at their corners "
            f"(study/ride/wb.py). R/Q: wheelset[j].R is the reaction under wheelset j (both wheels: per axle) and Q = "
            f"g (Mc/4 + Mt/2 + Mw) = {q / 1e3:.1f} kN the static axle load; the planar model has no roll, so each wheel carries R/2 "
            f"of Q/2 and the per-wheel ratio is the same number. Percentiles of the 1 kHz samples; the table gives "
            f"the lowest 0.15 % and min over the four wheelsets and the highest 99.85 % and max.")


def summary(means):
    """The findings in words, from the mean table's numbers."""
    p, hi = means[0.0], means[C_SKY[-1]]
    shift = max(np.abs(means[c][k] - p[k]).max() for c in C_SKY for k in ("r_lo", "r_hi"))
    return (f"Findings: skyhook at c_sky = {C_SKY[1]:g} / {C_SKY[2]:g} N s/m lowers the body velocity RMS to "
            f"{means[C_SKY[1]]['v_ratio']:.2f} / {hi['v_ratio']:.2f} of passive, but the Wb-weighted acceleration "
            f"only to {means[C_SKY[1]]['wb_ratio']:.2f} / {hi['wb_ratio']:.2f} (the raw RMS to "
            f"{means[C_SKY[1]]['a_rms'] / p['a_rms']:.2f} / {hi['a_rms'] / p['a_rms']:.2f}): it damps the body's "
            f"motion below {LOW_BAND[1]:g} Hz, where |Wb| is about 0.39 (body a there: "
            f"{means[C_SKY[1]]['a_low'] / p['a_low']:.2f} / {hi['a_low'] / p['a_low']:.2f} of passive), far more "
            f"than the {MID_BAND[0]:g}-{MID_BAND[1]:g} Hz content Wb weighs most "
            f"({means[C_SKY[1]]['a_mid'] / p['a_mid']:.2f} / {hi['a_mid'] / p['a_mid']:.2f}). "
            f"Wb / raw is {p['wb_rms'] / p['a_rms']:.2f} passive and rises with c_sky for the same reason. The "
            f"wheel loads are the rail's: R/Q's 0.15 % and 99.85 % percentiles move by at most {shift:.3f} with "
            f"c_sky (passive {p['r_lo'].min():.2f} to {p['r_hi'].max():.2f}).")


def write_outputs(results, curves, seeds, distance, out, extent, bending):
    """The report and the findings; `extent`: the FMU's code of the endless track (its text names it)."""
    means = mean_over_seeds(results, seeds)
    text = intro(seeds, distance, next(iter(results.values()))["q"], extent)
    mean_part = f"Mean over {len(seeds)} seed(s) (ratios to passive per seed, then averaged):\n\n{mean_table(means)}"
    seed_part = f"Per seed:\n\n{seed_table(results, seeds)}"
    wheel_part = f"R/Q per wheelset (mean over seeds):\n\n{wheel_table(means)}"
    position_part = (f"Wb RMS at the rigid body's centre and above its bogies (xi = +-a), averaged over the seeds:\n\n"
                     f"{position_table(means)}")
    bending_part = (f"Wb RMS with the car body bending (model.md 3: f_b, zeta = 0.02), seed {seeds[0]}, at the centre "
                    f"and above the bogies; ratios to the rigid body at the same c_sky and to the same body passive:\n\n"
                    f"{bending_table(results, seeds[0], bending)}")
    text += " " + summary(means) + bending_summary(means, results, seeds[0], bending)
    check = max(abs(m["wb_fft"] / m["wb_rms"] - 1) for m in results.values())
    start = max(np.abs(m["r0"] / m["q"] - 1).max() for m in results.values())
    text += (f" Checks: weighting the same stretches in the frequency domain with the exact analogue |Wb| "
             f"gives Wb RMS within {100 * check:.2f} % of the time-domain filter's (worst run); |R/Q - 1| at t = 0 "
             f"is at most {start:.1e} over every wheelset and run (the static start of model.md 2d).")
    figure(curves, results, seeds[0], distance, os.path.join(out, "ride_wb_distance.png"))
    with open(os.path.join(out, "ride.md"), "w") as f:
        f.write(f"# A ride over a line: passive vs skyhook\n\n{text}\n\n{mean_part}\n\n{seed_part}\n\n{wheel_part}\n\n"
                f"{position_part}\n\n{bending_part}\n\n![](ride_wb_distance.png)\n")
    with open(os.path.join(out, "ride_findings.md"), "w") as f:
        f.write(f"{text}\n\n{mean_part}\n\n{seed_part}\n\n{wheel_part}\n\n{position_part}\n\n{bending_part}\n")
    return mean_table(means)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", required=True)
    p.add_argument("--skyhook", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--quick", action="store_true", help=f"{QUICK_DISTANCE:g} m and seed 1 only")
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    seeds, distance = (QUICK_SEEDS, QUICK_DISTANCE) if a.quick else (SEEDS, DISTANCE)
    bending = (QUICK_BENDING, QUICK_BENDING_C_SKY) if a.quick else (BENDING, BENDING_C_SKY)
    started = time.perf_counter()
    results, curves = run_all(os.path.abspath(a.fmu), os.path.abspath(a.skyhook), seeds, distance, a.workers, bending)
    extent = code_of(code_tables(a.fmu), "track.extent", ENDLESS)
    table = write_outputs(results, curves, seeds, distance, a.out, extent, bending)
    print(f"[ride] {len(results)} closed-loop runs in {time.perf_counter() - started:.0f} s, mean over seeds:\n{table}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
