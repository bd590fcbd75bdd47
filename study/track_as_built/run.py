#!/usr/bin/env python3
"""The track as built: the paper's continuous track against the two-layer and three-layer discrete
tracks (track.support 1, 2, 3; docs/track.md), through the TrainTrack FMU.

    python -m study.track_as_built.run --fmu target/fmu/TrainTrack.fmu --out out [--quick] [--jobs N]
    python -m study.track_as_built.run --out out --from-results      (rewrite the report and figures only)

1. Sleeper passing: the contact force's RMS and the peak rail-seat load against speed, smooth rail.
2. Dipped joints (nonlinear Hertz, 5/10/20 mrad total angle, 2 m ramps, rounded over 0.02 m so that
   P1 stays): P1 and P2 against a damped single-mass model of each track (study/track_as_built/fe.py) and
   Jenkins' formula; one more track set to the British Rail data behind Jenkins' formula.
3. A 50 mm wheel flat with the nonlinear law, rounded (l^2 / (16 R)) and fresh (l^2 / (8 R)).
4. The Timoshenko rail (track.rail = 2, model.md 2f) against the Euler-Bernoulli rail of 1 and 2: sleeper
   passing and P1, P2 at the 10 mrad joint on every support, on the element length of the Euler-Bernoulli
   runs' finest mesh.

Forces: the FMU's R and P are per axle (both wheels); per wheel is half (the literature's and the
detectors' unit). Runs go to `--jobs` worker processes (default 2); each run is independent and the
results are taken in submission order, so the report does not depend on the number of workers.
Writes DIR/track_as_built.md (the report), DIR/track_as_built_findings.md (docs/results.md's block)
and DIR/asbuilt_*.png."""

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace

# One BLAS thread per process: the workers already fill the cores, and the dense solves of the
# single-mass fits run 10x slower when OpenBLAS's threads compete with them (set before numpy loads).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

from study.core.cli import rewritten_from_results, save_and_write, study_arguments
from study.core.fmu import CONTINUOUS, FRESH, NONLINEAR, ROUNDED, THREE_LAYER, TIMOSHENKO, TWO_LAYER, Model, code_of
from study.core.progress import Heartbeat
from study.track_as_built import fe, report

# The supports and flat depths the study compares, by the FMU's names (Config.code gives the codes).
SUPPORTS = (CONTINUOUS, TWO_LAYER, THREE_LAYER)
RESULTS_PICKLE = "track_as_built_results.pkl"   # (parameters, config, results) of the last run


@dataclass(frozen=True)
class Config:
    """The run set; lengths in m, speeds in m/s, angles in rad. `codes`: the FMU's code tables
    (with_codes), from which the runs take the codes of the names they use."""
    name: str
    passing_speeds: tuple
    joint_speeds: tuple
    joint_angles: tuple
    flat_speeds: tuple
    br_angle: float = 0.01
    joint_x: float = 50.0
    joint_ramp: float = 2.0
    joint_smoothing: float = 0.02     # short enough for P1: the wheel passes it in 1 ms at 20 m/s
    joint_lead: float = 15.0          # axle 1 starts this far before the joint's first ramp
    flat_length: float = 0.05
    # Axle 1 starts `*_lead` before its window, all four axles on the track (axle 4 is 20 m behind),
    # from the equilibrium start (model.md 2d): no section-entry transient inside a window.
    flat_window: tuple = (25.0, 36.0)  # axle 1's span of the peak (4 impacts, 2 pi R = 2.70 m apart)
    flat_lead: float = 2.5
    passing_window: tuple = (25.0, 80.0)
    passing_lead: float = 2.5
    # Sleeper passing converges only on a finer mesh than the impacts (docs/convergence-discrete.md):
    # 8 elements per bay; the continuous track on 800 elements, where its line is element passing at
    # v / h, a mesh effect (physically zero), shown as such.
    passing_per_bay: int = 8
    passing_continuous_elements: int = 800
    kinds: tuple = (ROUNDED, FRESH)   # wheel.flat.kind
    # The Timoshenko rail's runs: its default mesh (track.sleeper.elements = 2, each element split into
    # 4: 8 per bay) is the Euler-Bernoulli passing runs' element length; on the continuous track the
    # passing runs' 800 elements are 200 split into 4. Its joint: the middle angle.
    timoshenko_per_bay: int = 2
    timoshenko_continuous_elements: int = 200
    timoshenko_angle: float = 0.01
    codes: dict = field(default_factory=dict)

    def with_codes(self, model):
        for support in SUPPORTS:
            model.code("track.support", support)
        for kind in self.kinds:
            model.code("wheel.flat.kind", kind)
        model.code("track.rail", TIMOSHENKO)
        return replace(self, codes=model.codes)

    def timoshenko(self):
        """The parameters of a Timoshenko-rail run: the rail and its mesh."""
        return {"track.rail": self.code("track.rail", TIMOSHENKO), "track.sleeper.elements": self.timoshenko_per_bay,
                "track.elements": self.timoshenko_continuous_elements}

    def code(self, variable, name):
        return code_of(self.codes, variable, name)

    def passing_mesh(self, p):
        """The parameters p with the sleeper-passing runs' meshes."""
        return dict(p, **{"track.sleeper.elements": self.passing_per_bay,
                          "track.elements": self.passing_continuous_elements})

    def law(self):
        """The contact law of every run: nonlinear Hertz, the FMU's code."""
        return self.code("contact", NONLINEAR)


FULL = Config("full", passing_speeds=(30.0, 60.0, 90.0, 120.0), joint_speeds=(20.0, 40.0, 60.0),
              joint_angles=(0.005, 0.01, 0.02), flat_speeds=(10.0, 30.0, 60.0, 90.0, 120.0))
QUICK = Config("quick", passing_speeds=(30.0, 90.0), joint_speeds=(40.0,), joint_angles=(0.01,),
               flat_speeds=(30.0, 90.0))



# ---- the runs (one worker process each; the FMU is extracted once and shared) ------------------

_WORKER = {}


def _init_worker(fmu_path, fmu_dir):
    _WORKER["md"] = read_model_description(fmu_path)
    _WORKER["dir"] = fmu_dir


def simulate(job):
    """One FMU run: job = (params, stop, dt, outputs); the sampled outputs as {name: array}."""
    params, stop, dt, outputs = job
    start = dict(params, **{"solver.dt": dt})
    r = simulate_fmu(_WORKER["dir"], model_description=_WORKER["md"], start_values=start, stop_time=stop,
                     output_interval=dt, output=list(outputs), validate=False)
    return {name: np.asarray(r[name]) for name in ("time",) + tuple(outputs)}


class Runner:
    """Runs jobs on `jobs` worker processes. `submit` queues them at once (the pool works while the
    caller computes); `collect` returns their results in the jobs' order."""

    def __init__(self, fmu_path, jobs):
        self.pool = ProcessPoolExecutor(max_workers=jobs, initializer=_init_worker,
                                        initargs=(fmu_path, extract(fmu_path)))

    def submit(self, jobs):
        return [self.pool.submit(simulate, j) for j in jobs]

    def collect(self, label, futures):
        with Heartbeat(f"[track as built] {label}", total=len(futures),
                       start=f"[track as built] {label}: collecting {len(futures)} runs") as hb:
            results = []
            for f in futures:
                results.append(f.result())
                hb.done()
        return results


def axle1_at(r, x):
    """The time axle 1 passes route position x (interpolated between samples)."""
    return float(np.interp(x, r["vehicle[1].wheelset[1].x"], r["time"]))


def x0_for_axle1(md_params, axle1_x):
    """train.x0 that puts axle 1 at axle1_x at t = 0: the front is half a vehicle minus a + b ahead
    (model.md 3: bogie pivots at +-a from the body centre, axles at +-b from a pivot)."""
    return axle1_x + md_params["vehicle.length"] / 2 - md_params["vehicle.a"] - md_params["vehicle.b"]


# ---- 1. sleeper passing ----------------------------------------------------------------------------

PASSING_OUTPUTS = ("vehicle[1].wheelset[1].P", "vehicle[1].wheelset[1].x", "probe[2].railseat.F")


def passing_cases(p, cfg):
    """((support, speed), job) of every sleeper-passing run."""
    lo, hi = cfg.passing_window
    mesh = ({"track.elements": cfg.passing_continuous_elements}, {"track.sleeper.elements": cfg.passing_per_bay})
    return [((s, v), ({"contact": cfg.law(), "vehicles": 1, "speed": v, "track.support": cfg.code("track.support", s),
                       "probe[2].x": 50.0, **mesh[s != CONTINUOUS],
                       "train.x0": x0_for_axle1(p, lo - cfg.passing_lead)}, (hi - lo + cfg.passing_lead + 0.5) / v,
                      1e-4, PASSING_OUTPUTS))
            for s in SUPPORTS for v in cfg.passing_speeds]


def passing_rms(r, cfg):
    """The RMS of axle 1's contact force about its mean while it runs through the passing window."""
    lo, hi = cfg.passing_window
    x = r["vehicle[1].wheelset[1].x"]
    force = r["vehicle[1].wheelset[1].P"][(x > lo) & (x < hi)]
    return float(np.sqrt(np.mean((force - force.mean()) ** 2)))


def sleeper_passing(cases, results, p, cfg):
    rows = []
    for ((s, v), _), r in zip(cases, results):
        rms = passing_rms(r, cfg)
        rows.append({"support": s, "speed": v, "rms": rms, "seat": float(np.max(r["probe[2].railseat.F"])),
                     "f_passing": v / p["track.sleeper.spacing"]})
    return rows


# ---- 2. dipped joints ------------------------------------------------------------------------------

def br_track(p, cfg, m_w):
    """The continuous track fitted to Jenkins' data doubled for both rails: EI of two BR rails, and
    track.k, track.m, track.c such that its single mass at the joint is (2 K, 2 M_t, 2 C)."""
    q = dict(p, **{"track.EI": 2 * fe.BR_RAIL_PER_RAIL["EI"], "track.m": 2 * fe.BR_RAIL_PER_RAIL["m"]})
    target = (2 * fe.JENKINS_PER_WHEEL["K"], 2 * fe.JENKINS_PER_WHEEL["M_t"], 2 * fe.JENKINS_PER_WHEEL["C"])
    fitted, achieved = fe.fit_continuous_track(q, cfg.joint_x, m_w, target)
    overrides = {name: fitted[name] for name in ("track.EI", "track.m", "track.k", "track.c")}
    return overrides, achieved


def joint_tracks(p, cfg, m_w):
    """name -> (support, parameter overrides, single-mass fit (K, M_t, C, f2)) of every track."""
    tracks = {s: (s, {}, fe.single_mass_fit(p, s, cfg.joint_x, m_w)) for s in SUPPORTS}
    overrides, achieved = br_track(p, cfg, m_w)
    tracks["BR"] = (CONTINUOUS, overrides, achieved)
    return tracks


def joint_cases(cfg):
    """(track, angle, speed) of every joint run: all angles on the three supports, one on BR."""
    cases = [(s, a, v) for s in SUPPORTS for a in cfg.joint_angles for v in cfg.joint_speeds]
    return cases + [("BR", cfg.br_angle, v) for v in cfg.joint_speeds]


def joint_job(p, cfg, track, angle, v):
    support, overrides, (_, _, _, f2) = track
    joint = {"rail.joint.angle": angle, "rail.joint.x": cfg.joint_x, "rail.joint.length": cfg.joint_ramp,
             "rail.joint.smoothing": cfg.joint_smoothing}
    start = cfg.joint_x - cfg.joint_ramp - cfg.joint_lead
    params = dict({"contact": cfg.law(), "vehicles": 1, "speed": v, "track.support": cfg.code("track.support", support),
                   "train.x0": x0_for_axle1(p, start)}, **joint, **overrides)
    stop = (cfg.joint_x - start) / v + 0.6 / f2
    dt = min(5e-5, cfg.joint_smoothing / (10 * v))  # the FMU refuses v dt > l / 10 for the shortest feature
    return params, stop, dt, ("vehicle[1].wheelset[1].R", "vehicle[1].wheelset[1].x")


def peaks(r, cfg, v):
    """P1: the largest R within 2 ms after axle 1 reaches the joint (from half the rounding
    before it); P2: the largest R after that."""
    t, R = r["time"], r["vehicle[1].wheelset[1].R"]
    t_j = axle1_at(r, cfg.joint_x)
    p1 = float(np.max(R[(t > t_j - 0.5 * cfg.joint_smoothing / v) & (t < t_j + 2e-3)]))
    return p1, float(np.max(R[t >= t_j + 2e-3]))


def dipped_joints(p, cfg, tracks, results):
    m_w = p["vehicle.Mw"]
    q = p["g"] * (p["vehicle.Mc"] / 4 + p["vehicle.Mt"] / 2 + m_w)
    joint = fe.joint_r_xx(1.0, cfg.joint_x, cfg.joint_ramp, cfg.joint_smoothing)
    kink = fe.kink_r_xx(1.0, cfg.joint_x, cfg.joint_smoothing)
    unit = {}     # the single mass's P2 - Q per radian (it is linear in the angle): at the joint, and
    #               at its middle kink alone with and without damping (what Jenkins' factor models)
    rows = []
    for (name, angle, v), r in zip(joint_cases(cfg), results):
        k, m_t, c, f2 = tracks[name][2]
        if (name, v) not in unit:
            unit[(name, v)] = [fe.single_mass_p2(k, m_t, damping, m_w, shape, v, cfg.joint_x, 0.6 / f2)
                               for shape, damping in ((joint, c), (kink, c), (kink, 0.0))]
        p1, p2 = peaks(r, cfg, v)
        at_joint, kink_damped, kink_undamped = unit[(name, v)]
        rows.append({"track": name, "angle": angle, "speed": v, "p1": p1, "p2": p2,
                     "single_mass": q + angle * at_joint, "kink_damping": kink_damped / kink_undamped,
                     "jenkins": fe.jenkins_p2(q, angle, v, m_w, k, m_t, c)})
    return {"q": q, "m_w": m_w, "tracks": {n: t[2] for n, t in tracks.items()},
            "br": tracks["BR"][1], "rows": rows}


# ---- 3. wheel flat ---------------------------------------------------------------------------------

def flat_cases(p, cfg):
    """((support, kind, speed), job) of every wheel-flat run."""
    lo, hi = cfg.flat_window
    return [((s, kind, v), ({"contact": cfg.law(), "vehicles": 1, "speed": v, "track.support": cfg.code("track.support", s),
                             "wheel.flat.length": cfg.flat_length, "wheel.flat.axle": 1,
                             "wheel.flat.kind": cfg.code("wheel.flat.kind", kind),
                             "train.x0": x0_for_axle1(p, lo - cfg.flat_lead)}, (hi - lo + cfg.flat_lead + 0.5) / v,
                            min(1e-4, cfg.flat_length / (20 * v)), ("vehicle[1].wheelset[1].R", "vehicle[1].wheelset[1].x")))
            for s in SUPPORTS for kind in cfg.kinds for v in cfg.flat_speeds]


def wheel_flats(cases, results, cfg):
    lo, hi = cfg.flat_window
    rows = []
    for ((s, kind, v), job), r in zip(cases, results):
        x = r["vehicle[1].wheelset[1].x"]
        R = r["vehicle[1].wheelset[1].R"][(x > lo) & (x < hi)]
        rows.append({"support": s, "kind": kind, "speed": v, "peak": float(R.max()), "min": float(R.min()),
                     "dt": job[2]})
    return rows


# ---- 4. the Timoshenko rail ------------------------------------------------------------------------

def timoshenko_jobs(p, cfg, tracks):
    """The Timoshenko rail's passing runs (the passing cases' jobs on its rail and mesh), then its joint
    runs (the joint jobs at the middle angle, likewise)."""
    rail = cfg.timoshenko()
    passing = [(dict(job[0], **rail),) + job[1:] for _, job in passing_cases(p, cfg)]
    joints = []
    for s in SUPPORTS:
        for v in cfg.joint_speeds:
            job = joint_job(p, cfg, tracks[s], cfg.timoshenko_angle, v)
            joints.append((dict(job[0], **rail),) + job[1:])
    return passing, joints


def rail_comparison(p, cfg, results, passing, joints):
    """Euler-Bernoulli against Timoshenko: passing RMS per (support, speed), P1 and P2 per (support, speed)."""
    rms = [passing_rms(r, cfg) for r in passing]
    rows = [dict(eb, rms_t=t) for eb, t in zip(results["passing"], rms)]
    joint_rows = []
    timoshenko = iter(joints)
    for s in SUPPORTS:
        for v in cfg.joint_speeds:
            eb = next(r for r in results["joints"]["rows"]
                      if (r["track"], r["angle"], r["speed"]) == (s, cfg.timoshenko_angle, v))
            p1, p2 = peaks(next(timoshenko), cfg, v)
            joint_rows.append({"support": s, "speed": v, "p1": eb["p1"], "p2": eb["p2"], "p1_t": p1, "p2_t": p2})
    return {"passing": rows, "joints": joint_rows}


def run_all(runner, p, cfg):
    """Every run: those that need no fit are queued first, so the workers run them while this
    process fits the single masses (the joint runs' stop times need their f2)."""
    passing, flats = passing_cases(p, cfg), flat_cases(p, cfg)
    queued = [runner.submit([job for _, job in cases]) for cases in (passing, flats)]
    # Every worker is forked by now (the pool starts them on the first submits): a heartbeat's
    # thread may run. The next submit comes after this heartbeat has stopped.
    with Heartbeat("[track as built] single-mass fits", unit=None,
                   start="[track as built] fitting the single-mass model of each track while the runs go on"):
        tracks = joint_tracks(p, cfg, p["vehicle.Mw"])
    joints = runner.submit([joint_job(p, cfg, tracks[t], a, v) for t, a, v in joint_cases(cfg)])
    rail_passing, rail_joints = (runner.submit(jobs) for jobs in timoshenko_jobs(p, cfg, tracks))
    results = {"passing": sleeper_passing(passing, runner.collect("sleeper passing", queued[0]), p, cfg),
               "flats": wheel_flats(flats, runner.collect("wheel flats", queued[1]), cfg)}
    joint_results = runner.collect("dipped joints", joints)
    with Heartbeat("[track as built] P2 predictions", unit=None,
                   start="[track as built] the single mass's and Jenkins' P2 at each joint"):
        results["joints"] = dipped_joints(p, cfg, tracks, joint_results)
    results["rail"] = rail_comparison(p, cfg, results, runner.collect("Timoshenko rail, sleeper passing", rail_passing),
                                      runner.collect("Timoshenko rail, dipped joints", rail_joints))
    return results


def main():
    a = study_arguments(__doc__, RESULTS_PICKLE).parse_args()
    if rewritten_from_results(a, RESULTS_PICKLE, report.write, "[track as built]", "track_as_built.md"):
        return 0
    started = time.time()
    model = Model.load(a.fmu, None)
    cfg, p = (QUICK if a.quick else FULL).with_codes(model), model.start
    runner = Runner(a.fmu, a.jobs)
    results = run_all(runner, p, cfg)
    runner.pool.shutdown()
    save_and_write(a.out, RESULTS_PICKLE, (p, cfg, results), report.write, "[track as built]")
    print(f"[track as built] {a.out}/track_as_built.md written in {time.time() - started:.0f} s "
          f"({a.jobs} worker processes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
