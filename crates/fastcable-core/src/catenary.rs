//! Irvine's elastic catenary for one cable.
//!
//! Notation (conventions.md): the cable runs from its lower end A (the
//! platform) to its upper end B (the tower). `span` L >= 0 is the horizontal
//! distance from A to B, `height` h = z_B - z_A, `l0` the unstrained length,
//! `ea` the axial stiffness EA0 (N) and `w` the weight per unstrained metre
//! (N/m). `horizontal` H > 0 is the horizontal tension and `vertical_a` V_A
//! the vertical force the cable exerts on A (positive up); V_B = V_A + w l0.
//!
//! With s the unstrained arc coordinate from A, V(s) = V_A + w s and
//! T(s) = sqrt(H^2 + V(s)^2), the end-point map is
//!
//! ```text
//! L = H l0 / EA + (H / w) [asinh(V_B / H) - asinh(V_A / H)]
//! h = (V_A l0 + w l0^2 / 2) / EA + (T_B - T_A) / w
//! ```
//!
//! Both right-hand sides are evaluated here in forms without overflow or
//! cancellation: the differences of asinh and of T are rewritten as divided
//! differences, which stay exact as w -> 0 (the elastic line) and as H -> 0
//! (the vertical cable).
//!
//! The map (H, V_A) -> (L, h) is the gradient of the strictly convex
//! complementary energy, so its Jacobian (the cable's compliance matrix) is
//! symmetric positive definite: Newton's direction always reduces the
//! residual, and the backtracking Newton below converges from any start.

use crate::error::{finite, non_negative, positive, CableError, Result};

/// Axial stiffness and weight of one cable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cable {
    /// Axial stiffness EA0 (N).
    pub ea: f64,
    /// Weight per unstrained metre, rho g (N/m).
    pub w: f64,
}

impl Cable {
    /// A cable with axial stiffness `ea` (N) and weight per unstrained metre `w` (N/m).
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] unless both are finite and positive.
    pub fn new(ea: f64, w: f64) -> Result<Self> {
        Ok(Self {
            ea: positive("ea", ea)?,
            w: positive("w", w)?,
        })
    }
}

/// End forces of a catenary: the force the cable exerts on its lower end A is
/// `horizontal * e + vertical_a * z_hat`, e the horizontal unit vector A -> B.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndForces {
    /// Horizontal tension H (N), > 0.
    pub horizontal: f64,
    /// Vertical force at A, V_A (N), positive when the cable pulls A up.
    pub vertical_a: f64,
}

/// Options of the single-cable Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Convergence when the geometric residual is below `tolerance` times the
    /// chord (m/m).
    pub tolerance: f64,
    /// Bound on Newton iterations.
    pub max_iterations: u32,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 100,
        }
    }
}

/// A converged catenary solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The end forces.
    pub forces: EndForces,
    /// Newton iterations used.
    pub iterations: u32,
    /// Final geometric residual |(L(H, V_A) - L, h(H, V_A) - h)| (m).
    pub residual: f64,
}

/// The end-point map and its derivatives at one (H, V_A, l0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Horizontal span L (m).
    pub span: f64,
    /// Height h = z_B - z_A (m).
    pub height: f64,
    /// Compliance d(L, h)/d(H, V_A) (m/N), symmetric: `[[dL/dH, dL/dV], [dh/dH, dh/dV]]`.
    pub compliance: [[f64; 2]; 2],
    /// d(L, h)/d l0 at fixed (H, V_A) (m/m).
    pub d_length: [f64; 2],
}

/// sqrt(a^2 + b^2): the plain formula where it cannot overflow or
/// underflow (libm's hypot costs a quarter of a solve), hypot elsewhere.
#[inline]
pub(crate) fn norm2(a: f64, b: f64) -> f64 {
    let s = a * a + b * b;
    if s < 1e300 && s > 1e-300 {
        s.sqrt()
    } else {
        a.hypot(b)
    }
}

/// ln(1 + w c) / w with c = num / den, also where c overflows.
fn log_ratio_over_w(num: f64, den: f64, w: f64) -> f64 {
    let c = num / den;
    let t = w * c;
    if t < 1e-8 {
        c * (1.0 - t * (0.5 - t / 3.0))
    } else if t.is_finite() {
        t.ln_1p() / w
    } else {
        (w.ln() + num.ln() - den.ln()) / w
    }
}

/// asinh(v / hf) for v >= 0, hf > 0, without overflowing the ratio.
fn asinh_ratio(v: f64, hf: f64) -> f64 {
    let r = v / hf;
    if r.is_finite() {
        r.asinh()
    } else {
        std::f64::consts::LN_2 + v.ln() - hf.ln()
    }
}

/// (1/w) [asinh(V_B/H) - asinh(V_A/H)] = X_c / H, the horizontal compliance
/// of the inextensible part. Finite at H = 0 unless V changes sign along the
/// cable (a folded vertical cable, infinitely soft sideways).
/// `ratio` is (V_A + V_B) / (T_A + T_B).
#[allow(clippy::too_many_arguments)]
#[cold]
fn asinh_difference_over_w(hf: f64, va: f64, vb: f64, ta: f64, tb: f64, ratio: f64, l0: f64, w: f64) -> f64 {
    if va >= 0.0 {
        // asinh(a) - asinh(b) = ln((V_B + T_B) / (V_A + T_A)) = ln1p(w c)
        log_ratio_over_w(l0 * (1.0 + ratio), va + ta, w)
    } else if vb <= 0.0 {
        // Mirror image: the cable runs downhill from A all the way.
        log_ratio_over_w(l0 * (1.0 - ratio), tb - vb, w)
    } else if hf > 0.0 {
        (asinh_ratio(vb, hf) + asinh_ratio(-va, hf)) / w
    } else {
        f64::INFINITY
    }
}

/// ln(1 + t) of the solver's fast path, kept so that a nearby point can
/// reuse it: ln(1 + t') = ln(1 + t) + ln1p((t' - t) / (1 + t)).
#[derive(Debug, Clone, Copy)]
struct Log1p {
    /// The argument; NaN where the fast path did not apply.
    t: f64,
    value: f64,
    /// Which of the two mirror-image forms `t` belongs to.
    uphill: bool,
}

impl Log1p {
    const NONE: Self = Self {
        t: f64::NAN,
        value: f64::NAN,
        uphill: false,
    };

    /// ln(1 + t), continued from `near` where t is within 1e-4 of it
    /// relative: the series' truncation is then below 1e-20 relative, and
    /// a Newton trial costs a division instead of a logarithm.
    #[inline]
    fn new(t: f64, uphill: bool, near: Self) -> Self {
        // NaN (no earlier point) fails the comparison.
        let value = if near.uphill == uphill && (t - near.t).abs() <= 1e-4 * near.t {
            let x = (t - near.t) / (1.0 + near.t);
            near.value + x * (1.0 - x * (0.5 - x * (1.0 / 3.0 - 0.25 * x)))
        } else {
            t.ln_1p()
        };
        Self { t, value, uphill }
    }
}

/// Evaluates the end-point map (H, V_A, l0) -> (L, h) with its derivatives.
///
/// Inputs are not validated: the solvers call it in their inner loops. H must
/// be >= 0, `l0`, `cable.ea` and `cable.w` positive.
#[must_use]
pub fn evaluate(forces: EndForces, l0: f64, cable: Cable) -> Evaluation {
    EndPoint::new(forces, l0, cable, Log1p::NONE).evaluation(forces, l0, cable)
}

/// The end-point map at one (H, V_A): (L, h) and the intermediates its
/// derivatives reuse, so that a trial point Newton may not keep (or the
/// last one, which it returns) costs no Jacobian. Kept small: the solver
/// moves it between registers.
#[derive(Debug, Clone, Copy)]
struct EndPoint {
    span: f64,
    height: f64,
    ta: f64,
    tb: f64,
    /// (V_A + V_B) / (T_A + T_B)
    ratio: f64,
    /// X_c / H, see [`asinh_difference_over_w`]
    ax: f64,
    inv_ea: f64,
    log: Log1p,
}

impl EndPoint {
    /// The map at `forces`; `near` is the logarithm of a close point (a
    /// Newton trial's base) or [`Log1p::NONE`].
    // Always inlined: out of line it returns through memory, which costs
    // the one-step solve more than the kernel's arithmetic.
    #[inline(always)]
    fn new(forces: EndForces, l0: f64, cable: Cable, near: Log1p) -> Self {
        let Cable { ea, w } = cable;
        let hf = forces.horizontal;
        let va = forces.vertical_a;
        let vb = va + w * l0;
        let ta = norm2(hf, va);
        let tb = norm2(hf, vb);
        let tsum = ta + tb;
        let vsum = va + vb;
        let ratio = vsum / tsum;
        let inv_ea = 1.0 / ea;
        let lin = l0 * inv_ea;

        // ln(1 + t) / w with t = w l0 (T_A + T_B + V_A + V_B) / ((T_A + T_B)(V_A + T_A))
        // for V_A >= 0, its mirror image for V_B <= 0: one division on the
        // critical path where nothing can overflow, the careful
        // `asinh_difference_over_w` elsewhere.
        let uphill = va >= 0.0;
        let (num, den) = if uphill {
            (tsum + vsum, tsum * (va + ta))
        } else {
            (tsum - vsum, tsum * (tb - vb))
        };
        let t = w * l0 * num / den;
        let inv_w = 1.0 / w;
        let (ax, log) = if (uphill || vb <= 0.0) && den < 1e300 && (1e-8..1e300).contains(&t) && inv_w < f64::INFINITY {
            let log = Log1p::new(t, uphill, near);
            (log.value * inv_w, log)
        } else {
            (asinh_difference_over_w(hf, va, vb, ta, tb, ratio, l0, w), Log1p::NONE)
        };
        let xc = if hf > 0.0 { hf * ax } else { 0.0 };
        Self {
            span: hf * lin + xc,
            // (T_B - T_A) / w = l0 (V_A + V_B) / (T_A + T_B)
            height: 0.5 * vsum * lin + l0 * ratio,
            ta,
            tb,
            ratio,
            ax,
            inv_ea,
            log,
        }
    }

    /// The residual (L - span, h - height).
    #[inline]
    fn offset(&self, span: f64, height: f64) -> [f64; 2] {
        [self.span - span, self.height - height]
    }

    /// The residual (L - span, h - height) and its norm.
    #[inline]
    fn residual(&self, span: f64, height: f64) -> ([f64; 2], f64) {
        let r = self.offset(span, height);
        (r, norm2(r[0], r[1]))
    }

    /// The map's value with its derivatives; `forces`, `l0` and `cable`
    /// are those of [`EndPoint::new`].
    #[inline]
    fn evaluation(&self, forces: EndForces, l0: f64, cable: Cable) -> Evaluation {
        let Self {
            span,
            height,
            ta,
            tb,
            ratio,
            ax,
            inv_ea,
            ..
        } = *self;
        let w = cable.w;
        let hf = forces.horizontal;
        let va = forces.vertical_a;
        let vb = va + w * l0;
        let vsum = va + vb;
        let lin = l0 * inv_ea;
        let inv_tatb = 1.0 / (ta * tb);
        // G = (V_B/T_B - V_A/T_A) / w, in a form free of cancellation.
        let g = if va * vb > 0.0 {
            // divided before the product, so the two divisions run side by side
            hf * hf * l0 * vsum / (vb * ta + va * tb) * inv_tatb
        } else {
            (vb / tb - va / ta) / w
        };
        let k = -hf * l0 * ratio * inv_tatb;
        let c00 = lin + ax - g;
        let c11 = lin + g;
        let inv_tb = if ta > 0.0 { ta * inv_tatb } else { 1.0 / tb };
        Evaluation {
            span,
            height,
            compliance: [[c00, k], [k, c11]],
            d_length: [hf * (inv_ea + inv_tb), vb * (inv_ea + inv_tb)],
        }
    }
}

/// The shape problem: the span and height of a cable under given end forces.
///
/// # Errors
/// [`CableError::InvalidInput`] if H < 0, V_A is not finite, or l0, EA or w
/// are not positive.
pub fn shape(forces: EndForces, l0: f64, cable: Cable) -> Result<(f64, f64)> {
    non_negative("H", forces.horizontal)?;
    finite("V_A", forces.vertical_a)?;
    positive("l0", l0)?;
    let cable = Cable::new(cable.ea, cable.w)?;
    let e = EndPoint::new(forces, l0, cable, Log1p::NONE);
    if !(e.span.is_finite() && e.height.is_finite()) {
        return Err(CableError::InvalidInput {
            name: "H",
            value: forces.horizontal,
            reason: "the forces and cable give a shape beyond floating point range",
        });
    }
    Ok((e.span, e.height))
}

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
    let va = if height >= h_top {
        (height - l0 - stretch_0) * ea / l0
    } else if height <= h_bottom {
        (height + l0 - stretch_0) * ea / l0
    } else {
        0.5 * (height / (l0 / (2.0 * ea) + 1.0 / w) - w * l0)
    };
    EndForces {
        horizontal: 0.0,
        vertical_a: va,
    }
}

/// Newton's first starting point: the elastic parabola, for taut and
/// slightly sagging cables (the FAST case), refined by
/// [`catenary_refinement`] where its series apply.
///
/// The stretched length l0 (1 + T/EA) equals the chord plus the sag's excess
/// length w^2 L^2 chord / (24 T^2), T the chord tension. With a = l0 / EA,
/// b = l0 - chord and k = w^2 L^2 chord / 24 that is the cubic
/// P(T) = T^2 (a T + b) - k = 0 of [`parabola_tension`].
// Inlined into the one-step solve, its values stay in registers.
#[inline(always)]
fn parabola_guess(span: f64, height: f64, l0: f64, chord: f64, cable: Cable) -> Option<EndForces> {
    let Cable { ea, w } = cable;
    let inv_ea = 1.0 / ea;
    let (a, b, k) = (l0 * inv_ea, l0 - chord, w * w * span * span * chord / 24.0);
    // The refinement's Newton step absorbs the start's error with its own
    // (both near 1e-3 of T on FAST's cables), so the cubic is solved only
    // where the series do not apply.
    let (start, close) = cubic_start(a, b, k);
    if close {
        if let Some(forces) = catenary_refinement(span, height, l0, chord, cable, start) {
            return Some(forces);
        }
    }
    let t = parabola_tension(a, b, k);
    if let Some(forces) = catenary_refinement(span, height, l0, chord, cable, t) {
        return Some(forces);
    }
    let hf = t * (span / chord);
    // The mid-length vertical force V_m closes the height equation
    // h = l0 V_m (2 / (T_A + T_B) + 1 / EA) for this H: two fixed-point
    // passes from the chord's direction.
    let half = 0.5 * w * l0;
    let mut vm = t * (height / chord);
    for _ in 0..2 {
        let tsum = norm2(hf, vm - half) + norm2(hf, vm + half);
        vm = height * tsum / (l0 * (2.0 + tsum * inv_ea));
    }
    (t.is_finite() && t > 0.0 && vm.is_finite()).then_some(EndForces {
        horizontal: hf,
        vertical_a: vm - half,
    })
}

/// The parabola's chord tension `t` (or its series start) refined on the
/// inextensible catenary stretched uniformly by the mean tension. On FAST's
/// working cables that leaves a residual near 5e-8 of the chord, some 250x
/// below the parabola's, and one Newton step then closes the Irvine
/// equations to about 1e-14.
///
/// An inextensible catenary of length l and weight w' per metre over (L, h)
/// satisfies, with H = t L / chord and e = w' L / (2 H),
///
/// ```text
/// l^2 - h^2 = L^2 (sinh(e) / e)^2,   V_m = (h H / L) e coth(e),
/// ```
///
/// V_m the vertical force at mid-length. Here l = l0 (1 + T_mean / EA) and
/// w' = w l0 / l; both sides are series in u = e^2 (the coth series
/// converges for e < pi), kept to u^3, used for u <= 1. One Newton step on
/// the length equation refines `t` (the correction factors are frozen at
/// `t`, where they vary by O(u) of a small step).
/// `None` where the series do not apply; the caller keeps the parabola.
fn catenary_refinement(span: f64, height: f64, l0: f64, chord: f64, cable: Cable, t: f64) -> Option<EndForces> {
    let Cable { ea, w } = cable;
    let a = l0 / ea;
    let weight = w * l0;
    let inv_chord = 1.0 / chord;
    let inv_t = 1.0 / t;
    // e = w' L / (2 H) with H = t L / chord
    let e = weight * chord / (2.0 * t * (l0 + a * t));
    let u = e * e;
    if !(u <= 1.0 && t > 0.0 && t < f64::INFINITY) {
        return None;
    }
    // e coth(e) = 1 + u/3 - u^2/45 + 2 u^3/945 - ...
    let e_coth_e = |u: f64| 1.0 + u * (1.0 / 3.0 + u * (-1.0 / 45.0 + u * (2.0 / 945.0)));
    let hf = t * span * inv_chord;
    let vm = height * t * inv_chord * e_coth_e(u);
    // The mean tension over the length: T_m + w^2 l0^2 H^2 / (24 T_m^3).
    let tm2 = hf * hf + vm * vm;
    let t_mean = tm2.sqrt() * (1.0 + weight * weight * hf * hf / (24.0 * tm2 * tm2));
    // (sinh(e) / e)^2 - 1 = u Q(u), Q = 1/3 + 2u/45 + u^2/315 + 2u^3/14175.
    let q = 1.0 / 3.0 + u * (2.0 / 45.0 + u * (1.0 / 315.0 + u * (2.0 / 14175.0)));
    let dq = 2.0 / 45.0 + u * (2.0 / 315.0 + u * (6.0 / 14175.0));
    // Phi(T) = d (2 chord + d) - L^2 u Q(u) with the excess d = l - chord =
    // l0 - chord + a t_mean T / t and u = u(t) (t / T)^2; Phi increases with T.
    let excess = l0 - chord + a * t_mean;
    let l2 = span * span;
    let phi = excess * (2.0 * chord + excess) - l2 * u * q;
    let dphi = (2.0 * (chord + excess) * a * t_mean + l2 * 2.0 * u * (q + u * dq)) * inv_t;
    let step = phi / dphi;
    // NaN fails the test too.
    if step.abs().partial_cmp(&(0.1 * t)) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    let t1 = t - step;
    // e coth(e) at u (t / t1)^2, to first order in the small step: its
    // second-order term is below 1e-10 of V_m for u <= 1, |step| < 0.1 t.
    let d_e_coth_e = 1.0 / 3.0 + u * (-2.0 / 45.0 + u * (6.0 / 945.0));
    let vm1 = height * inv_chord * t1 * (e_coth_e(u) + d_e_coth_e * 2.0 * u * inv_t * step);
    let forces = EndForces {
        horizontal: t1 * span * inv_chord,
        vertical_a: vm1 - 0.5 * weight,
    };
    finite_forces(&forces).then_some(forces)
}

/// The positive root of P(T) = T^2 (a T + b) - k (a > 0, k >= 0) to a
/// relative 2e-6, by Newton from [`cubic_start`], one division per step.
fn parabola_tension(a: f64, b: f64, k: f64) -> f64 {
    let mut t = cubic_start(a, b, k).0.max(f64::MIN_POSITIVE.sqrt());
    for _ in 0..60 {
        let p = t * t * (a * t + b) - k;
        let dp = t * (3.0 * a * t + 2.0 * b);
        let step = p / dp;
        t = if step < t { t - step } else { 0.5 * t };
        // Newton's error after a step of relative size s is below 2 s^2
        // here: 1e-3 leaves 2e-6, which the catenary refinement removes.
        if step.abs().partial_cmp(&(1e-3 * t)) != Some(std::cmp::Ordering::Greater) {
            break;
        }
    }
    t
}

/// Newton's start for the positive root of P(T) = T^2 (a T + b) - k
/// (a > 0, k >= 0): above the root, or just below it where it is close
/// (Newton's first step then lands above it). P is convex and increasing
/// beyond max(0, -b / a), so Newton converges monotonically from there.
/// The flag tells whether the start is one of the two series forms, within
/// 3e-3 of the root, rather than a bound.
fn cubic_start(a: f64, b: f64, k: f64) -> (f64, bool) {
    if b > 0.0 {
        // Sag first: T_s = sqrt(k / b) bounds the root and T = T_s / s with
        // s^3 - s = r, r = a T_s / b. The [2/2] Pade form of s's series
        // 1 + r/2 - 3r^2/8 + r^3/2 - 105r^4/128 lies below s for r <= 1,
        // within 2e-4 at r = 0.43 (FAST) and 3e-3 at r = 1: one Newton
        // step then meets the stopping test.
        let inv_b = 1.0 / b;
        let sag = (k * inv_b).sqrt();
        let r = a * inv_b * sag;
        if r <= 1.0 {
            (
                sag * (112.0 + r * (228.0 + 59.0 * r)) / (112.0 + r * (284.0 + 131.0 * r)),
                true,
            )
        } else {
            // b T^2 >= 0 gives T <= cbrt(k / a).
            (sag.min((k / a).cbrt()), false)
        }
    } else if b == 0.0 {
        // a T^3 = k exactly (also for b = -0, where -b / a below is 0 and
        // k / (a T_e^3) is -inf).
        ((k / a).cbrt(), true)
    } else {
        // Stretch first: T = T_e (1 + x) with T_e = -b / a and
        // x (1 + x)^2 = s = k / (a T_e^3); x = s / (1 + 2 s) to O(s^3),
        // within 3e-3 in T for s <= 0.1.
        let t_e = -b / a;
        let s = k / (a * t_e * t_e * t_e);
        if s <= 0.1 {
            (t_e * (1.0 + s / (1.0 + 2.0 * s)), true)
        } else {
            // P(T_e + c) >= a c^3 - k = 0 at c = cbrt(k / a)
            (t_e + (k / a).cbrt(), false)
        }
    }
}

/// Peyrot's estimate from the inextensible catenary, for strongly sagging cables.
#[cold]
fn peyrot_guess(span: f64, height: f64, l0: f64, cable: Cable) -> Option<EndForces> {
    let chord = norm2(span, height);
    let w = cable.w;
    let lambda = if l0 <= chord {
        0.2
    } else {
        let q = (l0 * l0 - height * height) / (span * span) - 1.0;
        (3.0 * q).sqrt().clamp(0.2, 1e6)
    };
    let hf = 0.5 * w * span / lambda;
    (hf > 0.0 && hf.is_finite()).then(|| EndForces {
        horizontal: hf,
        vertical_a: 0.5 * w * (height / lambda.tanh() - l0),
    })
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

fn finite_forces(f: &EndForces) -> bool {
    f.horizontal.is_finite() && f.vertical_a.is_finite()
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

/// The line search's (Armijo) test for a step of length `alpha`, which
/// brings the residual norm from `rn` to `rn_trial`; NaN fails it.
#[inline]
fn sufficient_decrease(rn_trial: f64, rn: f64, alpha: f64) -> bool {
    rn_trial.is_finite() && rn_trial < (1.0 - 1e-4 * alpha) * rn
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
        let mut alpha = if full_step_keeps_h(f.horizontal, dh) {
            1.0
        } else {
            0.9 * f.horizontal / -dh
        };
        let mut accepted = false;
        for _ in 0..40 {
            let trial = EndForces {
                horizontal: f.horizontal + alpha * dh,
                vertical_a: f.vertical_a + alpha * dv,
            };
            let pt = EndPoint::new(trial, l0, cable, p.log);
            let (rt, rtn) = pt.residual(span, height);
            if sufficient_decrease(rtn, rn, alpha) {
                f = trial;
                p = pt;
                r = rt;
                rn = rtn;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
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

/// Height of the cable's lowest point relative to A (m, <= 0): where V
/// changes sign along the cable (V_A < 0), else A itself.
#[must_use]
pub fn lowest_point_below_a(forces: EndForces, cable: Cable) -> f64 {
    let va = forces.vertical_a;
    if va >= 0.0 {
        return 0.0;
    }
    let hf = forces.horizontal;
    let ta = norm2(hf, va);
    // z(s*) at s* = -V_A / w: (V_A s* + w s*^2 / 2) / EA + (H - T_A) / w
    -va * va / (2.0 * cable.w * cable.ea) - va * va / ((hf + ta) * cable.w)
}

/// Tension and angle at both ends of a cable under given end forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndTensions {
    /// Tension magnitude at A (N).
    pub tension_a: f64,
    /// Tension magnitude at B (N).
    pub tension_b: f64,
    /// Angle of the cable tangent above the horizontal at A, direction A -> B (rad).
    pub angle_a: f64,
    /// Angle of the cable tangent above the horizontal at B, direction A -> B (rad).
    pub angle_b: f64,
}

/// Tensions and tangent angles at both ends.
#[must_use]
pub fn end_tensions(forces: EndForces, l0: f64, cable: Cable) -> EndTensions {
    let hf = forces.horizontal;
    let va = forces.vertical_a;
    let vb = va + cable.w * l0;
    EndTensions {
        tension_a: hf.hypot(va),
        tension_b: hf.hypot(vb),
        angle_a: va.atan2(hf),
        angle_b: vb.atan2(hf),
    }
}

/// Stretched (strained) arc length of the cable (m):
/// l = l0 + (1/EA) * integral of T ds.
#[must_use]
pub fn stretched_length(forces: EndForces, l0: f64, cable: Cable) -> f64 {
    l0 + tension_integral(forces, l0, cable) / cable.ea
}

/// The integral of the tension over the unstrained length (N m):
/// (1/2) [(V_B T_B - V_A T_A) / w + H^2 (asinh(V_B/H) - asinh(V_A/H)) / w].
fn tension_integral(forces: EndForces, l0: f64, cable: Cable) -> f64 {
    let w = cable.w;
    let hf = forces.horizontal;
    let va = forces.vertical_a;
    let vb = va + w * l0;
    let ta = norm2(hf, va);
    let tb = norm2(hf, vb);
    let vt = if va * vb > 0.0 {
        l0 * (va + vb) * (hf * hf + va * va + vb * vb) / (vb * tb + va * ta)
    } else {
        (vb * tb - va * ta) / w
    };
    let ax = asinh_difference_over_w(hf, va, vb, ta, tb, (va + vb) / (ta + tb), l0, w);
    let h2ax = if hf > 0.0 { hf * hf * ax } else { 0.0 };
    0.5 * (vt + h2ax)
}

/// Potential energy (J) of a cable in equilibrium with end forces `forces`
/// over span L and height h, up to a constant: Pi = H L + V_A h - Phi(H, V_A),
/// Phi the complementary energy, integral of (T^2 / (2 EA) + T) ds. Its
/// derivatives are dPi/dL = H and dPi/dh = V_A: moving the platform end by
/// dA changes it by -(H e + V_A z) . dA, so the platform's total potential is
/// the sum of these and m g z, and its equilibria are that sum's stationary
/// points.
#[must_use]
pub fn potential(forces: EndForces, l0: f64, span: f64, height: f64, cable: Cable) -> f64 {
    let Cable { ea, w } = cable;
    let hf = forces.horizontal;
    let va = forces.vertical_a;
    let vb = va + w * l0;
    // integral of T^2 = H^2 l0 + (V_B^3 - V_A^3) / (3 w)
    let t2 = hf * hf * l0 + l0 * (va * va + va * vb + vb * vb) / 3.0;
    hf * span + va * height - (0.5 * t2 / ea + tension_integral(forces, l0, cable))
}

/// The most points [`profile`] makes.
pub const MAX_PROFILE_POINTS: usize = 10_000_000;

/// `n` points (x, z) of the strained profile, from A (0, 0) to B (L, h),
/// equally spaced in unstrained arc length; x along the horizontal A -> B.
///
/// # Errors
/// [`CableError::InvalidInput`] as for [`shape`], or if `n < 2`.
pub fn profile(forces: EndForces, l0: f64, cable: Cable, n: usize) -> Result<Vec<[f64; 2]>> {
    shape(forces, l0, cable)?;
    if !(2..=MAX_PROFILE_POINTS).contains(&n) {
        return Err(CableError::InvalidInput {
            name: "n",
            value: n as f64,
            reason: "a profile has from 2 to 10^7 points",
        });
    }
    let mut out = Vec::with_capacity(n);
    out.push([0.0, 0.0]);
    for k in 1..n {
        let s = l0 * k as f64 / (n - 1) as f64;
        let e = EndPoint::new(forces, s, cable, Log1p::NONE);
        if !(e.span.is_finite() && e.height.is_finite()) {
            return Err(CableError::InvalidInput {
                name: "l0",
                value: l0,
                reason: "the profile leaves floating point range",
            });
        }
        out.push([e.span, e.height]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The parabola's cubic is solved in every regime: sag-dominated
        /// (b > 0, r <= 1 and r > 1), stretch-dominated (b < 0, small and
        /// large sag share) and b = 0, over many decades of a, b and k.
        #[test]
        fn parabola_tension_finds_the_root(
            log_a in -12.0..-2.0f64, log_b in -9.0..1.0f64, log_k in -3.0..9.0f64, sign in prop::sample::select(vec![-1.0, 0.0, 1.0]),
        ) {
            let (a, b, k) = (10f64.powf(log_a), sign * 10f64.powf(log_b), 10f64.powf(log_k));
            for b in [b, -b] {
            let t = parabola_tension(a, b, k);
            prop_assert!(t > 0.0 && t < f64::INFINITY && t >= -b / a * (1.0 - 4.0 * f64::EPSILON), "a {a} b {b} k {k}: T {t}");
            // P(T) = 0 to the method's 2e-6 in T, |P| <= 1e-5 T P'(T), or
            // to the rounding of a T + b where the two cancel.
            let p = t * t * (a * t + b) - k;
            let dp = t * (3.0 * a * t + 2.0 * b);
            let rounding = 4.0 * f64::EPSILON * t * t * (a * t).max(b.abs());
            prop_assert!(p.abs() <= 1e-5 * t * dp + rounding, "a {a} b {b} k {k}: T {t} P {p}");
            // A start flagged close is within 3e-3 of the root.
            let (start, close) = cubic_start(a, b, k);
            if close {
                prop_assert!((start - t).abs() <= 3e-3 * t, "a {a} b {b} k {k}: start {start}, root {t}");
            }
            }
        }

        /// The logarithm continued from a nearby point is ln_1p's to a few
        /// ulps, on both sides of the point and over many decades of t.
        #[test]
        fn continued_logarithm_matches_ln_1p(log_t in -8.0..6.0f64, rel in -1e-4..1e-4f64) {
            let t0 = 10f64.powf(log_t);
            let t = t0 * (1.0 + rel);
            let near = Log1p::new(t0, true, Log1p::NONE);
            let continued = Log1p::new(t, true, near).value;
            let direct = t.ln_1p();
            prop_assert!((continued - direct).abs() <= 4.0 * f64::EPSILON * direct, "t0 {t0} t {t}: {continued} vs {direct}");
            // The other mirror form, or a point too far, is not continued.
            prop_assert_eq!(Log1p::new(t, false, near).value, direct);
            prop_assert_eq!(Log1p::new(t0 * 1.01, true, near).value, (t0 * 1.01).ln_1p());
        }
    }

    /// A Newton trial evaluated from its base agrees with a fresh evaluation.
    #[test]
    fn trial_from_a_base_matches_a_fresh_evaluation() {
        let cable = Cable {
            ea: 8.0425e6,
            w: 0.5145 * 9.81,
        };
        for (hf, va) in [(855.2, 364.96), (900.0, -20.0), (700.0, -190.0), (1200.0, 5.0)] {
            let base_forces = EndForces {
                horizontal: hf,
                vertical_a: va,
            };
            let base = EndPoint::new(base_forces, 21.805, cable, Log1p::NONE);
            let trial = EndForces {
                horizontal: hf * (1.0 + 3e-7),
                vertical_a: va - 2e-5,
            };
            let continued = EndPoint::new(trial, 21.805, cable, base.log);
            let fresh = EndPoint::new(trial, 21.805, cable, Log1p::NONE);
            // Both mirror forms are continued; V changing sign along the
            // cable takes the careful form, which has nothing to continue.
            assert_eq!(base.log.t.is_finite(), va >= 0.0 || va + cable.w * 21.805 <= 0.0);
            if base.log.t.is_finite() {
                assert!(
                    (continued.log.t - base.log.t).abs() <= 1e-4 * base.log.t,
                    "{hf} {va}: {} {}",
                    continued.log.t,
                    base.log.t
                );
            }
            for (c, f) in [(continued.span, fresh.span), (continued.height, fresh.height)] {
                assert!((c - f).abs() <= 4.0 * f64::EPSILON * f.abs(), "{c} vs {f}");
            }
        }
    }
}
