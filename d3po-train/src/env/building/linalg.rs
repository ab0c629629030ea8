//! Small dense linear algebra on row-major `f64` matrices: products, an LU
//! solve and the matrix exponential. Only what the RC model needs once at
//! construction (23×23), so clarity wins over speed.

/// A square or rectangular matrix, row-major.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Matrix {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Matrix {
    /// All zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// The identity of size `n`.
    pub fn identity(n: usize) -> Self {
        let mut m = Matrix::zeros(n, n);
        for i in 0..n {
            m.data[i * n + i] = 1.0;
        }
        m
    }

    #[inline]
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.data[r * self.cols + c]
    }

    #[inline]
    pub fn set(&mut self, r: usize, c: usize, v: f64) {
        self.data[r * self.cols + c] = v;
    }

    /// `self · other`.
    pub fn mul(&self, other: &Matrix) -> Matrix {
        assert_eq!(self.cols, other.rows, "matrix product shape mismatch");
        let mut out = Matrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a = self.get(i, k);
                if a == 0.0 {
                    continue;
                }
                let row = &other.data[k * other.cols..(k + 1) * other.cols];
                let dst = &mut out.data[i * other.cols..(i + 1) * other.cols];
                for (d, &b) in dst.iter_mut().zip(row) {
                    *d += a * b;
                }
            }
        }
        out
    }

    /// `self · s`.
    pub fn scaled(&self, s: f64) -> Matrix {
        Matrix {
            rows: self.rows,
            cols: self.cols,
            data: self.data.iter().map(|v| v * s).collect(),
        }
    }

    /// `Σ cᵢ·Mᵢ` over matrices of one shape.
    pub fn combination(terms: &[(f64, &Matrix)]) -> Matrix {
        let (_, first) = terms[0];
        let mut out = Matrix::zeros(first.rows, first.cols);
        for (c, m) in terms {
            assert_eq!((m.rows, m.cols), (first.rows, first.cols));
            for (d, v) in out.data.iter_mut().zip(&m.data) {
                *d += c * v;
            }
        }
        out
    }

    /// The maximum absolute column sum (the 1-norm).
    pub fn norm1(&self) -> f64 {
        (0..self.cols)
            .map(|c| (0..self.rows).map(|r| self.get(r, c).abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }
}

/// Solves `A X = B` for `X` by LU decomposition with partial pivoting.
/// `None` if `A` is singular to working precision.
pub(crate) fn solve(a: &Matrix, b: &Matrix) -> Option<Matrix> {
    let n = a.rows;
    assert_eq!(a.cols, n, "solve needs a square matrix");
    assert_eq!(b.rows, n, "solve: right-hand side has the wrong height");
    let mut lu = a.clone();
    let mut x = b.clone();
    let scale = a.norm1();
    for col in 0..n {
        // Partial pivoting keeps the elimination stable for the diagonally
        // dominant but badly scaled RC matrices (entries span ~4 decades).
        let pivot_row = (col..n)
            .max_by(|&i, &j| lu.get(i, col).abs().total_cmp(&lu.get(j, col).abs()))
            .unwrap_or(col);
        let pivot = lu.get(pivot_row, col);
        if pivot.is_nan() || pivot.abs() <= scale * f64::EPSILON * n as f64 {
            return None;
        }
        if pivot_row != col {
            for c in 0..n {
                lu.data.swap(col * n + c, pivot_row * n + c);
            }
            for c in 0..x.cols {
                x.data.swap(col * x.cols + c, pivot_row * x.cols + c);
            }
        }
        for r in col + 1..n {
            let factor = lu.get(r, col) / pivot;
            if factor == 0.0 {
                continue;
            }
            for c in col..n {
                let v = lu.get(r, c) - factor * lu.get(col, c);
                lu.set(r, c, v);
            }
            for c in 0..x.cols {
                let v = x.get(r, c) - factor * x.get(col, c);
                x.set(r, c, v);
            }
        }
    }
    for col in (0..n).rev() {
        let pivot = lu.get(col, col);
        for c in 0..x.cols {
            let mut v = x.get(col, c);
            for k in col + 1..n {
                v -= lu.get(col, k) * x.get(k, c);
            }
            x.set(col, c, v / pivot);
        }
    }
    Some(x)
}

/// Coefficients of the [13/13] Padé approximant of `exp` (Higham 2005, Table 2.3).
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// Largest 1-norm for which the [13/13] approximant is accurate to unit
/// roundoff without scaling (Higham 2005, θ₁₃).
const THETA13: f64 = 5.371_920_351_148_152;

/// The matrix exponential `e^A` by scaling and squaring with the [13/13]
/// Padé approximant (Higham, "The scaling and squaring method for the matrix
/// exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005).
///
/// Always using degree 13 costs a few extra products for small norms but
/// keeps the code short; accuracy is unit roundoff either way. `None` if the
/// Padé denominator is singular (not possible for finite input of moderate
/// norm, reported rather than panicking).
pub(crate) fn expm(a: &Matrix) -> Option<Matrix> {
    let n = a.rows;
    assert_eq!(a.cols, n, "expm needs a square matrix");
    let norm = a.norm1();
    if !norm.is_finite() {
        return None;
    }
    let squarings = if norm > THETA13 {
        (norm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let a = a.scaled(0.5f64.powi(squarings));
    let id = Matrix::identity(n);
    let a2 = a.mul(&a);
    let a4 = a2.mul(&a2);
    let a6 = a2.mul(&a4);
    let b = &PADE13;
    let u_inner = a6.mul(&Matrix::combination(&[
        (b[13], &a6),
        (b[11], &a4),
        (b[9], &a2),
    ]));
    let u = a.mul(&Matrix::combination(&[
        (1.0, &u_inner),
        (b[7], &a6),
        (b[5], &a4),
        (b[3], &a2),
        (b[1], &id),
    ]));
    let v_inner = a6.mul(&Matrix::combination(&[
        (b[12], &a6),
        (b[10], &a4),
        (b[8], &a2),
    ]));
    let v = Matrix::combination(&[
        (1.0, &v_inner),
        (b[6], &a6),
        (b[4], &a4),
        (b[2], &a2),
        (b[0], &id),
    ]);
    let numerator = Matrix::combination(&[(1.0, &v), (1.0, &u)]);
    let denominator = Matrix::combination(&[(1.0, &v), (-1.0, &u)]);
    let mut r = solve(&denominator, &numerator)?;
    for _ in 0..squarings {
        r = r.mul(&r);
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix, b: &Matrix, tol: f64) -> bool {
        a.data
            .iter()
            .zip(&b.data)
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn expm_of_diagonal_is_elementwise_exp() {
        let mut a = Matrix::zeros(3, 3);
        for (i, v) in [-40.0, -0.5, 3.0].into_iter().enumerate() {
            a.set(i, i, v);
        }
        let e = expm(&a).unwrap();
        for (i, v) in [-40.0f64, -0.5, 3.0].into_iter().enumerate() {
            let rel = (e.get(i, i) - v.exp()).abs() / v.exp();
            assert!(rel < 1e-13, "entry {i}: relative error {rel}");
        }
        assert_eq!(e.get(0, 1), 0.0);
    }

    #[test]
    fn expm_of_rotation_generator_is_rotation() {
        // exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]].
        let t = 7.3f64;
        let a = Matrix {
            rows: 2,
            cols: 2,
            data: vec![0.0, -t, t, 0.0],
        };
        let expected = Matrix {
            rows: 2,
            cols: 2,
            data: vec![t.cos(), -t.sin(), t.sin(), t.cos()],
        };
        assert!(close(&expm(&a).unwrap(), &expected, 1e-13));
    }

    #[test]
    fn expm_of_nilpotent_is_finite_series() {
        // N = [[0,1,0],[0,0,1],[0,0,0]]: e^N = I + N + N²/2.
        let a = Matrix {
            rows: 3,
            cols: 3,
            data: vec![0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        };
        let expected = Matrix {
            rows: 3,
            cols: 3,
            data: vec![1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0],
        };
        assert!(close(&expm(&a).unwrap(), &expected, 1e-15));
    }

    #[test]
    fn solve_recovers_known_solution_and_rejects_singular() {
        let a = Matrix {
            rows: 3,
            cols: 3,
            data: vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0],
        };
        let x = Matrix {
            rows: 3,
            cols: 2,
            data: vec![1.0, -2.0, 0.5, 4.0, -3.0, 0.25],
        };
        let b = a.mul(&x);
        assert!(close(&solve(&a, &b).unwrap(), &x, 1e-14));
        let singular = Matrix {
            rows: 2,
            cols: 2,
            data: vec![1.0, 2.0, 2.0, 4.0],
        };
        assert!(solve(&singular, &Matrix::identity(2)).is_none());
    }
}
