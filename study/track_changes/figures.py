"""The figures of the track-changes study (docs/figures.md's checklist, through study/core/plotting.py):
one function per figure; forces per wheel (R / 2) and per sleeper (the layer under the whole sleeper)."""

import os

import numpy as np

from study.core import plotting
from study.core.fmu import THREE_LAYER, TWO_LAYER
from study.track_changes.run import LAYER, OFF, ONTO

TITLES = {TWO_LAYER: "two-layer", THREE_LAYER: "three-layer"}
DIRECTIONS = {ONTO: "soft -> stiff", OFF: "stiff -> soft"}
LAW = "nonlinear Hertz, 1 vehicle, endless track (window)"
GAP_COLOURS = {0.5e-3: "tab:blue", 1e-3: "tab:orange", 2e-3: "tab:red"}
COUNT_STYLES = {1: ("-", "o"), 2: ("--", "s"), 3: (":", "^")}
RAMP_COLOURS = {0.0: "tab:red", 5.0: "tab:orange", 10.0: "tab:green", 20.0: "tab:blue"}
FACTOR_STYLES = {4.0: ("--", "s"), 10.0: ("-", "o")}
SUPPORTED = {"color": "black", "lw": 1.8, "zorder": 2}
VOIDED = {"color": "tab:orange", "lw": 0.9, "ls": "--", "zorder": 3}
REFERENCE = {"color": "0.35", "lw": 1.0, "zorder": 1}
REFERENCE_LS = {"dF": "-.", "dz": (0, (6, 2, 1, 2, 1, 2))}   # one line style per reference value


def mesh_text(p, cfg, per_bay=None):
    """'2 el. per 0.625 m bay (h = 0.3125 m), dt = 1e-4 s'."""
    n, s = per_bay or cfg.per_bay, p["track.sleeper.spacing"]
    return f"{n} el. per {s:g} m sleeper bay (h = {s / n:g} m), dt = {cfg.dt:g} s, window margin " \
           f"{p['track.window.margin']:g} m"


def figure_legend(fig, axs, ncols):
    """One legend under the figure for every drawn element of its panels (each label once)."""
    handles, labels = [], []
    for ax in np.ravel(axs):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncols=ncols)


def hanging_history(out_dir, p, cfg, traces):
    """1 voided sleeper (1 mm) against the supported track at the figure speed: axle 1's force per
    wheel and the forces under the sleeper before the void, the voided one and the one after it,
    against axle 1's position from the voided sleeper."""
    supports = [s for s in (TWO_LAYER, THREE_LAYER) if (s, 1, 0.0, cfg.figure_speed) in traces]
    fig, axs = plotting.figure(len(supports), 4, width=16.0, height=2.6 * len(supports) + 1.6, squeeze=False)
    panels = (("R", "axle 1: force per wheel [kN]"), ("F1", "sleeper before the void [kN]"),
              ("F2", "the voided sleeper [kN]"), ("F3", "sleeper after the void [kN]"))
    for row, s in enumerate(supports):
        for ax, (name, title) in zip(axs[row], panels):
            for gap, style, label in ((0.0, SUPPORTED, "fully supported"), (1e-3, VOIDED, "1 voided sleeper, 1 mm gap")):
                t = traces[(s, 1, gap, cfg.figure_speed)]
                ax.plot(t["x"], t[name] / 1e3, label=label, **style)
            ax.set_title(f"{TITLES[s]}: {title}")
            ax.set_xlim(-cfg.hanging_lead, t["x"][-1])
            ax.axvline(0.0, label="axle 1 over the voided sleeper", **plotting.MARK_STYLE, ls=":")
        axs[row, 0].set_ylabel("force per wheel [kN]")
        axs[row, 1].set_ylabel("force in the layer under\nthe sleeper (whole sleeper) [kN]")
    for ax in axs[-1]:
        ax.set_xlabel("axle 1 from the voided sleeper [m]")
    figure_legend(fig, axs, 3)
    plotting.caption(fig, "A hanging sleeper: the wheel-rail force and the forces under the sleepers while the vehicle "
                     "passes (its 4 axles: 0, 2.5, 17.5, 20 m behind axle 1)", speed=cfg.figure_speed, law=LAW,
                     mesh=mesh_text(p, cfg))
    return plotting.savefig(fig, os.path.join(out_dir, "changes_hanging_history.png"))


def hanging_peaks(out_dir, p, cfg, rows, lundqvist):
    """Against speed, per support: the peak force per wheel, and the neighbours' peak force and
    displacement over the supported track's, one line per (count, gap)."""
    supports = [s for s in (TWO_LAYER, THREE_LAYER) if any(r["support"] == s for r in rows)]
    fig, axs = plotting.figure(len(supports), 5, width=18.0, height=2.9 * len(supports) + 1.8, squeeze=False)
    panels = ((None, None, "peak force per wheel [kN]"), ("dF", 0, "sleeper before: peak force [%]"),
              ("dF", 2, "sleeper after: peak force [%]"), ("dz", 0, "sleeper before: peak displacement [%]"),
              ("dz", 2, "sleeper after: peak displacement [%]"))
    for row, s in enumerate(supports):
        for ax, (what, probe, title) in zip(axs[row], panels):
            for n in cfg.counts:
                for g in cfg.gaps:
                    sel = sorted((r for r in rows if (r["support"], r["count"], r["gap"]) == (s, n, g)),
                                 key=lambda r: r["speed"])
                    v = [r["speed"] for r in sel]
                    y = [r["wheel"] / 1e3 if what is None else 100 * r[what][probe] for r in sel]
                    ls, marker = COUNT_STYLES[n]
                    ax.plot(v, y, ls=ls, marker=marker, ms=4, color=GAP_COLOURS[g], lw=1.1,
                            label=f"{n} voided sleeper{'s' if n > 1 else ''}, {g * 1e3:g} mm gap")
            if what is None:
                sel = sorted((r for r in rows if (r["support"], r["count"], r["gap"]) == (s, 1, cfg.gaps[0])),
                             key=lambda r: r["speed"])
                ax.plot([r["speed"] for r in sel], [r["wheel_supported"] / 1e3 for r in sel], marker="x",
                        label="fully supported", **SUPPORTED)
            else:
                quantity = "force" if what == "dF" else "displacement"
                ax.axhline(100 * lundqvist[what], ls=REFERENCE_LS[what], label=f"Lundqvist & Dahlberg (2005), one "
                           f"void, 1 mm: adjacent sleeper's {quantity} +{100 * lundqvist[what]:.0f} %", **REFERENCE)
                ax.axhline(0.0, color="black", lw=0.6, zorder=1)
            ax.set_title(f"{TITLES[s]}: {title}", fontsize=plotting.FONT)
        axs[row, 0].set_ylabel("force per wheel [kN]")
        axs[row, 1].set_ylabel("voided / supported - 1 [%]")
    for ax in axs[-1]:
        ax.set_xlabel("speed [m/s]")
    figure_legend(fig, axs, 4)
    plotting.caption(fig, "Hanging sleepers: the peak wheel-rail force per wheel (any axle within "
                     f"{cfg.wheel_zone:g} m of the void) and the peaks under the void's neighbours over the fully "
                     "supported track's", law=LAW, mesh=mesh_text(p, cfg),
                     more="force under a sleeper: the layer under the whole sleeper")
    return plotting.savefig(fig, os.path.join(out_dir, "changes_hanging_peaks.png"))


def transition_profile(out_dir, p, cfg, profiles, speed, factor):
    """Along the route at one speed and stiffness ratio: the largest force per wheel of any axle per
    sleeper bay and the rail deflection under axle 1, onto and off the stiff track, per ramp."""
    supports = [s for s in (TWO_LAYER, THREE_LAYER) if any(k[0] == s for k in profiles)]
    fig, axs = plotting.figure(len(supports), 4, width=17.0, height=2.9 * len(supports) + 1.8, squeeze=False)
    longest = max(cfg.ramps)
    for row, s in enumerate(supports):
        for col, (direction, quantity) in enumerate(((ONTO, "force"), (ONTO, "w"), (OFF, "force"), (OFF, "w"))):
            ax = axs[row, col]
            scale = 1e-3 if quantity == "force" else 1e3
            for ramp in cfg.ramps:
                prof = profiles[(s, factor, ramp, direction, speed)]
                ax.plot(prof["x"], prof[quantity] * scale, color=RAMP_COLOURS[ramp], lw=1.0,
                        label=f"ramp {ramp:g} m" if ramp else "step (no ramp)")
            for f, ls, label in ((1.0, ":", "uniform soft track"), (factor, "-.", f"uniform stiff track (x{factor:g})")):
                prof = profiles[(s, f, longest, None, speed)]
                ax.plot(prof["x"], prof[quantity] * scale, color="0.3", lw=1.0, ls=ls, label=label)
            ax.axvline(0.0, label="ramp start", **plotting.MARK_STYLE, ls=(0, (5, 2, 1, 2)))
            what = "peak force per wheel, any axle [kN]" if quantity == "force" else "rail under axle 1 [mm]"
            ax.set_title(f"{TITLES[s]}, {DIRECTIONS[direction]}: {what}",
                         fontsize=plotting.FONT)
        axs[row, 0].set_ylabel("force per wheel [kN]\n(max per sleeper bay)")
        axs[row, 1].set_ylabel("rail deflection [mm]\n(positive down, bay mean)")
    for ax in axs[-1]:
        ax.set_xlabel("axle position from the ramp start [m]")
    figure_legend(fig, axs, 4)
    layers = ", ".join(f"{TITLES[s]}: track.{LAYER[s]}" for s in supports)
    plotting.caption(fig, f"A transition zone, stiffness x{factor:g} ({layers}) over a linear ramp: the wheel-rail "
                     "force and the rail deflection along the route", speed=speed, law=LAW, mesh=mesh_text(p, cfg))
    return plotting.savefig(fig, os.path.join(out_dir, "changes_transition_profile.png"))


def transition_peaks(out_dir, p, cfg, rows):
    """The peak force per wheel in the transition zone against speed, per support and direction:
    a line per (ratio, ramp), and the uniform tracks'."""
    supports = [s for s in (TWO_LAYER, THREE_LAYER) if any(r["support"] == s for r in rows)]
    fig, axs = plotting.figure(len(supports), 2, width=14.0, height=3.0 * len(supports) + 2.0, squeeze=False)
    for row, s in enumerate(supports):
        for col, direction in enumerate((ONTO, OFF)):
            ax = axs[row, col]
            for f in cfg.factors:
                for ramp in cfg.ramps:
                    sel = sorted((r for r in rows if (r["support"], r["factor"], r["ramp"], r["direction"])
                                  == (s, f, ramp, direction)), key=lambda r: r["speed"])
                    ls, marker = FACTOR_STYLES.get(f, ("-", "o"))
                    ax.plot([r["speed"] for r in sel], [r["wheel"] / 1e3 for r in sel], ls=ls, marker=marker, ms=4,
                            color=RAMP_COLOURS[ramp], lw=1.1,
                            label=f"x{f:g}, " + (f"ramp {ramp:g} m" if ramp else "step"))
            for f, ls in zip((1.0,) + cfg.factors, (":", "--", "-")):
                sel = sorted((r for r in rows if (r["support"], r["factor"], r["direction"]) == (s, f, None)),
                             key=lambda r: r["speed"])
                ax.plot([r["speed"] for r in sel], [r["wheel"] / 1e3 for r in sel], ls=ls, color="black", lw=1.8,
                        alpha=0.45, label="uniform soft track" if f == 1.0 else f"uniform stiff track (x{f:g})")
            ax.set_title(f"{TITLES[s]}, {DIRECTIONS[direction]}",
                         fontsize=plotting.FONT)
            ax.set_xlabel("speed [m/s]")
        axs[row, 0].set_ylabel("peak force per wheel [kN]")
    figure_legend(fig, axs, 5)
    plotting.caption(fig, "A transition zone: the peak wheel-rail force per wheel (any axle from "
                     f"{cfg.zone_before:g} m before the ramp to {cfg.zone_after:g} m past it) against speed",
                     law=LAW, mesh=mesh_text(p, cfg),
                     more="x4 / x10: the stiff track's layer stiffness over the soft one's")
    return plotting.savefig(fig, os.path.join(out_dir, "changes_transition_peaks.png"))


def draw(out_dir, p, cfg, results, lundqvist):
    """Every figure of the study; their file names in the report's order."""
    transition = results["transition"]
    paths = [hanging_history(out_dir, p, cfg, results["traces"]),
             hanging_peaks(out_dir, p, cfg, results["hanging"], lundqvist),
             transition_peaks(out_dir, p, cfg, transition["rows"]),
             transition_profile(out_dir, p, cfg, transition["profiles"], max(cfg.transition_speeds), max(cfg.factors))]
    return [os.path.basename(x) for x in paths]
