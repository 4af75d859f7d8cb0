//! Tension distribution of redundant robots (m > 6): the tensions T (m,)
//! closest to a preferred set c under the platform's equilibrium and each
//! cable's limits,
//!
//! ```text
//! minimise 1/2 |T - c|^2   subject to   W T = f,   t_min <= T <= t_max,
//! ```
//!
//! W the 6 x m wrench matrix, f the required wrench. `min_norm` is c = 0,
//! `closest_to_mean` the middle of each cable's limits. The problem is a
//! strictly convex QP with one answer. It is solved on its dual: with
//! multipliers lambda (6,), T(lambda) = clip(c + W^T lambda, t_min, t_max)
//! and the concave dual function has gradient f - W T(lambda). Semismooth
//! Newton on it (the generalised Hessian is W_F W_F^T over the free cables)
//! with an Armijo line search identifies the active set in a few steps and
//! then solves the equilibrium exactly: an active-set method, to machine
//! precision, warm-startable with the last multipliers.

use nalgebra::{Matrix6, Vector6};

use crate::error::{CableError, Result};
use crate::linalg::backtrack;

/// Which tensions a redundant robot prefers (docs/spec.md, "Redundancy").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Distribution {
    /// Minimise the sum of squared tensions.
    #[default]
    MinNorm,
    /// Minimise the sum of squared distances from the middle of each cable's limits.
    ClosestToMean,
}

/// Where a cable's tension sits: -1 at its lower limit, +1 at its upper, 0 between.
pub type Active = i8;

/// The answer of the distribution QP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpReport {
    /// Newton steps on the dual.
    pub iterations: u32,
    /// |W T - f|, scaled by |f| (dimensionless).
    pub residual: f64,
}

/// Solves the distribution QP into `t` (m,) and `active` (m,), starting
/// from (and updating) the multipliers `lambda`.
///
/// `columns` are the m columns of W; `preferred` c, `lower` and `upper` the
/// per-cable targets and limits (N).
///
/// # Errors
/// [`CableError::SlackCable`] naming the cable most beyond its limits when no
/// admissible distribution exists (the dual grows without bound), or
/// [`CableError::NotConverged`] after `max_iterations` steps.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    columns: &[Vector6<f64>],
    wrench: &Vector6<f64>,
    preferred: &[f64],
    lower: &[f64],
    upper: &[f64],
    lambda: &mut Vector6<f64>,
    max_iterations: u32,
    t: &mut [f64],
    active: &mut [Active],
) -> Result<QpReport> {
    let n = columns.len();
    let (preferred, lower, upper) = (&preferred[..n], &lower[..n], &upper[..n]);
    let (t, active) = (&mut t[..n], &mut active[..n]);
    let scale = wrench
        .norm()
        .max(columns.iter().map(|c| c.norm()).fold(0.0, f64::max) * 1.0)
        .max(1e-300);
    let tension_scale = preferred
        .iter()
        .chain(lower)
        .chain(upper.iter().filter(|u| u.is_finite()))
        .fold(wrench.norm(), |a, b| a.max(b.abs()));
    // The primal point, its residual f - W T, the dual value at lambda, and
    // the rounding tolerance of that residual: relative to the size of the
    // terms it sums, |f| + sum |W_i| |T_i|, where a free T_i = c_i + W_i^T
    // lambda counts as max(|T_i|, |c_i|) (it may be the small difference of
    // large terms; a clamped one is its bound).
    let primal = |lambda: &Vector6<f64>, t: &mut [f64], active: &mut [Active]| -> (Vector6<f64>, f64, f64) {
        let mut g = *wrench;
        let mut value = lambda.dot(wrench);
        let mut size = wrench.amax();
        for i in 0..n {
            let pull = columns[i].dot(lambda);
            let raw = preferred[i] + pull;
            let (v, a) = if raw <= lower[i] {
                (lower[i], -1)
            } else if raw >= upper[i] {
                (upper[i], 1)
            } else {
                (raw, 0)
            };
            t[i] = v;
            active[i] = a;
            g -= columns[i] * v;
            size += columns[i].amax()
                * if a == 0 {
                    raw.abs().max(preferred[i].abs())
                } else {
                    v.abs()
                };
            // Lagrangian at the box minimiser: 1/2 (v - c)^2 - lambda . W_i v
            value += 0.5 * (v - preferred[i]).powi(2) - pull * v;
        }
        (g, value, 1e-13 * size)
    };
    let (mut g, mut value, mut tol) = primal(lambda, t, active);
    let mut iterations = 0;
    while g.norm() > tol {
        if iterations >= max_iterations || !value.is_finite() || lambda.norm() > 1e12 * (1.0 + tension_scale) {
            return Err(infeasible(
                t,
                active,
                preferred,
                columns,
                lambda,
                iterations,
                g.norm() / scale,
            ));
        }
        iterations += 1;
        // Generalised Hessian over the free cables, regularised where fewer
        // than six independent ones are free.
        let mut h = Matrix6::zeros();
        for i in 0..n {
            if active[i] == 0 {
                h += columns[i] * columns[i].transpose();
            }
        }
        // Exact where six well-conditioned free cables span the wrench (one
        // step then solves the equilibrium to rounding), regularised where not.
        let trace = h.trace();
        let reg = 1e-12 * trace.max(1.0);
        let d = h
            .cholesky()
            .filter(|c| c.l_dirty().diagonal().min().powi(2) > 1e-10 * trace)
            .or_else(|| (h + Matrix6::identity() * reg).cholesky())
            .map(|c| c.solve(&g))
            .unwrap_or(g);
        let slope = g.dot(&d);
        // At the rounding floor the dual's change is noise: no shorter step
        // can do better than the full one.
        let tries = if g.norm() <= 1e3 * tol { 1 } else { 60 };
        let accepted = backtrack(1.0, tries, |alpha| {
            let trial = *lambda + d * alpha;
            let (tg, tv, ttol) = primal(&trial, t, active);
            // The dual is concave with gradient g: ascend it.
            let take = tv.is_finite() && (tv >= value + 1e-4 * alpha * slope || tg.norm() <= ttol);
            if take {
                (*lambda, g, value, tol) = (trial, tg, tv, ttol);
            }
            take
        });
        if accepted.is_none() {
            // Recompute the primal at the unchanged multipliers.
            let (tg, _, ttol) = primal(lambda, t, active);
            if tg.norm() <= 1e3 * ttol {
                g = tg;
                break;
            }
            return Err(infeasible(
                t,
                active,
                preferred,
                columns,
                lambda,
                iterations,
                tg.norm() / scale,
            ));
        }
    }
    Ok(QpReport {
        iterations,
        residual: g.norm() / wrench.norm().max(1e-300),
    })
}

/// The error of a distribution that cannot be held: the cable pushed
/// furthest beyond its limits by the multipliers, or non-convergence.
fn infeasible(
    t: &[f64],
    active: &[Active],
    preferred: &[f64],
    columns: &[Vector6<f64>],
    lambda: &Vector6<f64>,
    iterations: u32,
    residual: f64,
) -> CableError {
    let worst = (0..t.len())
        .filter(|&i| active[i] != 0)
        .map(|i| (i, (preferred[i] + columns[i].dot(lambda) - t[i]).abs()))
        .fold(None, |best: Option<(usize, f64)>, (i, v)| match best {
            Some((_, b)) if b >= v => best,
            _ => Some((i, v)),
        });
    match worst {
        Some((cable, _)) => CableError::SlackCable {
            cable,
            tension: preferred[cable] + columns[cable].dot(lambda),
        },
        None => CableError::NotConverged { iterations, residual },
    }
}
