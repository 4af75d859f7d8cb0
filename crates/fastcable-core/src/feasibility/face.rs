//! Newton on a face of the tension SLP's program (see `tension`): where
//! its vertices take turns as the linearisation moves by a little, the
//! limits they share are the working set, and the steps are those of the
//! equality-constrained QP on it with the Lagrangian's curvature, which is
//! diagonal in the cables' lowest tensions: `h_i = -lambda . W_i F_i''`
//! (F_i'' by a difference along the curve). Its answer is accepted where
//! every other limit holds and the working set's multipliers are
//! non-negative; a limit violated joins the set, a negative multiplier
//! leaves it.

use nalgebra::{DMatrix, DVector, Vector6};

use crate::margin_lp::Place;
use crate::model::CableSpec;

use super::curve::{onto_tension, tangent};

/// Each working-set cable's step as `beta + gamma s'` (s' the new margin):
/// on its lower limit or on its upper; `None` for a free cable.
fn on_limit(place: Place, i: usize, theta: f64, lp: &crate::data::LpData) -> Option<(f64, f64)> {
    match place {
        Place::Lower => Some((lp.lower[i] - theta, lp.lower_slope[i])),
        Place::Upper => Some((lp.upper[i] - theta, -lp.upper_slope[i])),
        Place::Basic => None,
    }
}

/// The face's Newton step: the new lowest tensions (m,) of the equality QP
/// `max s' - 1/2 sum h_i d_i^2` on the linearised equilibrium and the
/// working set `places`, h_i = -lambda . W_i F_i'' with `lambda` the last
/// multipliers, which it updates; `residual` the equilibrium's, r. On the
/// set d_j = beta_j + gamma_j s'; the KKT conditions are then, in the free
/// cables' steps d_F, lambda and s',
///
/// ```text
/// -h_i d_i + lambda . c_i = 0                                  (i free)
/// sum_free c_i d_i + (sum_set gamma c) s' = r - sum_set beta c
/// (sum_set gamma c) . lambda - (sum_set h gamma^2) s' = -1 + sum_set h gamma beta
/// ```
///
/// solved as they stand (a free cable's curvature can be far below its
/// column's scale, so it is not divided by). `None` for a singular system,
/// or a QP that is not concave on the face (its KKT point a saddle).
pub(super) fn face_step(
    cables: &[CableSpec],
    s: &crate::data::IkScratch,
    lp: &crate::data::LpData,
    residual: &Vector6<f64>,
    places: &[Place],
    lambda: &mut Vector6<f64>,
    length_tolerance: f64,
) -> Option<Vec<f64>> {
    let m = cables.len();
    let free: Vec<usize> = (0..m).filter(|&i| places[i] == Place::Basic).collect();
    let n = free.len() + 7;
    let (el, sr) = (free.len(), free.len() + 6);
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DVector::<f64>::zeros(n);
    for k in 0..6 {
        b[el + k] = residual[k];
    }
    b[sr] = -1.0;
    let mut f = 0;
    for i in 0..m {
        let h = curvature(&cables[i], s, i, lambda, length_tolerance)?;
        let c = s.columns[i];
        match on_limit(places[i], i, s.signed[i], lp) {
            None => {
                a[(f, f)] = -h;
                for k in 0..6 {
                    a[(f, el + k)] = c[k];
                    a[(el + k, f)] = c[k];
                }
                f += 1;
            }
            Some((beta, gamma)) => {
                for k in 0..6 {
                    a[(el + k, sr)] += gamma * c[k];
                    a[(sr, el + k)] += gamma * c[k];
                    b[el + k] -= beta * c[k];
                }
                a[(sr, sr)] -= h * gamma * gamma;
                b[sr] += h * gamma * beta;
            }
        }
    }
    // The face's QP is concave (its answer a maximum, not a saddle) where
    // the KKT matrix has one negative eigenvalue per unknown, d_F and s'.
    let negative = a
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .filter(|e| **e < 0.0)
        .count();
    if negative != el + 1 {
        return None;
    }
    let x = a.lu().solve(&b)?;
    *lambda = Vector6::from_iterator((0..6).map(|k| x[el + k]));
    let margin = x[sr];
    let mut target = s.signed[..m].to_vec();
    let mut f = 0;
    for (i, t) in target.iter_mut().enumerate() {
        *t += match on_limit(places[i], i, s.signed[i], lp) {
            None => {
                f += 1;
                x[f - 1]
            }
            Some((beta, gamma)) => beta + gamma * margin,
        };
    }
    Some(target)
}

/// The Lagrangian's curvature along cable i's curve, -lambda . W_i F_i''
/// (F_i'' by a difference over 1e-6 of its lowest tension).
fn curvature(
    spec: &CableSpec,
    s: &crate::data::IkScratch,
    i: usize,
    lambda: &Vector6<f64>,
    length_tolerance: f64,
) -> Option<f64> {
    let theta = s.signed[i];
    let delta = 1e-6 * theta;
    let ahead = onto_tension(
        spec,
        &s.geometry[i],
        tangent(s, i, delta),
        theta + delta,
        length_tolerance,
    )?;
    let second = (ahead.force_rate - s.step[i].1) / delta;
    Some(-lambda.dot(&(s.maps[i] * second)))
}

/// Whether the face's answer stands: every free cable within its limits
/// at the margin, and every working-set limit's multiplier non-negative;
/// else the most violated limit joins the set, or the most negative
/// multiplier's leaves it (false).
pub(super) fn face_holds(
    theta: &[f64],
    lp: &crate::data::LpData,
    places: &mut [Place],
    lambda: &Vector6<f64>,
    columns: &[Vector6<f64>],
    tolerance: f64,
) -> bool {
    let margin = lp_face_margin(theta, lp, places);
    let mut worst: Option<(usize, Place, f64)> = None;
    for (i, place) in places.iter().enumerate() {
        if *place == Place::Basic {
            for (side, gap) in [
                (Place::Lower, theta[i] - lp.lower[i] - lp.lower_slope[i] * margin),
                (Place::Upper, lp.upper[i] - theta[i] - lp.upper_slope[i] * margin),
            ] {
                if gap < -tolerance && worst.is_none_or(|w| gap < w.2) {
                    worst = Some((i, side, gap));
                }
            }
        }
    }
    if let Some((i, side, _)) = worst {
        places[i] = side;
        return false;
    }
    // nu_j = sigma_j (h_j d_j - lambda . c_j), at the converged point d = 0.
    let mut most: Option<(usize, f64)> = None;
    for (i, place) in places.iter().enumerate() {
        let nu = match place {
            Place::Lower => -lambda.dot(&columns[i]),
            Place::Upper => lambda.dot(&columns[i]),
            Place::Basic => continue,
        };
        if nu < -1e-9 && most.is_none_or(|w| nu < w.1) {
            most = Some((i, nu));
        }
    }
    if let Some((i, _)) = most {
        places[i] = Place::Basic;
        return false;
    }
    true
}

/// The margin on the face: that of a working-set cable on its lower limit
/// (they all share it at convergence).
fn lp_face_margin(theta: &[f64], lp: &crate::data::LpData, places: &[Place]) -> f64 {
    places
        .iter()
        .enumerate()
        .find_map(|(i, p)| match p {
            Place::Lower => Some((theta[i] - lp.lower[i]) / lp.lower_slope[i]),
            Place::Upper => Some((lp.upper[i] - theta[i]) / lp.upper_slope[i]),
            Place::Basic => None,
        })
        .unwrap_or(f64::NAN)
}
