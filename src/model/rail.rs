//! The rail under a moving wheel (model.md section 4): the one place where the track's motion is
//! read at an axle that travels with the train.
//!
//! A wheel at s(t) with ds/dt = v and dv/dt = a sees W(t) = N(s)ᵀ q(t), with N the rail element's
//! own deflection interpolation (the Hermite cubics, or the Timoshenko element's N_w: track::beam's
//! [`Shape`]), so
//!   W_t  = N q̇ + v N' q,
//!   W_tt = N q̈ + 2 v N' q̇ + v² N'' q + a N' q.
//! The map is linear in (q, q̇, q̈), so it gives the rail's motion from a full state, from the
//! Newmark predictors, or from a step's increment alike. The irregularity r(s) adds r, v r' and
//! v² r'' + a r' (the wheel then runs on W + r).

use super::irregularity::RailPoint;
use super::track::Shape;
use super::train::TrainMotion;

/// A track field u (q, q̇, q̈ or an increment) at a wheel: N u, N' u, N'' u.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AtWheel {
    pub value: f64,
    pub slope: f64,
    pub curvature: f64,
}

impl AtWheel {
    pub fn sample(shape: &Shape, u: &[f64]) -> Self {
        Self {
            value: shape.interpolate(u),
            slope: shape.slope(u),
            curvature: shape.curvature(u),
        }
    }

    pub fn scaled(self, s: f64) -> Self {
        Self {
            value: s * self.value,
            slope: s * self.slope,
            curvature: s * self.curvature,
        }
    }
}

/// The rail's displacement under a wheel and its total time derivatives along the wheel's path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RailMotion {
    pub w: f64,
    pub w_t: f64,
    pub w_tt: f64,
}

impl RailMotion {
    /// From the track's displacement q, velocity q̇ and acceleration q̈ at the wheel.
    pub fn of(q: AtWheel, qd: AtWheel, qdd: AtWheel, motion: &TrainMotion) -> Self {
        let (v, a) = (motion.speed, motion.acceleration);
        Self {
            w: q.value,
            w_t: qd.value + v * q.slope,
            w_tt: qdd.value + 2.0 * v * qd.slope + v * v * q.curvature + a * q.slope,
        }
    }

    /// From a Newmark increment d of the track: q₁ - q* = d, q̇₁ - q̇* = a1 d, q̈₁ = a0 d.
    pub fn of_increment(d: AtWheel, a0: f64, a1: f64, motion: &TrainMotion) -> Self {
        Self::of(d, d.scaled(a1), d.scaled(a0), motion)
    }

    /// The irregularity r(s) along the path of a wheel at s(t): r, v r', v² r'' + a r'.
    pub fn of_irregularity(p: RailPoint, motion: &TrainMotion) -> Self {
        let (v, a) = (motion.speed, motion.acceleration);
        Self {
            w: p.r,
            w_t: v * p.r_x,
            w_tt: v * v * p.r_xx + a * p.r_x,
        }
    }

    pub fn plus(self, other: Self) -> Self {
        Self {
            w: self.w + other.w,
            w_t: self.w_t + other.w_t,
            w_tt: self.w_tt + other.w_tt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A standing wave w(x, t) = sin(k x) cos(ω t) seen by a wheel at s(t) = s0 + v t + a t²/2:
    /// W(t) = sin(k s) cos(ω t), differentiated by hand.
    #[test]
    fn a_moving_wheel_sees_the_chain_rule_of_a_travelling_point() {
        let (k, om, s0, v, a, t) = (0.7_f64, 3.0_f64, 0.4, 2.0, -0.5, 0.3);
        let s = s0 + v * t + 0.5 * a * t * t;
        let sv = v + a * t;
        let (sn, cs, c, sw) = ((k * s).sin(), (k * s).cos(), (om * t).cos(), (om * t).sin());
        let q = AtWheel {
            value: sn * c,
            slope: k * cs * c,
            curvature: -k * k * sn * c,
        };
        let qd = AtWheel {
            value: -om * sn * sw,
            slope: -om * k * cs * sw,
            curvature: om * k * k * sn * sw,
        };
        let qdd = AtWheel {
            value: -om * om * sn * c,
            slope: 0.0,
            curvature: 0.0,
        };
        let r = RailMotion::of(
            q,
            qd,
            qdd,
            &TrainMotion {
                acceleration: a,
                ..TrainMotion::start(0.0, sv)
            },
        );
        let w_t = k * sv * cs * c - om * sn * sw;
        let w_tt = -k * k * sv * sv * sn * c + k * a * cs * c - 2.0 * k * sv * om * cs * sw - om * om * sn * c;
        assert!((r.w - sn * c).abs() < 1e-15);
        assert!((r.w_t - w_t).abs() < 1e-14, "{} vs {w_t}", r.w_t);
        assert!((r.w_tt - w_tt).abs() < 1e-13, "{} vs {w_tt}", r.w_tt);
    }
}
