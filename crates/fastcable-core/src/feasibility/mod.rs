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
//!   (see [`crate::lp`]) in T_i = t_min,i + s + a_i, a_i >= 0.
//! * Catenary, six cables: the catenary IK of the robot without its limits
//!   (the distribution is unique), its lowest and highest tension along
//!   each cable; -inf where no catenary can hold the pose (a cable would
//!   push, or sag to the ground).
//! * Catenary, more cables: the same linear program on the catenary
//!   equations, by sequential linear programming (see [`catenary`]).

mod catenary;

use nalgebra::Vector6;

use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::geometry::line_geometry_into;
use crate::ik::{ik_into, validate_pose, IkSolution};
use crate::lp::{maximise, LpOutcome};
use crate::model::{Manipulator, MIN_CABLES};
use crate::options::KinematicsOptions;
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
                let free_length = crate::ik::free_length_of(spec, out.forces[i], out.lengths[i])?;
                let (low, high) = crate::catenary::tension_range(out.forces[i], free_length, spec.cable);
                margin = margin.min(distance(low, high, spec.tension_min, spec.tension_max));
            }
            Ok(margin)
        }
        CableModel::Catenary => {
            crate::ik::check_data(model, data)?;
            catenary::catenary_margin_redundant(model, q, data, opts, out)
        }
    }
}

/// The line model's margin: the unique tensions' for six cables, the
/// linear program's for more (its solution, with T_i = t_min,i + s + a_i,
/// left in `data.lp.scratch.x` as (a (m,), upper slacks, s+, s-)); `None`
/// where unbounded.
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
    // Variables (a_1..a_m, b_1..b_k, s+, s-) >= 0 with T_i = t_min,i + s + a_i
    // and b_j the slack of the j-th finite upper limit: W a + (W 1) s = f - W
    // t_min, and a_i + 2 s + b_j = t_max,i - t_min,i.
    let upper: usize = cables.iter().filter(|c| c.tension_max.is_finite()).count();
    let rows = 6 + upper;
    let cols = m + upper + 2;
    let lp = &mut data.lp;
    lp.a.clear();
    lp.a.resize(rows * cols, 0.0);
    lp.b.clear();
    lp.b.resize(rows, 0.0);
    lp.c.clear();
    lp.c.resize(cols, 0.0);
    let (sp, sm) = (m + upper, m + upper + 1);
    let wrench = required_wrench(model);
    for r in 0..6 {
        lp.b[r] = wrench[r];
    }
    for (i, (g, c)) in s.geometry.iter().zip(cables).enumerate() {
        let w = wrench_column(g);
        for r in 0..6 {
            lp.a[r * cols + i] = w[r];
            lp.a[r * cols + sp] += w[r];
            lp.a[r * cols + sm] -= w[r];
            lp.b[r] -= w[r] * c.tension_min;
        }
    }
    let mut j = 0;
    for (i, c) in cables.iter().enumerate() {
        if c.tension_max.is_finite() {
            let r = 6 + j;
            lp.a[r * cols + i] = 1.0;
            lp.a[r * cols + m + j] = 1.0;
            lp.a[r * cols + sp] = 2.0;
            lp.a[r * cols + sm] = -2.0;
            lp.b[r] = c.tension_max - c.tension_min;
            j += 1;
        }
    }
    lp.c[sp] = 1.0;
    lp.c[sm] = -1.0;
    match maximise(&lp.a, &lp.b, &lp.c, rows, cols, &mut lp.scratch) {
        LpOutcome::Optimal(v) => Ok(Some(v)),
        LpOutcome::Unbounded => Ok(None),
        LpOutcome::Infeasible => Err(CableError::Singular {
            what: "wrench matrix (no tensions balance the platform)",
        }),
    }
}
