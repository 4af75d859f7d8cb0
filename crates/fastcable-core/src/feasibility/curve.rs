//! One cable moved along its curve at fixed end points: the catenary
//! through them with a given lowest tension, and the first-order move along
//! the curve's tangent. The tension SLP and its face steps both walk the
//! cables this way.

use nalgebra::Vector2;

use crate::catenary::EndForces;
use crate::data::IkScratch;
use crate::geometry::CableGeometry;
use crate::linalg::backtrack;
use crate::model::CableSpec;
use crate::taut::{compliance_inverse, map_residual, tension_rates};

/// A cable's state on its curve and the rates along it there.
#[derive(Debug, Clone, Copy)]
pub(super) struct OnCurve {
    pub(super) forces: EndForces,
    pub(super) length: f64,
    /// The lowest and highest tension (N).
    pub(super) low: f64,
    pub(super) high: f64,
    /// dF/dtheta (N/N) and dl0/dtheta (m/N) along the curve.
    pub(super) force_rate: Vector2<f64>,
    pub(super) length_rate: f64,
    /// d highest / d theta (positive where both fall as the cable
    /// lengthens; a slack cable's highest tension can rise instead).
    pub(super) rise: f64,
    /// The free length and its derivatives in (H, V_A, l0).
    pub(super) free: (f64, [f64; 3]),
}

/// The catenary through cable `spec`'s end points `g` whose lowest tension
/// is `target` (N), with its rates, by Newton from `start` (forces, length)
/// in (H, V_A, l0): each step closes the cable to first order and moves
/// along its curve to the target tension, halved until the horizontal
/// force and the length stay positive. Done, after one more step, where the
/// closure's residual and the length step are within `tolerance` of the
/// chord (or rounding): the rates are the last evaluation's, moved by that
/// step to first order. `None` where that takes more than 30 steps, or the
/// lowest tension does not fall as the cable lengthens.
pub(super) fn onto_tension(
    spec: &CableSpec,
    g: &CableGeometry,
    start: (EndForces, f64),
    target: f64,
    tolerance: f64,
) -> Option<OnCurve> {
    let (mut f, mut l0) = start;
    for _ in 0..30 {
        let (ev, r, (free, [lh, lv, lt])) = map_residual(spec, g, f, l0);
        let cinv = compliance_inverse(&ev)?;
        let rate = -(cinv * Vector2::new(ev.d_length[0], ev.d_length[1]));
        let correction = -(cinv * r);
        let fc = EndForces {
            horizontal: f.horizontal + correction.x,
            vertical_a: f.vertical_a + correction.y,
        };
        let dfree = lh * rate.x + lv * rate.y + lt;
        let ((low, dlow), (high, dhigh)) = tension_rates(fc, rate, free, dfree, spec.cable.w);
        let dl = (target - low) / dlow;
        if !dl.is_finite() || !r.norm().is_finite() {
            return None;
        }
        // Within the tolerance, the last step (Newton's, quadratic) is
        // taken too: the tension then meets its target to rounding.
        let close = tolerance * g.chord + 8.0 * f64::EPSILON * l0.max(g.chord);
        if r.norm() <= close && dl.abs() <= close {
            return (dlow < 0.0).then(|| OnCurve {
                forces: EndForces {
                    horizontal: fc.horizontal + rate.x * dl,
                    vertical_a: fc.vertical_a + rate.y * dl,
                },
                length: l0 + dl,
                low: target,
                high: high + dhigh * dl,
                force_rate: rate / dlow,
                length_rate: 1.0 / dlow,
                rise: dhigh / dlow,
                free: (free + dfree * dl, [lh, lv, lt]),
            });
        }
        // Halved at most 19 times: to a step of 2e-6 of Newton's.
        let taken = backtrack(1.0, 20, |t| {
            let next = EndForces {
                horizontal: f.horizontal + t * (correction.x + rate.x * dl),
                vertical_a: f.vertical_a + t * (correction.y + rate.y * dl),
            };
            let length = l0 + t * dl;
            let take = next.horizontal > 0.0 && length > 0.0;
            if take {
                (f, l0) = (next, length);
            }
            take
        });
        taken?;
    }
    None
}

/// Cable i's state `d` (N) of lowest tension along its curve's tangent.
pub(super) fn tangent(s: &IkScratch, i: usize, d: f64) -> (EndForces, f64) {
    let (f, l0) = (s.state.forces[i], s.state.lengths[i]);
    let (length_rate, force_rate) = s.step[i];
    let forces = EndForces {
        horizontal: f.horizontal + force_rate.x * d,
        vertical_a: f.vertical_a + force_rate.y * d,
    };
    (forces, l0 + d * length_rate)
}
