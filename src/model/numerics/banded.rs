//! Symmetric banded matrices: the pattern of a Hermite beam with two DOFs (w, w') per node has
//! half-bandwidth 3; a rail on discrete sleepers (and ballast masses) has a wider one, set per
//! matrix. Product, LDLᵀ factorization, solves, and the band of the inverse.

use serde::{Deserialize, Serialize};

use super::avx::avx_twin;

mod chunked;
mod repeat;
use chunked::Chunks;
use repeat::Repeats;

/// Half-bandwidth of the Hermite beam: DOF i couples with DOFs i-3..=i+3.
pub const HALF_BAND: usize = 3;

/// The half-band of the Timoshenko rail on three layers (its rail nodes between two sleepers'
/// layer DOFs): the widest the track has, given the kernels of a half-band known at compile time.
const TIMOSHENKO_THREE_LAYERS: usize = 18;

/// Upper band storage: `upper[i * (half_band + 1) + d] = A[i][i + d]` for d = 0..=half_band.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SymBand {
    half_band: usize,
    upper: Vec<f64>,
}

impl SymBand {
    /// The n x n zero matrix of the Hermite beam's half-bandwidth.
    pub fn zeros(n: usize) -> Self {
        Self::with_half_band(n, HALF_BAND)
    }

    /// The n x n zero matrix of half-bandwidth `half_band`.
    pub fn with_half_band(n: usize, half_band: usize) -> Self {
        Self {
            half_band,
            upper: vec![0.0; n * (half_band + 1)],
        }
    }

    pub fn dim(&self) -> usize {
        self.upper.len() / (self.half_band + 1)
    }

    pub fn half_band(&self) -> usize {
        self.half_band
    }

    #[inline(always)]
    fn at(&self, i: usize, d: usize) -> f64 {
        self.upper[i * (self.half_band + 1) + d]
    }

    /// A[i][j] for |i - j| <= half_band, zero elsewhere.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
        if hi - lo > self.half_band {
            0.0
        } else {
            self.at(lo, hi - lo)
        }
    }

    /// Adds `value` to A[i][j] (and, by symmetry, A[j][i]); requires |i - j| <= half_band.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
        assert!(
            hi - lo <= self.half_band,
            "banded add: ({i}, {j}) beyond the half-band {}",
            self.half_band
        );
        self.upper[lo * (self.half_band + 1) + hi - lo] += value;
    }

    /// Replaces row and column i by those of the identity (an eliminated DOF).
    pub fn make_identity_row(&mut self, i: usize) {
        let w = self.half_band + 1;
        self.upper[i * w..(i + 1) * w].fill(0.0);
        self.upper[i * w] = 1.0;
        for d in 1..=self.half_band.min(i) {
            self.upper[(i - d) * w + d] = 0.0;
        }
    }

    /// alpha * A.
    pub fn scaled(&self, alpha: f64) -> SymBand {
        SymBand {
            half_band: self.half_band,
            upper: self.upper.iter().map(|x| alpha * x).collect(),
        }
    }

    /// alpha * A + beta * B (of the same size and half-bandwidth).
    pub fn combine(alpha: f64, a: &SymBand, beta: f64, b: &SymBand) -> SymBand {
        assert_eq!(a.half_band, b.half_band, "banded combine: half-bands differ");
        let upper = a
            .upper
            .iter()
            .zip(&b.upper)
            .map(|(x, y)| alpha * x + beta * y)
            .collect();
        SymBand {
            half_band: a.half_band,
            upper,
        }
    }

    /// y += alpha * A x.
    pub fn mul_add(&self, alpha: f64, x: &[f64], y: &mut [f64]) {
        self.mul_add_with(alpha, x, None, y);
    }

    /// out += alpha (A x + B y) in one pass over both bands (B of the same size).
    pub fn mul_add_pair(alpha: f64, a: &SymBand, x: &[f64], b: &SymBand, y: &[f64], out: &mut [f64]) {
        a.mul_add_with(alpha, x, Some((b, y)), out);
    }

    fn mul_add_with(&self, alpha: f64, x: &[f64], second: Option<(&SymBand, &[f64])>, y: &mut [f64]) {
        let n = self.dim();
        let hb = self.half_band;
        assert!(
            x.len() == n && y.len() == n,
            "banded product: {n} x {n} matrix, vectors of {} and {}",
            x.len(),
            y.len()
        );
        if let Some((b, z)) = second {
            assert!(
                b.dim() == n && z.len() == n && b.half_band == hb,
                "banded pair product: sizes differ"
            );
        }
        let rows = |i: usize| match second {
            Some((b, z)) => self.row_product(x, i) + b.row_product(z, i),
            None => self.row_product(x, i),
        };
        if n <= 2 * hb {
            for (i, yi) in y.iter_mut().enumerate().take(n) {
                *yi += alpha * rows(i);
            }
            return;
        }
        for i in (0..hb).chain(n - hb..n) {
            y[i] += alpha * rows(i);
        }
        match hb {
            HALF_BAND => self.interior::<HALF_BAND>(alpha, x, second, y),
            4 => self.interior::<4>(alpha, x, second, y),
            5 => self.interior::<5>(alpha, x, second, y),
            6 => self.interior::<6>(alpha, x, second, y),
            _ => self.interior_any(alpha, x, second, y),
        }
    }

    /// The interior rows hb <= i < n - hb of y += alpha (A x (+ B z)), for a half-band H known at
    /// compile time.
    fn interior<const H: usize>(&self, alpha: f64, x: &[f64], second: Option<(&SymBand, &[f64])>, y: &mut [f64]) {
        let n = self.dim();
        match second {
            Some((b, z)) => {
                for (i, yi) in y.iter_mut().enumerate().take(n - H).skip(H) {
                    *yi += alpha * (self.interior_row_product::<H>(x, i) + b.interior_row_product::<H>(z, i));
                }
            }
            None => {
                for (i, yi) in y.iter_mut().enumerate().take(n - H).skip(H) {
                    *yi += alpha * self.interior_row_product::<H>(x, i);
                }
            }
        }
    }

    fn interior_any(&self, alpha: f64, x: &[f64], second: Option<(&SymBand, &[f64])>, y: &mut [f64]) {
        let (n, hb) = (self.dim(), self.half_band);
        for (i, yi) in y.iter_mut().enumerate().take(n - hb).skip(hb) {
            let mut v = self.interior_row_any(x, i);
            if let Some((b, z)) = second {
                v += b.interior_row_any(z, i);
            }
            *yi += alpha * v;
        }
    }

    /// Row i of A x near the ends, where the band is cut.
    pub(crate) fn row_product(&self, x: &[f64], i: usize) -> f64 {
        let n = self.dim();
        (i.saturating_sub(self.half_band)..(i + self.half_band + 1).min(n))
            .map(|j| self.get(i, j) * x[j])
            .sum()
    }

    /// Row i of A x for H <= i < n - H: the upper band of row i, then its lower half (the upper
    /// band of rows i-1..i-H), each summed outward from the diagonal.
    #[inline(always)]
    pub(crate) fn interior_row_product<const H: usize>(&self, x: &[f64], i: usize) -> f64 {
        let w = H + 1;
        // The upper bands of rows i-H..=i, and the x they multiply, as slices of a length known
        // at compile time (no bounds check in the sums).
        let u = &self.upper[(i - H) * w..(i + 1) * w];
        let r = &u[H * w..(H + 1) * w];
        let x = &x[i - H..=i + H];
        let mut upper = r[0] * x[H];
        for d in 1..=H {
            upper += r[d] * x[H + d];
        }
        let mut lower = u[(H - 1) * w + 1] * x[H - 1];
        for m in 2..=H {
            lower += u[(H - m) * w + m] * x[H - m];
        }
        upper + lower
    }

    fn interior_row_any(&self, x: &[f64], i: usize) -> f64 {
        let hb = self.half_band;
        let mut upper = self.at(i, 0) * x[i];
        for d in 1..=hb {
            upper += self.at(i, d) * x[i + d];
        }
        let mut lower = self.at(i - 1, 1) * x[i - 1];
        for m in 2..=hb {
            lower += self.at(i - m, m) * x[i - m];
        }
        upper + lower
    }

    /// xᵀ A x.
    pub fn quadratic_form(&self, x: &[f64]) -> f64 {
        let n = self.dim();
        let mut sum = 0.0;
        for i in 0..n {
            let mut acc = 0.5 * self.at(i, 0) * x[i];
            for d in 1..=self.half_band.min(n - 1 - i) {
                acc += self.at(i, d) * x[i + d];
            }
            sum += 2.0 * acc * x[i];
        }
        sum
    }
}

/// Two bands of one half-band H (C and K) whose interior rows repeat with a period of p rows, as
/// the window's track does: the rows of [start, stop) (whole periods, within H of neither end)
/// read one period's full rows, a few KB in L1, instead of streaming both bands every step. The
/// repetition is found by comparing the rows exactly, so the product is the bands' own, bit for
/// bit; the rows outside the run (the ends, a local difference) take the general path. A track
/// with no run at all (a window over a route whose data change from period to period) stores
/// every interior row instead, streamed from L2 but summed side by side: 1.8x faster than the
/// general path on the 8-car window on two layers (2046 DOFs; a profile's samples), for
/// 2 (2H + 1) entries per row of memory.
///
/// The period's rows are stored in groups of four rows, entry by entry (the group's k-th entries
/// side by side), so that a group's rows are summed side by side in vector registers: each lane
/// does the one row's operations in their order, so the bits are the row's.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicPair {
    half_band: usize,
    start: usize,
    stop: usize,
    period: usize,
    /// One stored period's rows (or every interior row) A[i][i-H..=i+H], then B[i][i-H..=i+H], in the lane groups of
    /// [`lane_groups`] ([`interleave_lanes`]).
    rows: Vec<f64>,
}

/// Rows of the periodic product summed side by side (two SSE2 registers per operation). The
/// product was bound by its loads: a group loads each entry once for its rows and x once for
/// its overlapping windows. Eight lanes measured no faster.
const LANES: usize = 4;

/// The lane groups of a period of `period` rows: (first row, lanes) for groups of 4, then one of
/// 2 and one of 1 as the rest needs.
fn lane_groups(period: usize) -> impl Iterator<Item = (usize, usize)> {
    let fours = period / LANES * LANES;
    let rest = period - fours;
    let pair = (rest >= 2).then_some((fours, 2));
    let single = (rest % 2 == 1).then_some((period - 1, 1));
    (0..fours).step_by(LANES).map(|r| (r, LANES)).chain(pair).chain(single)
}

/// Full rows (each `row_len` = 2 (2H + 1) entries, one after another) regrouped for
/// [`lane_groups`]: entry t of the group's lane l at `first * row_len + t * lanes + l`.
fn interleave_lanes(rows: &[f64], row_len: usize) -> Vec<f64> {
    let mut grouped = vec![0.0; rows.len()];
    for (first, lanes) in lane_groups(rows.len() / row_len) {
        for (l, row) in rows[first * row_len..(first + lanes) * row_len]
            .chunks_exact(row_len)
            .enumerate()
        {
            for (t, &entry) in row.iter().enumerate() {
                grouped[first * row_len + t * lanes + l] = entry;
            }
        }
    }
    grouped
}

/// The longest run of interior rows (full rows of `row_len` entries, as [`PeriodicPair`] stores
/// them) that repeat with `period`: its first row, its number of whole periods and the period;
/// none shorter than two periods.
fn longest_repeat(interior: &[f64], row_len: usize, period: usize) -> Option<(usize, usize, usize)> {
    let row = |k: usize| &interior[k * row_len..(k + 1) * row_len];
    let repeats = |k: usize| row(k) == row(k + period);
    let (mut best, mut run_start) = ((0, 0), 0);
    for k in 0..(interior.len() / row_len).saturating_sub(period) {
        if !repeats(k) {
            run_start = k + 1;
        } else if k + 1 - run_start > best.1 - best.0 {
            best = (run_start, k + 1);
        }
    }
    let periods = (best.1 - best.0 + period) / period;
    (best.1 != best.0 && periods >= 2).then_some((best.0, periods, period))
}

/// Whether [`PeriodicPair::mul_add`] has a lane kernel for half-band `hb` (any other half-band
/// takes the general product).
fn has_lane_kernel(hb: usize) -> bool {
    matches!(hb, HALF_BAND | 4..=6 | TIMOSHENKO_THREE_LAYERS)
}

/// The fewest rows of a stored period (short loops would cost more than they save).
const MIN_PERIOD_ROWS: usize = 16;

impl PeriodicPair {
    pub fn new(a: &SymBand, b: &SymBand, period: usize) -> Self {
        let (n, hb) = (a.dim(), a.half_band);
        assert!(b.dim() == n && b.half_band == hb, "periodic pair: sizes differ");
        if n < 2 * hb + MIN_PERIOD_ROWS {
            return Self {
                half_band: hb,
                start: hb,
                stop: hb,
                period: 0,
                rows: Vec::new(),
            };
        }
        // The interior rows' full entries, one row after another (one allocation).
        let row_len = 2 * (2 * hb + 1);
        let mut interior = Vec::with_capacity((n - 2 * hb) * row_len);
        for i in hb..n - hb {
            for m in [a, b] {
                interior.extend((i - hb..=i + hb).map(|j| m.get(i, j)));
            }
        }
        let repeating = (period > 0 && n >= 2 * hb + 3 * period)
            .then(|| longest_repeat(&interior, row_len, period * MIN_PERIOD_ROWS.div_ceil(period)))
            .flatten();
        match repeating {
            Some((first, periods, period)) => Self {
                half_band: hb,
                start: hb + first,
                stop: hb + first + periods * period,
                period,
                rows: interleave_lanes(&interior[first * row_len..(first + period) * row_len], row_len),
            },
            // No run to store: every interior row stored as one "period" (a window whose route
            // data change from period to period), where a lane kernel exists for the half-band.
            None if has_lane_kernel(hb) => Self {
                half_band: hb,
                start: hb,
                stop: n - hb,
                period: n - 2 * hb,
                rows: interleave_lanes(&interior, row_len),
            },
            None => Self {
                half_band: hb,
                start: hb,
                stop: hb,
                period: 0,
                rows: Vec::new(),
            },
        }
    }

    avx_twin! {
        /// out += alpha (A x + B y), as [`SymBand::mul_add_pair`].
        pub fn mul_add / mul_add_avx => mul_add_any
            ([&] self, alpha: f64, a: &SymBand, x: &[f64], b: &SymBand, y: &[f64], out: &mut [f64])
    }

    #[inline(always)]
    fn mul_add_any(&self, alpha: f64, a: &SymBand, x: &[f64], b: &SymBand, y: &[f64], out: &mut [f64]) {
        match self.half_band {
            HALF_BAND => self.mul_add_periodic::<HALF_BAND>(alpha, a, x, b, y, out),
            4 => self.mul_add_periodic::<4>(alpha, a, x, b, y, out),
            5 => self.mul_add_periodic::<5>(alpha, a, x, b, y, out),
            6 => self.mul_add_periodic::<6>(alpha, a, x, b, y, out),
            TIMOSHENKO_THREE_LAYERS => self.mul_add_periodic::<TIMOSHENKO_THREE_LAYERS>(alpha, a, x, b, y, out),
            _ => SymBand::mul_add_pair(alpha, a, x, b, y, out),
        }
    }

    #[inline(always)]
    fn mul_add_periodic<const H: usize>(
        &self,
        alpha: f64,
        a: &SymBand,
        x: &[f64],
        b: &SymBand,
        y: &[f64],
        out: &mut [f64],
    ) {
        if self.period == 0 {
            return SymBand::mul_add_pair(alpha, a, x, b, y, out);
        }
        let n = a.dim();
        assert!(
            x.len() == n && y.len() == n && out.len() == n && b.dim() == n,
            "periodic product: sizes differ"
        );
        for i in (0..H).chain(n - H..n) {
            out[i] += alpha * (a.row_product(x, i) + b.row_product(y, i));
        }
        for i in (H..self.start).chain(self.stop..n - H) {
            out[i] += alpha * (a.interior_row_product::<H>(x, i) + b.interior_row_product::<H>(y, i));
        }
        let row_len = 2 * (2 * H + 1);
        for first in (self.start..self.stop).step_by(self.period) {
            for (r, lanes) in lane_groups(self.period) {
                let (i, group) = (first + r, &self.rows[r * row_len..]);
                let (x, y) = (&x[i - H..], &y[i - H..]);
                let out = &mut out[i..];
                match lanes {
                    LANES => out_rows::<H, LANES>(out, alpha, group, x, y),
                    2 => out_rows::<H, 2>(out, alpha, group, x, y),
                    _ => out_rows::<H, 1>(out, alpha, group, x, y),
                }
            }
        }
    }
}

/// out[l] += alpha (A's row l · x[l..] + B's row l · y[l..]) for the L rows of a lane group
/// (`group` as [`PeriodicPair`] stores it; x and y from the first row's column i - H), each lane
/// summed as [`SymBand::interior_row_product`] sums its row: the upper band outward from the
/// diagonal, then the lower band outward.
#[inline(always)]
fn out_rows<const H: usize, const L: usize>(out: &mut [f64], alpha: f64, group: &[f64], x: &[f64], y: &[f64]) {
    let w = 2 * H + 1;
    // Slices of a length known at compile time: no bounds check in the sums.
    let (out, group, x, y) = (&mut out[..L], &group[..2 * w * L], &x[..w + L - 1], &y[..w + L - 1]);
    let (a, b) = group.split_at(w * L);
    let (pa, pb) = (lanes_product::<H, L>(a, x), lanes_product::<H, L>(b, y));
    for l in 0..L {
        out[l] += alpha * (pa[l] + pb[l]);
    }
}

/// One band's rows of a lane group (its entries t at `t * L + l`) times v[l..], each lane summed
/// upper band outward from the diagonal, then the lower band outward.
#[inline(always)]
fn lanes_product<const H: usize, const L: usize>(entries: &[f64], v: &[f64]) -> [f64; L] {
    let (entries, v) = (&entries[..(2 * H + 1) * L], &v[..2 * H + L]);
    let mut upper = [0.0; L];
    let mut lower = [0.0; L];
    for l in 0..L {
        upper[l] = entries[H * L + l] * v[H + l];
        lower[l] = entries[(H - 1) * L + l] * v[H - 1 + l];
    }
    for k in H + 1..=2 * H {
        for l in 0..L {
            upper[l] += entries[k * L + l] * v[k + l];
        }
    }
    for k in (0..H - 1).rev() {
        for l in 0..L {
            lower[l] += entries[k * L + l] * v[k + l];
        }
    }
    std::array::from_fn(|l| upper[l] + lower[l])
}

/// A = L D Lᵀ with unit lower-triangular banded L.
#[derive(Clone, Debug)]
pub struct BandLdlt {
    half_band: usize,
    /// `lower[i * (hb + 1) + m] = L[i][i - m]` for m = 1..=hb (index 0 unused).
    lower: Vec<f64>,
    /// `below[i * (hb + 1) + m] = L[i + m][i]`: the same entries by column, for the backward pass.
    below: Vec<f64>,
    inv_diag: Vec<f64>,
    /// The beam's rows split for interleaved recurrences ([`Self::interleaved`]); none: one chain.
    chunks: Option<Chunks>,
    /// Where the rows repeat with the track's period ([`Self::factor_periodic`]).
    repeats: Repeats,
}

/// The factorization met a pivot that is not positive: the matrix is not positive definite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    pub row: usize,
    pub pivot: f64,
}

impl BandLdlt {
    pub fn factor(a: &SymBand) -> Result<Self, NotPositiveDefinite> {
        Self::factor_periodic(a, 0)
    }

    fn from_rows(half_band: usize, rows: repeat::Rows) -> Self {
        let (n, w) = (rows.diag.len(), half_band + 1);
        let lower = rows.lower;
        let mut below = vec![0.0; n * w];
        for m in 1..=half_band.min(n.saturating_sub(1)) {
            // below[i][m] = L[i + m][i] = lower[i + m][m] for i + m < n.
            for (to, from) in below.chunks_exact_mut(w).zip(lower[m * w..].chunks_exact(w)) {
                to[m] = from[m];
            }
        }
        Self {
            half_band,
            lower,
            below,
            inv_diag: rows.diag.iter().map(|d| 1.0 / d).collect(),
            chunks: None,
            repeats: rows.repeats,
        }
    }

    /// The same factor, solving by interleaved chunks that start `warm` rows early (at least the
    /// width over which the inverse decays below a rounding; see `chunked`), on half-bands 3 to 6
    /// (the beam's, the two- and three-layer supports') where the rows are many enough. Others
    /// (the Timoshenko rail on three layers) keep the one chain.
    pub fn interleaved(mut self, warm: usize) -> Self {
        self.chunks = Chunks::new(&self, warm);
        self
    }

    pub fn dim(&self) -> usize {
        self.inv_diag.len()
    }

    /// Whether the solves run as interleaved chunks.
    #[cfg(test)]
    pub(crate) fn is_chunked(&self) -> bool {
        self.chunks.is_some()
    }

    pub fn half_band(&self) -> usize {
        self.half_band
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.dim();
        assert_eq!(x.len(), n, "banded solve: {n} unknowns, right-hand side of {}", x.len());
        if n <= self.half_band {
            self.solve_small(x);
        } else {
            match (self.half_band, &self.chunks) {
                (HALF_BAND, Some(chunks)) => self.solve_chunked::<HALF_BAND>(chunks, x),
                (4, Some(chunks)) => self.solve_chunked::<4>(chunks, x),
                (HALF_BAND, None) => self.solve_carried::<HALF_BAND>(x),
                (4, None) => self.solve_carried::<4>(x),
                (5, Some(chunks)) => self.solve_chunked::<5>(chunks, x),
                (6, Some(chunks)) => self.solve_chunked::<6>(chunks, x),
                (5, None) => self.solve_carried::<5>(x),
                (6, None) => self.solve_carried::<6>(x),
                (TIMOSHENKO_THREE_LAYERS, _) => self.solve_wide::<TIMOSHENKO_THREE_LAYERS>(x),
                _ => self.solve_any(x),
            }
        }
    }

    /// The recurrences of [`Self::solve_any`] (the same operations in the same order, but for the
    /// beam's third row: [`Self::forward_head`]) for a half-band H known at compile time, the
    /// beam's 3 and the discrete supports' 4 to 6: the last H unknowns ride in registers and the
    /// latest is subtracted last, so that a row waits on one multiply-subtract of the previous
    /// row rather than on its store and reload. Written for any H, the beam's rows compile to
    /// scalar operations, each row waiting on one multiply and one subtraction; the beam's own
    /// loop, written with three named carries, was compiled with its two farther products paired
    /// in one register, whose shuffles lengthened that wait (on the paper's section the solve
    /// took about 1.5 us of a step, this one about 0.9 us).
    fn solve_carried<const H: usize>(&self, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let (l, b, inv) = (&self.lower, &self.below, &self.inv_diag);
        self.forward_head::<H>(x);
        // before[H - m] = x[i - m].
        let mut before: [f64; H] = x[..H].try_into().expect("H unknowns");
        for (xi, r) in x[H..].iter_mut().zip(l[H * w..].chunks_exact(w)) {
            let mut v = *xi;
            for m in (1..=H).rev() {
                v -= r[m] * before[H - m];
            }
            *xi = v;
            before = std::array::from_fn(|k| if k + 1 < H { before[k + 1] } else { v });
        }
        self.backward_head::<H>(x);
        // after[m - 1] = x[i + m].
        let mut after: [f64; H] = x[n - H..].try_into().expect("H unknowns");
        let rows = x[..n - H]
            .iter_mut()
            .zip(b[..(n - H) * w].chunks_exact(w))
            .zip(&inv[..n - H]);
        for ((xi, r), d) in rows.rev() {
            let mut v = *xi * d;
            for m in (1..=H).rev() {
                v -= r[m] * after[m - 1];
            }
            *xi = v;
            after = std::array::from_fn(|k| if k == 0 { v } else { after[k - 1] });
        }
    }

    /// The recurrences of [`Self::solve_any`] (the same operations in the same order) for a wide
    /// half-band H known at compile time: its H carried unknowns would not fit the registers
    /// (carried, they spill: 162 us a step of the Timoshenko rail on three layers against 140),
    /// so each row reads them from x, as slices of a length known at compile time (no bounds
    /// check, the loops unrolled). On half-band 6 the carried recurrence is faster (43 us a step
    /// of the 8-car window on three layers against 69: here the last term waits on a store).
    fn solve_wide<const H: usize>(&self, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let (l, b, inv) = (&self.lower, &self.below, &self.inv_diag);
        self.forward_head::<H>(x);
        for i in H..n {
            let (r, before) = (&l[i * w..(i + 1) * w], &x[i - H..i]);
            let mut v = x[i];
            for m in (1..=H).rev() {
                v -= r[m] * before[H - m];
            }
            x[i] = v;
        }
        self.backward_head::<H>(x);
        for i in (0..n - H).rev() {
            let (r, after) = (&b[i * w..(i + 1) * w], &x[i + 1..=i + H]);
            let mut v = x[i] * inv[i];
            for m in (1..=H).rev() {
                v -= r[m] * after[m - 1];
            }
            x[i] = v;
        }
    }

    /// The backward pass's last H rows, as the one chain computes them.
    #[inline(always)]
    fn backward_head<const H: usize>(&self, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let (b, inv) = (&self.below, &self.inv_diag);
        for i in (n - H..n).rev() {
            let mut v = x[i] * inv[i];
            for m in (1..n - i).rev() {
                v -= b[i * w + m] * x[i + m];
            }
            x[i] = v;
        }
    }

    /// The forward pass's first H rows, as the one chain computes them.
    #[inline(always)]
    fn forward_head<const H: usize>(&self, x: &mut [f64]) {
        let (l, w) = (&self.lower, H + 1);
        if H == HALF_BAND {
            // The beam's third row subtracts the sum of its two terms (as the solve of the
            // published numbers did).
            x[1] -= l[w + 1] * x[0];
            x[2] -= l[2 * w + 2] * x[0] + l[2 * w + 1] * x[1];
            return;
        }
        for i in 1..H {
            let mut v = x[i];
            for m in (1..=i).rev() {
                v -= l[i * w + m] * x[i - m];
            }
            x[i] = v;
        }
    }

    /// Any half-band: the farthest unknown subtracted first, the nearest last.
    fn solve_any(&self, x: &mut [f64]) {
        let (n, hb) = (self.dim(), self.half_band);
        let w = hb + 1;
        let (l, b, inv) = (&self.lower, &self.below, &self.inv_diag);
        for i in 1..n {
            let r = &l[i * w..(i + 1) * w];
            let mut v = x[i];
            for m in (1..=hb.min(i)).rev() {
                v -= r[m] * x[i - m];
            }
            x[i] = v;
        }
        for i in (0..n).rev() {
            let r = &b[i * w..(i + 1) * w];
            let mut v = x[i] * inv[i];
            for m in (1..=hb.min(n - 1 - i)).rev() {
                v -= r[m] * x[i + m];
            }
            x[i] = v;
        }
    }

    /// Solves A x = b for [`INVERSE_BLOCK`] right-hand sides side by side (one per lane of x): in
    /// each lane the operations of [`Self::solve_in_place`]'s one chain, in its order (not its
    /// interleaved chunks), so each lane's result is that solve's bit for bit.
    pub fn solve_lanes(&self, x: &mut [[f64; INVERSE_BLOCK]]) {
        let (n, hb) = (self.dim(), self.half_band);
        assert_eq!(x.len(), n, "banded solve: {n} unknowns, right-hand side of {}", x.len());
        if n <= hb {
            for lane in 0..INVERSE_BLOCK {
                let mut column: Vec<f64> = x.iter().map(|v| v[lane]).collect();
                self.solve_small(&mut column);
                for (v, c) in x.iter_mut().zip(column) {
                    v[lane] = c;
                }
            }
            return;
        }
        // Each call inlined with its half-band a constant, so that the loops over it unroll.
        match hb {
            HALF_BAND => self.solve_lanes_with(HALF_BAND, x),
            4 => self.solve_lanes_with(4, x),
            5 => self.solve_lanes_with(5, x),
            6 => self.solve_lanes_with(6, x),
            _ => self.solve_lanes_with(hb, x),
        }
    }

    #[inline(always)]
    fn solve_lanes_with(&self, hb: usize, x: &mut [[f64; INVERSE_BLOCK]]) {
        let (n, w) = (self.dim(), hb + 1);
        let (l, b, inv) = (&self.lower, &self.below, &self.inv_diag);
        for i in 1..n {
            let r = &l[i * w..(i + 1) * w];
            let mut v = x[i];
            if hb == HALF_BAND && i == 2 {
                // The beam's third row subtracts the sum of its two terms (forward_head).
                for (vc, (x0, x1)) in v.iter_mut().zip(x[0].iter().zip(&x[1])) {
                    *vc -= r[2] * x0 + r[1] * x1;
                }
            } else {
                for m in (1..=hb.min(i)).rev() {
                    for (vc, xm) in v.iter_mut().zip(&x[i - m]) {
                        *vc -= r[m] * xm;
                    }
                }
            }
            x[i] = v;
        }
        for i in (0..n).rev() {
            let r = &b[i * w..(i + 1) * w];
            let mut v = x[i].map(|y| y * inv[i]);
            for m in (1..=hb.min(n - 1 - i)).rev() {
                for (vc, xm) in v.iter_mut().zip(&x[i + m]) {
                    *vc -= r[m] * xm;
                }
            }
            x[i] = v;
        }
    }

    /// The same recurrences for a matrix no larger than the half-bandwidth.
    fn solve_small(&self, x: &mut [f64]) {
        let n = self.dim();
        let w = self.half_band + 1;
        for i in 1..n {
            for m in 1..=i {
                x[i] -= self.lower[i * w + m] * x[i - m];
            }
        }
        for i in (0..n).rev() {
            x[i] *= self.inv_diag[i];
            for m in 1..n - i {
                x[i] -= self.below[i * w + m] * x[i + m];
            }
        }
    }

    /// The entries of A⁻¹ within `width` of the diagonal, computed exactly by the
    /// selected-inversion recurrence Z = D⁻¹L⁻¹ + (I - Lᵀ) Z (each needed entry lies in the band),
    /// each row stored with `pad` zeros beyond the band on either side (see [`InverseBand`]).
    pub fn inverse_band(&self, width: usize, pad: usize) -> InverseBand {
        let n = self.dim();
        let hb = self.half_band;
        let w = hb + 1;
        let width = width.min(n - 1).max(hb);
        let stride = width + 1;
        // upper[i * stride + d] = Z[i][i + d], filled from the last row up: row i from the hb rows
        // below it, one coupling m at a time over all d (a contiguous, vectorizable sweep; for
        // each entry the terms are subtracted in the order of m, as in the scalar recurrence).
        let mut upper = vec![0.0; n * stride];
        for i in (0..n).rev() {
            let (head, rows_below) = upper.split_at_mut((i + 1) * stride);
            let row = &mut head[i * stride..];
            let (reach, coupled) = (width.min(n - 1 - i), hb.min(n - 1 - i));
            let b = &self.below[i * w..(i + 1) * w];
            for m in 1..=coupled {
                // Z[i+m][i+d] for d >= m (row i+m at d - m), Z[i+d][i+m] for d < m (row i+d at m - d).
                let next = &rows_below[(m - 1) * stride..m * stride];
                for d in 1..m {
                    row[d] -= b[m] * rows_below[(d - 1) * stride + (m - d)];
                }
                for (z, zm) in row[m..=reach].iter_mut().zip(next) {
                    *z -= b[m] * zm;
                }
            }
            let mut diagonal = self.inv_diag[i];
            for m in 1..=coupled {
                diagonal -= b[m] * row[m];
            }
            row[0] = diagonal;
        }
        InverseBand::from_upper(n, (width, pad), &upper, self.repeats.period())
    }

    /// The band of [`Self::inverse_band`] with no row computed yet: [`Self::fill_inverse_rows`]
    /// computes the rows that a step reads (only computed rows may be read). For a step length
    /// used once or a few times, where computing the whole band would cost many steps.
    pub fn inverse_on_demand(&self, width: usize, pad: usize) -> InverseBand {
        let mut band = InverseBand {
            n: 0,
            width: 0,
            pad: 0,
            rows: Vec::new(),
            slot: Vec::new(),
            filled: Vec::new(),
            scratch: Vec::new(),
        };
        self.reuse_on_demand(&mut band, width, pad);
        band
    }

    /// `band` made this factor's band of [`Self::inverse_on_demand`], in its own buffers: its
    /// stale rows are not cleared, since no row is read before it is computed. A block whose
    /// rows are those of an earlier block (where the factor repeats) shares that block's storage,
    /// so a uniform stretch stores one period's blocks.
    pub fn reuse_on_demand(&self, band: &mut InverseBand, width: usize, pad: usize) {
        let (n, width) = (self.dim(), width.min(self.dim() - 1).max(self.half_band));
        (band.n, band.width, band.pad) = (n, width, pad);
        let stride = band.stride();
        band.slot.clear();
        let mut stored = 0;
        for start in (0..n).step_by(INVERSE_BLOCK) {
            let rows = start..(start + INVERSE_BLOCK).min(n);
            match self.repeats.source_block(start, width) {
                Some(source) => band.slot.extend_from_within(source..source + rows.len()),
                None => {
                    band.slot.extend((stored..stored + rows.len()).map(|s| s as u32));
                    stored += INVERSE_BLOCK;
                }
            }
        }
        if stored * stride * 8 + n * 4 >= n * stride * 8 {
            // Sharing would save nothing: row i in slot i.
            (band.slot, stored) = (Vec::new(), n);
        }
        band.rows.resize(stored * stride, 0.0);
        band.filled.clear();
        band.filled.resize(n.div_ceil(INVERSE_BLOCK), false);
        band.scratch.resize(2 * width + INVERSE_BLOCK, [0.0; INVERSE_BLOCK]);
    }

    /// Computes the rows of `band` in the block of [`INVERSE_BLOCK`] rows that holds row j, unless
    /// they are computed already. The block's unit columns are solved together over the rows from
    /// `width` before the block to 2 `width` past it only: beyond the band A⁻¹'s columns have
    /// decayed below the tolerance the width was chosen for, so the truncation changes no stored
    /// entry by more than about that tolerance of its column's peak. Each row's values depend on
    /// its block alone, not on which rows were asked for before. No allocation.
    ///
    /// Where the factor repeats with the track's period around the block, the block's rows are
    /// those of the block a whole number of periods before it, bit for bit: they are read from
    /// its storage (computed first if they are not yet), so a uniform stretch costs one period's
    /// blocks.
    pub fn fill_inverse_rows(&self, band: &mut InverseBand, j: usize) {
        let block = j / INVERSE_BLOCK;
        if band.filled.get(block).is_none_or(|&f| f) {
            return;
        }
        let start = block * INVERSE_BLOCK;
        let Some(source) = self.repeats.source_block(start, band.width) else {
            return self.solve_inverse_block(band, block);
        };
        if !band.filled[source / INVERSE_BLOCK] {
            self.solve_inverse_block(band, source / INVERSE_BLOCK);
        }
        if band.slot.is_empty() {
            let stride = band.stride();
            band.rows
                .copy_within(source * stride..(source + INVERSE_BLOCK) * stride, start * stride);
        }
        band.filled[block] = true;
    }

    /// The rows of block `block` of an on-demand band, solved (see [`Self::fill_inverse_rows`]).
    fn solve_inverse_block(&self, band: &mut InverseBand, block: usize) {
        let (n, hb, width) = (self.dim(), self.half_band, band.width);
        let w = hb + 1;
        let start = block * INVERSE_BLOCK;
        let lanes = INVERSE_BLOCK.min(n - start);
        let top = (start + INVERSE_BLOCK - 1 + width).min(n - 1);
        let bottom = start.saturating_sub(width);
        // A solved block's rows are its own: stored in consecutive slots.
        let first_slot = band.slot_of(start);
        let x = &mut band.scratch[..=top - bottom];
        x.fill([0.0; INVERSE_BLOCK]);
        // Forward: L y = e_c for the block's columns (zero above the block).
        for i in start..=top {
            let r = &self.lower[i * w..(i + 1) * w];
            let mut v = x[i - bottom];
            if i < start + lanes {
                v[i - start] = 1.0;
            }
            for m in (1..=hb.min(i - start)).rev() {
                for (vc, bc) in v.iter_mut().zip(x[i - m - bottom]) {
                    *vc -= r[m] * bc;
                }
            }
            x[i - bottom] = v;
        }
        // Backward: D Lᵀ z = y, from the truncation down to `width` before the block.
        for i in (bottom..=top).rev() {
            let r = &self.below[i * w..(i + 1) * w];
            let mut v = x[i - bottom].map(|y| y * self.inv_diag[i]);
            for m in (1..=hb.min(top - i)).rev() {
                for (vc, ac) in v.iter_mut().zip(x[i + m - bottom]) {
                    *vc -= r[m] * ac;
                }
            }
            x[i - bottom] = v;
        }
        let (stride, pad) = (2 * (width + band.pad) + 1, band.pad);
        for (c, row) in (start..start + lanes).enumerate() {
            let first = row.saturating_sub(width);
            let slot = &mut band.rows[(first_slot + c) * stride..(first_slot + c + 1) * stride];
            // The padding and the entries beyond the track's ends are zeros (a reused buffer's
            // stale values are not).
            slot.fill(0.0);
            let stored = &mut slot[first + width + pad - row..];
            for (z, solved) in stored
                .iter_mut()
                .zip(&x[first - bottom..=(row + width).min(n - 1) - bottom])
            {
                *z = solved[c];
            }
        }
        band.filled[block] = true;
    }
}

/// Whether x and y hold the same bits, entry by entry.
pub(crate) fn same_bits(x: &[f64], y: &[f64]) -> bool {
    x.len() == y.len() && x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits())
}

/// Rows of an on-demand inverse band computed together (one SIMD lane each).
pub const INVERSE_BLOCK: usize = 4;

/// The band of a symmetric inverse, |i - j| <= width, stored by full rows so that any column
/// (= row, by symmetry) is one contiguous slice; zero beyond the band.
///
/// A whole band stores each distinct row once (issue 26): in the interior of a track that repeats
/// with its period, row i + period is row i bit for bit (entry by entry relative to the
/// diagonal), so the rows the axles read are one period's, a few KB in L1, and the band's memory
/// is its ends' rows plus one period's instead of every row's.
#[derive(Clone, Debug)]
pub struct InverseBand {
    n: usize,
    width: usize,
    /// Zeros stored beyond the band on either side of each row, so that the columns of an
    /// element's DOFs (no more than `pad` apart) are read over one common range of rows.
    pad: usize,
    /// Stored rows of 2 (width + pad) + 1 entries: the row in storage slot s holds, at
    /// `s * stride + (j + width + pad - i)`, Z[i][j] of every row i stored in slot s.
    rows: Vec<f64>,
    /// The storage slot of each row, for a band whose rows repeat; empty: row i in slot i.
    slot: Vec<u32>,
    /// For a band computed on demand, whether each block of [`INVERSE_BLOCK`] rows is computed
    /// (empty for a complete band), and the block solve's workspace.
    filled: Vec<bool>,
    scratch: Vec<[f64; INVERSE_BLOCK]>,
}

impl InverseBand {
    /// Whether every row is computed (a band from [`BandLdlt::inverse_band`]).
    pub fn is_complete(&self) -> bool {
        self.filled.is_empty()
    }

    /// The band from its upper half (`upper[i * (width + 1) + d]` = Z[i][i + d]), each row shared
    /// with the row `period` before it where the two are equal bit for bit (`period` 0: none),
    /// and a row stored per row where sharing would save nothing.
    fn from_upper(n: usize, (width, pad): (usize, usize), upper: &[f64], period: usize) -> Self {
        let stride = 2 * (width + pad) + 1;
        let mut rows = Vec::new();
        let mut slot = Vec::with_capacity(n);
        let mut row = vec![0.0; stride];
        for i in 0..n {
            // Z[i][i + d]: upper[i][d] for d >= 0, and by symmetry upper[i + d][-d] for d < 0.
            row.fill(0.0);
            for d in 0..=width.min(n - 1 - i) {
                row[width + pad + d] = upper[i * (width + 1) + d];
            }
            for d in 1..=width.min(i) {
                row[width + pad - d] = upper[(i - d) * (width + 1) + d];
            }
            let earlier = (period > 0 && i >= period).then(|| slot[i - period] as usize);
            let shared = earlier.filter(|&s| same_bits(&rows[s * stride..(s + 1) * stride], &row));
            slot.push(shared.unwrap_or_else(|| {
                rows.extend_from_slice(&row);
                rows.len() / stride - 1
            }) as u32);
        }
        if rows.len() * 8 + slot.len() * 4 >= n * stride * 8 {
            // One row per row: no map needed (and the rows are already in order when none repeat).
            rows = (0..n)
                .flat_map(|i| {
                    let s = slot[i] as usize;
                    rows[s * stride..(s + 1) * stride].iter().copied()
                })
                .collect();
            slot = Vec::new();
        }
        rows.shrink_to_fit();
        Self {
            n,
            width,
            pad,
            rows,
            slot,
            filled: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// The storage slot of row i.
    #[inline(always)]
    fn slot_of(&self, i: usize) -> usize {
        if self.slot.is_empty() {
            i
        } else {
            self.slot[i] as usize
        }
    }

    /// Entries per stored row.
    fn stride(&self) -> usize {
        2 * (self.width + self.pad) + 1
    }

    /// The stored row i: Z[i][i - width - pad..=i + width + pad] (zero beyond the band).
    #[inline(always)]
    fn row(&self, i: usize) -> &[f64] {
        let (stride, s) = (self.stride(), self.slot_of(i));
        &self.rows[s * stride..(s + 1) * stride]
    }

    pub fn width(&self) -> usize {
        self.width
    }

    /// Bytes the band holds: its distinct rows and, where rows are shared, the map of slots.
    pub fn bytes(&self) -> usize {
        self.rows.len() * std::mem::size_of::<f64>() + self.slot.len() * std::mem::size_of::<u32>()
    }

    /// Bytes of every row stored apart, n (2 (width + pad) + 1) entries: what [`Self::bytes`]
    /// never exceeds, and what the solver's memory budget counts (known before the band is
    /// computed: [`Self::full_size`]).
    pub fn full_bytes(&self) -> usize {
        Self::full_size(self.n, self.width, self.pad)
    }

    /// Bytes of a band of n rows, `width` and `pad`, every row stored apart.
    pub fn full_size(n: usize, width: usize, pad: usize) -> usize {
        n.saturating_mul(2 * (width + pad) + 1)
            .saturating_mul(std::mem::size_of::<f64>())
    }

    /// Z[i][j], zero beyond the stored band.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if i.abs_diff(j) > self.width {
            0.0
        } else {
            self.row(i)[j + self.width + self.pad - i]
        }
    }

    avx_twin! {
            /// z += Σ_b c_b Z[.][j_b] for four columns j_0 <= j_1 <= j_2 <= j_3 (an element's DOFs, no
        /// more than the padding apart), in one pass over the rows any of them reaches: each row's
        /// terms added in the order b = 0..4 as four column passes would. Where a column does not
        /// reach, its stored zero adds a zero, which leaves the sum as it was (but for the sign of a
        /// zero sum).
        pub fn add_columns / add_columns_avx => add_columns_any
            ([&] self, columns: [usize; 4], c: [f64; 4], z: &mut [f64])
    }

    #[inline(always)]
    fn add_columns_any(&self, columns: [usize; 4], c: [f64; 4], z: &mut [f64]) {
        assert!(
            columns[3] - columns[0] <= self.pad,
            "columns {columns:?} farther apart than the band's padding {}",
            self.pad
        );
        let rows = columns[0].saturating_sub(self.width)..(columns[3] + self.width + 1).min(self.n);
        let slice = |j: usize| {
            let at = self.width + self.pad - j;
            &self.row(j)[rows.start + at..rows.end + at]
        };
        let (z0, z1, z2, z3) = (
            slice(columns[0]),
            slice(columns[1]),
            slice(columns[2]),
            slice(columns[3]),
        );
        for ((((zi, a), b), d), e) in z[rows.clone()].iter_mut().zip(z0).zip(z1).zip(z2).zip(z3) {
            *zi = *zi + c[0] * a + c[1] * b + c[2] * d + c[3] * e;
        }
    }

    /// Z[i][j] for |i - j| <= width + pad: read from the padded row (a zero beyond the band).
    #[inline(always)]
    pub fn near(&self, i: usize, j: usize) -> f64 {
        self.row(i)[j + self.width + self.pad - i]
    }

    /// Column j within the band: (first row index, Z[first..first + len][j]).
    #[inline(always)]
    pub fn column(&self, j: usize) -> (usize, &[f64]) {
        let first = j.saturating_sub(self.width);
        let last = (j + self.width).min(self.n - 1);
        let row = self.row(j);
        let at = self.width + self.pad - j;
        (first, &row[first + at..=last + at])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::numerics::avx::twins;

    fn sample(n: usize) -> SymBand {
        let mut a = SymBand::zeros(n);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64 * 0.1);
            for d in 1..=HALF_BAND {
                if i + d < n {
                    a.add(i, i + d, 1.0 / (1.0 + d as f64 + 0.01 * i as f64));
                }
            }
        }
        a
    }

    #[test]
    fn solve_inverts_the_product() {
        let a = sample(17);
        let x: Vec<f64> = (0..17).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut b = vec![0.0; 17];
        a.mul_add(1.0, &x, &mut b);
        BandLdlt::factor(&a).unwrap().solve_in_place(&mut b);
        for (xi, bi) in x.iter().zip(&b) {
            assert!((xi - bi).abs() < 1e-13, "{xi} vs {bi}");
        }
    }

    /// The register-carried one chain against the generic recurrence (half-bands 4 to 6, and the
    /// wide recurrence of the Timoshenko rail on three layers, 18) and, on the beam's half-band,
    /// against the generic recurrence with the third row summed as the published numbers' solve
    /// summed it (the beam's own loop, which this one chain replaced), for right-hand sides where
    /// the order of a sum shows in its rounding.
    #[test]
    fn register_carried_solves_equal_the_generic_recurrence_bit_for_bit() {
        for hb in [HALF_BAND, 4, 5, 6, TIMOSHENKO_THREE_LAYERS] {
            let n = 40;
            let mut a = SymBand::with_half_band(n, hb);
            for i in 0..n {
                a.add(i, i, 10.0 + i as f64 * 0.1);
                for d in 1..=hb.min(n - 1 - i) {
                    a.add(i, i + d, 1.0 / (1.0 + d as f64 + 0.01 * i as f64));
                }
            }
            let f = BandLdlt::factor(&a).unwrap();
            for seed in 0..8 {
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7 + seed as f64).sin()).collect();
                let mut b = vec![0.0; n];
                a.mul_add(1.0, &x, &mut b);
                let mut generic = b.clone();
                if hb == HALF_BAND {
                    beam_chain(&f, &mut generic);
                } else {
                    f.solve_any(&mut generic);
                }
                f.solve_in_place(&mut b);
                assert_eq!(b, generic, "half-band {hb}, seed {seed}");
                for (xi, bi) in x.iter().zip(&b) {
                    assert!((xi - bi).abs() < 1e-13, "half-band {hb}: {xi} vs {bi}");
                }
            }
        }
    }

    /// The beam's solve as the published numbers' solve did it: the generic recurrences, but the
    /// third row subtracts the sum of its two terms.
    fn beam_chain(f: &BandLdlt, x: &mut [f64]) {
        const W: usize = HALF_BAND + 1;
        let (n, l) = (x.len(), &f.lower);
        x[1] -= l[W + 1] * x[0];
        x[2] -= l[2 * W + 2] * x[0] + l[2 * W + 1] * x[1];
        for i in HALF_BAND..n {
            let r = &l[i * W..(i + 1) * W];
            x[i] = ((x[i] - r[3] * x[i - 3]) - r[2] * x[i - 2]) - r[1] * x[i - 1];
        }
        for i in (0..n).rev() {
            let r = &f.below[i * W..(i + 1) * W];
            let mut v = x[i] * f.inv_diag[i];
            for m in (1..=HALF_BAND.min(n - 1 - i)).rev() {
                v -= r[m] * x[i + m];
            }
            x[i] = v;
        }
    }

    #[test]
    fn four_columns_in_one_pass_add_what_four_column_passes_add() {
        let n = 30;
        let f = BandLdlt::factor(&sample(n)).unwrap();
        let whole = f.inverse_band(6, 6);
        // The same rows on demand, in the buffers of a band of another width and padding whose
        // rows were computed (their stale values must not show through the padding).
        let mut reused = f.inverse_on_demand(9, 2);
        for j in 0..n {
            f.fill_inverse_rows(&mut reused, j);
        }
        f.reuse_on_demand(&mut reused, 6, 6);
        for j in 0..n {
            f.fill_inverse_rows(&mut reused, j);
        }
        // An element's DOFs in the middle, at either end (cut columns), and with a zero coefficient.
        for ((columns, c), z) in [
            ([12, 13, 14, 15], [0.3, -1.1, 0.7, 2.0]),
            ([0, 1, 2, 3], [1.0, 0.5, -0.25, 0.125]),
            ([26, 27, 28, 29], [-0.6, 0.2, 0.9, -1.3]),
            ([10, 11, 15, 16], [0.4, 0.0, -0.8, 1.7]),
        ]
        .into_iter()
        .flat_map(|case| [(case, &whole), (case, &reused)])
        {
            let start: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
            let mut by_columns = start.clone();
            for (&j, &cb) in columns.iter().zip(&c) {
                let (first, column) = z.column(j);
                for (zi, zij) in by_columns[first..first + column.len()].iter_mut().zip(column) {
                    *zi += cb * zij;
                }
            }
            let fused = |kernel: &dyn Fn(&mut [f64])| {
                let mut fused = start.clone();
                kernel(&mut fused);
                fused
            };
            for (twin, fused) in twins!(
                fused(&|out| z.add_columns_any(columns, c, out)),
                fused(&|out| z.add_columns_avx(columns, c, out))
            ) {
                assert!(same_bits(&fused, &by_columns), "columns {columns:?}, {twin}");
            }
        }
    }

    #[test]
    fn periodic_rows_give_the_bands_own_product_bit_for_bit() {
        // Bands repeating every p rows but near the ends (and at one row inside, which breaks
        // the run: the longer side is stored), and a pair that does not repeat (all its interior
        // rows stored); stored periods of 18, 16, 21 and 23 rows (lane groups of 4 and the rests
        // of 2, none, 1, and 2 and 1), half-band 4's 192 interior rows, and the Timoshenko rail
        // on three layers' half-band (18) on a longer track, its local change reaching farther.
        for (hb, p) in [(6, 6), (3, 2), (6, 7), (5, 23), (4, 5), (TIMOSHENKO_THREE_LAYERS, 10)] {
            periodic_product_is_the_bands(hb, p);
        }
    }

    fn periodic_product_is_the_bands(hb: usize, p: usize) {
        let n = 200.max(14 * hb);
        let band = |seed: f64, local: usize, drift: f64| {
            let mut m = SymBand::with_half_band(n, hb);
            for i in 0..n {
                for d in 0..=hb.min(n - 1 - i) {
                    let end = if i < 5 || i + 9 > n || i == local {
                        0.1 * i as f64
                    } else {
                        0.0
                    };
                    m.add(
                        i,
                        i + d,
                        seed + ((i % p) as f64 + 1.3 * d as f64).sin() + end + drift * i as f64,
                    );
                }
            }
            m
        };
        let x: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).cos()).collect();
        let y: Vec<f64> = (0..n).map(|i| (0.21 * i as f64).sin()).collect();
        for (a, b, periodic) in [
            (band(2.0, 60, 0.0), band(-1.0, 60, 0.0), true),
            (band(2.0, 60, 0.0), band(-1.0, 60, 1e-3), false),
        ] {
            let pair = PeriodicPair::new(&a, &b, p);
            // A pair that does not repeat stores every interior row, as one period.
            let all_rows = (pair.start, pair.stop, pair.period) == (hb, n - hb, n - 2 * hb);
            assert_eq!(all_rows, !periodic, "half-band {hb}, period {p}");
            if periodic {
                assert!(
                    pair.start > 60 && pair.stop - pair.start > n / 2,
                    "half-band {hb}, period {p}: {}..{}",
                    pair.start,
                    pair.stop
                );
            }
            let mut want = vec![0.5; n];
            SymBand::mul_add_pair(-1.0, &a, &x, &b, &y, &mut want);
            let product = |kernel: &dyn Fn(&mut [f64])| {
                let mut got = vec![0.5; n];
                kernel(&mut got);
                got
            };
            for (twin, got) in twins!(
                product(&|out| pair.mul_add_any(-1.0, &a, &x, &b, &y, out)),
                product(&|out| pair.mul_add_avx(-1.0, &a, &x, &b, &y, out))
            ) {
                assert!(same_bits(&got, &want), "half-band {hb}, period {p}, {twin}");
            }
        }
    }

    #[test]
    fn inverse_band_matches_column_solves() {
        let n = 23;
        let a = sample(n);
        let f = BandLdlt::factor(&a).unwrap();
        let z = f.inverse_band(n, 2);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            f.solve_in_place(&mut e);
            for (i, ei) in e.iter().enumerate() {
                assert!((z.get(i, j) - ei).abs() < 1e-15, "Z[{i}][{j}]");
            }
        }
        let narrow = f.inverse_band(5, 2);
        assert_eq!(narrow.get(3, 7), z.get(3, 7));
        assert_eq!(narrow.get(9, 3), 0.0);
        let (first, col) = narrow.column(2);
        assert_eq!((first, col.len()), (0, 8));
        for (k, zk) in col.iter().enumerate() {
            assert_eq!(*zk, z.get(first + k, 2));
        }
        let (first, col) = narrow.column(n - 1);
        assert_eq!((first, col.len()), (n - 6, 6));
    }

    #[test]
    fn rows_computed_on_demand_are_the_whole_bands_rows_to_rounding() {
        // The sample's inverse decays by about 4x per DOF: at width 36 (as the inverse tolerance
        // would choose it, 1e-17 of the peak at 28 DOFs plus a margin) the truncated solves drop
        // terms below the rounding of the entries.
        let n = 123;
        let f = BandLdlt::factor(&sample(n)).unwrap();
        let (width, whole) = (36, f.inverse_band(36, 3));
        assert!(
            whole.get(60, 88).abs() < 1e-17 * whole.get(60, 60),
            "decayed within the band"
        );
        let mut band = f.inverse_on_demand(width, 3);
        assert!(!band.is_complete() && whole.is_complete());
        // Asked in an order that splits blocks, and a block twice: each row's values depend on
        // its block alone.
        for j in [40, 3, 122, 41, 0, 77].into_iter().chain(0..n) {
            f.fill_inverse_rows(&mut band, j);
        }
        let mut reused = f.inverse_on_demand(width - 5, 1);
        for j in 0..n {
            f.fill_inverse_rows(&mut reused, j);
        }
        f.reuse_on_demand(&mut reused, width, 3);
        for j in (0..n).rev() {
            f.fill_inverse_rows(&mut reused, j);
        }
        for j in 0..n {
            let ((first, want), (f1, got), (f2, again)) = (whole.column(j), band.column(j), reused.column(j));
            assert_eq!((first, want.len()), (f1, got.len()));
            assert_eq!(f2, f1);
            let peak = want.iter().fold(0.0_f64, |m, z| m.max(z.abs()));
            for (i, ((w, g), a)) in want.iter().zip(got).zip(again).enumerate() {
                assert!((w - g).abs() <= 4e-16 * peak, "Z[{}][{j}]: {g:e} vs {w:e}", first + i);
                assert_eq!(g.to_bits(), a.to_bits(), "Z[{}][{j}] depends on the order", first + i);
            }
        }
    }

    #[test]
    fn quadratic_form_matches_product() {
        let a = sample(9);
        let x: Vec<f64> = (0..9).map(|i| i as f64 - 3.0).collect();
        let mut ax = vec![0.0; 9];
        a.mul_add(1.0, &x, &mut ax);
        let direct: f64 = x.iter().zip(&ax).map(|(a, b)| a * b).sum();
        assert!((a.quadratic_form(&x) - direct).abs() < 1e-12 * direct.abs());
    }
}
