//! The forward problem: end forces from the end points, by one Newton step
//! from the refined parabola, the general backtracking Newton, and a
//! bracketed solve near the singular corner.

use super::guess::*;
use super::kernel::*;
use super::{Cable, EndForces, Evaluation, Solution, SolverOptions};
use crate::error::{finite, non_negative, positive, CableError, Result};
use crate::linalg::{backtrack, sufficient_decrease};

fn validate_geometry(span: f64, height: f64, l0: f64, cable: Cable) -> Result<Cable> {
    // One branch for the valid case: `&` rather than `&&` evaluates every
    // comparison without branching (NaN fails each). The checks that name
    // the culprit run only when it fails.
    let Cable { ea, w } = cable;
    let bounded = |x: f64| (x > 0.0) & (x < f64::INFINITY);
    if bounded(l0)
        & bounded(ea)
        & bounded(w)
        & (bounded(span) | ((span == 0.0) & (height != 0.0)))
        & (height.abs() < f64::INFINITY)
        & (w * l0 < f64::INFINITY)
        & (w * l0 * l0 / ea < f64::INFINITY)
        & (l0 / ea < f64::INFINITY)
    {
        return Ok(cable);
    }
    non_negative("span", span)?;
    finite("height", height)?;
    positive("l0", l0)?;
    let cable = Cable::new(cable.ea, cable.w)?;
    let weight = cable.w * l0;
    let sag_stretch = weight * l0 / cable.ea;
    if !(weight.is_finite() && sag_stretch.is_finite() && (l0 / cable.ea).is_finite()) {
        let (name, value) = if l0 > cable.w { ("l0", l0) } else { ("w", cable.w) };
        return Err(CableError::InvalidInput {
            name,
            value,
            reason: "the cable's weight w l0 or its stretch w l0^2 / EA overflows",
        });
    }
    if span == 0.0 && height == 0.0 {
        return Err(CableError::InvalidInput {
            name: "span",
            value: span,
            reason: "span and height are both zero: the end points coincide",
        });
    }
    Ok(cable)
}

/// The vertical cable (L = 0) in closed form: H = 0 and the height is a
/// continuous, increasing, piecewise-linear function of V_A.
#[cold]
fn solve_vertical(height: f64, l0: f64, cable: Cable) -> EndForces {
    let Cable { ea, w } = cable;
    let stretch_0 = w * l0 * l0 / (2.0 * ea);
    // height at V_A = 0 and at V_A = -w l0 (where V changes sign at an end)
    let h_top = l0 + stretch_0;
    let h_bottom = -l0 - stretch_0;
    // Each piece within its own range of V_A (rounding at a joint could put
    // it a hair beyond, on the other piece's side).
    let va = if height >= h_top {
        ((height - l0 - stretch_0) * ea / l0).max(0.0)
    } else if height <= h_bottom {
        ((height + l0 - stretch_0) * ea / l0).min(-w * l0)
    } else {
        0.5 * (height / (l0 / (2.0 * ea) + 1.0 / w) - w * l0)
    };
    EndForces {
        horizontal: 0.0,
        vertical_a: va,
    }
}

/// The forward problem: end forces of a cable of unstrained length `l0`
/// whose ends are `span` apart horizontally and `height` apart vertically.
///
/// `warm` is an optional starting point (e.g. the previous solution along a
/// trajectory); the better of it and the built-in guesses is used.
///
/// # Errors
/// [`CableError::InvalidInput`] for NaN/inf input, negative span, non-positive
/// l0, EA or w, or coincident ends; [`CableError::NotConverged`] if Newton
/// does not reach the tolerance within `options.max_iterations`.
pub fn solve(
    span: f64,
    height: f64,
    l0: f64,
    cable: Cable,
    warm: Option<EndForces>,
    options: &SolverOptions,
) -> Result<Solution> {
    let cable = validate_geometry(span, height, l0, cable)?;
    if span == 0.0 {
        let forces = solve_vertical(height, l0, cable);
        if !finite_forces(&forces) {
            return Err(CableError::NotConverged {
                iterations: 0,
                residual: f64::INFINITY,
            });
        }
        return Ok(Solution {
            forces,
            iterations: 0,
            residual: 0.0,
        });
    }
    let chord = norm2(span, height);
    // Rounding in the end-point map is a few ulps of l0 and of the chord.
    let tol = options.tolerance * chord + 8.0 * f64::EPSILON * l0.max(chord);
    let (first, done) = match (warm, options.max_iterations) {
        (None, 1..) => match one_step(span, height, l0, chord, cable, tol) {
            FirstStep::Converged(solution) => return Ok(solution),
            FirstStep::Continue { start, iterations } => (Some(start), iterations),
            FirstStep::Restart => (None, 0),
        },
        _ => (None, 0),
    };
    // Newton converges in a handful of iterations except near the singular
    // corner H, V_A -> 0 (a near-vertical cable with a slack lower end),
    // where the bracketed solve takes over with the rest of the budget.
    let newton_budget = options.max_iterations.min(40);
    let start = first.or_else(|| start(span, height, l0, chord, cable, warm));
    let result = match newton(span, height, l0, cable, start, done, tol, newton_budget) {
        Err(CableError::NotConverged { iterations, .. }) if options.max_iterations > newton_budget => {
            bracketed(span, height, l0, cable, tol, options.max_iterations - newton_budget).map(|s| Solution {
                iterations: s.iterations + iterations,
                ..s
            })
        }
        other => other,
    };
    // Absurd but finite inputs can still overflow inside the iteration.
    match result {
        Ok(s) if !(finite_forces(&s.forces) && s.residual.is_finite()) => Err(CableError::NotConverged {
            iterations: s.iterations,
            residual: f64::INFINITY,
        }),
        other => other,
    }
}

/// A start whose residual is below this fraction of the chord needs no
/// second opinion from the other guesses.
const START_CLOSE: f64 = 1e-4;

/// Newton's starting point with its evaluation and residual.
struct Start {
    forces: EndForces,
    end_point: EndPoint,
    residual: [f64; 2],
    norm: f64,
}

/// The best of the warm start and the built-in guesses, each tried only if
/// the one before is not already close (a good start needs no second opinion).
fn start(span: f64, height: f64, l0: f64, chord: f64, cable: Cable, warm: Option<EndForces>) -> Option<Start> {
    let close = START_CLOSE * chord;
    let mut best: Option<Start> = None;
    for candidate in 0..3 {
        // Built lazily: a close start makes the later ones unnecessary.
        let forces = match candidate {
            0 => warm.filter(|f| f.horizontal > 0.0 && f.horizontal.is_finite() && f.vertical_a.is_finite()),
            1 => parabola_guess(span, height, l0, chord, cable),
            _ => peyrot_guess(span, height, l0, cable),
        };
        if let Some(forces) = forces {
            let end_point = EndPoint::new(forces, l0, cable, Log1p::NONE);
            let (residual, norm) = end_point.residual(span, height);
            if norm.is_finite() && best.as_ref().is_none_or(|b| norm < b.norm) {
                best = Some(Start {
                    forces,
                    end_point,
                    residual,
                    norm,
                });
            }
        }
        if best.as_ref().is_some_and(|b| b.norm < close) {
            break;
        }
    }
    best
}

/// The Newton step -J^-1 r, J the (symmetric) compliance; `None` where J
/// is singular or not finite.
#[inline]
fn newton_direction(e: &Evaluation, r: [f64; 2]) -> Option<[f64; 2]> {
    let [[a, b], [_, d]] = e.compliance;
    let det = a * d - b * b;
    let inv_det = 1.0 / det;
    (det > 0.0 && det.is_finite()).then(|| [-(d * r[0] - b * r[1]) * inv_det, -(a * r[1] - b * r[0]) * inv_det])
}

/// Where [`one_step`] leaves the solve.
enum FirstStep {
    Converged(Solution),
    /// [`newton`] goes on from here, `iterations` already taken.
    Continue {
        start: Start,
        iterations: u32,
    },
    /// The parabola guess is not close: [`start`] chooses afresh.
    Restart,
}

/// The common case in straight-line code: the refined parabola guess and
/// one full Newton step, which close the tolerance on FAST's working cables
/// (see [`catenary_refinement`]). Elsewhere it hands [`newton`] the point
/// its first iteration would have reached: the same step, accepted on the
/// same test as the line search's full step.
// Inlined so that `solve`'s hot path is one straight block.
#[inline(always)]
fn one_step(span: f64, height: f64, l0: f64, chord: f64, cable: Cable, tol: f64) -> FirstStep {
    let Some(f0) = parabola_guess(span, height, l0, chord, cable) else {
        return FirstStep::Restart;
    };
    let p0 = EndPoint::new(f0, l0, cable, Log1p::NONE);
    let (r0, rn0) = p0.residual(span, height);
    if rn0 <= tol {
        return FirstStep::Converged(Solution {
            forces: f0,
            iterations: 0,
            residual: rn0,
        });
    }
    // `start`'s test for a guess that needs no second opinion; NaN fails it.
    if rn0.partial_cmp(&(START_CLOSE * chord)) != Some(std::cmp::Ordering::Less) {
        return FirstStep::Restart;
    }
    let start0 = Start {
        forces: f0,
        end_point: p0,
        residual: r0,
        norm: rn0,
    };
    let Some([dh, dv]) = newton_direction(&p0.evaluation(f0, l0, cable), r0) else {
        return FirstStep::Continue {
            start: start0,
            iterations: 0,
        };
    };
    let f1 = EndForces {
        horizontal: f0.horizontal + dh,
        vertical_a: f0.vertical_a + dv,
    };
    let p1 = EndPoint::new(f1, l0, cable, p0.log);
    let r1 = p1.offset(span, height);
    // Squares keep the square root off the branch; where they overflow or
    // underflow the general Newton decides.
    let r1_squared = r1[0] * r1[0] + r1[1] * r1[1];
    let keeps_h = full_step_keeps_h(f0.horizontal, dh);
    if keeps_h && r1_squared <= tol * tol {
        return FirstStep::Converged(Solution {
            forces: f1,
            iterations: 1,
            residual: r1_squared.sqrt(),
        });
    }
    let rn1 = norm2(r1[0], r1[1]);
    if !(keeps_h && sufficient_decrease(rn1, rn0, 1.0)) {
        return FirstStep::Continue {
            start: start0,
            iterations: 0,
        };
    }
    FirstStep::Continue {
        start: Start {
            forces: f1,
            end_point: p1,
            residual: r1,
            norm: rn1,
        },
        iterations: 1,
    }
}

/// Newton keeps H > 0: no step may cut it by more than 10x. True where
/// the full step `dh` from `hf` does not.
#[inline]
fn full_step_keeps_h(hf: f64, dh: f64) -> bool {
    hf + dh >= 0.1 * hf
}

/// Backtracking Newton on (H, V_A) from `start`, `done` iterations
/// already behind it; `max_iterations` counts them.
#[allow(clippy::too_many_arguments)]
fn newton(
    span: f64,
    height: f64,
    l0: f64,
    cable: Cable,
    start: Option<Start>,
    done: u32,
    tol: f64,
    max_iterations: u32,
) -> Result<Solution> {
    let Some(Start {
        forces: mut f,
        end_point: mut p,
        residual: mut r,
        norm: mut rn,
    }) = start
    else {
        return Err(CableError::NotConverged {
            iterations: 0,
            residual: f64::INFINITY,
        });
    };

    for iteration in done..max_iterations {
        if rn <= tol {
            return Ok(Solution {
                forces: f,
                iterations: iteration,
                residual: rn,
            });
        }
        // Derivatives only where a step is taken: the last point needs none.
        let Some([dh, dv]) = newton_direction(&p.evaluation(f, l0, cable), r) else {
            break;
        };
        let alpha = if full_step_keeps_h(f.horizontal, dh) {
            1.0
        } else {
            0.9 * f.horizontal / -dh
        };
        let accepted = backtrack(alpha, 40, |alpha| {
            let trial = EndForces {
                horizontal: f.horizontal + alpha * dh,
                vertical_a: f.vertical_a + alpha * dv,
            };
            let pt = EndPoint::new(trial, l0, cable, p.log);
            let (rt, rtn) = pt.residual(span, height);
            let take = sufficient_decrease(rtn, rn, alpha);
            if take {
                (f, p, r, rn) = (trial, pt, rt, rtn);
            }
            take
        });
        if accepted.is_none() {
            // At the rounding floor no step can reduce the residual further.
            if rn <= 1e3 * tol {
                return Ok(Solution {
                    forces: f,
                    iterations: iteration,
                    residual: rn,
                });
            }
            return Err(CableError::NotConverged {
                iterations: iteration,
                residual: rn,
            });
        }
    }
    if rn <= tol {
        return Ok(Solution {
            forces: f,
            iterations: max_iterations,
            residual: rn,
        });
    }
    Err(CableError::NotConverged {
        iterations: max_iterations,
        residual: rn,
    })
}

/// The bracketed solve: H on a log scale, V_A for each H, both by
/// safeguarded Newton inside a bracket. Slower than [`newton`] but
/// convergent wherever a solution exists, because h(H, V_A) increases with
/// V_A and, along the curve that closes the height, L increases with H.
#[cold]
fn bracketed(span: f64, height: f64, l0: f64, cable: Cable, tol: f64, max_iterations: u32) -> Result<Solution> {
    let tol_z = 0.25 * tol;
    // V_A closing the height at a given H: Z increases with V_A.
    let close_height = |hf: f64, v0: f64| -> Option<(f64, Evaluation)> {
        let f = |v: f64| {
            evaluate(
                EndForces {
                    horizontal: hf,
                    vertical_a: v,
                },
                l0,
                cable,
            )
        };
        let step0 = (cable.w * l0).max(v0.abs()).max(f64::MIN_POSITIVE);
        let (mut lo, mut hi) = (v0, v0);
        let mut e = f(v0);
        let mut step = step0;
        let mut n = 0;
        while f(lo).height > height {
            lo -= step;
            step *= 2.0;
            n += 1;
            if n > 2000 || !lo.is_finite() {
                return None;
            }
        }
        step = step0;
        while f(hi).height < height {
            hi += step;
            step *= 2.0;
            n += 1;
            if n > 2000 || !hi.is_finite() {
                return None;
            }
        }
        let mut v = v0.clamp(lo, hi);
        for _ in 0..200 {
            e = f(v);
            let r = e.height - height;
            if r.abs() <= tol_z {
                return Some((v, e));
            }
            if r > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let newton = v - r / e.compliance[1][1];
            v = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()) {
                return Some((v, f(v)));
            }
        }
        Some((v, e))
    };
    let vertical = solve_vertical(height, l0, cable);
    // Start where a vertical cable's horizontal compliance would put H.
    let c0 = l0 / cable.ea + l0 / (vertical.vertical_a.abs() + cable.w * l0);
    let mut u = (span / c0).max(1e-300).ln();
    let mut v = vertical.vertical_a;
    let g = |u: f64, v: f64| close_height(u.exp(), v).map(|(v, e)| (v, e, e.span - span));
    let (mut u_lo, mut u_hi) = (f64::NAN, f64::NAN);
    let mut best = None;
    for iteration in 0..max_iterations {
        let Some((vn, e, r)) = g(u, v) else { break };
        v = vn;
        let res = norm2(e.span - span, e.height - height);
        let forces = EndForces {
            horizontal: u.exp(),
            vertical_a: v,
        };
        if res <= tol {
            return Ok(Solution {
                forces,
                iterations: iteration + 1,
                residual: res,
            });
        }
        best = Some(res);
        if r > 0.0 {
            u_hi = u;
        } else {
            u_lo = u;
        }
        let [[a, b], [_, d]] = e.compliance;
        // dL/du along the curve that keeps the height closed: H det(C) / C11
        let slope = u.exp() * (a * d - b * b) / d;
        let newton = u - r / slope;
        u = match (u_lo.is_nan(), u_hi.is_nan()) {
            (false, false) if newton > u_lo && newton < u_hi => newton,
            (false, false) => 0.5 * (u_lo + u_hi),
            (true, _) => newton.clamp(u - 4.0, u - 1e-3),
            (_, true) => newton.clamp(u + 1e-3, u + 4.0),
        };
        if !(u.is_finite() && (-700.0..700.0).contains(&u)) {
            break;
        }
    }
    Err(CableError::NotConverged {
        iterations: max_iterations,
        residual: best.unwrap_or(f64::INFINITY),
    })
}
