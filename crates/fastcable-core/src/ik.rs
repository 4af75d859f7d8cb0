//! Inverse kinematics: pose -> the six unstrained lengths that hold the
//! platform there in static equilibrium, with the cable forces.

use nalgebra::{Matrix2, Matrix6, Vector2, Vector3, Vector6};

use crate::catenary::{self, EndForces};
use crate::error::{finite, CableError, Result};
use crate::force::CableModel;
use crate::geometry::{cable_geometry, CableGeometry};
use crate::line;
use crate::model::{Manipulator, N_CABLES};
use crate::pose::Pose;
use crate::statics::{line_tensions, required_wrench, signed_line_tensions, solve6};

/// Options of the kinematics solvers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicsOptions {
    /// Relative tolerance of the cable equations (m per m of chord).
    pub length_tolerance: f64,
    /// Tolerance of the statics residual, relative to the platform weight
    /// (forces) and weight times platform radius (moments).
    pub wrench_tolerance: f64,
    /// FK: converged when the last Newton step is below this (m and rad).
    pub step_tolerance: f64,
    /// Bound on outer Newton iterations.
    pub max_iterations: u32,
    /// Options of the inner single-cable solves.
    pub cable: catenary::SolverOptions,
}

impl Default for KinematicsOptions {
    fn default() -> Self {
        Self {
            length_tolerance: 1e-12,
            wrench_tolerance: 1e-11,
            step_tolerance: 1e-11,
            max_iterations: 60,
            cable: catenary::SolverOptions::default(),
        }
    }
}

/// The answer of IK at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Unstrained lengths l0 (m).
    pub lengths: [f64; N_CABLES],
    /// End forces at the platform (H, V_A) (N). For the line model,
    /// H = T L / l and V_A = T h / l.
    pub forces: [EndForces; N_CABLES],
    /// Horizontal spans L (m).
    pub span: [f64; N_CABLES],
    /// Heights h = z_B - z_A (m).
    pub height: [f64; N_CABLES],
    /// Chords |B - A| (m).
    pub chord: [f64; N_CABLES],
    /// Newton iterations (0 for the line model, which is direct).
    pub iterations: u32,
    /// Final scaled residual (dimensionless).
    pub residual: f64,
}

impl IkSolution {
    /// Tension magnitude at the platform end of each cable (N).
    #[must_use]
    pub fn tension(&self) -> [f64; N_CABLES] {
        self.forces.map(|f| f.horizontal.hypot(f.vertical_a))
    }
}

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

fn solution_from(
    geometry: &[CableGeometry; N_CABLES],
    lengths: [f64; N_CABLES],
    forces: [EndForces; N_CABLES],
    iterations: u32,
    residual: f64,
) -> Result<IkSolution> {
    let finite = lengths.iter().all(|l| l.is_finite())
        && forces
            .iter()
            .all(|f| f.horizontal.is_finite() && f.vertical_a.is_finite());
    if !finite {
        return Err(CableError::InvalidInput {
            name: "poses",
            value: geometry[0].chord,
            reason: "the model's forces at this pose are beyond floating point range",
        });
    }
    Ok(IkSolution {
        lengths,
        forces,
        span: geometry.map(|g| g.span),
        height: geometry.map(|g| g.height),
        chord: geometry.map(|g| g.chord),
        iterations,
        residual,
    })
}

/// IK with the straight elastic line model (eqs. 13-17 and 21).
///
/// # Errors
/// [`CableError::InvalidInput`] for a non-finite pose,
/// [`CableError::Singular`] for a singular wrench matrix,
/// [`CableError::SlackCable`] if a cable would need a non-positive tension.
pub fn ik_line(model: &Manipulator, q: &Pose) -> Result<IkSolution> {
    validate_pose(q, "poses")?;
    let geometry = cable_geometry(model, q);
    let t = line_tensions(model, &geometry)?;
    let cables = model.cables();
    let lengths = std::array::from_fn(|i| line::line_unstrained_length(geometry[i].chord, t[i], cables[i].ea));
    let forces = std::array::from_fn(|i| {
        let g = &geometry[i];
        EndForces {
            horizontal: t[i] * (g.span / g.chord),
            vertical_a: t[i] * (g.height / g.chord),
        }
    });
    solution_from(&geometry, lengths, forces, 0, 0.0)
}

/// The 6x2 map from a cable's (H, V_A) to its wrench on the platform.
fn force_map(g: &CableGeometry) -> nalgebra::Matrix6x2<f64> {
    let e = g.direction;
    let z = Vector3::z();
    let me = g.lever.cross(&e);
    let mz = g.lever.cross(&z);
    nalgebra::Matrix6x2::from_columns(&[
        Vector6::new(e.x, e.y, e.z, me.x, me.y, me.z),
        Vector6::new(z.x, z.y, z.z, mz.x, mz.y, mz.z),
    ])
}

/// The state of the 18-unknown catenary IK Newton iteration.
#[derive(Clone, Copy)]
struct IkState {
    forces: [EndForces; N_CABLES],
    lengths: [f64; N_CABLES],
}

struct IkEval {
    residual: [Vector2<f64>; N_CABLES],
    compliance: [Matrix2<f64>; N_CABLES],
    d_length: [Vector2<f64>; N_CABLES],
    statics: Vector6<f64>,
    merit: f64,
    length_ok: bool,
}

fn evaluate_ik(
    model: &Manipulator,
    geometry: &[CableGeometry; N_CABLES],
    maps: &[nalgebra::Matrix6x2<f64>; N_CABLES],
    s: &IkState,
    opts: &KinematicsOptions,
) -> IkEval {
    let cables = model.cables();
    let mut residual = [Vector2::zeros(); N_CABLES];
    let mut compliance = [Matrix2::zeros(); N_CABLES];
    let mut d_length = [Vector2::zeros(); N_CABLES];
    let mut statics = -required_wrench(model);
    let mut merit = 0.0;
    let mut length_ok = true;
    for i in 0..N_CABLES {
        let g = &geometry[i];
        let ev = catenary::evaluate(s.forces[i], s.lengths[i], cables[i]);
        let r = Vector2::new(ev.span - g.span, ev.height - g.height);
        let scale = g.chord;
        let tol = opts.length_tolerance * scale + 8.0 * f64::EPSILON * s.lengths[i].max(scale);
        length_ok &= r.norm() <= tol;
        merit += (r.norm() / scale).powi(2);
        residual[i] = r;
        let [[a, b], [_, d]] = ev.compliance;
        compliance[i] = Matrix2::new(a, b, b, d);
        d_length[i] = Vector2::new(ev.d_length[0], ev.d_length[1]);
        statics += maps[i] * Vector2::new(s.forces[i].horizontal, s.forces[i].vertical_a);
    }
    let (fs, ms) = wrench_scales(model);
    merit += (statics.fixed_rows::<3>(0).norm() / fs).powi(2) + (statics.fixed_rows::<3>(3).norm() / ms).powi(2);
    IkEval {
        residual,
        compliance,
        d_length,
        statics,
        merit,
        length_ok,
    }
}

/// Force and moment scales of the statics residual (N, N m).
pub(crate) fn wrench_scales(model: &Manipulator) -> (f64, f64) {
    let fs = model.weight();
    (fs, fs * model.platform_scale())
}

fn wrench_ok(model: &Manipulator, statics: &Vector6<f64>, tol: f64) -> bool {
    let (fs, ms) = wrench_scales(model);
    statics.fixed_rows::<3>(0).norm() <= tol * fs && statics.fixed_rows::<3>(3).norm() <= tol * ms
}

/// IK with the elastic catenary: the 18 equations (six cables' Irvine
/// equations closing on their anchor points, the platform's six equilibrium
/// equations) in the 18 unknowns (l0_i, H_i, V_A_i), by Newton seeded with
/// the line solution. Each step eliminates the per-cable 2x2 blocks and
/// solves a 6x6 system for the length updates.
///
/// # Errors
/// As [`ik_line`]; [`CableError::SlackCable`] if the catenary statics need a
/// cable's H to vanish; [`CableError::NotConverged`] if Newton stalls.
pub fn ik_catenary(model: &Manipulator, q: &Pose, opts: &KinematicsOptions) -> Result<IkSolution> {
    validate_pose(q, "poses")?;
    let geometry = cable_geometry(model, q);
    // Seed from the line model. Sag tilts each cable's pull at the platform
    // by up to about its own weight, so near the edge of the line model's
    // feasible set (a line tension above minus the cable's weight) the
    // catenary decides; beyond it no sag can hold the pose.
    let cables = model.cables();
    let signed = signed_line_tensions(model, &geometry)?;
    let (worst, t_min) = least(&signed);
    if (0..N_CABLES).any(|i| signed[i] < -cables[i].w * geometry[i].chord) {
        return Err(CableError::SlackCable {
            cable: worst,
            tension: t_min,
        });
    }
    let floor = 1e-3 * model.weight();
    let t = signed.map(|t| t.max(floor));
    let maps: [nalgebra::Matrix6x2<f64>; N_CABLES] = std::array::from_fn(|i| force_map(&geometry[i]));
    let mut s = IkState {
        forces: std::array::from_fn(|i| {
            let g = &geometry[i];
            EndForces {
                horizontal: t[i] * (g.span / g.chord),
                vertical_a: t[i] * (g.height / g.chord),
            }
        }),
        lengths: std::array::from_fn(|i| line::line_unstrained_length(geometry[i].chord, t[i], cables[i].ea)),
    };
    for g in &geometry {
        if g.span <= 0.0 {
            return Err(CableError::InvalidInput {
                name: "poses",
                value: g.span,
                reason: "a cable is exactly vertical; catenary IK needs a horizontal span",
            });
        }
    }
    let mut ev = evaluate_ik(model, &geometry, &maps, &s, opts);
    for iteration in 0..opts.max_iterations {
        if ev.length_ok && wrench_ok(model, &ev.statics, opts.wrench_tolerance) {
            return above_ground(
                model,
                q,
                solution_from(&geometry, s.lengths, s.forces, iteration, ev.merit.sqrt())?,
            );
        }
        // Newton: dF_i = -C_i^-1 (r_i + g_i dl0_i); sum_i W_i dF_i = -S.
        let mut m = Matrix6::zeros();
        let mut rhs = ev.statics;
        let mut a = [Vector2::zeros(); N_CABLES];
        let mut b = [Vector2::zeros(); N_CABLES];
        for i in 0..N_CABLES {
            let cinv = ev.compliance[i].try_inverse().ok_or(CableError::Singular {
                what: "cable compliance",
            })?;
            a[i] = cinv * ev.d_length[i];
            b[i] = cinv * ev.residual[i];
            m.set_column(i, &(maps[i] * a[i]));
            rhs -= maps[i] * b[i];
        }
        let dl = solve6(&m, &rhs, "catenary IK Jacobian")?;
        let mut step = [(0.0, Vector2::zeros()); N_CABLES];
        let mut alpha: f64 = 1.0;
        for i in 0..N_CABLES {
            let df = -b[i] - a[i] * dl[i];
            step[i] = (dl[i], df);
            // Keep H and l0 positive: no step may cut them by more than 10x.
            let h = s.forces[i].horizontal;
            if h + df.x < 0.1 * h {
                alpha = alpha.min(0.9 * h / -df.x);
            }
            let l = s.lengths[i];
            if l + dl[i] < 0.1 * l {
                alpha = alpha.min(0.9 * l / -dl[i]);
            }
        }
        let mut accepted = false;
        for _ in 0..40 {
            let mut trial = s;
            for i in 0..N_CABLES {
                trial.lengths[i] += alpha * step[i].0;
                trial.forces[i].horizontal += alpha * step[i].1.x;
                trial.forces[i].vertical_a += alpha * step[i].1.y;
            }
            let et = evaluate_ik(model, &geometry, &maps, &trial, opts);
            if et.merit.is_finite() && et.merit < (1.0 - 1e-4 * alpha) * ev.merit {
                s = trial;
                ev = et;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    if ev.length_ok && wrench_ok(model, &ev.statics, opts.wrench_tolerance) {
        return above_ground(
            model,
            q,
            solution_from(&geometry, s.lengths, s.forces, opts.max_iterations, ev.merit.sqrt())?,
        );
    }
    // Newton stalls with some H driven towards zero where the statics want
    // that cable slack; name the line model's slackest cable if it has one.
    let h = s.forces.map(|f| f.horizontal);
    let (i_h, h_min) = least(&h);
    let h_max = h.iter().copied().fold(0.0, f64::max);
    if t_min <= 0.0 || h_min < 1e-2 * h_max {
        let cable = if t_min <= 0.0 { worst } else { i_h };
        return Err(CableError::SlackCable {
            cable,
            tension: t_min.min(0.0),
        });
    }
    Err(CableError::NotConverged {
        iterations: opts.max_iterations,
        residual: ev.merit.sqrt(),
    })
}

/// Accepts a catenary equilibrium only if no cable sags to the ground: near
/// the edge of the wrench-feasible set the statics ask for ever longer and
/// deeper loops (H -> 0, l0 -> infinity), which in the real installation
/// lie on the ground and hold nothing: those poses need a slack cable.
fn above_ground(model: &Manipulator, q: &Pose, s: IkSolution) -> Result<IkSolution> {
    let geometry = cable_geometry(model, q);
    for (i, (f, g)) in s.forces.iter().zip(&geometry).enumerate() {
        let low = g.anchor.z + catenary::lowest_point_below_a(*f, model.cables()[i]);
        if low < model.ground() {
            return Err(CableError::SlackCable { cable: i, tension: 0.0 });
        }
    }
    Ok(s)
}

/// The index and value of the smallest entry.
fn least(v: &[f64; N_CABLES]) -> (usize, f64) {
    v.iter()
        .copied()
        .enumerate()
        .fold((0, f64::INFINITY), |a, (i, x)| if x < a.1 { (i, x) } else { a })
}

/// IK with either cable model.
///
/// # Errors
/// See [`ik_line`] and [`ik_catenary`].
pub fn ik(model: &Manipulator, kind: CableModel, q: &Pose, opts: &KinematicsOptions) -> Result<IkSolution> {
    match kind {
        CableModel::Line => ik_line(model, q),
        CableModel::Catenary => ik_catenary(model, q, opts),
    }
}
