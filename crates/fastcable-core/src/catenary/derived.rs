//! Quantities derived from a solved cable: end tensions and angles, the
//! lowest point, the stretched length, the potential energy, the profile.

use super::kernel::*;
use super::{Cable, EndForces, Evaluation};
use crate::error::{CableError, Result};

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
    let (vt, ta, tb) = vertical_tension_part(forces, l0, w);
    let ax = asinh_difference_over_w(hf, va, vb, ta, tb, (va + vb) / (ta + tb), l0, w);
    let h2ax = if hf > 0.0 { hf * hf * ax } else { 0.0 };
    0.5 * (vt + h2ax)
}

/// (V_B T_B - V_A T_A) / w, free of cancellation where V keeps its sign
/// along the cable, with T_A and T_B.
fn vertical_tension_part(forces: EndForces, l0: f64, w: f64) -> (f64, f64, f64) {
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
    (vt, ta, tb)
}

/// The potential's terms in the end forces alone: H L + V_A h less the
/// integral of T^2 / (2 EA), H^2 l0 + (V_B^3 - V_A^3) / (3 w) for T^2.
fn work_less_stretch(forces: EndForces, l0: f64, span: f64, height: f64, cable: Cable) -> f64 {
    let hf = forces.horizontal;
    let va = forces.vertical_a;
    let vb = va + cable.w * l0;
    let t2 = hf * hf * l0 + l0 * (va * va + va * vb + vb * vb) / 3.0;
    hf * span + va * height - 0.5 * t2 / cable.ea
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
    work_less_stretch(forces, l0, span, height, cable) - tension_integral(forces, l0, cable)
}

/// [`potential`] from the end-point map's evaluation `map` at `forces`
/// ([`super::evaluate`]): its span is H l0 / EA + H (asinh(V_B/H) -
/// asinh(V_A/H)) / w, so the tension integral needs no logarithm of its
/// own. Equal to [`potential`] to rounding, at any forces.
#[must_use]
pub fn potential_evaluated(forces: EndForces, l0: f64, span: f64, height: f64, cable: Cable, map: &Evaluation) -> f64 {
    let hf = forces.horizontal;
    let (vt, _, _) = vertical_tension_part(forces, l0, cable.w);
    // H^2 (asinh(V_B/H) - asinh(V_A/H)) / w = H (L(H, V_A) - H l0 / EA)
    let h2ax = hf * (map.span - hf * l0 / cable.ea);
    work_less_stretch(forces, l0, span, height, cable) - 0.5 * (vt + h2ax)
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

/// The lowest and the highest tension anywhere along the cable (N)
/// (docs/spec.md, "Tension limits"): T(s)^2 = H^2 + V(s)^2 with V linear
/// in s, so the highest is at an end and the lowest at an end or, where V
/// changes sign along the cable, H at the lowest point.
#[must_use]
pub fn tension_range(forces: EndForces, l0: f64, cable: Cable) -> (f64, f64) {
    let hf = forces.horizontal;
    let va = forces.vertical_a;
    let vb = va + cable.w * l0;
    let (ta, tb) = (norm2(hf, va), norm2(hf, vb));
    let lowest = if va >= 0.0 {
        ta
    } else if vb <= 0.0 {
        tb
    } else {
        hf
    };
    (lowest, ta.max(tb))
}
