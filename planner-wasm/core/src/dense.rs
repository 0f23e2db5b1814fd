//! A tiny dense row-major matrix for the kernels' outputs (Jacobians, mass matrix, derivative
//! matrices). Kernels write into matrices sized once by `Data::new`; nothing here allocates
//! except `Mat::zeros`.

use std::ops::{Index, IndexMut};

/// Dense `rows × cols` matrix of f64, row-major: entry (r, c) is `data[r * cols + c]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mat {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` entries, row-major.
    pub data: Vec<f64>,
}

impl Mat {
    /// A `rows × cols` matrix of zeros (the only allocating function).
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Mat {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Sets every entry to zero.
    #[inline]
    pub fn fill_zero(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
    }

    /// Row `r` as a slice of length `cols`.
    #[inline]
    pub fn row(&self, r: usize) -> &[f64] {
        &self.data[r * self.cols..(r + 1) * self.cols]
    }

    /// Largest absolute entry (0 for an empty matrix).
    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// `out = self · x` with `x.len() == cols` and `out.len() == rows`.
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        debug_assert!(x.len() == self.cols && out.len() == self.rows);
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.row(r).iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }

    /// Solves `self · x = b` in place (`b` becomes `x`) for a symmetric positive definite square
    /// matrix by Cholesky factorisation; `self` is overwritten by the factor. Returns false (and
    /// leaves `b` unspecified) when the matrix is not square, sizes differ, or it is not
    /// numerically positive definite.
    pub fn cholesky_solve(&mut self, b: &mut [f64]) -> bool {
        let n = self.rows;
        if self.cols != n || b.len() != n {
            return false;
        }
        let a = &mut self.data;
        for j in 0..n {
            let mut d = a[j * n + j];
            for k in 0..j {
                d -= a[j * n + k] * a[j * n + k];
            }
            if d.is_nan() || d <= 0.0 {
                return false;
            }
            let d = d.sqrt();
            a[j * n + j] = d;
            for i in j + 1..n {
                let mut s = a[i * n + j];
                for k in 0..j {
                    s -= a[i * n + k] * a[j * n + k];
                }
                a[i * n + j] = s / d;
            }
        }
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= a[i * n + k] * b[k];
            }
            b[i] = s / a[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= a[k * n + i] * b[k];
            }
            b[i] = s / a[i * n + i];
        }
        true
    }
}

impl Index<(usize, usize)> for Mat {
    type Output = f64;
    #[inline]
    fn index(&self, (r, c): (usize, usize)) -> &f64 {
        &self.data[r * self.cols + c]
    }
}

impl IndexMut<(usize, usize)> for Mat {
    #[inline]
    fn index_mut(&mut self, (r, c): (usize, usize)) -> &mut f64 {
        &mut self.data[r * self.cols + c]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_spd_and_rejects_indefinite() {
        let mut a = Mat {
            rows: 2,
            cols: 2,
            data: vec![4.0, 1.0, 1.0, 3.0],
        };
        let mut b = [1.0, 2.0];
        assert!(a.cholesky_solve(&mut b));
        assert!((4.0 * b[0] + b[1] - 1.0).abs() < 1e-14);
        assert!((b[0] + 3.0 * b[1] - 2.0).abs() < 1e-14);
        let mut bad = Mat {
            rows: 2,
            cols: 2,
            data: vec![1.0, 2.0, 2.0, 1.0],
        };
        assert!(!bad.cholesky_solve(&mut [1.0, 1.0]));
    }
}
