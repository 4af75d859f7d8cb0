//! Forward kinematics: six unstrained lengths -> the static equilibrium pose
//! of the platform, with the cable forces; and the platform's stiffness.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::catenary::EndForces;
use crate::error::{positive, CableError, Result};
use crate::force::{cable_force, CableForce, CableModel};
use crate::geometry::{cable_geometry, CableGeometry};
use crate::ik::{validate_pose, wrench_scales, KinematicsOptions};
use crate::model::{Manipulator, N_CABLES};
use std::f64::consts::PI;

use crate::pose::{euler_angles, euler_rate_matrix, rotation, skew, Pose};
use crate::statics::{check_tensions, required_wrench, signed_line_tensions, solve6};

/// Per-thread scratch state (Pinocchio's "Data"): warm starts of the
/// single-cable solves. Results never depend on it beyond the iteration
/// count; [`Data::reset`] makes a solve independent of the previous one.
#[derive(Debug, Clone, Default)]
pub struct Data {
    warm: [Option<WarmStart>; N_CABLES],
}

/// A cable's last solution and its sensitivity, to predict the forces at a
/// nearby geometry to first order.
#[derive(Debug, Clone, Copy)]
struct WarmStart {
    forces: EndForces,
    span: f64,
    height: f64,
    gain: nalgebra::Matrix2<f64>,
}

impl WarmStart {
    fn predict(&self, g: &CableGeometry) -> EndForces {
        let d = self.gain * nalgebra::Vector2::new(g.span - self.span, g.height - self.height);
        EndForces {
            horizontal: self.forces.horizontal + d.x,
            vertical_a: self.forces.vertical_a + d.y,
        }
    }
}

impl Data {
    /// Fresh scratch state.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Forgets all warm starts.
    pub fn reset(&mut self) {
        self.warm = [None; N_CABLES];
    }
}

/// The answer of FK for one set of lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution {
    /// Equilibrium pose [x, y, z, alpha, beta, gamma] (m, rad).
    pub pose: Pose,
    /// End forces at the platform (H, V_A) (N).
    pub forces: [EndForces; N_CABLES],
    /// Newton iterations.
    pub iterations: u32,
    /// Final scaled statics residual (dimensionless).
    pub residual: f64,
}

struct FkEval {
    pose: Pose,
    geometry: [CableGeometry; N_CABLES],
    cables: [CableForce; N_CABLES],
    statics: Vector6<f64>,
    merit: f64,
    /// Total potential energy: the cables' and the platform's weight (J).
    energy: f64,
}

fn validate_lengths(lengths: &[f64; N_CABLES]) -> Result<()> {
    for &l in lengths {
        positive("lengths", l)?;
        // Far beyond any cable, and where the cable's weight and stretch
        // would leave floating point.
        if l > 1e9 {
            return Err(CableError::InvalidInput {
                name: "lengths",
                value: l,
                reason: "must be below 1e9 m",
            });
        }
    }
    Ok(())
}

fn evaluate_fk(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64; N_CABLES],
    q: &Pose,
    data: &Data,
    opts: &KinematicsOptions,
) -> Result<FkEval> {
    let geometry = cable_geometry(model, q);
    let cables_props = model.cables();
    let mut statics = -required_wrench(model);
    let mut cables = [CableForce {
        force: Vector3::zeros(),
        jacobian: Matrix3::zeros(),
        ends: EndForces::default(),
        gain: nalgebra::Matrix2::zeros(),
        tension: 0.0,
        energy: 0.0,
        iterations: 0,
    }; N_CABLES];
    for i in 0..N_CABLES {
        let g = &geometry[i];
        if g.chord <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.chord,
                reason: "a platform anchor coincides with its tower point",
            });
        }
        if !(g.chord.is_finite() && g.lever.iter().all(|v| v.is_finite())) {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.chord,
                reason: "the pose puts a cable beyond floating point range",
            });
        }
        let warm = data.warm[i].map(|w| w.predict(g));
        let cf = cable_force(kind, g, lengths[i], cables_props[i], warm, &opts.cable)?;
        if !(cf.force.iter().all(|v| v.is_finite()) && cf.jacobian.iter().all(|v| v.is_finite())) {
            return Err(CableError::InvalidInput {
                name: "lengths",
                value: lengths[i],
                reason: "the cable's force at this pose is beyond floating point range",
            });
        }
        let m = g.lever.cross(&cf.force);
        statics += Vector6::new(cf.force.x, cf.force.y, cf.force.z, m.x, m.y, m.z);
        cables[i] = cf;
    }
    let (fs, ms) = wrench_scales(model);
    let merit = (statics.fixed_rows::<3>(0).norm() / fs).powi(2) + (statics.fixed_rows::<3>(3).norm() / ms).powi(2);
    let energy = cables.iter().map(|c| c.energy).sum::<f64>() + model.weight() * q[2];
    Ok(FkEval {
        energy,
        pose: *q,
        geometry,
        cables,
        statics,
        merit,
    })
}

/// d(wrench)/d(pose), the pose in [x, y, z, alpha, beta, gamma], at fixed
/// unstrained lengths, with each cable's forces re-solved (sag included).
fn wrench_jacobian(ev: &FkEval) -> Matrix6<f64> {
    let forces = ev.cables.map(|c| c.force);
    let jacobians = ev.cables.map(|c| c.jacobian);
    pose_jacobian(&ev.pose, &ev.geometry, &forces, &jacobians)
}

/// d(wrench)/d(pose) from each cable's force on the platform and its
/// derivative d force / d(B - A).
pub(crate) fn pose_jacobian(
    pose: &Pose,
    geometry: &[CableGeometry; N_CABLES],
    forces: &[Vector3<f64>; N_CABLES],
    jacobians: &[Matrix3<f64>; N_CABLES],
) -> Matrix6<f64> {
    // With respect to the twist (dp, dtheta): dA = dp - [r]x dtheta, d(B - A) = -dA.
    let mut jx = Matrix6::zeros();
    for ((g, force), d) in geometry.iter().zip(forces).zip(jacobians) {
        let d = *d;
        let r = skew(&g.lever);
        let f = skew(force);
        let dr = d * r;
        let rd = r * d;
        let mut fp = jx.fixed_view_mut::<3, 3>(0, 0);
        fp -= d;
        let mut ft = jx.fixed_view_mut::<3, 3>(0, 3);
        ft += dr;
        let mut mp = jx.fixed_view_mut::<3, 3>(3, 0);
        mp -= rd;
        let mut mt = jx.fixed_view_mut::<3, 3>(3, 3);
        mt += f * r + rd * r;
    }
    let e = euler_rate_matrix(pose);
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
    jx * t
}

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
    lengths: &[f64; N_CABLES],
    opts: &KinematicsOptions,
) -> Result<[[f64; 6]; 6]> {
    validate_pose(pose, "poses")?;
    validate_lengths(lengths)?;
    let ev = evaluate_fk(model, kind, lengths, pose, &Data::new(), opts)?;
    let k = -wrench_jacobian(&ev);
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
    lengths: &[f64; N_CABLES],
    opts: &KinematicsOptions,
) -> Result<[f64; 6]> {
    validate_pose(pose, "poses")?;
    validate_lengths(lengths)?;
    let ev = evaluate_fk(model, kind, lengths, pose, &Data::new(), opts)?;
    Ok(std::array::from_fn(|i| ev.statics[i]))
}

/// FK: the equilibrium pose of the platform hung on cables of unstrained
/// lengths `lengths`: the minimum of the potential energy (cables plus
/// platform weight) reached by damped Newton on the pose from a start, each
/// cable's forces solved exactly at every iterate.
///
/// The start is `guess` when given. Otherwise the line model's FK is found
/// from the model's home pose by Newton on its inverse kinematics, and the
/// catenary FK starts from that line solution. Either way
/// the result is the hanging, upright equilibrium continuous with the start,
/// its angles in the representation nearest the start's.
///
/// # Errors
/// [`CableError::InvalidInput`] for non-positive or non-finite lengths or a
/// non-finite guess; [`CableError::NotConverged`] if Newton stalls;
/// [`CableError::Flipped`] if it ends upside down;
/// [`CableError::SlackCable`] if a straight cable ends slack.
pub fn fk(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64; N_CABLES],
    guess: Option<&Pose>,
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    validate_lengths(lengths)?;
    if let Some(g) = guess {
        validate_pose(g, "guess")?;
        return catenary_first(model, kind, lengths, g, data, opts);
    }
    match kind {
        CableModel::Line => line_from_home(model, lengths, opts).1,
        CableModel::Catenary => {
            // The seed solves the line model's inverse map to 1e-9: it is the
            // line FK's pose, the natural start. Where that fails (lengths
            // whose sag the line model reads as slack) the energy descent
            // from home still finds the equilibrium, if more slowly.
            let (seed, used, rest) = split_budget(model, lengths, opts);
            catenary_first(model, kind, lengths, &seed, data, &rest)
                .map(|s| FkSolution {
                    iterations: s.iterations + used,
                    ..s
                })
                .or_else(|_| catenary_first(model, kind, lengths, model.home(), data, opts))
        }
    }
}

/// The catenary's coupled Newton (fast, from a good start), then the energy
/// Newton where it does not converge; the line model goes straight to the latter.
fn catenary_first(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64; N_CABLES],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    if kind == CableModel::Catenary {
        let warm = data.warm;
        let geometry = cable_geometry(model, start);
        let forces = (0..N_CABLES).try_fold([EndForces::default(); N_CABLES], |mut acc, i| {
            let g = &geometry[i];
            let w = warm[i].map(|w| w.predict(g));
            let s = crate::catenary::solve(g.span, g.height, lengths[i], model.cables()[i], w, &opts.cable).ok()?;
            acc[i] = s.forces;
            Some(acc)
        });
        if let Some(forces) = forces {
            if let Ok(s) = crate::fk_coupled::coupled_newton(model, lengths, start, forces, opts) {
                let geometry = cable_geometry(model, &s.pose);
                for (i, w) in data.warm.iter_mut().enumerate() {
                    let ev = crate::catenary::evaluate(s.forces[i], lengths[i], model.cables()[i]);
                    let (_, gain) = crate::force::catenary_jacobian(&geometry[i], s.forces[i], &ev);
                    *w = Some(WarmStart {
                        forces: s.forces[i],
                        span: geometry[i].span,
                        height: geometry[i].height,
                        gain,
                    });
                }
                return Ok(s);
            }
        }
    }
    newton(model, kind, lengths, start, data, opts)
}

/// The line model's FK with no guess: quasi-Newton from the home pose on the
/// inverse map, IK_line(q) = lengths (Broyden from a finite-difference Jacobian),
/// whose iterates are poses, so it needs no feasible path in length space;
/// then the energy Newton of [`newton`] from there for the exact
/// equilibrium and its checks. Returns the seed with the result.
fn line_from_home(
    model: &Manipulator,
    lengths: &[f64; N_CABLES],
    opts: &KinematicsOptions,
) -> (Pose, Result<FkSolution>) {
    let (q, used, rest) = split_budget(model, lengths, opts);
    let line = newton(model, CableModel::Line, lengths, &q, &mut Data::new(), &rest).map(|s| FkSolution {
        iterations: s.iterations + used,
        ..s
    });
    (q, line)
}

/// Runs the seed on up to half the iteration budget; returns it, the
/// iterations it used and the options for what remains.
fn split_budget(
    model: &Manipulator,
    lengths: &[f64; N_CABLES],
    opts: &KinematicsOptions,
) -> (Pose, u32, KinematicsOptions) {
    let (q, used) = inverse_map_seed(model, lengths, opts.max_iterations / 2);
    let rest = KinematicsOptions {
        max_iterations: opts.max_iterations - used,
        ..*opts
    };
    (q, used, rest)
}

/// Quasi-Newton from the home pose on IK_line(q) = lengths, with signed
/// tensions so that the map stays smooth through slackness. Returns the last
/// iterate and the iterations.
fn inverse_map_seed(model: &Manipulator, lengths: &[f64; N_CABLES], budget: u32) -> (Pose, u32) {
    let mut q = *model.home();
    let mut iterations = 0;
    let cables = model.cables();
    let lengths_at = |q: &Pose| -> Option<Vector6<f64>> {
        let geometry = cable_geometry(model, q);
        let t = signed_line_tensions(model, &geometry).ok()?;
        Some(Vector6::from_fn(|i, _| {
            crate::line::line_unstrained_length(geometry[i].chord, t[i], cables[i].ea) - lengths[i]
        }))
    };
    let scale = lengths.iter().copied().fold(1.0, f64::max);
    if let Some(mut f) = lengths_at(&q) {
        // Position first, at the home orientation: the lengths see rotations
        // of the small platform only weakly, and a full Newton step from far
        // away can rotate onto another root of the same lengths.
        let mut positions_only = true;
        // The model's Jacobian at home, then Broyden's update: one line IK
        // per iteration.
        let mut jac = model.home_jacobian();
        for _ in 0..budget {
            iterations += 1;
            let dq = if positions_only {
                let j3 = jac.fixed_columns::<3>(0);
                let Some(dp) = (j3.transpose() * j3).lu().solve(&(-(j3.transpose() * f))) else {
                    break;
                };
                Vector6::new(dp.x, dp.y, dp.z, 0.0, 0.0, 0.0)
            } else {
                let Ok(dq) = solve6(&jac, &(-f), "IK Jacobian") else {
                    break;
                };
                dq
            };
            let lin = dq.fixed_rows::<3>(0).amax();
            let ang = dq.fixed_rows::<3>(3).amax() / 0.05;
            let dq = dq / lin.max(ang).max(1.0);
            // Halve the step until the length mismatch shrinks.
            let mut alpha = 1.0;
            let mut next = None;
            for _ in 0..20 {
                let trial: Pose = std::array::from_fn(|i| q[i] + alpha * dq[i]);
                if let Some(ft) = lengths_at(&trial) {
                    if ft.norm() < f.norm() {
                        next = Some((trial, ft));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            let Some((trial, ft)) = next else {
                if positions_only {
                    positions_only = false;
                    continue;
                }
                break;
            };
            if positions_only && ft.norm() > 0.5 * f.norm() {
                positions_only = false;
            }
            let step = Vector6::from_fn(|i, _| trial[i] - q[i]);
            let ss = step.norm_squared();
            if ss > 0.0 {
                jac += (ft - f - jac * step) * step.transpose() / ss;
            }
            q = trial;
            f = ft;
            // The energy Newton below takes it from here to full accuracy.
            if f.amax() < 1e-9 * scale {
                break;
            }
        }
    }
    (q, iterations)
}

/// Damped Newton on the pose from `start` (see [`fk`]).
fn newton(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64; N_CABLES],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    let start = *start;
    let mut ev = evaluate_fk(model, kind, lengths, &start, data, opts)?;
    let mut iterations = 0;
    let converged = loop {
        if ev.merit == 0.0 {
            break true;
        }
        if iterations >= opts.max_iterations {
            break false;
        }
        iterations += 1;
        let jq = wrench_jacobian(&ev);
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
            let mut d = -grad;
            d.fixed_rows_mut::<3>(0).scale_mut(0.01 / fs);
            d.fixed_rows_mut::<3>(3).scale_mut(0.01 / ms);
            d
        });
        // Bound one step to 1 m and 0.2 rad: Newton stays on the branch it starts on.
        let lin = dq.fixed_rows::<3>(0).amax();
        let ang = dq.fixed_rows::<3>(3).amax() / 0.2;
        let dq = dq / lin.max(ang).max(1.0);
        let slope = grad.dot(&dq);
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let trial: Pose = std::array::from_fn(|i| ev.pose[i] + alpha * dq[i]);
            if let Ok(et) = evaluate_fk(model, kind, lengths, &trial, data, opts) {
                let armijo = et.energy <= ev.energy + 1e-4 * alpha * slope;
                // Near the minimum U is flat to rounding: judge by the residual.
                let flat = et.energy <= ev.energy + 1e-13 * ev.energy.abs().max(1.0) && et.merit < ev.merit;
                if et.merit.is_finite() && (armijo || flat) {
                    accepted = Some(et);
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some(et) = accepted else {
            // No step lowers the energy: at the rounding floor, or stuck.
            break ev.merit.sqrt() <= 1e3 * opts.wrench_tolerance;
        };
        ev = et;
        for ((w, c), g) in data.warm.iter_mut().zip(&ev.cables).zip(&ev.geometry) {
            *w = Some(WarmStart {
                forces: c.ends,
                span: g.span,
                height: g.height,
                gain: c.gain,
            });
        }
        let step = (alpha * dq).amax();
        if newton.is_some() && step <= opts.step_tolerance && ev.merit.sqrt() <= 1e3 * opts.wrench_tolerance {
            break true;
        }
    };
    if !converged {
        return Err(CableError::NotConverged {
            iterations,
            residual: ev.merit.sqrt(),
        });
    }
    let pose = upright_pose(&ev.pose, &start, iterations, ev.merit.sqrt())?;
    if !is_stable(&ev.pose, &wrench_jacobian(&ev)) {
        return Err(CableError::Unstable {
            iterations,
            residual: ev.merit.sqrt(),
        });
    }
    if kind == CableModel::Line {
        let t: Vec<f64> = ev.cables.iter().map(|c| c.tension).collect();
        check_tensions(&t)?;
    }
    Ok(FkSolution {
        pose,
        forces: ev.cables.map(|c| c.ends),
        iterations,
        residual: ev.merit.sqrt(),
    })
}

/// Refuses a flipped platform; else [`canonical_pose`].
pub(crate) fn upright_pose(q: &Pose, start: &Pose, iterations: u32, residual: f64) -> Result<Pose> {
    let r = rotation(q);
    if r[(2, 2)] <= 0.0 {
        return Err(CableError::Flipped {
            tilt: r[(2, 2)].clamp(-1.0, 1.0).acos(),
            iterations,
            residual,
        });
    }
    Ok(canonical_pose(q, start))
}

/// Whether an equilibrium is stable: the Hessian of the potential energy in
/// pose coordinates, -T^T dS/dq at S = 0 (T maps pose rates to the twist),
/// is positive definite. `jq` is dS/dq there.
pub(crate) fn is_stable(pose: &Pose, jq: &Matrix6<f64>) -> bool {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(3, 3).copy_from(&euler_rate_matrix(pose));
    let h = -(t.transpose() * jq);
    ((h + h.transpose()) * 0.5).cholesky().is_some()
}

/// The same orientation with beta in [-pi/2, pi/2] and alpha, gamma within
/// pi of the reference pose's: the representation continuous with the start.
fn canonical_pose(q: &Pose, reference: &Pose) -> Pose {
    let [a, b, g] = euler_angles(&rotation(q));
    let near = |x: f64, r: f64| x + (2.0 * PI) * ((r - x) / (2.0 * PI)).round();
    [q[0], q[1], q[2], near(a, reference[3]), b, near(g, reference[5])]
}

/// d IK_line / d q at the home pose by forward differences (zero where the
/// line IK is undefined there).
pub(crate) fn home_inverse_jacobian(model: &Manipulator) -> Matrix6<f64> {
    let cables = model.cables();
    let lengths_at = |q: &Pose| -> Option<Vector6<f64>> {
        let geometry = cable_geometry(model, q);
        let t = signed_line_tensions(model, &geometry).ok()?;
        Some(Vector6::from_fn(|i, _| {
            crate::line::line_unstrained_length(geometry[i].chord, t[i], cables[i].ea)
        }))
    };
    let q = *model.home();
    let mut jac = Matrix6::zeros();
    if let Some(f) = lengths_at(&q) {
        for k in 0..6 {
            let h = 1e-7 * (1.0 + q[k].abs());
            let mut qk = q;
            qk[k] += h;
            if let Some(fk) = lengths_at(&qk) {
                jac.set_column(k, &((fk - f) / h));
            }
        }
    }
    jac
}
