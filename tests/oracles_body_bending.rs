//! The car body's bending mode (model.md 3) against oracles derived here:
//! - the free-free beam: its first mode written the classical way, phi(x) = cosh bx + cos bx -
//!   sigma (sinh bx + sin bx) on [0, L] with bL the root of cos x cosh x = 1 found by bisection,
//!   its modal mass by quadrature and by the classical normalisation (mean square 1 when the ends
//!   are at 2), and the vehicle matrices from the suspension elongations with the bending term;
//! - the free decay of the bending coordinate at f_b with damping ratio zeta;
//! - the comfort outputs against the body's own motion: the accelerations at the centre and
//!   above the bogies are the second time derivative of zc + xi phic + phi(xi) z_b, which for
//!   Newmark's average acceleration holds exactly in the form
//!   (u[n+1] - 2 u[n] + u[n-1]) / h^2 = (a[n+1] + 2 a[n] + a[n-1]) / 4.

mod common;

use common::report;
use common::sim::{new_sim, run_with};
use std::f64::consts::PI;
use traintrack::model::config::VehicleConfig;
use traintrack::model::train::vehicle_dof;
use traintrack::model::vehicle::{self, wheelset_dof, BODY_BENDING, BODY_PHI, BODY_Z, BOGIE, DOFS};
use traintrack::model::{Config, ContactModel, Simulation};

/// bL of the first flexural mode of a free-free beam: cos x cosh x = 1 between 4 and 5.
fn first_root() -> f64 {
    let f = |x: f64| x.cos() * x.cosh() - 1.0;
    let (mut lo, mut hi) = (4.0, 5.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The classical first free-free mode on x in [0, L] (ends at +-2 in this normalisation).
fn classical_mode(x: f64, length: f64) -> f64 {
    let bl = first_root();
    let sigma = (bl.cosh() - bl.cos()) / (bl.sinh() - bl.sin());
    let u = bl * x / length;
    u.cosh() + u.cos() - sigma * (u.sinh() + u.sin())
}

/// The mode normalised to 1 at the body's centre, at forward offset xi from it.
fn shape(xi: f64, length: f64) -> f64 {
    classical_mode(length / 2.0 + xi, length) / classical_mode(length / 2.0, length)
}

/// Composite Simpson over [0, L] with n (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, length: f64, n: usize) -> f64 {
    let h = length / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (f(0.0) + inner + f(length))
}

fn flexible(f_b: f64, zeta: f64) -> VehicleConfig {
    VehicleConfig {
        bending_f: f_b,
        bending_zeta: zeta,
        ..VehicleConfig::default()
    }
}

#[test]
fn modal_mass_is_the_free_free_beams() {
    let v = flexible(10.0, 0.02);
    let l = v.length;
    let classical_mean_square = simpson(|x| classical_mode(x, l).powi(2), l, 20_000) / l;
    let by_quadrature = simpson(|x| shape(x - l / 2.0, l).powi(2), l, 20_000) / l;
    // Ends at 2 and mean square 1 (the classical normalisation), so with the centre at 1:
    let by_end_value = (shape(l / 2.0, l) / 2.0).powi(2);
    let model = vehicle::matrices(&v).mass[(BODY_BENDING, BODY_BENDING)] / v.mc;
    println!(
        "  bL = {:.12}, mean square (ends at 2) = {classical_mean_square:.12}, m_b / M_c: model {model:.12}, \
         quadrature {by_quadrature:.12}, (phi_end / 2)^2 = {by_end_value:.12}",
        first_root()
    );
    report(
        "bending modal mass vs quadrature of the free-free mode",
        100.0 * (model / by_quadrature - 1.0).abs(),
    );
    assert!((classical_mean_square - 1.0).abs() < 1e-11, "{classical_mean_square}");
    assert!(
        (model / by_quadrature - 1.0).abs() < 1e-13,
        "{model} vs {by_quadrature}"
    );
    assert!((model / by_end_value - 1.0).abs() < 1e-13, "{model} vs {by_end_value}");
    // The mode is orthogonal to the rigid bounce and pitch: the mass matrix stays diagonal.
    let mean = simpson(|x| shape(x - l / 2.0, l), l, 20_000) / l;
    let moment = simpson(|x| (x - l / 2.0) * shape(x - l / 2.0, l), l, 20_000) / (l * l);
    assert!(mean.abs() < 1e-12 && moment.abs() < 1e-12, "{mean} {moment}");
}

/// (M, C, K) over [zc, phic, zt1, phit1, zt2, phit2, z_b, V1..V4] from T = 1/2 (Mc zc_t^2 +
/// Jc phic_t^2 + m_b z_b,t^2 + ...), the bending strain energy 1/2 k_b z_b^2 and
/// U = 1/2 sum k e^2 with the secondary elongation e = zt - (zc + xi phic + phi(xi) z_b).
#[allow(clippy::type_complexity)]
fn oracle_matrices(v: &VehicleConfig) -> ([[f64; 11]; 11], [[f64; 11]; 11], [[f64; 11]; 11]) {
    let omega = 2.0 * PI * v.bending_f;
    let m_b = v.mc * simpson(|x| shape(x - v.length / 2.0, v.length).powi(2), v.length, 20_000) / v.length;
    let (mut m, mut c, mut k) = ([[0.0; 11]; 11], [[0.0; 11]; 11], [[0.0; 11]; 11]);
    for (i, mass) in [v.mc, v.jc, v.mt, v.jt, v.mt, v.jt, m_b, v.mw, v.mw, v.mw, v.mw]
        .into_iter()
        .enumerate()
    {
        m[i][i] = mass;
    }
    k[6][6] = m_b * omega * omega;
    c[6][6] = 2.0 * v.bending_zeta * m_b * omega;
    let mut add = |e: [f64; 11], ks: f64, cs: f64| {
        for i in 0..11 {
            for j in 0..11 {
                k[i][j] += ks * e[i] * e[j];
                c[i][j] += cs * e[i] * e[j];
            }
        }
    };
    for (bogie, xi, wheels) in [(2, v.a, [7, 8]), (4, -v.a, [9, 10])] {
        let mut e = [0.0; 11];
        (e[bogie], e[0], e[1], e[6]) = (1.0, -1.0, -xi, -shape(xi, v.length));
        add(e, v.k2, v.c2);
        for (wheel, eta) in wheels.into_iter().zip([v.b, -v.b]) {
            let mut e = [0.0; 11];
            (e[wheel], e[bogie], e[bogie + 1]) = (1.0, -1.0, -eta);
            add(e, v.k1, v.c1);
        }
    }
    (m, c, k)
}

#[test]
fn vehicle_matrices_with_bending_match_the_elongations() {
    assert_eq!(
        (BODY_Z, BODY_PHI, BOGIE, BODY_BENDING, wheelset_dof(0), DOFS),
        (0, 1, [(2, 3), (4, 5)], 6, 7, 11)
    );
    for v in [flexible(8.0, 0.02), flexible(12.0, 0.05)] {
        let model = vehicle::matrices(&v);
        let (m, c, k) = oracle_matrices(&v);
        for (name, ours, theirs) in [("M", model.mass, m), ("C", model.damping, c), ("K", model.stiffness, k)] {
            let scale = theirs.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            let worst = (0..11)
                .flat_map(|i| (0..11).map(move |j| (i, j)))
                .map(|(i, j)| (ours[(i, j)] - theirs[i][j]).abs())
                .fold(0.0f64, f64::max);
            report(
                &format!("vehicle {name} with bending vs elongation derivation (max entry rel)"),
                100.0 * worst / scale,
            );
            assert!(worst / scale < 1e-12, "{name}: {worst:e} of {scale:e}\n{ours}");
        }
    }
}

/// One vehicle standing (speed 0) on the rigid ground before the section, its secondary
/// suspension nearly removed (k2 at its minimum, c2 = 0) so that the bending mode swings alone.
fn standing_flexible(f_b: f64, zeta: f64) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 0.0,
        contact: ContactModel::TwoWayHertz,
        vehicle: flexible(f_b, zeta),
        ..Config::default()
    };
    (c.vehicle.k2, c.vehicle.c2) = (1e3, 0.0);
    c
}

/// The simulation with the body bent by z0 at rest, its accelerations from the equations.
fn released(config: &Config, z0: f64) -> Simulation {
    let mut sim = new_sim(config);
    let mats = vehicle::matrices(&config.vehicle);
    let mut state = sim.state().clone();
    let mut x = vehicle::VehicleVector::zeros();
    x[BODY_BENDING] = z0;
    let xdd = mats.mass.try_inverse().unwrap() * (-mats.stiffness * x);
    for d in 0..DOFS {
        (state.x[vehicle_dof(0, d)], state.xdd[vehicle_dof(0, d)]) = (x[d], xdd[d]);
    }
    sim.restore(&state).unwrap();
    sim
}

/// Upward zero crossings (linear interpolation) and maxima (parabola through three samples).
fn crossings_and_peaks(t: &[f64], z: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut up, mut peaks) = (vec![], vec![]);
    for i in 1..z.len() - 1 {
        if z[i - 1] < 0.0 && z[i] >= 0.0 {
            up.push(t[i - 1] + (t[i] - t[i - 1]) * -z[i - 1] / (z[i] - z[i - 1]));
        }
        if z[i] > z[i - 1] && z[i] >= z[i + 1] {
            let (a, b, c) = (z[i - 1], z[i], z[i + 1]);
            peaks.push(b - (a - c) * (a - c) / (8.0 * (a - 2.0 * b + c)));
        }
    }
    (up, peaks)
}

#[test]
fn free_decay_at_the_bending_frequency() {
    for (f_b, zeta) in [(8.0, 0.02), (12.0, 0.05)] {
        let config = standing_flexible(f_b, zeta);
        let mut sim = released(&config, 1e-3);
        let (mut t, mut z) = (vec![sim.time()], vec![sim.body_bending(0)]);
        run_with(&mut sim, 1.0, |s| {
            t.push(s.time());
            z.push(s.body_bending(0));
        });
        let (up, peaks) = crossings_and_peaks(&t, &z);
        let cycles = up.len() - 1;
        let f_d = cycles as f64 / (up[cycles] - up[0]);
        // The near-removed secondary springs add 2 k2 phi(a)^2 to the modal stiffness.
        let mats = vehicle::matrices(&config.vehicle);
        let m_b = mats.mass[(BODY_BENDING, BODY_BENDING)];
        let k_b = m_b * (2.0 * PI * f_b).powi(2);
        let phi_a = shape(config.vehicle.a, config.vehicle.length);
        let f_n = f_b * (1.0 + 2.0 * config.vehicle.k2 * phi_a * phi_a / k_b).sqrt();
        let zeta_n = zeta * f_b / f_n;
        let expected_f_d = f_n * (1.0 - zeta_n * zeta_n).sqrt();
        let n = peaks.len() - 1;
        let delta = (peaks[0] / peaks[n]).ln() / n as f64;
        let measured_zeta = delta / (4.0 * PI * PI + delta * delta).sqrt();
        let (f_err, zeta_err) = (f_d / expected_f_d - 1.0, measured_zeta / zeta_n - 1.0);
        println!("  f_b = {f_b} Hz, zeta = {zeta}: damped {f_d:.6} Hz (expected {expected_f_d:.6}), zeta {measured_zeta:.6} over {n} cycles");
        report(
            &format!("bending free decay frequency at {f_b} Hz"),
            100.0 * f_err.abs(),
        );
        report(
            &format!("bending free decay damping ratio at {f_b} Hz"),
            100.0 * zeta_err.abs(),
        );
        assert!(f_err.abs() < 1e-4, "frequency {f_d} vs {expected_f_d}");
        assert!(zeta_err.abs() < 2e-4, "damping ratio {measured_zeta} vs {zeta_n}");
    }
}

/// A vehicle entering the section over a dip: the body bounces, pitches and bends.
fn over_a_dip(f_b: f64) -> Config {
    let mut c = Config {
        vehicles: 1,
        speed: 40.0,
        vehicle: flexible(f_b, 0.02),
        ..Config::default()
    };
    (c.rail.dip_depth, c.rail.dip_length, c.rail.dip_x) = (3e-3, 2.0, 30.0);
    c
}

#[test]
fn comfort_outputs_follow_the_bodys_motion() {
    for f_b in [0.0, 10.0] {
        let config = over_a_dip(f_b);
        let (a, l) = (config.vehicle.a, config.vehicle.length);
        let points = [(0.0, 0), (a, 1), (-a, 2)];
        let mut sim = new_sim(&config);
        let h = config.solver.dt;
        // Per step: the displacement of the three points and the three acceleration outputs.
        let mut u: Vec<[f64; 3]> = vec![];
        let mut acc: Vec<[f64; 3]> = vec![];
        let mut bent = 0.0f64;
        run_with(&mut sim, 1.6, |s| {
            let (body, z_b) = (s.body(0), s.body_bending(0));
            bent = bent.max(z_b.abs());
            u.push(points.map(|(xi, _)| body.z + xi * body.phi + if f_b > 0.0 { shape(xi, l) * z_b } else { 0.0 }));
            let out = s.body_accelerations(0);
            acc.push([out.centre, out.front, out.rear]);
        });
        let scale = acc.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut worst = 0.0f64;
        for n in 1..u.len() - 1 {
            for (_, p) in points {
                let second_difference = (u[n + 1][p] - 2.0 * u[n][p] + u[n - 1][p]) / (h * h);
                let newmark_mean = (acc[n + 1][p] + 2.0 * acc[n][p] + acc[n - 1][p]) / 4.0;
                worst = worst.max((second_difference - newmark_mean).abs());
            }
        }
        println!(
            "  f_b = {f_b}: largest |a| {scale:.4} m/s2, largest |z_b| {bent:.3e} m, worst misfit {worst:.3e} m/s2"
        );
        report(
            &format!("body accelerations vs its motion, f_b = {f_b}"),
            100.0 * worst / scale,
        );
        assert!(scale > 0.05, "the dip shakes the body: {scale}");
        assert_eq!(
            bent > 1e-7,
            f_b > 0.0,
            "a flexible body bends, a rigid one does not: {bent}"
        );
        assert!(worst < 1e-8 * scale, "{worst} of {scale}");
    }
}
