//! Batches: many independent solves, in parallel with rayon when the
//! `parallel` feature is on. Every row is computed from the same fresh state,
//! so results are bit-identical to the serial ones and independent of the
//! thread count. [`fk_sequence`] is the one serial entry point: it warm-starts
//! each row from the previous solution, as a trajectory needs.

use crate::catenary::{self, Cable, EndForces, Solution, SolverOptions};
use crate::error::Result;
use crate::fk::{fk, Data, FkSolution};
use crate::force::CableModel;
use crate::ik::{ik, IkSolution, KinematicsOptions};
use crate::model::{Manipulator, N_CABLES};
use crate::pose::Pose;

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

/// IK of many poses.
#[must_use]
pub fn ik_batch(
    model: &Manipulator,
    kind: CableModel,
    poses: &[Pose],
    opts: &KinematicsOptions,
) -> Vec<Result<IkSolution>> {
    map_rows(poses.len(), || (), |(), i| ik(model, kind, &poses[i], opts))
}

/// FK of many independent length sets. `guesses` is empty (default start),
/// one pose for all rows, or one per row.
#[must_use]
pub fn fk_batch(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[[f64; N_CABLES]],
    guesses: &[Pose],
    opts: &KinematicsOptions,
) -> Vec<Result<FkSolution>> {
    map_rows(lengths.len(), Data::new, |data, i| {
        data.reset();
        let guess = match guesses.len() {
            0 => None,
            1 => guesses.first(),
            _ => guesses.get(i),
        };
        fk(model, kind, &lengths[i], guess, data, opts)
    })
}

/// FK along an ordered sequence (a trajectory): row k starts from row k-1's
/// solution (row 0 from `guess`, or the default start). A failed row does not
/// stop the sequence; the next row starts from the last good solution.
#[must_use]
pub fn fk_sequence(
    model: &Manipulator,
    kind: CableModel,
    lengths: &[[f64; N_CABLES]],
    guess: Option<&Pose>,
    opts: &KinematicsOptions,
) -> Vec<Result<FkSolution>> {
    let mut data = Data::new();
    let mut last = guess.copied();
    lengths
        .iter()
        .map(|l| {
            let r = fk(model, kind, l, last.as_ref(), &mut data, opts);
            if let Ok(s) = &r {
                last = Some(s.pose);
            }
            r
        })
        .collect()
}
