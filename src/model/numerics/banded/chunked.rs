//! The two solve recurrences as interleaved chunks (issue 26). Each recurrence is a chain of
//! dependent multiply-subtracts, one row waiting on the last, which runs at the latency of a
//! multiply and a subtraction per row, far below what the core can issue. Here the rows are split
//! into [`LANES`] chunks solved side by side, each chain independent of the others.
//!
//! A chunk needs the last H unknowns before it (its carry). Instead of waiting for them, it
//! starts `warm` rows early from a wrong carry: the error of a wrong carry is the recurrence's
//! homogeneous solution, which decays as the track's inverse does, so over twice the inverse's
//! decay width (where A⁻¹ falls below `solver.inverse_tolerance` of its peak) it falls far below
//! a rounding of the peak. From there on each row does the operations of the one chain, in its
//! order: the results are the one chain's to a rounding of the peak (a test checks it on the
//! window's and the paper's matrices; where the carry's error has fallen below half a rounding of
//! the values it reaches, they are the one chain's bit for bit).
//!
//! The factor's entries are stored a second time for the chunks, step by step, the four chunks'
//! rows side by side (`[step][m - 1][chunk]`), so that a step's four rows are computed in two SSE2
//! registers, each lane a chunk's row in the one chain's order (the same operations: the same
//! bits per lane). Four scalar chains were bound by the core's throughput (three or four
//! multiply-subtracts per row); in registers the beam's solve measured 1.5 us faster and the
//! two-layer support's (half-band 4) 2.3 us. Half-bands 5 and 6 keep the one chain: their four
//! chunks' carries (2 x 6 registers) do not fit the sixteen SSE2 registers (spilled, they measured
//! slower than the one chain), and two chunks in one register measured no faster than it.

use super::{BandLdlt, HALF_BAND};

/// Chains run side by side: four cover a multiply and a subtraction's latency per row.
const LANES: usize = 4;

/// The widest half-band whose four carries fit the registers.
const MAX_HALF_BAND: usize = 4;

/// The chunk rows of each pass and the factor's entries in the chunks' order.
#[derive(Clone, Debug)]
pub(super) struct Chunks {
    warm: usize,
    /// Rows per chunk (the last chunk takes the rest).
    rows: usize,
    /// The forward pass: at step s (0..warm + rows) chunk k reads row start(k) - warm + s, its
    /// entries L[i][i - m] at `[s][m - 1][k]` (zero in chunk 0's warm-up: it has no rows before it).
    forward: Vec<f64>,
    /// The backward pass: at step s chunk k reads row end(k) + warm - 1 - s, its entries
    /// L[i + m][i] at `[s][m - 1][k]` (zero in chunk 0's warm-up).
    backward: Vec<f64>,
    /// The backward rows' 1 / D[i] at `[s][k]`.
    inv_diag: Vec<f64>,
}

impl Chunks {
    /// The chunks of a factor of half-band 3 or 4, if each holds at least twice the warm-up
    /// (a shorter chunk would spend more on its warm-up than the interleaving saves).
    pub(super) fn new(factor: &BandLdlt, warm: usize) -> Option<Self> {
        let (n, hb) = (factor.dim(), factor.half_band);
        let rows = n.saturating_sub(hb) / LANES;
        if !(HALF_BAND..=MAX_HALF_BAND).contains(&hb) || warm == 0 || rows < 2 * warm {
            return None;
        }
        let (steps, w) = (warm + rows, hb + 1);
        let mut chunks = Self {
            warm,
            rows,
            forward: vec![0.0; steps * hb * LANES],
            backward: vec![0.0; steps * hb * LANES],
            inv_diag: vec![0.0; steps * LANES],
        };
        let (start, end) = (chunks.start(hb), chunks.end(n, hb));
        for s in 0..steps {
            for k in (0..LANES).filter(|&k| k > 0 || s >= warm) {
                let (i, j) = (start(k) + s - warm, end(k) + warm - 1 - s);
                for m in 1..=hb {
                    chunks.forward[(s * hb + m - 1) * LANES + k] = factor.lower[i * w + m];
                    chunks.backward[(s * hb + m - 1) * LANES + k] = factor.below[j * w + m];
                }
                chunks.inv_diag[s * LANES + k] = factor.inv_diag[j];
            }
        }
        Some(chunks)
    }

    /// The forward pass's first row of chunk k.
    fn start(&self, hb: usize) -> impl Fn(usize) -> usize {
        let rows = self.rows;
        move |k| hb + k * rows
    }

    /// One past the backward pass's first row of chunk k (counted down from the end).
    fn end(&self, n: usize, hb: usize) -> impl Fn(usize) -> usize {
        let rows = self.rows;
        move |k| n - hb - k * rows
    }
}

/// The last H unknowns each chunk subtracts, nearest last: `carry[H - m]` holds x[i - m] going
/// forward, x[i + m] going back, of each chunk's row i (chunks 0 and 1, then 2 and 3).
type Carry<const H: usize> = [[Pair; 2]; H];

/// One step of the four chunks: v = b - Σ_m r_m x_m, the farthest term subtracted first and the
/// nearest last, as the one chain does; the carry moves on by one row.
#[inline(always)]
fn step<const H: usize>(b: [f64; LANES], entries: &[f64], carry: &mut Carry<H>) -> [f64; LANES] {
    let entries = &entries[..H * LANES];
    let mut v = [Pair::new(b[0], b[1]), Pair::new(b[2], b[3])];
    for m in (1..=H).rev() {
        let e = &entries[(m - 1) * LANES..m * LANES];
        for (p, vp) in v.iter_mut().enumerate() {
            *vp = vp.minus_product(Pair::new(e[2 * p], e[2 * p + 1]), carry[H - m][p]);
        }
    }
    // Built whole, not shifted in place (copy_within calls memmove): the carry stays in registers.
    *carry = std::array::from_fn(|j| if j + 1 < H { carry[j + 1] } else { v });
    let ([v0, v1], [v2, v3]) = (v[0].lanes(), v[1].lanes());
    [v0, v1, v2, v3]
}

/// Two chunks' values in one SSE2 register, each lane rounded as the scalar operation would be
/// (no fused multiply-add). SSE2 is part of every x86_64 target: no code depends on the CPU, and
/// the intrinsics (no pointers) are sound to call (their `unsafe` is only their target feature's).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Pair(std::arch::x86_64::__m128d);

#[cfg(target_arch = "x86_64")]
impl Pair {
    #[inline(always)]
    fn new(lo: f64, hi: f64) -> Self {
        // SAFETY: SSE2 is in x86_64's baseline; no memory is read.
        Self(unsafe { std::arch::x86_64::_mm_set_pd(hi, lo) })
    }

    /// self - a b, lane by lane.
    #[inline(always)]
    fn minus_product(self, a: Self, b: Self) -> Self {
        use std::arch::x86_64::{_mm_mul_pd, _mm_sub_pd};
        // SAFETY: as in new.
        Self(unsafe { _mm_sub_pd(self.0, _mm_mul_pd(a.0, b.0)) })
    }

    #[inline(always)]
    fn lanes(self) -> [f64; 2] {
        use std::arch::x86_64::{_mm_cvtsd_f64, _mm_unpackhi_pd};
        // SAFETY: as in new.
        unsafe { [_mm_cvtsd_f64(self.0), _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0))] }
    }
}

/// Elsewhere the same operations on two scalars.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy)]
struct Pair([f64; 2]);

#[cfg(not(target_arch = "x86_64"))]
impl Pair {
    fn new(lo: f64, hi: f64) -> Self {
        Self([lo, hi])
    }

    fn minus_product(self, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|l| self.0[l] - a.0[l] * b.0[l]))
    }

    fn lanes(self) -> [f64; 2] {
        self.0
    }
}

/// The last chunk's carry as the one chain's.
fn last_lane<const H: usize>(carry: &Carry<H>) -> [f64; H] {
    std::array::from_fn(|j| carry[j][1].lanes()[1])
}

/// The same carry for every chunk.
fn carry_of<const H: usize>(values: [f64; H]) -> Carry<H> {
    values.map(|v| [Pair::new(v, v); 2])
}

/// Chunk 0's carry set to `values` (the others' kept).
fn set_first_lane<const H: usize>(carry: &mut Carry<H>, values: [f64; H]) {
    for (c, v) in carry.iter_mut().zip(values) {
        c[0] = Pair::new(v, c[0].lanes()[1]);
    }
}

impl BandLdlt {
    /// [`Self::solve_carried`] (half-bands 3 and 4) by interleaved chunks: the
    /// same results to a rounding of the peak.
    pub(super) fn solve_chunked<const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        self.forward_chunked::<H>(chunks, x);
        self.backward_chunked::<H>(chunks, x);
    }

    fn forward_chunked<const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let l = &self.lower;
        let (warm, rows, start) = (chunks.warm, chunks.rows, chunks.start(H));
        self.forward_head::<H>(x);
        let head: [f64; H] = x[..H].try_into().expect("H unknowns");
        let mut carry = carry_of(head);
        let entries = chunks.forward.chunks_exact(H * LANES);
        for (s, r) in entries.clone().take(warm).enumerate() {
            let b = std::array::from_fn(|k| if k == 0 { 0.0 } else { x[start(k) - warm + s] });
            step::<H>(b, r, &mut carry);
        }
        // Chunk 0 starts from the head itself.
        set_first_lane(&mut carry, head);
        for (t, r) in entries.skip(warm).enumerate() {
            let b = std::array::from_fn(|k| x[start(k) + t]);
            let v = step::<H>(b, r, &mut carry);
            for (k, vk) in v.into_iter().enumerate() {
                x[start(k) + t] = vk;
            }
        }
        let mut before = last_lane(&carry);
        for i in start(LANES - 1) + rows..n {
            let r = &l[i * w..(i + 1) * w];
            let mut v = x[i];
            for m in (1..=H).rev() {
                v -= r[m] * before[H - m];
            }
            x[i] = v;
            before = std::array::from_fn(|j| if j + 1 < H { before[j + 1] } else { v });
        }
    }

    fn backward_chunked<const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let (b, inv) = (&self.below, &self.inv_diag);
        let (warm, rows, end) = (chunks.warm, chunks.rows, chunks.end(n, H));
        self.backward_head::<H>(x);
        let head: [f64; H] = std::array::from_fn(|j| x[n - 1 - j]);
        let mut carry = carry_of(head);
        let entries = chunks
            .backward
            .chunks_exact(H * LANES)
            .zip(chunks.inv_diag.chunks_exact(LANES));
        for (s, (r, d)) in entries.clone().take(warm).enumerate() {
            let y = std::array::from_fn(|k| if k == 0 { 0.0 } else { x[end(k) + warm - 1 - s] * d[k] });
            step::<H>(y, r, &mut carry);
        }
        set_first_lane(&mut carry, head);
        for (t, (r, d)) in entries.skip(warm).enumerate() {
            let y = std::array::from_fn(|k| x[end(k) - 1 - t] * d[k]);
            let v = step::<H>(y, r, &mut carry);
            for (k, vk) in v.into_iter().enumerate() {
                x[end(k) - 1 - t] = vk;
            }
        }
        let mut after = last_lane(&carry);
        for i in (0..end(LANES - 1) - rows).rev() {
            let r = &b[i * w..(i + 1) * w];
            let mut v = x[i] * inv[i];
            for m in (1..=H).rev() {
                v -= r[m] * after[H - m];
            }
            x[i] = v;
            after = std::array::from_fn(|j| if j + 1 < H { after[j + 1] } else { v });
        }
    }
}
