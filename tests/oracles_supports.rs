//! The discrete supports (model.md 2b): track.support = 2 (pads, sleepers, one substructure
//! spring) and 3 (pads, sleepers, shear-coupled ballast masses on the subgrade).
//!
//! Oracles: the static deflection against the continuous beam on the equivalent foundation, the
//! pinned-pinned frequency as a peak of the mid-bay receptance in the frequency domain, the
//! sleeper-passing line in the contact force, energy conservation without damping, and the P2
//! force at a dipped joint against a damped single-mass model of each track. Plus fast = reference.

mod common;

use common::beam::Beam;
use common::frequency::{cdiv, magnitude, peaks, receptance};
use common::sim::*;
use common::{report, report_value};
use std::f64::consts::PI;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, Simulation, SolverKind, SolverSettings, Support, TrackConfig};
use traintrack::traintrack::variables::TrackSupportCode;

const SUPPORTS: [Support; 2] = [Support::TwoLayer, Support::ThreeLayer];

fn on(support: Support, mut c: Config) -> Config {
    c.track.support = support;
    c
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

// ---------------------------------------------------------------------------------------------
// fast = reference

/// Two vehicles on a 40 m discrete track: the front axles leave it and the rear ones enter within
/// the run, over a dip, with a wheel flat on axle 2.
fn crossing(support: Support, contact: ContactModel, method: SolverKind) -> Config {
    let mut c = on(
        support,
        Config {
            contact,
            solver: SolverSettings {
                method,
                ..Default::default()
            },
            vehicles: 2,
            speed: 40.0,
            x0: 35.0,
            track: TrackConfig {
                length: 40.0,
                ..Default::default()
            },
            probes: Probes::at(&[10.0, 20.0, 30.0]),
            ..Default::default()
        },
    );
    c.rail.dip_depth = 2e-3;
    c.rail.dip_length = 1.0;
    c.rail.dip_x = 30.0;
    c.rail.flat_length = 0.05;
    c.rail.flat_axle = 2;
    c
}

#[test]
fn fast_equals_reference_on_both_discrete_supports_with_every_law() {
    let steps = 3500; // front axle leaves at 0.19 s, the last axle enters at 0.31 s
    for support in SUPPORTS {
        for contact in ContactModel::ALL {
            let mut sims = [SolverKind::Fast, SolverKind::Reference]
                .map(|m| Simulation::new(&crossing(support, contact, m)).unwrap());
            let q = sims[0].config().axle_load();
            let (mut diff, mut scale, mut force) = ([0.0_f64; 4], [0.0_f64; 4], 0.0_f64);
            let (mut entered, mut left) = (false, false);
            for _ in 0..steps {
                for sim in &mut sims {
                    sim.step(1e-4).unwrap();
                }
                let (a, b) = (sims[0].state(), sims[1].state());
                for (k, (x, y)) in [(&a.q, &b.q), (&a.qd, &b.qd), (&a.x, &b.x), (&a.xd, &b.xd)]
                    .into_iter()
                    .enumerate()
                {
                    diff[k] = diff[k].max(max_diff(x, y));
                    scale[k] = scale[k].max(max_abs(y));
                }
                force = force.max(max_diff(&a.p, &b.p) / q);
                let x_front = sims[0].x_front();
                left |= x_front - 2.5 > 40.0;
                entered |= x_front - 47.5 > 0.0;
            }
            assert!(entered && left, "axles entered and left");
            let trajectory = (0..4).map(|k| diff[k] / scale[k]).fold(0.0, f64::max);
            println!(
                "EQUIVALENCE {support:?} {contact:?}: trajectory {trajectory:.3e}, contact force {force:.3e} of Q"
            );
            assert!(
                trajectory < 1e-10,
                "{support:?} {contact:?}: trajectory differs by {trajectory:.3e}"
            );
            assert!(force < 1e-10, "{support:?} {contact:?}: P differs by {force:.3e} Q");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Static deflection

fn bare(support: Support, length: f64) -> Config {
    let mut c = on(support, bare_track(length, 200));
    c.probes = Probes::at(&[length / 4.0, length / 2.0, 3.0 * length / 4.0]);
    c
}

/// w0 = P beta / (2 k) on the infinite continuous beam with the support's equivalent foundation.
fn continuous_w0(c: &Config, p: f64) -> f64 {
    let k = c.track.equivalent_k();
    let beta = (k / (4.0 * c.track.ei)).powf(0.25);
    p * beta / (2.0 * k)
}

/// Deflection under 100 kN over a sleeper and at mid-bay, over the continuous beam's.
fn discreteness(c: &Config) -> (f64, f64) {
    let p = 1e5;
    let ls = c.track.sleepers.spacing;
    let over = 80.5 * ls; // sleeper 80 of 160
    let mid = 80.0 * ls; // between sleepers 79 and 80
    let w0 = continuous_w0(c, p);
    let at = |x: f64| {
        let (sim, q) = static_deflection(c, x, p);
        sim.system().track.shape_at(x).unwrap().interpolate(&q)
    };
    (at(over) / w0, at(mid) / w0)
}

/// The rail on discrete sleepers against the continuous beam on k_eq = (series stiffness) / l_s.
/// The continuous layer spreads its stiffness evenly; the sleepers put it in a comb. Over a sleeper
/// the load meets a spring directly and the rail deflects a little less (measured 0.99700); at
/// mid-bay it must bend across the bay to reach the two nearest springs and deflects a little more
/// (1.00552; an independent computation gave 0.997 and 1.0055). The correction is small because
/// the bay is short against the beam's wavelength 2 pi / beta = 5.2 m (a load rests on about eight
/// sleepers): the comb's first harmonic, wavenumber 2 pi / l_s = 10 rad/m, meets a rail whose
/// bending stiffness there, EI (2 pi / l_s)^4 = 1.3e11 N/m^2, is about 1200 times k_eq, so it
/// perturbs the deflection by parts per thousand.
#[test]
fn static_deflection_matches_the_continuous_beam_on_the_equivalent_foundation() {
    let c2 = bare(Support::TwoLayer, 100.0);
    let (over, mid) = discreteness(&c2);
    report_value("static deflection, support 2, over a sleeper", "w / w0(k_eq)", over);
    report_value("static deflection, support 2, mid-bay", "w / w0(k_eq)", mid);
    assert!((over - 0.997).abs() < 1e-3, "support 2 over a sleeper: {over}");
    assert!((mid - 1.0055).abs() < 1e-3, "support 2 mid-bay: {mid}");
    assert!(mid > over, "the rail between sleepers is softer");

    // Support 3 without shear: the same oracle with its own series stiffness.
    let mut c3 = bare(Support::ThreeLayer, 100.0);
    c3.track.sleepers.shear_k = 0.0;
    c3.track.sleepers.shear_c = 0.0;
    let (over3, mid3) = discreteness(&c3);
    report_value(
        "static deflection, support 3 without shear, over a sleeper",
        "w / w0(k_eq)",
        over3,
    );
    report_value(
        "static deflection, support 3 without shear, mid-bay",
        "w / w0(k_eq)",
        mid3,
    );
    assert!(
        (over3 - 0.997).abs() < 1e-3,
        "support 3 (k_w = 0) over a sleeper: {over3}"
    );
    assert!((mid3 - 1.0055).abs() < 1e-3, "support 3 (k_w = 0) mid-bay: {mid3}");

    // With the shear coupling the ballast masses share the load with their neighbours: the point
    // load spreads over more sleepers and the track is stiffer.
    let c3w = bare(Support::ThreeLayer, 100.0);
    let (over3w, _) = discreteness(&c3w);
    let stiffening = over3 / over3w - 1.0;
    report_value(
        "static deflection, support 3, shear stiffening",
        "w(k_w = 0) / w - 1",
        stiffening,
    );
    assert!(
        (0.05..0.15).contains(&stiffening),
        "support 3: shear coupling stiffens the point stiffness by {stiffening}"
    );
}

#[test]
fn the_static_deflection_is_continuous_beam_like_at_other_spacings_and_meshes() {
    // 0.6 m spacing (Zhai's), 4 elements per bay: still a few 0.1 % from the continuous beam.
    let mut c = bare(Support::TwoLayer, 96.0);
    c.track.sleepers.spacing = 0.6;
    c.track.sleepers.elements_per_bay = 4;
    let (over, mid) = discreteness(&c);
    report_value(
        "static deflection, support 2, l_s = 0.6, 4 per bay, over a sleeper",
        "w / w0",
        over,
    );
    report_value(
        "static deflection, support 2, l_s = 0.6, 4 per bay, mid-bay",
        "w / w0",
        mid,
    );
    assert!((over - 1.0).abs() < 0.01 && (mid - 1.0).abs() < 0.01, "{over} {mid}");
    // Hermite cubics are exact for a beam loaded at its nodes: the mesh does not change it.
    let mut c2 = c.clone();
    c2.track.sleepers.elements_per_bay = 2;
    let (over2, mid2) = discreteness(&c2);
    assert!(
        (over2 - over).abs() < 1e-9 && (mid2 - mid).abs() < 1e-9,
        "{over2} vs {over}, {mid2} vs {mid}"
    );
}

// ---------------------------------------------------------------------------------------------
// Frequency domain (common::frequency: the receptance from M, C and K, its peaks)

fn pinned_pinned(c: &Config) -> f64 {
    let ls = c.track.sleepers.spacing;
    (PI / ls).powi(2) * (c.track.ei / c.track.mass).sqrt() / (2.0 * PI)
}

/// The rail's pinned-pinned resonance: the bending mode with its nodes at the sleepers, so the
/// pads do not move and its frequency is that of a simply supported span l_s. It is a peak of the
/// mid-bay receptance (and an anti-resonance over a sleeper). Found in the frequency domain from
/// M, C and K: Newmark at dt = 1e-4 s lengthens a 1.3 kHz period by about 5 %.
#[test]
fn pinned_pinned_frequency_is_a_peak_of_the_mid_bay_receptance() {
    for (spacing, expected_khz) in [(0.625, 1.31), (0.6, 1.42)] {
        for support in SUPPORTS {
            let mut c = bare(support, 60.0);
            c.track.sleepers.spacing = spacing;
            c.track.sleepers.elements_per_bay = 4;
            let f_pp = pinned_pinned(&c);
            assert!((f_pp / 1e3 - expected_khz).abs() < 0.01, "f_pp = {f_pp}");
            let sim = new_sim(&c);
            let mid_bay = 48.0 * spacing; // between sleepers 47 and 48, near the middle
            let found = peaks(&sim, mid_bay, 0.8 * f_pp, 1.25 * f_pp);
            assert_eq!(found.len(), 1, "one resonance near f_pp: {found:?}");
            let f = found[0];
            // The rail's Kelvin-Voigt damping mu EI w_xxxx gives the mode zeta = mu w_pp / 2, and a
            // displacement receptance peaks at w_pp sqrt(1 - 2 zeta^2) (0.74 % below f_pp here).
            let zeta = PI * f_pp * c.track.mu;
            let expected = f_pp * (1.0 - 2.0 * zeta * zeta).sqrt();
            let error = report(
                &format!(
                    "pinned-pinned frequency, support {}, l_s = {spacing} m",
                    TrackSupportCode::from(support).code()
                ),
                100.0 * (f / expected - 1.0).abs(),
            );
            println!(
                "  peak {f:.1} Hz; f_pp = (pi / l_s)^2 sqrt(EI / m) / 2 pi = {f_pp:.1} Hz, zeta = {zeta:.4}, f_pp sqrt(1 - 2 zeta^2) = {expected:.1} Hz"
            );
            // Measured: 0.03 % at 0.625 m, 0.3 % at 0.6 m (the mass line below it tilts the peak).
            assert!(
                error < 1.0,
                "support {support:?}, l_s = {spacing}: peak at {f} Hz vs {expected} Hz"
            );
            // Over a sleeper the same frequency is a trough, not a peak.
            let over = 47.5 * spacing;
            let at_pp = magnitude(receptance(&sim, over, over, 2.0 * PI * f_pp));
            let below = magnitude(receptance(&sim, over, over, 2.0 * PI * 0.85 * f_pp));
            assert!(at_pp < below, "over a sleeper f_pp is no peak");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Sleeper passing

/// Contact force of axle 1 of one vehicle on a smooth track, sampled every step while the axle
/// is between 20 m and 80 m.
fn smooth_run(support: Support, speed: f64) -> Vec<f64> {
    let mut c = on(support, Config::default());
    c.vehicles = 1;
    c.speed = speed;
    let mut sim = new_sim(&c);
    let mut p = Vec::new();
    let t_end = (80.0 + 2.5) / speed;
    run_with(&mut sim, t_end, |s| {
        let w = s.wheelset(0, 0);
        if w.position > 20.0 {
            p.push(w.p);
        }
    });
    p
}

/// Amplitude of the line at frequency f in x sampled at dt (a single-bin DFT over a whole
/// number of periods, the mean removed).
fn line(x: &[f64], dt: f64, f: f64) -> f64 {
    let periods = (x.len() as f64 * dt * f).floor();
    let n = (periods / (f * dt)).round() as usize;
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (i, v) in x[..n].iter().enumerate() {
        let a = 2.0 * PI * f * i as f64 * dt;
        re += (v - mean) * a.cos();
        im += (v - mean) * a.sin();
    }
    2.0 * (re * re + im * im).sqrt() / n as f64
}

/// A wheel rolling on a smooth rail over discrete sleepers feels the rail's stiffness vary with
/// the spacing: the contact force carries a line at v / l_s. Its amplitude stands far above the
/// neighbouring frequencies, and the continuous track has no such line.
#[test]
fn the_contact_force_carries_the_sleeper_passing_line() {
    let dt = 1e-4;
    for speed in [30.0, 50.0] {
        let f_sp = speed / 0.625;
        for support in [Support::TwoLayer, Support::ThreeLayer, Support::Continuous] {
            let p = smooth_run(support, speed);
            let at = line(&p, dt, f_sp);
            let around = [0.7, 0.8, 1.2, 1.3].map(|r| line(&p, dt, r * f_sp));
            let background = around.iter().fold(0.0_f64, |m, &x| m.max(x));
            report_value(
                &format!(
                    "sleeper passing at {speed} m/s, support {}",
                    TrackSupportCode::from(support).code()
                ),
                &format!("line at v / l_s = {f_sp} Hz [N] (background {background:.3e} N)"),
                at,
            );
            match support {
                Support::TwoLayer | Support::ThreeLayer => {
                    assert!(
                        at > 10.0 * background,
                        "{support:?} {speed}: line {at} N, background {background} N"
                    );
                    assert!(at > 1.0, "{support:?} {speed}: line {at} N");
                }
                // The continuous track's mesh (0.5 m elements) passes at other frequencies.
                Support::Continuous => assert!(at < 2.0, "continuous track: line {at} N at v / l_s"),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Energy

/// With all damping off a standing train given an initial vertical velocity conserves
/// kinetic + elastic - sum Q_j W_j on the discrete tracks (Newmark's average acceleration
/// conserves the quadratic energy of a linear undamped system exactly, up to round-off).
#[test]
fn undamped_discrete_track_conserves_energy() {
    for support in SUPPORTS {
        for contact in [ContactModel::TwoWayHertz, ContactModel::Rigid] {
            let mut c = on(support, Config::default());
            c.vehicles = 1;
            c.speed = 0.0;
            c.x0 = 32.5;
            c.contact = contact;
            c.track.length = 40.0;
            c.probes = Probes::at(&[10.0, 20.0, 30.0]);
            c.track.mu = 0.0;
            c.vehicle.c1 = 0.0;
            c.vehicle.c2 = 0.0;
            let s = &mut c.track.sleepers;
            (s.pad_c, s.substructure_c, s.ballast_c, s.subgrade_c, s.shear_c) = (0.0, 0.0, 0.0, 0.0, 0.0);
            let mut sim = new_sim(&c);
            let mut state = sim.state().clone();
            state.xd[0] = 0.05; // body bounce velocity, m/s
            for j in 0..4 {
                state.xd[6 + j] = if contact == ContactModel::Rigid { 0.0 } else { 0.02 };
            }
            sim.restore(&state).unwrap();
            let e0 = sim.energy();
            let b = Beam {
                ei: c.track.ei,
                m: c.track.mass,
                k: c.track.equivalent_k(),
                c: 0.0,
                mu: 0.0,
            };
            let q = c.axle_load();
            let pos = [30.0, 27.5, 12.5, 10.0];
            let loads: Vec<(f64, f64)> = pos.iter().map(|&s| (s, q)).collect();
            let scale = 0.5 * pos.iter().map(|&s| q * b.static_w_sum(&loads, s)).sum::<f64>();
            let (mut worst, mut zmin, mut zmax) = (0.0_f64, f64::INFINITY, f64::NEG_INFINITY);
            run_with(&mut sim, 0.3, |s| {
                worst = worst.max((s.energy() - e0).abs() / scale);
                let z = s.sleeper_near(30.0).z;
                zmin = zmin.min(z);
                zmax = zmax.max(z);
            });
            report(
                &format!(
                    "energy, undamped standing train, support {}, {}",
                    TrackSupportCode::from(support).code(),
                    contact.name()
                ),
                100.0 * worst,
            );
            // With the static start (model.md 2d) only the velocity kick moves the sleepers: 7.7e-6 m measured.
            assert!(zmax - zmin > 1e-6, "the sleepers moved: {zmin:e}..{zmax:e}");
            assert!(worst < 1e-9, "{support:?} {contact:?}: |E - E0| / E_scale = {worst:e}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// P2 at a dipped joint

/// The damped single-mass model of a track near P2: K the static point-load stiffness; M_t and C
/// fitted to the point receptance H at the P2 frequency of the model itself, from
/// 1 / H(w) = K - w^2 M_t + i w C (Re gives M_t, Im gives C), iterated to
/// w_2 = sqrt(K / (M_w + M_t)).
struct SingleMass {
    k: f64,
    m_t: f64,
    c: f64,
    f2: f64,
}

fn single_mass(sim: &Simulation, x: f64, m_w: f64) -> SingleMass {
    let (_, q) = static_deflection(sim.config(), x, 1.0);
    let k = 1.0 / sim.system().track.shape_at(x).unwrap().interpolate(&q);
    let mut w = (k / (m_w + 300.0)).sqrt();
    let (mut m_t, mut c) = (0.0, 0.0);
    for _ in 0..30 {
        let d = cdiv((1.0, 0.0), receptance(sim, x, x, w));
        m_t = (k - d.0) / (w * w);
        c = d.1 / w;
        w = (k / (m_w + m_t)).sqrt();
    }
    SingleMass {
        k,
        m_t,
        c,
        f2: w / (2.0 * PI),
    }
}

/// The wheel (mass M_w) held to the single-mass track (rigid contact: V = y + r) over the joint's
/// profile r(v t): (M_w + M_t) y'' + C y' + K y = -M_w r'', P = -M_w (y'' + r''). Its P2 peak is the
/// largest P in [t_joint + 1.5 ms, + 0.6 / f2] (after the joint's rounding, where r'' = 0 again).
fn single_mass_p2(model: &SingleMass, m_w: f64, joint: &dyn Fn(f64) -> f64, speed: f64, x_j: f64) -> f64 {
    // Newmark average acceleration with a step far below the P2 period and the rounding's
    // duration, from rest 3 m before the joint (1 m before the ramp).
    let h = 1e-6;
    let x0 = x_j - 3.0;
    let t_j = 3.0 / speed;
    let m = m_w + model.m_t;
    let r_tt = |t: f64| speed * speed * joint(x0 + speed * t);
    let (mut y, mut yd) = (0.0_f64, 0.0_f64);
    let mut ydd = -m_w * r_tt(0.0) / m;
    let (a0, a1) = (4.0 / (h * h), 2.0 / h);
    let effective = model.k + a0 * m + a1 * model.c;
    let mut p2 = 0.0_f64;
    let steps = ((t_j + 0.6 / model.f2) / h) as usize;
    for n in 1..=steps {
        let t = n as f64 * h;
        let (yp, vp) = (y + h * yd + 0.25 * h * h * ydd, yd + 0.5 * h * ydd);
        let d = (-m_w * r_tt(t) - model.c * vp - model.k * yp) / effective;
        (y, yd, ydd) = (yp + d, vp + a1 * d, a0 * d);
        if t > t_j + 1.5e-3 {
            p2 = p2.max(-m_w * (ydd + r_tt(t)));
        }
    }
    p2
}

/// The dipped joint: a wheel running down a 2 m ramp meets the joint (total angle 10 mrad,
/// rounded over 0.1 m, 2.5 ms at 40 m/s). Its P2 force (the wheel and the track moving together
/// on the track's stiffness, a few ms after the joint) against the single-mass model of each track.
///
/// Support 2: the fit gives K = 1.805e8 N/m, M_t = 432 kg, C = 1.60e5 N s/m (f2 = 45.5 Hz,
/// zeta = 0.13); simulated P2 - Q (per axle) 151 kN against 138 kN (9 %): the model's one mode carries the P2 hump,
/// the track's rail-and-sleeper mode on the substructure (near 120 Hz, where Re 1/H crosses zero)
/// adds an earlier peak the model lacks.
/// Support 3: the ballast masses resonate at about 50 Hz, right at P2 (Re 1/H falls from 1.5e8 to
/// 3.7e7 N/m between 30 and 50 Hz, Im 1/H / w rises to 8e5 N s/m): no single mass describes that
/// track near P2. The fit (M_t = 1613 kg, the ballast mass moving with the wheel, f2 = 38.6 Hz)
/// gives 68 kN against 187 kN simulated: the wheel's force is set by the pad and ballast springs
/// above the ballast resonance, which the fitted model does not have. The test states that gap.
#[test]
fn p2_at_a_dipped_joint_matches_the_single_mass_model_of_each_track() {
    let speed = 40.0;
    let x_j = 50.0;
    for support in SUPPORTS {
        let mut c = on(support, Config::default());
        c.vehicles = 1;
        c.speed = speed;
        c.contact = ContactModel::TwoWayHertz;
        c.kh = 2.4e9; // the nonlinear law's linearisation at Q
        c.rail.joint_angle = 0.01;
        c.rail.joint_x = x_j;
        c.rail.joint_length = 2.0;
        c.rail.joint_smoothing = 0.1;
        let mut sim = new_sim(&c);
        let m_w = c.vehicle.mw;
        let model = single_mass(&sim, x_j, m_w);
        // The simulated P2: the largest dynamic contact force of axle 1 in the same window.
        let t_j = (x_j + 2.5) / speed;
        let mut p2 = 0.0_f64;
        run_with(&mut sim, t_j + 0.6 / model.f2, |s| {
            if s.time() > t_j + 1.5e-3 {
                p2 = p2.max(s.wheelset(0, 0).p);
            }
        });
        let profile = {
            let probe = new_sim(&c);
            move |x: f64| probe.system().irregularity.at(x).r_xx
        };
        let expected = single_mass_p2(&model, m_w, &profile, speed, x_j);
        let zeta = model.c / (2.0 * (model.k * (m_w + model.m_t)).sqrt());
        println!(
            "  support {}: K = {:.3e} N/m, M_t = {:.0} kg, C = {:.3e} N s/m, f2 = {:.1} Hz, zeta = {zeta:.3}",
            TrackSupportCode::from(support).code(),
            model.k,
            model.m_t,
            model.c,
            model.f2
        );
        println!("  P2 dynamic: simulated {p2:.0} N, single-mass model {expected:.0} N");
        let error = report(
            &format!(
                "P2 at a dipped joint, support {}, vs the single-mass model",
                TrackSupportCode::from(support).code()
            ),
            100.0 * (p2 / expected - 1.0).abs(),
        );
        match support {
            Support::TwoLayer => assert!(error < 20.0, "{support:?}: P2 {p2} N vs single-mass {expected} N"),
            // Not a single-mass track near P2 (see above): the model falls far short.
            Support::ThreeLayer => assert!(
                p2 > 2.0 * expected && model.m_t > c.track.sleepers.ballast_mass,
                "{support:?}: P2 {p2} N vs single-mass {expected} N (M_t {} kg)",
                model.m_t
            ),
            Support::Continuous => unreachable!(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Layout, outputs and bad input

#[test]
fn the_layout_has_the_period_the_window_needs() {
    for (support, per_period) in [
        (Support::Continuous, 2),
        (Support::TwoLayer, 5),
        (Support::ThreeLayer, 6),
    ] {
        let sim = new_sim(&on(support, Config::default()));
        let t = &sim.system().track;
        assert_eq!(t.dofs_per_period(), per_period, "{support:?}");
        let expected_period = if support == Support::Continuous { 0.5 } else { 0.625 };
        assert!((t.period() - expected_period).abs() < 1e-15);
        let periods = if support == Support::Continuous { 200 } else { 160 };
        assert_eq!(
            t.dofs(),
            periods * per_period + 2,
            "{support:?}: one period per bay plus the last node"
        );
        let hb = sim.system().matrices.stiffness.half_band();
        assert_eq!(
            hb,
            match support {
                Support::Continuous => 3,
                Support::TwoLayer => 4,
                Support::ThreeLayer => 6,
            },
            "{support:?}: half-band"
        );
    }
    let mut c = on(Support::ThreeLayer, Config::default());
    c.track.sleepers.elements_per_bay = 4;
    let sim = new_sim(&c);
    assert_eq!(sim.system().track.dofs_per_period(), 10);
    assert_eq!(
        sim.system().matrices.stiffness.half_band(),
        10,
        "shear couples ballast masses a stride apart"
    );
}

#[test]
fn the_nearest_sleeper_takes_the_right_hand_one_on_a_tie() {
    let sim = new_sim(&on(Support::TwoLayer, Config::default()));
    let t = &sim.system().track;
    assert_eq!(t.nearest_sleeper(0.0), Some(0));
    assert_eq!(t.nearest_sleeper(0.3125), Some(0));
    assert_eq!(t.nearest_sleeper(0.625), Some(1), "tie between sleepers 0 and 1");
    assert_eq!(t.nearest_sleeper(25.0), Some(40), "25 m = 40 bays: the tie goes right");
    assert_eq!(t.nearest_sleeper(24.99), Some(39));
    assert_eq!(t.nearest_sleeper(100.0), Some(159));
    assert!((t.sleeper_x(40) - 25.3125).abs() < 1e-12);
    let continuous = new_sim(&Config::default());
    assert_eq!(continuous.system().track.nearest_sleeper(25.0), None);
    assert_eq!(continuous.probe_sleeper(0), Default::default());
}

/// Under a standing train the pad over a loaded sleeper carries about its share of the load, and
/// the sleeper and ballast mass deflect less than the rail (all positive down, compression positive).
#[test]
fn sleeper_outputs_under_a_standing_train() {
    for support in SUPPORTS {
        let mut c = on(support, Config::default());
        c.vehicles = 1;
        c.speed = 0.0;
        c.x0 = 52.5; // axle 1 at 50 m: mid-bay between sleepers 79 and 80
        c.probes = Probes::at(&[50.0, 75.0, 10.0]);
        c.track.mu = 0.0;
        let mut sim = new_sim(&c);
        run(&mut sim, 1.0); // the damped track settles under the standing train
        let s = sim.probe_sleeper(0);
        let w = sim.probe(0).w;
        println!(
            "  support {}: rail {w:e} m, sleeper {:e} m, ballast {:e} m, pad {:.0} N",
            TrackSupportCode::from(support).code(),
            s.z,
            s.ballast_z,
            s.railseat_force
        );
        assert!(s.railseat_force > 0.1 * c.axle_load() && s.railseat_force < 0.5 * c.axle_load());
        assert!(s.z > 0.0 && s.z < w);
        let (k_p, c_p) = (c.track.sleepers.pad_k, c.track.sleepers.pad_c);
        let rail = sim.track_point(sim.system().track.sleeper_x(80));
        let pad = k_p * (rail.w - s.z) + c_p * (rail.v - s.z_t);
        assert!(
            (s.railseat_force - pad).abs() < 1e-9 * s.railseat_force,
            "{} vs {pad}",
            s.railseat_force
        );
        match support {
            Support::ThreeLayer => assert!(s.ballast_z > 0.0 && s.ballast_z < s.z),
            _ => assert_eq!(s.ballast_z, 0.0),
        }
        let far = sim.probe_sleeper(1).railseat_force;
        assert!(far.abs() < 1.0, "25 m ahead of the train: {far} N");
    }
}

#[test]
fn bad_discrete_support_data_are_refused_with_the_field_and_valid_values() {
    let check = |edit: &dyn Fn(&mut Config), field: &str, says: &str| {
        let mut c = on(Support::TwoLayer, Config::default());
        edit(&mut c);
        let e = Simulation::new(&c).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.to_string().contains(says), "{e}");
    };
    check(
        &|c| c.track.length = 100.3,
        "track.length",
        "the nearest valid lengths are 100 m or 100.625 m",
    );
    check(&|c| c.track.length = 1.2, "track.length", "0.625 m or 1.25 m");
    check(&|c| c.track.sleepers.spacing = 0.0, "track.sleeper.spacing", "[0.1, 5]");
    check(
        &|c| c.track.sleepers.spacing = -0.6,
        "track.sleeper.spacing",
        "[0.1, 5]",
    );
    check(
        &|c| c.track.sleepers.elements_per_bay = 3,
        "track.sleeper.elements",
        "even",
    );
    check(
        &|c| c.track.sleepers.elements_per_bay = 0,
        "track.sleeper.elements",
        "even",
    );
    check(
        &|c| c.track.sleepers.elements_per_bay = 64,
        "track.sleeper.elements",
        "element limit",
    );
    check(&|c| c.track.sleepers.pad_k = 0.0, "track.pad.k", "within [100000, ");
    check(
        &|c| c.track.sleepers.sleeper_mass = -1.0,
        "track.sleeper.m",
        "within [1, ",
    );
    check(
        &|c| c.track.sleepers.substructure_k = f64::NAN,
        "track.substructure.k",
        "within [100000, ",
    );
    check(
        &|c| c.track.sleepers.pad_c = -1.0,
        "track.pad.c",
        "0 or a finite number within [1e-6, ",
    );
    let check3 = |edit: &dyn Fn(&mut Config), field: &str| {
        let mut c = on(Support::ThreeLayer, Config::default());
        edit(&mut c);
        assert_eq!(Simulation::new(&c).unwrap_err().field, field);
    };
    check3(&|c| c.track.sleepers.ballast_mass = 0.0, "track.ballast.m");
    check3(&|c| c.track.sleepers.ballast_k = 0.0, "track.ballast.k");
    check3(&|c| c.track.sleepers.subgrade_k = -1.0, "track.subgrade.k");
    check3(&|c| c.track.sleepers.shear_k = -1.0, "track.ballast.shear.k");
    check3(&|c| c.track.sleepers.shear_c = -1.0, "track.ballast.shear.c");
    // Support 1 needs no whole number of bays.
    let mut c = Config::default();
    c.track.length = 100.3;
    c.track.sleepers.elements_per_bay = 4000;
    Simulation::new(&c).expect("support 1 has no sleepers");
    c.track.sleepers.pad_k = -1.0;
    assert_eq!(
        Simulation::new(&c).unwrap_err().field,
        "track.pad.k",
        "bad data are refused everywhere"
    );
    // The discrete supports have no Winkler layer, but its data are checked there too, as the
    // sleepers' are on support 1: an out-of-range value is refused naming its range, one within
    // it (the smallest) runs.
    for support in SUPPORTS {
        let refused = |edit: fn(&mut Config), field: &str, says: &str| {
            let mut c = on(support, Config::default());
            edit(&mut c);
            let e = Simulation::new(&c)
                .err()
                .unwrap_or_else(|| panic!("{support:?}: a bad {field} accepted"));
            assert!(e.field == field && e.to_string().contains(says), "{support:?}: {e}");
        };
        let (k_range, c_range) = ("within [1e-6, 1000000000000]", "0 or a finite number within [1e-6, ");
        refused(|c| c.track.k = 0.0, "track.k", k_range);
        refused(|c| c.track.k = 1e13, "track.k", k_range);
        refused(|c| c.track.c = -1.0, "track.c", c_range);
        refused(|c| c.track.c = 5e-324, "track.c", c_range);
        let mut c = on(support, Config::default());
        (c.track.k, c.track.c) = (1e-6, 0.0);
        Simulation::new(&c).unwrap_or_else(|e| panic!("{support:?}: {e}"));
    }
}
