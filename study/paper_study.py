#!/usr/bin/env python3
"""Reproduce the study of "Two-way Hertzian spring in numerical analysis of coupled train-track
system vibrations" through the TrainTrack FMU (fmpy).

    python study/paper_study.py --fmu target/fmu/TrainTrack.fmu --out out [--quick] [--jobs N]

Writes DIR/csv/<run>.csv (every run), DIR/fig4..fig9 PNGs, DIR/report.md and DIR/findings.md.
All variable names are looked up in the FMU's modelDescription (no value references here)."""

import argparse
import os
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402

import analysis as an  # noqa: E402

# Axle positions behind the front of a vehicle (model.md section 3) and the vehicle length.
AXLES = (2.5, 5.0, 20.0, 22.5)
VEH_LEN = 25.0
CONTACT_HERTZ, CONTACT_RIGID = 1, 2


@dataclass
class Config:
    name: str
    length: float
    elements: int
    vehicles: int
    speeds: list
    kHs: list
    base_kH: float
    mesh_speed: float
    mesh_elements: list          # the first one is the main-set mesh
    output_interval: float
    fixed_stop: float = None     # None: (L + train length)/v + 1 s
    dt: float = 1e-4
    extra: dict = field(default_factory=dict)

    @property
    def train_length(self):
        return self.vehicles * VEH_LEN

    def stop_time(self, v):
        if self.fixed_stop is not None:
            return self.fixed_stop
        return (self.length + self.train_length) / v + 1.0

    @property
    def fig_speed(self):       # figures 4-7 (the paper shows 30 m/s)
        return self.speeds[0]

    @property
    def kh_speed(self):        # figures 8-9 (the paper shows 60 m/s)
        return self.speeds[1] if len(self.speeds) > 1 else self.speeds[0]


FULL = Config(name="full", length=100.0, elements=200, vehicles=8, speeds=[30.0, 60.0, 90.0],
              kHs=[1.4e7, 1.4e8, 1.4e9], base_kH=1.4e8, mesh_speed=30.0,
              mesh_elements=[200, 800], output_interval=2e-4)
QUICK = Config(name="quick", length=30.0, elements=60, vehicles=1, speeds=[30.0, 60.0],
               kHs=[1.4e7, 1.4e8], base_kH=1.4e8, mesh_speed=60.0,
               mesh_elements=[60, 120], output_interval=1e-3, fixed_stop=1.5)


@dataclass
class Run:
    name: str
    speed: float
    contact: int
    kH: float
    elements: int

    @property
    def label(self):
        return "rigid" if self.contact == CONTACT_RIGID else f"Hertz kH={self.kH:.1e} N/m"


def run_name(speed, contact, kH, elements):
    c = "rigid" if contact == CONTACT_RIGID else "hertz" + f"{kH:.1e}".replace("e+0", "e").replace("e+", "e")
    return f"v{int(round(speed)):02d}_{c}_e{elements}"


def scenarios(cfg):
    runs = []
    for v in cfg.speeds:
        runs.append(Run(run_name(v, CONTACT_RIGID, 0.0, cfg.elements), v, CONTACT_RIGID, cfg.base_kH,
                        cfg.elements))
        for kH in cfg.kHs:
            runs.append(Run(run_name(v, CONTACT_HERTZ, kH, cfg.elements), v, CONTACT_HERTZ, kH,
                            cfg.elements))
    for ne in cfg.mesh_elements[1:]:
        for contact in (CONTACT_HERTZ, CONTACT_RIGID):
            runs.append(Run(run_name(cfg.mesh_speed, contact, cfg.base_kH, ne), cfg.mesh_speed, contact,
                            cfg.base_kH, ne))
    return runs


def output_names(md, vehicles):
    """The outputs the study needs: probes, everything of vehicle 1, P of every axle, train front."""
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    want = []
    for n in names:
        if n.startswith("probe[") or n == "train.x_front" or n.startswith("vehicle[1]."):
            want.append(n)
        elif n.startswith("vehicle[") and n.endswith(".P"):
            i = int(n[len("vehicle["):n.index("]")])
            if i <= vehicles:
                want.append(n)
    return want


def start_values(cfg, run):
    L = cfg.length
    sv = {"speed": run.speed, "contact": run.contact, "kH": run.kH, "vehicles": cfg.vehicles,
          "track.length": L, "track.elements": run.elements, "train.x0": 0.0, "solver.dt": cfg.dt,
          "probe[1].x": 0.25 * L, "probe[2].x": 0.5 * L, "probe[3].x": 0.75 * L}
    return sv


def _worker(args):
    unzipdir, md_path, cfg, run, outputs, csv_dir, units = args
    md = read_model_description(md_path)
    t0 = time.perf_counter()
    res = simulate_fmu(unzipdir, validate=False, model_description=md, start_time=0.0,
                       stop_time=cfg.stop_time(run.speed), output_interval=cfg.output_interval,
                       start_values=start_values(cfg, run), output=outputs)
    sim_s = time.perf_counter() - t0
    cols = ["time"] + outputs
    data = np.column_stack([np.asarray(res[c], dtype=float) for c in cols])
    header = ",".join(f"{c} [{units.get(c) or '1'}]" for c in cols)
    np.savetxt(os.path.join(csv_dir, run.name + ".csv"), data, delimiter=",", header=header,
               comments="", fmt="%.9g")
    return run.name, cols, data, sim_s, time.perf_counter() - t0


class Result:
    """One run's recorded outputs: r['probe[1].a'] -> ndarray."""

    def __init__(self, run, cols, data):
        self.run = run
        self.cols = {c: i for i, c in enumerate(cols)}
        self.data = data

    def __getitem__(self, name):
        return self.data[:, self.cols[name]]

    def has(self, name):
        return name in self.cols

    @property
    def t(self):
        return self["time"]


def run_all(cfg, fmu, out, jobs):
    csv_dir = os.path.join(out, "csv")
    os.makedirs(csv_dir, exist_ok=True)
    md = read_model_description(fmu)
    units = {v.name: v.unit for v in md.modelVariables}
    units["time"] = "s"
    outputs = output_names(md, cfg.vehicles)
    runs = scenarios(cfg)
    tmp = tempfile.mkdtemp(prefix="traintrack_study_")
    unzipdir = extract(fmu, unzipdir=os.path.join(tmp, "fmu"))
    md_path = os.path.join(unzipdir, "modelDescription.xml")
    results = {}
    t_start = time.perf_counter()
    print(f"[study] {cfg.name}: {len(runs)} runs, {len(outputs)} outputs each, "
          f"output interval {cfg.output_interval:g} s, {jobs} parallel job(s)", flush=True)
    try:
        tasks = [(unzipdir, md_path, cfg, r, outputs, csv_dir, units) for r in runs]
        by_name = {r.name: r for r in runs}
        done = 0
        with ProcessPoolExecutor(max_workers=jobs) as ex:
            futs = [ex.submit(_worker, a) for a in tasks]
            for f in as_completed(futs):
                name, cols, data, sim_s, tot_s = f.result()
                done += 1
                results[name] = Result(by_name[name], cols, data)
                r = by_name[name]
                print(f"[study] run {done}/{len(runs)} {name}: v={r.speed:g} m/s, {r.label}, "
                      f"{r.elements} elements, t_stop={cfg.stop_time(r.speed):.3f} s: "
                      f"{sim_s:.1f} s simulate + {tot_s - sim_s:.1f} s CSV "
                      f"(elapsed {time.perf_counter() - t_start:.0f} s)", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return results, time.perf_counter() - t_start


def load_csv(cfg, out):
    results = {}
    for r in scenarios(cfg):
        path = os.path.join(out, "csv", r.name + ".csv")
        with open(path) as f:
            cols = [h.rsplit(" [", 1)[0] for h in f.readline().strip().split(",")]
        results[r.name] = Result(r, cols, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2))
        print(f"[study] loaded {path}", flush=True)
    return results


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", required=True, help="path to TrainTrack.fmu")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--quick", action="store_true", help="tiny scenario for the tests (seconds)")
    p.add_argument("--from-csv", action="store_true",
                   help="do not simulate: re-analyse the CSVs of an earlier run in DIR/csv")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="parallel simulations (default: min(2, CPUs))")
    a = p.parse_args(argv)
    if not a.from_csv and not os.path.isfile(a.fmu):
        p.error(f"FMU not found: {a.fmu} (build it with `make fmu`)")
    cfg = QUICK if a.quick else FULL
    os.makedirs(a.out, exist_ok=True)
    if a.from_csv:
        results, wall = load_csv(cfg, a.out), 0.0
    else:
        results, wall = run_all(cfg, a.fmu, a.out, max(1, a.jobs))
    import figures
    import report
    t0 = time.perf_counter()
    figs = figures.make_all(cfg, results, a.out)
    print(f"[study] figures: {len(figs)} PNGs ({time.perf_counter() - t0:.1f} s)", flush=True)
    report.write(cfg, results, a.out, figs, wall)
    print(f"[study] wrote {os.path.join(a.out, 'report.md')} and findings.md; "
          f"total {time.perf_counter() - t0 + wall:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
