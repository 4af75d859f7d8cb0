//! The catenary FK as one coupled Newton iteration on the pose and the
//! twelve end forces (18 unknowns): the six cables' Irvine equations on their
//! current anchor points and the platform's six equilibrium equations. No
//! inner single-cable solves: each step eliminates the per-cable 2x2 blocks
//! and solves one 6x6 system for the pose. Fast from a good start (a
//! trajectory's previous pose, the line solution); [`crate::fk::fk`] falls
//! back to its energy-descent Newton where this does not converge.

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Matrix6, Vector2, Vector3, Vector6};

use crate::catenary::{self, EndForces, Evaluation};
use crate::error::{CableError, Result};
use crate::fk::{is_stable, pose_jacobian, upright_pose, FkSolution};
use crate::force::catenary_jacobian;
use crate::geometry::{cable_geometry, CableGeometry};
use crate::ik::{wrench_scales, KinematicsOptions};
use crate::model::{Manipulator, N_CABLES};
use crate::pose::{euler_rate_matrix, Pose};
use crate::statics::{required_wrench, solve6};

struct State {
    pose: Pose,
    forces: [EndForces; N_CABLES],
    geometry: [CableGeometry; N_CABLES],
    evals: [Evaluation; N_CABLES],
    residual: [Vector2<f64>; N_CABLES],
    statics: Vector6<f64>,
    merit: f64,
    converged: bool,
}

fn state(
    model: &Manipulator,
    lengths: &[f64; N_CABLES],
    pose: Pose,
    forces: [EndForces; N_CABLES],
    opts: &KinematicsOptions,
) -> State {
    let cables = model.cables();
    let geometry = cable_geometry(model, &pose);
    let evals: [Evaluation; N_CABLES] = std::array::from_fn(|i| catenary::evaluate(forces[i], lengths[i], cables[i]));
    let mut statics = -required_wrench(model);
    let mut merit = 0.0;
    let mut lengths_ok = true;
    let residual = std::array::from_fn(|i| {
        let g = &geometry[i];
        let r = Vector2::new(evals[i].span - g.span, evals[i].height - g.height);
        let tol = opts.length_tolerance * g.chord + 8.0 * f64::EPSILON * lengths[i].max(g.chord);
        lengths_ok &= r.norm() <= tol;
        merit += (r.norm() / g.chord).powi(2);
        r
    });
    for (g, f) in geometry.iter().zip(&forces) {
        let force = g.direction * f.horizontal + Vector3::z() * f.vertical_a;
        let m = g.lever.cross(&force);
        statics += Vector6::new(force.x, force.y, force.z, m.x, m.y, m.z);
    }
    let (fs, ms) = wrench_scales(model);
    let (ef, em) = (statics.fixed_rows::<3>(0).norm(), statics.fixed_rows::<3>(3).norm());
    merit += (ef / fs).powi(2) + (em / ms).powi(2);
    let converged = lengths_ok && ef <= opts.wrench_tolerance * fs && em <= opts.wrench_tolerance * ms;
    State {
        pose,
        forces,
        geometry,
        evals,
        residual,
        statics,
        merit,
        converged,
    }
}

/// Coupled Newton from `start` with end forces `forces` (e.g. each cable
/// solved at the start pose).
///
/// # Errors
/// [`CableError::NotConverged`] if it stalls or runs out of iterations;
/// [`CableError::Singular`] for a singular Jacobian; [`CableError::Flipped`].
pub(crate) fn coupled_newton(
    model: &Manipulator,
    lengths: &[f64; N_CABLES],
    start: &Pose,
    forces: [EndForces; N_CABLES],
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    let mut s = state(model, lengths, *start, forces, opts);
    let mut last_jq = None;
    for iteration in 0..opts.max_iterations {
        if s.converged {
            return finish(model, lengths, &s, start, last_jq, iteration, opts);
        }
        // Linearised cable equations: C_i dF_i = d(L, h)_i - r_i, so
        // dF_i = C_i^-1 (P_i d(B - A)_i - r_i); the pose step solves
        // J_q dq = -(S - sum_i W_i C_i^-1 r_i).
        let mut cinv = [Matrix2::zeros(); N_CABLES];
        let mut jac = [Matrix3::zeros(); N_CABLES];
        let mut force = [Vector3::zeros(); N_CABLES];
        let mut rhs = -s.statics;
        for i in 0..N_CABLES {
            let g = &s.geometry[i];
            let (d, ci) = catenary_jacobian(g, s.forces[i], &s.evals[i]);
            cinv[i] = ci;
            jac[i] = d;
            force[i] = g.direction * s.forces[i].horizontal + Vector3::z() * s.forces[i].vertical_a;
            let c = Matrix3x2::from_columns(&[g.direction, Vector3::z()]) * (ci * s.residual[i]);
            let m = g.lever.cross(&c);
            rhs += Vector6::new(c.x, c.y, c.z, m.x, m.y, m.z);
        }
        let jq = pose_jacobian(&s.pose, &s.geometry, &force, &jac);
        let dq = solve6(&jq, &rhs, "FK Jacobian")?;
        last_jq = Some(jq);
        let lin = dq.fixed_rows::<3>(0).amax();
        let ang = dq.fixed_rows::<3>(3).amax() / 0.2;
        let dq = dq / lin.max(ang).max(1.0);
        let e = euler_rate_matrix(&s.pose);
        let dtheta = e * dq.fixed_rows::<3>(3);
        let dp = dq.fixed_rows::<3>(0).into_owned();
        let mut df = [Vector2::zeros(); N_CABLES];
        let mut alpha: f64 = 1.0;
        for i in 0..N_CABLES {
            let g = &s.geometry[i];
            let dd = -(dp + dtheta.cross(&g.lever));
            let dlh = Vector2::new(g.direction.x * dd.x + g.direction.y * dd.y, dd.z);
            df[i] = cinv[i] * (dlh - s.residual[i]);
            let h = s.forces[i].horizontal;
            if h + df[i].x < 0.1 * h {
                alpha = alpha.min(0.9 * h / -df[i].x);
            }
        }
        let mut next = None;
        for _ in 0..30 {
            let pose: Pose = std::array::from_fn(|k| s.pose[k] + alpha * dq[k]);
            let forces = std::array::from_fn(|i| EndForces {
                horizontal: s.forces[i].horizontal + alpha * df[i].x,
                vertical_a: s.forces[i].vertical_a + alpha * df[i].y,
            });
            let t = state(model, lengths, pose, forces, opts);
            if t.merit.is_finite() && (t.merit < (1.0 - 1e-4 * alpha) * s.merit || t.converged) {
                next = Some(t);
                break;
            }
            alpha *= 0.5;
        }
        match next {
            Some(t) => s = t,
            None => break,
        }
    }
    if s.converged {
        return finish(model, lengths, &s, start, last_jq, opts.max_iterations, opts);
    }
    Err(CableError::NotConverged {
        iterations: opts.max_iterations,
        residual: s.merit.sqrt(),
    })
}

/// Checks the converged state (upright, stable) and packs the answer. The
/// stability test uses the last Newton Jacobian, taken within the quadratic
/// convergence region a step before: exact enough to tell a minimum of the
/// energy from a saddle.
fn finish(
    model: &Manipulator,
    lengths: &[f64; N_CABLES],
    s: &State,
    start: &Pose,
    last_jq: Option<Matrix6<f64>>,
    iterations: u32,
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    let pose = upright_pose(&s.pose, start, iterations, s.merit.sqrt())?;
    let jq = match last_jq {
        Some(j) => j,
        None => {
            let k = crate::fk::stiffness(model, crate::force::CableModel::Catenary, &s.pose, lengths, opts)?;
            -Matrix6::from_fn(|i, j| k[i][j])
        }
    };
    if !is_stable(&s.pose, &jq) {
        return Err(CableError::Unstable {
            iterations,
            residual: s.merit.sqrt(),
        });
    }
    Ok(FkSolution {
        pose,
        forces: s.forces,
        iterations,
        residual: s.merit.sqrt(),
    })
}
