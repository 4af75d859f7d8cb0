//! The platform's force balance at a pose for fixed unstrained lengths:
//! every cable's force re-solved there (sag included for the catenary), the
//! net wrench, its scaled norm and the potential energy. FK descends it;
//! the stiffness matrix differentiates it.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::catenary;
use crate::data::{PoseEval, WarmStart};
use crate::error::{positive, CableError, Result};
use crate::force::{cable_force, CableForce, CableModel};
use crate::geometry::{cable_geometry_into, line_geometry_into, CableGeometry};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{pose_jacobian, required_wrench, twist_jacobian, wrench_merit, wrench_of_force};

/// Checks a length set: one positive, bounded length per cable.
///
/// # Errors
/// [`CableError::InvalidInput`] naming `lengths`.
pub(crate) fn validate_lengths(model: &Manipulator, lengths: &[f64]) -> Result<()> {
    if lengths.len() != model.n_cables() {
        return Err(CableError::InvalidInput {
            name: "lengths",
            value: lengths.len() as f64,
            reason: "need one length per cable of the model",
        });
    }
    for &l in lengths {
        positive("lengths", l)?;
        // Far beyond any cable, and where the cable's weight and stretch
        // would leave floating point.
        if l > 1e9 {
            return Err(CableError::InvalidInput {
                name: "lengths",
                value: l,
                reason: "must be below 1e9 m",
            });
        }
    }
    Ok(())
}

/// Every cable's force at pose `q` for unstrained `lengths`, into `out`;
/// each single-cable solve starts from its warm start when it has one
/// (`warm` may be empty: no warm starts).
///
/// # Errors
/// Input validation and single-cable solve errors.
pub(crate) fn evaluate_at(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    q: &Pose,
    warm: &[Option<WarmStart>],
    opts: &KinematicsOptions,
    out: &mut PoseEval,
) -> Result<()> {
    match kind {
        CableModel::Line => line_geometry_into(model, q, &mut out.geometry)?,
        CableModel::Catenary => cable_geometry_into(model, q, &mut out.geometry),
    }
    out.cables.clear();
    let mut statics = -required_wrench(model);
    let mut energy = 0.0;
    for (i, (g, spec)) in out.geometry.iter().zip(model.cables()).enumerate() {
        check_geometry(g)?;
        let start = warm.get(i).copied().flatten().map(|w| w.predict(g, lengths[i]));
        let cf = cable_force(kind, g, lengths[i], spec, start, &opts.cable)?;
        check_force(&cf, cf.jacobian.iter().all(|v| v.is_finite()), lengths[i])?;
        statics += wrench_of_force(&g.lever, &cf.force);
        energy += cf.energy;
        out.cables.push(cf);
    }
    out.pose = *q;
    out.statics = statics;
    out.merit = wrench_merit(model, &statics);
    out.energy = energy + model.weight() * q[2];
    Ok(())
}

/// Every cable's force and (with `energy`) energy, into `out`: as
/// [`evaluate_at`] with the platform at `position` with `rotation`, but
/// without the stiffness where a cable hangs free (the states a simulation
/// records need none). Each such catenary is solved alone: its `jacobian`
/// is NaN, its `gain` the warm start's (zero without one) and, without
/// `energy`, its energy zero. Cables over pulleys are evaluated in full.
/// The catenary model only.
///
/// # Errors
/// As [`evaluate_at`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn forces_at(
    model: &Manipulator,
    lengths: &[f64],
    position: &Vector3<f64>,
    rotation: &Matrix3<f64>,
    warm: &[Option<WarmStart>],
    opts: &KinematicsOptions,
    energy: bool,
    out: &mut PoseEval,
) -> Result<()> {
    out.geometry.clear();
    out.geometry.extend(model.cables().iter().map(|c| {
        let lever = rotation * c.attachment;
        CableGeometry::new(lever + position, lever, &c.anchor)
    }));
    out.cables.clear();
    let mut statics = -required_wrench(model);
    let mut total = 0.0;
    for (i, (g, spec)) in out.geometry.iter().zip(model.cables()).enumerate() {
        check_geometry(g)?;
        let warm = warm.get(i).copied().flatten();
        let start = warm.map(|w| w.predict(g, lengths[i]));
        let cf = if spec.pulley_radius > 0.0 {
            cable_force(CableModel::Catenary, g, lengths[i], spec, start, &opts.cable)?
        } else {
            let sol = catenary::solve(g.span, g.height, lengths[i], spec.cable, start, &opts.cable)?;
            let f = sol.forces;
            CableForce {
                force: g.direction * f.horizontal + Vector3::z() * f.vertical_a,
                jacobian: Matrix3::from_element(f64::NAN),
                ends: f,
                gain: warm.map_or_else(nalgebra::Matrix2::zeros, |w| w.gain),
                tension: catenary::norm2(f.horizontal, f.vertical_a),
                energy: if energy {
                    catenary::potential(f, lengths[i], g.span, g.height, spec.cable)
                } else {
                    0.0
                },
                iterations: sol.iterations,
            }
        };
        check_force(&cf, true, lengths[i])?;
        statics += wrench_of_force(&g.lever, &cf.force);
        total += cf.energy;
        out.cables.push(cf);
    }
    let angles = crate::pose::euler_angles(rotation);
    out.pose = [position.x, position.y, position.z, angles[0], angles[1], angles[2]];
    out.statics = statics;
    out.merit = wrench_merit(model, &statics);
    out.energy = total + model.weight() * position.z;
    Ok(())
}

/// A cable's geometry that its force can be solved on.
fn check_geometry(g: &CableGeometry) -> Result<()> {
    if g.chord <= 0.0 {
        return Err(CableError::InvalidInput {
            name: "poses",
            value: g.chord,
            reason: "a platform point coincides with its anchor",
        });
    }
    if !(g.chord.is_finite() && g.lever.iter().all(|v| v.is_finite())) {
        return Err(CableError::InvalidInput {
            name: "poses",
            value: g.chord,
            reason: "the pose puts a cable beyond floating point range",
        });
    }
    Ok(())
}

/// A cable's force (and, with `stiffness_finite`, its stiffness) within
/// floating point range.
fn check_force(cf: &CableForce, stiffness_finite: bool, length: f64) -> Result<()> {
    if !(cf.force.iter().all(|v| v.is_finite()) && stiffness_finite) {
        return Err(CableError::InvalidInput {
            name: "lengths",
            value: length,
            reason: "the cable's force at this pose is beyond floating point range",
        });
    }
    Ok(())
}

/// d(wrench)/d(pose) at an evaluated pose.
#[must_use]
pub(crate) fn wrench_jacobian(ev: &PoseEval) -> Matrix6<f64> {
    pose_jacobian(&ev.pose, &ev.geometry, ev.cables.iter().map(|c| (c.force, c.jacobian)))
}

/// The same along the twist (dp, dtheta), at any orientation.
pub(crate) fn wrench_twist_jacobian(ev: &PoseEval) -> Matrix6<f64> {
    twist_jacobian(&ev.geometry, ev.cables.iter().map(|c| (c.force, c.jacobian)))
}
