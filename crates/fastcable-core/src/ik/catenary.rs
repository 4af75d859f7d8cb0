//! IK with the elastic catenary for six cables: the 18 equations in 18
//! unknowns by Newton from the line solution.

use nalgebra::{Matrix2, Matrix6, Matrix6x2, Vector2};

use crate::catenary::EndForces;
use crate::data::{Data, IkEval, IkScratch, IkState};
use crate::error::{CableError, Result};
use crate::force::{catenary_map_total, CableModel};
use crate::geometry::{line_geometry_into, CableGeometry};
use crate::linalg::{backtrack, solve6, sufficient_decrease};
use crate::model::{CableSpec, Manipulator, MIN_CABLES};
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{least, required_wrench, signed_line_tensions, wrench_merit, wrench_ok};

use super::{write_solution, IkSolution};
use crate::data::check_data;
use crate::pose::validate_pose;
use crate::taut::{above_ground, straight_start};

fn evaluate_ik(
    model: &Manipulator,
    cables: &[CableSpec],
    geometry: &[CableGeometry],
    maps: &[Matrix6x2<f64>],
    s: &IkState,
    opts: &KinematicsOptions,
    out: &mut IkEval,
) {
    let mut statics = -required_wrench(model);
    let mut merit = 0.0;
    let mut length_ok = true;
    let n = geometry.len();
    // Every slice cut to n: the compiler then drops the bounds checks.
    let (maps, forces, lengths) = (&maps[..n], &s.forces[..n], &s.lengths[..n]);
    let (residual, compliance, d_length) = (&mut out.residual[..n], &mut out.compliance[..n], &mut out.d_length[..n]);
    for (i, (g, spec)) in geometry.iter().zip(cables).enumerate() {
        let ev = catenary_map_total(spec, forces[i], lengths[i]);
        let r = Vector2::new(ev.span - g.span, ev.height - g.height);
        let scale = g.chord;
        let tol = opts.length_tolerance * scale + 8.0 * f64::EPSILON * lengths[i].max(scale);
        length_ok &= r.norm() <= tol;
        merit += (r.norm() / scale).powi(2);
        residual[i] = r;
        let [[a, b], [c, d]] = ev.compliance;
        compliance[i] = Matrix2::new(a, b, c, d);
        d_length[i] = Vector2::new(ev.d_length[0], ev.d_length[1]);
        statics += maps[i] * Vector2::new(forces[i].horizontal, forces[i].vertical_a);
    }
    out.merit = merit + wrench_merit(model, &statics);
    out.statics = statics;
    out.length_ok = length_ok;
}

/// IK with the elastic catenary, into `out`. Six cables: the 18 equations
/// (every cable's Irvine equations closing on its end points, the
/// platform's six equilibrium equations) in the 18 unknowns (l0_i, H_i,
/// V_A_i), by Newton seeded with the line solution; each step eliminates
/// the per-cable 2x2 blocks and solves a 6x6 system for the length updates.
/// More cables: the distribution of `opts.distribution` on the same
/// equations (see the `redundant` module).
///
/// # Errors
/// As [`ik_line`]; [`CableError::SlackCable`] if the catenary statics need a
/// cable's H to vanish; [`CableError::NotConverged`] if Newton stalls.
pub fn ik_catenary(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<()> {
    validate_pose(q, "poses")?;
    check_data(model, data)?;
    if model.n_cables() != MIN_CABLES {
        return super::redundant::ik_catenary_redundant(model, q, data, opts, out);
    }
    let s = &mut data.ik;
    // The line view (over the pulleys, where there are) seeds the Newton.
    line_geometry_into(model, q, &mut s.geometry)?;
    s.active.fill(0);
    let geometry = &s.geometry;
    // Seed from the line model. Sag tilts each cable's pull at the platform
    // by up to about its own weight, so near the edge of the line model's
    // feasible set (a line tension above minus the cable's weight) the
    // catenary decides; beyond it no sag can hold the pose.
    let cables = model.cables();
    signed_line_tensions(model, geometry, &mut s.signed)?;
    let (worst, t_min) = least(&s.signed);
    if s.signed
        .iter()
        .zip(cables)
        .zip(geometry)
        .any(|((t, c), g)| *t < -c.cable.w * g.chord)
    {
        return Err(CableError::SlackCable {
            cable: worst,
            tension: t_min,
        });
    }
    straight_start(model, q, s, 1e-3 * model.weight());
    let geometry = &s.geometry;
    for g in geometry {
        if g.span <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.span,
                reason: "a cable is exactly vertical; catenary IK needs a horizontal span",
            });
        }
    }
    let converged = newton(model, model.cables(), s, opts)?;
    if let Some(iterations) = converged {
        return finish(model, s, iterations, out);
    }
    // The direct Newton failed. Where the line model holds the pose, follow
    // its solution as the cables' weight grows from almost nothing to
    // theirs: the path either reaches the pose's catenary equilibrium or
    // ends where a cable can no longer hold its share (a fold of the path),
    // the certificate that the pose needs that cable slack.
    if t_min > 0.0 {
        let iterations = opts.max_iterations;
        return match weight_continuation(model, q, s, opts)? {
            Continuation::Reached => finish(model, s, iterations, out),
            Continuation::Folded { cable } => Err(CableError::SlackCable { cable, tension: 0.0 }),
        };
    }
    let s = &mut data.ik;
    // Newton stalls with some H driven towards zero where the statics want
    // that cable slack; name the line model's slackest cable if it has one.
    let (i_h, h_min) = s
        .state
        .forces
        .iter()
        .map(|f| f.horizontal)
        .enumerate()
        .fold((0, f64::INFINITY), |a, (i, x)| if x < a.1 { (i, x) } else { a });
    let h_max = s.state.forces.iter().map(|f| f.horizontal).fold(0.0, f64::max);
    if t_min <= 0.0 || h_min < 1e-2 * h_max {
        let cable = if t_min <= 0.0 { worst } else { i_h };
        return Err(CableError::SlackCable {
            cable,
            tension: t_min.min(0.0),
        });
    }
    Err(CableError::NotConverged {
        iterations: opts.max_iterations,
        residual: s.eval.merit.sqrt(),
    })
}

/// Where the weight continuation of [`weight_continuation`] ends.
enum Continuation {
    /// At the cables' full weight: the solution is in the scratch state.
    Reached,
    /// At a fold before it, where this cable holds least for its weight.
    Folded { cable: usize },
}

/// Newton iterations a continuation step may take.
const CONTINUATION_ITERATIONS: u32 = 20;

/// Follows the six-cable catenary IK from the line model's solution (held
/// by almost weightless cables) as the cables' weight grows to theirs, each
/// step's Newton from the last step's solution. Sag turns each cable's pull
/// downwards by up to its own weight, so a cable whose line tension is small
/// for its weight sags more as the weight grows; where no equilibrium lies
/// near the path any more (the step falls below 1e-7 of the weight: a fold,
/// where the Jacobian is singular), that cable can hold no share of the
/// load at the pose's full weight: the pose needs it slack.
///
/// # Errors
/// [`CableError::NotConverged`] where even the weightless start does not
/// solve; those of the Newton.
fn weight_continuation(
    model: &Manipulator,
    q: &Pose,
    s: &mut IkScratch,
    opts: &KinematicsOptions,
) -> Result<Continuation> {
    let full = model.cables();
    let mut scaled: Vec<CableSpec> = full.to_vec();
    let weigh = |scaled: &mut [CableSpec], f: f64| {
        for (c, o) in scaled.iter_mut().zip(full) {
            c.cable.w = o.cable.w * f;
        }
    };
    line_geometry_into(model, q, &mut s.geometry)?;
    signed_line_tensions(model, &s.geometry, &mut s.signed)?;
    straight_start(model, q, s, 1e-3 * model.weight());
    let budget = KinematicsOptions {
        max_iterations: CONTINUATION_ITERATIONS,
        ..*opts
    };
    let mut f = 1e-6;
    weigh(&mut scaled, f);
    if newton(model, &scaled, s, &budget)?.is_none() {
        return Err(CableError::NotConverged {
            iterations: opts.max_iterations,
            residual: s.eval.merit.sqrt(),
        });
    }
    let mut saved = s.state.clone();
    let mut step = 0.05;
    while step >= 1e-7 {
        let next = (f + step).min(1.0);
        weigh(&mut scaled, next);
        if newton(model, &scaled, s, &budget)?.is_some() {
            if next >= 1.0 {
                return Ok(Continuation::Reached);
            }
            f = next;
            saved.clone_from(&s.state);
            step = (2.0 * step).min(0.25);
        } else {
            s.state.clone_from(&saved);
            step *= 0.25;
        }
    }
    // The cable that holds least for its weight at the fold.
    let cable = s
        .state
        .forces
        .iter()
        .zip(&s.geometry)
        .zip(full)
        .map(|((force, g), c)| force.horizontal / (c.cable.w * g.chord))
        .enumerate()
        .fold((0, f64::INFINITY), |a, (i, x)| if x < a.1 { (i, x) } else { a })
        .0;
    Ok(Continuation::Folded { cable })
}

/// The catenary IK's Newton on the state in `s` (the cables `cables`, their
/// geometry and force maps in `s`): `Some(iterations)` once it converges,
/// `None` where it stalls or runs out of iterations.
///
/// # Errors
/// [`CableError::Singular`] for a singular cable compliance or Jacobian.
fn newton(
    model: &Manipulator,
    cables: &[CableSpec],
    s: &mut IkScratch,
    opts: &KinematicsOptions,
) -> Result<Option<u32>> {
    let geometry = &s.geometry;
    let maps = &s.maps;
    let m_cables = geometry.len();
    evaluate_ik(model, cables, geometry, maps, &s.state, opts, &mut s.eval);
    for iteration in 0..opts.max_iterations {
        if s.eval.length_ok && wrench_ok(model, &s.eval.statics, opts.wrench_tolerance) {
            return Ok(Some(iteration));
        }
        // Newton: dF_i = -C_i^-1 (r_i + g_i dl0_i); sum_i W_i dF_i = -S.
        // Every slice cut to n: the compiler then drops the bounds checks.
        let n = m_cables;
        let (a, b, step) = (&mut s.a[..n], &mut s.b[..n], &mut s.step[..n]);
        let (compliance, d_length, residual) = (&s.eval.compliance[..n], &s.eval.d_length[..n], &s.eval.residual[..n]);
        let (forces, lengths) = (&s.state.forces[..n], &s.state.lengths[..n]);
        let mut m = Matrix6::zeros();
        let mut rhs = s.eval.statics;
        for (i, col) in m.column_iter_mut().enumerate().take(n) {
            let cinv = compliance[i].try_inverse().ok_or(CableError::Singular {
                what: "cable compliance",
            })?;
            a[i] = cinv * d_length[i];
            b[i] = cinv * residual[i];
            let mut col = col;
            col.copy_from(&(maps[i] * a[i]));
            rhs -= maps[i] * b[i];
        }
        let dl = solve6(&m, &rhs, "catenary IK Jacobian")?;
        let mut alpha: f64 = 1.0;
        for i in 0..n {
            let df = -b[i] - a[i] * dl[i];
            step[i] = (dl[i], df);
            // Keep H and l0 positive: no step may cut them by more than 10x.
            let h = forces[i].horizontal;
            if h + df.x < 0.1 * h {
                alpha = alpha.min(0.9 * h / -df.x);
            }
            let l = lengths[i];
            if l + dl[i] < 0.1 * l {
                alpha = alpha.min(0.9 * l / -dl[i]);
            }
        }
        let accepted = backtrack(alpha, 40, |alpha| {
            let (trial_lengths, trial_forces) = (&mut s.trial.lengths[..n], &mut s.trial.forces[..n]);
            let (forces, lengths, step) = (&s.state.forces[..n], &s.state.lengths[..n], &s.step[..n]);
            for i in 0..n {
                trial_lengths[i] = lengths[i] + alpha * step[i].0;
                trial_forces[i] = EndForces {
                    horizontal: forces[i].horizontal + alpha * step[i].1.x,
                    vertical_a: forces[i].vertical_a + alpha * step[i].1.y,
                };
            }
            evaluate_ik(model, cables, geometry, maps, &s.trial, opts, &mut s.trial_eval);
            let take = sufficient_decrease(s.trial_eval.merit, s.eval.merit, alpha);
            if take {
                std::mem::swap(&mut s.state, &mut s.trial);
                std::mem::swap(&mut s.eval, &mut s.trial_eval);
            }
            take
        });
        if accepted.is_none() {
            break;
        }
    }
    if s.eval.length_ok && wrench_ok(model, &s.eval.statics, opts.wrench_tolerance) {
        return Ok(Some(opts.max_iterations));
    }
    Ok(None)
}

/// Packs a converged catenary IK state and checks it (see [`above_ground`]).
fn finish(model: &Manipulator, s: &IkScratch, iterations: u32, out: &mut IkSolution) -> Result<()> {
    write_solution(
        model,
        CableModel::Catenary,
        &s.geometry,
        &s.active,
        &s.state.lengths,
        &s.state.forces,
        None,
        iterations,
        s.eval.merit.sqrt(),
        out,
    )?;
    above_ground(model, &s.geometry, out)
}
