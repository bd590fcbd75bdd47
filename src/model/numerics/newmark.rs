//! Newmark average acceleration (beta = 1/4, gamma = 1/2) in increment form.
//!
//! From the state (x, ẋ, ẍ) at the start of a step of length h, the predictor
//!   x* = x + h ẋ + (1/2 - beta) h² ẍ,   ẋ* = ẋ + (1 - gamma) h ẍ
//! and the unknown increment d give the end of the step:
//!   x₁ = x* + d,   ẋ₁ = ẋ* + a1 d,   ẍ₁ = a0 d,
//! so M ẍ₁ + C ẋ₁ + K x₁ = F becomes (K + a0 M + a1 C) d = F - C ẋ* - K x*.
//! Solving for the increment (not for x₁) keeps ẍ₁ free of the cancellation a0 (x₁ - x*),
//! which would cost about a0 h² / eps of relative accuracy in the accelerations.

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

    /// Predictors of a whole state.
    pub fn predict_all(&self, x: &[f64], xd: &[f64], xdd: &[f64], x_pred: &mut [f64], v_pred: &mut [f64]) {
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
