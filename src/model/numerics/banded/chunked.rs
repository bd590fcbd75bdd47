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
//! rows side by side (`[step][m - 1][chunk]`), so that a step's four rows are computed in vector
//! registers, each lane a chunk's row in the one chain's order (the same operations: the same bits
//! per lane): two SSE2 registers ([`Pairs`]), or one AVX register ([`Quad`]) in the solve's AVX
//! twin, chosen by the CPU (see [`crate::model::numerics::avx`]; both give the same bits, so the
//! chunking does not depend on the CPU). Four scalar chains were bound by the core's throughput
//! (three or four multiply-subtracts per row); in registers the beam's solve measured 1.5 us
//! faster and the two-layer support's (half-band 4) 2.3 us.
//!
//! The rows are taken in blocks of H steps ([`ring_step`]): each step writes its row over the
//! carry's oldest slot instead of shifting the carry, with the slots named by constants in each
//! of the block's H written-out steps ([`unrolled`]). Shifted, half-band 6's carry went through
//! memory at every step, and four chunks measured slower than the one chain (36.9 against 35.3 us
//! a step on three layers); in blocks they are faster on every half-band (the three layers' solve
//! alone 7-8 us against 10; the beam's 1.9 against 3.0), and half-bands 5 and 6 take chunks too.
//! Two SSE2 registers at half-band 6 spill (a CPU without AVX runs the same chunks, slower).

use super::{same_bits, BandLdlt, HALF_BAND};

/// Chains run side by side: four cover a multiply and a subtraction's latency per row.
const LANES: usize = 4;

/// The widest half-band whose four carries fit the AVX registers (and [`unrolled`] writes out).
const MAX_HALF_BAND: usize = 6;

/// The chunk rows of each pass and the factor's entries in the chunks' order.
#[derive(Clone, Debug)]
pub(super) struct Chunks {
    warm: usize,
    /// Rows per chunk (the last chunk takes the rest).
    rows: usize,
    /// The forward pass: at step s (0..warm + rows) chunk k reads row start(k) - warm + s, its
    /// entries L[i][i - m] at `[m - 1][k]` of step s (zero in chunk 0's warm-up: it has no rows
    /// before it).
    forward: Steps,
    /// The backward pass: at step s chunk k reads row end(k) + warm - 1 - s, its entries
    /// L[i + m][i] at `[m - 1][k]` of step s (zero in chunk 0's warm-up), then its 1 / D[i] at
    /// `[H][k]`.
    backward: Steps,
}

/// One pass's entries, `unit` a step, each step stored once: a step whose entries are those of
/// the step one factor period before it, bit for bit (where the four chunks' rows all lie where
/// the factor repeats), reads that step's. A window's chunks then hold their ends' steps and one
/// period's, a few KB, instead of a copy of the factor (about 300 KB on three layers).
#[derive(Clone, Debug)]
struct Steps {
    unit: usize,
    values: Vec<f64>,
    /// Where step s's entries start in `values`.
    at: Vec<usize>,
}

impl Steps {
    /// The steps of `all` (`unit` entries each), sharing those that repeat with `period` steps.
    fn new(all: &[f64], unit: usize, period: usize) -> Self {
        let steps = all.len() / unit;
        let step = |s: usize| &all[s * unit..(s + 1) * unit];
        let (mut values, mut at) = (Vec::new(), Vec::with_capacity(steps));
        for s in 0..steps {
            if period > 0 && s >= period && same_bits(step(s), step(s - period)) {
                at.push(at[s - period]);
            } else {
                at.push(values.len());
                values.extend_from_slice(step(s));
            }
        }
        Self { unit, values, at }
    }

    #[inline(always)]
    fn step(&self, s: usize) -> &[f64] {
        let at = self.at[s];
        &self.values[at..at + self.unit]
    }
}

impl Chunks {
    /// The chunks of a factor of half-band 3 to 6, if each holds at least its warm-up: the four
    /// chunks then take at most twice a chunk's rows in steps, half the one chain's (the paper's
    /// 200-element section: 99 rows a chunk; a window: hundreds).
    pub(super) fn new(factor: &BandLdlt, warm: usize) -> Option<Self> {
        let (n, hb) = (factor.dim(), factor.half_band);
        let rows = n.saturating_sub(hb) / LANES;
        if !(HALF_BAND..=MAX_HALF_BAND).contains(&hb) || warm == 0 || rows < warm {
            return None;
        }
        let (steps, w) = (warm + rows, hb + 1);
        let (start, end) = (move |k: usize| hb + k * rows, move |k: usize| n - hb - k * rows);
        let (f_unit, b_unit) = (hb * LANES, (hb + 1) * LANES);
        let mut forward = vec![0.0; steps * f_unit];
        let mut backward = vec![0.0; steps * b_unit];
        for s in 0..steps {
            for k in (0..LANES).filter(|&k| k > 0 || s >= warm) {
                let (i, j) = (start(k) + s - warm, end(k) + warm - 1 - s);
                for m in 1..=hb {
                    forward[s * f_unit + (m - 1) * LANES + k] = factor.lower[i * w + m];
                    backward[s * b_unit + (m - 1) * LANES + k] = factor.below[j * w + m];
                }
                backward[s * b_unit + hb * LANES + k] = factor.inv_diag[j];
            }
        }
        let period = factor.repeats.period();
        Some(Self {
            warm,
            rows,
            forward: Steps::new(&forward, f_unit, period),
            backward: Steps::new(&backward, b_unit, period),
        })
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

/// The four chunks' values of one row in registers: two SSE2 registers ([`Pairs`]), or one AVX
/// register ([`Quad`], in the solve's AVX twin). Each lane rounds as the scalar operation would
/// (no fused multiply-add), so both give the same bits.
trait Lanes: Copy {
    fn new(values: [f64; LANES]) -> Self;
    /// Four entries side by side.
    fn load(entries: &[f64]) -> Self;
    /// self - a b, lane by lane.
    fn minus_product(self, a: Self, b: Self) -> Self;
    fn lanes(self) -> [f64; LANES];
}

/// The last H unknowns each chunk subtracts, nearest last: `carry[H - m]` holds x[i - m] going
/// forward, x[i + m] going back, of each chunk's row i.
type Carry<V, const H: usize> = [V; H];

/// One step of the four chunks: v = b - Σ_m r_m x_m, the farthest term subtracted first and the
/// nearest last, as the one chain does; the carry moves on by one row (step 0 of a block, its
/// carry then rotated back to the order it started in).
#[inline(always)]
fn step<V: Lanes, const H: usize>(b: [f64; LANES], entries: &[f64], carry: &mut Carry<V, H>) -> [f64; LANES] {
    let v = ring_step::<V, H>(0, b, entries, carry);
    // Built whole, not shifted in place (copy_within calls memmove): the carry stays in registers.
    *carry = std::array::from_fn(|j| carry[(j + 1) % H]);
    v
}

/// Step `s` of a block of H steps that leaves the carry where it is and writes each new row over
/// the oldest (x[i - m] in slot (H - m + s) mod H): after the block the slots are in `step`'s
/// order again (`carry[H - m]` holding x[i - m]).
#[inline(always)]
fn ring_step<V: Lanes, const H: usize>(
    s: usize,
    b: [f64; LANES],
    entries: &[f64],
    carry: &mut Carry<V, H>,
) -> [f64; LANES] {
    let entries = &entries[..H * LANES];
    let mut v = V::new(b);
    for m in (1..=H).rev() {
        v = v.minus_product(V::load(&entries[(m - 1) * LANES..m * LANES]), carry[(H - m + s) % H]);
    }
    carry[s] = v;
    v.lanes()
}

/// `$body` written out for `$s` = 0, 1, ..., `$h` - 1 (`$h` <= 6 known at compile time), so that
/// each copy's step is a constant: a loop over s (or a closure) is not unrolled at half-band 6,
/// and its carry then goes through memory.
macro_rules! unrolled {
    ($h:expr, |$s:ident| $body:block) => {{
        {
            let $s = 0;
            $body
        }
        {
            let $s = 1;
            $body
        }
        {
            let $s = 2;
            $body
        }
        if $h > 3 {
            let $s = 3;
            $body
        }
        if $h > 4 {
            let $s = 4;
            $body
        }
        if $h > 5 {
            let $s = 5;
            $body
        }
    }};
}

/// The four chunks in one AVX register, for the solve's AVX twin. Its methods (and the helpers
/// that take lanes, all `#[inline(always)]`) are inlined into that twin only, which is compiled
/// with AVX and called where the CPU has it: that is what makes the intrinsics sound to call.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Quad(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
impl Lanes for Quad {
    #[inline(always)]
    fn new(v: [f64; LANES]) -> Self {
        // SAFETY: called only within the AVX twin (see the type); no memory is read.
        Self(unsafe { std::arch::x86_64::_mm256_set_pd(v[3], v[2], v[1], v[0]) })
    }

    #[inline(always)]
    fn load(entries: &[f64]) -> Self {
        let entries = &entries[..LANES];
        // SAFETY: as in new; the four entries are in bounds.
        Self(unsafe { std::arch::x86_64::_mm256_loadu_pd(entries.as_ptr()) })
    }

    #[inline(always)]
    fn minus_product(self, a: Self, b: Self) -> Self {
        use std::arch::x86_64::{_mm256_mul_pd, _mm256_sub_pd};
        // SAFETY: as in new.
        Self(unsafe { _mm256_sub_pd(self.0, _mm256_mul_pd(a.0, b.0)) })
    }

    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        let mut v = [0.0; LANES];
        // SAFETY: as in new; the four lanes are stored to an array of four.
        unsafe { std::arch::x86_64::_mm256_storeu_pd(v.as_mut_ptr(), self.0) };
        v
    }
}

/// Chunks 0 and 1, then 2 and 3, in two SSE2 registers.
#[derive(Clone, Copy)]
struct Pairs([Pair; 2]);

impl Lanes for Pairs {
    #[inline(always)]
    fn new(v: [f64; LANES]) -> Self {
        Self([Pair::new(v[0], v[1]), Pair::new(v[2], v[3])])
    }

    #[inline(always)]
    fn load(e: &[f64]) -> Self {
        Self::new([e[0], e[1], e[2], e[3]])
    }

    #[inline(always)]
    fn minus_product(self, a: Self, b: Self) -> Self {
        Self(std::array::from_fn(|p| self.0[p].minus_product(a.0[p], b.0[p])))
    }

    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        let ([v0, v1], [v2, v3]) = (self.0[0].lanes(), self.0[1].lanes());
        [v0, v1, v2, v3]
    }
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
#[inline(always)]
fn last_lane<V: Lanes, const H: usize>(carry: &Carry<V, H>) -> [f64; H] {
    std::array::from_fn(|j| carry[j].lanes()[LANES - 1])
}

/// The same carry for every chunk.
#[inline(always)]
fn carry_of<V: Lanes, const H: usize>(values: [f64; H]) -> Carry<V, H> {
    values.map(|v| V::new([v; LANES]))
}

/// Chunk 0's carry set to `values` (the others' kept).
#[inline(always)]
fn set_first_lane<V: Lanes, const H: usize>(carry: &mut Carry<V, H>, values: [f64; H]) {
    for (c, v) in carry.iter_mut().zip(values) {
        let mut lanes = c.lanes();
        lanes[0] = v;
        *c = V::new(lanes);
    }
}

impl BandLdlt {
    /// [`Self::solve_carried`] (half-bands 3 and 4) by interleaved chunks: the
    /// same results to a rounding of the peak.
    pub(super) fn solve_chunked<const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if crate::model::numerics::avx::present() {
            // SAFETY: the CPU has AVX, the only feature the twin is compiled with.
            return unsafe { self.solve_chunked_avx::<H>(chunks, x) };
        }
        self.solve_chunked_in::<Pairs, H>(chunks, x);
    }

    /// The AVX twin: the four chunks in one register (the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn solve_chunked_avx<const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        self.solve_chunked_in::<Quad, H>(chunks, x);
    }

    #[inline(always)]
    fn solve_chunked_in<V: Lanes, const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        self.forward_chunked::<V, H>(chunks, x);
        self.backward_chunked::<V, H>(chunks, x);
    }

    #[inline(always)]
    fn forward_chunked<V: Lanes, const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let l = &self.lower;
        let (warm, rows, start) = (chunks.warm, chunks.rows, chunks.start(H));
        self.forward_head::<H>(x);
        let head: [f64; H] = x[..H].try_into().expect("H unknowns");
        let mut carry: Carry<V, H> = carry_of(head);
        for s in 0..warm {
            let r = chunks.forward.step(s);
            let b = std::array::from_fn(|k| if k == 0 { 0.0 } else { x[start(k) - warm + s] });
            step::<V, H>(b, r, &mut carry);
        }
        // Chunk 0 starts from the head itself.
        set_first_lane(&mut carry, head);
        let blocks = rows / H;
        let starts: [usize; LANES] = std::array::from_fn(&start);
        for block in 0..blocks {
            unrolled!(H, |s| {
                let t = block * H + s;
                let r = chunks.forward.step(warm + t);
                let b = std::array::from_fn(|k| x[starts[k] + t]);
                let v = ring_step::<V, H>(s, b, r, &mut carry);
                for (k, vk) in v.into_iter().enumerate() {
                    x[starts[k] + t] = vk;
                }
            });
        }
        for t in blocks * H..rows {
            let r = chunks.forward.step(warm + t);
            let b = std::array::from_fn(|k| x[start(k) + t]);
            let v = step::<V, H>(b, r, &mut carry);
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

    #[inline(always)]
    fn backward_chunked<V: Lanes, const H: usize>(&self, chunks: &Chunks, x: &mut [f64]) {
        let (n, w) = (self.dim(), H + 1);
        let (b, inv) = (&self.below, &self.inv_diag);
        let (warm, rows, end) = (chunks.warm, chunks.rows, chunks.end(n, H));
        self.backward_head::<H>(x);
        let head: [f64; H] = std::array::from_fn(|j| x[n - 1 - j]);
        let mut carry: Carry<V, H> = carry_of(head);
        for s in 0..warm {
            let (r, d) = chunks.backward.step(s).split_at(H * LANES);
            let y = std::array::from_fn(|k| if k == 0 { 0.0 } else { x[end(k) + warm - 1 - s] * d[k] });
            step::<V, H>(y, r, &mut carry);
        }
        set_first_lane(&mut carry, head);
        let blocks = rows / H;
        let ends: [usize; LANES] = std::array::from_fn(&end);
        for block in 0..blocks {
            unrolled!(H, |s| {
                let t = block * H + s;
                let (r, d) = chunks.backward.step(warm + t).split_at(H * LANES);
                let y = std::array::from_fn(|k| x[ends[k] - 1 - t] * d[k]);
                let v = ring_step::<V, H>(s, y, r, &mut carry);
                for (k, vk) in v.into_iter().enumerate() {
                    x[ends[k] - 1 - t] = vk;
                }
            });
        }
        for t in blocks * H..rows {
            let (r, d) = chunks.backward.step(warm + t).split_at(H * LANES);
            let y = std::array::from_fn(|k| x[end(k) - 1 - t] * d[k]);
            let v = step::<V, H>(y, r, &mut carry);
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

#[cfg(test)]
mod tests {
    use super::super::SymBand;
    use super::*;
    use crate::model::numerics::avx::twins;
    use crate::model::numerics::banded::same_bits;

    /// A periodic factor's chunks store each step once: the steps that repeat with the factor's
    /// period read the earlier step's entries, and the solve is that of the chunks that store
    /// every step, bit for bit; the stored entries shrink to a few periods' (a band of half-band
    /// 4 repeating every 5 rows, but near its ends).
    #[test]
    fn the_chunks_store_a_repeating_step_once() {
        let (n, hb, p) = (1203, 4, 5);
        let mut a = SymBand::with_half_band(n, hb);
        for i in 0..n {
            let end = if i < 7 || i + 7 > n { 0.3 } else { 0.0 };
            a.add(i, i, 30.0 + ((i % p) as f64).sin() + end);
            for d in 1..=hb.min(n - 1 - i) {
                a.add(i, i + d, 1.0 / (2.0 + d as f64 + ((i % p) as f64).cos()));
            }
        }
        let shared = BandLdlt::factor_periodic(&a, p).unwrap().interleaved(60);
        let every = BandLdlt::factor(&a).unwrap().interleaved(60);
        let (s, e) = (shared.chunks.as_ref().unwrap(), every.chunks.as_ref().unwrap());
        let stored = |c: &Chunks| c.forward.values.len() + c.backward.values.len();
        assert_eq!(stored(e), (s.warm + s.rows) * (2 * hb + 1) * LANES);
        assert!(
            stored(s) * 4 < stored(e),
            "{} of {} entries stored",
            stored(s),
            stored(e)
        );
        let b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
        let (mut x, mut y) = (b.clone(), b);
        shared.solve_in_place(&mut x);
        every.solve_in_place(&mut y);
        assert!(same_bits(&x, &y));
    }

    /// The chunked solve in two SSE2 registers and in one AVX register give the same bits, on
    /// half-bands 3 to 6, with chunks of whole blocks of H steps (255 rows at 3, 612 at 6) and
    /// with steps after the last whole block (199 at 4, 248 at 5 and 6), for a right-hand side
    /// that fills the rows; and the one chain's values to a few roundings of the peak.
    #[test]
    fn the_chunks_twins_solve_to_the_same_bits() {
        for (hb, n) in [(3, 1024), (4, 803), (5, 997), (6, 2456), (6, 1001)] {
            let mut a = SymBand::with_half_band(n, hb);
            for i in 0..n {
                a.add(i, i, 40.0 + (0.3 * i as f64).sin());
                for d in 1..=hb.min(n - 1 - i) {
                    a.add(i, i + d, 1.0 / (2.0 + d as f64 + (0.7 * (i % 5) as f64).cos()));
                }
            }
            let factor = BandLdlt::factor(&a).unwrap().interleaved(40);
            let chunks = factor.chunks.as_ref().expect("chunked");
            let b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 1e-3 * i as f64).collect();
            let solved = |kernel: &dyn Fn(&mut [f64])| {
                let mut x = b.clone();
                kernel(&mut x);
                x
            };
            let results = twins!(
                solved(&|x| match hb {
                    3 => factor.solve_chunked_in::<Pairs, 3>(chunks, x),
                    4 => factor.solve_chunked_in::<Pairs, 4>(chunks, x),
                    5 => factor.solve_chunked_in::<Pairs, 5>(chunks, x),
                    _ => factor.solve_chunked_in::<Pairs, 6>(chunks, x),
                }),
                solved(&|x| match hb {
                    3 => factor.solve_chunked_avx::<3>(chunks, x),
                    4 => factor.solve_chunked_avx::<4>(chunks, x),
                    5 => factor.solve_chunked_avx::<5>(chunks, x),
                    _ => factor.solve_chunked_avx::<6>(chunks, x),
                })
            );
            let chain = solved(&|x| BandLdlt::factor(&a).unwrap().solve_in_place(x));
            let peak = chain.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (twin, x) in &results {
                assert!(same_bits(x, &results[0].1), "half-band {hb}, {n} rows: {twin}");
                let worst = x.iter().zip(&chain).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                assert!(
                    worst <= 4.0 * f64::EPSILON * peak,
                    "half-band {hb}, {n} rows, {twin}: {worst:e}"
                );
            }
        }
    }
}
