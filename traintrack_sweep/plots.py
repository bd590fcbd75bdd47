"""Summary plots of a results table: a metric against a parameter, one curve per value of others."""

import math
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def draw_plots(study, frame, directory):
    """One PNG per [[plots]] entry of the study, from the successful runs; returns the paths."""
    ok = frame[frame["status"] == "ok"]
    return [_draw(plot, ok, directory) for plot in study.plots]


def _draw(plot, frame, directory):
    for column, value in plot.where.items():
        frame = frame[frame[column] == value]
    frame = frame.dropna(subset=[plot.x, plot.y])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    groups = frame.groupby(list(plot.curves), dropna=False, sort=True) if plot.curves else [((), frame)]
    for values, curve in groups:
        curve = curve.sort_values(plot.x)
        ax.plot(curve[plot.x], curve[plot.y], marker="o", label=_label(plot.curves, values))
    ax.set_xlabel(plot.x)
    ax.set_ylabel(plot.y)
    ax.set_xscale("log" if plot.logx else "linear")
    ax.set_yscale("log" if plot.logy else "linear")
    if plot.where:
        ax.set_title(", ".join(f"{k} = {v}" for k, v in plot.where.items()))
    if plot.curves:
        ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, _file_name(plot))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _label(columns, values):
    """`contact = 1, kH = 1.4e+07`; a column a case does not set (NaN, e.g. kH of rigid) is left out."""
    values = values if isinstance(values, tuple) else (values,)
    return ", ".join(f"{c} = {v:g}" if isinstance(v, float) else f"{c} = {v}"
                     for c, v in zip(columns, values) if not (isinstance(v, float) and math.isnan(v)))


def _file_name(plot):
    name = plot.name or f"{plot.y}_vs_{plot.x}"
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", name).strip("_") + ".png"
