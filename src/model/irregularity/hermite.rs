//! The quintic Hermite segment: the polynomial of degree 5 on [0, h] that takes given values,
//! slopes and curvatures at both ends. Pieces joined at shared node data make a C2 curve, which is
//! what a rigid wheel needs (its contact acceleration contains v² r'').

use super::RailPoint;

/// A curve's value, slope and curvature at the two ends of one segment of length `h`, evaluated
/// at `t` in [0, 1] (the fraction of the segment).
pub fn quintic(a: RailPoint, b: RailPoint, h: f64, t: f64) -> RailPoint {
    // The ends in the unit variable t: slopes scale with h, curvatures with h².
    let (p0, m0, c0) = (a.r, a.r_x * h, a.r_xx * h * h);
    let (p1, m1, c1) = (b.r, b.r_x * h, b.r_xx * h * h);
    let dp = p1 - p0;
    let k3 = 10.0 * dp - 6.0 * m0 - 4.0 * m1 - 1.5 * c0 + 0.5 * c1;
    let k4 = -15.0 * dp + 8.0 * m0 + 7.0 * m1 + 1.5 * c0 - c1;
    let k5 = 6.0 * dp - 3.0 * m0 - 3.0 * m1 - 0.5 * c0 + 0.5 * c1;
    let k2 = 0.5 * c0;
    let r = p0 + t * (m0 + t * (k2 + t * (k3 + t * (k4 + t * k5))));
    let r_t = m0 + t * (2.0 * k2 + t * (3.0 * k3 + t * (4.0 * k4 + t * 5.0 * k5)));
    let r_tt = 2.0 * k2 + t * (6.0 * k3 + t * (12.0 * k4 + t * 20.0 * k5));
    RailPoint { r, r_x: r_t / h, r_xx: r_tt / (h * h) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    /// A quintic is reproduced exactly, and the ends are met.
    #[test]
    fn reproduces_a_quintic_and_meets_the_end_data() {
        let f = |x: f64| 0.3 - 1.2 * x + 0.7 * x * x + 2.0 * x.powi(3) - 0.9 * x.powi(4) + 0.4 * x.powi(5);
        let f1 = |x: f64| -1.2 + 1.4 * x + 6.0 * x * x - 3.6 * x.powi(3) + 2.0 * x.powi(4);
        let f2 = |x: f64| 1.4 + 12.0 * x - 10.8 * x * x + 8.0 * x.powi(3);
        let (x0, h) = (0.5, 1.5);
        let at = |x: f64| RailPoint { r: f(x), r_x: f1(x), r_xx: f2(x) };
        for t in [0.0, 0.1, 0.37, 0.5, 0.81, 1.0] {
            let p = quintic(at(x0), at(x0 + h), h, t);
            let x = x0 + t * h;
            assert!(close(p.r, f(x)) && close(p.r_x, f1(x)) && close(p.r_xx, f2(x)), "t = {t}: {p:?}");
        }
    }
}
