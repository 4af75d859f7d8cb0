//! FK by damped Newton on the pose: the minimum of the potential energy
//! (cables plus platform weight), each cable's forces solved exactly at
//! every iterate. Slower than the coupled Newton, but it descends from far
//! away and handles slack straight cables.

use nalgebra::Vector6;

use crate::data::Data;
use crate::equilibrium::{evaluate_at, wrench_jacobian};
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::linalg::{backtrack, solve6};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::{euler_rate_matrix, Pose};
use crate::statics::{check_tensions, wrench_scales};

use super::checks::{is_stable, upright_pose};
use super::FkSolution;

/// Damped Newton on the pose from `start`, into `out` (whose `iterations`
/// it sets even when it fails).
///
/// # Errors
/// [`CableError::NotConverged`], [`CableError::Flipped`],
/// [`CableError::Unstable`], [`CableError::SlackCable`] (line model).
pub(crate) fn newton(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    let start = *start;
    evaluate_at(model, kind, lengths, &start, &data.warm, opts, &mut data.eval)?;
    let mut iterations = 0;
    let converged = loop {
        let ev = &data.eval;
        if ev.merit == 0.0 {
            break true;
        }
        if iterations >= opts.max_iterations {
            break false;
        }
        iterations += 1;
        let jq = wrench_jacobian(ev);
        // The equilibrium is a minimum of the potential energy U, with
        // dU/dq = -T^T S (T maps pose rates to the twist). Newton on S = 0
        // descends U where the stiffness is positive definite; elsewhere
        // (far from equilibrium, slack cables) fall back to steepest descent.
        let e = euler_rate_matrix(&ev.pose);
        let mut grad = -ev.statics;
        let moment = e.transpose() * grad.fixed_rows::<3>(3);
        grad.fixed_rows_mut::<3>(3).copy_from(&moment);
        let newton = solve6(&jq, &(-ev.statics), "FK Jacobian")
            .ok()
            .filter(|d| grad.dot(d) < 0.0);
        let dq = newton.unwrap_or_else(|| {
            let (fs, ms) = wrench_scales(model);
            let mut d: Vector6<f64> = -grad;
            d.fixed_rows_mut::<3>(0).scale_mut(0.01 / fs);
            d.fixed_rows_mut::<3>(3).scale_mut(0.01 / ms);
            d
        });
        // Bound one step to 1 m and 0.2 rad: Newton stays on the branch it starts on.
        let lin = dq.fixed_rows::<3>(0).amax();
        let ang = dq.fixed_rows::<3>(3).amax() / 0.2;
        let dq = dq / lin.max(ang).max(1.0);
        let slope = grad.dot(&dq);
        let (energy, merit, pose) = (ev.energy, ev.merit, ev.pose);
        let accepted = backtrack(1.0, 40, |alpha| {
            let trial: Pose = std::array::from_fn(|i| pose[i] + alpha * dq[i]);
            if evaluate_at(model, kind, lengths, &trial, &data.warm, opts, &mut data.trial).is_err() {
                return false;
            }
            let et = &data.trial;
            let armijo = et.energy <= energy + 1e-4 * alpha * slope;
            // Near the minimum U is flat to rounding: judge by the residual.
            let flat = et.energy <= energy + 1e-13 * energy.abs().max(1.0) && et.merit < merit;
            et.merit.is_finite() && (armijo || flat)
        });
        let Some(alpha) = accepted else {
            // No step lowers the energy: at the rounding floor (converged if
            // within the tolerance asked for), or stuck.
            break merit.sqrt() <= opts.wrench_tolerance;
        };
        std::mem::swap(&mut data.eval, &mut data.trial);
        data.keep_warm(lengths);
        let ev = &data.eval;
        let step = (alpha * dq).amax();
        // Converged: a Newton step this short where the residual is solved,
        // or a full one (quadratic convergence leaves the pose far within
        // the step).
        let full = alpha == 1.0 && lin.max(ang) <= 1.0;
        if newton.is_some() && step <= opts.step_tolerance && (full || ev.merit.sqrt() <= opts.wrench_tolerance) {
            break true;
        }
    };
    let ev = &data.eval;
    // Reported on failure too: the caller counts every iteration spent.
    out.iterations = iterations;
    if !converged {
        return Err(CableError::NotConverged {
            iterations,
            residual: ev.merit.sqrt(),
        });
    }
    let pose = upright_pose(&ev.pose, &start, iterations, ev.merit.sqrt())?;
    if !is_stable(&ev.pose, &wrench_jacobian(ev)) {
        return Err(CableError::Unstable {
            iterations,
            residual: ev.merit.sqrt(),
        });
    }
    if kind == CableModel::Line {
        // The tensions of the cables, in IK's buffer (free here).
        let t = &mut data.ik.signed;
        t.clear();
        t.extend(ev.cables.iter().map(|c| c.tension));
        check_tensions(t)?;
    }
    out.pose = pose;
    out.forces.clear();
    out.forces.extend(ev.cables.iter().map(|c| c.ends));
    out.iterations = iterations;
    out.residual = ev.merit.sqrt();
    Ok(())
}
