//! Platform statics (eqs. 21-24): the wrench the cables must supply, the
//! wrench matrix, the straight cables' tensions, the residual's scales and
//! the derivative of the cables' wrench with respect to the pose.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::error::{CableError, Result};
use crate::geometry::CableGeometry;
use crate::linalg::solve6;
use crate::model::{Manipulator, MIN_CABLES};
use crate::pose::{euler_rate_matrix, skew, Pose};

/// The wrench the cables must supply at O': the platform's weight, upwards,
/// less any external wrench on the platform.
#[must_use]
pub fn required_wrench(model: &Manipulator) -> Vector6<f64> {
    *model.required_wrench()
}

/// The wrench (force; moment about O') of a force `f` applied at lever arm `lever`.
#[must_use]
pub fn wrench_of_force(lever: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
    let m = lever.cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Column i of the wrench matrix J^T of eq. 23: `[u_i; r_i x u_i]`, u_i the
/// unit vector from A_i towards B_i, so that `J^T T` is the wrench of
/// straight cables with tensions T.
#[must_use]
pub fn wrench_column(g: &CableGeometry) -> Vector6<f64> {
    wrench_of_force(&g.lever, &(g.chord_vector / g.chord))
}

/// Force and moment scales of the statics residual (N, N m).
#[must_use]
pub fn wrench_scales(model: &Manipulator) -> (f64, f64) {
    let fs = model.force_scale();
    (fs, fs * model.platform_scale())
}

/// Whether a statics residual is within `tol` of the scales of [`wrench_scales`].
#[must_use]
pub fn wrench_ok(model: &Manipulator, statics: &Vector6<f64>, tol: f64) -> bool {
    let (fs, ms) = wrench_scales(model);
    statics.fixed_rows::<3>(0).norm() <= tol * fs && statics.fixed_rows::<3>(3).norm() <= tol * ms
}

/// The squared scaled norm of a statics residual.
#[must_use]
pub fn wrench_merit(model: &Manipulator, statics: &Vector6<f64>) -> f64 {
    let (fs, ms) = wrench_scales(model);
    (statics.fixed_rows::<3>(0).norm() / fs).powi(2) + (statics.fixed_rows::<3>(3).norm() / ms).powi(2)
}

/// Refuses a platform point that coincides with its anchor.
pub(crate) fn check_chords(geometry: &[CableGeometry]) -> Result<()> {
    for g in geometry {
        if g.chord <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.chord,
                reason: "a platform point coincides with its anchor",
            });
        }
    }
    Ok(())
}

/// The tensions of straight cables holding the platform (eq. 21), whatever
/// their sign (negative: compression), written into `out`: for six cables
/// the unique T = (J^T)^-1 [0, 0, m g, 0, 0, 0]; for more the least-norm
/// T = J (J^T J)^-1 [0, 0, m g, 0, 0, 0], no limits applied (the
/// distribution QP of [`crate::distribution`] applies them).
///
/// # Errors
/// [`CableError::InvalidInput`] if a platform point coincides with its
/// anchor or `out` has not one entry per cable;
/// [`CableError::Singular`] if the wrench matrix is singular.
pub fn signed_line_tensions(model: &Manipulator, geometry: &[CableGeometry], out: &mut [f64]) -> Result<()> {
    check_chords(geometry)?;
    if out.len() != geometry.len() || geometry.len() < MIN_CABLES {
        return Err(CableError::InvalidInput {
            name: "cables",
            value: geometry.len() as f64,
            reason: "need one tension per cable, and at least 6 cables",
        });
    }
    if geometry.len() > MIN_CABLES {
        let mut normal = Matrix6::zeros();
        for g in geometry {
            let c = wrench_column(g);
            normal += c * c.transpose();
        }
        let y = solve6(&normal, &required_wrench(model), "wrench matrix J^T J")?;
        for (t, g) in out.iter_mut().zip(geometry) {
            *t = wrench_column(g).dot(&y);
        }
        return Ok(());
    }
    let mut jt = Matrix6::zeros();
    for (i, g) in geometry.iter().enumerate() {
        jt.set_column(i, &wrench_column(g));
    }
    let t = solve6(&jt, &required_wrench(model), "wrench matrix J^T")?;
    out.copy_from_slice(t.as_slice());
    Ok(())
}

/// Raises [`CableError::SlackCable`] for the least-tensioned cable if any
/// tension is not positive.
pub(crate) fn check_tensions(t: &[f64]) -> Result<()> {
    let (i, tmin) = least(t);
    if t.is_empty() {
        return Err(CableError::Singular { what: "no cables" });
    }
    if tmin > 0.0 {
        Ok(())
    } else {
        Err(CableError::SlackCable {
            cable: i,
            tension: tmin,
        })
    }
}

/// The index and value of the smallest entry (the first of equals).
pub(crate) fn least(v: &[f64]) -> (usize, f64) {
    v.iter()
        .copied()
        .enumerate()
        .fold((0, f64::INFINITY), |a, (i, x)| if x < a.1 { (i, x) } else { a })
}

/// d(wrench)/d(pose), the pose in [x, y, z, alpha, beta, gamma], from each
/// cable's force on the platform and its derivative d force / d(B - A).
#[must_use]
pub fn pose_jacobian(
    pose: &Pose,
    geometry: &[CableGeometry],
    forces: impl Iterator<Item = (Vector3<f64>, Matrix3<f64>)>,
) -> Matrix6<f64> {
    let jx = twist_jacobian(geometry, forces);
    // The angles' columns through the Euler rate matrix: J_x diag(I, E).
    let e = euler_rate_matrix(pose);
    let mut j = jx;
    for r in 0..6 {
        for c in 0..3 {
            j[(r, 3 + c)] = jx[(r, 3)] * e[(0, c)] + jx[(r, 4)] * e[(1, c)] + jx[(r, 5)] * e[(2, c)];
        }
    }
    j
}

/// d(wrench)/d(dp, dtheta): the wrench's derivative along the twist, a
/// displacement dp of O' and a small rotation dtheta of the platform
/// (inertial frame), from each cable's force on the platform and its
/// derivative d force / d(B - A). Defined at every orientation (no Euler
/// angles).
#[must_use]
pub fn twist_jacobian(
    geometry: &[CableGeometry],
    forces: impl Iterator<Item = (Vector3<f64>, Matrix3<f64>)>,
) -> Matrix6<f64> {
    // With respect to the twist (dp, dtheta): dA = dp - [r]x dtheta, d(B - A) = -dA.
    let mut jx = Matrix6::zeros();
    for (g, (force, d)) in geometry.iter().zip(forces) {
        let dr = times_skew(&d, &g.lever);
        let rd = skew_times(&g.lever, &d);
        let mut fp = jx.fixed_view_mut::<3, 3>(0, 0);
        fp -= d;
        let mut ft = jx.fixed_view_mut::<3, 3>(0, 3);
        ft += dr;
        let mut mp = jx.fixed_view_mut::<3, 3>(3, 0);
        mp -= rd;
        let mut mt = jx.fixed_view_mut::<3, 3>(3, 3);
        mt += skew_times(&force, &skew(&g.lever)) + times_skew(&rd, &g.lever);
    }
    jx
}

/// `a [l]x`, the product with a cross-product matrix, without its zeros
/// (the terms of the full product in its order, so the same value).
fn times_skew(a: &Matrix3<f64>, l: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| match j {
        0 => a[(i, 1)] * l.z + a[(i, 2)] * -l.y,
        1 => a[(i, 0)] * -l.z + a[(i, 2)] * l.x,
        _ => a[(i, 0)] * l.y + a[(i, 1)] * -l.x,
    })
}

/// `[l]x a` (as [`times_skew`]).
fn skew_times(l: &Vector3<f64>, a: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| match i {
        0 => -l.z * a[(1, j)] + l.y * a[(2, j)],
        1 => l.z * a[(0, j)] + -l.x * a[(2, j)],
        _ => -l.y * a[(0, j)] + l.x * a[(1, j)],
    })
}
