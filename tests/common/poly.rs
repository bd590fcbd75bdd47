//! Complex polynomial utilities: evaluation, derivative and all roots (Aberth-Ehrlich with
//! Newton polishing), plus an independent companion-matrix eigenvalue route for cross-checks.

use nalgebra::{Complex, DMatrix};

pub type C64 = Complex<f64>;

/// Polynomial with real coefficients, `c[i]` multiplies `x^i` (ascending order).
#[derive(Clone, Debug)]
pub struct Poly {
    pub c: Vec<f64>,
}

impl Poly {
    pub fn new(mut c: Vec<f64>) -> Self {
        while c.len() > 1 && *c.last().unwrap() == 0.0 {
            c.pop();
        }
        Self { c }
    }
    pub fn degree(&self) -> usize {
        self.c.len() - 1
    }
    pub fn eval(&self, z: C64) -> C64 {
        let mut acc = C64::new(0.0, 0.0);
        for &a in self.c.iter().rev() {
            acc = acc * z + a;
        }
        acc
    }
    pub fn derivative(&self) -> Poly {
        if self.c.len() <= 1 {
            return Poly::new(vec![0.0]);
        }
        Poly::new(self.c.iter().enumerate().skip(1).map(|(i, &a)| a * i as f64).collect())
    }
    /// Polynomial in the scaled variable y = x / s: q(y) = p(s y) / (leading scale), for conditioning.
    fn scaled(&self, s: f64) -> Poly {
        let mut out: Vec<f64> = self.c.iter().enumerate().map(|(i, &a)| a * s.powi(i as i32)).collect();
        let m = out.iter().fold(0.0f64, |m, &a| m.max(a.abs()));
        for a in &mut out {
            *a /= m;
        }
        Poly::new(out)
    }

    /// Cauchy-style root radius estimate: geometric mean |a0/an|^(1/n).
    fn typical_radius(&self) -> f64 {
        let n = self.degree();
        let a0 = self.c[0].abs();
        let an = self.c[n].abs();
        if a0 == 0.0 {
            1.0
        } else {
            (a0 / an).powf(1.0 / n as f64)
        }
    }

    /// All complex roots by the Aberth-Ehrlich simultaneous iteration on a rescaled polynomial,
    /// followed by Newton polishing on the original one.
    pub fn roots(&self) -> Vec<C64> {
        let n = self.degree();
        assert!(n >= 1, "constant polynomial has no roots");
        let s = self.typical_radius();
        let q = self.scaled(s);
        let dq = q.derivative();
        // Initial guesses on circles spread over the spectrum of radii, off the real axis.
        let lead = q.c[n].abs();
        let rmax = 1.0 + q.c[..n].iter().fold(0.0f64, |m, &a| m.max(a.abs())) / lead;
        let mut z: Vec<C64> = (0..n)
            .map(|k| {
                let r = rmax * (0.5f64).powi(k as i32 % 3) * 0.9;
                let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.25) / n as f64 + 0.4;
                C64::from_polar(r, th)
            })
            .collect();
        for _ in 0..500 {
            let mut max_step = 0.0f64;
            for i in 0..n {
                let pz = q.eval(z[i]);
                let dpz = dq.eval(z[i]);
                if pz.norm() == 0.0 {
                    continue;
                }
                let ratio = pz / dpz;
                let mut sum = C64::new(0.0, 0.0);
                for j in 0..n {
                    if j != i {
                        sum += C64::new(1.0, 0.0) / (z[i] - z[j]);
                    }
                }
                let w = ratio / (C64::new(1.0, 0.0) - ratio * sum);
                z[i] -= w;
                max_step = max_step.max(w.norm() / z[i].norm().max(1e-300));
            }
            if max_step < 1e-15 {
                break;
            }
        }
        let dp = self.derivative();
        z.into_iter()
            .map(|y| {
                let mut x = y * s;
                for _ in 0..5 {
                    let d = dp.eval(x);
                    if d.norm() == 0.0 {
                        break;
                    }
                    let step = self.eval(x) / d;
                    x -= step;
                    if step.norm() <= 1e-16 * x.norm() {
                        break;
                    }
                }
                x
            })
            .collect()
    }

    /// Roots as eigenvalues of the companion matrix (nalgebra real Schur); an independent route.
    pub fn roots_companion(&self) -> Vec<C64> {
        let n = self.degree();
        let an = self.c[n];
        let mut m = DMatrix::<f64>::zeros(n, n);
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        for i in 0..n {
            m[(i, n - 1)] = -self.c[i] / an;
        }
        m.complex_eigenvalues().iter().cloned().collect()
    }
}

/// Distance between two root sets (greedy matching), relative to the root size.
pub fn root_set_distance(a: &[C64], b: &[C64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let (j, d) = b
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, y)| (j, (x - y).norm() / x.norm().max(1e-300)))
            .fold((usize::MAX, f64::INFINITY), |acc, t| if t.1 < acc.1 { t } else { acc });
        used[j] = true;
        worst = worst.max(d);
    }
    worst
}
