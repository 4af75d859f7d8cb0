//! Wrench feasibility: by how much a pose's cables can stay inside their
//! tension limits while they hold the platform.
//!
//! The margin of a pose is the largest, over every admissible distribution
//! of the cable forces (for six cables the only one), of the smallest
//! distance of any cable's lowest tension above its t_min and highest
//! tension below its t_max (N); the pose is wrench-feasible where the margin
//! is >= 0, exactly where IK succeeds.
//!
//! * Line model, six cables: the unique tensions T = W^-1 f.
//! * Line model, more: the linear program
//!   `max s  s.t.  W T = f,  t_min + s <= T <= t_max - s`, solved exactly
//!   by the dual simplex on its six equilibrium rows (see
//!   [`crate::margin_lp`]), or with an infinite limit by the dense simplex
//!   (see [`crate::lp`]) in the tensions the equilibrium leaves free.
//! * Catenary, six cables: the catenary IK of the robot without its limits
//!   (the distribution is unique), its lowest and highest tension along
//!   each cable; -inf where no catenary can hold the pose (a cable would
//!   push, or sag to the ground).
//! * Catenary, more cables: the same linear program on the catenary
//!   equations, by sequential linear programming in the cables' lowest
//!   tensions (see [`tension`]), or where that does not settle in their
//!   lengths (see [`catenary`]).

mod catenary;
mod curve;
mod face;
mod merit;
pub(crate) mod slack;
mod tension;

use nalgebra::Vector6;

use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::geometry::line_geometry_into;
use crate::ik::{ik_into, IkSolution};
use crate::lp::{maximise_free, LpOutcome, Proof};
use crate::margin_lp::{max_margin, Limits, MarginOutcome};
use crate::model::{Manipulator, MIN_CABLES};
use crate::options::KinematicsOptions;
use crate::pose::validate_pose;
use crate::pose::Pose;
use crate::statics::{required_wrench, signed_line_tensions, wrench_column};

/// The model with its tension limits lifted (0 to infinity): the catenary
/// margin's IK, whose distribution is unique for six cables.
///
/// # Errors
/// Those of [`Manipulator::new`] (none for a valid model).
pub fn without_limits(model: &Manipulator) -> Result<Manipulator> {
    let cables = model
        .cables()
        .iter()
        .map(|c| c.with_limits(0.0, f64::INFINITY))
        .collect();
    Manipulator::new(cables, model.mass(), model.gravity(), *model.home())?
        .with_ground(model.ground())?
        .loaded(model.external_wrench())
}

/// The robot under each of `wrenches` (force at O', N; moment about O', N m;
/// inertial frame) besides its weight, each with its [`without_limits`]
/// copy; the robot as it is where there are none.
///
/// # Errors
/// [`CableError::InvalidInput`] for a non-finite wrench.
pub fn loads(model: &Manipulator, wrenches: &[Vector6<f64>]) -> Result<Vec<(Manipulator, Manipulator)>> {
    if wrenches.is_empty() {
        return Ok(vec![(model.clone(), without_limits(model)?)]);
    }
    wrenches
        .iter()
        .map(|w| {
            let loaded = model.loaded(w)?;
            let free = without_limits(&loaded)?;
            Ok((loaded, free))
        })
        .collect()
}

/// The smallest margin at pose `q` over `loads` (see [`loads`]: each loaded
/// robot with its [`without_limits`] copy), and the index of the load that
/// sets it (the first of equal ones); `data` is reset before each.
///
/// # Errors
/// Those of [`wrench_margin`].
pub fn worst_margin(
    loads: &[(Manipulator, Manipulator)],
    kind: CableModel,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<(f64, usize)> {
    let mut worst = (f64::INFINITY, 0);
    for (k, (loaded, free)) in loads.iter().enumerate() {
        data.reset();
        let margin = wrench_margin(loaded, free, kind, q, data, opts, out)?;
        if margin < worst.0 || k == 0 {
            worst = (margin, k);
        }
    }
    Ok(worst)
}

/// The smallest distance of tensions (lowest, highest) inside their limits.
pub(crate) fn distance(low: f64, high: f64, t_min: f64, t_max: f64) -> f64 {
    (low - t_min).min(t_max - high)
}

/// The wrench-feasibility margin (N) of pose `q` with cable model `kind`;
/// `free` is [`without_limits`] of `model` (used by the catenary only).
///
/// # Errors
/// [`CableError::InvalidInput`] for a non-finite pose or a platform point on
/// its anchor; [`CableError::Singular`] for a singular wrench matrix; those
/// of the catenary IK other than a slack cable.
pub fn wrench_margin(
    model: &Manipulator,
    free: &Manipulator,
    kind: CableModel,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<f64> {
    validate_pose(q, "poses")?;
    let cables = model.cables();
    match kind {
        CableModel::Line => Ok(line_margin(model, q, data)?.unwrap_or(f64::INFINITY)),
        CableModel::Catenary if cables.len() == MIN_CABLES => {
            match ik_into(free, CableModel::Catenary, q, data, opts, out) {
                Ok(()) => {}
                Err(CableError::SlackCable { .. }) => return Ok(f64::NEG_INFINITY),
                Err(e) => return Err(e),
            }
            let mut margin = f64::INFINITY;
            for (i, spec) in cables.iter().enumerate() {
                let free_length = crate::taut::free_length(spec, out.forces[i], out.lengths[i])?;
                let (low, high) = crate::catenary::tension_range(out.forces[i], free_length, spec.cable);
                margin = margin.min(distance(low, high, spec.tension_min, spec.tension_max));
            }
            Ok(margin)
        }
        CableModel::Catenary => {
            crate::data::check_data(model, data)?;
            catenary::catenary_margin_redundant(model, q, data, opts, out)
        }
    }
}

/// The line model's margin: the unique tensions' for six cables, the
/// linear program's for more, with the maximising tensions in
/// `data.ik.signed` and the keys of the limits binding at the optimum in
/// `data.lp.line_basis` (see [`line_basis_keys`]); `None` where unbounded
/// (internal forces raise every tension without bound).
///
/// The program `max s  s.t.  W T = f,  t_min + s <= T <= t_max - s` is
/// solved by the dual simplex on its six equilibrium rows (see
/// [`crate::margin_lp`]) where every limit is finite; else, or where that
/// stalls, by the dense simplex in the m - 6 tensions left free by
/// eliminating six through the equilibrium, and s (its dual has m - 5 rows).
pub(crate) fn line_margin(model: &Manipulator, q: &Pose, data: &mut Data) -> Result<Option<f64>> {
    let cables = model.cables();
    let m = cables.len();
    let s = &mut data.ik;
    line_geometry_into(model, q, &mut s.geometry)?;
    if m == MIN_CABLES {
        signed_line_tensions(model, &s.geometry, &mut s.signed)?;
        return Ok(Some(
            s.signed
                .iter()
                .zip(cables)
                .map(|(t, c)| distance(*t, *t, c.tension_min, c.tension_max))
                .fold(f64::INFINITY, f64::min),
        ));
    }
    for (c, g) in s.columns.iter_mut().zip(&s.geometry) {
        *c = wrench_column(g);
    }
    let lp = &mut data.lp;
    if cables.iter().all(|c| c.tension_max.is_finite()) {
        lp.lower.clear();
        lp.upper.clear();
        lp.lower.extend(cables.iter().map(|c| c.tension_min));
        lp.upper.extend(cables.iter().map(|c| c.tension_max));
        lp.lower_slope.clear();
        lp.lower_slope.resize(m, 1.0);
        lp.upper_slope.clear();
        lp.upper_slope.resize(m, 1.0);
        let limits = Limits {
            lower: &lp.lower,
            lower_slope: &lp.lower_slope,
            upper: &lp.upper,
            upper_slope: &lp.upper_slope,
        };
        match max_margin(&s.columns[..m], &required_wrench(model), limits, &mut lp.margin) {
            MarginOutcome::Optimal(v) => {
                s.signed[..m].copy_from_slice(&lp.margin.tensions);
                lp.margin.active_keys(&mut lp.line_basis);
                return Ok(Some(v));
            }
            MarginOutcome::Infeasible => {
                return Err(CableError::Singular {
                    what: "wrench matrix (no tensions balance the platform)",
                })
            }
            MarginOutcome::Stalled => {}
        }
    }
    let rows = cables.iter().enumerate().flat_map(|(i, c)| {
        // T >= t_min + s, and T <= t_max - s
        let upper = c.tension_max.is_finite().then_some((i, 1.0, 1.0, c.tension_max));
        std::iter::once((i, -1.0, 1.0, -c.tension_min)).chain(upper)
    });
    match dense_margin(
        &s.columns[..m],
        &required_wrench(model),
        model.weight() / m as f64,
        rows,
        lp,
    )? {
        LpOutcome::Optimal(v) => {
            s.signed[..m].copy_from_slice(&lp.tensions_out);
            line_basis_keys(cables, lp);
            Ok(Some(v))
        }
        LpOutcome::Unbounded => Ok(None),
        LpOutcome::Infeasible => Err(CableError::Singular {
            what: "wrench matrix (no tensions balance the platform)",
        }),
        LpOutcome::Failed => Err(CableError::NotConverged {
            iterations: 0,
            residual: f64::NAN,
        }),
    }
}

/// The program `max s  s.t.  sum_i w_i T_i = f` and `rows`, each
/// `(i, a, b, h)` the limit `a T_i + b s <= h` of cable i, by the dense
/// simplex in the m - 6 tensions left free by eliminating six through the
/// equilibrium (in units of `unit`, N), and s: its dual has m - 5 rows.
/// The maximising tensions go into `lp.tensions_out`; `Infeasible` where
/// no tensions meet the rows, `Unbounded` where s grows without bound.
///
/// # Errors
/// [`CableError::Singular`] where the columns do not span the six
/// directions of a wrench.
pub(crate) fn dense_margin(
    columns: &[Vector6<f64>],
    f: &Vector6<f64>,
    unit: f64,
    rows: impl Iterator<Item = (usize, f64, f64, f64)>,
    lp: &mut crate::data::LpData,
) -> Result<LpOutcome> {
    let m = columns.len();
    let singular = "wrench matrix (no tensions balance the platform)";
    crate::linalg::eliminate6(columns, f, &mut lp.work, &mut lp.basis, singular)?;
    lp.unit.fill(unit);
    affine_unknowns(lp, m);
    let k = m - 6;
    let n = k + 1;
    lp.g.clear();
    lp.h.clear();
    for (i, a, b, h) in rows {
        let (row, e) = (&lp.coef[i * n..i * n + k], lp.coef[i * n + k]);
        lp.g.extend(row.iter().map(|v| a * v));
        lp.g.push(b);
        lp.h.push(h - a * e);
    }
    let p = lp.h.len();
    lp.c.clear();
    lp.c.resize(n, 0.0);
    lp.c[k] = 1.0;
    match maximise_free(&lp.g, &lp.h, &lp.c, p, n, &mut lp.scratch, false, Proof::Certified) {
        LpOutcome::Optimal(v) => {
            lp.tensions_out.clear();
            for i in 0..m {
                let row = &lp.coef[i * n..(i + 1) * n];
                lp.tensions_out
                    .push(row[k] + row[..k].iter().zip(&lp.scratch.x[..k]).map(|(c, z)| c * z).sum::<f64>());
            }
            Ok(LpOutcome::Optimal(v))
        }
        other => Ok(other),
    }
}

/// Each cable's unknown as an affine function of the m - 6 free ones from
/// the elimination in `lp.work` (`lp.basis` the eliminated), each free one
/// in units of its `lp.unit`: `x_i = coef[i][k] + sum_j coef[i][j] z_j`,
/// `lp.free` the free cables, rows of k + 1 in `lp.coef`.
pub(crate) fn affine_unknowns(lp: &mut crate::data::LpData, m: usize) {
    let k = m - 6;
    let n = k + 1;
    let width = m + 1;
    lp.free.clear();
    lp.free.extend((0..m).filter(|j| !lp.basis.contains(j)));
    lp.coef.clear();
    lp.coef.resize(m * n, 0.0);
    for (r, &i) in lp.basis.iter().enumerate() {
        lp.coef[i * n + k] = lp.work[r * width + m];
        for (j, &f) in lp.free.iter().enumerate() {
            lp.coef[i * n + j] = -lp.work[r * width + f] * lp.unit[f];
        }
    }
    for (j, &f) in lp.free.iter().enumerate() {
        lp.coef[f * n + j] = lp.unit[f];
    }
}

/// The keys (see [`crate::data::LpData`]) of the rows binding at the line
/// model's optimum, from the dense simplex's basis: its rows are each
/// cable's lower limit, then its upper one where finite.
pub(crate) fn line_basis_keys(cables: &[crate::model::CableSpec], lp: &mut crate::data::LpData) {
    lp.line_basis.clear();
    for &row in lp.scratch.optimal_basis() {
        let mut r = 0;
        for (i, spec) in cables.iter().enumerate() {
            if row == r {
                lp.line_basis.push(2 * i);
                break;
            }
            r += 1;
            if spec.tension_max.is_finite() {
                if row == r {
                    lp.line_basis.push(2 * i + 1);
                    break;
                }
                r += 1;
            }
        }
    }
}
