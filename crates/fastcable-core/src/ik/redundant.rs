//! IK with the elastic catenary for redundant robots (m > 6): the tension
//! distribution of docs/spec.md on every cable's Irvine equations at its
//! actual end points.
//!
//! For a fixed pose each cable's end forces are a function of its unstrained
//! length alone, F_i(l_i) (the catenary through its two end points), so the
//! problem is one in the m lengths:
//!
//! ```text
//! minimise sum_i phi_i(l_i)   subject to   sum_i W_i F_i(l_i) = f,
//!                                          t_min,i <= lowest, highest tension of cable i <= t_max,i
//! ```
//!
//! phi_i = T_A,i^2 / 2 (min_norm) or (T_A,i - mid_i)^2 / 2 (closest_to_mean),
//! W_i the 6x2 map of cable i's (H, V_A) to the platform wrench. It is
//! solved by sequential quadratic programming from the line model's answer
//! (each cable solved onto its end points at the line model's length):
//! each step linearises the equilibrium, the tension limits and every
//! cable's closure (C_i dF_i + g_i dl_i = -r_i, C_i its compliance), takes
//! the reduced Hessian of the Lagrangian per cable along its curve
//! (phi_i'' - lambda . W_i F_i'', with F_i'' by a difference), and so is the
//! separable box QP of [`crate::distribution`] in the length steps. The
//! forces are unknowns beside the lengths, as in the six-cable IK: one
//! end-point map per cable per step, no inner solve. Should that Newton
//! fail, the same SQP runs again with every cable that strays from its curve
//! solved back onto it before each step. At the fixed point the step
//! vanishes: the cables close, and the KKT conditions hold exactly, with the
//! active set carried from step to step and checked at the end.

use nalgebra::{Matrix6x2, Vector2, Vector6};

use crate::catenary::{self, EndForces, Evaluation};
use crate::data::{Data, IkScratch};
use crate::distribution::{self, Distribution};
use crate::error::{CableError, Result};
use crate::feasibility::slack;
use crate::force::{catenary_cold_start, catenary_map_total, catenary_solve, CableModel};
use crate::geometry::{cable_geometry_into, line_geometry_into};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{required_wrench, wrench_ok};

use super::line::line_seed;
use super::{write_solution, IkSolution};
use crate::taut::{above_ground, compliance_inverse, force_rate, map_residual, straight_start, tension_rates};

/// The objective phi of one cable and its first derivative along the curve.
fn objective_rates(distribution: Distribution, f: EndForces, rate: Vector2<f64>, mid: f64) -> (f64, f64) {
    let t = catenary::norm2(f.horizontal, f.vertical_a);
    let dt = (f.horizontal * rate.x + f.vertical_a * rate.y) / t;
    match distribution {
        Distribution::MinNorm => (0.5 * t * t, t * dt),
        Distribution::ClosestToMean => (0.5 * (t - mid).powi(2), (t - mid) * dt),
    }
}

/// How each SQP iterate meets the cables' Irvine equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Closure {
    /// Newton on the whole KKT system: the cables' end forces are unknowns
    /// beside their lengths, each step linearises their closure too (one
    /// evaluation per cable per step, as the six-cable IK).
    Coupled,
    /// Every cable that a step left far from its curve (1e-6 of its chord)
    /// solved back onto its end points before the next: slower, but each
    /// step's linearisation is taken on (or next to) the cables' curves.
    Solved,
}

/// The catenary IK of a redundant robot, into `out`: Newton on the KKT
/// system with the cables' forces as unknowns, and where that fails the
/// same SQP with the cables solved back onto their end points (both from
/// the line model's answer; `iterations` counts both, within one budget).
///
/// # Errors
/// As the line IK: [`CableError::SlackCable`] where no distribution is
/// admissible (a catenary margin below zero, or its cheaper certificate;
/// see [`by_margin`]); [`CableError::NotConverged`] if the SQP does not
/// converge within `opts.max_iterations` steps at an admissible pose.
pub(crate) fn ik_catenary_redundant(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<()> {
    // The pose and `data` are checked by `ik_catenary`, the only caller.
    let mut iterations = 0;
    let mut lambda = seed(model, q, &mut data.ik, opts)?;
    let residual = match sqp(
        model,
        &mut data.ik,
        opts,
        Closure::Coupled,
        REACH,
        &mut lambda,
        &mut iterations,
    ) {
        Ok(residual) => residual,
        Err(_) => {
            lambda = seed(model, q, &mut data.ik, opts)?;
            match sqp(
                model,
                &mut data.ik,
                opts,
                Closure::Solved,
                REACH,
                &mut lambda,
                &mut iterations,
            ) {
                Ok(residual) => residual,
                Err(e @ (CableError::SlackCable { .. } | CableError::NotConverged { .. })) => {
                    by_margin(model, q, data, opts, out, &mut iterations, e)?
                }
                Err(e) => return Err(e),
            }
        }
    };
    let s = &mut data.ik;
    // Converged: the limits and the active set on the exact tensions (the
    // free lengths are those of the last evaluation, at the answer).
    let cables = model.cables();
    for i in 0..cables.len() {
        let spec = &cables[i];
        let (low, high) = catenary::tension_range(s.state.forces[i], s.free[i].0, spec.cable);
        let slack = 1e-9 * high.max(1.0);
        s.active[i] = if spec.tension_max.is_finite() && (high - spec.tension_max).abs() <= slack {
            1
        } else if (low - spec.tension_min).abs() <= slack && spec.tension_min > 0.0 {
            -1
        } else {
            0
        };
    }
    let residual_norm = crate::statics::wrench_merit(model, &residual).sqrt();
    write_solution(
        model,
        CableModel::Catenary,
        &s.geometry,
        &s.active,
        &s.state.lengths,
        &s.state.forces,
        Some(&s.free),
        iterations,
        residual_norm,
        out,
    )?;
    above_ground(model, &s.geometry, out)
}

/// Where both SQPs give up (a linearised step without an admissible
/// distribution says so of the linearisation only), the catenary margin
/// decides: below zero, no distribution is admissible, and the cable that
/// binds at the margin's distribution is refused (at -inf, the cable the
/// line model loads least, which cannot be held taut); at zero or above,
/// the SQP starts again from the margin's distribution, which is
/// admissible. Before the margin, the cheap certificate of
/// `feasibility::slack` over each cable's admissible states may refuse
/// the pose. Returns the SQP's residual; not converged where it fails
/// again at an admissible pose (and over pulleys, where the margin's
/// lengths are not the SQP's free spans).
fn by_margin(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
    iterations: &mut u32,
    failure: CableError,
) -> Result<Vector6<f64>> {
    let cables = model.cables();
    // The cable the line model loads least, with its tension there.
    let least = |s: &IkScratch| {
        let i = (0..cables.len()).fold(0, |b, i| if s.signed[i] < s.signed[b] { i } else { b });
        (i, s.signed[i])
    };
    // First the cheap certificate: a direction that separates the load
    // from every sum of the cables' admissible states (see
    // `feasibility::slack`).
    seed(model, q, &mut data.ik, opts)?;
    let taut = 1e-3 * model.weight() / cables.len() as f64;
    let floors: Vec<f64> = cables.iter().map(|c| c.tension_min.max(taut)).collect();
    let wrench = required_wrench(model);
    if cables.iter().all(|c| c.tension_max.is_finite())
        && !model.has_pulleys()
        && slack::no_taut_equilibrium(
            model,
            &data.ik,
            &mut data.lp,
            &floors,
            &wrench,
            opts,
            slack::Range::Limits,
        )
    {
        let (cable, tension) = least(&data.ik);
        return Err(CableError::SlackCable { cable, tension });
    }
    let margin = crate::feasibility::wrench_margin(model, model, CableModel::Catenary, q, data, opts, out)?;
    if margin == f64::NEG_INFINITY {
        seed(model, q, &mut data.ik, opts)?;
        let (cable, _) = least(&data.ik);
        return Err(CableError::SlackCable { cable, tension: 0.0 });
    }
    if margin < 0.0 {
        let mut binding = (f64::INFINITY, 0, 0.0);
        for (i, spec) in cables.iter().enumerate() {
            let free = crate::taut::free_length(spec, out.forces[i], out.lengths[i])?;
            let (low, high) = catenary::tension_range(out.forces[i], free, spec.cable);
            let (below, above) = (low - spec.tension_min, spec.tension_max - high);
            if below.min(above) < binding.0 {
                binding = (below.min(above), i, if below < above { low } else { high });
            }
        }
        return Err(CableError::SlackCable {
            cable: binding.1,
            tension: binding.2,
        });
    }
    // An admissible distribution exists: not converged, whatever the
    // linearised steps said, where the SQP does not find the optimum.
    let not_converged = CableError::NotConverged {
        iterations: *iterations,
        residual: match failure {
            CableError::NotConverged { residual, .. } => residual,
            _ => f64::INFINITY,
        },
    };
    if model.has_pulleys() {
        return Err(not_converged);
    }
    // Full steps from an admissible point may leave it (near the edge,
    // the linearised limits of the next step admit nothing): shorter
    // steps stay closer to the curves they linearise.
    for reach in [REACH, 0.1 * REACH, 0.01 * REACH] {
        let mut lambda = seed(model, q, &mut data.ik, opts)?;
        let s = &mut data.ik;
        s.state.lengths.copy_from_slice(&out.lengths);
        s.state.forces.copy_from_slice(&out.forces);
        let mut restart = 1;
        let tried = sqp(model, s, opts, Closure::Solved, reach, &mut lambda, &mut restart);
        *iterations += restart;
        if let Ok(residual) = tried {
            return Ok(residual);
        }
    }
    Err(not_converged)
}

/// The longest step of a cable's length in one SQP step, relative to it.
const REACH: f64 = 0.1;

/// The SQP's start: the line model's first dual step (over the pulleys,
/// where there are), its lengths and straight-cable forces in `s.state`,
/// the catenary's geometry (to the pulleys' entry points) and force maps;
/// returns the step's multipliers.
fn seed(model: &Manipulator, q: &Pose, s: &mut IkScratch, opts: &KinematicsOptions) -> Result<Vector6<f64>> {
    cable_geometry_into(model, q, &mut s.geometry);
    for g in &s.geometry {
        if g.span <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.span,
                reason: "a cable is exactly vertical; catenary IK needs a horizontal span",
            });
        }
    }
    if model.has_pulleys() {
        line_geometry_into(model, q, &mut s.geometry)?;
    }
    let lambda = line_seed(model, s, opts.distribution)?;
    straight_start(model, q, s, 1e-3 * model.weight() / model.n_cables() as f64);
    Ok(lambda)
}

/// The SQP from `s.state` and the multipliers `lambda` until the KKT
/// conditions hold, no step changing a length by more than `reach` of
/// it; counts its steps in `iterations` and returns the platform's wrench
/// residual at the answer.
fn sqp(
    model: &Manipulator,
    s: &mut IkScratch,
    opts: &KinematicsOptions,
    closure: Closure,
    reach: f64,
    lambda: &mut Vector6<f64>,
    iterations: &mut u32,
) -> Result<Vector6<f64>> {
    let cables = model.cables();
    let m = cables.len();
    let wrench = required_wrench(model);
    let mut step_norm = f64::INFINITY;
    loop {
        // Every cable's end-point map (on its end points once solved there).
        let mut residual = wrench;
        let mut closed = true;
        for i in 0..m {
            let (g, spec, l0) = (&s.geometry[i], &cables[i], s.state.lengths[i]);
            // The seed (straight cables) is far from every curve: solved onto
            // them first. `Solved` also solves a cable whose linearisation
            // left it far (1e-6 of its chord) from its curve.
            let mut evaluation = None;
            if *iterations > 0 {
                let e = map_residual(spec, g, s.state.forces[i], l0);
                if closure == Closure::Coupled || e.1.norm() <= 1e-6 * g.chord {
                    evaluation = Some(e);
                }
            }
            let (ev, r, free) = match evaluation {
                Some(e) => e,
                None => {
                    s.state.forces[i] = if *iterations == 0 && closure == Closure::Coupled {
                        catenary_cold_start(spec, g, l0, &opts.cable)?
                    } else {
                        let warm = (*iterations > 0).then_some(s.state.forces[i]);
                        catenary_solve(spec, g, l0, warm, &opts.cable)?.forces
                    };
                    map_residual(spec, g, s.state.forces[i], l0)
                }
            };
            let f = s.state.forces[i];
            s.free[i] = free;
            let tol = opts.length_tolerance * g.chord + 8.0 * f64::EPSILON * l0.max(g.chord);
            let norm = r.norm();
            if !norm.is_finite() {
                return Err(CableError::NotConverged {
                    iterations: *iterations,
                    residual: norm,
                });
            }
            closed &= norm <= tol;
            s.evals[i] = ev;
            s.a[i] = r;
            residual -= s.maps[i] * Vector2::new(f.horizontal, f.vertical_a);
        }
        // Converged when the cables close, the equilibrium holds and the
        // last step moved no length by more than its tolerance (the KKT
        // conditions then hold).
        if closed && wrench_ok(model, &residual, opts.wrench_tolerance) && step_norm <= opts.length_tolerance {
            return Ok(residual);
        }
        if *iterations >= opts.max_iterations {
            return Err(CableError::NotConverged {
                iterations: *iterations,
                residual: step_norm,
            });
        }
        *iterations += 1;
        // The step's QP: min sum h_i d_i^2 / 2 + phi_i' d_i subject to
        // sum J_i d_i = residual - sum W_i dF_i (dF_i the force correction
        // closing cable i at its length) and the linearised limits, scaled
        // to the form of the distribution QP (y_i = sqrt(h_i) d_i).
        let mut rhs = residual;
        for i in 0..m {
            let step = cable_step(
                &cables[i],
                &s.maps[i],
                s.state.forces[i],
                s.state.lengths[i],
                (&s.evals[i], s.free[i]),
                s.a[i],
                s.mid[i],
                lambda,
                opts.distribution,
                reach,
            )?;
            if step.lower > step.upper {
                return Err(CableError::SlackCable {
                    cable: i,
                    tension: step.low,
                });
            }
            rhs -= s.maps[i] * step.correction;
            s.columns[i] = step.column;
            s.preferred[i] = step.preferred;
            s.step_lower[i] = step.lower;
            s.step_upper[i] = step.upper;
            s.step_scale[i] = step.scale;
            s.a[i] = step.correction;
            s.b[i] = step.rate;
        }
        // In the multipliers' change from `lambda`: the QP's targets are then
        // the (small, near the answer) scaled Lagrangian gradients rather
        // than the objective's, whose difference with W^T lambda would sink
        // the step's equilibrium in rounding.
        for i in 0..m {
            s.preferred[i] += s.columns[i].dot(lambda);
        }
        let mut change = Vector6::zeros();
        distribution::solve(
            &s.columns,
            &rhs,
            &s.preferred,
            &s.step_lower,
            &s.step_upper,
            &mut change,
            opts.max_iterations,
            &mut s.signed,
            &mut s.active,
        )?;
        *lambda += change;
        step_norm = 0.0;
        for i in 0..m {
            let d = s.signed[i] / s.step_scale[i];
            step_norm = f64::max(step_norm, d.abs() / s.geometry[i].chord);
            let (rate, correction, f) = (s.b[i], s.a[i], s.state.forces[i]);
            s.state.lengths[i] += d;
            s.state.forces[i] = EndForces {
                horizontal: (f.horizontal + correction.x + rate.x * d).max(0.1 * f.horizontal),
                vertical_a: f.vertical_a + correction.y + rate.y * d,
            };
        }
    }
}

/// One cable's part of an SQP step, in the scaled form of the distribution
/// QP.
struct CableStep {
    /// J_i / sqrt(h_i): the column of the step's wrench matrix.
    column: Vector6<f64>,
    /// -phi_i' / sqrt(h_i).
    preferred: f64,
    /// The bounds on sqrt(h_i) d_i: the linearised tension limits and the
    /// step's reach.
    lower: f64,
    upper: f64,
    /// sqrt(h_i).
    scale: f64,
    /// dF/dl0 along the cable's curve (N/m).
    rate: Vector2<f64>,
    /// The force correction -C^-1 r closing the cable at its length (N).
    correction: Vector2<f64>,
    /// The lowest tension after the correction (N).
    low: f64,
}

/// The step quantities of cable `spec` at forces `f`, length `l0`, its
/// end-point map there with its free length and that length's derivatives
/// in (H, V_A, l0), and closure residual `r` (m), with the equilibrium's
/// multipliers `lambda`, the step bounded by `reach` of the length.
///
/// # Errors
/// [`CableError::Singular`] for a singular compliance.
#[allow(clippy::too_many_arguments)]
fn cable_step(
    spec: &crate::model::CableSpec,
    map: &Matrix6x2<f64>,
    f: EndForces,
    l0: f64,
    (ev, (free, [lh, lv, lt])): (&Evaluation, (f64, [f64; 3])),
    r: Vector2<f64>,
    mid: f64,
    lambda: &Vector6<f64>,
    distribution: Distribution,
    reach: f64,
) -> Result<CableStep> {
    let cable = spec.cable;
    let singular = CableError::Singular {
        what: "cable compliance",
    };
    let cinv = compliance_inverse(ev).ok_or(singular)?;
    let rate = -(cinv * Vector2::new(ev.d_length[0], ev.d_length[1]));
    let correction = -(cinv * r);
    let jac = map * rate;
    // F'' by a difference along the curve, over a step that changes the
    // forces by 1e-7 of themselves: a taut cable's forces vary on the scale
    // of its stretch, far below its length.
    let eps = 1e-7 * catenary::norm2(f.horizontal, f.vertical_a) / rate.norm().max(f64::MIN_POSITIVE);
    let ahead = EndForces {
        horizontal: f.horizontal + eps * rate.x,
        vertical_a: f.vertical_a + eps * rate.y,
    };
    let rate_ahead = force_rate(&catenary_map_total(spec, ahead, l0 + eps)).unwrap_or(rate);
    let curvature = (rate_ahead - rate) / eps;
    let (_, dphi_base) = objective_rates(distribution, f, rate, mid);
    let (_, dphi_ahead) = objective_rates(distribution, ahead, rate_ahead, mid);
    let d2phi = (dphi_ahead - dphi_base) / eps;
    let gauss_newton = jac.norm_squared().max(rate.norm_squared());
    let h = (d2phi - lambda.dot(&(map * curvature))).max(1e-3 * gauss_newton.max(f64::MIN_POSITIVE));
    let scale = h.sqrt();
    // The gradient and the limits at the corrected (closed) forces.
    let fc = EndForces {
        horizontal: (f.horizontal + correction.x).max(0.1 * f.horizontal),
        vertical_a: f.vertical_a + correction.y,
    };
    let (_, dphi) = objective_rates(distribution, fc, rate, mid);
    let dfree = lh * rate.x + lv * rate.y + lt;
    let ((low, dlow), (high, dhigh)) = tension_rates(fc, rate, free, dfree, cable.w);
    let (mut lo, mut hi) = (-reach * l0, reach * l0);
    if dlow < 0.0 {
        hi = hi.min((low - spec.tension_min) / -dlow);
    }
    if spec.tension_max.is_finite() && dhigh < 0.0 {
        lo = lo.max((high - spec.tension_max) / -dhigh);
    }
    Ok(CableStep {
        column: jac / scale,
        preferred: -dphi / scale,
        lower: lo * scale,
        upper: hi * scale,
        scale,
        rate,
        correction,
        low,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic)]
mod tests {
    use super::*;
    use crate::model::CableSpec;
    use nalgebra::Vector3;

    /// FAST's six cables plus two towers at 90 and 270 degrees, with limits
    /// that bind over the poses below, and pulleys of radius `r`.
    fn fast_plus_two(r: f64) -> Manipulator {
        let fast = Manipulator::fast();
        let mut cables: Vec<CableSpec> = fast.cables().to_vec();
        for deg in [90.0f64, 270.0] {
            let a = deg.to_radians();
            cables.push(CableSpec {
                anchor: Vector3::new(20.0 * a.cos(), 20.0 * a.sin(), 18.0),
                attachment: Vector3::new(0.5 * a.cos(), 0.5 * a.sin(), 0.0),
                ..cables[0]
            });
        }
        let cables = cables
            .into_iter()
            .map(|c| c.with_limits(300.0, 950.0).with_pulley(r))
            .collect();
        Manipulator::new(cables, fast.mass(), fast.gravity(), *fast.home()).unwrap()
    }

    /// The coupled Newton and the SQP on solved cables reach the same
    /// answer (the fallback is exact, not a second opinion), with and
    /// without pulleys, limits active on some poses.
    #[test]
    fn both_closures_reach_the_same_distribution() {
        let opts = KinematicsOptions::default();
        let mut active_seen = 0;
        for r in [0.0, 0.15] {
            let model = fast_plus_two(r);
            let mut data = Data::new(&model);
            for k in 0..40 {
                let t = f64::from(k) / 40.0;
                let q: Pose = [
                    1.2 * (7.0 * t).cos(),
                    1.2 * (5.0 * t).sin(),
                    8.6 + 0.6 * t,
                    0.04 * (3.0 * t).sin(),
                    -0.03 * (2.0 * t).cos(),
                    0.02 * t,
                ];
                let mut answers = Vec::new();
                for closure in [Closure::Coupled, Closure::Solved] {
                    let s = &mut data.ik;
                    let mut lambda = seed(&model, &q, s, &opts).unwrap();
                    let mut iterations = 0;
                    let got = sqp(&model, s, &opts, closure, REACH, &mut lambda, &mut iterations)
                        .map(|_| (s.state.lengths.clone(), s.active.clone()));
                    answers.push(got);
                }
                match (&answers[0], &answers[1]) {
                    (Ok((coupled, active)), Ok((solved, _))) => {
                        for (a, b) in coupled.iter().zip(solved) {
                            assert!((a - b).abs() < 1e-9, "pose {k}, r = {r}: {a} against {b}");
                        }
                        active_seen += usize::from(active.iter().any(|&a| a != 0));
                    }
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("pose {k}, r = {r}: coupled {a:?}, solved {b:?}"),
                }
            }
        }
        assert!(active_seen > 5, "only {active_seen} poses with an active limit");
    }
}
