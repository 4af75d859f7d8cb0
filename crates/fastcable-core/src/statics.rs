//! Platform statics (eqs. 21-24): the wrench matrix and the tension
//! distribution of the straight-cable model.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::error::{CableError, Result};
use crate::geometry::CableGeometry;
use crate::model::{Manipulator, N_CABLES};

/// The wrench the cables must supply at O': the platform's weight, upwards.
#[must_use]
pub fn required_wrench(model: &Manipulator) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, model.weight(), 0.0, 0.0, 0.0)
}

/// The force and moment about O' of a set of cable forces.
#[must_use]
pub fn wrench_of(geometry: &[CableGeometry; N_CABLES], forces: &[Vector3<f64>; N_CABLES]) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for (g, f) in geometry.iter().zip(forces) {
        let m = g.lever.cross(f);
        w += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }
    w
}

/// The wrench matrix J^T of eq. 23: column i is `[u_i; r_i x u_i]`, with u_i
/// the unit vector from A_i towards B_i, so that `J^T T` is the wrench of
/// straight cables with tensions T.
#[must_use]
pub fn wrench_matrix(geometry: &[CableGeometry; N_CABLES]) -> Matrix6<f64> {
    let mut jt = Matrix6::zeros();
    for (i, g) in geometry.iter().enumerate() {
        let u = g.chord_vector / g.chord;
        let m = g.lever.cross(&u);
        jt.set_column(i, &Vector6::new(u.x, u.y, u.z, m.x, m.y, m.z));
    }
    jt
}

/// Solves `a x = b` for a 6x6 system, refusing (near-)singular matrices.
pub(crate) fn solve6(a: &Matrix6<f64>, b: &Vector6<f64>, what: &'static str) -> Result<Vector6<f64>> {
    let lu = a.lu();
    let x = lu.solve(b).ok_or(CableError::Singular { what })?;
    // Reject solutions that amplify rounding beyond use (rcond ~ 1e-13).
    let scale = a.amax() * x.amax();
    let res = (a * x - b).amax();
    if !x.iter().all(|v| v.is_finite()) || res > 1e-8 * (scale + b.amax()) {
        return Err(CableError::Singular { what });
    }
    Ok(x)
}

/// Tensions of six straight cables holding the platform at the given geometry
/// (eq. 21), T = (J^T)^-1 [0, 0, m g, 0, 0, 0].
///
/// # Errors
/// [`CableError::Singular`] if the wrench matrix is singular;
/// [`CableError::SlackCable`] naming the cable with the lowest tension if any
/// tension is not positive.
pub fn line_tensions(model: &Manipulator, geometry: &[CableGeometry; N_CABLES]) -> Result<[f64; N_CABLES]> {
    let t = signed_line_tensions(model, geometry)?;
    check_tensions(&t)?;
    Ok(t)
}

/// The tensions of eq. 21 whatever their sign (negative: compression).
///
/// # Errors
/// [`CableError::InvalidInput`] if an anchor coincides with its tower point;
/// [`CableError::Singular`] if the wrench matrix is singular.
pub fn signed_line_tensions(model: &Manipulator, geometry: &[CableGeometry; N_CABLES]) -> Result<[f64; N_CABLES]> {
    for g in geometry {
        if g.chord <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.chord,
                reason: "a platform anchor coincides with its tower point",
            });
        }
    }
    let jt = wrench_matrix(geometry);
    let t = solve6(&jt, &required_wrench(model), "wrench matrix J^T")?;
    let mut out = [0.0; N_CABLES];
    out.copy_from_slice(t.as_slice());
    Ok(out)
}

/// Raises [`CableError::SlackCable`] for the least-tensioned cable if any
/// tension is not positive.
pub(crate) fn check_tensions(t: &[f64]) -> Result<()> {
    let (i, &tmin) = t
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .ok_or(CableError::Singular { what: "no cables" })?;
    if tmin > 0.0 {
        Ok(())
    } else {
        Err(CableError::SlackCable {
            cable: i,
            tension: tmin,
        })
    }
}
