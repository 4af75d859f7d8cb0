//! Batches: many independent solves, in parallel with rayon when the
//! `parallel` feature is on, each worker with its own [`Data`] and output
//! buffers (nothing is allocated per row). Every row is computed from the
//! same fresh state, so results are bit-identical to the serial ones and
//! independent of the thread count. [`fk_sequence`] is the one serial entry
//! point: it warm-starts each row from the previous solution, as a
//! trajectory needs.
//!
//! Kinematics batches answer in [`Rows`]: one row of values per input row,
//! laid out in named [`Field`]s the rows carry, with the solver's report per
//! row. The layout is written once, here: a caller reads a field by its name
//! and shape, never by an offset of its own.

use nalgebra::Vector6;

use crate::catenary::{self, Cable, EndForces, Solution, SolverOptions};
use crate::data::Data;
use crate::error::{CableError, Result};
use crate::feasibility;
use crate::fk::{fk_into, FkSolution};
use crate::force::CableModel;
use crate::ik::{ik_into, IkSolution};
use crate::model::Manipulator;
use crate::options::KinematicsOptions;
use crate::parameter_jacobian::{parameter_columns, pose_parameter_jacobian};
use crate::pose::Pose;
use crate::stiffness::{net_wrench, stiffness, twist_stiffness};

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Maps `f` over `0..n` with a per-worker state made by `init`, in parallel
/// when the `parallel` feature is on, keeping the order.
fn map_rows<S, T, I, F>(n: usize, init: I, f: F) -> Vec<T>
where
    T: Send,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize) -> T + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        (0..n).into_par_iter().map_init(init, f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut s = init();
        (0..n).map(|i| f(&mut s, i)).collect()
    }
}

/// [`catenary::solve`] over rows of equal-length slices (no warm start).
/// Slices shorter than `span` are an error of the caller and yield an
/// `InvalidInput` row.
#[must_use]
pub fn catenary_solve_batch(
    span: &[f64],
    height: &[f64],
    l0: &[f64],
    ea: &[f64],
    w: &[f64],
    options: &SolverOptions,
) -> Vec<Result<Solution>> {
    let n = span.len();
    map_rows(
        n,
        || (),
        |(), i| {
            let get = |name: &'static str, s: &[f64]| {
                s.get(i).copied().ok_or(crate::CableError::InvalidInput {
                    name,
                    value: s.len() as f64,
                    reason: "shorter than span",
                })
            };
            let cable = Cable {
                ea: get("ea", ea)?,
                w: get("w", w)?,
            };
            catenary::solve(span[i], get("height", height)?, get("l0", l0)?, cable, None, options)
        },
    )
}

/// [`catenary::shape`] over rows.
#[must_use]
pub fn catenary_shape_batch(
    horizontal: &[f64],
    vertical_a: &[f64],
    l0: &[f64],
    ea: &[f64],
    w: &[f64],
) -> Vec<Result<(f64, f64)>> {
    map_rows(
        horizontal.len(),
        || (),
        |(), i| {
            let f = EndForces {
                horizontal: horizontal[i],
                vertical_a: vertical_a.get(i).copied().unwrap_or(f64::NAN),
            };
            let cable = Cable {
                ea: ea.get(i).copied().unwrap_or(f64::NAN),
                w: w.get(i).copied().unwrap_or(f64::NAN),
            };
            catenary::shape(f, l0.get(i).copied().unwrap_or(f64::NAN), cable)
        },
    )
}

/// The ends of cables under given end forces: each one's tensions and
/// tangent angles at both ends (see [`catenary::end_tensions`]) and its
/// stretched length, over rows of equal-length slices (no parallelism: a
/// row is a few flops). A row whose forces have no shape
/// ([`catenary::shape`]'s errors), or whose values leave floating point, is
/// an error.
#[must_use]
pub fn catenary_ends_batch(
    horizontal: &[f64],
    vertical_a: &[f64],
    l0: &[f64],
    ea: &[f64],
    w: &[f64],
) -> Vec<Result<(catenary::EndTensions, f64)>> {
    let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
    (0..horizontal.len())
        .map(|i| {
            let f = EndForces {
                horizontal: horizontal[i],
                vertical_a: at(vertical_a, i),
            };
            let (cable, l) = (
                Cable {
                    ea: at(ea, i),
                    w: at(w, i),
                },
                at(l0, i),
            );
            catenary::shape(f, l, cable)?;
            let t = catenary::end_tensions(f, l, cable);
            let stretched = catenary::stretched_length(f, l, cable);
            if [t.tension_a, t.tension_b, t.angle_a, t.angle_b, stretched]
                .iter()
                .all(|x| x.is_finite())
            {
                Ok((t, stretched))
            } else {
                Err(CableError::InvalidInput {
                    name: "H",
                    value: horizontal[i],
                    reason: "the end tensions or stretched length leave floating point range",
                })
            }
        })
        .collect()
}

/// The solver's report of one row: iterations and the final scaled residual.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Report {
    /// Iterations spent.
    pub iterations: u32,
    /// Final scaled residual (dimensionless).
    pub residual: f64,
}

/// One named block of a batch row: its name and the shape of its values
/// within one row (row-major; empty for a scalar).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub struct Field {
    /// The block's name (the Python result's attribute).
    pub name: &'static str,
    /// Its shape in one row.
    pub shape: Vec<usize>,
}

impl Field {
    fn new(name: &'static str, shape: &[usize]) -> Self {
        Self {
            name,
            shape: shape.to_vec(),
        }
    }
    /// Values per row.
    #[must_use]
    pub fn size(&self) -> usize {
        self.shape.iter().product()
    }
}

/// Per-row results of a batch: the values of its [`Field`]s, one after the
/// other in each row (NaN where the row failed), and each row's report or
/// error.
#[derive(Debug, Clone, PartialEq)]
pub struct Rows {
    fields: Vec<Field>,
    width: usize,
    values: Vec<f64>,
    reports: Vec<Result<Report>>,
}

impl Rows {
    /// The number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.reports.len()
    }
    /// Whether there are no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.reports.is_empty()
    }
    /// Values per row.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }
    /// The named blocks of a row, in order.
    #[must_use]
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }
    /// The values of field `k` of [`Rows::fields`] in every row, row-major
    /// (n x its size).
    ///
    /// # Panics
    /// If there is no field `k`.
    #[must_use]
    pub fn column(&self, k: usize) -> Vec<f64> {
        let offset: usize = self.fields[..k].iter().map(Field::size).sum();
        let size = self.fields[k].size();
        (0..self.len())
            .flat_map(|i| self.row(i)[offset..offset + size].iter().copied())
            .collect()
    }
    /// Row `i`'s values.
    #[must_use]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }
    /// All values, row-major (n x width).
    #[must_use]
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Each row's report, or why it failed.
    pub fn reports(&self) -> &[Result<Report>] {
        &self.reports
    }
}

/// Runs `f` on every row with a per-worker state made by `init`, each row
/// writing the values of `fields` into its slice of the output.
fn run_rows<S, I, F>(n: usize, fields: Vec<Field>, init: I, f: F) -> Rows
where
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize, &mut [f64]) -> Result<Report> + Sync + Send,
{
    let width = fields.iter().map(Field::size).sum();
    let mut values = vec![f64::NAN; n * width];
    let mut reports = vec![Ok(Report::default()); n];
    let run = |s: &mut S, i: usize, row: &mut [f64], report: &mut Result<Report>| {
        *report = f(s, i, row);
        if report.is_err() {
            row.fill(f64::NAN);
        }
    };
    if width > 0 {
        #[cfg(feature = "parallel")]
        values
            .par_chunks_mut(width)
            .zip(reports.par_iter_mut())
            .enumerate()
            .for_each_init(init, |s, (i, (row, report))| run(s, i, row, report));
        #[cfg(not(feature = "parallel"))]
        {
            let mut s = init();
            for (i, (row, report)) in values.chunks_mut(width).zip(reports.iter_mut()).enumerate() {
                run(&mut s, i, row, report);
            }
        }
    }
    Rows {
        fields,
        width,
        values,
        reports,
    }
}

/// Splits a flat (n x m) length array into rows of the model's m cables.
fn length_rows(model: &Manipulator, lengths: &[f64]) -> Result<usize> {
    let m = model.n_cables();
    if !lengths.len().is_multiple_of(m) {
        return Err(CableError::InvalidInput {
            name: "lengths",
            value: lengths.len() as f64,
            reason: "must hold one length per cable for every row",
        });
    }
    Ok(lengths.len() / m)
}

/// Refuses lengths (flat n x m) that do not hold one row per pose.
fn one_row_per_pose(model: &Manipulator, poses: &[Pose], lengths: &[f64]) -> Result<()> {
    let rows = length_rows(model, lengths)?;
    if rows == poses.len() {
        Ok(())
    } else {
        Err(CableError::InvalidInput {
            name: "lengths",
            value: rows as f64,
            reason: "need one row of lengths per pose",
        })
    }
}

/// The fields of an IK row of `m` cables: lengths, H, V_A, span, height,
/// chord and the active limits (-1, 0, +1, as floats), m each; the exit
/// points (m x 3) and the wrap angles (m).
#[must_use]
pub fn ik_fields(m: usize) -> Vec<Field> {
    let mut out: Vec<Field> = ["lengths", "H", "V_A", "span", "height", "chord", "active"]
        .into_iter()
        .map(|name| Field::new(name, &[m]))
        .collect();
    out.push(Field::new("exit_points", &[m, 3]));
    out.push(Field::new("wrap_angles", &[m]));
    out
}

/// The fields of an FK row of `m` cables: the pose (6), H and V_A (m each),
/// the exit points (m x 3) and the wrap angles (m).
#[must_use]
pub fn fk_fields(m: usize) -> Vec<Field> {
    vec![
        Field::new("poses", &[6]),
        Field::new("H", &[m]),
        Field::new("V_A", &[m]),
        Field::new("exit_points", &[m, 3]),
        Field::new("wrap_angles", &[m]),
    ]
}

/// Writes the exit points (3 per cable) and wrap angles into `row`.
fn write_exits(exits: &[nalgebra::Vector3<f64>], wraps: &[f64], row: &mut [f64]) {
    let (points, angles) = row.split_at_mut(3 * exits.len());
    for (p, e) in points.chunks_mut(3).zip(exits) {
        p.copy_from_slice(e.as_slice());
    }
    angles.copy_from_slice(wraps);
}

fn write_ik(s: &IkSolution, row: &mut [f64]) -> Report {
    let m = s.lengths.len();
    let (lengths, rest) = row.split_at_mut(m);
    let (hh, rest) = rest.split_at_mut(m);
    let (va, rest) = rest.split_at_mut(m);
    let (span, rest) = rest.split_at_mut(m);
    let (height, rest) = rest.split_at_mut(m);
    let (chord, rest) = rest.split_at_mut(m);
    let (active, exits) = rest.split_at_mut(m);
    lengths.copy_from_slice(&s.lengths);
    for ((h, v), f) in hh.iter_mut().zip(va.iter_mut()).zip(&s.forces) {
        *h = f.horizontal;
        *v = f.vertical_a;
    }
    span.copy_from_slice(&s.span);
    height.copy_from_slice(&s.height);
    chord.copy_from_slice(&s.chord);
    for (a, s) in active.iter_mut().zip(&s.active) {
        *a = f64::from(*s);
    }
    write_exits(&s.exit_points, &s.wrap_angles, exits);
    Report {
        iterations: s.iterations,
        residual: s.residual,
    }
}

/// IK of many poses: rows of [`ik_fields`].
#[must_use]
pub fn ik_batch(model: &Manipulator, kind: CableModel, poses: &[Pose], opts: &KinematicsOptions) -> Rows {
    let m = model.n_cables();
    run_rows(
        poses.len(),
        ik_fields(m),
        || (Data::new(model), IkSolution::new(model)),
        |(data, out), i, row| {
            data.reset();
            ik_into(model, kind, &poses[i], data, opts, out)?;
            Ok(write_ik(out, row))
        },
    )
}

fn write_fk(s: &FkSolution, row: &mut [f64]) -> Report {
    let m = s.forces.len();
    let (pose, rest) = row.split_at_mut(6);
    let (hh, rest) = rest.split_at_mut(m);
    let (va, exits) = rest.split_at_mut(m);
    pose.copy_from_slice(&s.pose);
    for ((h, v), f) in hh.iter_mut().zip(va.iter_mut()).zip(&s.forces) {
        *h = f.horizontal;
        *v = f.vertical_a;
    }
    write_exits(&s.exit_points, &s.wrap_angles, exits);
    Report {
        iterations: s.iterations,
        residual: s.residual,
    }
}

/// FK of many independent length sets, `lengths` flat (n x m). `guesses`
/// is empty (default start), one pose for all rows, or one per row: rows of
/// [`fk_fields`].
///
/// # Errors
/// [`CableError::InvalidInput`] if `lengths` is not a whole number of rows
/// or `guesses` has neither 0, 1 nor n rows.
pub fn fk_batch(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    guesses: &[Pose],
    opts: &KinematicsOptions,
) -> Result<Rows> {
    let n = length_rows(model, lengths)?;
    check_guesses(guesses.len(), n)?;
    let m = model.n_cables();
    Ok(run_rows(
        n,
        fk_fields(m),
        || (Data::new(model), FkSolution::new(model)),
        |(data, out), i, row| {
            data.reset();
            let guess = match guesses.len() {
                0 => None,
                1 => guesses.first(),
                _ => guesses.get(i),
            };
            fk_into(model, kind, &lengths[i * m..(i + 1) * m], guess, data, opts, out)?;
            Ok(write_fk(out, row))
        },
    ))
}

fn check_guesses(k: usize, n: usize) -> Result<()> {
    if k > 1 && k != n {
        return Err(CableError::InvalidInput {
            name: "guess",
            value: k as f64,
            reason: "need 0, 1 or one guess per row",
        });
    }
    Ok(())
}

/// FK along an ordered sequence (a trajectory), `lengths` flat (n x m):
/// row k starts from row k-1's solution (row 0 from `guess`, or the default
/// start). A failed row does not stop the sequence; the next row starts
/// from the last good solution. Rows of [`fk_fields`].
///
/// # Errors
/// [`CableError::InvalidInput`] if `lengths` is not a whole number of rows.
pub fn fk_sequence(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[f64],
    guess: Option<&Pose>,
    opts: &KinematicsOptions,
) -> Result<Rows> {
    let n = length_rows(model, lengths)?;
    let m = model.n_cables();
    let mut data = Data::new(model);
    let mut out = FkSolution::new(model);
    let mut last = guess.copied();
    let fields = fk_fields(m);
    let width = fields.iter().map(Field::size).sum();
    let mut values = vec![f64::NAN; n * width];
    let mut reports = Vec::with_capacity(n);
    for (i, row) in values.chunks_mut(width).enumerate() {
        let r = fk_into(
            model,
            kind,
            &lengths[i * m..(i + 1) * m],
            last.as_ref(),
            &mut data,
            opts,
            &mut out,
        );
        reports.push(r.map(|()| {
            last = Some(out.pose);
            write_fk(&out, row)
        }));
    }
    Ok(Rows {
        fields,
        width,
        values,
        reports,
    })
}

/// What [`stiffness_batch`] evaluates at each pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Statics {
    /// The stiffness in the pose's coordinates, [`stiffness`].
    Stiffness,
    /// The stiffness along the twist, [`twist_stiffness`].
    TwistStiffness,
    /// The net wrench, [`net_wrench`].
    Wrench,
}

/// Stiffness matrices (field "stiffness", 6 x 6, in the Euler angles or
/// along the twist) or net wrenches (field "wrench", 6), as `what` asks, at
/// poses with lengths flat (n x m).
///
/// # Errors
/// [`CableError::InvalidInput`] if `lengths` does not hold one row per pose.
pub fn stiffness_batch(
    model: &Manipulator,
    kind: CableModel,
    poses: &[Pose],
    lengths: &[f64],
    what: Statics,
    opts: &KinematicsOptions,
) -> Result<Rows> {
    let m = model.n_cables();
    one_row_per_pose(model, poses, lengths)?;
    Ok(run_rows(
        poses.len(),
        vec![if what == Statics::Wrench {
            Field::new("wrench", &[6])
        } else {
            Field::new("stiffness", &[6, 6])
        }],
        || Data::new(model),
        |data, i, row| {
            let (q, l) = (&poses[i], &lengths[i * m..(i + 1) * m]);
            match what {
                Statics::Wrench => row.copy_from_slice(&net_wrench(model, kind, q, l, data, opts)?),
                Statics::Stiffness => row.copy_from_slice(stiffness(model, kind, q, l, data, opts)?.as_flattened()),
                Statics::TwistStiffness => {
                    row.copy_from_slice(twist_stiffness(model, kind, q, l, data, opts)?.as_flattened());
                }
            }
            Ok(Report::default())
        },
    ))
}

/// The parameter Jacobians of equilibrium poses (see [`crate::parameter_jacobian`]):
/// rows of one field "matrix", 6 x (1 + 9 m), at poses with lengths flat
/// (n x m).
///
/// # Errors
/// [`CableError::InvalidInput`] if `lengths` does not hold one row per pose.
pub fn parameter_jacobian_batch(
    model: &Manipulator,
    kind: CableModel,
    poses: &[Pose],
    lengths: &[f64],
    opts: &KinematicsOptions,
) -> Result<Rows> {
    let m = model.n_cables();
    one_row_per_pose(model, poses, lengths)?;
    Ok(run_rows(
        poses.len(),
        vec![Field::new("matrix", &[6, parameter_columns(m)])],
        || Data::new(model),
        |data, i, row| {
            pose_parameter_jacobian(model, kind, &poses[i], &lengths[i * m..(i + 1) * m], data, opts, row)?;
            Ok(Report::default())
        },
    ))
}

/// The wrench-feasibility margins (N) of many poses under a set of
/// external wrenches (see [`feasibility::loads`]; none: the weight alone),
/// each of which the platform must hold: rows of "margin" (the smallest
/// margin over the wrenches) and "worst" (the index of the wrench that sets
/// it).
///
/// # Errors
/// [`crate::CableError::InvalidInput`] for a non-finite wrench.
pub fn wrench_margin_batch(
    model: &Manipulator,
    kind: CableModel,
    poses: &[Pose],
    wrenches: &[Vector6<f64>],
    opts: &KinematicsOptions,
) -> Result<Rows> {
    opts.validate()?;
    let loads = feasibility::loads(model, wrenches)?;
    Ok(run_rows(
        poses.len(),
        vec![Field::new("margin", &[]), Field::new("worst", &[])],
        || (Data::new(model), IkSolution::new(model)),
        |(data, out), i, row| {
            let (margin, worst) = feasibility::worst_margin(&loads, kind, &poses[i], data, opts, out)?;
            row[0] = margin;
            row[1] = worst as f64;
            Ok(Report::default())
        },
    ))
}
