//! The Timoshenko rail, track.rail = 2 (model.md 2f).
//!
//! Oracles: the pinned-pinned frequency of the default mesh against the simply supported
//! Timoshenko span's closed form, the Euler-Bernoulli limit (kGA -> infinity, rhoI -> 0) at the
//! rate it must approach it, and the static point load on the continuous foundation against the
//! Timoshenko beam's closed form on a Winkler foundation, at a node and inside an element (where the
//! wheel sees the element's shear flexibility in series with its contact), and the continuous
//! track's element passing falling with the mesh. Plus: it runs on every support, extent, law and
//! solver (fast = reference), a standing train stays still, and track.rail = 1 is the
//! Euler-Bernoulli rail it was.

mod common;

use common::frequency::peaks;
use common::sim::*;
use common::{report, report_value};
use std::f64::consts::PI;
use traintrack::model::config::TrackExtent;
use traintrack::model::track::Rail;
use traintrack::model::Probes;
use traintrack::model::{Config, ContactModel, SolverKind, SolverSettings, Support, TrackConfig};
use traintrack::traintrack::variables::TrackSupportCode;

fn timoshenko(mut c: Config) -> Config {
    c.track.rail = Rail::Timoshenko;
    c
}

/// The simply supported Timoshenko span l, mode n: omega² is the smaller root of
/// (rhoI m / kGA) w⁴ - (m + (rhoI + m EI / kGA) (n pi / l)²) w² + EI (n pi / l)⁴ = 0 (model.md 2f), Hz.
fn simply_supported_span(t: &TrackConfig, l: f64, n: f64) -> f64 {
    let (ei, m, kga, rhoi) = (t.ei, t.mass, t.rail_shear, t.rail_rotary_inertia);
    let k2 = (n * PI / l).powi(2);
    let (a, b, c) = (rhoi * m / kga, -(m + (rhoi + m * ei / kga) * k2), ei * k2 * k2);
    let w2 = if a == 0.0 {
        -c / b
    } else {
        (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
    };
    w2.sqrt() / (2.0 * PI)
}

/// The rail's pinned-pinned resonance at the default mesh (2 elements per bay, each split into 4
/// interdependent-interpolation elements): a peak of the mid-bay receptance from M, C and K, against
/// the simply supported span's closed form. The retardation mu acts on the rail's whole stiffness,
/// so the mode (whose pads do not move) has zeta = mu w / 2 and its displacement receptance peaks at
/// f sqrt(1 - 2 zeta²).
#[test]
fn pinned_pinned_frequency_is_the_timoshenko_span_at_the_default_mesh() {
    for (spacing, expected_khz) in [(0.625, 1.00), (0.6, 1.07)] {
        for support in [Support::TwoLayer, Support::ThreeLayer] {
            let mut c = timoshenko(bare_track(60.0, 200));
            c.track.support = support;
            c.track.sleepers.spacing = spacing;
            let f_pp = simply_supported_span(&c.track, spacing, 1.0);
            assert!((f_pp / 1e3 - expected_khz).abs() < 0.01, "f_pp = {f_pp}");
            let sim = new_sim(&c);
            let mid_bay = 48.0 * spacing;
            let found = peaks(&sim, mid_bay, 0.8 * f_pp, 1.25 * f_pp);
            assert_eq!(found.len(), 1, "one resonance near f_pp: {found:?}");
            let zeta = PI * f_pp * c.track.mu;
            let expected = f_pp * (1.0 - 2.0 * zeta * zeta).sqrt();
            let error = report(
                &format!(
                    "Timoshenko pinned-pinned frequency, support {}, l_s = {spacing} m, default mesh",
                    TrackSupportCode::from(support).code()
                ),
                100.0 * (found[0] / expected - 1.0),
            );
            println!(
                "  peak {:.1} Hz, closed form {f_pp:.1} Hz (damped {expected:.1} Hz)",
                found[0]
            );
            // Measured -0.05 % at 0.625 m and -0.15 % at 0.6 m (the span alone is +0.24 %: the element
            // converges as h², +3.9 % unsplit; the track's other modes tilt the peak); the contract
            // is 0.5 %.
            assert!(error.abs() < 0.5, "support {support:?}, l_s = {spacing}: {error} %");
        }
    }
}

/// The Euler-Bernoulli limit: with kGA and 1 / rhoI multiplied by f, a dynamic run (a vehicle over
/// a dip) approaches the Euler-Bernoulli rail on the same mesh (the Timoshenko rail's 8 elements
/// per bay against the Euler-Bernoulli rail meshed with 8), and the difference falls as 1 / f:
/// the shear flexibility 1 / kGA and the rotary inertia rhoI enter the equations linearly.
#[test]
fn large_shear_stiffness_and_no_rotary_inertia_tend_to_the_euler_bernoulli_rail() {
    for support in [Support::Continuous, Support::TwoLayer, Support::ThreeLayer] {
        let base = dip_run(support);
        let mut eb = base.clone();
        eb.track.elements *= 4;
        eb.track.sleepers.elements_per_bay *= 4;
        let reference = contact_force(&eb);
        let scale = reference.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
        let mut previous = f64::NAN;
        for f in [1.0, 1e2, 1e4] {
            let mut c = timoshenko(base.clone());
            c.track.rail_shear *= f;
            c.track.rail_rotary_inertia /= f;
            let p = contact_force(&c);
            let difference = p.iter().zip(&reference).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs())) / scale;
            report_value(
                &format!(
                    "Timoshenko -> Euler-Bernoulli, support {}, kGA x {f:e}",
                    TrackSupportCode::from(support).code()
                ),
                "max |P_T - P_EB| / max |P_EB|",
                difference,
            );
            if f > 1.0 {
                let rate = previous / difference;
                // 1 / f: each factor 100 divides the difference by about 100.
                assert!((50.0..200.0).contains(&rate), "support {support:?}, x {f}: rate {rate}");
            }
            previous = difference;
        }
        // Measured 3.8e-6 / 4.5e-6 / 5.3e-6 at f = 1e4 on supports 1 / 2 / 3 (3.6-5.0 % at f = 1,
        // peaks of P about 80 kN).
        assert!(previous < 5e-5, "support {support:?}: {previous}");
    }
}

/// One vehicle at 60 m/s over a 1 mm dip on a 40 m section, with the Hertz law, dt = 1e-4 s.
fn dip_run(support: Support) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 60.0,
        x0: 20.0,
        track: TrackConfig {
            length: 40.0,
            elements: 80,
            support,
            ..Default::default()
        },
        probes: Probes::at(&[10.0, 20.0, 30.0]),
        ..Default::default()
    };
    c.solver.dt = 1e-4;
    c.rail.dip_depth = 1e-3;
    c.rail.dip_length = 0.5;
    c.rail.dip_x = 19.0;
    c
}

/// The front axle's dynamic contact force over 0.05 s (it reaches the dip at 0.025 s).
fn contact_force(c: &Config) -> Vec<f64> {
    let mut sim = new_sim(c);
    let mut p = Vec::new();
    run_with(&mut sim, 0.05, |s| p.push(s.state().p[0]));
    p
}

/// The Timoshenko beam on a Winkler foundation k under a point load F: its stiffness at wavenumber
/// xi is k + EI xi⁴ / (1 + s xi²), s = EI / kGA, so
///   w(0) = (F / pi) ∫₀^∞ (1 + s xi²) / (EI xi⁴ + k s xi² + k) dxi
///        = F (1 / sqrt(k) + s / sqrt(EI)) / (2 sqrt(2 sqrt(EI k) + k s)),
/// from ∫₀^∞ dxi / (a xi⁴ + b xi² + c) = pi / (2 sqrt(c) sqrt(2 sqrt(a c) + b)) and
/// ∫₀^∞ xi² dxi / (a xi⁴ + b xi² + c) = pi / (2 sqrt(a) sqrt(2 sqrt(a c) + b)). Here checked against
/// a numerical integral of the same Fourier integral (so the closed form's algebra is guarded) and
/// the static FE solution at the middle of a 100 m track.
fn winkler_w0(t: &TrackConfig, load: f64) -> f64 {
    let (ei, k, s) = (t.ei, t.k, t.ei / t.rail_shear);
    load * (1.0 / k.sqrt() + s / ei.sqrt()) / (2.0 * (2.0 * (ei * k).sqrt() + k * s).sqrt())
}

#[test]
fn static_point_load_matches_the_timoshenko_beam_on_a_winkler_foundation() {
    let c = timoshenko(bare_track(100.0, 200));
    let load = c.axle_load();
    let w0 = winkler_w0(&c.track, load);
    // The Fourier integral by the trapezoid rule in xi = tan(theta), theta in [0, pi / 2].
    let (ei, k, s) = (c.track.ei, c.track.k, c.track.ei / c.track.rail_shear);
    let n = 200_000;
    let integral: f64 = (1..n)
        .map(|i| {
            let th = 0.5 * PI * i as f64 / n as f64;
            let xi = th.tan();
            let dxi = 1.0 / (th.cos() * th.cos());
            (1.0 + s * xi * xi) / (ei * xi.powi(4) + k * s * xi * xi + k) * dxi
        })
        .sum::<f64>()
        * 0.5
        * PI
        / n as f64
        + 0.5 * 0.5 * PI / n as f64 * (1.0 / k + s / ei); // the ends: 1 / k at 0, s / EI at pi / 2
    let numeric = load / PI * integral;
    assert!(
        (numeric / w0 - 1.0).abs() < 1e-9,
        "closed form {w0} vs integral {numeric}"
    );
    assert!(
        (c.track.point_load_deflection(load) / w0 - 1.0).abs() < 1e-14,
        "the model's bound scale is the same closed form"
    );

    // The FE solution converges to it as h² (the element is exact for the bare beam; the
    // consistent foundation k M it carries is not).
    let fe_error = |elements: usize| {
        let mut c = c.clone();
        c.track.elements = elements;
        let (sim, q) = static_deflection(&c, 50.0, load);
        100.0 * (sim.system().track.shape_at(50.0).unwrap().interpolate(&q) / w0 - 1.0)
    };
    let (coarse, fine) = (fe_error(200), fe_error(400));
    report("Timoshenko static point load w0 (200 x 4 elements)", coarse);
    report("Timoshenko static point load w0 (400 x 4 elements)", fine);
    // Measured -0.021 % and -0.0052 % (a ratio of 4.03).
    assert!(coarse.abs() < 0.2, "200 elements: {coarse} %");
    let rate = coarse / fine;
    assert!((3.0..5.0).contains(&rate), "h² convergence: error ratio {rate}");

    // Inside an element the nodal interpolation misses the element's own response with its nodes
    // held, which for a Timoshenko beam is dominated by shear: the clamped-clamped span h under F at
    // h / 2 deflects by F h / (4 kGA) in shear plus F h³ / (192 EI) in bending. The interpolation
    // cannot hold the kink F / kGA of w' under the load, so the shear part is O(h), not Hermite's
    // O(h³). A wheel sees the shear part in series with its contact (Shape::shear_flexibility;
    // docs/track.md), and with it the deflection under the load is the closed form's to O(h²)
    // anywhere in the element: what is left is the foundation inside the element, whose reaction the
    // element's constant shear cannot hold (about k h² / (8 kGA) of w0), and the bending part the
    // Hermite rail misses too. Measured at mid-element: without it -1.03 % of w0 (0.94 of the
    // bubble); with it +0.052 % at 200 x 4 elements and +0.015 % at 400 x 4.
    let under_mid_element = |elements: usize| {
        let mut c = c.clone();
        c.track.elements = elements;
        let h = c.track.length / (4 * elements) as f64;
        let x = 50.0 + 0.5 * h;
        let (sim, q) = static_deflection(&c, x, load);
        let s = sim.system().track.shape_at(x).unwrap();
        let shear = load * h / (4.0 * c.track.rail_shear);
        (
            s.interpolate(&q),
            s.shear_flexibility * load,
            shear,
            shear + load * h.powi(3) / (192.0 * ei),
        )
    };
    let (nodal, own, shear, bubble) = under_mid_element(200);
    assert!(
        (own / shear - 1.0).abs() < 1e-9,
        "shear flexibility {own:e} vs F h / 4 kGA {shear:e}"
    );
    let missing = w0 - nodal;
    report_value(
        "Timoshenko static point load mid-element, nodal interpolation alone",
        "(w0 - w(h / 2)) / element bubble",
        missing / bubble,
    );
    assert!((missing / bubble - 1.0).abs() < 0.1, "{missing:e} vs bubble {bubble:e}");
    let corrected = |elements: usize| {
        let (nodal, own, _, _) = under_mid_element(elements);
        100.0 * ((nodal + own) / w0 - 1.0)
    };
    let (coarse, fine) = (corrected(200), corrected(400));
    report(
        "Timoshenko static point load mid-element, with the element's own flexibility (200 x 4)",
        coarse,
    );
    report(
        "Timoshenko static point load mid-element, with the element's own flexibility (400 x 4)",
        fine,
    );
    assert!(coarse.abs() < 0.2, "200 elements: {coarse} %");
    let rate = coarse / fine;
    assert!(
        (3.0..5.0).contains(&rate),
        "h² convergence mid-element: error ratio {rate}"
    );

    // Shear adds 5.6 % to the Euler-Bernoulli deflection F beta / 2k on this foundation.
    let eb = load * (k / (4.0 * ei)).powf(0.25) / (2.0 * k);
    let shear = w0 / eb - 1.0;
    report_value("Timoshenko static point load", "w0 / w0(Euler-Bernoulli) - 1", shear);
    assert!((shear - 0.0558).abs() < 1e-3, "{shear}");
}

/// Every law on every support, fast against reference, with the Timoshenko rail (after the crossing
/// of tests/oracles_supports.rs: two vehicles on a 40 m section over a dip, with a flat on axle 2,
/// the front axles leaving it at 0.19 s of the 0.2 s), and the endless window on a discrete support.
#[test]
fn fast_equals_reference_on_every_support_and_law() {
    let steps = 2000;
    for support in [Support::Continuous, Support::TwoLayer, Support::ThreeLayer] {
        for contact in ContactModel::ALL {
            let mut c = timoshenko(short_track(contact, SolverKind::Fast));
            c.track.support = support;
            c.rail.dip_depth = 2e-3;
            c.rail.dip_length = 1.0;
            c.rail.dip_x = 30.0;
            c.rail.flat_length = 0.05;
            c.rail.flat_axle = 2;
            c.x0 = 35.0;
            let mut fast = new_sim(&c);
            let mut reference = new_sim(&Config {
                solver: SolverSettings {
                    method: SolverKind::Reference,
                    ..c.solver.clone()
                },
                ..c.clone()
            });
            let q = c.axle_load();
            let (mut state, mut force, mut scale) = (0.0_f64, 0.0_f64, 0.0_f64);
            for _ in 0..steps {
                fast.step(1e-4).unwrap();
                reference.step(1e-4).unwrap();
                let (a, b) = (fast.state(), reference.state());
                let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).fold(0.0_f64, |m, (p, r)| m.max((p - r).abs()));
                scale = scale.max(b.q.iter().fold(0.0_f64, |m, x| m.max(x.abs())));
                state = state.max(diff(&a.q, &b.q));
                force = force.max(diff(&a.p, &b.p) / q);
            }
            println!(
                "EQUIVALENCE Timoshenko {support:?} {contact:?}: q {:.3e}, P {force:.3e} Q",
                state / scale
            );
            assert!(state / scale < 1e-10 && force < 1e-10, "{support:?} {contact:?}");
        }
    }
    let mut endless = timoshenko(dip_run(Support::ThreeLayer));
    endless.track.extent = TrackExtent::Endless;
    assert_fast_equals_reference_in_window(&endless, 3000, 5.0, "Timoshenko rail, support 3");
}

/// One vehicle at 30 m/s on a continuous track of `elements` per 60 m (each split into 4), smooth
/// rail, the two-way law: the RMS of axle 1's dynamic contact force about its mean over 0.1..0.4 s
/// (the start is the static equilibrium, model.md 2d, so no entry transient). Physically zero.
fn continuous_passing_rms(elements: usize) -> f64 {
    let mut c = timoshenko(Config {
        vehicles: 1,
        speed: 30.0,
        x0: 28.0,
        probes: Probes::at(&[10.0, 20.0, 30.0]),
        track: TrackConfig {
            length: 72.0,
            elements: elements * 6 / 5,
            ..Default::default()
        },
        ..Default::default()
    });
    c.solver.dt = 1e-4;
    let mut sim = new_sim(&c);
    let mut p = Vec::new();
    run_with(&mut sim, 0.4, |s| {
        if s.time() > 0.1 {
            p.push(s.state().p[0]);
        }
    });
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    (p.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / p.len() as f64).sqrt()
}

/// The continuous track's "sleeper passing" on the Timoshenko rail is element passing at v / h: with
/// the element's own flexibility in series with the contact it falls towards zero as the mesh is
/// refined. Measured 77 / 32 / 16 N at 60 / 120 / 240 elements per 60 m, halving rates 2.4 and 2.1
/// (without the element's shear flexibility 531 / 306 / 173 N, rates 1.7 and 1.8: the O(h) bubble
/// at a frequency v / h).
#[test]
fn element_passing_on_the_continuous_track_falls_with_the_mesh() {
    let rms: Vec<f64> = [60, 120, 240].into_iter().map(continuous_passing_rms).collect();
    for (n, r) in [60, 120, 240].iter().zip(&rms) {
        report_value(
            &format!("Timoshenko element passing, continuous, 30 m/s, {n} x 4 elements per 60 m"),
            "P RMS (N)",
            *r,
        );
    }
    for pair in rms.windows(2) {
        let rate = pair[0] / pair[1];
        assert!(rate > 1.9, "each halving of h must nearly halve it or more: {rms:?}");
    }
    assert!(rms[2] < 50.0, "{rms:?}");
}

/// A standing train on the Timoshenko rail, its axles inside elements, starts in equilibrium
/// through the element's own flexibility (model.md 2d) and stays still, every law.
#[test]
fn a_standing_train_on_the_timoshenko_rail_stays_still() {
    for contact in ContactModel::ALL {
        let mut c = timoshenko(Config {
            contact,
            speed: 0.0,
            vehicles: 2,
            x0: 70.03,
            ..Config::default()
        });
        c.solver.dt = 1e-4;
        let mut sim = new_sim(&c);
        let q = c.axle_load();
        let mut largest = 0.0_f64;
        run_with(&mut sim, 0.05, |s| {
            largest = largest.max(s.state().p.iter().fold(0.0_f64, |m, p| m.max(p.abs())) / q);
        });
        report_value(
            &format!("Timoshenko standing train, {contact:?}"),
            "max |P| / Q",
            largest,
        );
        assert!(largest < 1e-9, "{contact:?}: |P| reached {largest} Q");
    }
}
