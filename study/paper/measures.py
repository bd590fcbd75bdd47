"""What the claims compare, measured on one run: windows along the track, threshold effects,
free vibration, wheelset local vibration, and the quantities freed of the section-end feature of
the rigid contact (END_MARGIN). Displacements in mm, forces in kN."""

import math

import numpy as np

from study.core import signals as an
from study.core.fmu import HERTZ, RIGID

# The rigid constraint makes the contact force of a wheel swing hard in the last decimetres
# before it leaves the compliant section (about 13 kN at 30 m/s, 600-700 kN at 90 m/s, and the
# neighbouring axle of the bogie feels it too): a feature of the constraint at the end support,
# not of the contact law. Contact forces are therefore compared only while every axle of vehicle 1
# is mid-section (MID_MARGIN from both ends); END_MARGIN only locates the feature itself.
END_MARGIN = 2.0            # m
# Free vibration after leaving is compared below BODY_LOWPASS, under the wheelset modes (14-141 Hz),
# so that its amplitude and phase are those of the body and bogie modes (0.7-4.9 Hz).
BODY_LOWPASS = 10.0         # Hz
MID_MARGIN = 10.0           # m: "mid-section" = every axle of vehicle 1 this far from both ends
FREE_DELAY = 0.05           # s after the last axle of vehicle 1 left: its free vibration starts
SETTLE = 0.01               # mm: the wheelset local vibration counts as gone below this
PROBES = {1: "L/4", 2: "L/2", 3: "3L/4"}


class Study:
    """The runs of one study and the FMU's constants, looked up by what a run is."""

    def __init__(self, cfg, results):
        self.cfg, self.model, self.results = cfg, cfg.model, results

    def find(self, speed, contact, kH=None, elements=None, group="main"):
        for r in self.results.values():
            run = r.run
            if (run.group == group and abs(run.speed - speed) < 1e-9 and run.contact == contact
                    and (contact == RIGID or kH is None or abs(run.kH - kH) <= 1e-3 * kH)
                    and (elements is None or run.elements == elements)):
                return r
        return None

    def hertz(self, speed, elements, kH=None, group="main"):
        return self.find(speed, HERTZ, kH or self.cfg.base_kH, elements, group)

    def rigid(self, speed, elements, group="main"):
        return self.find(speed, RIGID, None, elements, group)

    def pair(self, speed, elements, kH=None):
        """(Hertz, rigid) at one speed and mesh."""
        return self.hertz(speed, elements, kH), self.rigid(speed, elements)

    def kinks(self):
        return [r for r in self.results.values() if r.run.group == "kink"]


# ---------------------------------------------------------------------------------------------
# windows, by the position of the train front
def front_window(r, x0, x1):
    x = r["train.x_front"]
    return (x >= x0) & (x <= x1)


def mid_section(model, L, r):
    axles = model.axles
    return front_window(r, axles[-1] + MID_MARGIN, L - MID_MARGIN + axles[0])


def entering(model, r):
    """From the front axle entering until the front bogie is MID_MARGIN in."""
    axles = model.axles
    return front_window(r, axles[0], axles[-1] + MID_MARGIN)


def free_vibration(model, L, r):
    return front_window(r, L + model.axles[-1] + FREE_DELAY * r.run.speed, math.inf)


# ---------------------------------------------------------------------------------------------
# signals freed of what the claims must not measure
def contact_force(r, j):
    return r[f"vehicle[1].wheelset[{j}].P"] / 1e3


def contact_force_range_mid_section(model, L, r):
    """max - min of P (kN) over the axles of vehicle 1 while all are mid-section."""
    mid = mid_section(model, L, r)
    P = np.column_stack([contact_force(r, j)[mid] for j in range(1, len(model.axles) + 1)])
    return float(P.max() - P.min()) if P.size else float("nan")


def band_jerk(r, probe, fc):
    """RMS of da/dt of the probe acceleration low-passed at fc (Hz): roughness in a band that
    every mesh of the study resolves alike."""
    return an.jerk_rms(r.t, an.lowpass(r.t, r[f"probe[{probe}].a"], fc))


def jerk_band(cfg, v):
    """0.8 v/h of the paper's mesh: below the element-passing frequency of every mesh."""
    return 0.8 * v * cfg.elements / cfg.length


def compared(cfg, r):
    """The quantities of the paper's figures 4-7, as the claims compare them between contact
    models: track at L/4, front bogie and body of vehicle 1."""
    return {"w(L/4) peak": an.peak(r["probe[1].w"] * 1e3),
            "v(L/4) peak": an.peak(r["probe[1].v"] * 1e3),
            "a(L/4) peak": an.peak(r["probe[1].a"]),
            "a(L/4) jerk RMS in band": band_jerk(r, 1, jerk_band(cfg, r.run.speed)),
            "bogie z peak": an.peak(r["vehicle[1].bogie[1].z"] * 1e3),
            "body a peak": an.peak(r["vehicle[1].body.a"])}


# ---------------------------------------------------------------------------------------------
def worst_displacement_difference(H, R):
    """max_t |w_H - w_R| / max_t |w_R| in %, the worst of the three probes."""
    return 100 * max(an.peak(H[f"probe[{i}].w"] - R[f"probe[{i}].w"]) / an.peak(R[f"probe[{i}].w"])
                     for i in PROBES)


def threshold_effects(model, L, r):
    """Bogie displacement (mm) and body acceleration of vehicle 1 entering, in the mid-section and
    after leaving. Overshoots are measured from the mid-section mean."""
    z = r["vehicle[1].bogie[1].z"] * 1e3
    a = r["vehicle[1].body.a"]
    mid, entry = mid_section(model, L, r), entering(model, r)
    out = front_window(r, L + model.axles[0], math.inf)
    if mid.sum() < 10 or not out.any():               # section shorter than vehicle 1 + margins
        return dict.fromkeys(("z entry", "z exit", "z mid", "a entry", "a exit", "a mid"), float("nan"))
    z_mid = float(np.mean(z[mid]))
    return {"z entry": float(np.max(z[entry]) - z_mid), "z exit": float(np.max(-z[out])),
            "z mid": an.peak(z[mid] - z_mid),
            "a entry": an.peak(a[entry]), "a exit": an.peak(a[out]), "a mid": an.peak(a[mid])}


def free_vibration_peak(model, L, r, var):
    """The peak of the free vibration after leaving: the oscillation peak (oscillation_peak) of var
    low-passed at BODY_LOWPASS inside the free-vibration window. Not the window's first sample, nor a
    turning point before the first zero crossing: the signal still returns from the leaving there
    (claim 5's measure too). NaN if the window has no turning point after a crossing."""
    m = free_vibration(model, L, r)
    if m.sum() < 50:                                  # the run ends before vehicle 1 has left
        return float("nan")
    return oscillation_peak(an.lowpass(r.t[m], r[var][m], BODY_LOWPASS))


def oscillation_peak(x):
    """The largest |x| at a turning point after x first crosses zero (NaN if there is none): the
    free vibration's peak about the rest state. Not the window's first sample, nor a turning point
    before the crossing: until it crosses, x still returns from the deflection it had on the track
    (at 60 and 90 m/s that return spans the window's start, and a wiggle on it can turn)."""
    crossed = np.flatnonzero(np.sign(x) != np.sign(x[0]))
    if not crossed.size:
        return float("nan")
    slope = np.diff(x)
    turning = np.flatnonzero(slope[:-1] * slope[1:] < 0) + 1
    turning = turning[turning > crossed[0]]
    return float(np.max(np.abs(x[turning]))) if turning.size else float("nan")


def free_vibration_change(model, L, H, R, var):
    """Free vibration of vehicle 1 after leaving, low-passed at BODY_LOWPASS: amplitude change
    Hertz vs rigid (%) of the oscillation peaks, and the lag of Hertz behind rigid in s and in
    degrees of the dominant frequency of rigid."""
    m = free_vibration(model, L, R)
    if m.sum() < 50:                                  # the run ends before vehicle 1 has left
        return dict.fromkeys(("amplitude %", "lag s", "phase deg", "f Hz"), float("nan"))
    t = R.t[m]
    xH, xR = an.lowpass(t, H[var][m], BODY_LOWPASS), an.lowpass(t, R[var][m], BODY_LOWPASS)
    f0 = an.dominant_frequency(t, xR, fmin=0.3, fmax=BODY_LOWPASS)
    lag, _ = an.xcorr_lag(t, xH, xR, min(0.5 / f0, 0.5))
    return {"amplitude %": an.pct(oscillation_peak(xH), oscillation_peak(xR)), "lag s": lag,
            "phase deg": 360 * lag * f0, "f Hz": f0}


def wheelset_local(model, L, r):
    """Local vibration of the front wheelset of vehicle 1: the contact compression P/kH = V - W
    (mm) after it enters (on the compliant track, until the rear bogie enters) and after it leaves
    (on rigid ground, 0.6 s), each fitted by a damped sinusoid (analysis.local_vibration)."""
    y = r["vehicle[1].wheelset[1].P"] / r.run.kH * 1e3
    axles, x = model.axles, r["train.x_front"]
    windows = {"entry": (x >= axles[0]) & (x <= axles[0] + min(0.3 * r.run.speed, axles[2] - axles[0])),
               "exit": (x >= L + axles[0]) & (x <= L + axles[0] + 0.6 * r.run.speed)}
    return {k: an.local_vibration(r.t[m], y[m], threshold=SETTLE) for k, m in windows.items()}


def section_end_extreme(model, L, r):
    """The largest |P| of vehicle 1 within END_MARGIN of a section end: (kN, axle, s)."""
    x = r["train.x_front"]
    best = (0.0, 0, 0.0)
    for j, d in enumerate(model.axles, 1):
        s = x - d
        near = (np.abs(s) < END_MARGIN) | (np.abs(s - L) < END_MARGIN)
        if near.any():
            P = contact_force(r, j)
            i = int(np.argmax(np.where(near, np.abs(P), -1.0)))
            if abs(P[i]) > abs(best[0]):
                best = (float(P[i]), j, float(s[i]))
    return best
