//! LU factorization with partial pivoting of the small per-step axle system, in a preallocated
//! buffer (no heap in a step). The matrix is banded in axle order: an axle couples to the axles
//! of its own vehicle and, through the track, to the axles within the track's influence length.
//! Elimination stays inside the band (lower kl, upper ku), so the cost grows linearly with the
//! number of axles on the track (LINPACK's gbfa/gbsl scheme: row interchanges are applied to the
//! right-hand side column by column, the multipliers are never moved).

/// Workspace for systems up to `capacity` unknowns. Row i is stored from column i - kl to column
/// i + kl + ku (the band, widened by the row interchanges), so that starting a matrix clears
/// n (2 kl + ku + 1) entries, not n²; a band as wide as the matrix falls back to full rows.
#[derive(Clone, Debug)]
pub struct BandedLu {
    capacity: usize,
    n: usize,
    /// Lower and upper bandwidth of the current matrix (upper grows by kl with pivoting).
    lower: usize,
    upper: usize,
    /// Entry (i, j) is a[i * row_step + j + offset].
    row_step: usize,
    offset: usize,
    a: Vec<f64>,
    pivots: Vec<usize>,
}

/// A zero pivot column at `column`: the axle system is singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    pub column: usize,
}

impl BandedLu {
    pub fn with_capacity(capacity: usize) -> Self {
        Self::with_band(capacity, capacity, capacity)
    }

    /// Workspace for systems up to `capacity` unknowns whose bands reach at most `kl` below and
    /// `ku` above the diagonal: capacity (2 kl + ku + 1) entries, not capacity².
    pub fn with_band(capacity: usize, kl: usize, ku: usize) -> Self {
        let width = (2 * kl + ku + 1).min(capacity);
        Self {
            capacity,
            n: 0,
            lower: 0,
            upper: 0,
            row_step: 0,
            offset: 0,
            a: vec![0.0; capacity * width],
            pivots: vec![0; capacity],
        }
    }

    /// Starts a new n x n matrix, all zero, whose entries vanish below the kl-th subdiagonal and
    /// above the ku-th superdiagonal (kl = ku = n - 1 for a full matrix).
    pub fn reset(&mut self, n: usize, kl: usize, ku: usize) {
        assert!(
            n <= self.capacity,
            "axle system of {n} exceeds its workspace of {}",
            self.capacity
        );
        let width = 2 * kl + ku + 1;
        (self.n, self.lower, self.upper) = (n, kl, ku);
        (self.row_step, self.offset) = if width < n { (width - 1, kl) } else { (n, 0) };
        self.a[..n * width.min(n)].fill(0.0);
    }

    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> usize {
        i * self.row_step + j + self.offset
    }

    /// Adds `value` to entry (i, j), which must lie within the band given to `reset`.
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        debug_assert!(j + self.lower >= i && j <= i + self.upper, "({i}, {j}) beyond the band");
        let k = self.at(i, j);
        self.a[k] += value;
    }

    /// Factors the matrix in place (LINPACK's gbfa: partial pivoting within the band).
    pub fn factor(&mut self) -> Result<(), Singular> {
        let (n, kl) = (self.n, self.lower);
        let last = |k: usize, width: usize| (k + width).min(n.saturating_sub(1));
        let reach = self.upper + kl; // pivoting can move a row up by kl, widening the upper band
        let (step, offset) = (self.row_step, self.offset);
        let at = |i: usize, j: usize| i * step + j + offset;
        let a = &mut self.a;
        for k in 0..n {
            let p = (k..=last(k, kl))
                .max_by(|&i, &j| a[at(i, k)].abs().total_cmp(&a[at(j, k)].abs()))
                .unwrap_or(k);
            let pivot = a[at(p, k)];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(Singular { column: k });
            }
            self.pivots[k] = p;
            if p != k {
                for j in k..=last(k, reach) {
                    a.swap(at(k, j), at(p, j));
                }
            }
            let inv = 1.0 / a[at(k, k)];
            let end = last(k, reach);
            for i in k + 1..=last(k, kl) {
                let l = a[at(i, k)] * inv;
                a[at(i, k)] = l;
                if l != 0.0 {
                    // Row k's entries k + 1..=end lie before row i's in the storage: two slices,
                    // so that the update runs without a bounds check per entry.
                    let (pivot_row, below) = a.split_at_mut(at(k, end) + 1);
                    let from = at(i, k + 1) - pivot_row.len();
                    let target = &mut below[from..from + end - k];
                    for (x, p) in target.iter_mut().zip(&pivot_row[at(k, k + 1)..]) {
                        *x -= l * p;
                    }
                }
            }
        }
        self.upper = reach;
        Ok(())
    }

    /// Solves in place with the factors of the last `factor`.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        let last = |k: usize, width: usize| (k + width).min(n.saturating_sub(1));
        for k in 0..n {
            b.swap(k, self.pivots[k]);
            for i in k + 1..=last(k, self.lower) {
                b[i] -= a[self.at(i, k)] * b[k];
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            let end = last(i, self.upper);
            let row = &a[self.at(i, i) + 1..self.at(i, end) + 1];
            for (aij, bj) in row.iter().zip(&b[i + 1..=end]) {
                s -= aij * bj;
            }
            b[i] = s / a[self.at(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(m: &[Vec<f64>], x: &[f64], kl: usize, ku: usize) -> Vec<f64> {
        let n = x.len();
        let mut b: Vec<f64> = m.iter().map(|r| r.iter().zip(x).map(|(a, b)| a * b).sum()).collect();
        let mut lu = BandedLu::with_capacity(n + 1);
        lu.reset(n, kl, ku);
        for (i, row) in m.iter().enumerate().take(n) {
            for (j, &mij) in row.iter().enumerate().take(n) {
                if mij != 0.0 {
                    lu.add(i, j, mij);
                }
            }
        }
        lu.factor().unwrap();
        lu.solve_in_place(&mut b);
        b
    }

    #[test]
    fn solves_a_full_system_that_needs_pivoting() {
        let m = vec![vec![0.0, 2.0, 1.0], vec![1.0, 1.0, 0.0], vec![3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 0.5];
        for (got, want) in solve(&m, &x, 2, 2).iter().zip(x) {
            assert!((got - want).abs() < 1e-14);
        }
    }

    #[test]
    fn solves_a_banded_system_that_needs_pivoting() {
        // kl = 2, ku = 1, with small diagonal entries so that rows are interchanged.
        let n = 9;
        let m: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| match i as i64 - j as i64 {
                        0 => 0.01 * (i + 1) as f64,
                        1 => 1.0 + i as f64,
                        2 => 0.5,
                        -1 => -0.7,
                        _ => 0.0,
                    })
                    .collect()
            })
            .collect();
        let x: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        for (got, want) in solve(&m, &x, 2, 1).iter().zip(&x) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn band_storage_gives_the_full_storage_factors_bit_for_bit() {
        // kl = 2, ku = 3 on 30 unknowns: stored by band (2 kl + ku + 1 = 8 < 30), and the same
        // matrix declared full (kl = ku = 29: full rows), where elimination only adds zeros.
        let n = 30;
        let entry = |i: usize, j: usize| match j as i64 - i as i64 {
            0 => 0.05 + 0.01 * i as f64,
            d @ -2..=3 => 1.0 / (3.5 + d as f64 + 0.1 * (i % 7) as f64),
            _ => 0.0,
        };
        let m: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| entry(i, j)).collect()).collect();
        let x: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).sin()).collect();
        let banded = solve(&m, &x, 2, 3);
        assert_eq!(banded, solve(&m, &x, n - 1, n - 1));
        for (got, want) in banded.iter().zip(&x) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }
}
