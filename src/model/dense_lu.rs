//! LU factorization with partial pivoting of a small dense matrix in a preallocated buffer:
//! the per-step axle system, solved without touching the heap.

/// Workspace for systems up to `capacity` unknowns (row-major storage).
#[derive(Clone, Debug)]
pub struct DenseLu {
    capacity: usize,
    n: usize,
    a: Vec<f64>,
    pivots: Vec<usize>,
}

/// A zero pivot column at `column`: the axle system is singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    pub column: usize,
}

impl DenseLu {
    pub fn with_capacity(capacity: usize) -> Self {
        Self { capacity, n: 0, a: vec![0.0; capacity * capacity], pivots: vec![0; capacity] }
    }

    /// Starts a new n x n matrix, all zero.
    pub fn reset(&mut self, n: usize) {
        assert!(n <= self.capacity, "axle system of {n} exceeds its workspace of {}", self.capacity);
        self.n = n;
        self.a[..n * n].fill(0.0);
    }

    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        self.a[i * self.n + j] += value;
    }

    pub fn factor(&mut self) -> Result<(), Singular> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let p = (k..n).max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs())).unwrap_or(k);
            if a[p * n + k] == 0.0 || !a[p * n + k].is_finite() {
                return Err(Singular { column: k });
            }
            self.pivots[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = 1.0 / a[k * n + k];
            for i in k + 1..n {
                let l = a[i * n + k] * inv;
                a[i * n + k] = l;
                for j in k + 1..n {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
        Ok(())
    }

    /// Solves in place with the factors of the last `factor`.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.pivots[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for j in 0..i {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = m.iter().map(|r| r.iter().zip(&x).map(|(a, b)| a * b).sum()).collect();
        let mut lu = DenseLu::with_capacity(4);
        lu.reset(3);
        for i in 0..3 {
            for j in 0..3 {
                lu.add(i, j, m[i][j]);
            }
        }
        lu.factor().unwrap();
        lu.solve_in_place(&mut b);
        for (got, want) in b.iter().zip(x) {
            assert!((got - want).abs() < 1e-14);
        }
    }
}
