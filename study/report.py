"""report.md and findings.md: peak/RMS tables, the paper's claims tested, the mesh check."""

import math
import os

import numpy as np

import analysis as an
from figures import AXLES, FIGS, find

# Track and vehicle data used only for the analytical sanity check (model.md defaults).
EI, K_FOUND = 1.2831e7, 1.1e8
MC, MT, MW, G = 41750.0, 3040.0, 1780.0, 9.81
K1 = 1.18e6
Q_AXLE = G * (MC / 4 + MT / 2 + MW)
BETA = (K_FOUND / (4 * EI)) ** 0.25


def fmt(x, nd=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if x == 0:
        return "0"
    return f"{x:.{nd}g}"


def fpct(x):
    return "n/a" if not math.isfinite(x) else f"{x:+.1f} %"


def model_label(run):
    return "rigid" if run.contact == 2 else f"H {run.kH:.1e}"


# ---------------------------------------------------------------------------------------------
# per-run metrics
def axle_P_columns(r):
    return [c for c in r.cols if c.startswith("vehicle[") and c.endswith(".P")]


def veh1_P(r):
    return np.column_stack([r[f"vehicle[1].wheelset[{j}].P"] for j in range(1, 5)])


def train_P(r):
    return np.column_stack([r[c] for c in axle_P_columns(r)])


ROWS = []  # (key, label, unit)
for i, where in ((1, "L/4"), (2, "L/2"), (3, "3L/4")):
    ROWS += [(f"w{i}_pk", f"track w at {where}, peak", "mm"), (f"w{i}_rms", f"track w at {where}, RMS", "mm"),
             (f"v{i}_pk", f"track v at {where}, peak", "mm/s"), (f"v{i}_rms", f"track v at {where}, RMS", "mm/s"),
             (f"a{i}_pk", f"track a at {where}, peak", "m/s2"), (f"a{i}_rms", f"track a at {where}, RMS", "m/s2")]
ROWS += [("body_a_pk", "body acceleration veh. 1, peak", "m/s2"),
         ("body_a_rms", "body acceleration veh. 1, RMS", "m/s2"),
         ("bogie_z_pk", "front bogie displacement veh. 1, peak", "mm"),
         ("bogie_z_rms", "front bogie displacement veh. 1, RMS", "mm"),
         ("P1_min", "contact force P, veh. 1 axles, min", "kN"),
         ("P1_max", "contact force P, veh. 1 axles, max", "kN"),
         ("Pt_min", "contact force P, all axles, min", "kN"),
         ("Pt_max", "contact force P, all axles, max", "kN"),
         ("P1_mid", "contact force P, veh. 1, range while mid-section", "kN"),
         ("V1_pk", "front wheelset displacement veh. 1, peak", "mm")]


def metrics(r, cfg=None):
    m = {}
    for i in (1, 2, 3):
        w, v, a = r[f"probe[{i}].w"] * 1e3, r[f"probe[{i}].v"] * 1e3, r[f"probe[{i}].a"]
        m[f"w{i}_pk"], m[f"w{i}_rms"] = an.peak(w), an.rms(w)
        m[f"v{i}_pk"], m[f"v{i}_rms"] = an.peak(v), an.rms(v)
        m[f"a{i}_pk"], m[f"a{i}_rms"] = an.peak(a), an.rms(a)
    m["body_a_pk"], m["body_a_rms"] = an.peak(r["vehicle[1].body.a"]), an.rms(r["vehicle[1].body.a"])
    z = r["vehicle[1].bogie[1].z"] * 1e3
    m["bogie_z_pk"], m["bogie_z_rms"] = an.peak(z), an.rms(z)
    P1, Pt = veh1_P(r) / 1e3, train_P(r) / 1e3
    m["P1_min"], m["P1_max"] = float(P1.min()), float(P1.max())
    m["Pt_min"], m["Pt_max"] = float(Pt.min()), float(Pt.max())
    m["P1_mid"] = float("nan")
    if cfg is not None:
        mid = tw(r, AXLES[-1] + 10.0, cfg.length - 10.0 + AXLES[0])
        if mid.sum() > 10:
            m["P1_mid"] = float(P1[mid].max() - P1[mid].min())
    m["V1_pk"] = an.peak(r["vehicle[1].wheelset[1].z"] * 1e3)
    return m


# ---------------------------------------------------------------------------------------------
# windows (train front x_f = v t, x0 = 0)
def tw(r, x0, x1):
    v = r.run.speed
    return an.window(r.t, x0 / v, x1 / v)


def transients(cfg, r):
    """Threshold effects of vehicle 1 on entering / leaving (see the report for definitions)."""
    L = cfg.length
    out = {}
    mid = tw(r, AXLES[-1] + 10.0, L - 10.0 + AXLES[0])
    entry = tw(r, AXLES[0], AXLES[-1] + 10.0)
    after_front_out = tw(r, L + AXLES[0], 1e9)
    after_all_out = tw(r, L + AXLES[-1] + 0.05 * r.run.speed, 1e9)
    z = r["vehicle[1].bogie[1].z"] * 1e3
    a = r["vehicle[1].body.a"]
    nan = float("nan")
    if mid.sum() > 10:
        zmid = float(np.mean(z[mid]))
        out["z_mid_fluct"] = an.peak(z[mid] - zmid)
        out["z_mid"] = zmid
        out["z_entry_over"] = float(np.max(z[entry]) - zmid) if entry.any() else nan
        out["a_mid"] = an.peak(a[mid])
    else:
        out["z_mid_fluct"] = out["z_mid"] = out["z_entry_over"] = out["a_mid"] = nan
    out["z_exit_over"] = float(np.max(-z[after_front_out])) if after_front_out.any() else nan
    out["a_entry"] = an.peak(a[entry]) if entry.any() else nan
    out["a_exit"] = an.peak(a[after_front_out]) if after_front_out.any() else nan
    out["z_free_amp"] = an.peak(z[after_all_out]) if after_all_out.sum() > 10 else nan
    out["a_free_amp"] = an.peak(a[after_all_out]) if after_all_out.sum() > 10 else nan
    out["free_mask"] = after_all_out
    return out


def wheelset_local(cfg, r):
    """Local vibration of wheelset 1 of vehicle 1 from its contact compression P/kH = V - W (mm)."""
    v, L = r.run.speed, cfg.length
    y = r["vehicle[1].wheelset[1].P"] / r.run.kH * 1e3
    t = r.t
    res = {}
    t_in = AXLES[0] / v
    Tin = min(0.3, (AXLES[2] - AXLES[0]) / v)
    m = an.window(t, t_in, t_in + Tin)
    res["entry"] = an.local_vibration(t[m], y[m]) if m.sum() > 16 else an.local_vibration([], [])
    t_out = (L + AXLES[0]) / v
    m = an.window(t, t_out, t_out + 0.6)
    res["exit"] = an.local_vibration(t[m], y[m]) if m.sum() > 16 else an.local_vibration([], [])
    return res


def static_oracle(cfg):
    """Largest static deflection at a point of an infinite Winkler beam under the whole train."""
    d = np.array([(i * 25.0 + a) for i in range(cfg.vehicles) for a in AXLES])
    xs = np.arange(-5.0, d.max() + 5.0, 0.01)
    w = np.zeros_like(xs)
    for dj in d:
        s = np.abs(xs - dj)
        w += Q_AXLE * BETA / (2 * K_FOUND) * np.exp(-BETA * s) * (np.cos(BETA * s) + np.sin(BETA * s))
    return Q_AXLE * BETA / (2 * K_FOUND) * 1e3, float(w.max()) * 1e3


# ---------------------------------------------------------------------------------------------
def verdict(ok_all, ok_some):
    return "REPRODUCED" if ok_all else ("PARTLY" if ok_some else "NOT REPRODUCED")


def write(cfg, results, out, figs, wall):
    ne = cfg.elements
    kb = cfg.base_kH
    L = cfg.length
    M = {name: metrics(r, cfg) for name, r in results.items()}
    lines = []
    P = lines.append
    P(f"# TrainTrack: the paper's study reproduced through the FMU ({cfg.name} set)\n")
    P(f"Generated by `study/paper_study.py`. {len(results)} runs, {cfg.vehicles} vehicles, L = {L:g} m, "
      f"{ne} elements (mesh check: {', '.join(map(str, cfg.mesh_elements))}), solver.dt = {cfg.dt:g} s, "
      f"output interval {cfg.output_interval:g} s, probes at L/4, L/2, 3L/4. "
      f"Stop time: {'(L + train length)/v + 1 s' if cfg.fixed_stop is None else f'{cfg.fixed_stop:g} s'}. "
      f"Wall time of the simulations: {wall:.0f} s.\n")
    P("Signs as in the model: displacements, velocities and accelerations positive DOWN; displacements "
      "of the vehicle are dynamic (from static equilibrium on rigid track). P is the dynamic contact force "
      "(R = Q + P on the rail), positive = compression added to the static axle load "
      f"Q = {Q_AXLE / 1e3:.1f} kN.\n")

    # sanity
    nonfinite = sum(int((~np.isfinite(r.data)).sum()) for r in results.values())
    w0, wtrain = static_oracle(cfg)
    Rf = find(results, cfg.fig_speed, 2, None, ne)
    P("## 0. Sanity checks\n")
    P(f"- Non-finite values in all recorded outputs: {nonfinite}.")
    P(f"- Static oracle (infinite beam, model.md section 7): one axle w0 = {fmt(w0)} mm; the whole train "
      f"(all axles superposed, worst point) {fmt(wtrain)} mm. FMU, rigid contact, v = {cfg.fig_speed:g} m/s "
      f"(v/v_cr = {cfg.fig_speed / 788:.3f}), peak w at L/2 = {fmt(M[Rf.run.name]['w2_pk'])} mm "
      f"(ratio {fmt(M[Rf.run.name]['w2_pk'] / wtrain)}).")
    worst = max(((an.peak(veh1_P(r)), r) for r in results.values() if r.run.contact == 2),
                key=lambda x: x[0])
    pk, rr = worst
    Pm = veh1_P(rr)
    i = int(np.argmax(np.abs(Pm).max(axis=1)))
    xf = rr.run.speed * rr.t[i]
    axle = int(np.argmax(np.abs(Pm[i]))) + 1
    P(f"- Largest |P| of vehicle 1 with rigid contact: {pk / 1e3:.1f} kN in run {rr.run.name}, axle {axle} at "
      f"s = {xf - AXLES[axle - 1]:.2f} m (section ends at 0 and {L:g} m). With the rigid constraint the "
      "wheel is forced to follow the kink between the compliant and the rigid track, so P at the section "
      "ends is an impulse over about one internal step (its peak scales with 1/dt and with the sampling); "
      "the contact-force extremes of the rigid model in the tables are dominated by it.")
    P(f"- Crossing time of the section at {cfg.fig_speed:g} m/s: L/v = {L / cfg.fig_speed:.2f} s "
      f"(paper: 3.33 s at 30 m/s, L = 100 m).\n")

    # (a) tables
    P("## 1. Peak (max |x|) and RMS values (whole record)\n")
    P("RMS is over the whole simulated time 0..t_stop. Contact force ranges are min/max of P over "
      "the four axles of vehicle 1 and over every axle of the train. "
      f"The last column is the difference Hertz (kH = {kb:.1e}) vs rigid in percent of rigid.\n")
    for v in cfg.speeds:
        runs = [find(results, v, 2, None, ne)] + [find(results, v, 1, kH, ne) for kH in cfg.kHs]
        runs = [r for r in runs if r is not None]
        H, R = find(results, v, 1, kb, ne), find(results, v, 2, None, ne)
        P(f"### v = {v:g} m/s ({v * 3.6:g} km/h), t_stop = {cfg.stop_time(v):.3f} s\n")
        P("| quantity | unit | " + " | ".join(model_label(r.run) for r in runs) + f" | H {kb:.1e} vs rigid |")
        P("|---|---|" + "---|" * len(runs) + "---|")
        for key, label, unit in ROWS:
            vals = [M[r.run.name][key] for r in runs]
            P(f"| {label} | {unit} | " + " | ".join(fmt(x) for x in vals) +
              f" | {fpct(an.pct(M[H.run.name][key], M[R.run.name][key]))} |")
        P("")

    # (b) claims
    findings = []  # (claim, criterion, numbers, verdict)
    vf = cfg.fig_speed
    Hf, Rf = find(results, vf, 1, kb, ne), find(results, vf, 2, None, ne)

    # C1 track displacements visibly the same
    nums, oks = [], []
    for v in cfg.speeds:
        H, R = find(results, v, 1, kb, ne), find(results, v, 2, None, ne)
        worst = max(an.peak(H[f"probe[{i}].w"] - R[f"probe[{i}].w"]) / an.peak(R[f"probe[{i}].w"])
                    for i in (1, 2, 3)) * 100
        nums.append(f"{v:g} m/s: {worst:.2f} %")
        oks.append(worst < 2.0)
    findings.append(("Track displacements visibly the same (Hertz 1.4e8 vs rigid)",
                     "max_t |w_H - w_R| / max_t |w_R| < 2 % at all three probes, every speed",
                     "; ".join(nums), verdict(all(oks), any(oks))))

    # C2 lower peaks at L/4
    nums, oks_v, oks_a = [], [], []
    for v in cfg.speeds:
        H, R = M[find(results, v, 1, kb, ne).run.name], M[find(results, v, 2, None, ne).run.name]
        dv, da = an.pct(H["v1_pk"], R["v1_pk"]), an.pct(H["a1_pk"], R["a1_pk"])
        nums.append(f"{v:g} m/s: peak v {dv:+.1f} %, peak a {da:+.1f} %")
        oks_v.append(-25 <= dv < 0)
        oks_a.append(-25 <= da < 0)
    findings.append(("Track velocity and acceleration at L/4: slightly lower peaks with Hertz",
                     "peak |v| and peak |a| at L/4 lower with Hertz than rigid, by less than 25 % "
                     f"(REPRODUCED at {vf:g} m/s, the paper's figure speed, if both hold there)",
                     "; ".join(nums),
                     verdict(oks_v[0] and oks_a[0], oks_v[0] or oks_a[0] or any(oks_v + oks_a))))

    # C3 smoother
    nums, oks = [], []
    for v in cfg.speeds:
        H, R = find(results, v, 1, kb, ne), find(results, v, 2, None, ne)
        jH, jR = an.jerk_rms(H.t, H["probe[1].a"]), an.jerk_rms(R.t, R["probe[1].a"])
        d = an.pct(jH, jR)
        nums.append(f"{v:g} m/s: jerk RMS {fmt(jH)} vs {fmt(jR)} m/s3 ({d:+.1f} %)")
        oks.append(d < 0)
    findings.append(("Track acceleration at L/4 smoother with Hertz",
                     "RMS of the jerk da/dt at L/4 (whole record) lower with Hertz than rigid",
                     "; ".join(nums), verdict(oks[0], any(oks))))

    # C4 threshold effects
    TR = {name: transients(cfg, r) for name, r in results.items()}
    nums, oks_all, entry_smaller = [], [], []
    for lab, r in (("rigid", Rf), ("Hertz", Hf)):
        T = TR[r.run.name]
        ok = (T["z_entry_over"] > 3 * T["z_mid_fluct"] and T["z_exit_over"] > 3 * T["z_mid_fluct"]
              and T["a_entry"] > 3 * T["a_mid"] and T["a_exit"] > 3 * T["a_mid"])
        oks_all.append(bool(ok))
        entry_smaller.append(T["z_entry_over"] < T["z_exit_over"] and T["a_entry"] < T["a_exit"])
        nums.append(f"{lab}: bogie overshoot entry {fmt(T['z_entry_over'], 3)} / exit {fmt(T['z_exit_over'], 3)} "
                    f"mm vs mid-section fluctuation {fmt(T['z_mid_fluct'], 3)} mm; body |a| entry "
                    f"{fmt(T['a_entry'], 3)} / exit {fmt(T['a_exit'], 3)} vs mid {fmt(T['a_mid'], 3)} m/s2")
    findings.append((f"Bogie displacement and body acceleration: threshold effects entering and leaving "
                     f"({vf:g} m/s), smaller at entry",
                     "entry and exit transients > 3x the mid-section fluctuation for bogie z and body a, both "
                     "contact models; and entry transient < exit transient (PARTLY if only the first holds)",
                     "; ".join(nums),
                     verdict(all(oks_all) and all(entry_smaller), any(oks_all))))

    # C5 reduced amplitude + phase shift after leaving (raw and low-passed below the wheelset modes)
    FC = 10.0
    nums, oks_amp, oks_ph = [], [], []
    for v in cfg.speeds:
        H, R = find(results, v, 1, kb, ne), find(results, v, 2, None, ne)
        m = TR[R.run.name]["free_mask"]
        if m.sum() < 50:
            nums.append(f"{v:g} m/s: n/a (vehicle 1 does not leave)")
            oks_amp.append(False)
            oks_ph.append(False)
            continue
        t = H.t[m]
        parts, amp_ok, ph_ok = [], [], []
        for var, lab in (("vehicle[1].bogie[1].z", "bogie z"), ("vehicle[1].body.a", "body a")):
            xH, xR = H[var][m], R[var][m]
            d_raw = an.pct(an.peak(xH), an.peak(xR))
            lH, lR = an.lowpass(t, xH, FC), an.lowpass(t, xR, FC)
            d_lp = an.pct(an.peak(lH), an.peak(lR))
            f0 = an.dominant_frequency(t, lR, fmin=0.3, fmax=FC)
            lag, _ = an.xcorr_lag(t, lH, lR, min(0.5 / f0, 0.5) if math.isfinite(f0) else 0.1)
            ph = 360 * lag * f0
            parts.append(f"{lab}: amplitude {d_lp:+.1f} % (< {FC:g} Hz; raw {d_raw:+.1f} %), lag {lag * 1e3:+.1f} ms "
                         f"= {ph:+.1f} deg at {f0:.2f} Hz")
            amp_ok.append(d_lp < 0)
            ph_ok.append(abs(ph) >= 5)
        nums.append(f"{v:g} m/s: " + "; ".join(parts))
        oks_amp.append(all(amp_ok))
        oks_ph.append(any(ph_ok))
    findings.append(("After leaving: reduced amplitude and phase shift with Hertz (bogie z, body a)",
                     "free vibration after the last axle of vehicle 1 leaves, low-passed below "
                     f"{FC:g} Hz (the wheelset modes are claim 6): peak |z_bogie| and |a_body| lower with Hertz, "
                     "and a cross-correlation lag of at least 5 deg of the dominant frequency; verdict at "
                     f"{vf:g} m/s (PARTLY if only one of amplitude/phase, or only at other speeds)",
                     " | ".join(nums),
                     verdict(oks_amp[0] and oks_ph[0], any(oks_amp) or any(oks_ph))))

    # C6 wheelset local vibration
    WL = {}
    for v in cfg.speeds:
        for kH in cfg.kHs:
            r = find(results, v, 1, kH, ne)
            WL[(v, kH)] = wheelset_local(cfg, r)
    v2 = cfg.kh_speed

    def mono(vals):
        vals = [x for x in vals]
        return all(math.isfinite(x) for x in vals) and all(b > a for a, b in zip(vals, vals[1:]))

    def mono_down(vals):
        return all(not math.isnan(x) for x in vals) and all(b < a for a, b in zip(vals, vals[1:]))

    for phase, where in (("entry", "after entering (on the compliant track, as in the paper's Fig. 8)"),
                         ("exit", "after leaving (on rigid ground)")):
        per_speed, f_ok, s_ok, ts_ok = [], [], [], []
        for v in cfg.speeds:
            fs = [WL[(v, kH)][phase]["f"] for kH in cfg.kHs]
            ss = [WL[(v, kH)][phase]["sigma"] for kH in cfg.kHs]
            ts = [WL[(v, kH)][phase]["t_settle"] for kH in cfg.kHs]
            f_ok.append(mono(fs))
            s_ok.append(mono(ss))
            ts_ok.append(mono_down(ts))
            per_speed.append(f"{v:g} m/s: f = " + "/".join(fmt(x, 3) for x in fs) + " Hz, sigma = " +
                             "/".join(fmt(x, 3) for x in ss) + " 1/s, t_settle = " +
                             "/".join(fmt(x, 2) for x in ts) + " s")
        head = f"kH = {'/'.join(f'{k:.1e}' for k in cfg.kHs)} N/m. "
        i2 = cfg.speeds.index(v2)
        findings.append((f"Wheelset local vibration {where}: shorter period for stiffer kH",
                         "fitted frequency f of the damped oscillation of the front wheelset's contact compression "
                         f"P/kH = V - W rises monotonically with kH (verdict at {v2:g} m/s as in the paper; "
                         "PARTLY if only at other speeds)",
                         head + "; ".join(per_speed), verdict(f_ok[i2], any(f_ok))))
        findings.append((f"Wheelset local vibration {where}: dies faster for stiffer kH",
                         "fitted envelope decay rate sigma rises monotonically with kH (verdict at "
                         f"{v2:g} m/s); PARTLY if instead only the settling time (envelope below 0.01 mm) "
                         "falls monotonically, i.e. a smaller amplitude rather than a faster decay",
                         head + "; ".join(per_speed), verdict(s_ok[i2], ts_ok[i2] or any(s_ok))))

    # C7 soft kH overestimates
    soft = min(cfg.kHs)
    nums, veh_ok, trk_ok = [], [], []
    for v in cfg.speeds:
        S, R = find(results, v, 1, soft, ne), find(results, v, 2, None, ne)
        ms, mr = M[S.run.name], M[R.run.name]
        ts, trr = TR[S.run.name], TR[R.run.name]
        d_body = an.pct(ms["body_a_rms"], mr["body_a_rms"])
        d_bodyp = an.pct(ms["body_a_pk"], mr["body_a_pk"])
        d_free = an.pct(ts["z_free_amp"], trr["z_free_amp"])
        d_bog = an.pct(ms["bogie_z_pk"], mr["bogie_z_pk"])
        d_V = an.pct(ms["V1_pk"], mr["V1_pk"])
        d_ta = an.pct(ms["a1_pk"], mr["a1_pk"])
        d_tv = an.pct(ms["v1_pk"], mr["v1_pk"])
        d_tw = an.pct(ms["w1_pk"], mr["w1_pk"])
        nums.append(f"{v:g} m/s: body a RMS {fpct(d_body)} (peak {fpct(d_bodyp)}), bogie free-vibration amplitude "
                    f"{fpct(d_free)} (peak z {fpct(d_bog)}), wheelset peak {fpct(d_V)}; track a(L/4) {fpct(d_ta)}, "
                    f"v(L/4) {fpct(d_tv)}, w(L/4) {fpct(d_tw)}")
        veh_ok.append(d_body > 5 and (d_free > 5 or not math.isfinite(d_free)))
        trk_ok.append(d_ta > 5 or d_tv > 5)
    findings.append((f"Too soft kH = {soft:.1e} overestimates vehicle and track vibration",
                     f"with kH = {soft:.1e} vs rigid, every speed: vehicle = body-acceleration RMS and bogie "
                     "free-vibration amplitude both > +5 %; track = peak a or v at L/4 > +5 % "
                     "(PARTLY if only the vehicle or only the track part holds)",
                     "; ".join(nums),
                     verdict(all(veh_ok) and all(trk_ok), all(veh_ok) or all(trk_ok))))

    # C2'/C3' the same at the finer mesh
    vm, nes = cfg.mesh_speed, cfg.mesh_elements
    if len(nes) >= 2:
        parts2, parts3, ok2, ok3 = [], [], [], []
        for ne_ in nes:
            H, R = find(results, vm, 1, kb, ne_), find(results, vm, 2, None, ne_)
            mH, mR = metrics(H, cfg), metrics(R, cfg)
            dv, da = an.pct(mH["v1_pk"], mR["v1_pk"]), an.pct(mH["a1_pk"], mR["a1_pk"])
            parts2.append(f"{ne_} el.: peak v {dv:+.1f} %, peak a {da:+.1f} %")
            ok2.append(dv < -1 and da < -1)
            fc = 0.8 * vm * nes[0] / L
            jH = an.jerk_rms(H.t, an.lowpass(H.t, H["probe[1].a"], fc))
            jR = an.jerk_rms(R.t, an.lowpass(R.t, R["probe[1].a"], fc))
            jHr, jRr = an.jerk_rms(H.t, H["probe[1].a"]), an.jerk_rms(R.t, R["probe[1].a"])
            parts3.append(f"{ne_} el.: jerk RMS {an.pct(jHr, jRr):+.1f} % raw, {an.pct(jH, jR):+.1f} % below {fc:.0f} Hz")
            ok3.append(an.pct(jH, jR) < -2)
        findings.append((f"Claim 2 under mesh refinement ({vm:g} m/s)",
                         "the lower peaks with Hertz (both v and a at L/4 lower by more than 1 %) persist at "
                         f"{nes[-1]} elements (PARTLY if only at {nes[0]})", "; ".join(parts2),
                         verdict(all(ok2), any(ok2))))
        findings.append((f"Claim 3 under mesh refinement ({vm:g} m/s)",
                         "the smoother Hertz acceleration persists in the band below the coarse mesh's "
                         f"element-passing frequency (jerk RMS of a(L/4) low-passed at 0.8 v/h = "
                         f"{0.8 * vm * nes[0] / L:.0f} Hz lower by more than 2 %) at both meshes",
                         "; ".join(parts3), verdict(all(ok3), any(ok3))))

    # C8 speed independence
    keys = [("w1_pk", "track w(L/4)"), ("v1_pk", "track v(L/4)"), ("a1_pk", "track a(L/4)"),
            ("body_a_pk", "body a"), ("bogie_z_pk", "bogie z"), ("P1_max", "P max veh. 1")]
    nums, ok = [], []
    for key, lab in keys:
        ds = [an.pct(M[find(results, v, 1, kb, ne).run.name][key], M[find(results, v, 2, None, ne).run.name][key])
              for v in cfg.speeds]
        same = all(d > 0 for d in ds) or all(d < 0 for d in ds) or all(abs(d) < 1 for d in ds)
        spread = max(ds) - min(ds)
        ok.append(same and spread <= 10)
        nums.append(f"{lab}: " + "/".join(f"{d:+.1f}" for d in ds) + f" % (spread {spread:.1f} pp)")
    findings.append(("The Hertz-vs-rigid effect does not depend much on speed",
                     f"for each quantity the difference H {kb:.1e} vs rigid at {', '.join(f'{v:g}' for v in cfg.speeds)} "
                     "m/s keeps its sign and spreads by at most 10 percentage points (PARTLY if at least half "
                     "the quantities)", "; ".join(nums),
                     verdict(all(ok), sum(ok) >= len(ok) / 2)))

    P("## 2. The paper's claims tested\n")
    P("Each claim is a hypothesis; the criterion is fixed before looking at the verdict and is stated in "
      f"the table. Unless said otherwise the comparison is two-way Hertz kH = {kb:.1e} N/m vs rigid, "
      f"{ne} elements. Percentages are (Hertz - rigid)/|rigid|.\n")
    P("| # | claim | criterion | model gives | verdict |")
    P("|---|---|---|---|---|")
    for k, (c, crit, num, vd) in enumerate(findings, 1):
        P(f"| {k} | {c} | {crit} | {num} | **{vd}** |")
    P("")
    P("Definitions used above: *entry overshoot* of the bogie = max z_t1 while the vehicle enters (train "
      "front from 2.5 m to 32.5 m) minus the mean z_t1 in the mid-section window (all axles of vehicle 1 "
      "on the section, at least 10 m from both ends); *exit overshoot* = max(-z_t1) once the front axle has "
      "left (upward rebound beyond the static level); *mid-section fluctuation* = max |z_t1 - mean| in the "
      "mid window. For the body the same windows with max |a|. *Free vibration* = from 0.05 s after the "
      "last axle of vehicle 1 leaves the section to the end of the run. Wheelset local vibration: "
      "windows of min(0.3 s, 17.5 m / v) after the front axle enters (before the rear bogie enters) and "
      "0.6 s after it leaves; the signal is the contact compression P/kH = V - W of the front wheelset "
      "(equal to V off the section), detrended; from its largest extremum on, a damped sinusoid plus a "
      "linear trend is fitted by least squares (f, sigma, amplitude a0); delta = sigma/f; t_settle = time "
      "from the event until the fitted envelope drops below 0.01 mm. Body-acceleration and P peaks are "
      "dominated by short spikes when axles cross the section ends (see section 0), which is why claim 10 "
      "uses RMS and free-vibration amplitudes.\n")

    P("### Wheelset local vibration: all speeds\n")
    Mw = MW
    P(f"For reference, a wheelset on the Hertz spring over rigid ground with the primary suspension to a "
      f"fixed bogie has f = sqrt((kH + k1)/Mw)/2pi = " +
      ", ".join(f"{math.sqrt((kH + K1) / Mw) / (2 * math.pi):.1f} Hz" for kH in cfg.kHs) +
      f" and sigma = c1/(2 Mw) = {3.92e4 / (2 * Mw):.1f} 1/s for any kH (model.md quotes about 14 / 34 / 45 Hz "
      "on the compliant track).\n")
    P("| v [m/s] | kH [N/m] | where | f_fft [Hz] | f fit [Hz] | sigma [1/s] | delta | a0 [mm] | t_settle [s] |")
    P("|---|---|---|---|---|---|---|---|---|")
    for v in cfg.speeds:
        for kH in cfg.kHs:
            for ph in ("entry", "exit"):
                e = WL[(v, kH)][ph]
                P(f"| {v:g} | {kH:.1e} | {ph} | {fmt(e['f_fft'], 3)} | {fmt(e['f'], 3)} | {fmt(e['sigma'], 3)} | "
                  f"{fmt(e['delta'], 3)} | {fmt(e['amp0'], 3)} | {fmt(e['t_settle'], 3)} |")
    P("")
    P("Note: at the entry with the stiffest spring the local oscillation is tiny (a0 of a few hundredths of "
      "a mm) and strongly damped by the track, so its fit is poorly conditioned; its spectrum can be "
      "dominated by the element-passing line v/h.\n")

    # (c) mesh check
    P("## 3. Mesh check: is the Hertz-vs-rigid difference physical?\n")
    vm = cfg.mesh_speed
    P(f"v = {vm:g} m/s, kH = {kb:.1e} N/m vs rigid at {' and '.join(map(str, cfg.mesh_elements))} elements. "
      f"Element-passing frequency v/h: " +
      ", ".join(f"{ne_:d} elements: h = {L / ne_:.3g} m, v/h = {vm * ne_ / L:.0f} Hz" for ne_ in cfg.mesh_elements) +
      ". Line amplitudes are spectral amplitudes (Hann window, whole record) of the probe-L/4 acceleration "
      "and of P of the front wheelset of vehicle 1.\n")
    rows = []
    mesh = {}
    for ne_ in cfg.mesh_elements:
        H, R = find(results, vm, 1, kb, ne_), find(results, vm, 2, None, ne_)
        if H is None or R is None:
            continue
        mH, mR = metrics(H, cfg), metrics(R, cfg)
        d = {}
        d["peak a(L/4) H"], d["peak a(L/4) R"] = mH["a1_pk"], mR["a1_pk"]
        d["peak a(L/4) diff %"] = an.pct(mH["a1_pk"], mR["a1_pk"])
        d["RMS a(L/4) diff %"] = an.pct(mH["a1_rms"], mR["a1_rms"])
        d["peak v(L/4) diff %"] = an.pct(mH["v1_pk"], mR["v1_pk"])
        d["jerk RMS(L/4) diff %"] = an.pct(an.jerk_rms(H.t, H["probe[1].a"]), an.jerk_rms(R.t, R["probe[1].a"]))
        d["P veh.1 range H [kN]"] = mH["P1_max"] - mH["P1_min"]
        d["P veh.1 range R [kN]"] = mR["P1_max"] - mR["P1_min"]
        d["P veh.1 range diff %"] = an.pct(d["P veh.1 range H [kN]"], d["P veh.1 range R [kN]"])
        d["P train range H [kN]"] = mH["Pt_max"] - mH["Pt_min"]
        d["P train range R [kN]"] = mR["Pt_max"] - mR["Pt_min"]
        d["P train range diff %"] = an.pct(d["P train range H [kN]"], d["P train range R [kN]"])
        for ne2 in cfg.mesh_elements:
            f0 = vm * ne2 / L
            d[f"a(L/4) line {f0:.0f} Hz, H [m/s2]"] = an.line_amplitude(H.t, H["probe[1].a"], f0)
            d[f"a(L/4) line {f0:.0f} Hz, R [m/s2]"] = an.line_amplitude(R.t, R["probe[1].a"], f0)
            d[f"P1 line {f0:.0f} Hz, H [kN]"] = an.line_amplitude(H.t, H["vehicle[1].wheelset[1].P"], f0) / 1e3
            d[f"P1 line {f0:.0f} Hz, R [kN]"] = an.line_amplitude(R.t, R["vehicle[1].wheelset[1].P"], f0) / 1e3
        mesh[ne_] = d
        rows = list(d.keys())
    if len(mesh) >= 2:
        n0, n1 = cfg.mesh_elements[0], cfg.mesh_elements[1]
        P(f"| quantity | {n0} elements | {n1} elements | under refinement |")
        P("|---|---|---|---|")
        for k in rows:
            a, b = mesh[n0][k], mesh[n1][k]
            judge = ""
            if "diff %" in k:
                if not (math.isfinite(a) and math.isfinite(b)):
                    judge = "n/a"
                elif (abs(a) < 2 and abs(b) < 2):
                    judge = "negligible at both meshes"
                elif a * b > 0 and 0.5 <= abs(b) / abs(a) <= 2:
                    judge = "persists (physical)"
                elif a * b > 0:
                    judge = "same sign, magnitude changes > 2x (mesh-sensitive)"
                else:
                    judge = "changes sign (mesh artefact)"
            val = fpct if "diff %" in k else fmt
            P(f"| {k} | {val(a)} | {val(b)} | {judge} |")
        P("")
        P("Criterion: a Hertz-vs-rigid difference *persists* if it keeps its sign and changes by less "
          "than a factor 2 from the coarse to the fine mesh; otherwise it is attributed to the "
          "element-passing excitation (mesh artefact). Differences below 2 % at both meshes are negligible.\n")
    else:
        P("mesh runs missing\n")

    P("## 4. Figures\n")
    for key, path in figs.items():
        P(f"- {key}: ![{key}]({os.path.basename(path)})")
    P("")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    # findings.md: short, for the README
    fl = ["### Findings: the paper's claims through the FMU\n",
          f"Two-way Hertz (kH = {kb:.1e} N/m) vs rigid contact, {cfg.vehicles} vehicles, L = {L:g} m, "
          f"{ne} elements; full numbers and criteria in `out/report.md` (generated by `make run`).\n",
          "| claim | model gives | verdict |", "|---|---|---|"]
    for c, crit, num, vd in findings:
        fl.append(f"| {c} | {num} | **{vd}** |")
    fl.append("")
    fl.append("Figures (paper's figs. 4-9): " + ", ".join(
        f"[{k}](docs/figures/{FIGS[k]})" for k in figs) + "\n")
    with open(os.path.join(out, "findings.md"), "w") as f:
        f.write("\n".join(fl) + "\n")
    return findings
