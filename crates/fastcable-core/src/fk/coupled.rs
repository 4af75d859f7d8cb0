//! The catenary FK as one coupled Newton iteration on the pose and the 2m
//! end forces: every cable's Irvine equations on its current end points and
//! the platform's six equilibrium equations. No inner single-cable solves:
//! each step eliminates the per-cable 2x2 blocks and solves one 6x6 system
//! for the pose. Fast from a good start (a trajectory's previous pose, the
//! line solution); [`super::fk_into`] falls back to the energy Newton where
//! this does not converge.

use nalgebra::{Matrix3x2, Matrix6, Vector2, Vector3};

use crate::catenary::EndForces;
use crate::data::{CoupledState, Data};
use crate::equilibrium::{evaluate_at, wrench_jacobian};
use crate::error::{CableError, Result};
use crate::force::{catenary_jacobian, catenary_map_total, CableModel};
use crate::geometry::cable_geometry_into;
use crate::linalg::{backtrack, solve6};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::{euler_rate_matrix, Pose};
use crate::statics::{pose_jacobian, required_wrench, wrench_of_force, wrench_scales};

use super::checks::{is_stable, upright_pose};
use super::FkSolution;

/// Evaluates the coupled residual at `s.pose` and `s.forces` (set by the caller).
fn evaluate(model: &Manipulator, lengths: &[f64], opts: &KinematicsOptions, s: &mut CoupledState) {
    let cables = model.cables();
    cable_geometry_into(model, &s.pose, &mut s.geometry);
    s.evals.clear();
    s.evals.extend(
        s.forces
            .iter()
            .zip(lengths)
            .zip(cables)
            .map(|((f, l), c)| catenary_map_total(c, *f, *l)),
    );
    let mut statics = -required_wrench(model);
    let mut merit = 0.0;
    let mut lengths_ok = true;
    for i in 0..s.geometry.len() {
        let g = &s.geometry[i];
        let r = Vector2::new(s.evals[i].span - g.span, s.evals[i].height - g.height);
        let tol = opts.length_tolerance * g.chord + 8.0 * f64::EPSILON * lengths[i].max(g.chord);
        lengths_ok &= r.norm() <= tol;
        merit += (r.norm() / g.chord).powi(2);
        s.residual[i] = r;
    }
    for (g, f) in s.geometry.iter().zip(&s.forces) {
        let force = g.direction * f.horizontal + Vector3::z() * f.vertical_a;
        statics += wrench_of_force(&g.lever, &force);
    }
    let (fs, ms) = wrench_scales(model);
    let (ef, em) = (statics.fixed_rows::<3>(0).norm(), statics.fixed_rows::<3>(3).norm());
    merit += (ef / fs).powi(2) + (em / ms).powi(2);
    s.converged = lengths_ok && ef <= opts.wrench_tolerance * fs && em <= opts.wrench_tolerance * ms;
    s.statics = statics;
    s.merit = merit;
}

/// Coupled Newton from `start` with the end forces in `data.coupled.forces`
/// (e.g. each cable solved at the start pose), into `out`.
///
/// # Errors
/// [`CableError::NotConverged`] if it stalls or runs out of iterations;
/// [`CableError::Singular`] for a singular Jacobian; [`CableError::Flipped`];
/// [`CableError::Unstable`].
pub(crate) fn coupled_newton(
    model: &Manipulator,
    lengths: &[f64],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    let m_cables = model.n_cables();
    data.coupled.pose = *start;
    evaluate(model, lengths, opts, &mut data.coupled);
    let mut last_jq = None;
    for iteration in 0..opts.max_iterations {
        if data.coupled.converged {
            return finish(model, lengths, start, last_jq, iteration, data, opts, out);
        }
        let s = &data.coupled;
        let st = &mut data.coupled_step;
        // Linearised cable equations: C_i dF_i = d(L, h)_i - r_i, so
        // dF_i = C_i^-1 (P_i d(B - A)_i - r_i); the pose step solves
        // J_q dq = -(S - sum_i W_i C_i^-1 r_i).
        let mut rhs = -s.statics;
        for i in 0..m_cables {
            let g = &s.geometry[i];
            let (d, ci) = catenary_jacobian(g, s.forces[i], &s.evals[i]);
            st.cinv[i] = ci;
            st.jac[i] = d;
            st.force[i] = g.direction * s.forces[i].horizontal + Vector3::z() * s.forces[i].vertical_a;
            let c = Matrix3x2::from_columns(&[g.direction, Vector3::z()]) * (ci * s.residual[i]);
            rhs += wrench_of_force(&g.lever, &c);
        }
        let jq = pose_jacobian(
            &s.pose,
            &s.geometry,
            st.force.iter().copied().zip(st.jac.iter().copied()),
        );
        let dq = solve6(&jq, &rhs, "FK Jacobian")?;
        last_jq = Some(jq);
        let lin = dq.fixed_rows::<3>(0).amax();
        let ang = dq.fixed_rows::<3>(3).amax() / 0.2;
        let full = lin.max(ang) <= 1.0;
        let dq = dq / lin.max(ang).max(1.0);
        let e = euler_rate_matrix(&s.pose);
        let dtheta = e * dq.fixed_rows::<3>(3);
        let dp = dq.fixed_rows::<3>(0).into_owned();
        let mut alpha: f64 = 1.0;
        for i in 0..m_cables {
            let g = &s.geometry[i];
            let dd = -(dp + dtheta.cross(&g.lever));
            let dlh = Vector2::new(g.direction.x * dd.x + g.direction.y * dd.y, dd.z);
            st.df[i] = st.cinv[i] * (dlh - s.residual[i]);
            let h = s.forces[i].horizontal;
            if h + st.df[i].x < 0.1 * h {
                alpha = alpha.min(0.9 * h / -st.df[i].x);
            }
        }
        let accepted = backtrack(alpha, 30, |alpha| {
            let (s, t) = (&data.coupled, &mut data.coupled_trial);
            t.pose = std::array::from_fn(|k| s.pose[k] + alpha * dq[k]);
            for i in 0..m_cables {
                t.forces[i] = EndForces {
                    horizontal: s.forces[i].horizontal + alpha * data.coupled_step.df[i].x,
                    vertical_a: s.forces[i].vertical_a + alpha * data.coupled_step.df[i].y,
                };
            }
            evaluate(model, lengths, opts, t);
            t.merit.is_finite() && (t.merit < (1.0 - 1e-4 * alpha) * s.merit || t.converged)
        });
        let Some(alpha) = accepted else {
            break;
        };
        std::mem::swap(&mut data.coupled, &mut data.coupled_trial);
        // A full Newton step this short: the pose is within the tolerance.
        if full && alpha == 1.0 && dq.amax() <= opts.step_tolerance {
            data.coupled.converged = true;
        }
    }
    if data.coupled.converged {
        return finish(model, lengths, start, last_jq, opts.max_iterations, data, opts, out);
    }
    Err(CableError::NotConverged {
        iterations: opts.max_iterations,
        residual: data.coupled.merit.sqrt(),
    })
}

/// Checks the converged state (upright, stable) and packs the answer. The
/// stability test uses the last Newton Jacobian, taken within the quadratic
/// convergence region a step before: exact enough to tell a minimum of the
/// energy from a saddle.
#[allow(clippy::too_many_arguments)]
fn finish(
    model: &Manipulator,
    lengths: &[f64],
    start: &Pose,
    last_jq: Option<Matrix6<f64>>,
    iterations: u32,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    let s = &data.coupled;
    let residual = s.merit.sqrt();
    let pose = upright_pose(&s.pose, start, iterations, residual)?;
    let jq = match last_jq {
        Some(j) => j,
        None => {
            let q = s.pose;
            evaluate_at(model, CableModel::Catenary, lengths, &q, &[], opts, &mut data.eval)?;
            wrench_jacobian(&data.eval)
        }
    };
    let s = &data.coupled;
    if !is_stable(&s.pose, &jq) {
        return Err(CableError::Unstable { iterations, residual });
    }
    out.pose = pose;
    out.forces.clear();
    out.forces.extend_from_slice(&s.forces);
    out.iterations = iterations;
    out.residual = residual;
    Ok(())
}
