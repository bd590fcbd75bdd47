"""Figures 4-9 of the paper, redrawn from the FMU runs (matplotlib, Agg backend)."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import analysis as an  # noqa: E402
from measures import Study  # noqa: E402

KH_COLOURS = {1.4e7: "tab:red", 1.4e8: "tab:blue", 1.4e9: "tab:green"}
DPI = 100

FIGS = {
    "fig4": "fig4_track_L4_velocity_acceleration.png",
    "fig5": "fig5_track_L4_acceleration_zoom.png",
    "fig6": "fig6_front_bogie_displacement.png",
    "fig7": "fig7_body_acceleration.png",
    "fig8": "fig8_front_wheelset_kH.png",
    "fig9": "fig9_front_bogie_kH.png",
    "fig10": "fig10_mesh_track_L4_acceleration.png",
}


def colour(kH):
    return KH_COLOURS.get(kH, None)


def _vlines(ax, times, labels=None):
    for i, t in enumerate(times):
        ax.axvline(t, color="0.6", ls=":", lw=0.8, label=labels if (labels and i == 0) else None)


def _save(fig, out, key):
    path = os.path.join(out, FIGS[key])
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def make_all(cfg, results, out):
    st = Study(cfg, results)
    axles = cfg.model.axles
    v = cfg.fig_speed
    L = cfg.length
    ne = cfg.elements
    H, R = st.pair(v, ne)
    hl = f"two-way Hertz, kH = {cfg.base_kH:.1e} N/m"
    paths = {}
    xp = 0.25 * L
    lw_r, lw_h = 1.1, 0.8

    # fig 4: track velocity and acceleration at L/4
    fig, axs = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    axs[0].plot(R.t, R["probe[1].v"] * 1e3, "k", lw=lw_r, label="rigid contact")
    axs[0].plot(H.t, H["probe[1].v"] * 1e3, "tab:orange", lw=lw_h, label=hl, alpha=0.85)
    axs[0].set_ylabel("track velocity at x = L/4 [mm/s]\n(positive down)")
    axs[1].plot(R.t, R["probe[1].a"], "k", lw=lw_r, label="rigid contact")
    axs[1].plot(H.t, H["probe[1].a"], "tab:orange", lw=lw_h, label=hl, alpha=0.85)
    axs[1].set_ylabel("track acceleration at x = L/4 [m/s$^2$]\n(positive down)")
    axs[1].set_xlabel("time t [s]")
    for ax in axs:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axs[0].set_title(f"Fig. 4: track vibration at x = L/4 = {xp:g} m, v = {v:g} m/s, "
                     f"{cfg.vehicles} vehicles, {ne} elements")
    paths["fig4"] = _save(fig, out, "fig4")

    # fig 5: zoomed acceleration around the first bogie passing the probe
    tc = (xp + 0.5 * (axles[0] + axles[1])) / v
    t0, t1 = tc - 0.15, tc + 0.15
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for r, c, lw, lab in ((R, "k", lw_r, "rigid contact"), (H, "tab:orange", lw_h, hl)):
        m = (r.t >= t0) & (r.t <= t1)
        ax.plot(r.t[m], r["probe[1].a"][m], c, lw=lw, label=lab, marker="." if cfg.name == "quick" else None)
    _vlines(ax, [(xp + d) / v for d in axles[:2]], "axle of vehicle 1 over the probe")
    ax.set_xlim(t0, t1)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("track acceleration at x = L/4 [m/s$^2$] (positive down)")
    ax.set_title(f"Fig. 5: fragment of the track acceleration at x = L/4, front bogie of vehicle 1 "
                 f"passing (v = {v:g} m/s)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    paths["fig5"] = _save(fig, out, "fig5")

    t_in = axles[0] / v
    t_out_last = (L + axles[-1]) / v
    marks = [t_in, (L + axles[0]) / v, t_out_last]

    def pair_fig(var, scale, ylab, title, key):
        fig, axs = plt.subplots(2, 1, figsize=(10, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
        axs[0].plot(R.t, R[var] * scale, "k", lw=lw_r, label="rigid contact")
        axs[0].plot(H.t, H[var] * scale, "tab:orange", lw=lw_h, label=hl, alpha=0.9)
        _vlines(axs[0], marks, "first axle enters / first and last axle leave the section")
        axs[0].set_ylabel(ylab)
        axs[0].set_title(title)
        axs[1].plot(H.t, (H[var] - R[var]) * scale, "tab:purple", lw=0.7, label="Hertz - rigid")
        _vlines(axs[1], marks)
        axs[1].set_ylabel("difference\n" + ylab.split("\n")[0].split(" [")[-1].join(["[", ""]))
        axs[1].set_xlabel("time t [s]")
        for ax in axs:
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=8)
        return _save(fig, out, key)

    paths["fig6"] = pair_fig("vehicle[1].bogie[1].z", 1e3,
                             "front bogie displacement z_t1 [mm]\n(positive down, from static equilibrium)",
                             f"Fig. 6: vertical vibration of the front bogie of vehicle 1 (v = {v:g} m/s)", "fig6")
    paths["fig7"] = pair_fig("vehicle[1].body.a", 1.0, "body bounce acceleration [m/s$^2$]\n(positive down)",
                             f"Fig. 7: acceleration of the body of vehicle 1 (v = {v:g} m/s)", "fig7")

    # fig 8 and 9: kH study at the second speed
    v2 = cfg.kh_speed
    R2 = st.rigid(v2, ne)
    Hs = [(kH, st.hertz(v2, ne, kH)) for kH in cfg.kHs]
    t_in2 = axles[0] / v2
    t_out2 = (L + axles[0]) / v2
    t_end = R2.t[-1]

    def kh_plot(ax, var, t0=None, t1=None):
        for lab, r, c, lw in [("rigid contact", R2, "k", 1.3)] + \
                [(f"Hertz kH = {kH:.1e} N/m", r, colour(kH), 0.9) for kH, r in Hs]:
            m = np.ones_like(r.t, dtype=bool)
            if t0 is not None:
                m = (r.t >= t0) & (r.t <= t1)
            ax.plot(r.t[m], r[var][m] * 1e3, color=c, lw=lw, label=lab)
        if t0 is not None:
            ax.set_xlim(t0, t1)
        ax.grid(alpha=0.3)

    fig, axs = plt.subplots(3, 1, figsize=(10, 10))
    kh_plot(axs[0], "vehicle[1].wheelset[1].z")
    _vlines(axs[0], [t_in2, t_out2], "front wheelset enters / leaves the section")
    axs[0].set_title(f"Fig. 8: front wheelset of vehicle 1 vs Hertz stiffness (v = {v2:g} m/s)")
    z0, z1 = max(0.0, t_in2 - 0.01), min(t_end, t_in2 + 0.25)
    kh_plot(axs[1], "vehicle[1].wheelset[1].z", z0, z1)
    _vlines(axs[1], [t_in2, (axles[1]) / v2], "axle 1 / axle 2 enter")
    axs[1].set_title("zoom: entering the compliant section (local wheelset vibration)")
    e0, e1 = max(0.0, t_out2 - 0.03), min(t_end, t_out2 + 0.3)
    if e1 > e0 + 0.02:
        kh_plot(axs[2], "vehicle[1].wheelset[1].z", e0, e1)
        _vlines(axs[2], [t_out2], "front wheelset leaves the section")
        axs[2].set_title("zoom: leaving the compliant section (free local vibration on rigid ground)")
    else:
        axs[2].text(0.5, 0.5, "run too short to leave the section", ha="center", transform=axs[2].transAxes)
    for ax in axs:
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("wheelset displacement V_1 [mm]\n(positive down)")
        ax.legend(loc="upper right", fontsize=8)
    paths["fig8"] = _save(fig, out, "fig8")

    fig, axs = plt.subplots(2, 1, figsize=(10, 7.5))
    kh_plot(axs[0], "vehicle[1].bogie[1].z")
    _vlines(axs[0], [t_in2, t_out2, (L + axles[-1]) / v2], "first axle enters / first and last leave")
    axs[0].set_title(f"Fig. 9: front bogie of vehicle 1 vs Hertz stiffness (v = {v2:g} m/s)")
    b0, b1 = max(0.0, t_out2 - 0.1), min(t_end, t_out2 + 1.2)
    if b1 > b0 + 0.05:
        kh_plot(axs[1], "vehicle[1].bogie[1].z", b0, b1)
        _vlines(axs[1], [t_out2, (L + axles[1]) / v2], "axles of the front bogie leave")
        axs[1].set_title("zoom: leaving the section")
    for ax in axs:
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("front bogie displacement z_t1 [mm]\n(positive down)")
        ax.legend(loc="upper right", fontsize=8)
    paths["fig9"] = _save(fig, out, "fig9")
    paths["fig10"] = mesh_figure(cfg, st, out)
    return paths


def mesh_figure(cfg, st, out):
    """Track acceleration at L/4, Hertz and rigid, on each mesh: a 0.3 s fragment around the front
    bogie of vehicle 1 (left) and the spectrum of the whole record with the element-passing
    frequencies v/h marked (right)."""
    v, L, axles = cfg.mesh_speed, cfg.length, cfg.model.axles
    tc = (0.25 * L + 0.5 * (axles[0] + axles[1])) / v
    fig, axs = plt.subplots(len(cfg.mesh_elements), 2, figsize=(12, 3.6 * len(cfg.mesh_elements)),
                            squeeze=False)
    for row, ne in zip(axs, cfg.mesh_elements):
        H, R = st.pair(v, ne)
        for r, c, lw, lab in ((R, "k", 1.1, "rigid contact"), (H, "tab:orange", 0.8,
                                                             f"two-way Hertz, kH = {cfg.base_kH:.1e} N/m")):
            m = (r.t >= tc - 0.15) & (r.t <= tc + 0.15)
            row[0].plot(r.t[m], r["probe[1].a"][m], c, lw=lw, label=lab)
            f, amp = an.spectrum(r.t, r["probe[1].a"])
            sel = f <= 1.25 * v * cfg.mesh_elements[-1] / L
            row[1].semilogy(f[sel], amp[sel], c, lw=lw, label=lab)
        for ne2 in cfg.mesh_elements:
            row[1].axvline(v * ne2 / L, color="0.5", ls=":", lw=0.9)
        row[0].set_title(f"{ne} elements (h = {L / ne:.3g} m): a(L/4), front bogie of vehicle 1 passing")
        row[1].set_title(f"{ne} elements: spectrum of a(L/4); dotted: v/h = "
                         + ", ".join(f"{v * n / L:.0f}" for n in cfg.mesh_elements) + " Hz")
        row[0].set_ylabel("track acceleration [m/s$^2$]\n(positive down)")
        row[1].set_ylabel("amplitude [m/s$^2$]")
        for ax in row:
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=8)
    axs[-1][0].set_xlabel("time t [s]")
    axs[-1][1].set_xlabel("frequency [Hz]")
    fig.suptitle(f"Mesh effect on the track acceleration at x = L/4 = {0.25 * L:g} m, v = {v:g} m/s")
    return _save(fig, out, "fig10")
