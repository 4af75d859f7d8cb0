//! A small dense linear program in equality form,
//!
//! ```text
//! maximise c^T x   subject to   A x = b,   x >= 0,
//! ```
//!
//! by the two-phase simplex method on a full tableau, Dantzig's rule then
//! Bland's (no cycling): phase one drives artificial variables out of a basis of them,
//! phase two maximises from the feasible basis it leaves. The textbook
//! ratio test, or Harris's where the textbook's optimum fails its
//! certificate (see [`maximise_free`]). Exact to rounding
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
    /// The simplex ended at a point that misses a row (rounding on an
    /// ill-conditioned program): no answer, rather than a wrong one.
    Failed,
}

/// What [`maximise_free`] proves of the optimum it returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Proof {
    /// A vertex the simplex ended at, meeting every row: the optimum but
    /// for a tableau ruined by rounding (enough for a step of a method that
    /// checks its own progress).
    Vertex,
    /// The optimum, by its multipliers (the caller's answer).
    Certified,
}

/// The tableau and the basis of [`maximise`], reused from call to call.
#[derive(Debug, Clone, Default)]
pub(crate) struct LpScratch {
    tableau: Vec<f64>,
    basis: Vec<usize>,
    /// Each row's factor into the tableau (its sign over its scale).
    row_factor: Vec<f64>,
    /// The optimal x of the last call.
    pub(crate) x: Vec<f64>,
    /// The optimal multipliers of the last call's rows (the dual's solution).
    pub(crate) y: Vec<f64>,
    /// The last call's optimal basis (a warm start).
    optimal: Vec<usize>,
    /// The equality form of [`maximise_free`]'s problem.
    dual_a: Vec<f64>,
    dual_c: Vec<f64>,
    /// An n x (n + 1) system of [`maximise_free`]'s answer.
    square: Vec<f64>,
}

impl LpScratch {
    /// Room for `rows` x `cols` problems.
    pub(crate) fn sized(rows: usize, cols: usize) -> Self {
        Self {
            tableau: Vec::with_capacity((rows + 1) * (cols + rows + 1)),
            basis: Vec::with_capacity(rows),
            row_factor: Vec::with_capacity(rows),
            x: Vec::with_capacity(cols),
            y: Vec::with_capacity(rows),
            optimal: Vec::with_capacity(rows),
            dual_a: Vec::new(),
            dual_c: Vec::new(),
            square: Vec::new(),
        }
    }

    /// The last call's optimal basis: for [`maximise_free`], the n rows
    /// that hold as equalities at its optimum.
    pub(crate) fn optimal_basis(&self) -> &[usize] {
        &self.optimal
    }

    /// The last optimal basis' rows and their multipliers (the objective's
    /// gain per unit each row's bound is relaxed): `g_B^T y = c` for the
    /// program `g x <= h` of [`maximise_free`] (`g` row-major, n columns);
    /// `None` where the basis is not n of its rows or is singular.
    pub(crate) fn optimal_multipliers(&mut self, g: &[f64], c: &[f64], n: usize) -> Option<(&[usize], &[f64])> {
        if self.optimal.len() != n || self.optimal.iter().any(|&j| (j + 1) * n > g.len()) {
            return None;
        }
        let mut a = std::mem::take(&mut self.dual_a);
        let solved = basis_multipliers(g, c, n, &self.optimal, &mut a);
        self.y.clear();
        self.y.extend((0..n).map(|r| a[r * (n + 1) + n]));
        self.dual_a = a;
        solved.then_some((&self.optimal[..], &self.y[..]))
    }

    /// Sets the basis a warm start begins from (for [`maximise_free`], n of
    /// its rows), in place of the last call's.
    pub(crate) fn set_warm_basis(&mut self, rows: &[usize]) {
        self.optimal.clear();
        self.optimal.extend_from_slice(rows);
    }
}

/// How far (of a row's scale) [`maximise_free`]'s answer may miss a row
/// before it is [`LpOutcome::Failed`]: above the rounding of ill-conditioned
/// programs, far below a wrong vertex.
const FAILED_BEYOND: f64 = 1e-6;

/// How far below zero (of the largest) a multiplier of the rows of the optimal
/// basis may be and still certify [`maximise_free`]'s optimum.
const MULTIPLIER_ROUNDING: f64 = 1e-9;

/// Bound on pivots: far above what Bland's rule needs on these sizes.
const MAX_PIVOTS: usize = 10_000;

/// Pivots by Dantzig's rule before Bland's takes over.
const DANTZIG_PIVOTS: usize = 50;

/// Maximises `c . x` under `a x = b` (`a` row-major, `rows` x `cols`),
/// `x >= 0`, the leaving rows by `ratio`; `warm`: from the last call's
/// optimal basis (of a problem of the same shape) where it is still
/// feasible, which skips phase one.
#[allow(clippy::too_many_arguments)]
fn maximise(
    a: &[f64],
    b: &[f64],
    c: &[f64],
    rows: usize,
    cols: usize,
    s: &mut LpScratch,
    warm: bool,
    ratio: RatioTest,
) -> LpOutcome {
    let width = cols + rows + 1;
    let rhs = width - 1;
    let obj = rows * width;
    let tol = 1e-12;
    let mut started = false;
    if warm && s.optimal.len() == rows && s.optimal.iter().all(|&j| j < cols) {
        fill_tableau(a, b, rows, cols, s);
        started = enter_basis(s, rows, width);
    }
    if !started {
        fill_tableau(a, b, rows, cols, s);
        let t = &mut s.tableau;
        // Phase one: minimise the artificials' sum, i.e. reduced costs
        // d_j = -sum_r t[r][j] over the x columns (as a minimisation).
        for j in 0..cols {
            t[obj + j] = -(0..rows).map(|r| t[r * width + j]).sum::<f64>();
        }
        t[obj + rhs] = -(0..rows).map(|r| t[r * width + rhs]).sum::<f64>();
        if !run(t, &mut s.basis, rows, width, cols + rows, tol, Phase::One, ratio) {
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
    }
    let t = &mut s.tableau;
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
    let cost_scale = c.iter().fold(1.0, |m: f64, v| m.max(v.abs()));
    if !run(t, &mut s.basis, rows, width, cols, tol * cost_scale, Phase::Two, ratio) {
        return LpOutcome::Unbounded;
    }
    s.x.clear();
    s.x.resize(cols, 0.0);
    for r in 0..rows {
        if s.basis[r] < cols {
            s.x[s.basis[r]] = t[r * width + rhs];
        }
    }
    s.optimal.clear();
    s.optimal.extend_from_slice(&s.basis);
    // The multipliers: the artificial columns' reduced costs are those of
    // the tableau's rows, c_B B^-1, undone by each row's factor.
    s.y.clear();
    s.y.extend((0..rows).map(|r| t[obj + cols + r] * s.row_factor[r]));
    LpOutcome::Optimal(c.iter().zip(&s.x).map(|(c, x)| c * x).sum())
}

/// Maximises `c . x` over free `x` (n,) under `g x <= h` (`g` row-major,
/// p x n), through its dual `min h . y  s.t.  g^T y = c, y >= 0`: a tableau
/// of n rows, however many the constraints (the cheap form for a few
/// variables under many inequalities). The optimal x goes into the
/// scratch's `x` (the dual's multipliers), the constraints' multipliers
/// into `y`; `warm` as for [`maximise`]. An optimum whose x misses a row
/// by more than [`FAILED_BEYOND`] of the row's scale is
/// [`LpOutcome::Failed`]. For [`Proof::Certified`], one whose rows held as
/// equalities have a negative multiplier (a vertex, not the optimum) is
/// solved again with Harris's ratio test, whose answer replaces it where
/// it is certified (every row met, no multiplier negative).
#[allow(clippy::too_many_arguments)]
pub(crate) fn maximise_free(
    g: &[f64],
    h: &[f64],
    c: &[f64],
    p: usize,
    n: usize,
    s: &mut LpScratch,
    warm: bool,
    proof: Proof,
) -> LpOutcome {
    if warm {
        if let Some(value) = still_optimal(g, h, c, p, n, s) {
            return LpOutcome::Optimal(value);
        }
    }
    let mut a = std::mem::take(&mut s.dual_a);
    let mut cost = std::mem::take(&mut s.dual_c);
    // Each constraint scaled to its largest coefficient (the dual's columns
    // then of one size; the primal's solution is unchanged).
    cost.clear();
    cost.extend(g[..p * n].chunks_exact(n).map(|row| {
        let m = row.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        if m > 0.0 {
            1.0 / m
        } else {
            1.0
        }
    }));
    a.clear();
    a.resize(n * p, 0.0);
    for (j, (row, scale)) in g[..p * n].chunks_exact(n).zip(&cost).enumerate() {
        for (r, v) in row.iter().enumerate() {
            a[r * p + j] = v * scale;
        }
    }
    for (c, h) in cost.iter_mut().zip(&h[..p]) {
        *c *= -h;
    }
    // The textbook ratio test; where its vertex has a negative multiplier
    // (a tiny pivot ruined the tableau), Harris's, taken where it
    // certifies its optimum.
    let outcome = match maximise(&a, c, &cost, n, p, s, warm, RatioTest::Smallest) {
        LpOutcome::Optimal(_) => match primal_of_dual(g, h, c, p, n, s, proof) {
            Certified::Yes(value) => LpOutcome::Optimal(value),
            Certified::MissesRows => LpOutcome::Failed,
            Certified::NegativeMultipliers(value) => {
                // The textbook's answer stands where Harris's does not
                // certify its own: the same vertex as always.
                let textbook = (s.x.clone(), s.y.clone(), s.basis.clone(), s.optimal.clone());
                let harris = maximise(&a, c, &cost, n, p, s, false, RatioTest::Harris);
                let certified =
                    matches!(harris, LpOutcome::Optimal(_)).then(|| primal_of_dual(g, h, c, p, n, s, proof));
                match certified {
                    Some(Certified::Yes(better)) => LpOutcome::Optimal(better),
                    _ => {
                        (s.x, s.y, s.basis, s.optimal) = textbook;
                        LpOutcome::Optimal(value)
                    }
                }
            }
        },
        other => primal_of(other),
    };
    s.dual_a = a;
    s.dual_c = cost;
    outcome
}

/// The outcome of [`maximise_free`] where its dual has no optimum.
fn primal_of(dual: LpOutcome) -> LpOutcome {
    match dual {
        // No y: the primal is unbounded (or infeasible too, which a
        // caller's bounded, feasible problems exclude).
        LpOutcome::Infeasible => LpOutcome::Unbounded,
        LpOutcome::Unbounded => LpOutcome::Infeasible,
        other => other,
    }
}

/// What [`primal_of_dual`] makes of the dual's optimum.
enum Certified {
    /// x meets every row and the multipliers are non-negative: the optimum.
    Yes(f64),
    /// x meets every row, but a multiplier is negative: a vertex of this
    /// value, not the optimum.
    NegativeMultipliers(f64),
    /// x misses a row.
    MissesRows,
}

/// The primal answer of [`maximise_free`] from its dual's optimal tableau
/// (in the scratch), into the scratch's `x`: certified where x meets every
/// row and, where the dual's basis is n of the rows, their multipliers
/// from `g_B^T y = c` are non-negative (unchecked for [`Proof::Vertex`]).
fn primal_of_dual(g: &[f64], h: &[f64], c: &[f64], p: usize, n: usize, s: &mut LpScratch, proof: Proof) -> Certified {
    // The dual's multipliers pi solve min c . pi, g pi >= -h: x = -pi.
    // Where the dual's basis is n of the rows, x solves those rows as
    // equalities, to the rounding of that n x n solve rather than of the
    // tableau's reduced costs.
    std::mem::swap(&mut s.x, &mut s.y);
    for v in &mut s.x {
        *v = -*v;
    }
    let mut certified = true;
    if s.basis.iter().all(|&j| j < p) {
        let mut a = std::mem::take(&mut s.square);
        a.clear();
        for &j in &s.basis {
            a.extend_from_slice(&g[j * n..(j + 1) * n]);
            a.push(h[j]);
        }
        // Kept where it meets every constraint (a near-singular basis
        // solved to rubbish does not).
        if solve_square(&mut a, n) {
            s.y.clear();
            s.y.extend((0..n).map(|r| a[r * (n + 1) + n]));
            if feasible(g, h, &s.y, p, n) {
                std::mem::swap(&mut s.x, &mut s.y);
            }
        }
        // The multipliers of the basis' rows: a negative one is a row whose
        // relaxation gains, so the vertex is not the optimum the tableau
        // claims.
        if proof == Proof::Certified && basis_multipliers(g, c, n, &s.basis, &mut a) {
            let rows = (0..n).map(|r| a[r * (n + 1) + n]);
            let size = rows.clone().fold(0.0, |m: f64, v| m.max(v.abs()));
            certified = rows.into_iter().all(|v| v >= -MULTIPLIER_ROUNDING * size);
        }
        s.square = a;
    }
    let value = c.iter().zip(&s.x).map(|(c, x)| c * x).sum();
    match (meets_rows(g, h, &s.x, p, n, FAILED_BEYOND), certified) {
        (false, _) => Certified::MissesRows,
        (true, true) => Certified::Yes(value),
        (true, false) => Certified::NegativeMultipliers(value),
    }
}

/// The last optimal basis of [`maximise_free`] (n of the rows) checked on
/// this problem: x solving its rows as equalities, optimal where it meets
/// every row (the dual's reduced costs) and the rows' multipliers y, from
/// `g_B^T y = c`, are non-negative (the dual's basic solution feasible).
/// Then x is what the simplex started from that basis would return, at the
/// cost of two n x n solves; `None` sends the problem to the simplex.
fn still_optimal(g: &[f64], h: &[f64], c: &[f64], p: usize, n: usize, s: &mut LpScratch) -> Option<f64> {
    if s.optimal.len() != n || s.optimal.iter().any(|&j| j >= p) {
        return None;
    }
    let mut a = std::mem::take(&mut s.dual_a);
    a.clear();
    for &j in &s.optimal {
        a.extend_from_slice(&g[j * n..(j + 1) * n]);
        a.push(h[j]);
    }
    let mut x = std::mem::take(&mut s.y);
    x.clear();
    let primal = solve_square(&mut a, n) && {
        x.extend((0..n).map(|r| a[r * (n + 1) + n]));
        feasible(g, h, &x, p, n)
    };
    let dual = primal && basis_multipliers(g, c, n, &s.optimal, &mut a) && (0..n).all(|r| a[r * (n + 1) + n] >= 0.0);
    s.dual_a = a;
    if dual {
        std::mem::swap(&mut s.x, &mut x);
        s.y = x;
        s.basis.clear();
        s.basis.extend_from_slice(&s.optimal);
        Some(c.iter().zip(&s.x).map(|(c, x)| c * x).sum())
    } else {
        s.y = x;
        None
    }
}

/// The multipliers y of the rows `basis` (n of `g`'s, n columns) at the
/// vertex where they hold, `g_B^T y = c`, solved in `a` (n x (n + 1),
/// row-major: y in its last column); false where singular.
fn basis_multipliers(g: &[f64], c: &[f64], n: usize, basis: &[usize], a: &mut Vec<f64>) -> bool {
    a.clear();
    for r in 0..n {
        a.extend(basis.iter().map(|&j| g[j * n + r]));
        a.push(c[r]);
    }
    solve_square(a, n)
}

/// Whether `x` meets `g x <= h` to rounding.
fn feasible(g: &[f64], h: &[f64], x: &[f64], p: usize, n: usize) -> bool {
    // The common sizes with n known to the compiler (its loops unrolled).
    match n {
        2 => meets_rows(g, h, x, p, 2, 1e-9),
        3 => meets_rows(g, h, x, p, 3, 1e-9),
        4 => meets_rows(g, h, x, p, 4, 1e-9),
        _ => meets_rows(g, h, x, p, n, 1e-9),
    }
}

/// Whether `x` meets every row of `g x <= h` to `tol` of the row's scale.
#[inline(always)]
fn meets_rows(g: &[f64], h: &[f64], x: &[f64], p: usize, n: usize, tol: f64) -> bool {
    (0..p).all(|j| {
        let row = &g[j * n..(j + 1) * n];
        let (v, size) = row
            .iter()
            .zip(x)
            .fold((0.0, h[j].abs()), |(v, size), (a, x)| (v + a * x, size + (a * x).abs()));
        v <= h[j] + tol * size
    })
}

/// Solves the n x n system in `a` (row-major, n x (n + 1) with the
/// right-hand side as the last column) in place by Gaussian elimination
/// with partial pivoting: the solution ends in the last column. False for a
/// singular system.
fn solve_square(a: &mut [f64], n: usize) -> bool {
    // The common sizes with n known to the compiler (its loops unrolled).
    match n {
        2 => gauss_jordan(a, 2),
        3 => gauss_jordan(a, 3),
        4 => gauss_jordan(a, 4),
        _ => gauss_jordan(a, n),
    }
}

/// [`solve_square`]'s elimination.
#[inline(always)]
fn gauss_jordan(a: &mut [f64], n: usize) -> bool {
    let w = n + 1;
    let Some(a) = a.get_mut(..n * w) else {
        return false;
    };
    for col in 0..n {
        // The last row of the largest |entry| in the column, rows col..
        let mut p = col;
        let mut largest = a[col * w + col].abs();
        for i in col + 1..n {
            let v = a[i * w + col].abs();
            if v >= largest {
                (p, largest) = (i, v);
            }
        }
        let pivot = a[p * w + col];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        if p != col {
            let (upper, lower) = a.split_at_mut(p * w);
            upper[col * w..(col + 1) * w].swap_with_slice(&mut lower[..w]);
        }
        let (before, rest) = a.split_at_mut(col * w);
        let (row, after) = rest.split_at_mut(w);
        for v in &mut row[col..] {
            *v /= pivot;
        }
        for other in before.chunks_exact_mut(w).chain(after.chunks_exact_mut(w)) {
            let f = other[col];
            if f != 0.0 {
                for (o, r) in other[col..].iter_mut().zip(&row[col..]) {
                    *o -= f * r;
                }
            }
        }
    }
    a.iter().all(|v| v.is_finite())
}

/// The tableau of `a x = b` with an artificial basis: columns x (cols),
/// artificials (rows), right-hand side; rows the constraints, each scaled
/// to unit largest coefficient and a non-negative right-hand side, then the
/// objective (zero).
fn fill_tableau(a: &[f64], b: &[f64], rows: usize, cols: usize, s: &mut LpScratch) {
    let width = cols + rows + 1;
    let rhs = width - 1;
    s.tableau.clear();
    s.tableau.resize((rows + 1) * width, 0.0);
    s.basis.clear();
    s.row_factor.clear();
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
        s.row_factor.push(sign / scale);
    }
}

/// Pivots the last optimal basis into the fresh tableau; whether it is a
/// feasible basis there (else the tableau is left to be rebuilt).
fn enter_basis(s: &mut LpScratch, rows: usize, width: usize) -> bool {
    let rhs = width - 1;
    for k in 0..rows {
        let j = s.optimal[k];
        let t = &s.tableau;
        let best = (0..rows)
            .filter(|&r| s.basis[r] >= width - 1 - rows)
            .max_by(|&p, &q| t[p * width + j].abs().total_cmp(&t[q * width + j].abs()));
        match best {
            Some(r) if s.tableau[r * width + j].abs() > 1e-9 => pivot(&mut s.tableau, &mut s.basis, rows, width, r, j),
            _ => return false,
        }
    }
    let t = &mut s.tableau;
    for r in 0..rows {
        let v = t[r * width + rhs];
        if v < -1e-12 {
            return false;
        }
        t[r * width + rhs] = v.max(0.0);
    }
    true
}

/// Which phase a simplex run is in.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Bounded below by zero: a descent with no blocking row is rounding.
    One,
    /// A descent with no blocking row is an unbounded objective.
    Two,
}

/// Simplex iterations on the tableau with entering columns below
/// `enter_below`, reduced costs below `-descent` as descents and the
/// leaving row by `ratio`; false where the objective is unbounded (or the
/// pivot bound is reached).
#[allow(clippy::too_many_arguments)]
fn run(
    t: &mut [f64],
    basis: &mut [usize],
    rows: usize,
    width: usize,
    enter_below: usize,
    descent: f64,
    phase: Phase,
    ratio: RatioTest,
) -> bool {
    let obj = rows * width;
    'pivots: for count in 0..MAX_PIVOTS {
        // Dantzig's rule (the steepest reduced cost) first, Bland's (the
        // lowest index, which cannot cycle) after DANTZIG_PIVOTS pivots.
        let bland = count >= DANTZIG_PIVOTS;
        let mut skipped = 0usize;
        loop {
            let mut entering: Option<(usize, f64)> = None;
            for j in 0..enter_below {
                let d = t[obj + j];
                if d < -descent && !skipped_has(skipped, j) && entering.is_none_or(|(_, e)| d < e) {
                    entering = Some((j, d));
                    if bland {
                        break;
                    }
                }
            }
            let Some((j, _)) = entering else {
                return true;
            };
            let leave = match ratio {
                RatioTest::Smallest => smallest_ratio(t, basis, rows, width, j),
                RatioTest::Harris => harris_ratio(t, basis, rows, width, j),
            };
            match (leave, phase) {
                (Some(r), _) => {
                    pivot(t, basis, rows, width, r, j);
                    continue 'pivots;
                }
                // A descent in phase one with no blocking row is rounding:
                // the next candidate (at most 64 remembered).
                (None, Phase::One) if j < 64 && skipped.count_ones() < 64 => skipped |= 1 << j,
                (None, Phase::One) => return true,
                (None, Phase::Two) => return false,
            }
        }
    }
    false
}

/// Which row leaves the basis for an entering column.
#[derive(Clone, Copy, PartialEq, Eq)]
enum RatioTest {
    /// The textbook test, [`smallest_ratio`].
    Smallest,
    /// Harris's two-pass test, [`harris_ratio`].
    Harris,
}

/// Pivot entries at or below this are never pivots (the tableau's rows
/// start at unit largest entry).
const PIVOT_FLOOR: f64 = 1e-12;

/// How far (of the unit-scaled right-hand side) a basic variable may go
/// below zero in [`harris_ratio`]'s step, in exchange for a larger pivot.
const HARRIS_SLACK: f64 = 1e-9;

/// The leaving row of entering column `j` by the textbook ratio test: the
/// smallest rhs_r / p_r over the pivot entries p_r > 0, ties to the lowest
/// basic index (Bland's rule needs it so).
fn smallest_ratio(t: &[f64], basis: &[usize], rows: usize, width: usize, j: usize) -> Option<usize> {
    let rhs = width - 1;
    let mut leave: Option<(usize, f64)> = None;
    for r in 0..rows {
        let p = t[r * width + j];
        if p > PIVOT_FLOOR {
            let ratio = t[r * width + rhs] / p;
            let better = match leave {
                None => true,
                Some((best, q)) => {
                    let eps = PIVOT_FLOOR * q.abs().max(1.0);
                    ratio < q - eps || (ratio <= q + eps && basis[r] < basis[best])
                }
            };
            if better {
                leave = Some((r, ratio));
            }
        }
    }
    leave.map(|(r, _)| r)
}

/// The leaving row of entering column `j` by Harris's two-pass ratio test:
/// the step bound theta = min (rhs_r + delta) / p_r over the pivot entries
/// p_r > 0, then among the rows that block within theta the largest p_r,
/// ties to the lowest basic index. The smallest ratio may sit on a pivot
/// of 1e-12 in a column of 1e3, after which the tableau's right-hand side
/// is off by 1e-2 and an optimum is claimed at a vertex that is not;
/// Harris's test trades that for rows below zero by at most delta.
fn harris_ratio(t: &[f64], basis: &[usize], rows: usize, width: usize, j: usize) -> Option<usize> {
    let rhs = width - 1;
    let theta = (0..rows)
        .filter(|&r| t[r * width + j] > PIVOT_FLOOR)
        .map(|r| (t[r * width + rhs].max(0.0) + HARRIS_SLACK) / t[r * width + j])
        .fold(f64::INFINITY, f64::min);
    let mut leave: Option<(usize, f64)> = None;
    for r in 0..rows {
        let p = t[r * width + j];
        if p > PIVOT_FLOOR && t[r * width + rhs].max(0.0) / p <= theta {
            let better = leave.is_none_or(|(best, q)| p > q || (p == q && basis[r] < basis[best]));
            if better {
                leave = Some((r, p));
            }
        }
    }
    leave.map(|(r, _)| r)
}

/// Whether column `j` is in the bit set `skipped` (columns below 64 only).
fn skipped_has(skipped: usize, j: usize) -> bool {
    j < 64 && skipped & (1 << j) != 0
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

    /// [`maximise_free`] with its optimum certified.
    fn certified(g: &[f64], h: &[f64], c: &[f64], p: usize, n: usize, s: &mut LpScratch, warm: bool) -> LpOutcome {
        maximise_free(g, h, c, p, n, s, warm, Proof::Certified)
    }

    fn solve(a: &[f64], b: &[f64], c: &[f64]) -> (LpOutcome, Vec<f64>) {
        let (rows, cols) = (b.len(), c.len());
        let mut s = LpScratch::sized(rows, cols);
        let out = maximise(a, b, c, rows, cols, &mut s, false, RatioTest::Smallest);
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

    /// The multipliers of the rows: the textbook problem's are (0.4, 0.2)
    /// (the objective's gradient as a combination of the binding rows).
    #[test]
    fn multipliers_of_the_rows() {
        let a = [1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0];
        let mut s = LpScratch::sized(2, 4);
        let out = maximise(
            &a,
            &[4.0, 6.0],
            &[1.0, 1.0, 0.0, 0.0],
            2,
            4,
            &mut s,
            false,
            RatioTest::Smallest,
        );
        assert_eq!(out, LpOutcome::Optimal(2.8));
        assert!(
            (s.y[0] - 0.4).abs() < 1e-12 && (s.y[1] - 0.2).abs() < 1e-12,
            "{:?}",
            s.y
        );
    }

    /// Free variables under inequalities, through the dual: max x + y on
    /// x + 2 y <= 4, 3 x + y <= 6, -x <= 10, -y <= 10 is at (1.6, 1.2); max
    /// t with t <= x, t <= 1 - x (a max-min) at x = 1/2; unbounded and
    /// infeasible problems reported as such.
    #[test]
    fn free_variables_under_inequalities() {
        let mut s = LpScratch::default();
        let g = [1.0, 2.0, 3.0, 1.0, -1.0, 0.0, 0.0, -1.0];
        let out = certified(&g, &[4.0, 6.0, 10.0, 10.0], &[1.0, 1.0], 4, 2, &mut s, false);
        let LpOutcome::Optimal(v) = out else { panic!("{out:?}") };
        assert!((v - 2.8).abs() < 1e-12 && (s.x[0] - 1.6).abs() < 1e-12 && (s.x[1] - 1.2).abs() < 1e-12);
        // variables (x, t): t - x <= 0, t + x <= 1
        let out = certified(&[-1.0, 1.0, 1.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], 2, 2, &mut s, false);
        assert_eq!(out, LpOutcome::Optimal(0.5));
        assert!(
            (s.x[0] - 0.5).abs() < 1e-15 && (s.x[1] - 0.5).abs() < 1e-15,
            "{:?}",
            s.x
        );
        // max x with x <= 1 + y only: unbounded
        let out = certified(&[1.0, -1.0], &[1.0], &[1.0, 0.0], 1, 2, &mut s, false);
        assert_eq!(out, LpOutcome::Unbounded);
        // x <= -1 and -x <= -1: infeasible
        let out = certified(&[1.0, -1.0], &[-1.0, -1.0], &[1.0], 2, 1, &mut s, false);
        assert_eq!(out, LpOutcome::Infeasible);
    }

    /// From the last optimal basis: the same answers as cold, on a problem
    /// moved a little (the basis still optimal), and on one moved so far
    /// that it is not (phase one again).
    #[test]
    fn warm_starts_give_the_cold_answers() {
        let g = [1.0, 2.0, 3.0, 1.0, -1.0, 0.0, 0.0, -1.0];
        for h in [[4.0, 6.0, 10.0, 10.0], [4.1, 5.9, 10.0, 10.0], [-30.0, 6.0, 10.0, 40.0]] {
            let mut cold = LpScratch::default();
            let mut warm = LpScratch::default();
            let first = certified(&g, &[4.0, 6.0, 10.0, 10.0], &[1.0, 1.0], 4, 2, &mut warm, false);
            assert!(matches!(first, LpOutcome::Optimal(_)));
            let a = certified(&g, &h, &[1.0, 1.0], 4, 2, &mut cold, false);
            let b = certified(&g, &h, &[1.0, 1.0], 4, 2, &mut warm, true);
            let (LpOutcome::Optimal(a), LpOutcome::Optimal(b)) = (a, b) else {
                panic!("{a:?} {b:?}")
            };
            assert!(
                (a - b).abs() < 1e-12 && (cold.x[0] - warm.x[0]).abs() < 1e-12,
                "{a} {b}"
            );
        }
    }

    /// The binding rows' multipliers after [`maximise_free`]: on max x + y
    /// under x + 2 y <= 4, 3 x + y <= 6 (and far bounds) the first two rows
    /// bind with (0.4, 0.2); a warm start from a basis set by hand that is
    /// optimal gives the cold answer, one that is not still finds it.
    #[test]
    fn multipliers_and_a_basis_given_by_hand() {
        let g = [1.0, 2.0, 3.0, 1.0, -1.0, 0.0, 0.0, -1.0];
        let h = [4.0, 6.0, 10.0, 10.0];
        let c = [1.0, 1.0];
        let mut s = LpScratch::default();
        assert_eq!(s.optimal_multipliers(&g, &c, 2), None);
        let cold = certified(&g, &h, &c, 4, 2, &mut s, false);
        let (rows, y) = s.optimal_multipliers(&g, &c, 2).unwrap();
        let mut pairs: Vec<(usize, f64)> = rows.iter().copied().zip(y.iter().copied()).collect();
        pairs.sort_by_key(|p| p.0);
        assert_eq!(pairs.iter().map(|p| p.0).collect::<Vec<_>>(), vec![0, 1]);
        assert!(
            (pairs[0].1 - 0.4).abs() < 1e-12 && (pairs[1].1 - 0.2).abs() < 1e-12,
            "{pairs:?}"
        );
        for basis in [[1, 0], [2, 3], [0, 3]] {
            let mut warm = LpScratch::default();
            warm.set_warm_basis(&basis);
            let out = certified(&g, &h, &c, 4, 2, &mut warm, true);
            assert_eq!(out, cold, "{basis:?}");
            assert!(
                (warm.x[0] - 1.6).abs() < 1e-12 && (warm.x[1] - 1.2).abs() < 1e-12,
                "{:?}",
                warm.x
            );
        }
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
