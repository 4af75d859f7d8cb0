//! Taut cables at a pose: what the catenary IK (of six cables and of
//! more) and the catenary wrench margin share. The straight start from the
//! line model's tensions, the checks that an equilibrium keeps every cable
//! above the ground and within its limits, a cable's tensions and force
//! along its curve at fixed end points, and its closure residual.

use nalgebra::{Matrix2, Vector2};

use crate::catenary::{self, EndForces, Evaluation};
use crate::data::IkScratch;
use crate::error::{CableError, Result};
use crate::force::catenary_map_free;
use crate::geometry::{cable_geometry_into, force_map, line_forces, CableGeometry};
use crate::ik::IkSolution;
use crate::line as elastic_line;
use crate::model::{CableSpec, Manipulator};
use crate::pose::Pose;
use crate::pulley;

/// The catenary Newton's start from the line model's tensions in
/// `s.signed` at the line view `s.geometry`: the tensions raised to `floor`
/// (N), the straight cables' forces and unstrained lengths in `s.state`, the
/// catenary's geometry (to the pulleys' entry points, where there are) and
/// force maps.
pub(crate) fn straight_start(model: &Manipulator, q: &Pose, s: &mut IkScratch, floor: f64) {
    for t in &mut s.signed {
        *t = t.max(floor);
    }
    line_forces(&s.geometry, &s.signed, &mut s.state.forces);
    for ((l, g), (t, c)) in s
        .state
        .lengths
        .iter_mut()
        .zip(&s.geometry)
        .zip(s.signed.iter().zip(model.cables()))
    {
        *l = elastic_line::line_unstrained_length(g.chord + g.wrap_length, *t, c.cable.ea);
    }
    if model.has_pulleys() {
        // The catenary closes on the pulleys' entry points (augmented maps).
        cable_geometry_into(model, q, &mut s.geometry);
    }
    for (map, g) in s.maps.iter_mut().zip(&s.geometry) {
        *map = force_map(g);
    }
}

/// Accepts a catenary equilibrium only if no cable sags to the ground and
/// every cable's tensions lie within its limits. Near the edge of the
/// wrench-feasible set the statics ask for ever longer and deeper loops
/// (H -> 0, l0 -> infinity), which in the real installation lie on the
/// ground and hold nothing: those poses need a slack cable.
pub(crate) fn above_ground(model: &Manipulator, geometry: &[CableGeometry], s: &IkSolution) -> Result<()> {
    clear_of_ground(model, geometry, s)?;
    for (i, (f, spec)) in s.forces.iter().zip(model.cables()).enumerate() {
        if spec.has_limits() {
            let (lowest, highest) = catenary::tension_range(*f, free_length(spec, *f, s.lengths[i])?, spec.cable);
            let slack = 1e-9 * highest;
            if lowest < spec.tension_min - slack || highest > spec.tension_max + slack {
                return Err(CableError::SlackCable {
                    cable: i,
                    tension: lowest,
                });
            }
        }
    }
    Ok(())
}

/// Accepts a catenary equilibrium only if no cable sags to the ground (the
/// first check of [`above_ground`], without the tension limits).
pub(crate) fn clear_of_ground(model: &Manipulator, geometry: &[CableGeometry], s: &IkSolution) -> Result<()> {
    for (i, ((f, g), spec)) in s.forces.iter().zip(geometry).zip(model.cables()).enumerate() {
        let low = g.platform_point.z + catenary::lowest_point_below_a(*f, spec.cable);
        if low < model.ground() {
            return Err(CableError::SlackCable { cable: i, tension: 0.0 });
        }
    }
    Ok(())
}

/// A catenary cable's free length (from A to its exit point) for its total
/// length `l0` and end forces `f`: `l0` itself without a pulley.
///
/// # Errors
/// Those of [`pulley::free_length`].
pub(crate) fn free_length(spec: &CableSpec, f: EndForces, l0: f64) -> Result<f64> {
    if spec.pulley_radius > 0.0 {
        Ok(pulley::free_length(f, l0, spec.cable, spec.pulley_radius)?.0)
    } else {
        Ok(l0)
    }
}

/// The inverse of a cable's compliance d(L, h)/d(H, V_A); `None` where singular.
pub(crate) fn compliance_inverse(ev: &Evaluation) -> Option<Matrix2<f64>> {
    let [[a, b], [c, d]] = ev.compliance;
    Matrix2::new(a, b, c, d).try_inverse()
}

/// The derivative of a cable's end forces along its curve, dF/dl0 (N/m):
/// from C dF + g dl0 = 0 at fixed end points.
pub(crate) fn force_rate(ev: &Evaluation) -> Option<Vector2<f64>> {
    compliance_inverse(ev).map(|ci| -(ci * Vector2::new(ev.d_length[0], ev.d_length[1])))
}

/// The tensions at a cable's two ends, T_A and T_B, and their rates along
/// its curve; `free` is its free length and `dfree` that length's rate (1
/// without a pulley: the whole length is free).
pub(crate) fn end_tension_rates(f: EndForces, rate: Vector2<f64>, free: f64, dfree: f64, w: f64) -> [(f64, f64); 2] {
    let (hf, va) = (f.horizontal, f.vertical_a);
    let vb = va + w * free;
    let ta = catenary::norm2(hf, va);
    let tb = catenary::norm2(hf, vb);
    let dta = (hf * rate.x + va * rate.y) / ta;
    let dtb = (hf * rate.x + vb * (rate.y + w * dfree)) / tb;
    [(ta, dta), (tb, dtb)]
}

/// The lowest and highest tension of a cable and their rates along its
/// curve (arguments as [`end_tension_rates`]).
pub(crate) fn tension_rates(
    f: EndForces,
    rate: Vector2<f64>,
    free: f64,
    dfree: f64,
    w: f64,
) -> ((f64, f64), (f64, f64)) {
    let [(ta, dta), (tb, dtb)] = end_tension_rates(f, rate, free, dfree, w);
    let (hf, va) = (f.horizontal, f.vertical_a);
    let vb = va + w * free;
    let low = if va >= 0.0 {
        (ta, dta)
    } else if vb <= 0.0 {
        (tb, dtb)
    } else {
        (hf, rate.x)
    };
    let high = if ta >= tb { (ta, dta) } else { (tb, dtb) };
    (low, high)
}

/// A cable's end-point map at forces `f` and length `l0`, its closure
/// residual on geometry `g` (m), and its free length with that length's
/// derivatives in (H, V_A, l0).
pub(crate) fn map_residual(
    spec: &CableSpec,
    g: &CableGeometry,
    f: EndForces,
    l0: f64,
) -> (Evaluation, Vector2<f64>, (f64, [f64; 3])) {
    let (ev, free, rates) = catenary_map_free(spec, f, l0);
    (ev, Vector2::new(ev.span - g.span, ev.height - g.height), (free, rates))
}
