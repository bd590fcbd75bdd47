"""The track-changes study's report (DIR/track_changes.md), its findings block for docs/results.md
(DIR/track_changes_findings.md) and figures (study/track_changes/figures.py). Every number comes from the
runs; no wall time goes into a file (a rerun must leave `git status` clean)."""

import os

import numpy as np

from study.core.fmu import THREE_LAYER, TWO_LAYER
from study.track_changes import figures
from study.track_changes.run import LAYER, OFF, ONTO

NAMES = {TWO_LAYER: "two-layer (pads, sleepers, substructure)", THREE_LAYER: "three-layer (pads, sleepers, ballast, subgrade)"}
SHORT = figures.TITLES
# Lundqvist and Dahlberg (2005): one hanging sleeper, 1 mm gap: the sleeper-ballast force at the adjacent
# sleeper +70 %, the adjacent sleeper's displacement +40 %.
LUNDQVIST = {"dF": 0.70, "dz": 0.40}
SOURCE = ("A. Lundqvist, T. Dahlberg, \"Load impact on railway track due to unsupported sleepers\", Proc. IMechE "
          "Part F: J. Rail and Rapid Transit 219 (2005), pp. 67-77")


def pct(x):
    """+12 %; a value that rounds to 0 is +0 % (no -0)."""
    return f"{round(100 * x) + 0:+d} %"


def kn(x):
    return f"{x / 1e3:.1f}"


def span(values, fmt=pct):
    lo, hi = min(values), max(values)
    return fmt(lo) if fmt(lo) == fmt(hi) else f"{fmt(lo)} to {fmt(hi)}"


def speeds_text(speeds):
    steps = {b - a for a, b in zip(speeds, speeds[1:])}
    if len(steps) == 1:
        return f"{min(speeds):g}-{max(speeds):g} m/s in steps of {steps.pop():g}"
    return ", ".join(f"{v:g}" for v in speeds[:-1]) + (" and " if len(speeds) > 1 else "") + f"{speeds[-1]:g} m/s"


def support_stiffness(p, support, factor=1.0):
    """The static stiffness of one sleeper's support, pad and layers in series, N/m, with the
    transition's layer times `factor`."""
    layers = {TWO_LAYER: ("pad.k", "substructure.k"), THREE_LAYER: ("pad.k", "ballast.k", "subgrade.k")}[support]
    return 1.0 / sum(1.0 / (p[f"track.{name}"] * (factor if name == LAYER[support] else 1.0)) for name in layers)


def setup(p, cfg):
    q = p["g"] * (p["vehicle.Mc"] / 4 + p["vehicle.Mt"] / 2 + p["vehicle.Mw"])
    return [f"Every run: one vehicle (the FMU's defaults, static load {q / 2e3:.1f} kN per wheel), "
            "track.contact = nonlinear Hertz, the endless track (track.extent = 2, the window, margin "
            f"{p['track.window.margin']:g} m), the default rail (Euler-Bernoulli) on sleepers every "
            f"{p['track.sleeper.spacing']:g} m, mesh {figures.mesh_text(p, cfg)} (section 1.3 checks it), a smooth "
            "rail, the start in static equilibrium (model.md 2d). The changes are `track.route` files "
            "(model.md 2e), written by the study to out/track_changes_routes/. Forces per wheel are the FMU's R "
            "(per axle) halved; a sleeper's force is `probe[i].sleeper.F`, the force in the layer under the whole "
            "sleeper (support 2: to the ground; support 3: to its ballast mass, the sleeper-ballast force), "
            "and its displacement `probe[i].sleeper.z` (down), each the peak over the run.", ""]


# ---- 1. hanging sleepers -----------------------------------------------------------------------

def hanging_table(rows, support):
    out = [f"### {NAMES[support]}", "",
           "| voided sleepers | gap (mm) | speed (m/s) | peak per wheel (kN) | vs supported | before: force | "
           "before: displ. | after: force | after: displ. | voided sleeper: peak force (kN) | its gap closes |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sorted((r for r in rows if r["support"] == support), key=lambda r: (r["count"], r["gap"], r["speed"])):
        out.append(f"| {r['count']} | {r['gap'] * 1e3:g} | {r['speed']:g} | {kn(r['wheel'])} | "
                   f"{pct(r['wheel'] / r['wheel_supported'] - 1)} | {pct(r['dF'][0])} | {pct(r['dz'][0])} | "
                   f"{pct(r['dF'][2])} | {pct(r['dz'][2])} | {kn(r['F_void'])} (supported {kn(r['F_supported'][1])}) | "
                   f"{'yes' if r['closes'] else 'no'} |")
    return out + [""]


def supported_line(rows, support):
    sel = [r for r in rows if r["support"] == support and r["count"] == 1]
    return (f"{SHORT[support]}: peak force per wheel {span([r['wheel_supported'] for r in sel], kn)} kN, under a "
            f"sleeper {span([r['F_supported'][0] for r in sel], kn)} kN, sleeper displacement "
            f"{span([r['z_supported'][0] * 1e3 for r in sel], lambda x: f'{x:.3f}')} mm")


def lundqvist_section(rows, cfg):
    out = ["### 1.2 Against Lundqvist and Dahlberg (2005)", "",
           f"{SOURCE} report for one hanging sleeper with a 1 mm gap +{100 * LUNDQVIST['dF']:.0f} % sleeper-ballast "
           f"force at the adjacent sleeper and +{100 * LUNDQVIST['dz']:.0f} % adjacent sleeper displacement, and "
           "that a higher speed gives higher sleeper-ballast forces. Here, the same case (1 voided sleeper, 1 mm):", "",
           "| support | speeds (m/s) | before: force | before: displ. | after: force | after: displ. | "
           "peak per wheel vs supported |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in (TWO_LAYER, THREE_LAYER):
        sel = [r for r in rows if r["support"] == s and r["count"] == 1 and r["gap"] == 1e-3]
        if not sel:
            continue
        out.append(f"| {SHORT[s]} | {min(r['speed'] for r in sel):g}-{max(r['speed'] for r in sel):g} | "
                   f"{span([r['dF'][0] for r in sel])} | {span([r['dz'][0] for r in sel])} | "
                   f"{span([r['dF'][2] for r in sel])} | {span([r['dz'][2] for r in sel])} | "
                   f"{span([r['wheel'] / r['wheel_supported'] - 1 for r in sel])} |")
    for s in (TWO_LAYER, THREE_LAYER):
        sel = sorted((r for r in rows if r["support"] == s and r["count"] == 1 and r["gap"] == 1e-3),
                     key=lambda r: r["speed"])
        if len(sel) > 1:
            lo, hi = sel[0], sel[-1]
            out += ["", f"{SHORT[s]}: from {lo['speed']:g} to {hi['speed']:g} m/s the force increase at the sleeper "
                    f"after the void goes from {pct(lo['dF'][2])} to {pct(hi['dF'][2])}, before it from "
                    f"{pct(lo['dF'][0])} to {pct(hi['dF'][0])}; the displacement increase after it from "
                    f"{pct(lo['dz'][2])} to {pct(hi['dz'][2])}, before it from {pct(lo['dz'][0])} to "
                    f"{pct(hi['dz'][0])}."]
    out += ["", "What is comparable: the case (one sleeper, 1 mm gap under an unloaded track) and the quantities (the "
            "peak force in the layer under the adjacent sleeper, which on the three-layer track is the "
            "sleeper-ballast force as theirs, and the adjacent sleeper's peak displacement, each over the fully "
            "supported track's). What is not: their track (its rail, pads, sleeper mass and ballast/subgrade "
            "stiffness, which set how much of the void's share the neighbours take), their vehicle and speed, "
            "and their sleeper weight (not modelled here: displacements are from the unloaded track, model.md 2e). "
            "The two-layer track has no ballast mass: its layer force is the substructure's to the ground. So the "
            "percentages compare in kind and order, not as a validation of either model.", ""]
    return out


def check_section(rows, p, cfg):
    out = ["### 1.3 Mesh and step", "",
           f"1 voided sleeper (1 mm) against the supported track at {cfg.check_speed:g} m/s on "
           f"{', '.join(str(m) for m in cfg.check_per_bay)} elements per bay at dt = {cfg.dt:g} s, and on the "
           f"study's {cfg.per_bay} at dt = {cfg.dt / 2:g} s:", "",
           "| support | el. per bay | dt (s) | peak per wheel (kN) | before: force | before: displ. | after: force | "
           "after: displ. |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        out.append(f"| {SHORT[r['support']]} | {r['per_bay']} | {r['dt']:g} | {r['wheel'] / 1e3:.2f} | "
                   f"{100 * r['dF'][0]:+.1f} % | {100 * r['dz'][0]:+.1f} % | {100 * r['dF'][2]:+.1f} % | "
                   f"{100 * r['dz'][2]:+.1f} % |")
    return out + [""]


def hanging_section(p, cfg, results, names):
    rows = results["hanging"]
    spacing = p["track.sleeper.spacing"]
    out = ["## 1. Hanging sleepers", "",
           f"{', '.join(str(n) for n in cfg.counts)} consecutive voided sleepers from sleeper {cfg.void_sleeper} "
           f"(x = {(cfg.void_sleeper + 0.5) * spacing:g} m) with gaps of "
           f"{', '.join(f'{g * 1e3:g}' for g in cfg.gaps)} mm (a `gap` column: a row {spacing / 2:g} m before the "
           f"first voided sleeper, a row of 0 after the last), at {speeds_text(cfg.hanging_speeds)}, against the fully "
           "supported track (no route) at the same speed, watched by the same probes: the sleeper before the void, "
           "a voided one (the middle one of three; the first of two) and the sleeper after it. Axle 1 starts "
           f"{cfg.hanging_lead:g} m before the void; the run ends when axle 4 is {cfg.hanging_tail:g} m past it. "
           f"The peak force per wheel is the largest R / 2 of any axle within {cfg.wheel_zone:g} m of the voided "
           "sleepers; the probes' peaks are over the whole run (all four axles pass). 'Before' and 'after' are in "
           "the direction of travel; a percentage is the voided run's peak over the supported run's, less one. "
           "'Its gap closes': the voided sleeper's gap reaches 0 (it bears) at some step.", "",
           "The fully supported track: " + "; ".join(supported_line(rows, s) for s in (TWO_LAYER, THREE_LAYER)
                                                     if any(r["support"] == s for r in rows)) + ".", "",
           f"![history]({names[0]})", "", f"![peaks]({names[1]})", "", "### 1.1 Every case", ""]
    for s in (TWO_LAYER, THREE_LAYER):
        if any(r["support"] == s for r in rows):
            out += hanging_table(rows, s)
    return out + lundqvist_section(rows, cfg) + check_section(results["check"], p, cfg)


# ---- 2. transitions ----------------------------------------------------------------------------

def uniform_peak(rows, support, speed):
    """The larger peak per wheel of the uniform soft and stiff tracks at this speed (every ratio)."""
    return {r["factor"]: r["wheel"] for r in rows
            if r["support"] == support and r["speed"] == speed and r["direction"] is None}


def zone_table(title, rows, cfg, support, cell):
    """A table of the transition runs: a row per (ratio, ramp, direction), a column per speed, each
    cell cell(run) of that case's run at that speed."""
    speeds = cfg.transition_speeds
    out = [title, "", "| ratio | ramp (m) | direction | " + " | ".join(f"{v:g} m/s" for v in speeds) + " |",
           "| --- | --- | --- | " + " | ".join("---" for _ in speeds) + " |"]
    for f in cfg.factors:
        for ramp in cfg.ramps:
            for d in (ONTO, OFF):
                cells = [cell(next(r for r in rows if (r["support"], r["factor"], r["ramp"], r["direction"],
                                                       r["speed"]) == (support, f, ramp, d, v))) for v in speeds]
                out.append(f"| x{f:g} | {ramp:g} | {figures.DIRECTIONS[d]} | " + " | ".join(cells) + " |")
    return out


def transition_table(rows, cfg, support):
    def cell(r):
        uniform = uniform_peak(rows, support, r["speed"])
        return f"{kn(r['wheel'])} ({pct(r['wheel'] / max(uniform[1.0], uniform[r['factor']]) - 1)})"

    out = zone_table(f"### {NAMES[support]}: peak force per wheel (kN) and its excess over the larger of the two "
                     "uniform tracks' (the soft one and the stiff one of that ratio) at the same speed",
                     rows, cfg, support, cell)
    for f in (1.0,) + cfg.factors:
        cells = [kn(uniform_peak(rows, support, v)[f]) for v in cfg.transition_speeds]
        out.append(f"| uniform {'soft' if f == 1.0 else f'x{f:g}'} | - | - | " + " | ".join(cells) + " |")
    return out + [""]


def deflection_excess_table(rows, cfg, support):
    def cell(r):
        return pct(r["w_max"] / soft_deflection(rows, support, r["speed"]) - 1)

    return zone_table(f"### {NAMES[support]}: the largest rail deflection under any axle in the zone over the "
                      "uniform soft track's at the same speed", rows, cfg, support, cell) + [""]


def soft_deflection(rows, support, speed):
    """The uniform soft track's largest rail deflection under any axle in its zone."""
    return next(r["w_max"] for r in rows
                if (r["support"], r["factor"], r["direction"], r["speed"]) == (support, 1.0, None, speed))


def deflection_table(p, cfg, profiles):
    out = ["### Rail deflection under axle 1 on the uniform tracks (mm, mean along the run) and the static "
           "support stiffness per sleeper (pad and layers in series)", "",
           "| support | track | support stiffness (MN/m) | " + " | ".join(f"{v:g} m/s" for v in cfg.transition_speeds)
           + " |", "| --- | --- | --- | " + " | ".join("---" for _ in cfg.transition_speeds) + " |"]
    longest = max(cfg.ramps)
    for s in (TWO_LAYER, THREE_LAYER):
        for f in (1.0,) + cfg.factors:
            if (s, f, longest, None, cfg.transition_speeds[0]) not in profiles:
                continue
            cells = [f"{1e3 * float(np.nanmean(profiles[(s, f, longest, None, v)]['w'])):.3f}" for v in cfg.transition_speeds]
            out.append(f"| {SHORT[s]} | {'soft' if f == 1.0 else f'track.{LAYER[s]} x{f:g}'} | "
                       f"{support_stiffness(p, s, f) / 1e6:.0f} | " + " | ".join(cells) + " |")
    return out + [""]


def transition_section(p, cfg, results, names):
    tr = results["transition"]
    out = ["## 2. A transition zone", "",
           "The layer under the sleepers (two-layer: track.substructure.k; three-layer: track.ballast.k, its "
           f"subgrade unchanged) stiffened x{' and x'.join(f'{f:g}' for f in cfg.factors)} from "
           f"x = {cfg.transition_x:g} m over a linear ramp (a row per sleeper, linear in the stiffness) of "
           f"{', '.join(f'{r:g}' for r in cfg.ramps)} m, onto the stiff track (soft -> stiff) and off it "
           f"(stiff -> soft), the train running in +x, at {speeds_text(cfg.transition_speeds)}; against the "
           "uniform soft and stiff tracks. Axle 1 starts "
           f"{cfg.transition_lead:g} m before the ramp; the run ends when axle 4 is {cfg.transition_tail:g} m past "
           f"its end. The peak force per wheel is the largest R / 2 of any axle from {cfg.zone_before:g} m before "
           f"the ramp to {cfg.zone_after:g} m past its end. The rail deflection under a wheel is the nonlinear Hertz "
           "law inverted (W = V - r + delta0 - (R / C_H)^(2/3), model.md 4); where axle 1 passes a probe it equals "
           f"the FMU's probe[i].w to {tr['probe_check']:.1e} m in every run. The stiffened layer is in series "
           "with the pad (and on the three-layer track with the subgrade, unchanged): the table below gives the "
           "support stiffness per sleeper that results. A structure that stiffens what lies under the ballast "
           "(track.subgrade.k) is not one of these cases.", "",
           f"![peaks]({names[2]})", "", f"![profile]({names[3]})", ""]
    out += deflection_table(p, cfg, tr["profiles"])
    for s in (TWO_LAYER, THREE_LAYER):
        if any(r["support"] == s for r in tr["rows"]):
            out += transition_table(tr["rows"], cfg, s) + deflection_excess_table(tr["rows"], cfg, s)
    return out


# ---- findings ----------------------------------------------------------------------------------

def ramp_text(ramp):
    return "step" if ramp == 0 else f"ramp {ramp:g} m"


def case_text(r):
    return f"x{r['factor']:g}, {ramp_text(r['ramp'])}, {figures.DIRECTIONS[r['direction']]}, {r['speed']:g} m/s"


def excess(rows, cfg, support, **where):
    """(excess, row) of the transition rows matching `where`: the peak over the larger uniform peak."""
    found = []
    for r in rows:
        if r["support"] == support and r["direction"] is not None and all(r[k] == v for k, v in where.items()):
            uniform = uniform_peak(rows, support, r["speed"])
            found.append((r["wheel"] / max(uniform[1.0], uniform[r["factor"]]) - 1, r))
    return found


def findings(p, cfg, results):
    hanging, rows = results["hanging"], results["transition"]["rows"]
    out = []
    for s in (TWO_LAYER, THREE_LAYER):
        one = [r for r in hanging if r["support"] == s and r["count"] == 1 and r["gap"] == 1e-3]
        if not one:
            continue
        worst = max((r for r in hanging if r["support"] == s), key=lambda r: r["wheel"] / r["wheel_supported"])
        neighbour = max((r for r in hanging if r["support"] == s), key=lambda r: max(r["dF"][0], r["dF"][2]))
        out.append(f"- Hanging sleepers, {SHORT[s]} track: one voided sleeper with a 1 mm gap raises the peak force "
                   f"under the sleeper after it by {span([r['dF'][2] for r in one])} and before it by "
                   f"{span([r['dF'][0] for r in one])}, their displacements by {span([r['dz'][2] for r in one])} and "
                   f"{span([r['dz'][0] for r in one])} ({speeds_text(cfg.hanging_speeds)}; Lundqvist and Dahlberg: "
                   f"+{100 * LUNDQVIST['dF']:.0f} % and +{100 * LUNDQVIST['dz']:.0f} % on their track). The largest "
                   f"neighbour force increase of all cases is {pct(max(neighbour['dF'][0], neighbour['dF'][2]))} "
                   f"({neighbour['count']} voided, {neighbour['gap'] * 1e3:g} mm, {neighbour['speed']:g} m/s); the "
                   f"largest peak force per wheel {kn(worst['wheel'])} kN, {pct(worst['wheel'] / worst['wheel_supported'] - 1)} "
                   f"over the supported track ({worst['count']} voided, {worst['gap'] * 1e3:g} mm, "
                   f"{worst['speed']:g} m/s).")
    for s in (TWO_LAYER, THREE_LAYER):
        cases = excess(rows, cfg, s)
        if not cases:
            continue
        top, top_row = max(cases, key=lambda c: c[0])
        deflection, deflection_row = max(((r["w_max"] / soft_deflection(rows, s, r["speed"]) - 1, r) for _, r in cases),
                                         key=lambda c: c[0])
        ramps = []
        for ramp in cfg.ramps:
            sel = [e for e, r in cases if r["ramp"] == ramp]
            ramps.append(f"{ramp:g} m: {pct(max(sel))}")
        out.append(f"- Transition, {SHORT[s]} track (track.{LAYER[s]} x{' and x'.join(f'{f:g}' for f in cfg.factors)}, "
                   f"support stiffness x{support_stiffness(p, s, max(cfg.factors)) / support_stiffness(p, s):.2f} at "
                   f"x{max(cfg.factors):g}): the peak force per wheel exceeds the larger uniform track's by at most "
                   f"{pct(top)} ({case_text(top_row)}); the largest excess per ramp "
                   f"length over every ratio, direction and speed: {', '.join(ramps)}. The rail deflection under a "
                   f"wheel exceeds the uniform soft track's by at most {pct(deflection)} ({case_text(deflection_row)}).")
    return out


def write(out_dir, p, cfg, results):
    names = figures.draw(out_dir, p, cfg, results, LUNDQVIST)
    text = (["# Where the track changes: hanging sleepers and a transition zone", "",
             "Generated by `make run` (`python -m study.track_changes.run`, published by `python -m tools.publish "
             f"changes`); do not edit. {results['runs']} runs (issue 24, model.md 2e).", ""]
            + setup(p, cfg) + ["## Findings", ""] + findings(p, cfg, results) + [""]
            + hanging_section(p, cfg, results, names) + transition_section(p, cfg, results, names))
    with open(os.path.join(out_dir, "track_changes.md"), "w") as f:
        f.write("\n".join(text).rstrip() + "\n")
    block = (["### Where the track changes (hanging sleepers, a transition zone)", "",
              f"One vehicle, nonlinear Hertz, the endless track, {figures.mesh_text(p, cfg)}; forces per wheel "
              "(R / 2) and per sleeper (the layer under it). The report: "
              "[track-changes-report.md](track-changes-report.md).", ""] + findings(p, cfg, results))
    with open(os.path.join(out_dir, "track_changes_findings.md"), "w") as f:
        f.write("\n".join(block) + "\n")
    return names
