//! IK with the straight elastic line, and the tension distribution of
//! redundant robots.

use nalgebra::Vector6;

use crate::data::{Data, IkScratch};
use crate::distribution::{self, Distribution};
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::geometry::line_geometry_into;
use crate::line as elastic_line;
use crate::model::{Manipulator, MIN_CABLES};
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{check_chords, check_tensions, required_wrench, signed_line_tensions, wrench_column};

use super::{write_solution, IkSolution};
use crate::data::check_data;
use crate::geometry::line_forces;
use crate::pose::validate_pose;

/// IK with the straight elastic line model (eqs. 13-17 and 21), into `out`.
///
/// # Errors
/// [`CableError::InvalidInput`] for a non-finite pose,
/// [`CableError::Singular`] for a singular wrench matrix,
/// [`CableError::SlackCable`] if a cable would need a non-positive tension.
pub fn ik_line(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<()> {
    validate_pose(q, "poses")?;
    check_data(model, data)?;
    let s = &mut data.ik;
    line_geometry_into(model, q, &mut s.geometry)?;
    let iterations = line_tensions(model, s, &mut data.multipliers, opts)?;
    for ((l, g), (t, spec)) in s
        .state
        .lengths
        .iter_mut()
        .zip(&s.geometry)
        .zip(s.signed.iter().zip(model.cables()))
    {
        *l = elastic_line::line_unstrained_length(g.chord + g.wrap_length, *t, spec.cable.ea);
    }
    line_forces(&s.geometry, &s.signed, &mut s.state.forces);
    write_solution(
        model,
        CableModel::Line,
        &s.geometry,
        &s.active,
        &s.state.lengths,
        &s.state.forces,
        None,
        iterations,
        0.0,
        out,
    )
}

/// The straight cables' tensions at `s.geometry`, into `s.signed` with the
/// active limits in `s.active`: unique for six cables (then checked against
/// the limits), the distribution QP of `opts.distribution` for more.
/// Returns the QP's iterations (0 for six cables).
pub(crate) fn line_tensions(
    model: &Manipulator,
    s: &mut IkScratch,
    multipliers: &mut Option<Vector6<f64>>,
    opts: &KinematicsOptions,
) -> Result<u32> {
    s.active.fill(0);
    if model.n_cables() == MIN_CABLES {
        signed_line_tensions(model, &s.geometry, &mut s.signed)?;
        check_tensions(&s.signed)?;
        if model.has_limits() {
            for (i, (t, c)) in s.signed.iter().zip(model.cables()).enumerate() {
                if *t < c.tension_min || *t > c.tension_max {
                    return Err(CableError::SlackCable { cable: i, tension: *t });
                }
            }
        }
        return Ok(0);
    }
    fill_distribution(model, s, opts.distribution)?;
    let mut lambda = multipliers.unwrap_or_else(Vector6::zeros);
    let report = distribution::solve(
        &s.columns,
        &required_wrench(model),
        &s.preferred,
        &s.lower,
        &s.upper,
        &mut lambda,
        opts.max_iterations,
        &mut s.signed,
        &mut s.active,
    )?;
    *multipliers = Some(lambda);
    Ok(report.iterations)
}

/// The distribution QP's columns of W (at `s.geometry`) and preferred
/// tensions (0 for min_norm, the middle of the limits for closest_to_mean).
///
/// # Errors
/// [`CableError::InvalidInput`] for a platform point on its anchor, or
/// closest_to_mean without finite upper limits.
pub(crate) fn fill_distribution(model: &Manipulator, s: &mut IkScratch, distribution: Distribution) -> Result<()> {
    check_chords(&s.geometry)?;
    for ((col, g), (p, c)) in s
        .columns
        .iter_mut()
        .zip(&s.geometry)
        .zip(s.preferred.iter_mut().zip(model.cables()))
    {
        *col = wrench_column(g);
        *p = match distribution {
            Distribution::MinNorm => 0.0,
            Distribution::ClosestToMean => {
                if !c.tension_max.is_finite() {
                    return Err(CableError::InvalidInput {
                        name: "distribution",
                        value: c.tension_max,
                        reason: "closest_to_mean needs a finite tension_max on every cable",
                    });
                }
                0.5 * (c.tension_min + c.tension_max)
            }
        };
    }
    Ok(())
}

/// A start for the catenary's distribution: the line model's first dual
/// Newton step from zero multipliers (all cables free), T = clip(c + W^T
/// lambda) with lambda = (W W^T)^-1 (f - W c), into `s.signed`; returns lambda.
///
/// # Errors
/// Those of [`fill_distribution`]; [`CableError::Singular`] for a singular W W^T.
pub(crate) fn line_seed(model: &Manipulator, s: &mut IkScratch, distribution: Distribution) -> Result<Vector6<f64>> {
    fill_distribution(model, s, distribution)?;
    let mut normal = nalgebra::Matrix6::zeros();
    let mut rhs = required_wrench(model);
    for (c, p) in s.columns.iter().zip(&s.preferred) {
        normal += c * c.transpose();
        rhs -= c * *p;
    }
    let lambda = crate::linalg::solve6(&normal, &rhs, "wrench matrix J^T J")?;
    for (((t, c), p), (lo, hi)) in s
        .signed
        .iter_mut()
        .zip(&s.columns)
        .zip(&s.preferred)
        .zip(s.lower.iter().zip(&s.upper))
    {
        *t = (p + c.dot(&lambda)).clamp(*lo, *hi);
    }
    Ok(lambda)
}
