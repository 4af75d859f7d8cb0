//! The catenary's margin of a redundant robot by sequential linear
//! programming in the cables' lowest tensions.
//!
//! Each cable, solved onto its two end points, is one curve of states
//! parametrised by its lowest tension theta_i. Along it the end forces are
//! nearly affine in theta_i (the sag carries about a constant share of the
//! weight, the rest grows with the tension), while in the unstrained length
//! they are far from it (the sag's compliance goes as the tension's inverse
//! cube). So each step linearises the equilibrium in theta,
//!
//! ```text
//! sum_i c_i theta_i = f - sum_i W_i (F_i - F_i' theta_i),   c_i = W_i F_i',
//! ```
//!
//! (F_i' = dF_i/dtheta_i) and each cable's highest tension (its rate over the
//! lowest's is 1 / k_i), and solves the six-row program of
//! [`crate::margin_lp`]:
//!
//! ```text
//! max s   s.t.   t_min,i + s <= theta_i <= theta_i0 + k_i (t_max,i - high_i) - k_i s,
//! ```
//!
//! then moves every cable along its curve to its new lowest tension (its
//! lower limit then holds exactly; only the equilibrium is off, at second
//! order). At a vertex of the program (m - 5 limits active) these are
//! Newton's steps on its active rows.
//!
//! Where the optimum is not a vertex, the steps cycle among the vertices of
//! a nearly flat face; Newton on that face's KKT conditions takes over (see
//! `face`). A step that would take a cable below its floor (1e-3 of the
//! platform's weight per cable) takes the dense program with every cable's
//! floor among its rows.
//!
//! Where both this and the length-space SLP give up, or their distribution
//! sags below the ground, the last resorts box the dense program's steps
//! (its optimum on a face whose vertices take turns) and then also raise
//! each cable's floor to the tension at which it touches the ground.

use nalgebra::{Vector2, Vector6};

use crate::catenary::{self, EndForces};
use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::ik::{write_solution, IkSolution};
use crate::lp::LpOutcome;
use crate::margin_lp::{max_margin, Limits, MarginOutcome, Place};
use crate::model::{CableSpec, Manipulator};
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{required_wrench, wrench_merit, wrench_ok};
use crate::taut::{clear_of_ground, straight_start};

use super::curve::{onto_tension, tangent, OnCurve};
use super::face::{face_holds, face_step};
use super::slack::{no_taut_equilibrium, Range};
use super::{distance, line_margin};

/// The largest share of its lowest tension by which one step may change a
/// cable's: the whole step is scaled down to keep every cable within it (a
/// tenth of it after a face that is not concave).
const TRUST: f64 = 0.5;

/// The steps of the dense program taken freely before its box closes in.
const DENSE_FREE: usize = 8;

/// The box's first half-width, as a share of each cable's tension, and
/// its shrinking at each boxed step that promises no gain.
const BOX: f64 = 0.25;
const BOX_SHRINK: f64 = 0.5;

/// The longest cycle of vertices looked for.
const CYCLE: usize = 6;

/// The working-set changes a face's Newton may make before it gives up.
const FACE_CHANGES: usize = 8;

/// How a step is taken.
#[derive(Debug, Clone, PartialEq)]
enum Mode {
    /// The linear program's vertex.
    Vertex,
    /// The equality QP on the working set: each cable's place (basic ones
    /// free) and the last multipliers of the equilibrium.
    Face(Vec<Place>, Vector6<f64>),
}

/// The margin (N) at pose `q` with the maximising distribution in `out`;
/// `None` where this method does not apply or does not settle within
/// `opts.max_iterations` steps (an infinite limit, a step below the
/// cables' floor, a cable that does not solve, a face whose Newton does
/// not converge): the caller's method decides.
///
/// # Errors
/// [`CableError::Singular`] for a singular wrench matrix or compliance.
pub(super) fn tension_slp(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<Option<f64>> {
    slp(model, q, data, opts, out, None, false)
}

/// [`tension_slp`] with the dense program's steps boxed after the first
/// few, and then also with the ground among the limits: the last resort
/// where the steps cycle about an optimum on a face of that program, or
/// their distribution sags below the ground.
///
/// The ground bounds each cable's lowest tension from below, exactly: the
/// tension at which its catenary's lowest point touches the ground, found
/// along its curve (the sag only deepens as the tension falls). So a
/// program without a distribution above those bounds is the certificate
/// that none clears the ground: -inf.
///
/// # Errors
/// As [`tension_slp`].
pub(super) fn tension_slp_boxed(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<Option<f64>> {
    match slp(model, q, data, opts, out, Some(DENSE_FREE), false)? {
        Some(v) => Ok(Some(v)),
        None => slp(model, q, data, opts, out, Some(DENSE_FREE), true),
    }
}

/// [`tension_slp`]'s steps; with `boxed`, every cable keeps within a box
/// about its tension from the dense program's step after that many on,
/// shrinking at each; with `ground`, each cable's floor is at least its
/// ground tension.
fn slp(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
    boxed: Option<usize>,
    ground: bool,
) -> Result<Option<f64>> {
    let cables = model.cables();
    let m = cables.len();
    let floors = match start(model, q, data, opts, ground, None)? {
        Start::Floors(floors) => floors,
        Start::Margin(margin) => return Ok(margin),
    };
    let wrench = required_wrench(model);
    // The tension a length error at the length tolerance makes.
    let tolerance = opts.length_tolerance * cables.iter().map(|c| c.cable.ea).fold(0.0, f64::max);
    let (s, lp) = (&mut data.ik, &mut data.lp);
    lp.lower.clear();
    lp.lower.extend(cables.iter().map(|c| c.tension_min));
    lp.lower_slope.clear();
    lp.lower_slope.resize(m, 1.0);
    lp.upper.resize(m, 0.0);
    lp.upper_slope.resize(m, 0.0);
    lp.rise.resize(m, 0.0);
    lp.high_bound.resize(m, 0.0);
    lp.high.resize(m, 0.0);
    let mut mode = Mode::Vertex;
    // The last vertices' places, newest last: a cycle returns to one of
    // them other than the last.
    let mut history: Vec<Vec<Place>> = Vec::with_capacity(CYCLE);
    let mut last_step = f64::INFINITY;
    let mut changes = 0;
    let mut trust = TRUST;
    let mut dense_steps: usize = 0;
    // The box's half-width (a share of each tension) and the last boxed
    // program's value.
    let mut half_width = BOX;

    let mut last_value = f64::NEG_INFINITY;
    for iterations in 0..=opts.max_iterations as usize {
        // The linearisation at the iterate, from each cable's state on its
        // curve and its rates there.
        let mut residual = wrench;
        let mut rhs = wrench;
        for i in 0..m {
            let (spec, f) = (&cables[i], s.state.forces[i]);
            let force = s.maps[i] * Vector2::new(f.horizontal, f.vertical_a);
            let column = s.maps[i] * s.step[i].1;
            residual -= force;
            rhs -= force - column * s.signed[i];
            s.columns[i] = column;
            // high + rise (theta' - theta) <= t_max - s
            lp.high_bound[i] = spec.tension_max - lp.high[i] + lp.rise[i] * s.signed[i];
            lp.upper[i] = lp.high_bound[i] / lp.rise[i];
            lp.upper_slope[i] = 1.0 / lp.rise[i];
        }
        let balanced = wrench_ok(model, &residual, opts.wrench_tolerance);
        if balanced && last_step <= tolerance {
            let holds = match &mut mode {
                Mode::Face(places, lambda) => face_holds(&s.signed, lp, places, lambda, &s.columns, tolerance),
                Mode::Vertex => true,
            };
            if holds {
                return finish(model, s, iterations, &residual, out);
            }
            changes += 1;
            if changes > FACE_CHANGES {
                return Ok(None);
            }
            last_step = f64::INFINITY;
        }
        if iterations == opts.max_iterations as usize {
            break;
        }
        let limits = Limits {
            lower: &lp.lower,
            lower_slope: &lp.lower_slope,
            upper: &lp.upper,
            upper_slope: &lp.upper_slope,
        };
        let six_rows = mode == Mode::Vertex
            && lp.rise[..m].iter().all(|r| *r > 0.0)
            && matches!(
                max_margin(&s.columns[..m], &rhs, limits, &mut lp.margin),
                MarginOutcome::Optimal(_)
            )
            && lp.margin.tensions.iter().zip(&floors).all(|(t, f)| t >= f);
        if mode == Mode::Vertex && !six_rows {
            // Below the floor, or a highest tension that rises as the lowest
            // falls: the dense program with every cable's three rows,
            // theta >= t_min + s, theta >= floor and the linearised
            // highest <= t_max - s.
            //
            // Where only a few limits bind, that program's optimum is a
            // face, and its vertices can take turns as the answer from one
            // linearisation to the next: the steps cycle. Boxed, past its
            // first steps, every cable keeps within a box about its
            // tension that shrinks at each step, so the steps settle.
            dense_steps += 1;
            let boxed = boxed.is_some_and(|free| dense_steps > free).then_some(half_width);
            match dense_program(model, s, lp, &floors, &rhs, boxed)? {
                LpOutcome::Optimal(v) => {
                    lp.last[..m].copy_from_slice(&lp.tensions_out[..m]);
                    // A boxed step that promises no more than the last one
                    // did: the steps are turning about the optimum.
                    if boxed.is_some() {
                        if v <= last_value {
                            half_width *= BOX_SHRINK;
                        }
                        last_value = v;
                    }
                }
                LpOutcome::Unbounded | LpOutcome::Failed => return Ok(None),
                // No distribution keeps every cable above its floor (a
                // boxed program's says only that none does in the box).
                LpOutcome::Infeasible if boxed.is_some() => return Ok(None),
                // The linearisation has none: -inf where no taut
                // equilibrium exists at all (see `slack`), else this
                // method gives up.
                LpOutcome::Infeasible => {
                    // (Tried once a pose: a failed certificate fails again.)
                    if !lp.slack_uncertified && no_taut_equilibrium(model, s, lp, &floors, &wrench, opts, Range::Taut) {
                        return Ok(Some(f64::NEG_INFINITY));
                    }
                    lp.slack_uncertified = true;
                    return Ok(None);
                }
            }
            history.clear();
        } else if mode == Mode::Vertex {
            let places = lp.margin.places();
            // A vertex left for others and back: the face they share, the
            // limits active at every vertex of the cycle.
            let back = history.iter().rposition(|h| h.as_slice() == places);
            match back {
                Some(k) if k + 1 < history.len() && last_step > tolerance => {
                    let shared = (0..m)
                        .map(|i| {
                            let p = places[i];
                            if history[k..].iter().all(|h| h[i] == p) {
                                p
                            } else {
                                Place::Basic
                            }
                        })
                        .collect();
                    mode = Mode::Face(shared, -lp.margin.dual);
                }
                _ => {
                    if history.len() == CYCLE {
                        history.remove(0);
                    }
                    history.push(places.to_vec());
                    lp.last[..m].copy_from_slice(&lp.margin.tensions);
                }
            }
        }
        if let Mode::Face(places, lambda) = &mut mode {
            match face_step(cables, s, lp, &residual, places, lambda, opts.length_tolerance) {
                Some(target) => lp.last[..m].copy_from_slice(&target[..m]),
                // Once, where the face is not concave: back to the
                // vertices, in shorter steps (the cycle may be the
                // linearisation's over long ones).
                None if trust == TRUST => {
                    mode = Mode::Vertex;
                    history.clear();
                    trust *= 0.1;
                    last_step = f64::INFINITY;
                    continue;
                }
                None => return Ok(None),
            }
        }
        // The whole step scaled to keep every cable within the trust, and
        // above its floor (the face's QP knows no limits off its set).
        let scale = (0..m).fold(1.0, |a: f64, i| {
            let (theta, target) = (s.signed[i], lp.last[i]);
            let d = (target - theta).abs();
            let a = a.min(trust * theta / d.max(f64::MIN_POSITIVE));
            if target < floors[i] {
                a.min(0.5 * (theta - floors[i]) / (theta - target))
            } else {
                a
            }
        });
        last_step = if scale < 1.0 { f64::INFINITY } else { 0.0 };
        for i in 0..m {
            let d = scale * (lp.last[i] - s.signed[i]);
            last_step = last_step.max(d.abs());
            let Some(on) = onto_tension(
                &cables[i],
                &s.geometry[i],
                tangent(s, i, d),
                s.signed[i] + d,
                opts.length_tolerance,
            ) else {
                return Ok(None);
            };
            keep(i, &on, s, lp);
        }
    }
    Ok(None)
}

/// How an SLP in the lowest tensions starts at a pose.
pub(super) enum Start {
    /// Every cable on its curve (in `data`), with its floor (N).
    Floors(Vec<f64>),
    /// The answer without a step: +inf where internal forces raise every
    /// tension without bound; `None` where the method does not apply (an
    /// infinite limit) or a cable does not solve.
    Margin(Option<f64>),
}

/// The start of an SLP in the lowest tensions at pose `q`: the line
/// model's optimum (see [`line_margin`]), or each cable's lowest tension
/// in `seed` (N), and every cable onto its curve there (see
/// [`onto_curves`]).
///
/// # Errors
/// [`CableError::Singular`] for a singular wrench matrix.
pub(super) fn start(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    ground: bool,
    seed: Option<&[f64]>,
) -> Result<Start> {
    if model.cables().iter().any(|c| !c.tension_max.is_finite()) {
        return Ok(Start::Margin(None));
    }
    if line_margin(model, q, data)?.is_none() {
        return Ok(Start::Margin(Some(f64::INFINITY)));
    }
    if let Some(seed) = seed {
        data.ik.signed[..seed.len()].copy_from_slice(seed);
    }
    Ok(match onto_curves(model, q, data, opts, ground)? {
        Some(floors) => Start::Floors(floors),
        None => Start::Margin(None),
    })
}

/// Every cable of pose `q` onto its curve, from the line model's optimal
/// distribution in `data.ik.signed` (see [`line_margin`]), with its rates
/// in `data.ik` and `data.lp`; and each cable's floor: 1e-3 of the
/// platform's weight over m, and with `ground` at least the tension at
/// which it clears the ground. `None` where a cable does not solve.
fn onto_curves(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    ground: bool,
) -> Result<Option<Vec<f64>>> {
    let cables = model.cables();
    let m = cables.len();
    let floor = 1e-3 * model.weight() / m as f64;
    straight_start(model, q, &mut data.ik, floor);
    let (s, lp) = (&mut data.ik, &mut data.lp);
    lp.rise.resize(m, 0.0);
    lp.high.resize(m, 0.0);
    // A cable's straight state at tension t: where Newton starts for a
    // cable whose state on its curve is far from its target.
    let straight = |g: &crate::geometry::CableGeometry, spec: &CableSpec, t: f64| {
        let f = EndForces {
            horizontal: t * (g.span / g.chord),
            vertical_a: t * (g.height / g.chord),
        };
        (
            f,
            crate::line::line_unstrained_length(g.chord + g.wrap_length, t, spec.cable.ea),
        )
    };
    // Every cable onto its curve at the line model's tension, or where that
    // is too low for a catenary of its weight on its chord (a deep loop),
    // at its weight: the steps start anywhere on the curves.
    for i in 0..m {
        let (g, spec) = (&s.geometry[i], &cables[i]);
        let tol = opts.length_tolerance;
        let weight = spec.cable.w * g.chord;
        let Some(on) = onto_tension(spec, g, (s.state.forces[i], s.state.lengths[i]), s.signed[i], tol).or_else(|| {
            onto_tension(
                spec,
                g,
                straight(g, spec, s.signed[i].max(weight)),
                s.signed[i].max(weight),
                tol,
            )
        }) else {
            return Ok(None);
        };
        keep(i, &on, s, lp);
    }
    let mut floors = vec![floor; m];
    if ground && model.ground() > f64::NEG_INFINITY {
        for i in 0..m {
            let start = (s.state.forces[i], s.state.lengths[i]);
            let Some(t) = ground_tension(&cables[i], &s.geometry[i], start, floor, model.ground(), opts) else {
                return Ok(None);
            };
            floors[i] = t;
            if s.signed[i] < t {
                let (g, spec, tol) = (&s.geometry[i], &cables[i], opts.length_tolerance);
                let Some(on) = onto_tension(spec, g, start, 1.05 * t, tol)
                    .or_else(|| onto_tension(spec, g, straight(g, spec, 1.05 * t), 1.05 * t, tol))
                else {
                    return Ok(None);
                };
                keep(i, &on, s, lp);
            }
        }
    }
    Ok(Some(floors))
}

/// The lowest tension (N) at which cable `spec`'s catenary through its
/// ends `g` just clears the ground at height `ground`, at least `floor`:
/// bisection along its curve (in the logarithm of the tension, to 1e-9 of
/// it), from `start`. `None` where no tension up to 2^40 times the floor
/// clears it.
pub(super) fn ground_tension(
    spec: &CableSpec,
    g: &crate::geometry::CableGeometry,
    start: (EndForces, f64),
    floor: f64,
    ground: f64,
    opts: &KinematicsOptions,
) -> Option<f64> {
    // Clear of the ground at lowest tension t (a tension that does not
    // solve counts as below it: the deep loops do not).
    let clear = |t: f64| {
        onto_tension(spec, g, start, t, opts.length_tolerance)
            .is_some_and(|on| g.platform_point.z + catenary::lowest_point_below_a(on.forces, spec.cable) >= ground)
    };
    if clear(floor) {
        return Some(floor);
    }
    let (mut low, mut high) = (floor, 2.0 * floor);
    while !clear(high) {
        low = high;
        high *= 2.0;
        if high > floor * 2f64.powi(40) {
            return None;
        }
    }
    while high > low * (1.0 + 1e-9) {
        let mid = (low * high).sqrt();
        if clear(mid) {
            high = mid;
        } else {
            low = mid;
        }
    }
    Some(high)
}

/// The dense program at the iterate, every cable's rows theta >= t_min + s,
/// theta >= its floor, the linearised highest <= t_max - s and, with
/// `boxed`, |theta - theta_now| <= boxed theta_now.
fn dense_program(
    model: &Manipulator,
    s: &crate::data::IkScratch,
    lp: &mut crate::data::LpData,
    floors: &[f64],
    rhs: &Vector6<f64>,
    boxed: Option<f64>,
) -> Result<LpOutcome> {
    let m = floors.len();
    let rows: Vec<(usize, f64, f64, f64)> = model
        .cables()
        .iter()
        .enumerate()
        .flat_map(|(i, c)| {
            let theta = s.signed[i];
            let half = boxed.map_or(f64::INFINITY, |b| b * theta.max(floors[i]));
            [
                (i, -1.0, 1.0, -c.tension_min),
                (i, -1.0, 0.0, -floors[i].max(theta - half)),
                (i, lp.rise[i], 1.0, lp.high_bound[i]),
                (i, 1.0, 0.0, theta + half),
            ]
        })
        .filter(|r| r.3.is_finite())
        .collect();
    super::dense_margin(&s.columns[..m], rhs, model.weight() / m as f64, rows.into_iter(), lp)
}

/// Keeps cable i's state and rates on its curve for the next linearisation.
pub(super) fn keep(i: usize, on: &OnCurve, s: &mut crate::data::IkScratch, lp: &mut crate::data::LpData) {
    (s.state.forces[i], s.state.lengths[i]) = (on.forces, on.length);
    s.signed[i] = on.low;
    s.free[i] = on.free;
    s.step[i] = (on.length_rate, on.force_rate);
    lp.rise[i] = on.rise;
    lp.high[i] = on.high;
}

/// The answer at the converged iterate: the margin of each cable's
/// tensions, the distribution in `out`; `None` where a cable sags below
/// the ground (no answer: another distribution may clear it).
pub(super) fn finish(
    model: &Manipulator,
    s: &mut crate::data::IkScratch,
    iterations: usize,
    residual: &Vector6<f64>,
    out: &mut IkSolution,
) -> Result<Option<f64>> {
    let mut margin = f64::INFINITY;
    for (i, spec) in model.cables().iter().enumerate() {
        let (low, high) = catenary::tension_range(s.state.forces[i], s.free[i].0, spec.cable);
        margin = margin.min(distance(low, high, spec.tension_min, spec.tension_max));
        s.active[i] = 0;
    }
    write_solution(
        model,
        CableModel::Catenary,
        &s.geometry,
        &s.active,
        &s.state.lengths,
        &s.state.forces,
        Some(&s.free),
        u32::try_from(iterations).unwrap_or(u32::MAX),
        wrench_merit(model, residual).sqrt(),
        out,
    )?;
    match clear_of_ground(model, &s.geometry, out) {
        Ok(()) => Ok(Some(margin)),
        Err(CableError::SlackCable { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}
