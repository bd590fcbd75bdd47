//! A measured profile from a CSV file of (x [m], r [m]) pairs, interpolated by a natural cubic
//! spline (C2: r'' is continuous and piecewise linear, and zero at both ends of the record).
//!
//! Outside the record the profile is zero, reached by a quintic Hermite blend beyond each end from
//! the end's (r, r', r'' = 0) to (0, 0, 0): the measured data are used untouched inside their
//! range, and the whole line stays C2 (a plain cut to zero would put a step in r, an impulse for a
//! rigid wheel). The blend is the end value tapered to zero plus the end slope carried out and
//! back; the slope's part swings at most 0.2 |r'| L beyond the taper over a blend of length L, so
//! each end's blend is shortened from [`BLEND_LENGTH`] until that swing is at most
//! [`MAX_OVERSHOOT`] of the knots' range.
//!
//! The curve is checked when it is built: nowhere may it leave the knots' range (with 0, which the
//! blends reach) by more than [`MAX_OVERSHOOT`] of that range, nor be steeper than
//! [`MAX_SLOPE`]. A file whose curve would is refused (a natural spline through crafted knots can
//! swing by orders of magnitude).
//!
//! File format: one point a line, x and r separated by a comma, a semicolon, tabs or spaces;
//! '#' starts a comment (whole line or the rest of a line); blank lines are skipped; the first
//! non-comment line is taken as a header when none of its fields is a number. UTF-8, with or
//! without a byte-order mark. Only a regular file of at most [`MAX_FILE_BYTES`] is read, once:
//! its points then travel with the FMU state ([`ProfilePoints`]), so a restore reads no file.

use super::hermite::quintic;
use super::RailPoint;
use crate::model::validation::{number, ConfigError};
use crate::model::{data_file, serde_bits};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::sync::Arc;

/// Longest blend to zero beyond each end of the record, m: longer than a bogie's wheelbase, so
/// the blend itself excites the vehicle little.
pub const BLEND_LENGTH: f64 = 5.0;
/// Largest |r| accepted, m: a larger value is almost surely a file written in millimetres.
pub const MAX_ABS_R: f64 = 0.1;
/// Largest |x| accepted, m: ten thousand kilometres of route, where a double still resolves
/// 2 nm (beyond it cell lengths and blends lose their digits, and at 1e308 they overflow).
pub const MAX_ABS_X: f64 = 1e7;
/// How far the curve may leave the knots' range [min(0, r_min), max(0, r_max)], as a fraction of
/// that range on either side. A natural spline through realistic (even white-noise) data stays
/// well inside; crafted knots do not.
pub const MAX_OVERSHOOT: f64 = 0.25;
/// Steepest |r'| accepted: the steepest joint (`rail.joint.angle` up to 0.1 rad, so ramps of
/// 0.05) twice over. A steeper rail is a step no wheel rolls over.
pub const MAX_SLOPE: f64 = 0.1;
/// Largest file read, bytes: 16 MiB, about 800,000 points (200 km at 0.25 m). The file is read
/// through a reader that stops there, and the profile holds 40 bytes per point.
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// The slope part of the blend, t (1 - t)³ (1 + 3t) times r' L, peaks at 0.197 r' L (t = 0.33).
const SLOPE_SWING: f64 = 0.2;

/// The points of a profile as read from its file: what the FMU state carries, and all that is
/// needed to rebuild the curve (bit for bit: the construction is deterministic).
#[derive(Clone, Debug, PartialEq)]
pub struct ProfilePoints(Arc<[[f64; 2]]>);

impl ProfilePoints {
    /// The first and the last point's x, m.
    pub fn first_x(&self) -> f64 {
        self.0[0][0]
    }

    pub fn last_x(&self) -> f64 {
        self.0[self.0.len() - 1][0]
    }
}

impl Serialize for ProfilePoints {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde_bits::pairs::serialize(&self.0, s)
    }
}

impl<'de> Deserialize<'de> for ProfilePoints {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        serde_bits::pairs::deserialize(d).map(|v| Self(v.into()))
    }
}

/// One spline knot: position, value and the spline's second derivative there.
#[derive(Clone, Copy, Debug)]
struct Knot {
    x: f64,
    r: f64,
    m: f64,
}

#[derive(Clone, Debug)]
pub struct MeasuredProfile {
    points: ProfilePoints,
    knots: Arc<[Knot]>,
    /// Length of the blend before the first and after the last knot, m.
    blend: [f64; 2],
    /// The curve's largest |r|, m (a bound, from the checks).
    largest: f64,
}

impl MeasuredProfile {
    /// Reads and checks the file `path`; the error names `rail.profile`, the file and the line.
    pub fn read(path: &str) -> Result<Self, ConfigError> {
        let bytes = data_file::read_regular_file(path, MAX_FILE_BYTES).map_err(|why| bad(path, &why))?;
        let points = parse(&bytes).map_err(|why| bad(path, &why))?;
        drop(bytes);
        Self::from_points(ProfilePoints(points.into())).map_err(|why| bad(path, &why))
    }

    /// The profile of points taken from an FMU state (checked as a file's are).
    pub fn from_state(path: &str, points: ProfilePoints) -> Result<Self, ConfigError> {
        check_points(&points.0).map_err(|why| bad(path, &why))?;
        Self::from_points(points).map_err(|why| bad(path, &why))
    }

    /// The profile of a file's contents, or why not (for the parser's fuzz target and tests).
    pub fn parse(bytes: &[u8]) -> Result<Self, String> {
        Self::from_points(ProfilePoints(parse(bytes)?.into()))
    }

    pub fn points(&self) -> &ProfilePoints {
        &self.points
    }

    /// The profile's shortest wavelength, m (model.md 5's "shortest irregularity" for it): twice
    /// its smallest knot spacing, the shortest wavelength its samples resolve (Nyquist), or a
    /// blend to zero if one is shorter (a blend of length L is a ramp over L, as a dip's length).
    pub fn shortest_wavelength(&self) -> f64 {
        let spacing = self
            .knots
            .windows(2)
            .map(|w| w[1].x - w[0].x)
            .fold(f64::INFINITY, f64::min);
        (2.0 * spacing).min(self.blend[0]).min(self.blend[1])
    }

    /// The curve's largest |r|, m.
    pub fn largest(&self) -> f64 {
        self.largest
    }

    /// The natural cubic spline through at least two checked points with strictly increasing x,
    /// its blends, and the check of the whole curve.
    fn from_points(points: ProfilePoints) -> Result<Self, String> {
        let knots: Arc<[Knot]> = natural_spline(&points.0).into();
        let (lo, hi) = knots
            .iter()
            .fold((0.0f64, 0.0f64), |(lo, hi), k| (lo.min(k.r), hi.max(k.r)));
        let margin = MAX_OVERSHOOT * (hi - lo);
        let (low, high) = (lo - margin, hi + margin);
        let mut largest = 0.0f64;
        // Every extremum of r and of r' on a cell is at its ends or where r' or r'' vanishes.
        for w in knots.windows(2) {
            for x in cell_extrema(w[0], w[1]) {
                let p = spline_cell(w[0], w[1], x);
                check_point(p, x, low, high)?;
                largest = largest.max(p.r.abs());
            }
        }
        let mut profile = Self {
            points,
            knots,
            blend: [BLEND_LENGTH; 2],
            largest,
        };
        for (side, i) in [(0, 0), (1, profile.knots.len() - 1)] {
            let end = profile.end_point(i);
            let length = if end.r_x == 0.0 {
                BLEND_LENGTH
            } else {
                BLEND_LENGTH.min(margin / (SLOPE_SWING * end.r_x.abs()))
            };
            // |r'| of the blend is at most |r'_end| + 1.875 |r_end| / L (the taper's slope peaks
            // at 1.875 / L, the carried slope's at its start).
            let steepest = end.r_x.abs() + 1.875 * end.r.abs() / length;
            if !(length > 0.0 && steepest <= MAX_SLOPE) {
                return Err(format!(
                    "ends at x = {} m with r = {} m and r' = {}, which no blend to zero over {} m keeps within |r'| <= {} and {} of the data's range",
                    number(profile.knots[i].x),
                    number(end.r),
                    number(end.r_x),
                    number(length),
                    number(MAX_SLOPE),
                    number(MAX_OVERSHOOT)
                ));
            }
            profile.blend[side] = length;
            largest = largest.max(end.r.abs() + SLOPE_SWING * end.r_x.abs() * length);
        }
        profile.largest = largest;
        Ok(profile)
    }

    pub fn at(&self, x: f64) -> RailPoint {
        let k = &self.knots;
        let (first, last) = (k[0], k[k.len() - 1]);
        if x < first.x {
            self.blend_before(x, first)
        } else if x > last.x {
            self.blend_after(x, last)
        } else {
            // The cell [x_i, x_i+1] holding x (O(log n)); x = x_last belongs to the last cell.
            let i = k.partition_point(|knot| knot.x <= x).clamp(1, k.len() - 1) - 1;
            spline_cell(k[i], k[i + 1], x)
        }
    }

    fn end_point(&self, i: usize) -> RailPoint {
        let k = &self.knots;
        let cell = if i == 0 { (k[0], k[1]) } else { (k[i - 1], k[i]) };
        spline_cell(cell.0, cell.1, k[i].x)
    }

    fn blend_before(&self, x: f64, first: Knot) -> RailPoint {
        let length = self.blend[0];
        let t = (x - (first.x - length)) / length;
        if t <= 0.0 {
            return RailPoint::default();
        }
        quintic(RailPoint::default(), self.end_point(0), length, t)
    }

    fn blend_after(&self, x: f64, last: Knot) -> RailPoint {
        let length = self.blend[1];
        let t = (x - last.x) / length;
        if t >= 1.0 {
            return RailPoint::default();
        }
        quintic(self.end_point(self.knots.len() - 1), RailPoint::default(), length, t)
    }
}

/// Where r or r' of the cell [a, b] may have an extremum: its ends, the roots of r' (a quadratic
/// in the cell's fraction u) and the root of r'' (linear) inside it.
fn cell_extrema(a: Knot, b: Knot) -> impl Iterator<Item = f64> {
    let h = b.x - a.x;
    // r'(u) = A u² + B u + C with u = (x - a.x) / h (from the spline's form in spline_cell).
    let (qa, qb, qc) = (
        h * (b.m - a.m) / 2.0,
        h * a.m,
        (b.r - a.r) / h - h * (2.0 * a.m + b.m) / 6.0,
    );
    let mut u = [0.0, 1.0, f64::NAN, f64::NAN, f64::NAN];
    if a.m != b.m {
        u[2] = a.m / (a.m - b.m);
    }
    // The roots in the form that does not cancel (q carries qb's sign), so that a nearly equal
    // a.m and b.m (a tiny qa) still finds the root near -qc / qb.
    let disc = qb * qb - 4.0 * qa * qc;
    if disc >= 0.0 {
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        if qa != 0.0 {
            u[3] = q / qa;
        }
        if q != 0.0 {
            u[4] = qc / q;
        }
    }
    u.into_iter()
        .filter(|u| (0.0..=1.0).contains(u))
        .map(move |u| (a.x + u * h).clamp(a.x, b.x))
}

/// One point of the curve within [low, high] and |r'| <= MAX_SLOPE (NaN fails both).
fn check_point(p: RailPoint, x: f64, low: f64, high: f64) -> Result<(), String> {
    if !(p.r >= low && p.r <= high) {
        return Err(format!(
            "gives a curve reaching r = {} m at x = {} m, beyond the data's range widened by {} of it ({} to {} m): are the points noisy or too close together?",
            number(p.r),
            number(x),
            number(MAX_OVERSHOOT),
            number(low),
            number(high)
        ));
    }
    if p.r_x.abs() > MAX_SLOPE || p.r_x.is_nan() {
        return Err(format!(
            "gives a curve of slope r' = {} at x = {} m, steeper than {}",
            number(p.r_x),
            number(x),
            number(MAX_SLOPE)
        ));
    }
    Ok(())
}

/// The spline on one cell, in the usual form with the knot curvatures m_i.
fn spline_cell(a: Knot, b: Knot, x: f64) -> RailPoint {
    let h = b.x - a.x;
    let (wa, wb) = ((b.x - x) / h, (x - a.x) / h);
    RailPoint {
        r: wa * a.r + wb * b.r + ((wa * wa * wa - wa) * a.m + (wb * wb * wb - wb) * b.m) * h * h / 6.0,
        r_x: (b.r - a.r) / h - (3.0 * wa * wa - 1.0) / 6.0 * h * a.m + (3.0 * wb * wb - 1.0) / 6.0 * h * b.m,
        r_xx: wa * a.m + wb * b.m,
    }
}

/// The knots of the natural cubic spline (curvature zero at both ends): the tridiagonal system
/// h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (slope_i - slope_{i-1}), by the Thomas
/// algorithm (diagonally dominant, so no pivoting is needed). The elimination's diagonal and
/// right-hand side live in the knots' m until the back substitution, so that building the spline
/// takes no memory beyond the knots.
fn natural_spline(p: &[[f64; 2]]) -> Vec<Knot> {
    let n = p.len();
    let mut knots: Vec<Knot> = p.iter().map(|&[x, r]| Knot { x, r, m: 0.0 }).collect();
    if n < 3 {
        return knots;
    }
    let h = |i: usize| p[i + 1][0] - p[i][0];
    let slope = |i: usize| (p[i + 1][1] - p[i][1]) / h(i);
    let mut diag = vec![0.0; n];
    for i in 1..n - 1 {
        let (d, f) = (2.0 * (h(i - 1) + h(i)), 6.0 * (slope(i) - slope(i - 1)));
        let factor = if i == 1 { 0.0 } else { h(i - 1) / diag[i - 1] };
        diag[i] = d - factor * h(i - 1);
        knots[i].m = f - factor * knots[i - 1].m;
    }
    for i in (1..n - 1).rev() {
        knots[i].m = (knots[i].m - h(i) * knots[i + 1].m) / diag[i];
    }
    knots
}

/// The error for this file: `rail.profile` = the file, what is wrong (and where).
fn bad(path: &str, why: &str) -> ConfigError {
    ConfigError {
        field: "rail.profile".into(),
        value: format!("\"{path}\""),
        expected: format!("a CSV file of x [m], r [m] with strictly increasing x: it {why}"),
    }
}

/// The data points of a file's bytes, checked; or why not (naming the line).
fn parse(bytes: &[u8]) -> Result<Vec<[f64; 2]>, String> {
    let text = data_file::text(bytes)?;
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut seen_content = false;
    for (index, raw) in text.lines().enumerate() {
        let at_line = |why: String| format!("has on line {}: {why}", index + 1);
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let fields: Vec<&str> = content
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let is_header = !seen_content && fields.iter().all(|f| f.parse::<f64>().is_err());
        seen_content = true;
        if is_header {
            continue;
        }
        let point = parse_point(&fields).map_err(at_line)?;
        if let Some(&[x_prev, _]) = points.last() {
            if point[0] <= x_prev {
                return Err(at_line(format!(
                    "x = {} not greater than the previous x = {}",
                    number(point[0]),
                    number(x_prev)
                )));
            }
        }
        points.push(point);
    }
    if points.len() < 2 {
        return Err(format!("has {} data point(s); at least 2 are needed", points.len()));
    }
    Ok(points)
}

/// Points from an FMU state pass the checks a file's do.
fn check_points(points: &[[f64; 2]]) -> Result<(), String> {
    if points.len() < 2 {
        return Err(format!("has {} data point(s); at least 2 are needed", points.len()));
    }
    for (i, &[x, r]) in points.iter().enumerate() {
        check_values(x, r).map_err(|why| format!("has at point {}: {why}", i + 1))?;
        if i > 0 && x <= points[i - 1][0] {
            return Err(format!("has at point {}: x not increasing", i + 1));
        }
    }
    Ok(())
}

/// [x, r] from a data line's fields, or why not.
fn parse_point(fields: &[&str]) -> Result<[f64; 2], String> {
    let [xs, rs] = fields else {
        return Err(format!("{} fields where 2 (x, r) are expected", fields.len()));
    };
    let value = |s: &str, name: &str| -> Result<f64, String> {
        s.parse().map_err(|_| format!("{name} = \"{s}\" is not a number"))
    };
    let (x, r) = (value(xs, "x")?, value(rs, "r")?);
    check_values(x, r)?;
    Ok([x, r])
}

fn check_values(x: f64, r: f64) -> Result<(), String> {
    if x.abs() > MAX_ABS_X || x.is_nan() {
        return Err(format!("x = {} m beyond +-{} m", number(x), number(MAX_ABS_X)));
    }
    if r.abs() > MAX_ABS_R || r.is_nan() {
        return Err(format!(
            "|r| = {} m over {} m (is the file in millimetres?)",
            number(r.abs()),
            number(MAX_ABS_R)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(points: &[[f64; 2]]) -> MeasuredProfile {
        MeasuredProfile::from_points(ProfilePoints(points.into())).unwrap()
    }

    /// A natural spline reproduces a straight line exactly, and a parabola's curvature in the
    /// interior to the accuracy of the end condition's decay.
    #[test]
    fn spline_reproduces_a_line_and_a_parabola() {
        let line: Vec<[f64; 2]> = (0..5)
            .map(|i| [i as f64 * 0.3, 0.01 - 0.002 * i as f64 * 0.3])
            .collect();
        let q = profile(&line).at(0.77);
        assert!(
            (q.r - (0.01 - 0.002 * 0.77)).abs() < 1e-15 && (q.r_x + 0.002).abs() < 1e-14 && q.r_xx.abs() < 1e-14,
            "{q:?}"
        );
        let parabola: Vec<[f64; 2]> = (0..=100)
            .map(|i| [i as f64 * 0.1, 1e-3 * (i as f64 * 0.1).powi(2)])
            .collect();
        let q = profile(&parabola).at(5.05);
        assert!((q.r_xx - 2e-3).abs() < 1e-9, "{q:?}");
    }

    /// The blend is C2 where it meets the record and zero with its derivatives at its far end,
    /// and a steep end gets a shorter blend that keeps r within the bound.
    #[test]
    fn the_blends_meet_the_record_and_stay_within_the_bound() {
        let p = profile(&[[0.0, 0.0], [0.25, 4e-3], [0.5, -4e-3], [0.75, 4e-3]]);
        assert!(
            p.blend[1] < BLEND_LENGTH,
            "a steep end shortens its blend: {:?}",
            p.blend
        );
        let last = 0.75;
        let (inside, outside) = (p.at(last - 1e-9), p.at(last + 1e-9));
        // 2e-9 m apart: r differs by r' 2e-9, r' by r'' 2e-9 (r'' = 0 at the end).
        assert!(
            (inside.r - outside.r).abs() < 1e-9 && (inside.r_x - outside.r_x).abs() < 1e-9,
            "{inside:?} {outside:?}"
        );
        assert_eq!(p.at(last + p.blend[1] + 1e-9), RailPoint::default());
        let bound = 4e-3 + MAX_OVERSHOOT * 8e-3;
        let worst = (0..20_000)
            .map(|i| p.at(last + i as f64 * p.blend[1] / 20_000.0).r.abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= bound && worst <= p.largest(),
            "{worst} vs {bound}, {}",
            p.largest()
        );
    }

    /// Plateaus (the fuzzer's find): the knot curvatures at the plateau's ends are equal but for
    /// rounding, so r' on the middle cell is almost linear. Its root at mid-cell, where r peaks
    /// above the knots, must still be found: a steep plateau is refused for its overshoot, and a
    /// gentle one states the peak as its largest |r|.
    #[test]
    fn a_nearly_linear_slope_still_finds_the_peak_between_knots() {
        let steep = MeasuredProfile::parse(b"x,r\n0,0\n0.25,0.001\n0.75,0.001\n1,0\n").unwrap_err();
        assert!(steep.contains("x = 0.5 m"), "{steep}");
        let p = profile(&[
            [0.0, 0.0],
            [0.25, 0.5e-3],
            [0.5, 1e-3],
            [1.0, 1e-3],
            [1.25, 0.5e-3],
            [1.5, 0.0],
        ]);
        let worst = (0..=15_000)
            .map(|i| p.at(i as f64 / 10_000.0).r.abs())
            .fold(0.0, f64::max);
        assert!(worst > 1.01e-3, "the spline overshoots the plateau: {worst}");
        assert!(
            worst <= p.largest() && p.largest() <= worst * (1.0 + 1e-9),
            "{worst} vs {}",
            p.largest()
        );
    }

    #[test]
    fn a_byte_order_mark_and_crlf_are_read_and_bad_bytes_are_named() {
        assert!(MeasuredProfile::parse("\u{feff}x;r\r\n0;0\r\n1;0.001\r\n".as_bytes()).is_ok());
        let e = MeasuredProfile::parse(b"0,0\n1,\xff\n").unwrap_err();
        assert!(e.contains("line 2") && e.contains("UTF-8"), "{e}");
    }
}
