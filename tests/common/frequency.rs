//! The track's receptance in the frequency domain, from its M, C and K: a complex banded solve of
//! (K - w^2 M + i w C) x = f, and the peaks of its magnitude (the pinned-pinned oracles of
//! tests/oracles_supports.rs and tests/oracles_timoshenko.rs).

use std::f64::consts::PI;
use traintrack::model::Simulation;

pub type C = (f64, f64);

fn cmul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

pub fn cdiv(a: C, b: C) -> C {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

/// The receptance x[out] / f at angular frequency w for a unit force spread with the shape at x:
/// Gaussian elimination of the complex symmetric band matrix (no pivoting: the damped dynamic
/// stiffness of the track is well conditioned away from its own resonances' exact zeros).
pub fn receptance(sim: &Simulation, x_in: f64, x_out: f64, w: f64) -> C {
    let sys = sim.system();
    let (m, cm, k) = (&sys.matrices.inertia, &sys.matrices.damping, &sys.matrices.stiffness);
    let n = sys.track.dofs();
    let hb = k.half_band();
    let width = 2 * hb + 1;
    // a[i][j - i + hb]
    let mut a = vec![(0.0, 0.0); n * width];
    for i in 0..n {
        for j in i.saturating_sub(hb)..(i + hb + 1).min(n) {
            let v = if sys.track.free[i] && sys.track.free[j] {
                (k.get(i, j) - w * w * m.get(i, j), w * cm.get(i, j))
            } else if i == j {
                (1.0, 0.0)
            } else {
                (0.0, 0.0)
            };
            a[i * width + j + hb - i] = v;
        }
    }
    let mut b = vec![(0.0, 0.0); n];
    let s = sys.track.shape_at(x_in).unwrap();
    for q in 0..4 {
        b[s.dof(q)].0 += s.n[q];
    }
    for p in 0..n {
        let piv = a[p * width + hb];
        for i in p + 1..(p + hb + 1).min(n) {
            let f = cdiv(a[i * width + p + hb - i], piv);
            if f == (0.0, 0.0) {
                continue;
            }
            for j in p..(p + hb + 1).min(n) {
                let t = cmul(f, a[p * width + j + hb - p]);
                let e = &mut a[i * width + j + hb - i];
                *e = (e.0 - t.0, e.1 - t.1);
            }
            let t = cmul(f, b[p]);
            b[i] = (b[i].0 - t.0, b[i].1 - t.1);
        }
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for j in i + 1..(i + hb + 1).min(n) {
            let t = cmul(a[i * width + j + hb - i], b[j]);
            v = (v.0 - t.0, v.1 - t.1);
        }
        b[i] = cdiv(v, a[i * width + hb]);
    }
    let so = sys.track.shape_at(x_out).unwrap();
    (0..4).fold((0.0, 0.0), |acc, q| {
        (acc.0 + so.n[q] * b[so.dof(q)].0, acc.1 + so.n[q] * b[so.dof(q)].1)
    })
}

pub fn magnitude(c: C) -> f64 {
    (c.0 * c.0 + c.1 * c.1).sqrt()
}

/// The local maxima of |receptance| on [f_lo, f_hi], Hz: a grid of 1 Hz, each maximum refined by
/// golden sections.
pub fn peaks(sim: &Simulation, x: f64, f_lo: f64, f_hi: f64) -> Vec<f64> {
    let h = |f: f64| magnitude(receptance(sim, x, x, 2.0 * PI * f));
    let grid: Vec<(f64, f64)> = (0..=((f_hi - f_lo) as usize))
        .map(|i| f_lo + i as f64)
        .map(|f| (f, h(f)))
        .collect();
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    grid.windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 > w[2].1)
        .map(|w| {
            let (mut a, mut b) = (w[0].0, w[2].0);
            while b - a > 1e-3 {
                let (c, d) = (b - g * (b - a), a + g * (b - a));
                if h(c) > h(d) {
                    b = d;
                } else {
                    a = c;
                }
            }
            0.5 * (a + b)
        })
        .collect()
}
