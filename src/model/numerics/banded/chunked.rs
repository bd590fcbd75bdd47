//! The beam's two solve recurrences as interleaved chunks (issue 26). Each recurrence is a chain
//! of dependent multiply-subtracts, one row waiting on the last, which runs at the latency of a
//! multiply and a subtraction per row, far below what the core can issue. Here the rows are split
//! into [`LANES`] chunks solved side by side, each chain independent of the others.
//!
//! A chunk needs the last three unknowns before it (its carry). Instead of waiting for them, it
//! starts `warm` rows early from a zero carry: the error of a wrong carry is the recurrence's
//! homogeneous solution, which decays as the track's inverse does, so over twice the inverse's
//! decay width (where A⁻¹ falls below `solver.inverse_tolerance` of its peak) it falls far below
//! a rounding of the peak. From there on each row does the operations of the one chain, in its
//! order: the results are the one chain's to a rounding of the peak (a test checks it on the
//! window's and the paper's matrices; where the carry's error has fallen below half a rounding of
//! the values it reaches, they are the one chain's bit for bit).

use super::{BandLdlt, HALF_BAND};

/// Chains run side by side: four cover a multiply and a subtraction's latency per row, and their
/// carries (three unknowns each) stay in registers.
const LANES: usize = 4;

const W: usize = HALF_BAND + 1;

/// The chunk rows of each pass, for a factor of n rows and a warm-up of `warm` rows.
#[derive(Clone, Copy, Debug)]
pub(super) struct Chunks {
    warm: usize,
    /// Rows per chunk (the last chunk takes the rest).
    rows: usize,
}

impl Chunks {
    /// The chunks of a beam factor of n rows, if each holds at least twice the warm-up (a shorter
    /// chunk would spend more on its warm-up than the interleaving saves).
    pub(super) fn new(n: usize, warm: usize) -> Option<Self> {
        let rows = n.saturating_sub(HALF_BAND) / LANES;
        (warm > 0 && rows >= 2 * warm).then_some(Self { warm, rows })
    }
}

/// The three unknowns a row subtracts, farthest first: (x[i-3], x[i-2], x[i-1]) going forward,
/// (x[i+3], x[i+2], x[i+1]) going back.
type Carry = (f64, f64, f64);

/// A forward row of [`BandLdlt::solve_beam`]: (b_i - r3 x3 - r2 x2) - r1 x1.
#[inline(always)]
fn forward(b: f64, r: &[f64], (x3, x2, x1): Carry) -> f64 {
    (b - r[3] * x3 - r[2] * x2) - r[1] * x1
}

/// A backward row of [`BandLdlt::solve_beam`]: (y_i d_i - r3 y3 - r2 y2) - r1 y1.
#[inline(always)]
fn backward(y: f64, d: f64, r: &[f64], (y3, y2, y1): Carry) -> f64 {
    (y * d - r[3] * y3 - r[2] * y2) - r[1] * y1
}

impl BandLdlt {
    /// [`Self::solve_beam`] by interleaved chunks: the same results.
    pub(super) fn solve_beam_chunked(&self, chunks: Chunks, x: &mut [f64]) {
        let n = self.dim();
        let (l, b, inv) = (&self.lower, &self.below, &self.inv_diag);
        let Chunks { warm, rows } = chunks;
        // Forward: chunk k holds rows start(k)..start(k + 1), after the first three rows.
        let start = |k: usize| HALF_BAND + k * rows;
        x[1] -= l[W + 1] * x[0];
        x[2] -= l[2 * W + 2] * x[0] + l[2 * W + 1] * x[1];
        let mut carry = [(x[0], x[1], x[2]); LANES];
        for t in 0..warm {
            for (k, c) in carry.iter_mut().enumerate().skip(1) {
                let i = start(k) - warm + t;
                let v = forward(x[i], &l[i * W..], *c);
                *c = (c.1, c.2, v);
            }
        }
        for t in 0..rows {
            for (k, c) in carry.iter_mut().enumerate() {
                let i = start(k) + t;
                let v = forward(x[i], &l[i * W..], *c);
                x[i] = v;
                *c = (c.1, c.2, v);
            }
        }
        let mut c = carry[LANES - 1];
        for i in start(LANES)..n {
            let v = forward(x[i], &l[i * W..], c);
            x[i] = v;
            c = (c.1, c.2, v);
        }
        // Backward: the last three rows, then chunk k holds rows end(k + 1)..end(k), counted down
        // from the end; the chunk of the first rows takes the rest.
        let last = n - 1;
        x[last] *= inv[last];
        x[last - 1] = x[last - 1] * inv[last - 1] - b[(last - 1) * W + 1] * x[last];
        x[last - 2] =
            x[last - 2] * inv[last - 2] - b[(last - 2) * W + 2] * x[last] - b[(last - 2) * W + 1] * x[last - 1];
        let end = |k: usize| n - HALF_BAND - k * rows;
        let mut carry = [(x[last], x[last - 1], x[last - 2]); LANES];
        for t in 0..warm {
            for (k, c) in carry.iter_mut().enumerate().skip(1) {
                let i = end(k) + warm - 1 - t;
                let v = backward(x[i], inv[i], &b[i * W..], *c);
                *c = (c.1, c.2, v);
            }
        }
        for t in 0..rows {
            for (k, c) in carry.iter_mut().enumerate() {
                let i = end(k) - 1 - t;
                let v = backward(x[i], inv[i], &b[i * W..], *c);
                x[i] = v;
                *c = (c.1, c.2, v);
            }
        }
        let mut c = carry[LANES - 1];
        for i in (0..end(LANES)).rev() {
            let v = backward(x[i], inv[i], &b[i * W..], c);
            x[i] = v;
            c = (c.1, c.2, v);
        }
    }
}
