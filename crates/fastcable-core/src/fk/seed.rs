//! FK's starting pose when the caller gives none: the line model's inverse
//! map IK_line(q) = lengths solved from the model's home pose.

use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Dyn, Matrix6, OMatrix, OVector, Vector6, U1, U3, U6};

use crate::data::{Data, IkScratch};
use crate::geometry::line_geometry_into;
use crate::linalg::{backtrack, solve6};
use crate::line::line_unstrained_length;
use crate::model::{Manipulator, MIN_CABLES};
use crate::options::KinematicsOptions;
use crate::pose::Pose;
use crate::statics::signed_line_tensions;

/// The rows of the seed's maps: `U6` for six cables (square, solved by LU),
/// `Dyn` for more (least squares).
trait Rows: Dim
where
    DefaultAllocator: Allocator<Self, U6> + Allocator<Self> + Allocator<U3, Self>,
{
    /// The Gauss-Newton step -J^+ f.
    fn step(jac: &OMatrix<f64, Self, U6>, f: &OVector<f64, Self>) -> Option<Vector6<f64>>;
}

impl Rows for U6 {
    fn step(jac: &Matrix6<f64>, f: &Vector6<f64>) -> Option<Vector6<f64>> {
        solve6(jac, &(-f), "IK Jacobian").ok()
    }
}

impl Rows for Dyn {
    fn step(jac: &OMatrix<f64, Dyn, U6>, f: &DVector<f64>) -> Option<Vector6<f64>> {
        solve6(&(jac.transpose() * jac), &(-(jac.transpose() * f)), "IK Jacobian").ok()
    }
}

/// IK_line(q) - lengths with signed tensions (smooth through slackness; the
/// least-norm ones for more than six cables), or `None` where the line IK
/// is undefined. Uses IK's buffers as scratch.
fn line_length_error<R: Rows>(
    model: &Manipulator,
    lengths: &[f64],
    q: &Pose,
    s: &mut IkScratch,
) -> Option<OVector<f64, R>>
where
    DefaultAllocator: Allocator<R, U6> + Allocator<R> + Allocator<U3, R>,
{
    line_geometry_into(model, q, &mut s.geometry).ok()?;
    signed_line_tensions(model, &s.geometry, &mut s.signed).ok()?;
    let cables = model.cables();
    Some(OVector::<f64, R>::from_fn_generic(
        R::from_usize(lengths.len()),
        U1,
        |i, _| {
            line_unstrained_length(
                s.geometry[i].chord + s.geometry[i].wrap_length,
                s.signed[i],
                cables[i].cable.ea,
            ) - lengths[i]
        },
    ))
}

/// d IK_line / d q at the home pose by forward differences (zero where the
/// line IK is undefined there); cached in `data` (it depends on the model only).
fn home_jacobian(model: &Manipulator, data: &mut Data) -> OMatrix<f64, Dyn, U6> {
    if let Some(j) = &data.home_jacobian {
        return j.clone();
    }
    let zero = vec![0.0; model.n_cables()];
    let q = *model.home();
    let mut jac = OMatrix::<f64, Dyn, U6>::zeros(model.n_cables());
    if let Some(f) = line_length_error::<Dyn>(model, &zero, &q, &mut data.ik) {
        for k in 0..6 {
            let h = 1e-7 * (1.0 + q[k].abs());
            let mut qk = q;
            qk[k] += h;
            if let Some(fk) = line_length_error::<Dyn>(model, &zero, &qk, &mut data.ik) {
                jac.set_column(k, &((fk - &f) / h));
            }
        }
    }
    data.home_jacobian = Some(jac.clone());
    jac
}

/// Runs the seed on up to half the iteration budget; returns it, the
/// iterations it used and the options for what remains. Six cables invert
/// the line model's unique IK; more cables its least-norm one, in the least
/// squares sense.
pub(crate) fn split_budget(
    model: &Manipulator,
    lengths: &[f64],
    data: &mut Data,
    opts: &KinematicsOptions,
) -> (Pose, u32, KinematicsOptions) {
    let half = opts.max_iterations / 2;
    let jac = home_jacobian(model, data);
    let (q, used) = if model.n_cables() == MIN_CABLES {
        let square = Matrix6::from_iterator(jac.iter().copied());
        inverse_map_seed::<U6>(model, lengths, data, half, square)
    } else {
        inverse_map_seed::<Dyn>(model, lengths, data, half, jac)
    };
    let rest = KinematicsOptions {
        max_iterations: opts.max_iterations - used,
        ..*opts
    };
    (q, used, rest)
}

/// Quasi-Newton from the home pose on IK_line(q) = lengths (Broyden from
/// the model's Jacobian at home), whose iterates are poses, so it needs no
/// feasible path in length space. Returns the last iterate and the iterations.
fn inverse_map_seed<R: Rows>(
    model: &Manipulator,
    lengths: &[f64],
    data: &mut Data,
    budget: u32,
    jac0: OMatrix<f64, R, U6>,
) -> (Pose, u32)
where
    DefaultAllocator: Allocator<R, U6> + Allocator<R> + Allocator<U3, R>,
{
    let mut q = *model.home();
    let mut iterations = 0;
    let scale = lengths.iter().copied().fold(1.0, f64::max);
    let s = &mut data.ik;
    if let Some(mut f) = line_length_error::<R>(model, lengths, &q, s) {
        // Position first, at the home orientation: the lengths see rotations
        // of the small platform only weakly, and a full Newton step from far
        // away can rotate onto another root of the same lengths.
        let mut positions_only = true;
        // The model's Jacobian at home, then Broyden's update: one line IK
        // per iteration.
        let mut jac = jac0;
        for _ in 0..budget {
            iterations += 1;
            let dq = if positions_only {
                let j3 = jac.fixed_columns::<3>(0);
                let Some(dp) = (j3.transpose() * j3).lu().solve(&(-(j3.transpose() * &f))) else {
                    break;
                };
                Vector6::new(dp.x, dp.y, dp.z, 0.0, 0.0, 0.0)
            } else {
                let Some(dq) = R::step(&jac, &f) else {
                    break;
                };
                dq
            };
            let lin = dq.fixed_rows::<3>(0).amax();
            let ang = dq.fixed_rows::<3>(3).amax() / 0.05;
            let dq = dq / lin.max(ang).max(1.0);
            // Halve the step until the length mismatch shrinks.
            let mut next = None;
            backtrack(1.0, 20, |alpha| {
                let trial: Pose = std::array::from_fn(|i| q[i] + alpha * dq[i]);
                match line_length_error::<R>(model, lengths, &trial, s) {
                    Some(ft) if ft.norm() < f.norm() => {
                        next = Some((trial, ft));
                        true
                    }
                    _ => false,
                }
            });
            let Some((trial, ft)) = next else {
                if positions_only {
                    positions_only = false;
                    continue;
                }
                break;
            };
            if positions_only && ft.norm() > 0.5 * f.norm() {
                positions_only = false;
            }
            let step = Vector6::from_fn(|i, _| trial[i] - q[i]);
            let ss = step.norm_squared();
            if ss > 0.0 {
                let update = (&ft - &f - &jac * step) * step.transpose() / ss;
                jac += update;
            }
            q = trial;
            f = ft;
            // The catenary's (or the line model's energy) Newton takes it
            // from here to full accuracy: a micrometre per metre is far
            // within its quadratic convergence, and closer than the line
            // model is to the catenary's answer.
            if f.amax() < 1e-6 * scale {
                break;
            }
        }
    }
    (q, iterations)
}
