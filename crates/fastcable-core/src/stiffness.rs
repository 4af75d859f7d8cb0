//! The platform's stiffness and net wrench at fixed unstrained lengths.

use crate::data::check_data;
use crate::data::{Data, PoseEval};
use crate::equilibrium::{evaluate_at, validate_lengths, wrench_jacobian, wrench_twist_jacobian};
use crate::error::Result;
use crate::force::CableModel;
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::validate_pose;
use crate::pose::Pose;

/// The platform's 6x6 stiffness matrix at fixed unstrained lengths:
/// `K = -d(wrench)/d(q)`, the wrench (N, N m about O') of the cables on the
/// platform and q = [x, y, z, alpha, beta, gamma]; the sag and stretch of
/// every cable are included (for the catenary model). At an equilibrium pose
/// this is the restoring stiffness a control engineer asks for.
///
/// # Errors
/// Input validation and single-cable solve errors.
pub fn stiffness(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<[[f64; 6]; 6]> {
    let k = -wrench_jacobian(evaluated(model, kind, pose, lengths, data, opts)?);
    Ok(std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])))
}

/// The same stiffness along the twist: K = -dW/d(dx, dtheta), dtheta a
/// small rotation of the platform in the inertial frame, at any
/// orientation (the Euler angles' rate matrix, singular at beta = +-pi/2,
/// does not enter). At an equilibrium it is the Hessian of the potential
/// energy, symmetric.
///
/// # Errors
/// As for [`stiffness`].
pub fn twist_stiffness(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<[[f64; 6]; 6]> {
    let k = -wrench_twist_jacobian(evaluated(model, kind, pose, lengths, data, opts)?);
    Ok(std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])))
}

/// The net wrench (N, N m about O') that cables of the given unstrained
/// lengths and the platform's weight exert on the platform at `pose`; zero
/// at an equilibrium.
///
/// # Errors
/// Input validation and single-cable solve errors.
pub fn net_wrench(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<[f64; 6]> {
    let statics = evaluated(model, kind, pose, lengths, data, opts)?.statics;
    Ok(std::array::from_fn(|i| statics[i]))
}

/// The cables' forces and derivatives at `pose` under `lengths`, checked
/// and evaluated into `data`.
fn evaluated<'a>(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    data: &'a mut Data,
    opts: &KinematicsOptions,
) -> Result<&'a PoseEval> {
    validate_at(model, pose, lengths, data, opts)?;
    evaluate_at(model, kind, lengths, pose, &[], opts, &mut data.eval)?;
    Ok(&data.eval)
}

/// Checks the options, a pose, its lengths and `data` for `model` (the
/// entry points that evaluate the force balance at a given pose).
///
/// # Errors
/// [`crate::CableError::InvalidInput`] naming the first bad one.
pub(crate) fn validate_at(
    model: &Manipulator,
    pose: &Pose,
    lengths: &[f64],
    data: &Data,
    opts: &KinematicsOptions,
) -> Result<()> {
    opts.validate()?;
    validate_pose(pose, "poses")?;
    validate_lengths(model, lengths)?;
    check_data(model, data)
}
