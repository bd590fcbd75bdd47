"""The track-as-built study's report (DIR/track_as_built.md), its findings block for docs/results.md
(DIR/track_as_built_findings.md) and figures (study/track_as_built/figures.py). Every number comes
from the runs; no wall time goes into a file (a rerun must leave `git status` clean)."""

import math
import os

from study.core.fmu import CONTINUOUS, FRESH, ROUNDED, THREE_LAYER, TWO_LAYER
from study.track_as_built import fe, figures

# The tracks by the FMU's support names (and the British Rail track, a fitted continuous one).
NAMES = {CONTINUOUS: "continuous (paper)", TWO_LAYER: "two-layer (pads, sleepers)",
         THREE_LAYER: "three-layer (+ ballast)", "BR": "British Rail (Jenkins' data, continuous)"}
SHORT = {CONTINUOUS: "continuous", TWO_LAYER: "two-layer", THREE_LAYER: "three-layer", "BR": "BR (Jenkins)"}
JENKINS_HOLDS = 0.05   # Jenkins' dynamic part within 5 % of the damped single mass: "holds"
SOURCE = ("Jenkins, Stephenson, Clayton, Morland, Lyon, \"The effect of track and vehicle parameters on "
          "wheel/rail vertical dynamic forces\", Railway Engineering Journal 3 (1), 1974, pp. 2-16")


def jenkins_force_note(joints):
    """Where a P2 / Jenkins ratio is published: the two forces are not the same quantity."""
    m_t = joints["tracks"]["BR"][1]
    return ("P2 / Jenkins compares two different forces: Jenkins' P2 is the force in his single mass's track "
            "spring, the FMU's P2 is the wheel-rail contact force (R per axle). In the undamped impulse response "
            "the contact force is the spring force times M_w / (M_w + M_t) (the track mass's inertia takes the "
            f"rest), a factor of {contact_factor(joints['m_w'], m_t):.2f} on the BR track (M_t = {m_t:.0f} kg per "
            "axle) by itself; per track: " + ", ".join(
                f"{SHORT[name]} {contact_factor(joints['m_w'], fit[1]):.2f}" for name, fit in joints["tracks"].items())
            + ".")


def contact_factor(m_w, m_t):
    """The contact force over the spring force of an undamped wheel-on-mass impulse response."""
    return m_w / (m_w + m_t)


def kn(x):
    return f"{x / 1e3:.0f}"


# ---- 1. sleeper passing --------------------------------------------------------------------------

def passing_section(rows, cfg, p):
    lo, hi = cfg.passing_window
    continuous = [r["rms"] for r in rows if r["support"] == CONTINUOUS]
    out = ["## 1. Sleeper passing (smooth rail, nonlinear Hertz, 1 vehicle, solver.dt = 1e-4 s)", "",
           f"Mesh: {figures.mesh_text(cfg.passing_mesh(p))} (finer than the impacts': sleeper passing converges "
           "there, docs/convergence-discrete.md). "
           f"P RMS: axle 1 while it runs from {lo:g} to {hi:g} m (per axle; per wheel is half). Rail seat: the "
           "peak pad force of the sleeper nearest 50 m while the vehicle passes (both rail seats; one seat "
           "carries half)." + (" The continuous track has no sleepers: its P RMS "
                                f"({min(continuous):.0f}-{max(continuous):.0f} N) is element passing at v / h, a "
                                "mesh effect that the finer mesh shrinks (physically zero), not a track effect."
                                if continuous else ""), "",
           "| support | speed (m/s) | v / l_s (Hz) | P RMS per axle (N) | peak rail-seat load, both seats (kN) |",
           "| --- | --- | --- | --- | --- |"]
    for r in rows:
        discrete = r["support"] != CONTINUOUS
        out.append(f"| {NAMES[r['support']]} | {r['speed']:g} | {r['f_passing']:.0f} | {r['rms']:.0f} | "
                   f"{r['seat'] / 1e3:.1f} |" if discrete else
                   f"| {NAMES[r['support']]}: mesh effect | {r['speed']:g} | - | {r['rms']:.0f} | - |")
    return out + [""]


# ---- 2. dipped joints ----------------------------------------------------------------------------

def dynamic(joints, row, key):
    return row[key] - joints["q"]


def speed_rows(joints, name):
    """One row per speed of a track (all angles give the same ratios: every prediction is linear)."""
    rows = [r for r in joints["rows"] if r["track"] == name]
    return [r for r in rows if r["angle"] == rows[0]["angle"]]


def damping_check(joints, name):
    """Jenkins' light-damping factor 1 - C pi / (4 sqrt(K (M_w + M_t))) against what damping does to
    the single mass's response to the joint's middle kink alone (damped / undamped peak), per
    speed: (Jenkins' factor, the single mass's ratios)."""
    k, m_t, c, _ = joints["tracks"][name]
    factor = 1 - c * math.pi / (4 * math.sqrt(k * (joints["m_w"] + m_t)))
    return factor, [r["kink_damping"] for r in speed_rows(joints, name)]


def span(values, fmt="{:.2f}"):
    lo, hi = min(values), max(values)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else f"{fmt.format(lo)}-{fmt.format(hi)}"


def fits_table(joints):
    out = ["| track | K (N/m) | M_t (kg) | C (N s/m) | f2 (Hz) | zeta | Jenkins' damping factor | single mass: "
           "damped / undamped peak at one kink | Jenkins / damped single mass at the joint, P2 - Q |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, (k, m_t, c, f2) in joints["tracks"].items():
        factor, ratios = damping_check(joints, name)
        jenkins = [dynamic(joints, r, "jenkins") / dynamic(joints, r, "single_mass") for r in speed_rows(joints, name)]
        zeta = fe.damping_ratio(k, m_t, c, joints["m_w"])
        out.append(f"| {NAMES[name]} | {k:.3e} | {m_t:.0f} | {c:.3e} | {f2:.1f} | {zeta:.3f} | {factor:.3f} | "
                   f"{span(ratios, '{:.3f}')} | {span(jenkins)} |")
    return out


def br_table(joints, p):
    w, rail = fe.JENKINS_PER_WHEEL, fe.BR_RAIL_PER_RAIL
    k, m_t, c, f2 = joints["tracks"]["BR"]
    br = joints["br"]
    return ["| quantity | Jenkins, per wheel (one rail) | doubled: per axle | the FMU track |",
            "| --- | --- | --- | --- |",
            f"| equivalent track stiffness K (N/m) | {w['K']:.3g} | {2 * w['K']:.3g} | "
            f"{k:.4g} (its static point stiffness) |",
            f"| equivalent track mass M_t (kg) | {w['M_t']:g} | {2 * w['M_t']:g} | "
            f"{m_t:.4g} (fitted at f2 = {f2:.1f} Hz) |",
            f"| equivalent track damping C (N s/m) | {w['C']:.3g} | {2 * w['C']:.4g} | "
            f"{c:.4g} |",
            f"| rail EI (N m^2) | {rail['EI']:.3g} | {2 * rail['EI']:.3g} | "
            f"track.EI = {br['track.EI']:.3g} |",
            f"| rail mass (kg/m) | {rail['m']:g} | {2 * rail['m']:g} | track.m = "
            f"{br['track.m']:.4g} (fitted to M_t: rails plus the sleepers' share) |",
            f"| foundation | - | - | track.k = {br['track.k']:.4g} N/m^2, track.c = {br['track.c']:.4g} N s/m^2 "
            "(fitted to K and C) |",
            f"| unsprung mass (kg) | not used: the study's vehicle | - | vehicle.Mw = {p['vehicle.Mw']:g} per axle "
            f"({p['vehicle.Mw'] / 2:g} per wheel) |"]


def joint_rows_table(joints):
    out = ["| track | angle (mrad) | speed (m/s) | P1 (kN) | P2 (kN) | P2 per wheel (kN) | single-mass P2 (kN) | "
           "Jenkins P2, spring force (kN) | P2 / single mass | P2 / Jenkins |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in joints["rows"]:
        out.append(f"| {SHORT[r['track']]} | {1e3 * r['angle']:g} | {r['speed']:g} | {kn(r['p1'])} | {kn(r['p2'])} | "
                   f"{kn(r['p2'] / 2)} | {kn(r['single_mass'])} | {kn(r['jenkins'])} | "
                   f"{r['p2'] / r['single_mass']:.2f} | {r['p2'] / r['jenkins']:.2f} |")
    return out


def jenkins_verdicts(joints):
    """Per track: whether Jenkins' light-damping correction holds, i.e. is within JENKINS_HOLDS of
    what damping does to the single mass's P2 - Q (its damped over its undamped response)."""
    lines = []
    for name, (k, m_t, c, _) in joints["tracks"].items():
        factor, ratios = damping_check(joints, name)
        worst = max((factor / r for r in ratios), key=lambda x: abs(x - 1))
        zeta = fe.damping_ratio(k, m_t, c, joints["m_w"])
        verdict = "holds" if abs(worst - 1) <= JENKINS_HOLDS else "does not hold"
        lines.append(f"- {NAMES[name]}: zeta = {zeta:.3f}; Jenkins' factor {factor:.3f} against the single mass's "
                     f"{span(ratios, '{:.3f}')}: his P2 - Q {100 * (worst - 1):+.0f} % from damping alone, the "
                     f"light-damping assumption {verdict}.")
    return lines


def joint_section(joints, cfg, p):
    speeds = cfg.joint_speeds
    out = [f"## 2. Dipped joints (nonlinear Hertz, total angle {', '.join(f'{1e3 * a:g}' for a in cfg.joint_angles)} "
           f"mrad, {cfg.joint_ramp:g} m ramps, kinks rounded over {cfg.joint_smoothing:g} m)", "",
           f"Axle 1 starts {cfg.joint_lead:g} m before the first ramp (equilibrium start). P1: the largest R of "
           "axle 1 within 2 ms after the joint; P2: the largest R from 2 ms to 0.6 / f2 after it. Per axle (both "
           "wheels) unless a column says per wheel. solver.dt = min(5e-5 s, smoothing / (10 v)) (the FMU's "
           "v dt <= l / 10 rule for the rounding, the shortest feature). The single-mass model of each track: K "
           "the static point stiffness at the joint, M_t and C fitted to the point receptance 1/H = K - w^2 M_t "
           "+ i w C at its own P2 frequency (an independent dense FE assembly of model.md 2, 2b: "
           "study/track_as_built/fe.py); a rigid wheel on it over the same profile. It is linear, so its P2 - Q and "
           "Jenkins' scale with the angle. Jenkins' formula with the same K, M_t, C.", ""]
    out += fits_table(joints)
    out += ["", f"### The British Rail track ({1e3 * cfg.br_angle:g} mrad)", "",
            f"Source of the data: {SOURCE}; the values as quoted in the literature that uses the formula (the "
            "search of this session found the paper's record, not its tables: check them against the paper). "
            "Per wheel in the source; doubled for both rails (model.md 2b). A continuous track (support "
            f"{cfg.code('track.support', CONTINUOUS)}, "
            f"{int(p['track.elements'])} elements) is fitted so that its single mass is Jenkins' (K from "
            "track.k; M_t, C from track.m, track.c, scaled until the fit matches):", ""]
    out += br_table(joints, p)
    out += ["", "### P1 and P2", "", jenkins_force_note(joints), ""] + joint_rows_table(joints)
    out += ["", "Where Jenkins' light-damping assumption holds: his formula is an undamped single mass's "
            "impulse response (its spring force) times a first-order damping correction 1 - C pi / (4 sqrt(K "
            "(M_u + M_t))). What damping really does to that impulse response: the single mass (same K, M_t, C) "
            "at the joint's middle kink alone, its damped over its undamped peak contact force; 'holds' means "
            f"Jenkins' factor is within {100 * JENKINS_HOLDS:.0f} % of that ratio at every speed "
            f"({', '.join(f'{v:g}' for v in speeds)} m/s). The rest of the Jenkins / single-mass column is not "
            "damping: the contact force is the spring force less the track mass's inertia (a factor M_w / (M_w + "
            "M_t) in the undamped impulse response), and the vibration left by the first ramp's kink adds to "
            "the joint's with a phase set by the ramp's passage time.", ""]
    out += jenkins_verdicts(joints)
    out += ["- The three-layer track's ballast resonance sits near P2: no single mass describes it "
            "(docs/track.md), so its single-mass and Jenkins columns are estimates of a model that does not fit.",
            "- The BR track carries its sleepers' mass on the beam (no pads), so its P1 is not BR track's: only "
            "its P2 is the comparison this track is for.", ""]
    return out


# ---- 3. wheel flat -------------------------------------------------------------------------------

def flat_section(flats, cfg, p):
    r_w = p["wheel.radius"]
    lo, hi = cfg.flat_window
    out = [f"## 3. Wheel flat ({1e3 * cfg.flat_length:g} mm, axle 1, nonlinear Hertz), both depth conventions", "",
           f"`wheel.flat.kind` = {cfg.code('wheel.flat.kind', ROUNDED)}: a rounded (worn) flat, d = l^2 / (16 R) = "
           f"{1e3 * cfg.flat_length ** 2 / (16 * r_w):.3f} mm (model.md 4b); {cfg.code('wheel.flat.kind', FRESH)}: "
           "a fresh flat, d = l^2 / (8 R) = "
           f"{1e3 * cfg.flat_length ** 2 / (8 * r_w):.3f} mm (R = {r_w:g} m); the same haversine shape. Peak R of "
           f"axle 1 while it runs {lo:g}-{hi:g} m (4 impacts at different places relative to the sleepers); "
           "solver.dt = min(1e-4 s, l / (20 v)).", "",
           "| support | speed (m/s) | dt (s) | rounded: peak R per axle (kN) | per wheel (kN) | fresh: peak R per axle "
           "(kN) | per wheel (kN) | fresh / rounded | min R per axle, rounded / fresh (kN) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    by = {(r["support"], r["kind"], r["speed"]): r for r in flats}
    for s in figures.supports_in(cfg, flats):
        for v in cfg.flat_speeds:
            a, b = by[(s, ROUNDED, v)], by[(s, FRESH, v)]
            out.append(f"| {NAMES[s]} | {v:g} | {a['dt']:.2e} | {kn(a['peak'])} | {kn(a['peak'] / 2)} | {kn(b['peak'])} | "
                       f"{kn(b['peak'] / 2)} | {b['peak'] / a['peak']:.2f} | {kn(a['min'])} / {kn(b['min'])} |")
    return out + [""]


# ---- the findings block and the files --------------------------------------------------------------

# ---- 4. the Timoshenko rail ---------------------------------------------------------------------

def pinned_pinned(p, timoshenko):
    """The pinned-pinned frequency of the rail at the sleeper spacing, Hz: the simply supported span's
    first mode (model.md 2b; 2f for the Timoshenko rail, the smaller root of its quadratic in w^2)."""
    ei, m, spacing = p["track.EI"], p["track.m"], p["track.sleeper.spacing"]
    k2 = (math.pi / spacing) ** 2
    if not timoshenko:
        return math.sqrt(ei / m) * k2 / (2 * math.pi)
    kga, rhoi = p["track.rail.kGA"], p["track.rail.rhoI"]
    a, b, c = rhoi * m / kga, -(m + (rhoi + m * ei / kga) * k2), ei * k2 * k2
    return math.sqrt((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)) / (2 * math.pi)


def rail_mesh_text(p, cfg):
    bays = round(p["track.length"] / p["track.sleeper.spacing"])
    return (f"{cfg.timoshenko_per_bay} elements per bay, each split into 4 ({4 * cfg.timoshenko_per_bay} per bay, "
            f"{4 * bays * cfg.timoshenko_per_bay} elements); continuous {cfg.timoshenko_continuous_elements} x 4 "
            f"elements (h = {p['track.length'] / (4 * cfg.timoshenko_continuous_elements):g} m)")


def rail_section(rail, cfg, p):
    out = ["## 4. The Timoshenko rail (track.rail = 2) against the Euler-Bernoulli rail", "",
           f"Timoshenko rail: kGA = {p['track.rail.kGA']:.3g} N, rhoI = {p['track.rail.rhoI']:.3g} kg m (a UIC60 pair, "
           f"model.md 2f); mesh: {rail_mesh_text(p, cfg)}, the element length of the Euler-Bernoulli passing runs "
           "(section 1). The Euler-Bernoulli values are those of sections 1 and 2 (its impacts on their mesh). "
           f"Pinned-pinned frequency at l_s = {p['track.sleeper.spacing']:g} m: {pinned_pinned(p, False):.0f} Hz "
           f"Euler-Bernoulli, {pinned_pinned(p, True):.0f} Hz Timoshenko (closed forms; the FMU's receptance peak "
           "is within 0.2 % of the Timoshenko one, docs/track.md).", "",
           "**Sleeper passing on the Timoshenko rail.** Inside an element the interdependent-interpolation "
           "element's nodal interpolation misses the element's own shear deflection with its nodes held, "
           "F h / (4 kGA) at mid-element (about 1 % of the static deflection at h = 0.125 m), an error O(h) where "
           "Hermite's is O(h^3). The wheel sees that flexibility in series with its contact (docs/track.md), which "
           "makes the static deflection under it exact on the rail's bare spans between sleepers and right to "
           "O(h^2) on the continuous foundation (+0.05 % of it at mid-element, h = 0.125 m; "
           "tests/oracles_timoshenko.rs). On the discrete tracks the Timoshenko rows are sleeper passing: "
           f"{span([r['rms_t'] / r['rms'] for r in rail['passing'] if r['support'] != CONTINUOUS])}x the "
           "Euler-Bernoulli rail's (their convergence in mesh and dt: docs/convergence-discrete.md). On the "
           "continuous track, where sleeper passing is zero, the "
           f"{span([r['rms_t'] for r in rail['passing'] if r['support'] == CONTINUOUS], '{:.0f}')} N that remain "
           "are element passing at v / h on a foundation the element's constant shear cannot follow inside it "
           "(a mesh effect, marked as such).", "",
           "| support | speed (m/s) | P RMS per axle, Euler-Bernoulli (N) | P RMS per axle, Timoshenko (N) | Timoshenko / EB |",
           "| --- | --- | --- | --- | --- |"]
    for r in rail["passing"]:
        mark = ": mesh effect" if r["support"] == CONTINUOUS else ""
        out.append(f"| {NAMES[r['support']]}{mark} | {r['speed']:g} | {r['rms']:.0f} | {r['rms_t']:.0f} | "
                   f"{r['rms_t'] / r['rms']:.2f} |")
    out += ["", f"Dipped joint, {1e3 * cfg.timoshenko_angle:g} mrad (section 2's joint), R per axle:", "",
            "| support | speed (m/s) | P1 EB (kN) | P1 Timoshenko (kN) | P2 EB (kN) | P2 Timoshenko (kN) |",
            "| --- | --- | --- | --- | --- | --- |"]
    for r in rail["joints"]:
        out.append(f"| {NAMES[r['support']]} | {r['speed']:g} | {kn(r['p1'])} | {kn(r['p1_t'])} | {kn(r['p2'])} | "
                   f"{kn(r['p2_t'])} |")
    return out + [""]


def rail_finding(rail, p):
    return (f"- The Timoshenko rail (model.md 2f; pinned-pinned frequency {pinned_pinned(p, True):.0f} Hz against "
            f"{pinned_pinned(p, False):.0f} Hz at l_s = {p['track.sleeper.spacing']:g} m): at the 10 mrad joint P1 is "
            f"{span([r['p1_t'] / r['p1'] for r in rail['joints']])}x and P2 "
            f"{span([r['p2_t'] / r['p2'] for r in rail['joints']], '{:.3f}')}x the Euler-Bernoulli rail's (all "
            "supports and joint speeds). Its sleeper passing on the discrete tracks (the wheel sees the "
            "element's shear flexibility in series with its contact, docs/track.md) is "
            f"{span([r['rms_t'] / r['rms'] for r in rail['passing'] if r['support'] != CONTINUOUS])}x the "
            "Euler-Bernoulli rail's ("
            f"{span([r['rms_t'] for r in rail['passing'] if r['support'] != CONTINUOUS], '{:.0f}')} N per axle); "
            f"on the continuous track {span([r['rms_t'] for r in rail['passing'] if r['support'] == CONTINUOUS], '{:.0f}')} "
            "N remain, element passing on the foundation, a mesh effect (section 4 of the report).")


def findings(results, cfg, p):
    joints, flats = results["joints"], results["flats"]
    mid = sorted(cfg.joint_angles)[len(cfg.joint_angles) // 2]
    out = ["Nonlinear Hertz, one vehicle, " + figures.mesh_text(p) + ". Forces per axle (the FMU's R) unless marked "
           "per wheel (half). Full tables: [docs/track-as-built-report.md](track-as-built-report.md).", "",
           f"| track | zeta of P2 | f2 (Hz) | P2 at {1e3 * mid:g} mrad, {'/'.join(f'{v:g}' for v in cfg.joint_speeds)} m/s (kN) "
           "| P2 / single mass | P2 / Jenkins |", "| --- | --- | --- | --- | --- | --- |"]
    for name, (k, m_t, c, f2) in joints["tracks"].items():
        rows = [r for r in joints["rows"] if r["track"] == name and r["angle"] == (mid if name != "BR" else cfg.br_angle)]
        sm = [r["p2"] / r["single_mass"] for r in rows]
        jk = [r["p2"] / r["jenkins"] for r in rows]
        out.append(f"| {NAMES[name]} | {fe.damping_ratio(k, m_t, c, joints['m_w']):.3f} | {f2:.1f} | "
                   f"{'/'.join(kn(r['p2']) for r in rows)} | {span(sm)} | {span(jk)} |")
    out += ["", jenkins_force_note(joints), ""]
    out += ["Jenkins' light-damping factor against what damping does to the single mass's response to one kink "
            f"(within {100 * JENKINS_HOLDS:.0f} %: holds):"]
    out += jenkins_verdicts(joints)
    out += ["- The three-layer track is no single mass near P2 (its ballast resonates there): the FMU's P2 is "
            "above the single-mass estimate (table), whatever the damping."]
    out += ["", flat_finding(flats, cfg), rail_finding(results["rail"], p), ""]
    return out


def flat_finding(flats, cfg):
    worst = {kind: max((r for r in flats if r["kind"] == kind), key=lambda r: r["peak"]) for kind in cfg.kinds}
    ratios = [b["peak"] / a["peak"] for a in flats if a["kind"] == ROUNDED for b in flats
              if b["kind"] == FRESH and (b["support"], b["speed"]) == (a["support"], a["speed"])]
    r, f = worst[ROUNDED], worst[FRESH]
    return (f"- Wheel flat {1e3 * cfg.flat_length:g} mm: the largest peak R is {kn(r['peak'])} kN per axle "
            f"({kn(r['peak'] / 2)} kN per wheel) for the rounded flat ({NAMES[r['support']]}, {r['speed']:g} m/s) "
            f"and {kn(f['peak'])} kN per axle ({kn(f['peak'] / 2)} kN per wheel) for the fresh one "
            f"({NAMES[f['support']]}, {f['speed']:g} m/s); twice the depth raises the peak by "
            f"{span(ratios)}x over {min(cfg.flat_speeds):g}-{max(cfg.flat_speeds):g} m/s and the three supports.")


def write(out_dir, p, cfg, results):
    lines = ["# The track as built: continuous, two-layer and three-layer track", "",
             "From `study/track_as_built/run.py` (`make run`, stage 3); model: docs/model.md 2b, docs/track.md. "
             "Forces per axle (the FMU's R) unless a column says per wheel. Mesh: " + figures.mesh_text(p) + ".", ""]
    lines += passing_section(results["passing"], cfg, p)
    lines += joint_section(results["joints"], cfg, p)
    lines += flat_section(results["flats"], cfg, p)
    lines += rail_section(results["rail"], cfg, p)
    names = figures.draw(out_dir, p, cfg, results)
    lines += ["## Figures", ""] + [f"![{n[:-4]}]({n})" for n in names] + [""]
    lines += ["## Not done here (left)", "",
              "- the mesh x dt convergence table of the published impact numbers (elements per bay 2/4/8, "
              "solver.dt 1e-4/5e-5/2.5e-5);",
              "- the lift-off study on the discrete track as dynamic amplification factors;",
              "- the British Rail vehicle's own unsprung mass (the run uses the study's vehicle).", ""]
    with open(os.path.join(out_dir, "track_as_built.md"), "w") as f:
        f.write("\n".join(lines))
    block = findings(results, cfg, p) + [f"![{n[:-4]}](figures/{n})" for n in names]
    with open(os.path.join(out_dir, "track_as_built_findings.md"), "w") as f:
        f.write("\n".join(block) + "\n")
