//! Small dense linear algebra the solvers share.

use nalgebra::{Matrix6, Vector6};

use crate::error::{CableError, Result};

/// Solves `a x = b` for a 6x6 system, refusing (near-)singular matrices.
///
/// # Errors
/// [`CableError::Singular`] naming `what` when LU fails or its solution
/// amplifies rounding beyond use (rcond ~ 1e-13).
pub fn solve6(a: &Matrix6<f64>, b: &Vector6<f64>, what: &'static str) -> Result<Vector6<f64>> {
    let lu = a.lu();
    let x = lu.solve(b).ok_or(CableError::Singular { what })?;
    let scale = a.amax() * x.amax();
    let res = (a * x - b).amax();
    if !x.iter().all(|v| v.is_finite()) || res > 1e-8 * (scale + b.amax()) {
        return Err(CableError::Singular { what });
    }
    Ok(x)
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
    let m = columns.len();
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
        .iter()
        .enumerate()
        .filter(|(k, _)| k % width != m)
        .fold(0.0f64, |a, (_, v)| a.max(v.abs()));
    basis.clear();
    for r in 0..6 {
        // The largest remaining entry, in the rows from r and the columns
        // not yet basic (those rows' entries in basic columns are zero).
        let mut best = (0.0, r, 0);
        for i in r..6 {
            for (j, v) in work[i * width..i * width + m].iter().enumerate() {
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
            for k in 0..width {
                work.swap(r * width + k, i * width + k);
            }
        }
        let pivot = work[r * width + j];
        for k in 0..width {
            work[r * width + k] /= pivot;
        }
        for i in 0..6 {
            if i != r {
                let f = work[i * width + j];
                if f != 0.0 {
                    for k in 0..width {
                        work[i * width + k] -= f * work[r * width + k];
                    }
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
