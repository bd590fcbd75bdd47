//! Newmark average acceleration (beta = 1/4, gamma = 1/2) in increment form.
//!
//! From the state (x, ẋ, ẍ) at the start of a step of length h, the predictor
//!   x* = x + h ẋ + (1/2 - beta) h² ẍ,   ẋ* = ẋ + (1 - gamma) h ẍ
//! and the unknown increment d give the end of the step:
//!   x₁ = x* + d,   ẋ₁ = ẋ* + a1 d,   ẍ₁ = a0 d,
//! so M ẍ₁ + C ẋ₁ + K x₁ = F becomes (K + a0 M + a1 C) d = F - C ẋ* - K x*.
//! Solving for the increment (not for x₁) keeps ẍ₁ free of the cancellation a0 (x₁ - x*),
//! which would cost about a0 h² / eps of relative accuracy in the accelerations.

use super::avx::avx_twin;

pub const BETA: f64 = 0.25;
pub const GAMMA: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Newmark {
    pub h: f64,
    /// 1 / (beta h²): ẍ₁ = a0 d.
    pub a0: f64,
    /// gamma / (beta h): ẋ₁ = ẋ* + a1 d.
    pub a1: f64,
}

impl Newmark {
    pub fn new(h: f64) -> Self {
        Self {
            h,
            a0: 1.0 / (BETA * h * h),
            a1: GAMMA / (BETA * h),
        }
    }

    /// (x*, ẋ*) of one DOF.
    pub fn predict(&self, x: f64, xd: f64, xdd: f64) -> (f64, f64) {
        let h = self.h;
        (x + h * xd + (0.5 - BETA) * h * h * xdd, xd + (1.0 - GAMMA) * h * xdd)
    }

    avx_twin! {
        /// Predictors of a whole state.
        pub fn predict_all / predict_all_avx => predict_all_any
            ([&] self, x: &[f64], xd: &[f64], xdd: &[f64], x_pred: &mut [f64], v_pred: &mut [f64])
    }

    #[inline(always)]
    fn predict_all_any(&self, x: &[f64], xd: &[f64], xdd: &[f64], x_pred: &mut [f64], v_pred: &mut [f64]) {
        // Zipped, not indexed: no bounds check per entry, so the loop vectorizes.
        let from = x.iter().zip(xd).zip(xdd);
        for (((x, xd), xdd), (xp, vp)) in from.zip(x_pred.iter_mut().zip(v_pred)) {
            (*xp, *vp) = self.predict(*x, *xd, *xdd);
        }
    }

    /// (x₁, ẋ₁, ẍ₁) of one DOF from its predictors and increment.
    pub fn correct(&self, x_pred: f64, v_pred: f64, d: f64) -> (f64, f64, f64) {
        (x_pred + d, v_pred + self.a1 * d, self.a0 * d)
    }

    /// The end-of-step state of a whole vector.
    pub fn correct_all(
        &self,
        x_pred: &[f64],
        v_pred: &[f64],
        d: &[f64],
        x: &mut [f64],
        xd: &mut [f64],
        xdd: &mut [f64],
    ) {
        // Zipped, not indexed, as in predict_all.
        let from = x_pred.iter().zip(v_pred).zip(d);
        for (((xp, vp), d), ((x, xd), xdd)) in from.zip(x.iter_mut().zip(xd.iter_mut()).zip(xdd)) {
            (*x, *xd, *xdd) = self.correct(*xp, *vp, *d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::numerics::avx::twins;

    /// The whole-vector predictors, both twins, give each entry's own predictors bit for bit
    /// (lengths around the vector width, values from subnormal to large, both signs).
    #[test]
    fn whole_vector_predictors_are_each_entrys_own() {
        let nm = Newmark::new(0.37e-4);
        for n in [0, 1, 3, 4, 5, 8, 1023] {
            let value = |i: usize, s: f64| (s * i as f64).sin() * 10f64.powi((i % 40) as i32 * 16 - 320);
            let vector = |s: f64| (0..n).map(|i| value(i, s)).collect::<Vec<_>>();
            let (x, xd, xdd) = (vector(0.37), vector(1.3), vector(2.1));
            let want: Vec<(f64, f64)> = (0..n).map(|i| nm.predict(x[i], xd[i], xdd[i])).collect();
            let predicted = |kernel: &dyn Fn(&mut [f64], &mut [f64])| {
                let (mut xp, mut vp) = (vec![0.0; n], vec![0.0; n]);
                kernel(&mut xp, &mut vp);
                xp.into_iter().zip(vp).collect::<Vec<_>>()
            };
            for (twin, got) in twins!(
                predicted(&|xp, vp| nm.predict_all_any(&x, &xd, &xdd, xp, vp)),
                predicted(&|xp, vp| nm.predict_all_avx(&x, &xd, &xdd, xp, vp))
            ) {
                let bits = |v: &[(f64, f64)]| v.iter().map(|(a, b)| (a.to_bits(), b.to_bits())).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(&want), "{n} entries, {twin}");
            }
        }
    }

    #[test]
    fn constant_acceleration_is_integrated_exactly() {
        // x = t²/2 (ẍ = 1) from t = 1 to 1 + h: the increment that gives ẍ₁ = 1 lands on the parabola.
        let h = 0.3;
        let nm = Newmark::new(h);
        let (xp, vp) = nm.predict(0.5, 1.0, 1.0);
        let (x, v, a) = nm.correct(xp, vp, 1.0 / nm.a0);
        assert!((a - 1.0).abs() < 1e-12);
        assert!((x - 0.5 * (1.0 + h) * (1.0 + h)).abs() < 1e-12);
        assert!((v - (1.0 + h)).abs() < 1e-12);
    }
}
