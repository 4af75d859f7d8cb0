//! A certificate that no distribution holds a pose with every cable taut,
//! behind every -inf margin of a redundant robot's catenary.
//!
//! Cable i, solved onto its two end points, reaches the platform with the
//! wrenches a_i(theta) of one curve, theta its lowest tension from its
//! floor up. No taut equilibrium sum_i a_i(theta_i) = f exists where some
//! direction y separates f from every sum of the curves' points:
//!
//! ```text
//! sum_i sup_{theta >= floor_i} y . a_i(theta)  <  y . f.
//! ```
//!
//! A step program that is infeasible says so of its linearisation only; a
//! cable that sags far bends its curve away from its tangent, and
//! equilibria then exist that the tangents miss. So the direction comes
//! from a linear program over sampled points of every curve (theta from the
//! floor up by a factor of [`RATIO`], to [`REACH`] times the load), in
//! `max y . f - sum_i sigma_i  s.t.  y . a_ik <= sigma_i,  y . u_i <= 0,
//! |y_j| <= 1` with u_i each curve's direction at its top sample (no
//! sup at infinity); each cable's sup is then refined between the samples
//! about its largest (golden-section search in log theta), and the
//! separation must hold by [`SEPARATION`] of the load.

use nalgebra::{Vector2, Vector6};

use crate::catenary::EndForces;
use crate::data::{IkScratch, LpData};
use crate::lp::{maximise_free, LpOutcome, Proof};
use crate::model::{CableSpec, Manipulator};
use crate::options::KinematicsOptions;

use super::curve::{onto_tension, OnCurve};

/// The factor between a curve's samples in its lowest tension.
const RATIO: f64 = 1.25;

/// The top sample's tension over the load (the required wrench's norm plus
/// the largest tension limit).
const REACH: f64 = 100.0;

/// The share of the load (times |y|) by which the separation must hold.
const SEPARATION: f64 = 1e-6;

/// Golden-section steps between a curve's samples.
const REFINE: usize = 40;

/// Which part of each cable's curve [`no_taut_equilibrium`] covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Range {
    /// From the cable's floor up, without end (a taut distribution).
    Taut,
    /// From its t_min to where its highest tension passes t_max (an
    /// admissible one; the floors are the t_min).
    Limits,
}

/// Whether a direction separates `wrench` (the required wrench, N and N m)
/// from every sum of the cables' curves over `range`, from their `floors`
/// (N), at the pose of `s` (its geometry and end-point maps; its states
/// warm-start the curves). The step programs' storage in `lp` is
/// overwritten.
pub(crate) fn no_taut_equilibrium(
    model: &Manipulator,
    s: &IkScratch,
    lp: &mut LpData,
    floors: &[f64],
    wrench: &Vector6<f64>,
    opts: &KinematicsOptions,
    range: Range,
) -> bool {
    let cables = model.cables();
    let m = cables.len();
    let largest = cables
        .iter()
        .map(|c| c.tension_max)
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max);
    let load = wrench.norm() + largest;
    let top = REACH * load;
    // Each cable's sampled wrenches, lowest tension first.
    let mut samples: Vec<Vec<(f64, Vector6<f64>)>> = Vec::with_capacity(m);
    for i in 0..m {
        let stop = (range == Range::Limits).then_some(cables[i].tension_max);
        let Some(curve) = sample(&cables[i], s, i, floors[i], top, stop, opts) else {
            return false;
        };
        // The admissible range from its very start.
        if range == Range::Limits && curve.first().is_none_or(|c| c.0 > floors[i]) {
            return false;
        }
        samples.push(curve);
    }
    // The program in (y, sigma): n = 6 + m unknowns.
    let n = 6 + m;
    lp.g.clear();
    lp.h.clear();
    let mut row = vec![0.0; n];
    for (i, curve) in samples.iter().enumerate() {
        for (_, a) in curve {
            row.fill(0.0);
            row[..6].copy_from_slice(a.as_slice());
            row[6 + i] = -1.0;
            lp.g.extend_from_slice(&row);
            lp.h.push(0.0);
        }
        // Both ends' directions: y . a_i must not grow beyond the top
        // sample, nor below the lowest.
        let (Some(&[(_, below), (_, at)]), Some(&[(_, bottom), (_, above)])) =
            (curve.last_chunk::<2>(), curve.first_chunk::<2>())
        else {
            return false;
        };
        if range == Range::Limits {
            continue;
        }
        for direction in [at - below, bottom - above] {
            row.fill(0.0);
            row[..6].copy_from_slice(direction.as_slice());
            lp.g.extend_from_slice(&row);
            lp.h.push(0.0);
        }
    }
    for j in 0..6 {
        for sign in [1.0, -1.0] {
            row.fill(0.0);
            row[j] = sign;
            lp.g.extend_from_slice(&row);
            lp.h.push(1.0);
        }
    }
    lp.c.clear();
    lp.c.extend_from_slice(wrench.as_slice());
    lp.c.resize(n, -1.0);
    let p = lp.h.len();
    if !matches!(
        maximise_free(&lp.g, &lp.h, &lp.c, p, n, &mut lp.scratch, false, Proof::Certified),
        LpOutcome::Optimal(v) if v > 0.0
    ) {
        return false;
    }
    let y = Vector6::from_column_slice(&lp.scratch.x[..6]);
    // Each cable's sup of y . a_i between its samples, and the top's slope.
    let mut reach = 0.0;
    for (i, curve) in samples.iter().enumerate() {
        let values: Vec<f64> = curve.iter().map(|(_, a)| y.dot(a)).collect();
        let k = (0..values.len()).fold(0, |b, k| if values[k] > values[b] { k } else { b });
        // Still rising at the top sample, or at the lowest where that is
        // above the floor: no bound from the samples.
        if range == Range::Taut && (k + 1 == values.len() || (k == 0 && curve[0].0 > floors[i])) {
            return false;
        }
        let low = curve[k.saturating_sub(1)].0;
        let high = curve[(k + 1).min(curve.len() - 1)].0;
        let Some(sup) = refine(&cables[i], s, i, curve[k], (low, high), &y, opts) else {
            return false;
        };
        reach += sup.max(values[k]);
    }
    y.dot(wrench) - reach > SEPARATION * load * y.norm()
}

/// Cable `i`'s wrenches on the platform at lowest tensions from `floor` to
/// `top` (or the first whose highest tension passes `stop`), [`RATIO`]
/// apart, in that order: from its state in `s` (at its lowest tension
/// there) up, then down, each from its neighbour (a step that does not
/// solve is split, down to a sixteenth); `None` where one does not solve.
#[allow(clippy::too_many_arguments)]
fn sample(
    spec: &CableSpec,
    s: &IkScratch,
    i: usize,
    floor: f64,
    top: f64,
    stop: Option<f64>,
    opts: &KinematicsOptions,
) -> Option<Vec<(f64, Vector6<f64>)>> {
    let middle = s.signed[i].clamp(floor, stop.unwrap_or(top).max(floor));
    let first = point(spec, s, i, (s.state.forces[i], s.state.lengths[i]), middle, opts)?;
    let mut up = vec![(middle, wrench_of(s, i, &first))];
    let mut down = Vec::new();
    for (towards, factor, list) in [(top, RATIO, &mut up), (floor, 1.0 / RATIO, &mut down)] {
        let (mut theta, mut warm) = (middle, (first.forces, first.length));
        while theta != towards {
            let next = if factor > 1.0 {
                (theta * factor).min(towards)
            } else {
                (theta * factor).max(towards)
            };
            let mut on = None;
            for split in [1, 2, 4, 8, 16] {
                on = walk(spec, s, i, warm, theta, next, split, opts);
                if on.is_some() {
                    break;
                }
            }
            // Deep loops far below the cable's weight over its chord may
            // not solve: the samples then end above the floor.
            let Some(on) = on else {
                if factor > 1.0 {
                    return None;
                }
                break;
            };
            warm = (on.forces, on.length);
            theta = next;
            list.push((theta, wrench_of(s, i, &on)));
            if factor > 1.0 && stop.is_some_and(|t| on.high > t) {
                break;
            }
        }
    }
    down.reverse();
    down.extend(up);
    Some(down)
}

/// Cable `i` from `warm` (on its curve at lowest tension `from`) to lowest
/// tension `to` in `split` geometric steps.
#[allow(clippy::too_many_arguments)]
fn walk(
    spec: &CableSpec,
    s: &IkScratch,
    i: usize,
    mut warm: (EndForces, f64),
    from: f64,
    to: f64,
    split: u8,
    opts: &KinematicsOptions,
) -> Option<OnCurve> {
    let step = (to / from).powf(1.0 / f64::from(split));
    let mut on = None;
    for k in 1..=split {
        let theta = if k == split { to } else { from * step.powi(i32::from(k)) };
        let next = onto_tension(spec, &s.geometry[i], warm, theta, opts.length_tolerance)?;
        warm = (next.forces, next.length);
        on = Some(next);
    }
    on
}

/// The largest y . a_i(theta) over [low, high] by golden-section search in
/// log theta from `start` (a sample's tension and wrench).
fn refine(
    spec: &CableSpec,
    s: &IkScratch,
    i: usize,
    start: (f64, Vector6<f64>),
    (low, high): (f64, f64),
    y: &Vector6<f64>,
    opts: &KinematicsOptions,
) -> Option<f64> {
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (low.ln(), high.ln());
    let warm = point(spec, s, i, (s.state.forces[i], s.state.lengths[i]), start.0, opts)?;
    let mut warm = (warm.forces, warm.length);
    let value = |x: f64, warm: &mut (EndForces, f64)| -> Option<f64> {
        let on = point(spec, s, i, *warm, x.exp(), opts)?;
        *warm = (on.forces, on.length);
        Some(y.dot(&wrench_of(s, i, &on)))
    };
    let mut best = y.dot(&start.1);
    let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
    let (mut fc, mut fd) = (value(c, &mut warm)?, value(d, &mut warm)?);
    for _ in 0..REFINE {
        best = best.max(fc).max(fd);
        if fc > fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - golden * (b - a);
            fc = value(c, &mut warm)?;
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + golden * (b - a);
            fd = value(d, &mut warm)?;
        }
    }
    Some(best.max(fc).max(fd))
}

/// Cable `i` on its curve at lowest tension `theta`, from `warm` or else
/// from its straight state at that tension.
fn point(
    spec: &CableSpec,
    s: &IkScratch,
    i: usize,
    warm: (EndForces, f64),
    theta: f64,
    opts: &KinematicsOptions,
) -> Option<OnCurve> {
    let g = &s.geometry[i];
    let tol = opts.length_tolerance;
    onto_tension(spec, g, warm, theta, tol).or_else(|| {
        let t = theta.max(spec.cable.w * g.chord);
        let straight = EndForces {
            horizontal: t * (g.span / g.chord),
            vertical_a: t * (g.height / g.chord),
        };
        let length = crate::line::line_unstrained_length(g.chord + g.wrap_length, t, spec.cable.ea);
        onto_tension(spec, g, (straight, length), theta, tol)
    })
}

/// The wrench (N, N m) cable `i` in state `on` exerts on the platform.
fn wrench_of(s: &IkScratch, i: usize, on: &OnCurve) -> Vector6<f64> {
    s.maps[i] * Vector2::new(on.forces.horizontal, on.forces.vertical_a)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic, clippy::cast_precision_loss)]
mod tests {
    use super::*;
    use crate::data::Data;
    use crate::pose::Pose;
    use crate::statics::required_wrench;

    use super::super::tension::{start, Start};

    /// Eight of FAST's cables from a 20 m circle at 18 m to a 0.5 m
    /// platform circle turned by +-0.3 rad, 213 kg, limits 300-1400 N,
    /// the ground at 0 (the tests' `heavy_ring(8, 0.3, 0.0, 213.0)`).
    fn ring8() -> Manipulator {
        let cable = Manipulator::fast().cables()[0].cable;
        let cables = (0..8)
            .map(|i| {
                let theta = std::f64::consts::TAU * f64::from(i) / 8.0;
                let a = theta + if i % 2 == 1 { 0.3 } else { -0.3 };
                CableSpec::new(
                    [20.0 * theta.cos(), 20.0 * theta.sin(), 18.0],
                    [0.5 * a.cos(), 0.5 * a.sin(), 0.0],
                    cable,
                )
                .with_limits(300.0, 1400.0)
            })
            .collect();
        Manipulator::new(cables, 213.0, 9.81, [0.0, 0.0, 9.0, 0.0, 0.0, 0.0])
            .unwrap()
            .with_ground(0.0)
            .unwrap()
    }

    fn certified(model: &Manipulator, q: &Pose) -> bool {
        let mut data = Data::new(model);
        let opts = KinematicsOptions::default();
        let Start::Floors(floors) = start(model, q, &mut data, &opts, false).unwrap() else {
            panic!("no start")
        };
        let wrench = required_wrench(model);
        no_taut_equilibrium(model, &data.ik, &mut data.lp, &floors, &wrench, &opts, Range::Taut)
    }

    /// Above its anchors every cable pulls the platform down: the upward
    /// direction separates its weight from every sum of the curves.
    #[test]
    fn a_platform_above_its_anchors_has_no_taut_equilibrium() {
        assert!(certified(&ring8(), &[0.5, -0.3, 19.0, 0.02, 0.0, -0.01]));
    }

    /// A pose whose step program found no step above the floors (its
    /// linearisation has none), where SciPy's SLSQP finds a taut
    /// distribution of margin -272.3 N and FK on its lengths returns to the
    /// pose: no direction may separate it.
    #[test]
    fn no_certificate_where_a_taut_equilibrium_exists() {
        let q = [
            1.837_454_953_033_553_5,
            -2.271_339_030_114_447,
            7.955_503_107_507_224,
            0.022_279_195_540_504_018,
            0.040_954_808_802_646_736,
            0.047_443_369_579_794_1,
        ];
        assert!(!certified(&ring8(), &q));
    }
}
