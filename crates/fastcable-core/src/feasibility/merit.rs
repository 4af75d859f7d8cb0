//! The catenary's margin of a redundant robot by sequential linear
//! programming on an exact penalty function, in a trust region: the method
//! that settles wherever the others' steps do not.
//!
//! In the cables' lowest tensions theta (each cable on its curve through
//! its two end points, as in `tension`), the margin problem is
//!
//! ```text
//! max s(theta)  s.t.  E(theta) = sum_i W_i F_i(theta_i) - f = 0,  theta_i >= floor_i,
//! s(theta) = min_i min(theta_i - t_min,i, t_max,i - high_i(theta_i)).
//! ```
//!
//! Its l1 exact penalty function phi(theta) = -s(theta) + nu |E(theta)|_1
//! (the moments over the platform's scale, so both in N) has the
//! problem's solutions as its minima once nu exceeds the equilibrium's
//! multipliers. Each step minimises phi's linearisation at the iterate
//! over a box |d theta_i| <= rho_i (and the floors): a linear program in d
//! theta, s and the six rows' violations e_r >= |E_r + C_r d theta|, which
//! is always feasible and bounded. The step is taken where phi falls by at
//! least a tenth of what the linearisation promised; the box grows where
//! the step reached it and agreed, and shrinks where it did not (Fletcher
//! and de la Maza, Math. Programming 43, 1989: such steps converge to a
//! stationary point of phi). At a vertex the steps are Newton's; at an
//! optimum on a face, the box closes in on it and the margin converges
//! with it.
//!
//! Stationary with the equilibrium met: the margin, a local maximum of the
//! problem (which is not convex far outside the workspace, where this
//! method is needed: another method may find another local maximum).
//! Stationary with it not met however large nu is: no answer.
//!
//! The floors are each cable's tension at which it clears the ground (see
//! `tension::ground_tension`), at least the taut floor of 1e-3 of the
//! platform's weight over m.

use nalgebra::{Vector2, Vector6};

use super::curve::{onto_tension, tangent};
use super::tension::{finish, keep, start, Start};
use crate::data::Data;
use crate::error::Result;
use crate::ik::IkSolution;
use crate::lp::{maximise_free, LpOutcome, Proof};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{required_wrench, wrench_ok};

/// The penalty's first weight (N of margin per N of imbalance), its growth
/// where a stationary point misses the equilibrium, and its largest.
const PENALTY: f64 = 10.0;
const PENALTY_GROWTH: f64 = 10.0;
const PENALTY_MAX: f64 = 1e6;

/// The box's first and largest half-width, shares of each cable's lowest
/// tension.
const BOX: f64 = 0.25;
const BOX_MAX: f64 = 0.5;

/// A cable's box shrinks by this factor where its step turns back at it.
const FLIP: f64 = 0.7;

/// A step is taken where the merit falls by this share of the promise.
const ACCEPT: f64 = 0.1;

/// The steps allowed, accepted or not.
const STEPS: usize = 4000;

/// The restarts' first penalties and their bands' upper limits, as
/// factors of the cables' (see [`merit_slp`]).
const RESTART_PENALTIES: [f64; 3] = [PENALTY, 10.0 * PENALTY, 100.0 * PENALTY];
const RESTART_BANDS: [f64; 3] = [2.0, 4.0, 8.0];

/// The margin (N) at pose `q` with its distribution in `out`; `None` where
/// the steps, from each start, do not settle within their number, settle
/// off the equilibrium, or a cable does not solve.
///
/// The steps start at the line model's optimum, with the penalty at
/// [`PENALTY`]. Where they settle off the equilibrium (at a local minimum
/// of the imbalance, typically with two cables on their floors and one
/// moment left over), they start again from the line model's optimum in a
/// band whose upper limits are [`RESTART_BANDS`] times the cables' (tauter
/// cables, closer to straight), with each first penalty of
/// [`RESTART_PENALTIES`] in turn (a heavier one holds the steps nearer the
/// equilibrium while the margin improves): the first that settles on it
/// answers.
///
/// # Errors
/// [`crate::CableError::Singular`] for a singular wrench matrix.
pub(super) fn merit_slp(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<Option<f64>> {
    if let Some(margin) = merit_from(model, model, q, data, opts, out, PENALTY, None)? {
        return Ok(Some(margin));
    }
    if !model.cables().iter().all(|c| c.tension_max.is_finite()) {
        return Ok(None);
    }
    let bands = RESTART_BANDS.map(|k| model.with_tension_max_scaled(k));
    for penalty in RESTART_PENALTIES {
        for band in &bands {
            if let Some(margin) = merit_from(model, band, q, data, opts, out, penalty, None)? {
                return Ok(Some(margin));
            }
        }
    }
    Ok(None)
}

/// [`merit_slp`]'s steps from each cable's lowest tension in `seed` (N):
/// a distribution where an equilibrium may lie nearby, such as a piece of
/// the curves that the vertical balance's certificate left open. Each of
/// [`RESTART_PENALTIES`] first, in turn.
///
/// # Errors
/// As [`merit_slp`].
pub(super) fn merit_slp_from(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
    seed: &[f64],
) -> Result<Option<f64>> {
    for penalty in RESTART_PENALTIES {
        if let Some(margin) = merit_from(model, model, q, data, opts, out, penalty, Some(seed))? {
            return Ok(Some(margin));
        }
    }
    Ok(None)
}

/// [`merit_slp`]'s steps from the line model's optimum of `starting` (the
/// model itself, or it in a wider band), or from `seed`, the penalty first
/// at `penalty`.
#[allow(clippy::too_many_arguments)]
fn merit_from(
    model: &Manipulator,
    starting: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
    penalty: f64,
    seed: Option<&[f64]>,
) -> Result<Option<f64>> {
    let cables = model.cables();
    let m = cables.len();
    let floors = match start(starting, q, data, opts, true, seed)? {
        Start::Floors(floors) => floors,
        Start::Margin(margin) => return Ok(margin),
    };
    let wrench = required_wrench(model);
    let scale = model.platform_scale();
    // The tension a length error at the length tolerance makes: the box
    // below it, the margin is known to it.
    let tolerance = opts.length_tolerance * cables.iter().map(|c| c.cable.ea).fold(0.0, f64::max);
    let mut penalty = penalty;
    let mut radius: Vec<f64> = data.ik.signed[..m].iter().map(|t| BOX * t).collect();
    let mut here = evaluate(model, data, &wrench, scale, penalty);
    // Each cable's last step taken.
    let mut last = vec![0.0; m];
    for iterations in 0..STEPS {
        let (s, lp) = (&mut data.ik, &mut data.lp);
        // The program in x = (d theta (m), s, e (6)): max s - nu sum e.
        let n = m + 7;
        lp.g.clear();
        lp.h.clear();
        let row = |g: &mut Vec<f64>, h: &mut Vec<f64>, entries: &[(usize, f64)], bound: f64| {
            let at = g.len();
            g.resize(at + n, 0.0);
            for &(j, v) in entries {
                g[at + j] += v;
            }
            h.push(bound);
        };
        // d theta_i = radius_i z_i, |z_i| <= 1: the program's unknowns of
        // one size.
        for i in 0..m {
            let (theta, spec, rho) = (s.signed[i], &cables[i], radius[i]);
            row(&mut lp.g, &mut lp.h, &[(i, 1.0)], 1.0);
            // (a cable within rounding of its floor is on it: a bound of
            // that rounding is no row the simplex can meet to its scale)
            let above = theta - floors[i];
            let above = if above <= 1e-9 * theta { 0.0 } else { above };
            row(&mut lp.g, &mut lp.h, &[(i, -1.0)], (above / rho).min(1.0));
            // theta + d >= t_min + s
            row(&mut lp.g, &mut lp.h, &[(i, -rho), (m, 1.0)], theta - spec.tension_min);
            // high + rise d <= t_max - s
            row(
                &mut lp.g,
                &mut lp.h,
                &[(i, lp.rise[i] * rho), (m, 1.0)],
                spec.tension_max - lp.high[i],
            );
        }
        for r in 0..6 {
            let unit = if r < 3 { 1.0 } else { 1.0 / scale };
            let mut plus: Vec<(usize, f64)> = (0..m).map(|i| (i, s.columns[i][r] * unit * radius[i])).collect();
            plus.push((m + 1 + r, -1.0));
            row(&mut lp.g, &mut lp.h, &plus, -here.residual[r] * unit);
            let minus: Vec<(usize, f64)> = plus
                .iter()
                .map(|&(j, v)| if j < m { (j, -v) } else { (j, v) })
                .collect();
            row(&mut lp.g, &mut lp.h, &minus, here.residual[r] * unit);
        }
        lp.c.clear();
        lp.c.resize(n, 0.0);
        lp.c[m] = 1.0;
        lp.c[m + 1..].fill(-penalty);
        let p = lp.h.len();
        let value = match maximise_free(&lp.g, &lp.h, &lp.c, p, n, &mut lp.scratch, false, Proof::Vertex) {
            LpOutcome::Optimal(v) => v,
            // Missed to the scale of a row that is all rounding (a cable on
            // its floor, a residual near zero), met to the program's.
            LpOutcome::Failed if meets(&lp.g, &lp.h, &lp.scratch.x, n) => {
                lp.c.iter().zip(&lp.scratch.x).map(|(c, x)| c * x).sum()
            }
            // The simplex lost its way (rounding, close to an optimum on
            // a face): a rejected step, the box halved, until it is within
            // the tolerance.
            LpOutcome::Failed => {
                for r in &mut radius {
                    *r *= 0.5;
                }
                if radius.iter().all(|r| *r <= tolerance) {
                    return Ok(None);
                }
                continue;
            }
            _ => return Ok(None),
        };
        // What the linearisation promises: phi now less its model's value.
        let promise = here.merit + value;
        let step: Vec<f64> = lp.scratch.x[..m].iter().zip(&radius).map(|(z, r)| z * r).collect();
        let balanced = wrench_ok(model, &here.residual, opts.wrench_tolerance);
        let settled = promise <= 1e-3 * tolerance || radius.iter().all(|r| *r <= tolerance);
        if settled {
            if balanced {
                return finish(model, s, iterations, &here.residual, out);
            }
            if penalty < PENALTY_MAX {
                // Stationary off the equilibrium: a heavier penalty.
                penalty *= PENALTY_GROWTH;
                here = evaluate(model, data, &wrench, scale, penalty);
                radius = data.ik.signed[..m].iter().map(|t| BOX * t).collect();
                continue;
            }
            // A local minimum of the imbalance alone: no answer (another
            // distribution, far from this one, may hold the platform).
            return Ok(None);
        }
        // The trial: every cable along its curve to its new lowest tension.
        let saved = Saved::of(data, m);
        let mut moved = true;
        for (i, &d) in step.iter().enumerate() {
            let (s, lp) = (&mut data.ik, &mut data.lp);
            let target = s.signed[i] + d;
            match onto_tension(
                &cables[i],
                &s.geometry[i],
                tangent(s, i, d),
                target,
                opts.length_tolerance,
            ) {
                Some(on) => keep(i, &on, s, lp),
                None => {
                    moved = false;
                    break;
                }
            }
        }
        let trial = moved.then(|| evaluate(model, data, &wrench, scale, penalty));
        let gain = trial.as_ref().map_or(f64::NEG_INFINITY, |t| here.merit - t.merit);
        if let (Some(t), true) = (trial, gain >= ACCEPT * promise) {
            here = t;
            // Each cable's box: shrunk where its step turned back on the
            // last one at the box (the steps zigzag across an optimum on a
            // face of the program, which only a closing box settles),
            // doubled where it reached the box going on the same way, or
            // the step kept its promise.
            let good = gain >= 0.75 * promise;
            for i in 0..m {
                let (d, r) = (step[i], radius[i]);
                let at_box = d.abs() >= 0.99 * r;
                radius[i] = if at_box && d * last[i] < 0.0 {
                    FLIP * r
                } else if at_box && (good || d * last[i] > 0.0) {
                    2.0 * r
                } else {
                    r
                }
                .min(BOX_MAX * data.ik.signed[i]);
                last[i] = d;
            }
        } else {
            // Back to the iterate, and a box within half the step.
            saved.restore(data);
            here = evaluate(model, data, &wrench, scale, penalty);
            let longest = step.iter().fold(0.0, |a: f64, d| a.max(d.abs()));
            for r in &mut radius {
                *r = r.min(0.5 * longest);
            }
        }
    }
    Ok(None)
}

/// Whether `x` meets every row of `g x <= h` (rows of `n`) to 1e-9 of the
/// program's largest bound.
fn meets(g: &[f64], h: &[f64], x: &[f64], n: usize) -> bool {
    let size = h.iter().fold(1.0, |a: f64, v| a.max(v.abs()));
    g.chunks_exact(n)
        .zip(h)
        .all(|(row, h)| row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>() <= h + 1e-9 * size)
}

/// The merit at the iterate: the equilibrium's residual, the margin of the
/// lowest and highest tensions, phi.
struct Here {
    residual: Vector6<f64>,
    merit: f64,
}

/// Each cable's wrench column at the iterate (into `data.ik.columns`) and
/// the merit there.
fn evaluate(model: &Manipulator, data: &mut Data, wrench: &Vector6<f64>, scale: f64, penalty: f64) -> Here {
    let (s, lp) = (&mut data.ik, &data.lp);
    let mut residual = -*wrench;
    let mut margin = f64::INFINITY;
    for (i, spec) in model.cables().iter().enumerate() {
        let f = s.state.forces[i];
        residual += s.maps[i] * Vector2::new(f.horizontal, f.vertical_a);
        s.columns[i] = s.maps[i] * s.step[i].1;
        margin = margin
            .min(s.signed[i] - spec.tension_min)
            .min(spec.tension_max - lp.high[i]);
    }
    Here {
        residual,
        merit: -margin + penalty * violation(&residual, scale),
    }
}

/// |E|_1 with the moments over the platform's scale (N).
fn violation(residual: &Vector6<f64>, scale: f64) -> f64 {
    (0..6)
        .map(|r| residual[r].abs() * if r < 3 { 1.0 } else { 1.0 / scale })
        .sum()
}

/// One cable's state on its curve: its end forces, length, lowest
/// tension, free length (with its derivatives) and rates.
type CableState = (
    crate::catenary::EndForces,
    f64,
    f64,
    (f64, [f64; 3]),
    (f64, Vector2<f64>),
);

/// The cables' states and rates before a trial step.
struct Saved {
    ik: Vec<CableState>,
    /// Each cable's rise and highest tension.
    lp: Vec<(f64, f64)>,
}

impl Saved {
    fn of(data: &Data, m: usize) -> Self {
        let (s, lp) = (&data.ik, &data.lp);
        Self {
            ik: (0..m)
                .map(|i| (s.state.forces[i], s.state.lengths[i], s.signed[i], s.free[i], s.step[i]))
                .collect(),
            lp: (0..m).map(|i| (lp.rise[i], lp.high[i])).collect(),
        }
    }

    fn restore(&self, data: &mut Data) {
        let (s, lp) = (&mut data.ik, &mut data.lp);
        for (i, &(f, l, t, free, step)) in self.ik.iter().enumerate() {
            (s.state.forces[i], s.state.lengths[i], s.signed[i], s.free[i], s.step[i]) = (f, l, t, free, step);
        }
        for (i, &(rise, high)) in self.lp.iter().enumerate() {
            (lp.rise[i], lp.high[i]) = (rise, high);
        }
    }
}
