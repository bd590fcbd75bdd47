"""Scalar metrics of one recorded output x(t): the numbers a run contributes to the table.

Every function takes the sample times t and the values x (numpy arrays of equal length) and
returns a float. They are pure: no FMU, no Dask, so they can be checked against hand answers."""

import math

import numpy as np


def peak(t, x):
    """Largest magnitude max |x|."""
    return float(np.max(np.abs(x)))


def maximum(t, x):
    return float(np.max(x))


def minimum(t, x):
    return float(np.min(x))


def rms(t, x):
    """Root mean square over the samples (the outputs are sampled at a constant interval)."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def time_above(t, x, threshold):
    """Total time with x > threshold, x taken as linear between samples (so a crossing between two
    samples counts the part of the interval above the threshold, not the whole interval)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    a, b, dt = x[:-1], x[1:], np.diff(t)
    high, low = np.maximum(a, b), np.minimum(a, b)
    span = high - low
    # Fraction of each interval above the threshold; a flat interval is all-or-nothing.
    with np.errstate(divide="ignore", invalid="ignore"):
        partial = np.where(span > 0, (high - threshold) / span, (low > threshold).astype(float))
    return float(np.sum(dt * np.clip(partial, 0.0, 1.0)))


def first_false(t, x):
    """First sample time at which a Boolean output is false (lift-off of a contact flag); NaN if never."""
    off = np.flatnonzero(np.asarray(x) == 0)
    return float(t[off[0]]) if off.size else math.nan


# kind in a study file -> (function, whether it takes a threshold)
KINDS = {
    "peak": (peak, False),
    "max": (maximum, False),
    "min": (minimum, False),
    "rms": (rms, False),
    "time_above": (time_above, True),
    "liftoff": (first_false, False),
}


def evaluate(kind, t, x, threshold=None, absolute=False):
    """The metric `kind` of x(t); `absolute` applies it to |x| (e.g. time with |a| above a limit)."""
    function, takes_threshold = KINDS[kind]
    values = np.abs(x) if absolute else x
    return function(t, values, threshold) if takes_threshold else function(t, values)
