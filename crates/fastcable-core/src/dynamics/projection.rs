//! The largest eigenpairs of a small symmetric matrix (the Lanczos
//! projection), the vectors computed only as far as they are asked for.
//!
//! The matrix is reduced to tridiagonal form T = Q^T H Q by Householder
//! reflections, kept as reflections; T's eigenvalues come from the implicit
//! QL iteration with Wilkinson's shift, O(k^2) in all; an eigenvector costs
//! an inverse iteration on T, O(k) per solve, orthogonalised against the
//! vectors of the eigenvalues within 1e-3 |T| of it (so a repeated
//! eigenvalue gets orthogonal vectors), and the reflections, O(k^2). A full
//! decomposition would spend most of its time on the eigenvectors of the
//! eigenvalues nobody asked for.

use nalgebra::{DMatrix, DVector};

/// The symmetric part of a square matrix, tridiagonalised, with its
/// eigenvalues and the eigenvectors found so far.
pub(crate) struct Projection {
    /// The reflections I - beta v v^T, each acting on the rows after its
    /// index.
    reflections: Vec<(f64, Vec<f64>)>,
    diag: Vec<f64>,
    off: Vec<f64>,
    /// T's eigenvalues, descending.
    values: Vec<f64>,
    /// Their eigenvectors of T, as far as asked for.
    vectors: Vec<Vec<f64>>,
    /// The same, of H.
    ritz: Vec<DVector<f64>>,
    /// The largest |eigenvalue|.
    norm: f64,
}

impl Projection {
    /// Tridiagonalises the symmetric part of `h` (square).
    pub(crate) fn new(h: &DMatrix<f64>) -> Self {
        let k = h.nrows();
        // The symmetric part, dense and row-major.
        let mut a: Vec<f64> = (0..k * k)
            .map(|x| 0.5 * (h[(x / k, x % k)] + h[(x % k, x / k)]))
            .collect();
        let mut reflections = Vec::with_capacity(k.saturating_sub(2));
        let mut diag = vec![0.0; k];
        let mut off = vec![0.0; k.saturating_sub(1)];
        let mut p = vec![0.0; k];
        for j in 0..k.saturating_sub(2) {
            // The reflection taking a[j+1.., j] onto its first axis.
            let x: Vec<f64> = (j + 1..k).map(|r| a[r * k + j]).collect();
            let size = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            diag[j] = a[j * k + j];
            if size == 0.0 {
                off[j] = 0.0;
                reflections.push((0.0, x));
                continue;
            }
            let alpha = if x[0] > 0.0 { -size } else { size };
            let mut v = x;
            v[0] -= alpha;
            let vv: f64 = v.iter().map(|t| t * t).sum();
            let beta = if vv > 0.0 { 2.0 / vv } else { 0.0 };
            off[j] = alpha;
            // A' = (I - beta v v^T) A (I - beta v v^T) on the trailing block:
            // p = beta A v, w = p - (beta p.v / 2) v, A' = A - v w^T - w v^T.
            let m = k - j - 1;
            for r in 0..m {
                let row = &a[(j + 1 + r) * k + j + 1..(j + 1 + r) * k + k];
                p[r] = beta * row.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>();
            }
            let pv: f64 = p[..m].iter().zip(&v).map(|(x, y)| x * y).sum();
            let half = 0.5 * beta * pv;
            for r in 0..m {
                p[r] -= half * v[r];
            }
            for r in 0..m {
                let (vr, wr) = (v[r], p[r]);
                let row = &mut a[(j + 1 + r) * k + j + 1..(j + 1 + r) * k + k];
                for (c, x) in row.iter_mut().enumerate() {
                    *x -= vr * p[c] + wr * v[c];
                }
            }
            reflections.push((beta, v));
        }
        if k >= 2 {
            diag[k - 2] = a[(k - 2) * k + k - 2];
            off[k - 2] = a[(k - 1) * k + k - 2];
        }
        if k >= 1 {
            diag[k - 1] = a[(k - 1) * k + k - 1];
        }
        let mut values = diag.clone();
        let mut e = off.clone();
        e.push(0.0);
        ql_eigenvalues(&mut values, &mut e);
        values.sort_by(|a, b| b.total_cmp(a));
        let norm = values.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(v.abs()));
        Projection {
            reflections,
            diag,
            off,
            values,
            vectors: Vec::new(),
            ritz: Vec::new(),
            norm,
        }
    }

    /// The size k of the matrix.
    pub(crate) fn len(&self) -> usize {
        self.diag.len()
    }

    /// The `j`-th largest eigenvalue (from 0).
    pub(crate) fn value(&self, j: usize) -> f64 {
        self.values[j]
    }

    /// The eigenvector of the `j`-th largest eigenvalue, unit length.
    pub(crate) fn vector(&mut self, j: usize) -> &DVector<f64> {
        while self.vectors.len() <= j {
            let i = self.vectors.len();
            let s = self.inverse_iteration(i);
            // y = Q s = H_0 H_1 ... s, the last reflection first.
            let mut y = s.clone();
            for (at, (beta, v)) in self.reflections.iter().enumerate().rev() {
                let tail = &mut y[at + 1..];
                let c = beta * tail.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
                tail.iter_mut().zip(v).for_each(|(a, b)| *a -= c * b);
            }
            self.vectors.push(s);
            self.ritz.push(DVector::from_vec(y));
        }
        &self.ritz[j]
    }

    /// T's eigenvector of the i-th largest eigenvalue: inverse iteration
    /// with T - lambda I from a fixed start, each step orthogonalised
    /// against the vectors of the eigenvalues near it.
    fn inverse_iteration(&self, i: usize) -> Vec<f64> {
        let k = self.len();
        let lambda = self.values[i];
        let near: Vec<usize> = (0..i)
            .filter(|&j| (self.values[j] - lambda).abs() <= 1e-3 * self.norm)
            .collect();
        // A start with a component along every eigenvector in practice.
        let mut x: Vec<f64> = (0..k)
            .map(|r| 1.0 + 0.618_033_988_75 * ((r * (i + 1)) % 7) as f64)
            .collect();
        for _ in 0..3 {
            solve_shifted(&self.diag, &self.off, lambda, self.norm, &mut x);
            for &j in &near {
                let other = &self.vectors[j];
                let c: f64 = x.iter().zip(other).map(|(a, b)| a * b).sum();
                x.iter_mut().zip(other).for_each(|(a, b)| *a -= c * b);
            }
            let size = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if size > 0.0 {
                x.iter_mut().for_each(|v| *v /= size);
            }
        }
        x
    }
}

/// The eigenvalues of the symmetric tridiagonal matrix with diagonal `d`
/// and subdiagonal `e[..n-1]` (`e[n-1]` is scratch), in place in `d`: the
/// implicit QL iteration with Wilkinson's shift, splitting off each
/// eigenvalue where a subdiagonal element falls to rounding.
fn ql_eigenvalues(d: &mut [f64], e: &mut [f64]) {
    let n = d.len();
    for l in 0..n {
        for _ in 0..64 {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            // Wilkinson's shift from the leading 2x2 block.
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = (g * g + 1.0).sqrt();
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut underflow = false;
            for i in (l..m).rev() {
                let f = s * e[i];
                let b = c * e[i];
                // The entries are of the order of the matrix's norm: no
                // overflow for hypot to guard against.
                r = (f * f + g * g).sqrt();
                e[i + 1] = r;
                if r == 0.0 {
                    // The rotation vanished: deflate here and start over.
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
}

/// Solves (T - lambda I) y = x in place, T tridiagonal (`diag`, `off`), by
/// Gaussian elimination with partial pivoting; a pivot that vanishes (lambda
/// an eigenvalue to rounding) is replaced by eps |T|, as inverse iteration
/// wants.
fn solve_shifted(diag: &[f64], off: &[f64], lambda: f64, norm: f64, x: &mut [f64]) {
    let k = diag.len();
    let floor = f64::EPSILON * norm;
    // Row i after elimination: u0[i] y_i + u1[i] y_(i+1) + u2[i] y_(i+2).
    let mut u0 = vec![0.0; k];
    let mut u1 = vec![0.0; k];
    let mut u2 = vec![0.0; k];
    // The current row's entries in columns i, i+1 (and its right side).
    let mut a = diag[0] - lambda;
    let mut b = if k > 1 { off[0] } else { 0.0 };
    for i in 0..k {
        if i + 1 == k {
            u0[i] = if a.abs() < floor { floor } else { a };
            break;
        }
        // The next row: off[i] y_i + (diag[i+1] - lambda) y_(i+1) + off[i+1] y_(i+2).
        let (c, d, e) = (off[i], diag[i + 1] - lambda, if i + 2 < k { off[i + 1] } else { 0.0 });
        if c.abs() > a.abs() {
            // Swap the rows: the next row is the pivot.
            u0[i] = c;
            u1[i] = d;
            u2[i] = e;
            x.swap(i, i + 1);
            let m = a / c;
            a = b - m * d;
            b = -m * e;
            x[i + 1] -= m * x[i];
        } else {
            let pivot = if a.abs() < floor { floor } else { a };
            u0[i] = pivot;
            u1[i] = b;
            u2[i] = 0.0;
            let m = c / pivot;
            a = d - m * b;
            b = e;
            x[i + 1] -= m * x[i];
        }
    }
    for i in (0..k).rev() {
        let mut s = x[i];
        if i + 1 < k {
            s -= u1[i] * x[i + 1];
        }
        if i + 2 < k {
            s -= u2[i] * x[i + 2];
        }
        x[i] = s / u0[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    /// The eigenpairs, one at a time, are the full decomposition's, with a
    /// repeated eigenvalue among them.
    #[test]
    fn matches_the_full_decomposition() {
        let k = 30;
        // A symmetric matrix with a triple eigenvalue: Q diag(d) Q^T.
        let mut d: Vec<f64> = (0..k).map(|i| 1.0 + i as f64 * 0.37).collect();
        d[k - 1] = 9.0;
        d[k - 2] = 9.0;
        d[k - 3] = 9.0;
        let m = DMatrix::from_fn(k, k, |r, c| {
            ((r * 7 + c * 13) % 11) as f64 - 5.0 + if r == c { 20.0 } else { 0.0 }
        });
        let q = m.qr().q();
        let h = &q * DMatrix::from_diagonal(&DVector::from_vec(d)) * q.transpose();
        let full = SymmetricEigen::new(h.clone());
        let mut want: Vec<f64> = full.eigenvalues.iter().copied().collect();
        want.sort_by(|a, b| b.total_cmp(a));
        let mut p = Projection::new(&h);
        assert_eq!(p.len(), k);
        let mut found = Vec::new();
        for j in 0..8 {
            let value = p.value(j);
            assert!((value - want[j]).abs() <= 1e-12 * want[0], "{value} vs {}", want[j]);
            let y = p.vector(j).clone();
            let residual = (&h * &y - &y * value).norm();
            assert!(residual <= 1e-10 * want[0], "residual {residual} of pair {j}");
            for other in &found {
                let overlap: f64 = y.dot(other);
                assert!(overlap.abs() <= 1e-10, "pairs not orthogonal: {overlap}");
            }
            found.push(y);
        }
    }
}
