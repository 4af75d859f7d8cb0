//! Pulleys at the anchors (docs/spec.md, "Pulleys").
//!
//! A pulley of radius r swivels about the vertical axis through its entry
//! point P; the cable comes up the axis, wraps over the pulley's top and
//! leaves tangentially at the exit point C towards the platform point A,
//! in the vertical plane through the axis and A. With d the horizontal unit
//! vector from the axis towards A and phi the cable's descent angle at C,
//!
//! ```text
//! C = P + r (1 + sin phi) d + r cos phi z,   wrap angle theta = pi/2 + phi,
//! lengths = l0_free + r theta / (1 + T_C / EA)
//! ```
//!
//! (frictionless pulley, weightless cable on it). The free span from C to A
//! is the cable model as before.
//!
//! * Catenary: tan phi = V_B / H at C, so the exit point moves with the
//!   cable's own forces. Written from A to the axis, the free span's
//!   end-point map plus the exit point's offset, `G + r (1 + sin phi, -cos phi)`,
//!   must reach the horizontal distance and height of P: the same equations as
//!   a cable fixed at P with an augmented end-point map, whose Jacobian (no
//!   longer symmetric) this module gives. For FK the total length is given
//!   and l0_free follows from it.
//! * Line: the straight segment from A is tangent to the pulley's circle,
//!   leaving from its top half on the side of A: a closed form.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Vector3};

use crate::catenary::{self, Cable, EndForces, Evaluation, Solution, SolverOptions};
use crate::error::{CableError, Result};
use crate::linalg::{backtrack, solve3};

/// Where a cable leaves its pulley.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Exit {
    /// Descent angle of the cable at the exit point (rad), positive when it
    /// runs down towards the platform.
    pub phi: f64,
    /// Wrap angle on the pulley, pi/2 + phi (rad).
    pub wrap: f64,
    /// The exit point's offset from P along d (horizontal) and z (m).
    pub offset: [f64; 2],
}

impl Exit {
    /// The exit at descent angle `phi` on a pulley of radius `r`.
    #[must_use]
    pub fn at(phi: f64, r: f64) -> Self {
        let (s, c) = phi.sin_cos();
        Self {
            phi,
            wrap: FRAC_PI_2 + phi,
            offset: [r * (1.0 + s), r * c],
        }
    }

    /// The exit point C given the entry point P and d (m).
    #[must_use]
    pub fn point(&self, anchor: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
        anchor + d * self.offset[0] + Vector3::z() * self.offset[1]
    }
}

/// The catenary's exit angle at the top of its free span, atan2(V_B, H)
/// (its sine and cosine straight from V_B / T_C and H / T_C).
#[must_use]
pub fn catenary_exit(f: EndForces, l0_free: f64, cable: Cable, r: f64) -> Exit {
    let phi = (f.vertical_a + cable.w * l0_free).atan2(f.horizontal);
    Exit {
        phi,
        wrap: FRAC_PI_2 + phi,
        offset: exit_offset(f, l0_free, cable, r),
    }
}

/// d phi / d(H, V_A, l0_free) of the catenary's exit angle.
fn exit_rates(f: EndForces, l0_free: f64, cable: Cable) -> [f64; 3] {
    let vb = f.vertical_a + cable.w * l0_free;
    let t2 = f.horizontal * f.horizontal + vb * vb;
    [-vb / t2, f.horizontal / t2, cable.w * f.horizontal / t2]
}

/// The exit point's offset from P, (r (1 + sin phi), r cos phi), with
/// sin phi = V_B / T_C and cos phi = H / T_C (no trigonometry).
fn exit_offset(f: EndForces, l0_free: f64, cable: Cable, r: f64) -> [f64; 2] {
    let vb = f.vertical_a + cable.w * l0_free;
    let tc = catenary::norm2(f.horizontal, vb);
    [r * (1.0 + vb / tc), r * (f.horizontal / tc)]
}

/// The augmented end-point map of a catenary over a pulley at fixed free
/// length: (L, h) of the free span plus the exit offset (r(1 + sin phi),
/// -r cos phi), with its derivatives in (H, V_A) and l0_free; and the
/// offset itself.
#[must_use]
pub fn augmented(f: EndForces, l0_free: f64, cable: Cable, r: f64) -> (Evaluation, [f64; 2]) {
    let ev = catenary::evaluate(f, l0_free, cable);
    let offset = exit_offset(f, l0_free, cable, r);
    let [dh, dv, dl] = exit_rates(f, l0_free, cable);
    // d(offset)/d phi = (r cos phi, r sin phi), and -r cos phi's is r sin phi.
    let (kx, kz) = (offset[1], offset[0] - r);
    let [[a, b], [bc, d]] = ev.compliance;
    let out = Evaluation {
        span: ev.span + offset[0],
        height: ev.height - offset[1],
        compliance: [[a + kx * dh, b + kx * dv], [bc + kz * dh, d + kz * dv]],
        d_length: [ev.d_length[0] + kx * dl, ev.d_length[1] + kz * dl],
    };
    (out, offset)
}

/// The total unstrained length from P to A of a catenary over a pulley:
/// l0_free + r theta / (1 + T_C / EA).
#[must_use]
pub fn total_length(f: EndForces, l0_free: f64, cable: Cable, r: f64) -> f64 {
    let exit = catenary_exit(f, l0_free, cable, r);
    let tc = catenary::norm2(f.horizontal, f.vertical_a + cable.w * l0_free);
    l0_free + r * exit.wrap / (1.0 + tc / cable.ea)
}

/// The exit angle atan2(V_B, H) from the one at a nearby point (`h0`,
/// `vb0`, `phi0`): their difference is atan((h0 V_B - vb0 H) / (h0 H +
/// vb0 V_B)), by its series where that is below 1e-3 (the truncation,
/// x^7 / 7, below rounding), atan2 elsewhere (and where the point is NaN).
fn exit_angle_near(h: f64, vb: f64, h0: f64, vb0: f64, phi0: f64) -> f64 {
    let den = h0 * h + vb0 * vb;
    let x = (h0 * vb - vb0 * h) / den;
    if den > 0.0 && x.abs() < 1e-3 {
        let x2 = x * x;
        phi0 + x * (1.0 - x2 * (1.0 / 3.0 - 0.2 * x2))
    } else {
        vb.atan2(h)
    }
}

/// Lambda(F, l) = l + r theta / (1 + T_C / EA) - l0_total and its
/// derivatives in (H, V_A) and l; `phi` the exit angle atan2(V_B, H) at l.
fn length_residual(f: EndForces, l: f64, l0_total: f64, cable: Cable, r: f64, phi: f64) -> (f64, [f64; 3]) {
    let vb = f.vertical_a + cable.w * l;
    let tc = catenary::norm2(f.horizontal, vb);
    let wrap = FRAC_PI_2 + phi;
    let s = 1.0 + tc / cable.ea;
    let [ph, pv, pl] = exit_rates(f, l, cable);
    let (th, tv, tl) = (f.horizontal / tc, vb / tc, vb * cable.w / tc);
    // d(r theta / s) = r (dtheta s - theta ds) / s^2, ds = dT_C / EA
    let k = r / (s * s);
    let grad = [
        k * (ph * s - wrap * th / cable.ea),
        k * (pv * s - wrap * tv / cable.ea),
        1.0 + k * (pl * s - wrap * tl / cable.ea),
    ];
    (l + r * wrap / s - l0_total, grad)
}

/// The free length of a catenary over a pulley with end forces `f` and
/// total length `l0_total`, by Newton on the length equation (the wrap
/// depends on the free length only through V_B, weakly), with
/// d l0_free / d(H, V_A) and d l0_free / d l0_total.
///
/// # Errors
/// [`CableError::NotConverged`] if the length equation does not close.
pub fn free_length(f: EndForces, l0_total: f64, cable: Cable, r: f64) -> Result<(f64, [f64; 3])> {
    // The first estimate: the wrap (with its stretch) at l1 = l0_total - r pi / 2,
    // carried to the free length by its Taylor model in l, so that Newton's
    // first step only confirms it.
    let first = l0_total - r * FRAC_PI_2;
    let vb = f.vertical_a + cable.w * first;
    let t2 = f.horizontal * f.horizontal + vb * vb;
    let tc = t2.sqrt();
    let stretch = 1.0 + tc / cable.ea;
    let phi_first = vb.atan2(f.horizontal);
    let wrap = FRAC_PI_2 + phi_first;
    let estimate = l0_total - r * wrap / stretch;
    // d theta / dl = w H / T_C^2 (and its rate -2 w^2 H V_B / T_C^4),
    // d(1 + T_C / EA) / dl = w V_B / (T_C EA)
    let wrap_rate = cable.w * f.horizontal / t2;
    let wrap_curvature = -2.0 * wrap_rate * cable.w * vb / t2;
    let stretch_rate = cable.w * vb / (tc * cable.ea);
    // The length equation on that model, by fixed-point steps (each gains
    // the factor r d theta / dl).
    let model = |l: f64| {
        let dl = l - first;
        l0_total - r * (wrap + dl * (wrap_rate + 0.5 * wrap_curvature * dl)) / (stretch + stretch_rate * dl)
    };
    let mut l = model(model(estimate));
    for _ in 0..20 {
        let vb_l = f.vertical_a + cable.w * l;
        let phi = exit_angle_near(f.horizontal, vb_l, f.horizontal, vb, phi_first);
        let (res, grad) = length_residual(f, l, l0_total, cable, r, phi);
        let step = -res / grad[2];
        let next = l + step;
        if !(next.is_finite() && next > 0.0) {
            break;
        }
        // Newton's error after a step s is below |Lambda''| s^2 / 2 with
        // |Lambda''| <= r w^2 / T_C^2 (the wrap's curvature in l): done when
        // that is below the total length's rounding.
        let vb = f.vertical_a + cable.w * l;
        let tc2 = f.horizontal * f.horizontal + vb * vb;
        let floor = 4.0 * f64::EPSILON * l0_total;
        let done = step.abs() <= floor
            || (step.abs() <= 1e-10 * l0_total && step * step * r * cable.w * cable.w <= 2.0 * floor * tc2);
        l = next;
        if done {
            // The derivatives at the last iterate, within 1e-10 of the answer.
            return Ok((l, [-grad[0] / grad[2], -grad[1] / grad[2], 1.0 / grad[2]]));
        }
    }
    Err(CableError::NotConverged {
        iterations: 20,
        residual: l0_total,
    })
}

/// The end-point map of FK's cables over a pulley at fixed total length:
/// [`augmented`] at the free length [`free_length`] gives, with the free
/// length's own dependence on the forces folded into the Jacobian;
/// `d_length` is the derivative in the total length.
///
/// # Errors
/// Those of [`free_length`].
pub fn augmented_total(f: EndForces, l0_total: f64, cable: Cable, r: f64) -> Result<(Evaluation, [f64; 2], f64)> {
    augmented_total_free(f, l0_total, cable, r).map(|(ev, offset, free, _)| (ev, offset, free))
}

/// [`augmented_total`] with the free length's derivatives d l0_free /
/// d(H, V_A, l0_total) of [`free_length`].
pub(crate) fn augmented_total_free(
    f: EndForces,
    l0_total: f64,
    cable: Cable,
    r: f64,
) -> Result<(Evaluation, [f64; 2], f64, [f64; 3])> {
    let (l, rates) = free_length(f, l0_total, cable, r)?;
    let [lh, lv, lt] = rates;
    let (ev, offset) = augmented(f, l, cable, r);
    let [[a, b], [c, d]] = ev.compliance;
    let [ga, gb] = ev.d_length;
    let out = Evaluation {
        compliance: [[a + ga * lh, b + ga * lv], [c + gb * lh, d + gb * lv]],
        d_length: [ga * lt, gb * lt],
        ..ev
    };
    Ok((out, offset, l, rates))
}

/// Solves a catenary over a pulley for its end forces: `span` and `height`
/// from A to the pulley's entry point P (horizontal distance to the axis,
/// z_P - z_A) and the total unstrained length `l0_total` from P. Newton on
/// (H, V_A, l0_free) together, the augmented map closing on P and the
/// length equation on `l0_total` (no inner solve for the free length), with
/// backtracking, from `warm` or the straight cable's exit (see `start`).
/// The free length itself is no control variable: at a fixed free length the
/// augmented map can fold (two force pairs closing the same free span), at
/// the fixed total length it is well-conditioned.
///
/// # Errors
/// Those of [`catenary::solve`] for the start; [`CableError::NotConverged`].
pub fn solve(
    span: f64,
    height: f64,
    l0_total: f64,
    cable: Cable,
    r: f64,
    warm: Option<EndForces>,
    options: &SolverOptions,
) -> Result<Solution> {
    let (mut f, mut l) = start(span, height, l0_total, cable, r, warm, options)?;
    let chord = catenary::norm2(span, height);
    let tol = options.tolerance * chord + 8.0 * f64::EPSILON * l0_total.max(chord);
    // The exit angle continued from the last accepted point's (h, V_B, phi).
    let eval = |f: EndForces, l: f64, near: [f64; 3]| {
        let (ev, _) = augmented(f, l, cable, r);
        let vb = f.vertical_a + cable.w * l;
        let phi = exit_angle_near(f.horizontal, vb, near[0], near[1], near[2]);
        let (lam, grad) = length_residual(f, l, l0_total, cable, r, phi);
        let res = Vector3::new(ev.span - span, ev.height - height, lam);
        (ev, grad, res, [f.horizontal, vb, phi])
    };
    // The length residual weighs like the geometry's: both in metres.
    let norm = |res: &Vector3<f64>| res.norm();
    let (mut ev, mut grad, mut res, mut angle) = eval(f, l, [f64::NAN; 3]);
    for iteration in 0..options.max_iterations {
        if catenary::norm2(res.x, res.y) <= tol && res.z.abs() <= 8.0 * f64::EPSILON * l0_total {
            return Ok(Solution {
                forces: f,
                iterations: iteration,
                residual: catenary::norm2(res.x, res.y),
            });
        }
        let [[a, b], [c, d]] = ev.compliance;
        let [ga, gb] = ev.d_length;
        let jac = Matrix3::new(a, b, ga, c, d, gb, grad[0], grad[1], grad[2]);
        let Some(step) = solve3(&jac, &(-res)) else {
            break;
        };
        let accepted = backtrack(1.0, 30, |alpha| {
            let trial = EndForces {
                horizontal: f.horizontal + alpha * step.x,
                vertical_a: f.vertical_a + alpha * step.y,
            };
            let lt = l + alpha * step.z;
            if !(trial.horizontal > 0.1 * f.horizontal && lt > 0.0) {
                return false;
            }
            let (et, gt, rt, at) = eval(trial, lt, angle);
            let take = norm(&rt) < (1.0 - 1e-4 * alpha) * norm(&res);
            if take {
                (f, l, ev, grad, res, angle) = (trial, lt, et, gt, rt, at);
            }
            take
        });
        if accepted.is_none() {
            break;
        }
    }
    if catenary::norm2(res.x, res.y) <= tol && res.z.abs() <= 8.0 * f64::EPSILON * l0_total {
        return Ok(Solution {
            forces: f,
            iterations: options.max_iterations,
            residual: catenary::norm2(res.x, res.y),
        });
    }
    Err(CableError::NotConverged {
        iterations: options.max_iterations,
        residual: res.norm(),
    })
}

/// The forces [`solve`] starts from without a warm start (the catenary of
/// the straight cable's exit, see [`start`]).
///
/// # Errors
/// Those of [`catenary::solve`].
pub(crate) fn cold_start(
    span: f64,
    height: f64,
    l0_total: f64,
    cable: Cable,
    r: f64,
    options: &SolverOptions,
) -> Result<EndForces> {
    Ok(start(span, height, l0_total, cable, r, None, options)?.0)
}

/// The start of a pulley solve: `warm`, or the catenary of the straight
/// cable's exit (the tangent from A) and its free span, which the sag moves
/// little, so Newton starts on the physical branch (a slack free span can
/// close the same map with another exit angle). Returns the forces and the
/// free length.
fn start(
    span: f64,
    height: f64,
    l0: f64,
    cable: Cable,
    r: f64,
    warm: Option<EndForces>,
    options: &SolverOptions,
) -> Result<(EndForces, f64)> {
    if let Some(w) = warm.filter(|w| w.horizontal > 0.0 && w.vertical_a.is_finite()) {
        // The wrap of the warm forces' own exit, to first order in the stretch.
        let exit = catenary_exit(w, l0 - r * FRAC_PI_2, cable, r);
        let tc = catenary::norm2(w.horizontal, w.vertical_a + cable.w * l0);
        let free = (l0 - r * exit.wrap / (1.0 + tc / cable.ea)).max(0.5 * l0);
        return Ok((w, free));
    }
    let (exit, _) = line_tangent(span, height, r).unwrap_or((Exit::at(0.0, r), 0.0));
    let free = (l0 - r * exit.wrap).max(0.5 * l0);
    let (l, h) = ((span - exit.offset[0]).max(0.0), height + exit.offset[1]);
    Ok((catenary::solve(l, h, free, cable, None, options)?.forces, free))
}

/// The straight cable's tangent to the pulley: from A, whose horizontal
/// distance from the axis is `rho` and height below P is `depth` (z_P -
/// z_A), to the tangent point on the pulley's top half on A's side. Returns
/// the exit and the straight length |C - A|, or `None` where A is inside
/// the pulley's circle.
#[must_use]
pub fn line_tangent(rho: f64, depth: f64, r: f64) -> Option<(Exit, f64)> {
    // In the (d, z) plane with P at the origin: centre O = (r, 0), A = (rho, -depth).
    let (a, b) = (rho - r, -depth);
    let dist2 = a * a + b * b;
    if dist2 <= r * r {
        return None;
    }
    // The normal n = (sin phi, cos phi) at C satisfies (A - O) . n = r.
    let big_r = dist2.sqrt();
    let phi = (r / big_r).asin() - b.atan2(a);
    Some((Exit::at(phi, r), (dist2 - r * r).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::exit_angle_near;

    /// The continued exit angle is atan2's to rounding, near and far.
    #[test]
    fn exit_angle_near_is_atan2() {
        for &h in &[1e-3f64, 0.7, 250.0, 3e5] {
            for &vb0 in &[-2e5f64, -40.0, 0.0, 3.0, 900.0, 1e6] {
                for &rel in &[0.0f64, 1e-12, -3e-7, 1e-5, 2e-4, -0.3, 4.0] {
                    let vb = vb0 + rel * (h + vb0.abs());
                    let got = exit_angle_near(h, vb, h, vb0, vb0.atan2(h));
                    let moved = exit_angle_near(h * (1.0 + rel), vb, h, vb0, vb0.atan2(h));
                    let want_moved = vb.atan2(h * (1.0 + rel));
                    assert!((moved - want_moved).abs() <= 4.0 * f64::EPSILON * want_moved.abs().max(1e-300) + 1e-300);
                    let want = vb.atan2(h);
                    assert!(
                        (got - want).abs() <= 4.0 * f64::EPSILON * want.abs().max(1e-300) + 1e-300,
                        "{h} {vb0} {rel}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
