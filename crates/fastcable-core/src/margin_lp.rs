//! The max-margin program of a redundant robot,
//!
//! ```text
//! maximise s   over the tensions T (m,) and s   subject to
//!     sum_i w_i T_i = f,      l_i + a_i s <= T_i <= u_i - b_i s,
//! ```
//!
//! by the dual simplex method on its six equilibrium rows. The line model's
//! margin has every slope a_i = b_i = 1; the catenary's steps (see
//! `feasibility::catenary`) have T_i a cable's lowest tension and b_i its
//! rate over that of its highest. A vertex has m - 5 of the 2 m limits
//! active: each of those cables sits on one of its limits (T_j = l_j + a_j s
//! or u_j - b_j s, affine in s) and the five others with s solve the 6 x 6
//! system
//!
//! ```text
//! sum_{i basic} w_i T_i + a_s s = f - sum_{j at a limit} (l_j or u_j) w_j,
//! a_s = sum_{j at its lower limit} a_j w_j - sum_{j at its upper} b_j w_j,
//! ```
//!
//! so an iteration costs O(m) besides one 6 x 6 inverse, against the dense
//! tableau's O(m^2). The dual is feasible at every iteration: the
//! multiplier of cable j's active limit is s_j y.w_j >= 0 (s_j = +1 at the
//! lower limit, -1 at the upper), y = B^-T e_s. Any five independent
//! columns with each other cable at the limit of the sign of n.w_j, n the
//! normal to the five, make such a start. The cap s <= min_j (u_j - l_j) /
//! (a_j + b_j) (above which cable j's range is empty) keeps a cable at one
//! limit within its other: s reaching it leaves the basis, and six cables
//! then solve the system with s at the cap.
//!
//! Each step makes the most violated limit of a basic cable (or the cap)
//! active and frees the cable whose multiplier reaches zero first; s falls
//! monotonically to the optimum. After [`DANTZIG_STEPS`] steps the choices
//! go to the lowest index (Bland's rule, which cannot cycle); a degenerate
//! or singular basis the steps cannot leave returns
//! [`MarginOutcome::Stalled`] for the caller's dense simplex.

use nalgebra::{Matrix6, Vector6};

/// The answer of [`max_margin`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum MarginOutcome {
    /// The optimal margin s; the tensions are in the scratch's `tensions`.
    Optimal(f64),
    /// No tensions balance the platform (the wrench matrix is rank deficient).
    Infeasible,
    /// A singular basis or the step bound: the dense simplex decides.
    Stalled,
}

/// Where a cable is in the current basis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Place {
    /// Free: solved by the system.
    Basic,
    /// At its lower limit, T = l + s.
    Lower,
    /// At its upper limit, T = u - s.
    Upper,
}

impl Place {
    /// The limit's direction into the cable's range (+1 lower, -1 upper).
    fn sign(self) -> f64 {
        match self {
            Place::Upper => -1.0,
            _ => 1.0,
        }
    }
}

/// The basis and the tensions of [`max_margin`], reused from call to call.
#[derive(Debug, Clone, Default)]
pub(crate) struct MarginScratch {
    place: Vec<Place>,
    /// The basic cables in the system's column order (5, or 6 with s at
    /// its cap).
    basic: Vec<usize>,
    /// The optimal tensions (N) of the last call.
    pub(crate) tensions: Vec<f64>,
    /// The equilibrium rows' multipliers at the last optimum, y = B^-T e_s
    /// (ds per unit of each row's right-hand side; zero with s at its cap).
    pub(crate) dual: Vector6<f64>,
}

impl MarginScratch {
    /// Each cable's place at the last optimum.
    pub(crate) fn places(&self) -> &[Place] {
        &self.place
    }

    /// The keys of the limits active at the last optimum (2 i for cable
    /// i's lower limit, 2 i + 1 for its upper), in cable order.
    pub(crate) fn active_keys(&self, out: &mut Vec<usize>) {
        out.clear();
        for (i, p) in self.place.iter().enumerate() {
            match p {
                Place::Lower => out.push(2 * i),
                Place::Upper => out.push(2 * i + 1),
                Place::Basic => {}
            }
        }
    }
}

/// The leaving row that stands for s reaching its cap.
const SIGMA: usize = 6;

/// Steps by the steepest violation before Bland's rule.
const DANTZIG_STEPS: usize = 64;

/// Each cable's two limits, `lower + lower_slope s <= T <= upper -
/// upper_slope s` (N, N/N; m each, finite, slopes >= 0 with a positive sum).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits<'a> {
    pub(crate) lower: &'a [f64],
    pub(crate) lower_slope: &'a [f64],
    pub(crate) upper: &'a [f64],
    pub(crate) upper_slope: &'a [f64],
}

/// The max-margin program over columns `w` (m,), the required wrench `f`
/// and the cables' `limits`.
pub(crate) fn max_margin(
    w: &[Vector6<f64>],
    f: &Vector6<f64>,
    limits: Limits<'_>,
    s: &mut MarginScratch,
) -> MarginOutcome {
    let m = w.len();
    let Limits {
        lower,
        lower_slope: ka,
        upper,
        upper_slope: kb,
    } = limits;
    let cap = (0..m)
        .map(|i| (upper[i] - lower[i]) / (ka[i] + kb[i]))
        .fold(f64::INFINITY, f64::min);
    let size = lower.iter().chain(upper).fold(f.norm(), |a, v| a.max(v.abs()));
    let tol = 1e-11 * size;
    if !start(w, s) {
        return MarginOutcome::Infeasible;
    }
    s.tensions.clear();
    s.tensions.resize(m, 0.0);
    let max_steps = 100 + 20 * m;
    let mut x = Vector6::zeros();
    for step in 0..=max_steps {
        let bland = step >= DANTZIG_STEPS;
        let sigma_basic = s.basic.len() == 5;
        // The system: the basic cables' columns, then a_s while s is basic.
        let mut a_s = Vector6::zeros();
        let mut rhs = *f;
        for (j, p) in s.place.iter().enumerate() {
            match p {
                Place::Lower => {
                    a_s += w[j] * ka[j];
                    rhs -= w[j] * lower[j];
                }
                Place::Upper => {
                    a_s -= w[j] * kb[j];
                    rhs -= w[j] * upper[j];
                }
                Place::Basic => {}
            }
        }
        let mut b = Matrix6::zeros();
        for (k, &i) in s.basic.iter().enumerate() {
            b.set_column(k, &w[i]);
        }
        if sigma_basic {
            b.set_column(5, &a_s);
        } else {
            rhs -= a_s * cap;
        }
        let Some(inv) = b.try_inverse() else {
            return MarginOutcome::Stalled;
        };
        x.copy_from(&(inv * rhs));
        let sigma = if sigma_basic { x[5] } else { cap };
        // The most violated limit of a basic cable, or the cap.
        let mut leave: Option<(usize, Place, f64, usize)> = None;
        for (k, &i) in s.basic.iter().enumerate() {
            let t = x[k];
            for (side, g) in [
                (Place::Lower, t - ka[i] * sigma - lower[i]),
                (Place::Upper, upper[i] - t - kb[i] * sigma),
            ] {
                let better = |(_, _, v, j): (usize, Place, f64, usize)| if bland && j != i { i < j } else { g < v };
                if g < -tol && leave.is_none_or(better) {
                    leave = Some((k, side, g, i));
                }
            }
        }
        if leave.is_none() && sigma_basic && sigma - cap > tol {
            leave = Some((SIGMA, Place::Basic, cap - sigma, m));
        }
        let Some((row, side, _, _)) = leave else {
            for (j, p) in s.place.iter().enumerate() {
                s.tensions[j] = match p {
                    Place::Lower => lower[j] + ka[j] * sigma,
                    Place::Upper => upper[j] - kb[j] * sigma,
                    Place::Basic => 0.0,
                };
            }
            for (k, &i) in s.basic.iter().enumerate() {
                s.tensions[i] = x[k];
            }
            s.dual = if sigma_basic {
                inv.row(5).transpose()
            } else {
                Vector6::zeros()
            };
            return MarginOutcome::Optimal(sigma);
        };
        if step == max_steps {
            break;
        }
        // The leaving limit g = g0 + sum_k alpha_k t_k over the nonbasic
        // off-limit steps t_k >= 0: its row of B^-1 (rho^T B^-1, rho the
        // limit's gradient in the basic unknowns), against each column.
        // The violated limit's own slope in s (zero for the cap's row, whose
        // gradient is -e_s).
        let slope = if row == SIGMA {
            0.0
        } else if side == Place::Lower {
            ka[s.basic[row]]
        } else {
            kb[s.basic[row]]
        };
        let mut rho = Vector6::zeros();
        if row == SIGMA {
            rho[5] = -1.0;
        } else {
            rho[row] = side.sign();
            if sigma_basic {
                rho[5] = -slope;
            }
        }
        let pi = inv.transpose() * rho;
        let y = if sigma_basic {
            inv.row(5).transpose()
        } else {
            Vector6::zeros()
        };
        // The cable (or s, below its cap) whose multiplier reaches zero
        // first as the leaving limit's grows: min -d_k / alpha_k over
        // alpha_k > 0, d_k = ds/dt_k <= 0; ties to the larger alpha (the
        // better conditioned basis), under Bland's rule to the lower index.
        let mut enter: Option<(usize, f64, f64)> = None;
        let mut consider = |k: usize, alpha: f64, d: f64| {
            if alpha > 1e-12 {
                let ratio = (-d).max(0.0) / alpha;
                let better = match enter {
                    None => true,
                    Some((_, r, a)) => {
                        let eps = 1e-12 * r.max(1e-300);
                        ratio < r - eps || (!bland && ratio <= r + eps && alpha > a)
                    }
                };
                if better {
                    enter = Some((k, ratio, alpha));
                }
            }
        };
        for (j, p) in s.place.iter().enumerate() {
            if *p != Place::Basic {
                let sign = p.sign();
                consider(j, -sign * pi.dot(&w[j]), -sign * y.dot(&w[j]));
            }
        }
        if !sigma_basic {
            consider(m, pi.dot(&a_s) + slope, -1.0);
        }
        let Some((k, _, _)) = enter else {
            return MarginOutcome::Stalled;
        };
        // The pivot: the leaving cable to its limit (or s to its cap), the
        // entering one (or s) into the system.
        if row == SIGMA {
            // s leaves: the entering cable takes its column.
            s.place[k] = Place::Basic;
            s.basic.push(k);
        } else {
            let i = s.basic[row];
            s.place[i] = side;
            if k == m {
                s.basic.remove(row);
            } else {
                s.place[k] = Place::Basic;
                s.basic[row] = k;
            }
        }
    }
    MarginOutcome::Stalled
}

/// A dual-feasible start: five independent columns (greedy, the largest
/// remainder after projecting out those taken), every other cable at the
/// limit of the sign of n.w_j, n the normal to the five. False where the
/// columns span fewer than six dimensions.
fn start(w: &[Vector6<f64>], s: &mut MarginScratch) -> bool {
    let m = w.len();
    s.place.clear();
    s.place.resize(m, Place::Lower);
    s.basic.clear();
    let mut q: [Vector6<f64>; 6] = [Vector6::zeros(); 6];
    let scale = w.iter().fold(0.0, |a: f64, c| a.max(c.norm()));
    for k in 0..6 {
        let mut best: Option<(usize, f64, Vector6<f64>)> = None;
        for (j, c) in w.iter().enumerate() {
            if s.basic.contains(&j) {
                continue;
            }
            let mut r = *c;
            for qq in &q[..k] {
                r -= qq * qq.dot(&r);
            }
            let n = r.norm();
            if best.as_ref().is_none_or(|b| n > b.1) {
                best = Some((j, n, r));
            }
        }
        let Some((j, n, r)) = best else {
            return false;
        };
        if n <= 1e-10 * scale {
            return false;
        }
        q[k] = r / n;
        if k < 5 {
            s.basic.push(j);
            s.place[j] = Place::Basic;
        }
    }
    // The normal to the five basic columns: the sixth direction.
    let normal = q[5];
    for (j, c) in w.iter().enumerate() {
        if s.place[j] != Place::Basic {
            s.place[j] = if normal.dot(c) >= 0.0 {
                Place::Lower
            } else {
                Place::Upper
            };
        }
    }
    true
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic, clippy::cast_precision_loss)]
mod tests {
    use super::*;
    use crate::lp::{maximise_free, LpOutcome, LpScratch, Proof};
    use proptest::prelude::*;

    /// The same program through the dense simplex on (T, s) with the
    /// equilibrium as two inequalities each.
    fn dense(w: &[Vector6<f64>], f: &Vector6<f64>, limits: Limits<'_>) -> Option<f64> {
        let Limits {
            lower,
            lower_slope,
            upper,
            upper_slope,
        } = limits;
        let m = w.len();
        let n = m + 1;
        let (mut g, mut h) = (Vec::new(), Vec::new());
        for r in 0..6 {
            for sign in [1.0, -1.0] {
                g.extend(w.iter().map(|c| sign * c[r]));
                g.push(0.0);
                h.push(sign * f[r]);
            }
        }
        for i in 0..m {
            let mut row = vec![0.0; n];
            row[i] = -1.0;
            row[m] = lower_slope[i];
            g.extend_from_slice(&row);
            h.push(-lower[i]);
            row[i] = 1.0;
            row[m] = upper_slope[i];
            g.extend_from_slice(&row);
            h.push(upper[i]);
        }
        let mut c = vec![0.0; n];
        c[m] = 1.0;
        let mut s = LpScratch::default();
        match maximise_free(&g, &h, &c, h.len(), n, &mut s, false, Proof::Certified) {
            LpOutcome::Optimal(v) => Some(v),
            _ => None,
        }
    }

    /// A ring robot's columns: m cables from a 20 m circle at 18 m to a
    /// 0.5 m platform circle, at a pose offset (dx, dy) and tilted by `tilt`.
    fn ring(m: usize, dx: f64, dy: f64, tilt: f64) -> Vec<Vector6<f64>> {
        (0..m)
            .map(|i| {
                let th = std::f64::consts::TAU * i as f64 / m as f64;
                let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
                let a = th + 0.3 * sign;
                let anchor = nalgebra::Vector3::new(20.0 * th.cos(), 20.0 * th.sin(), 18.0);
                let r = nalgebra::Vector3::new(0.5 * a.cos(), 0.5 * a.sin(), 0.1 * sign + tilt * a.cos());
                let p = nalgebra::Vector3::new(dx, dy, 8.5) + r;
                let u = (anchor - p).normalize();
                let mo = r.cross(&u);
                Vector6::new(u.x, u.y, u.z, mo.x, mo.y, mo.z)
            })
            .collect()
    }

    fn check(w: &[Vector6<f64>], f: &Vector6<f64>, lower: &[f64], upper: &[f64]) {
        let ones = vec![1.0; w.len()];
        check_sloped(w, f, lower, &ones, upper, &ones);
    }

    fn check_sloped(w: &[Vector6<f64>], f: &Vector6<f64>, lower: &[f64], a: &[f64], upper: &[f64], b: &[f64]) {
        let limits = Limits {
            lower,
            lower_slope: a,
            upper,
            upper_slope: b,
        };
        let mut s = MarginScratch::default();
        let out = max_margin(w, f, limits, &mut s);
        let MarginOutcome::Optimal(v) = out else {
            panic!("{out:?} against {:?}", dense(w, f, limits))
        };
        // Primal: the tensions balance the platform and meet every limit
        // with margin v.
        let sum: Vector6<f64> = w.iter().zip(&s.tensions).map(|(c, t)| c * *t).sum();
        assert!((sum - f).norm() <= 1e-9 * f.norm(), "{sum:?}");
        for (i, t) in s.tensions.iter().enumerate() {
            assert!(
                *t >= lower[i] + a[i] * v - 1e-8 && *t <= upper[i] - b[i] * v + 1e-8,
                "{i}: {t}"
            );
        }
        // Dual: the multipliers of the active limits, mu_j = +-y.w_j, are
        // non-negative, free cables have y.w_i = 0, and they price s at one;
        // then their bound y.f - sum mu^L l + sum mu^U u equals v: a proof
        // of optimality that does not rest on another solver.
        if s.places().iter().filter(|p| **p == Place::Basic).count() == 6 {
            // s at its cap, where some cable's range closes: no s above it
            // is feasible.
            let cap = (0..w.len())
                .map(|i| (upper[i] - lower[i]) / (a[i] + b[i]))
                .fold(f64::INFINITY, f64::min);
            assert!((v - cap).abs() <= 1e-9 * (1.0 + cap.abs()), "{v} at the cap {cap}");
            return;
        }
        let y = s.dual;
        let scale = w.iter().fold(0.0, |m: f64, c| m.max(y.dot(c).abs())).max(1e-300);
        let (mut price, mut bound) = (0.0, y.dot(f));
        for (i, p) in s.places().iter().enumerate() {
            let yw = y.dot(&w[i]);
            match p {
                Place::Lower => {
                    assert!(yw >= -1e-9 * scale, "cable {i} at its lower limit: {yw}");
                    price += a[i] * yw;
                    bound -= yw * lower[i];
                }
                Place::Upper => {
                    assert!(yw <= 1e-9 * scale, "cable {i} at its upper limit: {yw}");
                    price -= b[i] * yw;
                    bound -= yw * upper[i];
                }
                Place::Basic => assert!(yw.abs() <= 1e-9 * scale, "free cable {i}: {yw}"),
            }
        }
        assert!((price - 1.0).abs() <= 1e-9, "s priced at {price}");
        assert!(
            (bound - v).abs() <= 1e-8 * (1.0 + v.abs()),
            "dual bound {bound} against {v}"
        );
        // The dense simplex's optimum, where it has one, is the same.
        if let Some(r) = dense(w, f, limits) {
            assert!((r - v).abs() <= 1e-6 * (1.0 + v.abs()), "{r} against the optimum {v}");
        }
    }

    #[test]
    fn ring_robots_against_the_dense_simplex() {
        for m in [7, 8, 12, 16, 24, 32] {
            let f = Vector6::new(0.0, 0.0, 400.0 * m as f64 * 9.81, 0.0, 0.0, 0.0);
            let lower = vec![50.0; m];
            let upper = vec![5000.0; m];
            for (dx, dy, tilt) in [(0.0, 0.0, 0.0), (0.7, -0.4, 0.02), (-1.0, 1.0, -0.03)] {
                check(&ring(m, dx, dy, tilt), &f, &lower, &upper);
            }
        }
    }

    /// A margin capped by the narrowest cable's half range: one cable's
    /// range is far narrower than the tensions need.
    #[test]
    fn a_margin_at_the_narrowest_range() {
        let m = 8;
        let w = ring(m, 0.2, 0.1, 0.0);
        let f = Vector6::new(0.0, 0.0, 3000.0, 0.0, 0.0, 0.0);
        let mut s = MarginScratch::default();
        // Cable 0 limited to [t0 - 1, t0 + 1] about its tension at the
        // optimum with equal limits: the margin is then 1 N at most.
        let (lower, upper, ones) = (vec![0.0; m], vec![1e4; m], vec![1.0; m]);
        let limits = Limits {
            lower: &lower,
            lower_slope: &ones,
            upper: &upper,
            upper_slope: &ones,
        };
        let MarginOutcome::Optimal(_) = max_margin(&w, &f, limits, &mut s) else {
            panic!()
        };
        let t0 = s.tensions[0];
        let (mut lower, mut upper) = (lower, upper);
        lower[0] = t0 - 1.0;
        upper[0] = t0 + 1.0;
        check(&w, &f, &lower, &upper);
    }

    /// A program whose dense simplex met a pivot of 2e-12 in a column of
    /// 4e3 under the textbook ratio test: its tableau ruined, it claimed an
    /// optimum 33 N below the true one at a vertex whose multipliers are
    /// negative. The certificate refuses it, and Harris's ratio test finds
    /// the optimum.
    #[test]
    fn a_dense_simplex_ruined_by_a_tiny_pivot() {
        let m = 16;
        let f = Vector6::new(0.0, 0.0, 530.036_336_253_083_7 * m as f64 * 9.81, 0.0, 0.0, 0.0);
        let lower = vec![50.0; m];
        let upper: Vec<f64> = (0..m).map(|i| 5000.0 - 30.0 * (i % 4) as f64).collect();
        let a = vec![1.0; m];
        let b: Vec<f64> = (0..m)
            .map(|i| 1.026_061_719_831_303_3 + 0.05 * (i % 3) as f64)
            .collect();
        let w = ring(m, 0.102_975_829_695_257_51, 0.3, 0.036_472_650_904_934_976);
        let limits = Limits {
            lower: &lower,
            lower_slope: &a,
            upper: &upper,
            upper_slope: &b,
        };
        // The dense simplex answers (and check_sloped compares it).
        assert!(dense(&w, &f, limits).is_some());
        check_sloped(&w, &f, &lower, &a, &upper, &b);
    }

    proptest! {
        #[test]
        fn random_programs_against_the_dense_simplex(
            m in 7usize..20,
            dx in -1.5f64..1.5,
            dy in -1.5f64..1.5,
            tilt in -0.05f64..0.05,
            load in 100.0f64..600.0,
            low in 0.0f64..500.0,
            width in 200.0f64..8000.0,
        ) {
            let f = Vector6::new(0.0, 0.0, load * m as f64 * 9.81, 0.0, 0.0, 0.0);
            let lower: Vec<f64> = (0..m).map(|i| low + 10.0 * (i % 3) as f64).collect();
            let upper: Vec<f64> = lower.iter().enumerate().map(|(i, l)| l + width * (1.0 + 0.1 * (i % 2) as f64)).collect();
            check(&ring(m, dx, dy, tilt), &f, &lower, &upper);
        }

        /// Slopes other than one: the catenary's lowest tension against its
        /// highest (the upper slope), and a lower limit without s (a floor).
        #[test]
        fn sloped_limits_against_the_dense_simplex(
            m in 7usize..20,
            dx in -1.5f64..1.5,
            tilt in -0.05f64..0.05,
            load in 100.0f64..600.0,
            slope in 0.8f64..1.2,
            floors in 0usize..4,
        ) {
            let f = Vector6::new(0.0, 0.0, load * m as f64 * 9.81, 0.0, 0.0, 0.0);
            let lower = vec![50.0; m];
            let upper: Vec<f64> = (0..m).map(|i| 5000.0 - 30.0 * (i % 4) as f64).collect();
            let a: Vec<f64> = (0..m).map(|i| if i < floors { 0.0 } else { 1.0 }).collect();
            let b: Vec<f64> = (0..m).map(|i| slope + 0.05 * (i % 3) as f64).collect();
            check_sloped(&ring(m, dx, 0.3, tilt), &f, &lower, &a, &upper, &b);
        }
    }
}
