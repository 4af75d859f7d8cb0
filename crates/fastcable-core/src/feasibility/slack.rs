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
//! separation must hold by [`SEPARATION`] of the load (the deepest branch
//! and bound's by [`SEPARATION_LAST`], or more where the cables' forces
//! are known less well).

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

/// The same for [`Depth::Last`], whose pieces shrink until the sum of
/// their curves is all but a point, and at least [`FORCE_ERRORS`] times
/// the most by which the cables' length tolerance lets their summed forces
/// err (sum_i EA_i times the tolerance: 6.4e-5 N on eight cables of FAST's
/// rope, EA 8 MN, against 1e-7 of a load of 3.5 kN).
const SEPARATION_LAST: f64 = 1e-7;

/// See [`SEPARATION_LAST`].
const FORCE_ERRORS: f64 = 5.0;

/// The least gap (N, times |y|) by which a separation over `range` must
/// hold, for a `load` (N).
fn least_gap(cables: &[CableSpec], load: f64, opts: &KinematicsOptions, range: Range) -> f64 {
    if range == Range::Suspended(Depth::Last) {
        let errors: f64 = cables.iter().map(|c| c.cable.ea * opts.length_tolerance).sum();
        (SEPARATION_LAST * load).max(FORCE_ERRORS * errors)
    } else {
        SEPARATION * load
    }
}

/// Golden-section steps between a curve's samples.
const REFINE: usize = 40;

/// The most pieces [`Depth::First`]'s branch and bound tries (most poses
/// it certifies need fewer than 30).
const NODES: usize = 64;

/// The most pieces [`Depth::Last`]'s tries: a few rows in 10^4 of wide
/// sweeps, close to the boundary of the poses that can be held, need
/// hundreds.
const NODES_LAST: usize = 4096;

/// The most open pieces [`Depth::Last`] keeps, for the restarts.
const OPEN_LAST: usize = 4;

/// How far [`Range::Suspended`]'s branch and bound goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Depth {
    /// At most [`NODES`] pieces, split at their samples; it stops at the
    /// first piece it can neither separate nor split.
    First,
    /// At most [`NODES_LAST`] pieces; a piece of single intervals gains the
    /// middle state of its widest, so it splits on to 10^-9 of a tension.
    Last,
}

/// A cable's sampled curve: its lowest tensions (N) and the wrenches (N,
/// N m) it exerts on the platform there, lowest first.
type Curve = Vec<(f64, Vector6<f64>)>;

/// Which part of each cable's curve [`no_taut_equilibrium`] covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Range {
    /// From the cable's floor up, without end (a taut distribution).
    Taut,
    /// From its t_min to where its highest tension passes t_max (an
    /// admissible one; the floors are the t_min).
    Limits,
    /// From the cable's floor to where its vertical pull alone would carry
    /// more than the load leaves it: a taut distribution of a robot whose
    /// every cable rises to its anchor (see [`cap_by_vertical_balance`]).
    Suspended(Depth),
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
    lp.open.clear();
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
    let mut samples: Vec<Curve> = Vec::with_capacity(m);
    for i in 0..m {
        let stop = (range == Range::Limits).then_some(cables[i].tension_max);
        let Some(curve) = sample(&cables[i], s, i, floors[i], top, stop, opts) else {
            return false;
        };
        // The admissible range from its very start.
        if range != Range::Taut && curve.first().is_none_or(|c| c.0 > floors[i]) {
            return false;
        }
        samples.push(curve);
    }
    if let Range::Suspended(depth) = range {
        return branch_and_bound(cables, s, lp, samples, wrench, load, opts, depth);
    }
    separates(cables, s, lp, &samples, floors, wrench, load, opts, range)
}

/// Whether a direction separates `wrench` from every sum of the cables'
/// sampled curves `samples` (over `range`, from `floors`), with each
/// cable's sup refined between its samples.
#[allow(clippy::too_many_arguments)]
fn separates(
    cables: &[CableSpec],
    s: &IkScratch,
    lp: &mut LpData,
    samples: &[Curve],
    floors: &[f64],
    wrench: &Vector6<f64>,
    load: f64,
    opts: &KinematicsOptions,
    range: Range,
) -> bool {
    let m = samples.len();
    // The program in (y, sigma): n = 6 + m unknowns.
    let n = 6 + m;
    lp.g.clear();
    lp.h.clear();
    let mut row = vec![0.0; n];
    for (i, curve) in samples.iter().enumerate() {
        if curve.is_empty() {
            return false;
        }
        for (_, a) in curve {
            row.fill(0.0);
            row[..6].copy_from_slice(a.as_slice());
            row[6 + i] = -1.0;
            lp.g.extend_from_slice(&row);
            lp.h.push(0.0);
        }
        if range != Range::Taut {
            continue;
        }
        // Both ends' directions: y . a_i must not grow beyond the top
        // sample, nor below the lowest.
        let (Some(&[(_, below), (_, at)]), Some(&[(_, bottom), (_, above)])) =
            (curve.last_chunk::<2>(), curve.first_chunk::<2>())
        else {
            return false;
        };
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
    y.dot(wrench) - reach > least_gap(cables, load, opts, range) * y.norm()
}

/// [`Range::Suspended`]: the curves cut by the vertical balance, and where
/// no direction separates the load from their sums, split in two at the
/// middle sample of the longest (the upper half raises that cable's floor,
/// and with it cuts the others further), as far as `depth` goes. True where
/// every piece is certified; else the pieces left open are in `lp.open`
/// (where it stopped, and with [`Depth::Last`] the next few it had still to
/// try).
#[allow(clippy::too_many_arguments)]
fn branch_and_bound(
    cables: &[CableSpec],
    s: &IkScratch,
    lp: &mut LpData,
    samples: Vec<Curve>,
    wrench: &Vector6<f64>,
    load: f64,
    opts: &KinematicsOptions,
    depth: Depth,
) -> bool {
    // The samples end at REACH times the load: each must pass its cap there,
    // or its curve is not bounded by the balance.
    let least: f64 = samples.iter().map(|c| c.first().map_or(f64::NAN, |p| p.1[2])).sum();
    if samples
        .iter()
        .any(|c| !c.last().is_some_and(|p| p.1[2] > wrench[2] - (least - c[0].1[2])))
    {
        return false;
    }
    // A piece's middle: each cable's lowest tension halfway (in its
    // logarithm) along its piece.
    let middle_of =
        |piece: &[Curve]| -> Vec<f64> { piece.iter().map(|c| (c[0].0 * c[c.len() - 1].0).sqrt()).collect() };
    let nodes = match depth {
        Depth::First => NODES,
        Depth::Last => NODES_LAST,
    };
    let gap = least_gap(cables, load, opts, Range::Suspended(depth));
    let mut pieces = vec![samples];
    let mut tried = 0;
    let open = |lp: &mut LpData, piece: &[Curve], rest: &[Vec<Curve>]| {
        lp.open.push(middle_of(piece));
        if depth == Depth::Last {
            lp.open
                .extend(rest.iter().rev().take(OPEN_LAST - 1).map(|p| middle_of(p)));
        }
    };
    while let Some(mut piece) = pieces.pop() {
        tried += 1;
        if tried > nodes {
            open(lp, &piece, &pieces);
            return false;
        }
        match cap_by_vertical_balance(cables, s, &mut piece, wrench[2], gap, opts) {
            Some(true) => {}
            // No equilibrium in this piece at all.
            Some(false) => continue,
            None => return false,
        }
        let floors: Vec<f64> = piece.iter().map(|c| c[0].0).collect();
        if separates(
            cables,
            s,
            lp,
            &piece,
            &floors,
            wrench,
            load,
            opts,
            Range::Suspended(depth),
        ) {
            continue;
        }
        let i = (0..piece.len()).fold(0, |b, i| if piece[i].len() > piece[b].len() { i } else { b });
        if piece[i].len() < 3 {
            if depth == Depth::First {
                open(lp, &piece, &pieces);
                return false;
            }
            // Every curve down to one interval: the widest (in its
            // tension's ratio) gains its middle state.
            let ratio = |c: &Curve| c[c.len() - 1].0 / c[0].0;
            let i = (0..piece.len()).fold(0, |b, i| if ratio(&piece[i]) > ratio(&piece[b]) { i } else { b });
            let (low, high) = (piece[i][0], piece[i][piece[i].len() - 1]);
            let mid = (low.0 * high.0).sqrt();
            let on = if high.0 > (1.0 + 1e-9) * low.0 {
                point(&cables[i], s, i, (s.state.forces[i], s.state.lengths[i]), mid, opts)
            } else {
                None
            };
            let Some(on) = on else {
                open(lp, &piece, &pieces);
                return false;
            };
            piece[i] = vec![low, (mid, wrench_of(s, i, &on)), high];
        }
        let middle = piece[i].len() / 2;
        let mut lower = piece.clone();
        lower[i].truncate(middle + 1);
        piece[i].drain(..middle);
        pieces.push(lower);
        pieces.push(piece);
    }
    true
}

/// Cuts each cable's sampled curve (from its floor up) where its vertical
/// pull alone would carry more than the load leaves it.
///
/// Where every cable rises to its anchor, its pull V_i on the platform
/// grows with its tension, and in any equilibrium the pulls sum to the
/// load's vertical component f_z; so V_i <= f_z - sum_{j != i} V_j(floor_j),
/// which bounds cable i's tension. Each curve ends at the first state past
/// that cap (bisected to 1e-9 of its tension), so the cut curves cover
/// every equilibrium. `Some(false)` where the floors' pulls alone pass
/// f_z (by `margin`, N): no equilibrium at all; `None` where a cable does
/// not rise, a sampled pull does not grow or a state does not solve. A
/// curve that ends below its cap is left as it is.
fn cap_by_vertical_balance(
    cables: &[CableSpec],
    s: &IkScratch,
    samples: &mut [Curve],
    f_z: f64,
    margin: f64,
    opts: &KinematicsOptions,
) -> Option<bool> {
    if s.geometry.iter().any(|g| g.height <= 0.0) || samples.iter().any(|c| c.windows(2).any(|w| w[1].1[2] < w[0].1[2]))
    {
        return None;
    }
    let least: f64 = samples.iter().map(|c| c.first().map_or(f64::NAN, |p| p.1[2])).sum();
    if !least.is_finite() {
        return None;
    }
    if least - f_z > margin {
        return Some(false);
    }
    for (i, curve) in samples.iter_mut().enumerate() {
        let cap = f_z - (least - curve[0].1[2]);
        let Some(k) = curve.iter().position(|p| p.1[2] > cap) else {
            // Already cut below the cap (a piece of a cut curve).
            continue;
        };
        if k == 0 {
            // Only the floor's state, at the cap to within `margin`.
            curve.truncate(1);
            continue;
        }
        let (mut low, mut high) = (curve[k - 1], curve[k]);
        let mut warm = point(&cables[i], s, i, (s.state.forces[i], s.state.lengths[i]), low.0, opts)?;
        while high.0 - low.0 > 1e-9 * high.0 {
            let mid = (low.0 * high.0).sqrt();
            let on = point(&cables[i], s, i, (warm.forces, warm.length), mid, opts)?;
            let a = wrench_of(s, i, &on);
            if a[2] > cap {
                high = (mid, a);
            } else {
                low = (mid, a);
                warm = on;
            }
        }
        curve.truncate(k);
        curve.push(high);
    }
    Some(true)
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
) -> Option<Curve> {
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

    /// `m` of FAST's cables from a 20 m circle at 18 m to a 0.5 m platform
    /// circle turned by -+`offset` (rad) and raised by -+`dz` (m) in turn,
    /// a platform of `mass` (kg), limits 300-1400 N, the ground at 0 (the
    /// tests' `heavy_ring(m, offset, dz, mass)`).
    fn ring(m: u32, offset: f64, dz: f64, mass: f64) -> Manipulator {
        let cable = Manipulator::fast().cables()[0].cable;
        let cables = (0..m)
            .map(|i| {
                let theta = std::f64::consts::TAU * f64::from(i) / f64::from(m);
                let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
                let a = theta + sign * offset;
                CableSpec::new(
                    [20.0 * theta.cos(), 20.0 * theta.sin(), 18.0],
                    [0.5 * a.cos(), 0.5 * a.sin(), sign * dz],
                    cable,
                )
                .with_limits(300.0, 1400.0)
            })
            .collect();
        Manipulator::new(cables, mass, 9.81, [0.0, 0.0, 9.0, 0.0, 0.0, 0.0])
            .unwrap()
            .with_ground(0.0)
            .unwrap()
    }

    fn ring8() -> Manipulator {
        ring(8, 0.3, 0.0, 213.0)
    }

    fn ring12() -> Manipulator {
        ring(12, 0.15, 0.1, 320.0)
    }

    /// Whether `range` certifies pose `q`, from the floors that clear the
    /// ground where `ground`.
    fn certified_over(model: &Manipulator, q: &Pose, ground: bool, range: Range) -> bool {
        certificate(model, q, ground, range).0
    }

    /// [`certified_over`], with the pieces left open.
    fn certificate(model: &Manipulator, q: &Pose, ground: bool, range: Range) -> (bool, Vec<Vec<f64>>) {
        let mut data = Data::new(model);
        let opts = KinematicsOptions::default();
        let Start::Floors(floors) = start(model, q, &mut data, &opts, ground, None).unwrap() else {
            panic!("no start")
        };
        let wrench = required_wrench(model);
        let holds = no_taut_equilibrium(model, &data.ik, &mut data.lp, &floors, &wrench, &opts, range);
        (holds, data.lp.open)
    }

    fn certified(model: &Manipulator, q: &Pose) -> bool {
        certified_over(model, q, false, Range::Taut)
    }

    /// Low in a corner of `ring-12`, every cable clear of the ground pulls
    /// up more than the platform weighs, but the line model holds the pose
    /// (its chords' cone holds the load, so no direction bounds the
    /// unlimited curves): the vertical balance bounds each cable's tension,
    /// and the bounded curves, split 21 times, are separated from the load.
    /// SciPy finds no such equilibrium from 30 starts
    /// (`tests/test_feasibility.py`).
    #[test]
    fn a_suspended_platform_too_light_for_its_cables_has_no_equilibrium() {
        let q = [
            -2.546_293_7,
            -2.106_729_83,
            6.378_695_49,
            0.046_782_99,
            -0.009_914_67,
            -0.047_205_09,
        ];
        let robot = ring12();
        assert!(!certified_over(&robot, &q, true, Range::Taut));
        assert!(certified_over(&robot, &q, true, Range::Suspended(Depth::First)));
    }

    /// Low at the edge of `ring-8`, where the line model holds the pose
    /// with a cable at 46 N, the vertical balance certifies that no
    /// distribution clears the ground (the same robot without its ground
    /// has one, of margin -273 N).
    #[test]
    fn a_low_corner_of_ring_8_has_no_equilibrium_clear_of_the_ground() {
        let q = [
            2.427_118_18,
            1.766_910_02,
            6.469_674_63,
            -0.007_686_11,
            0.041_093_60,
            0.028_815_72,
        ];
        assert!(certified_over(&ring8(), &q, true, Range::Suspended(Depth::First)));
        assert!(!certified_over(&ring8(), &q, false, Range::Suspended(Depth::First)));
    }

    /// Close to the edge of `ring-8`, where the best distribution clear of
    /// the ground misses the platform's balance by 5.7e-4 and 1.2e-3 N m
    /// (the penalty SLP's stationary point from every start; SciPy finds
    /// none from 40): the first branch and bound cannot resolve a gap that
    /// small, the deepest one certifies it.
    #[test]
    fn the_deepest_branch_and_bound_resolves_a_gap_of_a_millinewton_metre() {
        for q in [
            [
                -2.577_216_90,
                -2.718_671_54,
                7.341_054_50,
                0.046_855_55,
                -0.010_192_44,
                0.049_488_05,
            ],
            [
                2.500_222_99,
                2.004_837_35,
                7.446_463_75,
                0.021_231_10,
                0.024_264_04,
                -0.048_104_08,
            ],
        ] {
            assert!(!certified_over(&ring8(), &q, true, Range::Suspended(Depth::First)));
            assert!(certified_over(&ring8(), &q, true, Range::Suspended(Depth::Last)));
        }
    }

    /// Where an equilibrium clear of the ground exists (SciPy's,
    /// `tests/test_feasibility.py`), no piece holding it is separated: the
    /// branch and bound leaves the one it stopped at open, for the restarts.
    #[test]
    fn the_piece_no_direction_separates_is_left_open() {
        let q = [
            -1.548_274_43,
            2.598_223_09,
            9.729_687_43,
            -0.044_677_40,
            -0.003_221_78,
            0.009_091_23,
        ];
        let (holds, open) = certificate(&ring8(), &q, true, Range::Suspended(Depth::First));
        assert!(!holds);
        assert_eq!(open.len(), 1);
    }

    /// Where a taut distribution clear of the ground exists (SciPy's,
    /// `tests/test_feasibility.py`), no piece of the bounded curves is
    /// separated from the load.
    #[test]
    fn no_bounded_certificate_where_an_equilibrium_exists() {
        let q = [
            -2.408_720_26,
            -2.256_427_31,
            7.178_768_92,
            0.029_017_07,
            -0.043_855_04,
            -0.033_465_12,
        ];
        assert!(!certified_over(&ring12(), &q, true, Range::Suspended(Depth::First)));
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
