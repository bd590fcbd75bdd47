//! A factor computed once per period of the track (issue 26). The window's step matrix repeats
//! with the track's period in its interior, and an LDLᵀ row depends only on the matrix's row and
//! the factor's previous half-band rows. So once the factor's last half-band rows equal, bit for
//! bit, those one period earlier, every following row is the row one period earlier for as long
//! as the matrix's rows repeat: it is copied instead of computed. The test is exact (the bits of
//! the matrix's rows and of the factor's rows), so the factor is the one of the row-by-row
//! recurrence bit for bit; where the matrix does not repeat (a route's data under the window, the
//! ends, a void), the rows are computed, and copying resumes once the factor has settled again.
//!
//! The same argument gives the on-demand rows of A⁻¹: a block's rows are computed from the factor's
//! rows within the band's width of it, so a block whose neighbourhood lies where the factor
//! repeats has the rows of the block a whole number of periods before it, bit for bit.

use super::{same_bits, BandLdlt, NotPositiveDefinite, SymBand, INVERSE_BLOCK};

/// Where a factor repeats: `period` rows, and the row ranges [lo, hi) within which row i equals
/// row i + period (its L entries and its pivot, bit for bit) whenever both lie in the range.
#[derive(Clone, Debug, Default)]
pub(super) struct Repeats {
    period: usize,
    runs: Vec<(usize, usize)>,
}

impl Repeats {
    /// The period the rows were compared over (0: none).
    pub(super) fn period(&self) -> usize {
        self.period
    }

    /// The start of an earlier block with the rows of the block at `start`, for a band of
    /// `width`: a whole number of periods (and of blocks) before it, the factor's rows from
    /// `width` before it to `width` past `start`'s block repeating between the two.
    pub(super) fn source_block(&self, start: usize, width: usize) -> Option<usize> {
        if self.period == 0 {
            return None;
        }
        let shift = lcm(self.period, INVERSE_BLOCK);
        let &(lo, _) = self
            .runs
            .iter()
            .find(|&&(lo, hi)| lo + width <= start && start + INVERSE_BLOCK + width <= hi)?;
        let earliest = lo + width;
        let source = start - (start - earliest) / shift * shift;
        (source < start).then_some(source)
    }
}

fn lcm(a: usize, b: usize) -> usize {
    let gcd = |mut a: usize, mut b: usize| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    a / gcd(a, b) * b
}

/// The factor's rows (L's lower band and the pivots D), computed row by row.
pub(super) struct Rows {
    pub lower: Vec<f64>,
    pub diag: Vec<f64>,
    pub repeats: Repeats,
}

/// A = L D Lᵀ row by row, each row copied from the row `period` before it where the matrix's row
/// and the factor's previous half-band rows repeat (`period` 0: every row computed). Row i's L
/// entries and pivot are the operations of the column-by-column recurrence, in its order.
pub(super) fn factor_rows(a: &SymBand, period: usize) -> Result<Rows, NotPositiveDefinite> {
    let (n, hb) = (a.dim(), a.half_band());
    let w = hb + 1;
    let mut lower = vec![0.0; n * w];
    let mut diag = vec![0.0; n];
    let mut runs = Vec::new();
    // Rows of A's upper band equal to the row a period before, bit for bit, ending at row i - 1.
    let mut equal_rows = 0;
    let mut i = 0;
    while i < n {
        let settled = period > 0
            && i >= period + hb
            && equal_rows >= hb
            && upper_row_repeats(a, i, period)
            && factor_settled(&lower, &diag, w, i, period);
        if settled {
            // Rows i.. repeat A's as far as its rows do: the factor's rows too, by induction.
            let upper = &a.upper;
            let end = i + first_difference(&upper[i * w..], &upper[(i - period) * w..]) / w;
            replicate(&mut lower, w, i - period, i, end);
            replicate(&mut diag, 1, i - period, i, end);
            runs.push((i - period - hb, end));
            i = end;
            continue;
        }
        equal_rows = if period > 0 && i >= period && upper_row_repeats(a, i, period) {
            equal_rows + 1
        } else {
            0
        };
        factor_row(a, &mut lower, &diag, i);
        let mut d = a.get(i, i);
        for m in 1..=hb.min(i) {
            d -= lower[i * w + m] * lower[i * w + m] * diag[i - m];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite { row: i, pivot: d });
        }
        diag[i] = d;
        i += 1;
    }
    Ok(Rows {
        lower,
        diag,
        repeats: Repeats { period, runs },
    })
}

/// Row i of L: L[i][j] = (A[i][j] - sum_k L[i][k] L[j][k] D[k]) / D[j], k < j within the band of i.
fn factor_row(a: &SymBand, lower: &mut [f64], diag: &[f64], i: usize) {
    let hb = a.half_band();
    let w = hb + 1;
    for j in i.saturating_sub(hb)..i {
        let mut s = a.get(i, j);
        for k in i.saturating_sub(hb)..j {
            s -= lower[i * w + i - k] * lower[j * w + j - k] * diag[k];
        }
        lower[i * w + i - j] = s / diag[j];
    }
}

/// Rows [from, end) of a table of `w` entries per row made the rows [source, from) repeated
/// (whole copies, each twice as long as the last).
fn replicate(table: &mut [f64], w: usize, source: usize, from: usize, end: usize) {
    let mut filled = from;
    while filled < end {
        let len = (filled - source).min(end - filled);
        table.copy_within(source * w..(source + len) * w, filled * w);
        filled += len;
    }
}

/// The first index at which x and y differ in their bits (their common length if nowhere),
/// compared a block at a time (a vectorizable test) before the one entry is sought.
fn first_difference(x: &[f64], y: &[f64]) -> usize {
    const BLOCK: usize = 16;
    let len = x.len().min(y.len());
    let (x, y) = (&x[..len], &y[..len]);
    let mut equal = 0;
    for (bx, by) in x.chunks_exact(BLOCK).zip(y.chunks_exact(BLOCK)) {
        let bits = bx.iter().zip(by).fold(0, |d, (a, b)| d | (a.to_bits() ^ b.to_bits()));
        if bits != 0 {
            break;
        }
        equal += BLOCK;
    }
    let rest = x[equal..].iter().zip(&y[equal..]);
    equal + rest.take_while(|(a, b)| a.to_bits() == b.to_bits()).count()
}

/// Whether A's stored upper band of row i equals that of row i - period, bit for bit (A's row i
/// within the band repeats when its upper rows i - hb..=i all do).
fn upper_row_repeats(a: &SymBand, i: usize, period: usize) -> bool {
    let w = a.half_band() + 1;
    let (row, before) = (
        &a.upper[i * w..(i + 1) * w],
        &a.upper[(i - period) * w..(i - period + 1) * w],
    );
    same_bits(row, before)
}

/// Whether the factor's rows i - hb..i equal those one period before, bit for bit.
fn factor_settled(lower: &[f64], diag: &[f64], w: usize, i: usize, period: usize) -> bool {
    let rows = i + 1 - w..i;
    same_bits(
        &lower[rows.start * w..rows.end * w],
        &lower[(rows.start - period) * w..(rows.end - period) * w],
    ) && same_bits(&diag[rows.clone()], &diag[rows.start - period..rows.end - period])
}

impl BandLdlt {
    /// The factor of a matrix whose interior rows may repeat every `period` rows (the track's
    /// DOFs per period): each repeated row copied, not computed; the same factor as
    /// [`Self::factor`], bit for bit.
    pub fn factor_periodic(a: &SymBand, period: usize) -> Result<Self, NotPositiveDefinite> {
        let rows = factor_rows(a, period)?;
        Ok(Self::from_rows(a.half_band(), rows))
    }
}

#[cfg(test)]
impl BandLdlt {
    /// Rows copied from the row a period before (not computed).
    pub(crate) fn copied_rows(&self) -> usize {
        let p = self.repeats.period;
        self.repeats
            .runs
            .iter()
            .map(|&(lo, hi)| hi - (lo + p + self.half_band))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A band of half-band hb whose rows repeat every p rows but for its first and last rows and
    /// one row inside (a local change, as a route's sleeper under the window).
    fn periodic_band(n: usize, hb: usize, p: usize, local: usize) -> SymBand {
        let mut a = SymBand::with_half_band(n, hb);
        for i in 0..n {
            for d in 0..=hb.min(n - 1 - i) {
                let odd = if i < 3 || i + 4 > n || i == local { 0.3 } else { 0.0 };
                let value = if d == 0 { 20.0 } else { 1.0 / (1.0 + d as f64) };
                a.add(i, i + d, value + 0.5 * ((i % p) as f64 + 0.7 * d as f64).sin() + odd);
            }
        }
        a
    }

    /// The factor as the column-by-column recurrence computes it (the published numbers' order).
    fn by_columns(a: &SymBand) -> (Vec<f64>, Vec<f64>) {
        let (n, hb) = (a.dim(), a.half_band());
        let w = hb + 1;
        let (mut lower, mut diag) = (vec![0.0; n * w], vec![0.0; n]);
        for j in 0..n {
            let mut d = a.get(j, j);
            for m in 1..=hb.min(j) {
                d -= lower[j * w + m] * lower[j * w + m] * diag[j - m];
            }
            diag[j] = d;
            for i in j + 1..=(j + hb).min(n - 1) {
                let mut s = a.get(i, j);
                for k in i.saturating_sub(hb)..j {
                    s -= lower[i * w + i - k] * lower[j * w + j - k] * diag[k];
                }
                lower[i * w + i - j] = s / d;
            }
        }
        (lower, diag)
    }

    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    /// Rows copied where the band repeats (and again after a local change, once the factor has
    /// settled) against the column-by-column recurrence: the same bits; a band that never repeats
    /// copies nothing.
    #[test]
    fn a_factor_computed_once_per_period_is_the_column_recurrences_bit_for_bit() {
        for (hb, p) in [(3, 2), (6, 6), (4, 9)] {
            let (n, local) = (300, 140);
            let a = periodic_band(n, hb, p, local);
            let factor = BandLdlt::factor_periodic(&a, p).unwrap();
            let (lower, diag) = by_columns(&a);
            assert_eq!(bits(&factor.lower), bits(&lower), "half-band {hb}, period {p}");
            let inverse: Vec<f64> = diag.iter().map(|d| 1.0 / d).collect();
            assert_eq!(bits(&factor.inv_diag), bits(&inverse), "half-band {hb}, period {p}");
            let runs = &factor.repeats.runs;
            assert_eq!(runs.len(), 2, "half-band {hb}, period {p}: {runs:?}");
            assert!(
                runs[0].1 <= local && runs[1].0 > local && factor.copied_rows() > n / 2,
                "{runs:?}"
            );
            let unrelated = BandLdlt::factor_periodic(&periodic_band(n, hb, p + 1, local), p).unwrap();
            assert_eq!(unrelated.copied_rows(), 0);
        }
    }

    /// The rows of A⁻¹ computed on demand from a factor that repeats: the rows of the factor that
    /// does not know it repeats, bit for bit, interior blocks read from an earlier block's
    /// storage: under 3/4 of the memory, 52-69 % here (each run of repeats stores its first
    /// period's blocks; the two ends and the local change store their own).
    #[test]
    fn rows_of_the_inverse_copied_across_periods_are_the_solved_rows_bit_for_bit() {
        for (hb, p) in [(3, 2), (6, 6)] {
            let (n, width) = (300, 24);
            let a = periodic_band(n, hb, p, 140);
            let (periodic, every_row) = (BandLdlt::factor_periodic(&a, p).unwrap(), BandLdlt::factor(&a).unwrap());
            assert!(periodic.repeats.source_block(100, width).is_some());
            assert!(
                periodic.repeats.source_block(140, width).is_none(),
                "the local change's block"
            );
            let (mut copied, mut solved) = (
                periodic.inverse_on_demand(width, hb),
                every_row.inverse_on_demand(width, hb),
            );
            for j in (0..n).rev() {
                periodic.fill_inverse_rows(&mut copied, j);
                every_row.fill_inverse_rows(&mut solved, j);
            }
            for j in 0..n {
                let (x, y) = (copied.column(j).1, solved.column(j).1);
                assert!(same_bits(x, y), "half-band {hb}, period {p}: row {j}");
            }
            assert!(
                4 * copied.bytes() < 3 * solved.bytes(),
                "half-band {hb}, period {p}: {} bytes of {}",
                copied.bytes(),
                solved.bytes()
            );
        }
    }

    /// The width's probe columns solved side by side: each lane the one chain's solve bit for bit
    /// (probes at the first rows, where the beam's solve sums its third row differently).
    #[test]
    fn columns_solved_side_by_side_are_the_one_chains_bit_for_bit() {
        for (hb, p, seed) in (0..8).map(|s| (3, 2, s)).chain([(5, 4, 0)]) {
            let n = 120;
            let factor = BandLdlt::factor(&periodic_band(n, hb, p, 60)).unwrap();
            // Unit columns, and loads on every row (where a sum's order shows in its rounding).
            let probes = [0, 1, 2, n / 2];
            let load = |lane: usize, i: usize| match lane {
                3 => (0.3 * i as f64 + seed as f64).sin() + 1e-3 * (i as f64).cos(),
                _ if i == probes[lane] => 1.0,
                _ => 0.0,
            };
            let mut lanes: Vec<[f64; INVERSE_BLOCK]> =
                (0..n).map(|i| std::array::from_fn(|lane| load(lane, i))).collect();
            factor.solve_lanes(&mut lanes);
            for lane in 0..INVERSE_BLOCK {
                let mut one: Vec<f64> = (0..n).map(|i| load(lane, i)).collect();
                factor.solve_in_place(&mut one);
                let side_by_side: Vec<f64> = lanes.iter().map(|v| v[lane]).collect();
                assert_eq!(
                    bits(&side_by_side),
                    bits(&one),
                    "half-band {hb}, lane {lane}, seed {seed}"
                );
            }
        }
    }
}
