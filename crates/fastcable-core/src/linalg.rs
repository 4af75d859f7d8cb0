//! Small dense linear algebra the solvers share.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::error::{CableError, Result};

/// A backtracking line search: offers `accept` the step lengths `alpha`,
/// `alpha / 2`, ..., at most `tries` of them, until it takes one, and
/// returns that one (`None` if it took none). `accept` judges the trial
/// step and, where it takes it, keeps what it built.
#[inline]
pub(crate) fn backtrack(mut alpha: f64, tries: u32, mut accept: impl FnMut(f64) -> bool) -> Option<f64> {
    for _ in 0..tries {
        if accept(alpha) {
            return Some(alpha);
        }
        alpha *= 0.5;
    }
    None
}

/// Armijo's test of a step of length `alpha` that brings a residual norm
/// (or a merit) from `current` to `trial`: a decrease by at least 1e-4
/// alpha of it. NaN fails it.
#[inline]
pub(crate) fn sufficient_decrease(trial: f64, current: f64, alpha: f64) -> bool {
    trial.is_finite() && trial < (1.0 - 1e-4 * alpha) * current
}

/// Solves `a x = b` for a 6x6 system, refusing (near-)singular matrices.
///
/// # Errors
/// [`CableError::Singular`] naming `what` when LU fails or its solution
/// amplifies rounding beyond use (rcond ~ 1e-13).
pub fn solve6(a: &Matrix6<f64>, b: &Vector6<f64>, what: &'static str) -> Result<Vector6<f64>> {
    let x = lu_solve6(a, b).ok_or(CableError::Singular { what })?;
    let scale = amax(a.as_slice()) * amax(x.as_slice());
    let res = amax((a * x - b).as_slice());
    if !x.iter().all(|v| v.is_finite()) || res > 1e-8 * (scale + amax(b.as_slice())) {
        return Err(CableError::Singular { what });
    }
    Ok(x)
}

/// Solves `a x = b` for a 3x3 system by Gaussian elimination with partial
/// pivoting, unrolled; `None` for a zero pivot or a non-finite answer.
#[must_use]
pub fn solve3(a: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let mut m = [
        [a[(0, 0)], a[(0, 1)], a[(0, 2)], b[0]],
        [a[(1, 0)], a[(1, 1)], a[(1, 2)], b[1]],
        [a[(2, 0)], a[(2, 1)], a[(2, 2)], b[2]],
    ];
    for col in 0..3 {
        let p = (col..3).fold(col, |p, r| if m[r][col].abs() > m[p][col].abs() { r } else { p });
        m.swap(col, p);
        let pivot = m[col][col];
        if pivot == 0.0 {
            return None;
        }
        for r in col + 1..3 {
            let f = m[r][col] / pivot;
            for k in col..4 {
                m[r][k] -= f * m[col][k];
            }
        }
    }
    let x2 = m[2][3] / m[2][2];
    let x1 = (m[1][3] - m[1][2] * x2) / m[1][1];
    let x0 = (m[0][3] - m[0][1] * x1 - m[0][2] * x2) / m[0][0];
    let x = Vector3::new(x0, x1, x2);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The largest |entry| (a plain loop: nalgebra's `amax` goes through its
/// strided iterators).
fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// `a x = b` by LU with partial pivoting on a fixed 6x6 array: the
/// operations of nalgebra's `a.lu().solve(b)` in the same order (so the
/// same bits), unrolled at this size, where the generic code spends most of
/// its time on its views and iterators. `None` for an exactly zero pivot.
fn lu_solve6(a: &Matrix6<f64>, b: &Vector6<f64>) -> Option<Vector6<f64>> {
    // Every loop runs over all six rows or columns, the triangles by a
    // guard on the index: constant bounds the compiler unrolls, the guards
    // then fold away.
    let mut m: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| a[(r, c)]));
    let mut x: [f64; 6] = std::array::from_fn(|r| b[r]);
    for i in 0..6 {
        // the first row of the largest |entry| in column i, rows i..
        let mut pivot = i;
        let mut largest = m[i][i].abs();
        for r in 0..6 {
            if r > i && m[r][i].abs() > largest {
                pivot = r;
                largest = m[r][i].abs();
            }
        }
        let diag = m[pivot][i];
        if diag == 0.0 {
            continue;
        }
        m.swap(i, pivot);
        x.swap(i, pivot);
        let inv = 1.0 / diag;
        let row = m[i];
        for r in 0..6 {
            if r > i {
                let l = m[r][i] * inv;
                m[r][i] = l;
                for k in 0..6 {
                    if k > i {
                        m[r][k] += -row[k] * l;
                    }
                }
            }
        }
    }
    // L (unit diagonal) forward, then U backward, by columns.
    for i in 0..6 {
        let c = x[i];
        for r in 0..6 {
            if r > i {
                x[r] += -c * m[r][i];
            }
        }
    }
    for i in (0..6).rev() {
        if m[i][i] == 0.0 {
            return None;
        }
        let c = x[i] / m[i][i];
        x[i] = c;
        for r in 0..6 {
            if r < i {
                x[r] += -c * m[r][i];
            }
        }
    }
    Some(Vector6::from_column_slice(&x))
}

/// The general solution of the underdetermined `J d = rhs`, six equations
/// in m >= 6 unknowns (J given by its m columns), by Gauss-Jordan
/// elimination with complete pivoting in `work` (6 x (m + 1), row-major).
///
/// After it, row r solves for unknown `basis[r]` in terms of the m - 6
/// others (the free ones): `d[basis[r]] = work[r][m] - sum_j work[r][j] d[j]`
/// over the free j.
///
/// # Errors
/// [`CableError::Singular`] naming `what` where J has rank below six (a
/// pivot below 1e-12 of J's largest entry).
pub(crate) fn eliminate6(
    columns: &[Vector6<f64>],
    rhs: &Vector6<f64>,
    work: &mut Vec<f64>,
    basis: &mut Vec<usize>,
    what: &'static str,
) -> Result<()> {
    // The common cable counts with m known to the compiler (its loops
    // unrolled).
    match columns.len() {
        7 => eliminate6_m(columns, 7, rhs, work, basis, what),
        8 => eliminate6_m(columns, 8, rhs, work, basis, what),
        9 => eliminate6_m(columns, 9, rhs, work, basis, what),
        10 => eliminate6_m(columns, 10, rhs, work, basis, what),
        12 => eliminate6_m(columns, 12, rhs, work, basis, what),
        m => eliminate6_m(columns, m, rhs, work, basis, what),
    }
}

/// [`eliminate6`] of the first `m` columns.
#[inline(always)]
fn eliminate6_m(
    columns: &[Vector6<f64>],
    m: usize,
    rhs: &Vector6<f64>,
    work: &mut Vec<f64>,
    basis: &mut Vec<usize>,
    what: &'static str,
) -> Result<()> {
    let columns = &columns[..m];
    let width = m + 1;
    work.clear();
    work.resize(6 * width, 0.0);
    for (j, c) in columns.iter().enumerate() {
        for r in 0..6 {
            work[r * width + j] = c[r];
        }
    }
    for r in 0..6 {
        work[r * width + m] = rhs[r];
    }
    let size = work
        .chunks_exact(width)
        .flat_map(|row| &row[..m])
        .fold(0.0f64, |a, v| a.max(v.abs()));
    basis.clear();
    for r in 0..6 {
        // The largest remaining entry, in the rows from r and the columns
        // not yet basic (those rows' entries in basic columns are zero).
        let mut best = (0.0, r, 0);
        for (i, row) in work.chunks_exact(width).enumerate().skip(r) {
            for (j, v) in row[..m].iter().enumerate() {
                if v.abs() > best.0 {
                    best = (v.abs(), i, j);
                }
            }
        }
        let (p, i, j) = best;
        if p <= 1e-12 * size || p.is_nan() {
            return Err(CableError::Singular { what });
        }
        if i != r {
            let (upper, lower) = work.split_at_mut(i * width);
            upper[r * width..(r + 1) * width].swap_with_slice(&mut lower[..width]);
        }
        let (before, rest) = work.split_at_mut(r * width);
        let (pivot_row, after) = rest.split_at_mut(width);
        let pivot = pivot_row[j];
        for v in pivot_row.iter_mut() {
            *v /= pivot;
        }
        for row in before.chunks_exact_mut(width).chain(after.chunks_exact_mut(width)) {
            let f = row[j];
            if f != 0.0 {
                for (a, b) in row.iter_mut().zip(pivot_row.iter()) {
                    *a -= f * b;
                }
            }
        }
        basis.push(j);
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The unrolled LU gives nalgebra's bits, pivoting rows included.
    #[test]
    fn unrolled_lu_is_nalgebras() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for seed in 0..200u32 {
            let a = Matrix6::from_fn(|r, c| next() * if seed % 3 == 0 && r == c { 1e-3 } else { 1.0 });
            let b = Vector6::from_fn(|_, _| next());
            let want = a.lu().solve(&b).unwrap();
            let got = lu_solve6(&a, &b).unwrap();
            assert_eq!(got, want, "seed {seed}");
        }
        let mut singular = Matrix6::identity();
        singular[(3, 3)] = 0.0;
        assert!(lu_solve6(&singular, &Vector6::zeros()).is_none());
    }

    /// The 3x3 solve against nalgebra's LU on random and pivoting systems.
    #[test]
    fn solve3_solves() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for seed in 0..500u32 {
            let a = Matrix3::from_fn(|r, c| next() * if seed % 4 == 0 && r == c { 1e-6 } else { 1.0 });
            let b = Vector3::from_fn(|_, _| next());
            let want = a.lu().solve(&b).unwrap();
            let got = solve3(&a, &b).unwrap();
            assert!(
                (got - want).amax() <= 1e-9 * want.amax().max(1.0),
                "seed {seed}: {got} vs {want}"
            );
            assert!((a * got - b).amax() <= 1e-12 * (a.amax() * got.amax() + b.amax()));
        }
        assert!(solve3(&Matrix3::zeros(), &Vector3::x()).is_none());
    }

    /// Every solution the elimination describes solves the system: free
    /// unknowns set at random, the basic ones from them.
    #[test]
    fn elimination_describes_every_solution() {
        let m = 9;
        let columns: Vec<Vector6<f64>> = (0..m)
            .map(|j| {
                Vector6::from_fn(|r, _| ((r * 7 + j * 3) as f64 * 0.37).sin() + if r == j % 6 { 2.0 } else { 0.0 })
            })
            .collect();
        let rhs = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.0, -1.0);
        let (mut work, mut basis) = (Vec::new(), Vec::new());
        eliminate6(&columns, &rhs, &mut work, &mut basis, "test").unwrap();
        let free: Vec<usize> = (0..m).filter(|j| !basis.contains(j)).collect();
        assert_eq!(free.len(), 3);
        let mut d = vec![0.0; m];
        for (k, &j) in free.iter().enumerate() {
            d[j] = 0.3 * k as f64 - 0.7;
        }
        for r in 0..6 {
            d[basis[r]] = work[r * (m + 1) + m] - free.iter().map(|&j| work[r * (m + 1) + j] * d[j]).sum::<f64>();
        }
        let got: Vector6<f64> = columns.iter().zip(&d).map(|(c, v)| c * *v).sum();
        assert!((got - rhs).amax() < 1e-12, "{got} against {rhs}");
        // rank five: refused
        let mut flat = columns.clone();
        for c in &mut flat {
            c[5] = c[4];
        }
        assert!(eliminate6(&flat, &rhs, &mut work, &mut basis, "test").is_err());
    }
}
