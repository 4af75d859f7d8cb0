//! Poses `q = [x, y, z, alpha, beta, gamma]` and their rotations
//! `R = Rz(gamma) Ry(beta) Rx(alpha)` (docs/spec.md).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{finite, CableError, Result};

/// A platform pose: position of O' (m) and Z-Y-X Euler angles (rad).
pub type Pose = [f64; 6];

/// Position part of a pose (m).
#[must_use]
pub fn position(q: &Pose) -> Vector3<f64> {
    Vector3::new(q[0], q[1], q[2])
}

/// Rotation matrix `Rz(gamma) @ Ry(beta) @ Rx(alpha)` of a pose.
#[must_use]
pub fn rotation(q: &Pose) -> Matrix3<f64> {
    // nalgebra's from_euler_angles(roll, pitch, yaw) is exactly Rz(yaw) Ry(pitch) Rx(roll).
    Rotation3::from_euler_angles(q[3], q[4], q[5]).into_inner()
}

/// The matrix E with `omega = E [alpha', beta', gamma']`: the columns are the
/// spatial axes of the three elementary rotations.
#[must_use]
pub fn euler_rate_matrix(q: &Pose) -> Matrix3<f64> {
    let (sb, cb) = q[4].sin_cos();
    let (sg, cg) = q[5].sin_cos();
    Matrix3::new(cg * cb, -sg, 0.0, sg * cb, cg, 0.0, -sb, 0.0, 1.0)
}

/// Z-Y-X Euler angles of a rotation matrix, alpha, beta, gamma (rad).
#[must_use]
pub fn euler_angles(r: &Matrix3<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(*r).euler_angles();
    [roll, pitch, yaw]
}

/// Skew-symmetric cross-product matrix: `skew(a) * b = a x b`.
#[must_use]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The rotation vector theta of `r` = exp([theta]x), |theta| <= pi, to
/// rounding at every angle: the angle from atan2 of the skew part's size
/// and the trace (acos of the trace alone loses half the digits of a
/// small rotation).
#[must_use]
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = 0.5 * Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let sin = w.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    let angle = sin.atan2(cos);
    if angle < 3.0 {
        return if sin > 0.0 { w * (angle / sin) } else { Vector3::zeros() };
    }
    // Near pi the skew part vanishes; the axis a comes from the symmetric
    // part, (R + R^T) / 2 = cos I + (1 - cos) a a^T, its sign from w.
    let aat = (0.5 * (r + r.transpose()) - Matrix3::identity() * cos) / (1.0 - cos);
    let col = (0..3).max_by(|&i, &j| aat[(i, i)].total_cmp(&aat[(j, j)])).unwrap_or(0);
    let mut axis = aat.column(col).into_owned();
    axis /= axis.norm();
    if axis.dot(&w) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// Checks a pose: finite and bounded.
pub(crate) fn validate_pose(q: &Pose, name: &'static str) -> Result<()> {
    for v in q {
        finite(name, *v)?;
        // 1000 km or a million radians: no robot's pose, and beyond them
        // lengths and angles lose their precision.
        if v.abs() > 1e6 {
            return Err(CableError::InvalidInput {
                name,
                value: *v,
                reason: "must be within +-1e6 (m or rad)",
            });
        }
    }
    Ok(())
}
