//! Forward kinematics: unstrained lengths -> the static equilibrium pose of
//! the platform, with the cable forces.
//!
//! * [`seed`]: the start when none is given (the line model's inverse map);
//! * [`coupled`]: the catenary's coupled Newton on pose and forces (fast);
//! * [`energy`]: damped Newton on the potential energy (robust);
//! * [`checks`]: upright, stable, canonical angles;
//! * [`track`]: the start along a trajectory, from the last answers.

mod checks;
mod coupled;
mod energy;
mod seed;
mod track;

pub use track::PoseHistory;

use nalgebra::{Vector2, Vector3};

use crate::catenary::EndForces;
use crate::data::check_data;
use crate::data::{Data, WarmStart};
use crate::equilibrium::validate_lengths;
use crate::error::{CableError, Result};
use crate::force::{catenary_jacobian, catenary_map_total, catenary_solve, CableModel};
use crate::geometry::{cable_geometry_into, line_geometry_into};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::validate_pose;
use crate::pose::Pose;
use crate::pulley;

/// The answer of FK for one set of lengths.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FkSolution {
    /// Equilibrium pose [x, y, z, alpha, beta, gamma] (m, rad).
    pub pose: Pose,
    /// End forces at the platform (H, V_A) (N), one per cable.
    pub forces: Vec<EndForces>,
    /// Newton iterations, every stage included.
    pub iterations: u32,
    /// Where each cable leaves its anchor towards the platform (m): the
    /// anchor itself, or the exit point on its pulley.
    pub exit_points: Vec<Vector3<f64>>,
    /// Each cable's wrap angle on its pulley (rad); 0 without one.
    pub wrap_angles: Vec<f64>,
    /// Final scaled statics residual (dimensionless).
    pub residual: f64,
}

impl FkSolution {
    /// An empty solution with room for `model`'s cables.
    #[must_use]
    pub fn new(model: &Manipulator) -> Self {
        let m = model.n_cables();
        Self {
            forces: Vec::with_capacity(m),
            exit_points: Vec::with_capacity(m),
            wrap_angles: Vec::with_capacity(m),
            ..Self::default()
        }
    }
}

/// FK into `out`: the equilibrium pose of the platform hung on cables of
/// unstrained `lengths` (one per cable), the minimum of the potential energy
/// continuous with the start.
///
/// The start is `guess` when given. Otherwise the line model's FK is found
/// from the model's home pose by Newton on its inverse kinematics, and the
/// catenary FK starts from that line solution. Either way the result is the
/// hanging, upright equilibrium continuous with the start, its angles in the
/// representation nearest the start's.
///
/// # Errors
/// [`crate::CableError::InvalidInput`] for non-positive or non-finite lengths, a
/// non-finite guess or `data` sized for another model;
/// [`crate::CableError::NotConverged`] if Newton stalls;
/// [`crate::CableError::Flipped`] if it ends upside down;
/// [`crate::CableError::Unstable`] at a saddle of the energy;
/// [`crate::CableError::SlackCable`] if a straight cable ends slack.
pub fn fk_into(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    guess: Option<&Pose>,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    opts.validate()?;
    solve(model, kind, lengths, guess, data, opts, out)?;
    fill_exits(model, kind, lengths, data, out)
}

fn solve(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    guess: Option<&Pose>,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    validate_lengths(model, lengths)?;
    check_data(model, data)?;
    if let Some(g) = guess {
        validate_pose(g, "guess")?;
        return catenary_first(model, kind, lengths, g, data, opts, out);
    }
    match kind {
        CableModel::Line => {
            let (seed, used, rest) = seed::split_budget(model, lengths, data, opts);
            energy::newton(model, CableModel::Line, lengths, &seed, data, &rest, out)?;
            out.iterations += used;
            Ok(())
        }
        CableModel::Catenary => {
            let (seed, used, rest) = seed::split_budget(model, lengths, data, opts);
            // The seed is the line FK's pose (for six cables its inverse map
            // solved to 1e-9), the natural start. Where that fails (lengths
            // whose sag the line model reads as slack) the energy descent
            // from home still finds the equilibrium, if more slowly.
            match catenary_first(model, kind, lengths, &seed, data, &rest, out) {
                Ok(()) => {
                    out.iterations += used;
                    Ok(())
                }
                Err(first) => {
                    // `iterations` counts every iteration spent, the failed start's too.
                    let mut spent = used + first.iterations().unwrap_or(0);
                    match catenary_first(model, kind, lengths, model.home(), data, opts, out) {
                        Ok(()) => {
                            out.iterations += spent;
                            Ok(())
                        }
                        Err(second) => {
                            spent += second.iterations().unwrap_or(0);
                            length_continuation(model, lengths, data, opts, out).map_err(|_| second)?;
                            out.iterations += spent;
                            Ok(())
                        }
                    }
                }
            }
        }
    }
}

/// Steps of [`length_continuation`] at most, and the Newton iterations one
/// step may take (from the last step's answer a step converges in a few; one
/// that does not is halved rather than pursued).
const CONTINUATION_STEPS: u32 = 64;
const STEP_ITERATIONS: u32 = 20;

/// The catenary FK by continuation in the lengths from the home pose's: the
/// lengths move from IK's at `home` to `lengths` in steps, each FK from the
/// last step's answer (where FK converges in a few Newton steps), the step
/// halved where one fails. For lengths whose equilibrium the default starts
/// do not reach (near the workspace's edge, where the line model's seed and
/// the home pose both lie outside the coupled Newton's reach).
///
/// # Errors
/// [`CableError::NotConverged`] where the steps shrink below 1e-4 of the
/// way, or their Newton iterations reach twice `opts.max_iterations`;
/// those of IK at home.
fn length_continuation(
    model: &Manipulator,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    let mut ik = crate::ik::IkSolution::new(model);
    crate::ik::ik_into(model, CableModel::Catenary, model.home(), data, opts, &mut ik)?;
    let home = ik.lengths;
    let mut pose = *model.home();
    let mut at: f64 = 0.0;
    let mut step: f64 = 0.1;
    let mut iterations = 0;
    let mut here = vec![0.0; lengths.len()];
    for _ in 0..CONTINUATION_STEPS {
        // A last resort, within twice the budget of one start.
        let remaining = (2 * opts.max_iterations).saturating_sub(iterations);
        if remaining == 0 {
            break;
        }
        let budget = KinematicsOptions {
            max_iterations: remaining.min(STEP_ITERATIONS),
            ..*opts
        };
        let next = (at + step).min(1.0);
        for ((h, l), x) in home.iter().zip(lengths).zip(here.iter_mut()) {
            *x = h + next * (l - h);
        }
        match catenary_first(model, CableModel::Catenary, &here, &pose, data, &budget, out) {
            Ok(()) => {
                iterations += out.iterations;
                if next >= 1.0 {
                    out.iterations = iterations;
                    return Ok(());
                }
                at = next;
                pose = out.pose;
                step = (2.0 * step).min(0.25);
            }
            Err(e) => {
                iterations += e.iterations().unwrap_or(0);
                step *= 0.25;
                if step < 1e-4 {
                    break;
                }
            }
        }
    }
    Err(CableError::NotConverged {
        iterations,
        residual: f64::NAN,
    })
}

/// [`fk_into`] returning a fresh solution.
///
/// # Errors
/// See [`fk_into`].
pub fn fk(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    guess: Option<&Pose>,
    data: &mut Data,
    opts: &KinematicsOptions,
) -> Result<FkSolution> {
    let mut out = FkSolution::new(model);
    fk_into(model, kind, lengths, guess, data, opts, &mut out)?;
    Ok(out)
}

/// The catenary's coupled Newton (fast, from a good start), then the energy
/// Newton where it does not converge; the line model goes straight to the
/// latter. Over pulleys the catenary has the coupled Newton alone: the
/// energy descent would need the potential of the cable on the pulley.
fn catenary_first(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut FkSolution,
) -> Result<()> {
    if kind == CableModel::Catenary {
        // From the last answer's forces where every cable has one near (a
        // control loop's or a trajectory's last call): the platform's
        // weight fixes them, so they change little as the pose moves, while
        // the forces closing each cable at the start pose change with the
        // stiffness times the start's error (measured: 3 Newton steps
        // against 4 from solved cables, 1 cm and 10 mrad away, and no more
        // from a trajectory's extrapolated start). Should that fail, from
        // the cables solved at the start.
        let mut coupled = Err(CableError::NotConverged {
            iterations: 0,
            residual: f64::INFINITY,
        });
        // Both within the one budget of Newton steps.
        let mut spent = 0;
        for last_forces in [true, false] {
            if spent > 0 && spent >= opts.max_iterations {
                break;
            }
            let budget = KinematicsOptions {
                max_iterations: opts.max_iterations - spent,
                ..*opts
            };
            if start_forces(model, lengths, start, data, opts, last_forces) {
                coupled = coupled::coupled_newton(model, lengths, start, data, &budget, out);
                match &coupled {
                    Ok(()) => break,
                    Err(e) => spent += e.iterations().unwrap_or(0),
                }
            }
        }
        match coupled {
            Ok(()) => {
                out.iterations += spent;
                // The warm starts at the answer's (canonical) pose: the last
                // Newton evaluation's where that is the pose itself.
                let reuse = out.pose == data.coupled.pose;
                if !reuse {
                    cable_geometry_into(model, &out.pose, &mut data.ik.geometry);
                }
                for (i, w) in data.warm.iter_mut().enumerate() {
                    let f = out.forces[i];
                    let (g, ev) = if reuse {
                        (&data.coupled.geometry[i], data.coupled.evals[i])
                    } else {
                        let g = &data.ik.geometry[i];
                        (g, catenary_map_total(&model.cables()[i], f, lengths[i]))
                    };
                    let (_, gain) = catenary_jacobian(g, f, &ev);
                    *w = Some(WarmStart {
                        forces: f,
                        span: g.span,
                        height: g.height,
                        gain,
                        length: lengths[i],
                        length_rate: -(gain * Vector2::new(ev.d_length[0], ev.d_length[1])),
                    });
                }
                return Ok(());
            }
            Err(e) if model.has_pulleys() => return Err(e),
            Err(_) => {}
        }
    }
    energy::newton(model, kind, lengths, start, data, opts, out)
}

/// The exit points and wrap angles of an FK answer.
fn fill_exits(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    data: &mut Data,
    out: &mut FkSolution,
) -> Result<()> {
    out.exit_points.clear();
    out.wrap_angles.clear();
    if !model.has_pulleys() {
        out.exit_points.extend(model.cables().iter().map(|c| c.anchor));
        out.wrap_angles.resize(model.n_cables(), 0.0);
        return Ok(());
    }
    let geometry = &mut data.ik.geometry;
    match kind {
        CableModel::Line => line_geometry_into(model, &out.pose, geometry)?,
        CableModel::Catenary => cable_geometry_into(model, &out.pose, geometry),
    }
    for (i, (g, spec)) in geometry.iter().zip(model.cables()).enumerate() {
        let r = spec.pulley_radius;
        if kind == CableModel::Catenary && r > 0.0 {
            let (free, _) = pulley::free_length(out.forces[i], lengths[i], spec.cable, r)?;
            let exit = pulley::catenary_exit(out.forces[i], free, spec.cable, r);
            out.exit_points.push(g.catenary_exit_point(spec, &exit));
            out.wrap_angles.push(exit.wrap);
        } else {
            out.exit_points.push(g.exit_point);
            out.wrap_angles.push(g.wrap_angle);
        }
    }
    Ok(())
}

/// Every cable's force at the start pose into the coupled Newton's: with
/// `last_forces`, each cable's last answer's forces as they are (false
/// unless every cable has one from end points and a length within 1% of
/// these); else solved there (from the warm start's first-order prediction
/// at the start's geometry and lengths), false if a solve fails.
fn start_forces(
    model: &Manipulator,
    lengths: &[f64],
    start: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    last_forces: bool,
) -> bool {
    let geometry = &mut data.coupled.geometry;
    cable_geometry_into(model, start, geometry);
    for (i, (g, spec)) in geometry.iter().zip(model.cables()).enumerate() {
        if last_forces {
            match data.warm[i] {
                Some(last) if last.near(g, lengths[i]) => {
                    data.coupled.forces[i] = last.forces;
                    continue;
                }
                _ => return false,
            }
        }
        let w = data.warm[i].map(|w| w.predict(g, lengths[i]));
        match catenary_solve(spec, g, lengths[i], w, &opts.cable) {
            Ok(s) => data.coupled.forces[i] = s.forces,
            Err(_) => return false,
        }
    }
    true
}
