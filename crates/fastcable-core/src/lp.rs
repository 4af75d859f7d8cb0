//! A small dense linear program in equality form,
//!
//! ```text
//! maximise c^T x   subject to   A x = b,   x >= 0,
//! ```
//!
//! by the two-phase simplex method on a full tableau with Bland's rule (no
//! cycling): phase one drives artificial variables out of a basis of them,
//! phase two maximises from the feasible basis it leaves. Exact to rounding
//! at a vertex; meant for the tens of rows and columns of one robot's
//! tension problems, with the tableau in caller-owned scratch.

/// The answer of [`maximise`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LpOutcome {
    /// The optimum value; the optimal x is in the scratch's `x`.
    Optimal(f64),
    /// The objective grows without bound on the feasible set.
    Unbounded,
    /// No x >= 0 satisfies A x = b.
    Infeasible,
}

/// The tableau and the basis of [`maximise`], reused from call to call.
#[derive(Debug, Clone, Default)]
pub(crate) struct LpScratch {
    tableau: Vec<f64>,
    basis: Vec<usize>,
    /// The optimal x of the last call.
    pub(crate) x: Vec<f64>,
}

impl LpScratch {
    /// Room for `rows` x `cols` problems.
    pub(crate) fn sized(rows: usize, cols: usize) -> Self {
        Self {
            tableau: Vec::with_capacity((rows + 1) * (cols + rows + 1)),
            basis: Vec::with_capacity(rows),
            x: Vec::with_capacity(cols),
        }
    }
}

/// Bound on pivots: far above what Bland's rule needs on these sizes.
const MAX_PIVOTS: usize = 10_000;

/// Maximises `c . x` under `a x = b` (`a` row-major, `rows` x `cols`),
/// `x >= 0`.
pub(crate) fn maximise(a: &[f64], b: &[f64], c: &[f64], rows: usize, cols: usize, s: &mut LpScratch) -> LpOutcome {
    // Columns: x (cols), artificials (rows), right-hand side; rows: the
    // constraints, each scaled to unit largest coefficient and a
    // non-negative right-hand side, then the objective.
    let width = cols + rows + 1;
    let rhs = width - 1;
    s.tableau.clear();
    s.tableau.resize((rows + 1) * width, 0.0);
    s.basis.clear();
    let t = &mut s.tableau;
    for r in 0..rows {
        let row = &a[r * cols..(r + 1) * cols];
        let scale = row
            .iter()
            .fold(b[r].abs(), |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        let sign = if b[r] < 0.0 { -1.0 } else { 1.0 };
        for j in 0..cols {
            t[r * width + j] = sign * row[j] / scale;
        }
        t[r * width + cols + r] = 1.0;
        t[r * width + rhs] = sign * b[r] / scale;
        s.basis.push(cols + r);
    }
    // Phase one: minimise the artificials' sum, i.e. reduced costs
    // d_j = -sum_r t[r][j] over the x columns (as a minimisation).
    let obj = rows * width;
    for j in 0..cols {
        t[obj + j] = -(0..rows).map(|r| t[r * width + j]).sum::<f64>();
    }
    t[obj + rhs] = -(0..rows).map(|r| t[r * width + rhs]).sum::<f64>();
    let tol = 1e-12;
    if !run(t, &mut s.basis, rows, width, cols + rows, tol) {
        return LpOutcome::Infeasible;
    }
    let infeasibility: f64 = s
        .basis
        .iter()
        .enumerate()
        .filter(|(_, &v)| v >= cols)
        .map(|(r, _)| t[r * width + rhs])
        .sum();
    let size = (0..rows).map(|r| t[r * width + rhs].abs()).fold(1.0, f64::max);
    if infeasibility > 1e-9 * size {
        return LpOutcome::Infeasible;
    }
    // Artificials still basic (at zero) leave where their row allows.
    for r in 0..rows {
        if s.basis[r] >= cols {
            if let Some(j) = (0..cols).find(|&j| t[r * width + j].abs() > 1e-9) {
                pivot(t, &mut s.basis, rows, width, r, j);
            }
        }
    }
    // Phase two: minimise -c.x over the x columns only.
    for j in 0..width {
        t[obj + j] = 0.0;
    }
    for j in 0..cols {
        t[obj + j] = -c[j];
    }
    for r in 0..rows {
        let v = s.basis[r];
        let cb = if v < cols { -c[v] } else { 0.0 };
        if cb != 0.0 {
            for j in 0..width {
                t[obj + j] -= cb * t[r * width + j];
            }
        }
    }
    if !run(t, &mut s.basis, rows, width, cols, tol) {
        return LpOutcome::Unbounded;
    }
    s.x.clear();
    s.x.resize(cols, 0.0);
    for r in 0..rows {
        if s.basis[r] < cols {
            s.x[s.basis[r]] = t[r * width + rhs];
        }
    }
    LpOutcome::Optimal(c.iter().zip(&s.x).map(|(c, x)| c * x).sum())
}

/// Simplex iterations on the tableau with entering columns below `enter_below`;
/// false where the objective is unbounded (or the pivot bound is reached).
fn run(t: &mut [f64], basis: &mut [usize], rows: usize, width: usize, enter_below: usize, tol: f64) -> bool {
    let rhs = width - 1;
    let obj = rows * width;
    for _ in 0..MAX_PIVOTS {
        // Bland: the lowest-index column that lowers the objective.
        let Some(j) = (0..enter_below).find(|&j| t[obj + j] < -tol) else {
            return true;
        };
        // The ratio test; ties to the lowest basic index.
        let mut leave: Option<(usize, f64)> = None;
        for r in 0..rows {
            let p = t[r * width + j];
            if p > tol {
                let ratio = t[r * width + rhs] / p;
                let better = match leave {
                    None => true,
                    Some((best, q)) => {
                        let eps = tol * q.abs().max(1.0);
                        ratio < q - eps || (ratio <= q + eps && basis[r] < basis[best])
                    }
                };
                if better {
                    leave = Some((r, ratio));
                }
            }
        }
        let Some((r, _)) = leave else {
            return false;
        };
        pivot(t, basis, rows, width, r, j);
    }
    false
}

/// Makes column `j` basic in row `r`.
fn pivot(t: &mut [f64], basis: &mut [usize], rows: usize, width: usize, r: usize, j: usize) {
    let p = t[r * width + j];
    for k in 0..width {
        t[r * width + k] /= p;
    }
    for i in 0..=rows {
        if i != r {
            let f = t[i * width + j];
            if f != 0.0 {
                for k in 0..width {
                    t[i * width + k] -= f * t[r * width + k];
                }
            }
        }
    }
    basis[r] = j;
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic)]
mod tests {
    use super::*;

    fn solve(a: &[f64], b: &[f64], c: &[f64]) -> (LpOutcome, Vec<f64>) {
        let (rows, cols) = (b.len(), c.len());
        let mut s = LpScratch::sized(rows, cols);
        let out = maximise(a, b, c, rows, cols, &mut s);
        (out, s.x)
    }

    #[test]
    fn a_textbook_optimum() {
        // max x1 + x2, x1 + 2 x2 <= 4, 3 x1 + x2 <= 6 (slacks x3, x4): (1.6, 1.2)
        let a = [1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0];
        let (out, x) = solve(&a, &[4.0, 6.0], &[1.0, 1.0, 0.0, 0.0]);
        let LpOutcome::Optimal(v) = out else { panic!("{out:?}") };
        assert!((v - 2.8).abs() < 1e-12 && (x[0] - 1.6).abs() < 1e-12 && (x[1] - 1.2).abs() < 1e-12);
    }

    #[test]
    fn infeasible_unbounded_and_redundant_rows() {
        // x1 + x2 = -1 with x >= 0
        assert_eq!(solve(&[1.0, 1.0], &[-1.0], &[1.0, 0.0]).0, LpOutcome::Infeasible);
        // max x1 with x1 - x2 = 1
        assert_eq!(solve(&[1.0, -1.0], &[1.0], &[1.0, 0.0]).0, LpOutcome::Unbounded);
        // a row repeated twice over: max x1 with x1 + x2 = 1
        let (out, x) = solve(&[1.0, 1.0, 2.0, 2.0], &[1.0, 2.0], &[1.0, 0.0]);
        assert_eq!(out, LpOutcome::Optimal(1.0));
        assert_eq!(x, vec![1.0, 0.0]);
    }

    #[test]
    fn degenerate_vertices_do_not_cycle() {
        // Beale's cycling example (min -3/4 x4 + 20 x5 - 1/2 x6 + 6 x7 with
        // three rows, x1..x3 the slacks), where the largest-coefficient rule cycles.
        let a = [
            1.0, 0.0, 0.0, 0.25, -8.0, -1.0, 9.0, //
            0.0, 1.0, 0.0, 0.5, -12.0, -0.5, 3.0, //
            0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0,
        ];
        let c = [0.0, 0.0, 0.0, 0.75, -20.0, 0.5, -6.0];
        let (out, _) = solve(&a, &[0.0, 0.0, 1.0], &c);
        let LpOutcome::Optimal(v) = out else { panic!("{out:?}") };
        assert!((v - 1.25).abs() < 1e-12, "{v}");
    }
}
