//! The catenary's wrench-feasibility margin of a redundant robot (m > 6):
//!
//! ```text
//! maximise s   over the lengths l (m,) and the margin s   subject to
//!     sum_i W_i F_i(l_i) = f                           (the platform's equilibrium)
//!     lowest tension of cable i  >= t_min,i + s,  and >= a floor
//!     highest tension of cable i <= t_max,i - s
//! ```
//!
//! F_i(l_i) the end forces of the catenary through cable i's two end points
//! at length l_i. The SLP in the cables' lowest tensions (see `tension`)
//! solves it where it applies and settles; where not, this one decides. It
//! is solved by sequential linear programming with the
//! cables' forces as unknowns beside their lengths, as the redundant IK's
//! Newton (see `ik::redundant`): each step linearises every cable's closure
//! (C_i dF_i + g_i dl_i = -r_i), the equilibrium and the tensions along
//! the cables' curves, eliminates six length steps through the equilibrium
//! and solves the linear program in the m - 6 others and s, bounded by a
//! trust region. The optimum of such a problem is a vertex (as many active
//! constraints as unknowns), where the steps are Newton's on the active
//! constraints and converge quadratically. Where it is not (fewer active
//! constraints: each program's optimum is a face), the margin settles while
//! the lengths it does not depend on keep moving; once the margin has, the
//! last steps hold those lengths and close the cables on the equilibrium.
//! It starts from the line model's optimal distribution, each cable's forces
//! those of the catenary through its straight seed (over a pulley, through
//! the straight cable's exit: the first step closes the rest), and its first
//! program's simplex from the rows binding at the line model's optimum.
//!
//! The floor (1e-3 of the platform's weight over m, the catenary IK's) keeps
//! every cable taut: a pose whose cables cannot all be held taut has margin
//! -inf, as for six cables. A step program with no step above the floors
//! says so of its linearisation only; -inf is answered where a direction
//! separates the load from every sum of the cables' curves (see `slack`),
//! and otherwise only once every method has failed to find a distribution.

use nalgebra::Vector2;

use crate::catenary::EndForces;
use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::catenary_solve;
use crate::ik::IkSolution;
use crate::lp::{maximise_free, LpOutcome, Proof};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::{required_wrench, wrench_ok};
use crate::taut::{compliance_inverse, end_tension_rates, map_residual, straight_start, tension_rates};

use super::slack::{no_taut_equilibrium, Depth, Range};
use super::{affine_unknowns, distance, line_margin};

/// The trust region's caps: a step may change a cable's lowest tension by
/// this fraction of itself, and its length by this fraction of its chord
/// (the redundant IK's step bound).
const TRUST: f64 = 0.5;
const TRUST_LENGTH: f64 = 0.1;

/// The catenary's margin (N) of a redundant robot at pose `q` (checked by
/// the caller), with the maximising distribution in `out`.
///
/// # Errors
/// [`CableError::Singular`] for a singular wrench matrix;
/// [`CableError::NotConverged`] if no SLP converges within
/// `opts.max_iterations` steps clear of the ground; those of the cable
/// solves.
pub(super) fn catenary_margin_redundant(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    out: &mut IkSolution,
) -> Result<f64> {
    data.lp.slack_uncertified = false;
    data.lp.open.clear();
    // Where a step program first finds no taut step (or, `anyway`, where
    // no method found a distribution), whether the vertical balance
    // certifies that none exists (then no other method need look). Tried
    // once a pose.
    let mut balance_tried = false;
    let mut by_balance = |data: &mut Data, anyway: bool| -> Result<bool> {
        if !(anyway || data.lp.slack_uncertified) || balance_tried {
            return Ok(false);
        }
        balance_tried = true;
        no_taut_anywhere(model, q, data, opts, Depth::First)
    };
    if let Some(margin) = super::tension::tension_slp(model, q, data, opts, out)? {
        return Ok(margin);
    }
    if by_balance(data, false)? {
        return Ok(f64::NEG_INFINITY);
    }
    let not_converged = match slp(model, q, data, opts, false, out) {
        Err(CableError::NotConverged { .. }) if by_balance(data, false)? => return Ok(f64::NEG_INFINITY),
        Err(CableError::NotConverged { .. }) => slp(model, q, data, opts, true, out),
        other => other,
    };
    match not_converged {
        Err(CableError::NotConverged { .. }) if by_balance(data, false)? => Ok(f64::NEG_INFINITY),
        Err(e @ CableError::NotConverged { .. }) => match super::tension::tension_slp_boxed(model, q, data, opts, out)?
        {
            Some(margin) => Ok(margin),
            None => match super::merit::merit_slp(model, q, data, opts, out)? {
                Some(margin) => Ok(margin),
                None => {
                    // No method found a taut distribution: -inf where the
                    // vertical balance certifies it (tried here if not
                    // yet), else the penalty SLP again from the pieces of
                    // the curves it left open, where an equilibrium may
                    // lie; then both again, deeper.
                    for depth in [Depth::First, Depth::Last] {
                        let certified = match depth {
                            Depth::First => by_balance(data, true)?,
                            Depth::Last => no_taut_anywhere(model, q, data, opts, Depth::Last)?,
                        };
                        if certified {
                            return Ok(f64::NEG_INFINITY);
                        }
                        for seed in std::mem::take(&mut data.lp.open) {
                            if let Some(margin) = super::merit::merit_slp_from(model, q, data, opts, out, &seed)? {
                                return Ok(margin);
                            }
                        }
                    }
                    // A step program found no distribution in its
                    // linearisation, which no certificate confirmed: -inf
                    // (the bounded curves' sum can wrap around the load,
                    // and then no direction separates them).
                    if data.lp.slack_uncertified {
                        Ok(f64::NEG_INFINITY)
                    } else {
                        Err(e)
                    }
                }
            },
        },
        other => other,
    }
}

/// Whether the vertical balance certifies that no taut distribution clear
/// of the ground holds pose `q` (see `slack`'s `Range::Suspended`): the
/// cables' curves from their floors (the ground's, where higher) up,
/// through the line model's optimal distribution, as far as `depth` goes
/// (the pieces it leaves open in `data.lp.open`).
fn no_taut_anywhere(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    depth: Depth,
) -> Result<bool> {
    let super::tension::Start::Floors(floors) = super::tension::start(model, q, data, opts, true, None)? else {
        return Ok(false);
    };
    let wrench = required_wrench(model);
    Ok(no_taut_equilibrium(
        model,
        &data.ik,
        &mut data.lp,
        &floors,
        &wrench,
        opts,
        Range::Suspended(depth),
    ))
}

/// The SLP from the line model's optimum; `solved`: every cable that a step
/// left far (1e-6 of its chord) from its curve is solved back onto it before
/// the next (the fallback where the coupled Newton cycles).
fn slp(
    model: &Manipulator,
    q: &Pose,
    data: &mut Data,
    opts: &KinematicsOptions,
    solved: bool,
    out: &mut IkSolution,
) -> Result<f64> {
    let cables = model.cables();
    let m = cables.len();
    // The line model's optimum over the pulleys (where there are) starts it;
    // internal forces that raise every tension without bound do so for the
    // catenary too (it tends to the straight line as its tension grows).
    if line_margin(model, q, data)?.is_none() {
        return Ok(f64::INFINITY);
    }
    let floor = 1e-3 * model.weight() / m as f64;
    straight_start(model, q, &mut data.ik, floor);
    let wrench = required_wrench(model);
    let k = m - 6;
    let mut iterations = 0;
    let mut step_norm = f64::INFINITY;
    // Each cable's trust radius (m) and last step: a step that undoes half
    // the last or more bounds the next to a quarter of its length (the
    // linearisation zigzags between vertices where the optimum is not one,
    // on a curved edge; Newton's steps near a vertex shrink faster than
    // that), one that reaches the radius doubles it, within the caps.
    data.lp.radius.fill(f64::INFINITY);
    data.lp.last.fill(0.0);
    // The last two steps' predicted margins, the margin's tolerance (the
    // tension a length error at the length tolerance makes), and whether
    // the margin has settled and the steps only close the cables.
    let mut predicted = [f64::NAN; 2];
    let margin_tolerance = opts.length_tolerance * cables.iter().map(|c| c.cable.ea).fold(0.0, f64::max);
    let mut polishing = false;
    loop {
        let (s, lp) = (&mut data.ik, &mut data.lp);
        let mut residual = wrench;
        let mut closed = true;
        for i in 0..m {
            let (g, spec, l0) = (&s.geometry[i], &cables[i], s.state.lengths[i]);
            if iterations == 0 {
                // The straight seed is far from every curve: the forces of
                // the catenary through it (over a pulley, through the
                // straight cable's exit: the step closes the rest), or in
                // the fallback solved onto the curves.
                s.state.forces[i] = if solved {
                    catenary_solve(spec, g, l0, None, &opts.cable)?.forces
                } else {
                    crate::force::catenary_cold_start(spec, g, l0, &opts.cable)?
                };
            }
            let (mut ev, mut r, mut free) = map_residual(spec, g, s.state.forces[i], l0);
            if solved && iterations > 0 && r.norm() > 1e-6 * g.chord {
                s.state.forces[i] = catenary_solve(spec, g, l0, Some(s.state.forces[i]), &opts.cable)?.forces;
                (ev, r, free) = map_residual(spec, g, s.state.forces[i], l0);
            }
            let f = s.state.forces[i];
            let norm = r.norm();
            if !norm.is_finite() {
                return Err(CableError::NotConverged {
                    iterations,
                    residual: norm,
                });
            }
            closed &= norm <= opts.length_tolerance * g.chord + 8.0 * f64::EPSILON * l0.max(g.chord);
            residual -= s.maps[i] * Vector2::new(f.horizontal, f.vertical_a);
            let cinv = compliance_inverse(&ev).ok_or(CableError::Singular {
                what: "cable compliance",
            })?;
            let rate = -(cinv * Vector2::new(ev.d_length[0], ev.d_length[1]));
            let correction = -(cinv * r);
            let fc = EndForces {
                horizontal: (f.horizontal + correction.x).max(0.1 * f.horizontal),
                vertical_a: f.vertical_a + correction.y,
            };
            let (_, [lh, lv, lt]) = free;
            let dfree = lh * rate.x + lv * rate.y + lt;
            let ((low, dlow), _) = tension_rates(fc, rate, free.0, dfree, spec.cable.w);
            let [(ta, dta), (tb, dtb)] = end_tension_rates(fc, rate, free.0, dfree, spec.cable.w);
            s.free[i] = free;
            s.a[i] = correction;
            s.b[i] = rate;
            s.columns[i] = s.maps[i] * rate;
            lp.tensions[i] = [low, dlow, ta, dta, tb, dtb];
        }
        let balanced = wrench_ok(model, &residual, opts.wrench_tolerance);
        // The margin of the closed cables to first order, while the steps
        // may still settle on a face (see below).
        let settling = (!polishing && balanced && !closed).then(|| {
            (0..m)
                .map(|i| {
                    let [low, _, ta, _, tb, _] = lp.tensions[i];
                    distance(low, ta.max(tb), cables[i].tension_min, cables[i].tension_max)
                })
                .fold(f64::INFINITY, f64::min)
        });
        if closed && balanced && step_norm <= opts.length_tolerance {
            // Below the ground: no answer here (the last resort knows it).
            return super::tension::finish(model, s, iterations as usize, &residual, out)?.ok_or(
                CableError::NotConverged {
                    iterations,
                    residual: step_norm,
                },
            );
        }
        if iterations >= opts.max_iterations {
            return Err(CableError::NotConverged {
                iterations,
                residual: step_norm,
            });
        }
        iterations += 1;
        // The equilibrium of the step: sum J_i d_i = residual - sum W_i dF_i,
        // six steps in terms of the k free ones.
        let mut rhs = residual;
        for i in 0..m {
            rhs -= s.maps[i] * s.a[i];
        }
        crate::linalg::eliminate6(
            &s.columns[..m],
            &rhs,
            &mut lp.work,
            &mut lp.basis,
            "wrench matrix of the length steps",
        )?;
        // d_i = e_i + sum_j coef_ij z_j, z_j = d_{free j} / cap_{free j}
        // (unknowns of the trust region's scale). Where no step within the
        // region is feasible, first the eliminated cables' radii are widened
        // to cover the equilibrium's own correction e_i (a cable near slack
        // has a small cap, and the correction its neighbours' steps ask of
        // it may not fit), then the whole region, to keep every cable above
        // its floor.
        let mut stepped = false;
        let n = k + 1;
        if polishing {
            hold_free_lengths(lp, m);
            stepped = true;
        }
        for (trust_scale, cover) in [
            (1.0, false),
            (1.0, true),
            (10.0, false),
            (100.0, false),
            (1000.0, false),
        ] {
            if polishing {
                break;
            }
            for i in 0..m {
                let [low, dlow, ..] = lp.tensions[i];
                let cap = (TRUST * low / dlow.abs()).min(TRUST_LENGTH * s.geometry[i].chord);
                lp.unit[i] = trust_scale * cap;
                lp.trust[i] = trust_scale * lp.radius[i].min(cap);
            }
            if cover {
                let width = m + 1;
                for (r, &i) in lp.basis.iter().enumerate() {
                    lp.trust[i] = lp.trust[i].max(1.5 * lp.work[r * width + m].abs());
                }
            }
            // No step may cut a length by more than 10x (it stays positive).
            for (t, l) in lp.trust[..m].iter_mut().zip(&s.state.lengths) {
                *t = t.min(0.9 * l);
            }
            // Without the floor rows first: they bind only where the
            // margin sinks below a floor minus t_min, which the answer
            // then shows.
            let start = if iterations > 1 { Start::LastStep } else { Start::Line };
            let mut outcome = step_lp(cables, floor, lp, start, false);
            if matches!(outcome, LpOutcome::Optimal(_)) && !above_floor(floor, lp, m) {
                outcome = step_lp(cables, floor, lp, Start::Cold, true);
            }
            match outcome {
                LpOutcome::Optimal(_) => {
                    stepped = true;
                    break;
                }
                LpOutcome::Infeasible => {}
                LpOutcome::Unbounded | LpOutcome::Failed => {
                    return Err(CableError::NotConverged {
                        iterations,
                        residual: f64::INFINITY,
                    })
                }
            }
        }
        if !stepped {
            // No step keeps every cable above its floor: -inf where no taut
            // equilibrium exists at all (see `slack`), else this method
            // gives up.
            let floors = vec![floor; m];
            if !lp.slack_uncertified && no_taut_equilibrium(model, s, lp, &floors, &wrench, opts, Range::Taut) {
                return Ok(f64::NEG_INFINITY);
            }
            lp.slack_uncertified = true;
            return Err(CableError::NotConverged {
                iterations,
                residual: f64::INFINITY,
            });
        }
        // Where the optimum is not a vertex, the cables the margin does not
        // depend on keep moving within their trust regions (each program's
        // optimum is a face) while the margin settles: the last step reached
        // what its program predicted, which the one before could not improve
        // on, and this one cannot improve on it either though the trust
        // region does not hold it back (a larger region would not raise the
        // margin by more than the tolerance). This and the remaining steps
        // then hold those cables' lengths and close the others' on the
        // equilibrium (Newton on a square system). After half the steps
        // allowed, a margin that has settled is taken as it is (far outside,
        // the steps can creep along a curved face for long).
        if let Some(current) = settling {
            let now = lp.scratch.x[k];
            let within = |a: f64, b: f64| (a - b).abs() <= margin_tolerance;
            if within(predicted[0], current)
                && within(predicted[0], predicted[1])
                && (2 * iterations > opts.max_iterations
                    || (within(now, current) && trust_region_idle(lp, n, margin_tolerance)))
            {
                polishing = true;
                hold_free_lengths(lp, m);
            }
        }
        predicted = [lp.scratch.x[k], predicted[0]];
        step_norm = 0.0;
        for i in 0..m {
            let row = &lp.coef[i * n..(i + 1) * n];
            let d = row[k] + row[..k].iter().zip(&lp.scratch.x[..k]).map(|(c, z)| c * z).sum::<f64>();
            step_norm = f64::max(step_norm, d.abs() / s.geometry[i].chord);
            let (trust, last) = (lp.trust[i], lp.last[i]);
            if d * last < 0.0 {
                if d.abs() >= 0.5 * last.abs() {
                    lp.radius[i] = 0.25 * d.abs();
                }
            } else if d.abs() >= 0.99 * trust {
                lp.radius[i] = 2.0 * trust;
            }
            lp.last[i] = d;
            let (rate, correction, f) = (s.b[i], s.a[i], s.state.forces[i]);
            s.state.lengths[i] += d;
            s.state.forces[i] = EndForces {
                horizontal: (f.horizontal + correction.x + rate.x * d).max(0.1 * f.horizontal),
                vertical_a: f.vertical_a + correction.y + rate.y * d,
            };
        }
    }
}

/// The step that holds the free cables' lengths (z = 0) and moves the
/// others by the equilibrium's correction alone.
fn hold_free_lengths(lp: &mut crate::data::LpData, m: usize) {
    lp.unit.fill(1.0);
    affine_unknowns(lp, m);
    lp.scratch.x.clear();
    lp.scratch.x.resize(m - 5, 0.0);
}

/// Whether relaxing the step program's trust region (each of its binding
/// rows by its own bound) raises the optimal margin by at most `tolerance`:
/// the rows' multipliers at the optimal basis times their bounds.
fn trust_region_idle(lp: &mut crate::data::LpData, n: usize, tolerance: f64) -> bool {
    let Some((basis, y)) = lp.scratch.optimal_multipliers(&lp.g, &lp.c, n) else {
        return false;
    };
    basis.iter().zip(y).all(|(&row, &y)| {
        let trust = lp.trust_row.iter().any(|&t| row == t || row == t + 1);
        !trust || y * lp.h[row] <= tolerance
    })
}

/// Where a step's linear program starts its simplex.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Start {
    /// From an artificial basis.
    Cold,
    /// From the last step's optimal basis.
    LastStep,
    /// From the rows binding at the line model's optimum (the first step:
    /// the sag moves the tensions, seldom which limits bind).
    Line,
}

/// The step's linear program in (z, s), z the free length steps over their
/// trust regions' caps (units of one scale, whatever the radii): each
/// cable's lower and upper limits, its floor (`with_floor`) and its trust
/// region as rows g . (z, s) <= h, from the elimination in `lp.work`;
/// the simplex from `start` (a warm start only where its basis is still
/// feasible).
///
/// Rows that cannot bind are left out: every cable's step lies within its
/// trust radius, so no s beyond `reach`, the least of the lowest tensions'
/// reach above their t_min, is feasible, and an end's upper row whose
/// tension cannot come within `reach` of t_max inside the radius holds at
/// every feasible point.
fn step_lp(
    cables: &[crate::model::CableSpec],
    floor: f64,
    lp: &mut crate::data::LpData,
    start: Start,
    with_floor: bool,
) -> LpOutcome {
    let m = cables.len();
    let k = m - 6;
    let n = k + 1;
    affine_unknowns(lp, m);
    lp.g.clear();
    lp.h.clear();
    lp.row_of.clear();
    lp.row_of.resize(2 * m, usize::MAX);
    let reach = cables.iter().enumerate().fold(f64::INFINITY, |r, (i, spec)| {
        let [low, dlow, ..] = lp.tensions[i];
        r.min(low - spec.tension_min + dlow.abs() * lp.trust[i])
    });
    for (i, spec) in cables.iter().enumerate() {
        let [low, dlow, ta, dta, tb, dtb] = lp.tensions[i];
        let trust = lp.trust[i];
        let (row, e) = (&lp.coef[i * n..i * n + k], lp.coef[i * n + k]);
        let mut push = |scale: f64, s_coef: f64, bound: f64| {
            lp.g.extend(row.iter().map(|c| scale * c));
            lp.g.push(s_coef);
            lp.h.push(bound - scale * e);
            lp.h.len() - 1
        };
        // low + dlow d >= t_min + s, and >= the floor
        lp.row_of[2 * i] = push(-dlow, 1.0, low - spec.tension_min);
        if with_floor {
            push(-dlow, 0.0, low - floor);
        }
        // both ends' tensions + their rates d <= t_max - s (their larger is
        // the highest, where it switches ends not smooth)
        for (end, (t, dt)) in [(ta, dta), (tb, dtb)].into_iter().enumerate() {
            if spec.tension_max - t - dt.abs() * trust < reach {
                let r = push(dt, 1.0, spec.tension_max - t);
                if (end == 0) == (ta >= tb) {
                    lp.row_of[2 * i + 1] = r;
                }
            }
        }
        // |d| <= trust
        lp.trust_row[i] = push(1.0, 0.0, trust);
        push(-1.0, 0.0, trust);
    }
    lp.c.clear();
    lp.c.resize(n, 0.0);
    lp.c[k] = 1.0;
    let p = lp.h.len();
    let warm = match start {
        Start::Cold => false,
        Start::LastStep => true,
        Start::Line => {
            lp.hint.clear();
            lp.hint.extend(lp.line_basis.iter().map(|&key| lp.row_of[key]));
            let whole = lp.hint.len() == n && lp.hint.iter().all(|&r| r < p);
            if whole {
                lp.scratch.set_warm_basis(&lp.hint);
            }
            whole
        }
    };
    maximise_free(&lp.g, &lp.h, &lp.c, p, n, &mut lp.scratch, warm, Proof::Vertex)
}

/// Whether the step LP's solution keeps every cable's lowest tension at its
/// floor or above (to rounding).
fn above_floor(floor: f64, lp: &crate::data::LpData, m: usize) -> bool {
    let k = m - 6;
    let n = k + 1;
    (0..m).all(|i| {
        let row = &lp.coef[i * n..(i + 1) * n];
        let d = row[k] + row[..k].iter().zip(&lp.scratch.x[..k]).map(|(c, z)| c * z).sum::<f64>();
        let [low, dlow, ..] = lp.tensions[i];
        low + dlow * d >= floor * (1.0 - 1e-9)
    })
}
