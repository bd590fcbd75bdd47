//! Oracle 4: the vehicle matrices of `traintrack::model::vehicle::matrices` vs matrices derived
//! here from the spring elongations of model.md 3, and the rigid-track (wheelsets fixed)
//! natural frequencies vs hand-derived 2x2 closed forms and the values quoted in model.md 7.

mod common;

use common::report;
use common::vehicle::{fixed_wheelset_frequencies, Veh, M10};
use traintrack::model::config::VehicleConfig;
use traintrack::model::vehicle::{BODY_BENDING, DOFS};
use traintrack::model::Probes;

/// The model's (M, C, K) of a rigid body in the DOF order [zc, phic, zt1, phit1, zt2, phit2,
/// V1..V4]: without the bending coordinate, which a rigid body holds at zero (checked here: its
/// row and column couple to nothing).
fn model_matrices(vc: &VehicleConfig) -> (M10, M10, M10) {
    assert_eq!(vc.bending_f, 0.0, "the 10-DOF oracle is the rigid body's");
    let vm = traintrack::model::vehicle::matrices(vc);
    let b = BODY_BENDING;
    for m in [&vm.mass, &vm.damping, &vm.stiffness] {
        for i in (0..DOFS).filter(|&i| i != b) {
            assert!(
                m[(i, b)] == 0.0 && m[(b, i)] == 0.0,
                "the held z_b couples to DOF {i}:\n{m}"
            );
        }
    }
    let rigid = |m: &traintrack::model::vehicle::VehicleMatrix| -> M10 { m.remove_row(b).remove_column(b) };
    (rigid(&vm.mass), rigid(&vm.damping), rigid(&vm.stiffness))
}

fn veh_of(v: &VehicleConfig) -> Veh {
    Veh {
        mc: v.mc,
        jc: v.jc,
        mt: v.mt,
        jt: v.jt,
        mw: v.mw,
        k1: v.k1,
        c1: v.c1,
        k2: v.k2,
        c2: v.c2,
        a: v.a,
        b: v.b,
    }
}

#[test]
fn vehicle_matrices_match_first_principles() {
    let vc = VehicleConfig::default();
    let (m, c, k) = model_matrices(&vc);
    let (mo, co, ko) = veh_of(&vc).matrices();
    let names = ["M", "C", "K"];
    for (n, (a, b)) in names.iter().zip([(m, mo), (c, co), (k, ko)]) {
        let scale = b.amax();
        let err = (a - b).amax() / scale;
        report(
            &format!("vehicle matrix {n} vs elongation-energy derivation (max entry rel)"),
            100.0 * err,
        );
        assert!(
            err < 1e-12,
            "{n}: max |model - oracle| / max|oracle| = {err:e}\nmodel = {a}\noracle = {b}"
        );
    }
}

#[test]
fn rigid_track_vehicle_frequencies() {
    let vc = VehicleConfig::default();
    let (m, _c, k) = model_matrices(&vc);
    let f = fixed_wheelset_frequencies(&m, &k);
    let v = veh_of(&vc);
    let cf = v.closed_form_frequencies();
    // closed forms: [body bounce, body pitch, bogie bounce in phase, bogie bounce anti-phase, bogie pitch]
    let mut expect = vec![cf[0], cf[1], cf[2], cf[3], cf[4], cf[4]];
    expect.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let worst = f
        .iter()
        .zip(&expect)
        .map(|(a, b)| (a - b).abs() / b)
        .fold(0.0f64, f64::max);
    report("vehicle fixed-wheelset frequencies vs 2x2 closed forms", 100.0 * worst);
    println!("  frequencies (Hz) from model matrices: {f:?}");
    println!(
        "  closed forms (Hz): {expect:?}; quasi-static (bounce, pitch, bogie): {:?}",
        v.quasi_static_frequencies()
    );
    assert!(worst < 1e-9, "6x6 eigen {f:?} vs closed forms {expect:?}: {worst:e}");
    // model.md 7 quotes 0.72, 0.89 and 4.9 Hz: two significant digits, so half a unit of the
    // last digit is the tolerance the quoted data support.
    let body_bounce = f[0];
    let body_pitch = f[1];
    report(
        "vehicle body bounce vs model.md 0.72 Hz",
        100.0 * (body_bounce - 0.72).abs() / 0.72,
    );
    report(
        "vehicle body pitch vs model.md 0.89 Hz",
        100.0 * (body_pitch - 0.89).abs() / 0.89,
    );
    assert!(
        (body_bounce - 0.72).abs() <= 0.005,
        "body bounce {body_bounce} Hz vs 0.72"
    );
    assert!((body_pitch - 0.89).abs() <= 0.005, "body pitch {body_pitch} Hz vs 0.89");
    for (i, &fb) in f[2..].iter().enumerate() {
        report(
            &format!("vehicle bogie mode {} vs model.md 4.9 Hz", i + 1),
            100.0 * (fb - 4.9).abs() / 4.9,
        );
        assert!((fb - 4.9).abs() <= 0.05, "bogie mode {fb} Hz vs 4.9");
    }
}

/// Bonus: free vibration through the Simulation. One undamped vehicle stands off the compliant
/// section (rigid ground, rigid contact: V = 0), started in a fixed-wheelset mode shape phi with
/// the consistent acceleration -omega^2 phi. Newmark average acceleration then gives exactly
/// x_n = phi cos(omega_h t_n), omega_h = (2/dt) atan(omega dt / 2) (its known period elongation),
/// and to O((omega dt)^2) the continuous phi cos(omega t).
#[test]
fn free_vibration_in_fixed_wheelset_modes() {
    use nalgebra::{DMatrix, SymmetricEigen};
    use traintrack::model::{Config, ContactModel};
    let mut c = Config {
        vehicles: 1,
        speed: 0.0,
        x0: -1.0,
        contact: ContactModel::Rigid,
        ..Config::default()
    };
    c.vehicle.c1 = 0.0;
    c.vehicle.c2 = 0.0;
    c.track.length = 40.0;
    c.track.elements = 80;
    c.probes = Probes::at(&[10.0, 20.0, 30.0]);
    c.solver.dt = 1e-3;
    let (m, _, k) = veh_of(&c.vehicle).matrices(); // oracle matrices (checked equal to the model's above)
                                                   // mass-normalised modes of the 6x6 problem via M^-1/2 K M^-1/2 (M diagonal)
    let mi = DMatrix::from_fn(6, 6, |i, j| if i == j { 1.0 / m[(i, i)].sqrt() } else { 0.0 });
    let k6 = DMatrix::from_fn(6, 6, |i, j| k[(i, j)]);
    let eig = SymmetricEigen::new(&mi * k6 * &mi);
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].partial_cmp(&eig.eigenvalues[b]).unwrap());
    for (name, mode) in [
        ("body bounce", order[0]),
        ("body pitch", order[1]),
        ("highest bogie mode", order[5]),
    ] {
        let omega = eig.eigenvalues[mode].sqrt();
        let phi: Vec<f64> = (0..6).map(|i| (&mi * eig.eigenvectors.column(mode))[i]).collect();
        // scale so the largest translation-equivalent amplitude is 1 mm
        let amp = phi
            .iter()
            .enumerate()
            .map(|(i, p)| {
                p.abs()
                    * if i % 2 == 1 {
                        if i == 1 {
                            c.vehicle.a
                        } else {
                            c.vehicle.b
                        }
                    } else {
                        1.0
                    }
            })
            .fold(0.0, f64::max);
        let phi: Vec<f64> = phi.iter().map(|p| p * 1e-3 / amp).collect();
        let mut sim = common::sim::new_sim(&c);
        let mut st = sim.state().clone();
        for (i, &phi_i) in phi.iter().enumerate().take(6) {
            st.x[i] = phi_i;
            st.xd[i] = 0.0;
            st.xdd[i] = -omega * omega * phi_i;
        }
        for j in 0..4 {
            // wheelset at rest on rigid ground: contact force from the wheelset equation, P = -(K x)_j
            let kx: f64 = (0..6).map(|i| k[(6 + j, i)] * phi[i]).sum();
            st.p[j] = -kx;
        }
        sim.restore(&st).expect("restore");
        let omega_h = 2.0 / c.solver.dt * (omega * c.solver.dt / 2.0).atan();
        let periods = 3.0;
        let t_end = (periods * 2.0 * std::f64::consts::PI / omega / c.solver.dt).round() * c.solver.dt;
        let (mut worst_h, mut worst_c) = (0.0f64, 0.0f64);
        let norm = phi.iter().map(|p| p.abs()).fold(0.0, f64::max);
        common::sim::run_with(&mut sim, t_end, |s| {
            let v = s.vehicle(0);
            let got = [
                v.body.z,
                v.body.phi,
                v.bogies[0].z,
                v.bogies[0].phi,
                v.bogies[1].z,
                v.bogies[1].phi,
            ];
            let t = s.time();
            for i in 0..6 {
                worst_h = worst_h.max((got[i] - phi[i] * (omega_h * t).cos()).abs() / norm);
                worst_c = worst_c.max((got[i] - phi[i] * (omega * t).cos()).abs() / norm);
            }
            for ws in v.wheelsets {
                assert!(ws.z.abs() < 1e-15, "wheelset moved on rigid ground: {}", ws.z);
            }
        });
        report(
            &format!(
                "free vibration {name} ({:.4} Hz) vs discrete Newmark solution",
                omega / (2.0 * std::f64::consts::PI)
            ),
            100.0 * worst_h,
        );
        report(
            &format!("free vibration {name} vs continuous cos(omega t), dt = 1e-3, 3 periods"),
            100.0 * worst_c,
        );
        assert!(
            worst_h < 1e-8,
            "{name}: deviation from phi cos(omega_h t) = {worst_h:e} of the amplitude"
        );
        let predicted = periods * 2.0 * std::f64::consts::PI * (omega * c.solver.dt).powi(2) / 12.0 * 1.5; // phase drift bound
        assert!(
            worst_c < predicted.max(1e-6),
            "{name}: deviation from phi cos(omega t) = {worst_c:e} (phase-error bound {predicted:e})"
        );
    }
}
