//! The undamped modes of a robot about a static equilibrium, on lumped or
//! quasi-static cables.

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector3};

use super::eigen;
use super::lumped::Linearised;
use super::{
    check_count, converged, hz, inertia_of, lumped_start, Frequencies, ModeModel, ModeOptions, FIRST_SEGMENTS,
};
use crate::data::Data;
use crate::error::{CableError, Result};
use crate::force::CableModel;
use crate::model::Manipulator;
use crate::pose::{euler_angles, rotation, Pose};
use crate::stiffness::{twist_stiffness, validate_at};

/// The undamped modes of a robot about a static equilibrium.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Modes {
    /// Natural frequencies (Hz), ascending.
    pub frequency_hz: Vec<f64>,
    /// Each mode's platform part, (dx, rotation vector) (m, rad), of the mode
    /// normalised to unit modal mass (kg^-1/2 units).
    pub platform_shape: Vec<[f64; 6]>,
    /// Each mode's share of its kinetic energy in the platform (with the
    /// cables' end masses it carries); 1 for the quasi-static models.
    pub platform_energy: Vec<f64>,
    /// Each mode's share of its kinetic energy in each cable, row-major
    /// (modes x cables); zero for the quasi-static models.
    pub cable_energy: Vec<f64>,
    /// Of each cable's share, the part moving out of the cable's vertical
    /// plane, row-major (modes x cables).
    pub out_of_plane: Vec<f64>,
    /// The equilibrium the modes are about.
    pub pose: Pose,
    /// Segments per cable (0 for the quasi-static models).
    pub segments: usize,
    /// The largest relative change of a frequency at the last doubling of
    /// the segments (NaN where the count was given or not used).
    pub change: f64,
    /// Newton iterations of the lumped model's statics (at the last count).
    pub iterations: u32,
    /// Every cable's nodes at the equilibrium, from its platform end to its
    /// fixed end (m), for the lumped model; empty otherwise.
    pub nodes: Vec<Vec<Vector3<f64>>>,
    /// Each mode's displacement of those nodes, per mode and cable (same
    /// normalisation as `platform_shape`).
    pub node_shapes: Vec<Vec<Vec<Vector3<f64>>>>,
}

/// The platform's mass matrix in (dx, rotation vector) at pose `q`.
fn platform_mass(model: &Manipulator, q: &Pose, inertia: &Matrix3<f64>) -> Matrix6<f64> {
    let r = rotation(q);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(model.mass());
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&(r * inertia * r.transpose()));
    m
}

/// The `n` lowest undamped modes of `model` about the equilibrium of
/// `lengths` near `pose`.
///
/// For the quasi-static models `pose` must be that equilibrium (IK's
/// lengths at `pose`, or FK's pose for `lengths`). The lumped model starts
/// there, each cable's nodes on its catenary, and finds its own
/// equilibrium, which tends to `pose` as the segments grow.
///
/// # Errors
/// Input validation; [`CableError::InvalidInput`] naming `inertia_kg_m2`
/// for a model without inertia; the cable solves' errors;
/// [`CableError::Unstable`] where the equilibrium is not stable;
/// [`CableError::NotConverged`] where the segments do not converge within
/// `opts.max_segments`.
pub fn modes(
    model: &Manipulator,
    which: ModeModel,
    pose: &Pose,
    lengths: &[f64],
    n: usize,
    data: &mut Data,
    opts: &ModeOptions,
) -> Result<Modes> {
    opts.validate()?;
    let inertia = inertia_of(model)?;
    validate_at(model, pose, lengths, data, &opts.kinematics)?;
    match which {
        ModeModel::QuasiStatic(kind) => quasi_static(model, kind, pose, lengths, n, &inertia, data, opts),
        ModeModel::Lumped => converged(opts, FIRST_SEGMENTS, |segments| {
            lumped_modes(model, pose, lengths, n, &inertia, segments, data, opts)
        }),
    }
}

impl Frequencies for Modes {
    fn frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        self.frequency_hz.iter().copied()
    }
    fn set_change(&mut self, change: f64) {
        self.change = change;
    }
}

#[allow(clippy::too_many_arguments)]
fn quasi_static(
    model: &Manipulator,
    kind: CableModel,
    pose: &Pose,
    lengths: &[f64],
    n: usize,
    inertia: &Matrix3<f64>,
    data: &mut Data,
    opts: &ModeOptions,
) -> Result<Modes> {
    check_count(n, 6)?;
    // In the rotation vector's basis, the modes' own coordinates.
    let k = twist_stiffness(model, kind, pose, lengths, data, &opts.kinematics)?;
    let kt = Matrix6::from_fn(|i, j| k[i][j]);
    let kt = (kt + kt.transpose()) * 0.5;
    let m = platform_mass(model, pose, inertia);
    let l = m.cholesky().ok_or(CableError::Singular {
        what: "the mass matrix",
    })?;
    let linv = l.l().try_inverse().ok_or(CableError::Singular {
        what: "the mass matrix",
    })?;
    let s = linv * kt * linv.transpose();
    let eig = SymmetricEigen::new((s + s.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    if eig.eigenvalues[order[0]] <= 0.0 {
        return Err(CableError::Unstable {
            iterations: 0,
            residual: eig.eigenvalues[order[0]],
        });
    }
    let phi = linv.transpose() * eig.eigenvectors;
    let scale = model.platform_scale();
    let mut out = empty_modes(*pose, 0);
    for &i in &order[..n] {
        out.frequency_hz.push(hz(eig.eigenvalues[i]));
        let mut shape: [f64; 6] = std::array::from_fn(|r| phi[(r, i)]);
        orient(&mut shape, scale, &mut []);
        out.platform_shape.push(shape);
        out.platform_energy.push(1.0);
        out.cable_energy.extend(std::iter::repeat_n(0.0, model.n_cables()));
        out.out_of_plane.extend(std::iter::repeat_n(0.0, model.n_cables()));
    }
    Ok(out)
}

fn empty_modes(pose: Pose, segments: usize) -> Modes {
    Modes {
        frequency_hz: Vec::new(),
        platform_shape: Vec::new(),
        platform_energy: Vec::new(),
        cable_energy: Vec::new(),
        out_of_plane: Vec::new(),
        pose,
        segments,
        change: f64::NAN,
        iterations: 0,
        nodes: Vec::new(),
        node_shapes: Vec::new(),
    }
}

/// A deterministic sign: the platform part's largest entry (rotations
/// times the platform's scale) positive, or, where the platform does not
/// move, the largest node displacement's.
fn orient(shape: &mut [f64; 6], scale: f64, nodes: &mut [Vec<Vector3<f64>>]) {
    let weighted = |i: usize, v: f64| if i < 3 { v } else { v * scale };
    let (mut best, mut sign) = (0.0, 1.0);
    for (i, &v) in shape.iter().enumerate() {
        if weighted(i, v).abs() > best {
            best = weighted(i, v).abs();
            sign = v.signum();
        }
    }
    let node_best = nodes
        .iter()
        .flatten()
        .flat_map(|p| p.iter().copied())
        .fold(0.0f64, |b, v| if v.abs() > b.abs() { v } else { b });
    if best < 1e-6 * node_best.abs() {
        sign = node_best.signum();
    }
    if sign < 0.0 {
        shape.iter_mut().for_each(|v| *v = -*v);
        nodes.iter_mut().flatten().for_each(|p| *p = -*p);
    }
}

#[allow(clippy::too_many_arguments)]
fn lumped_modes(
    model: &Manipulator,
    pose: &Pose,
    lengths: &[f64],
    n: usize,
    inertia: &Matrix3<f64>,
    segments: usize,
    data: &mut Data,
    opts: &ModeOptions,
) -> Result<Modes> {
    let mut system = lumped_start(model, pose, lengths, inertia, segments, data, &opts.kinematics)?;
    let mut lin = Linearised::default();
    let iterations = system.equilibrium(
        opts.statics_tolerance,
        model.weight(),
        model.platform_scale(),
        opts.kinematics.max_iterations,
        &mut lin,
    )?;
    check_count(n, lin.arrow.dim())?;
    let pairs = eigen::lowest(&lin.arrow, n, &mut data.eigen)?;
    let platform = system
        .platform
        .as_ref()
        .ok_or(CableError::Singular { what: "no platform" })?;
    let angles = euler_angles(&platform.rotation);
    let p = platform.position;
    let eq = [p.x, p.y, p.z, angles[0], angles[1], angles[2]];
    let mut out = empty_modes(eq, segments);
    out.iterations = iterations;
    out.nodes = (0..system.cables.len())
        .map(|i| {
            let (a, _) = system.end(i);
            let c = &system.cables[i];
            std::iter::once(a)
                .chain(c.nodes.iter().copied())
                .chain(std::iter::once(c.fixed))
                .collect()
        })
        .collect();
    let (_, m_hub) = lin.arrow.hub.ok_or(CableError::Singular { what: "no platform" })?;
    let scale = model.platform_scale();
    for (c, &lambda) in pairs.values.iter().enumerate() {
        let phi = pairs.vectors.column(c);
        let mut shape: [f64; 6] = std::array::from_fn(|r| phi[r]);
        let mut nodes: Vec<Vec<Vector3<f64>>> = Vec::with_capacity(system.cables.len());
        let mut at = 6;
        for (i, cable) in system.cables.iter().enumerate() {
            let (_, lever) = system.end(i);
            let hub =
                Vector3::new(shape[0], shape[1], shape[2]) + Vector3::new(shape[3], shape[4], shape[5]).cross(&lever);
            let mut d = Vec::with_capacity(cable.nodes.len() + 2);
            d.push(hub);
            for _ in 0..cable.nodes.len() {
                d.push(Vector3::new(phi[at], phi[at + 1], phi[at + 2]));
                at += 3;
            }
            d.push(Vector3::zeros());
            nodes.push(d);
        }
        orient(&mut shape, scale, &mut nodes);
        let sv = nalgebra::Vector6::from_column_slice(&shape);
        let total_platform = (sv.transpose() * m_hub * sv)[(0, 0)];
        out.frequency_hz.push(hz(lambda));
        out.platform_shape.push(shape);
        out.platform_energy.push(total_platform);
        for ((cable, d), at_rest) in system.cables.iter().zip(&nodes).zip(&out.nodes) {
            let inner = &d[1..d.len() - 1];
            let energy: f64 = inner.iter().map(|v| cable.node_mass * v.norm_squared()).sum();
            let chord = cable.fixed - at_rest[0];
            let normal = Vector3::z().cross(&chord);
            let normal = if normal.norm() > 0.0 {
                normal.normalize()
            } else {
                Vector3::y()
            };
            let out_plane: f64 = inner.iter().map(|v| cable.node_mass * v.dot(&normal).powi(2)).sum();
            out.cable_energy.push(energy);
            out.out_of_plane
                .push(if energy > 0.0 { out_plane / energy } else { 0.0 });
        }
        out.node_shapes.push(nodes);
    }
    Ok(out)
}

/// [`modes`] of many poses, each with its row of lengths (flat, m per
/// pose), in parallel; each worker has its own [`Data`], and every row's
/// answer is independent of the others and of the thread count.
#[must_use]
pub fn modes_batch(
    model: &Manipulator,
    which: ModeModel,
    poses: &[Pose],
    lengths: &[f64],
    n: usize,
    opts: &ModeOptions,
) -> Vec<Result<Modes>> {
    let m = model.n_cables();
    if lengths.len() != poses.len() * m {
        let bad = Err(CableError::InvalidInput {
            name: "lengths",
            value: lengths.len() as f64,
            reason: "need one row of lengths per pose",
        });
        return vec![bad; poses.len()];
    }
    let row = |data: &mut Data, i: usize| {
        data.reset();
        modes(model, which, &poses[i], &lengths[i * m..(i + 1) * m], n, data, opts)
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..poses.len())
            .into_par_iter()
            .map_init(|| Data::new(model), |data, i| row(data, i))
            .collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut data = Data::new(model);
        (0..poses.len()).map(|i| row(&mut data, i)).collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::dynamics::arrow;
    use crate::dynamics::lumped::Lumped;
    use crate::ik::ik;
    use crate::options::KinematicsOptions;

    /// FAST 40 m off centre and tilted, over pulleys of 0.15 m: a lumped
    /// model near (not at) its equilibrium.
    fn off_centre(segments: usize) -> (Manipulator, Lumped) {
        let model = crate::model::Manipulator::fast();
        let cables = model.cables().iter().map(|c| c.with_pulley(0.15)).collect();
        let model = Manipulator::new(cables, model.mass(), model.gravity(), *model.home())
            .unwrap()
            .with_inertia(Matrix3::new(13.0, 0.4, -0.2, 0.4, 14.0, 0.3, -0.2, 0.3, 26.0))
            .unwrap();
        let q = [0.7, -0.4, 9.2, 0.03, -0.02, 0.05];
        let l = ik(&model, CableModel::Catenary, &q, &KinematicsOptions::default())
            .unwrap()
            .lengths;
        let mut data = Data::new(&model);
        let inertia = *model.inertia().unwrap();
        let system = lumped_start(
            &model,
            &q,
            &l,
            &inertia,
            segments,
            &mut data,
            &KinematicsOptions::default(),
        )
        .unwrap();
        (model, system)
    }

    /// The analytic Hessian is the central difference of the analytic
    /// gradient, in the modal coordinates (the rotation's second order
    /// included), and symmetric.
    #[test]
    fn hessian_is_the_gradients_derivative() {
        // At the equilibrium: elsewhere the gradient in the rotated chart
        // differs from the fixed chart's by a term in the moment.
        let (_, mut system) = off_centre(5);
        let mut lin = Linearised::default();
        system.equilibrium(1e-10, 2000.0, 0.5, 50, &mut lin).unwrap();
        let (k, _) = lin.arrow.dense();
        let dim = lin.arrow.dim();
        let mut plus = Linearised::default();
        let mut minus = Linearised::default();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for j in 0..dim {
            let mut e = vec![0.0; dim];
            e[j] = h;
            let mut a = system.clone();
            a.advance(&e, 1.0);
            a.linearise(false, &mut plus);
            let mut b = system.clone();
            b.advance(&e, -1.0);
            b.linearise(false, &mut minus);
            for i in 0..dim {
                let fd = (plus.gradient[i] - minus.gradient[i]) / (2.0 * h);
                worst = worst.max((fd - k[(i, j)]).abs() / k.amax());
            }
        }
        assert!(worst < 1e-7, "Hessian against central differences: {worst:e}");
        assert!((&k - k.transpose()).amax() <= 1e-12 * k.amax());
    }

    /// The arrowhead factorisation solves K x = b and counts K - sigma M's
    /// negative eigenvalues as the dense eigensolver does.
    #[test]
    fn block_solve_and_inertia_match_dense() {
        let (_, mut system) = off_centre(6);
        let mut lin = Linearised::default();
        system.equilibrium(1e-10, 2000.0, 0.5, 50, &mut lin).unwrap();
        let (k, _) = lin.arrow.dense();
        let dim = lin.arrow.dim();
        let b: Vec<f64> = (0..dim).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let mut f = arrow::Factor::default();
        lin.arrow.factor(0.0, &mut f).unwrap();
        let mut x = b.clone();
        lin.arrow.solve(&f, &mut x);
        let r = &k * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
        assert!(r.amax() < 1e-6, "residual {}", r.amax());
        let all = eigen::dense(&lin.arrow, dim).unwrap();
        for sigma in [all.values[3] * 1.001, all.values[20] * 0.999, all.values[40] * 1.0001] {
            lin.arrow.factor(sigma, &mut f).unwrap();
            let below = all.values.iter().filter(|&&v| v < sigma).count();
            assert_eq!(f.negatives, below, "at sigma {sigma}");
        }
    }

    /// The certified block Lanczos finds the dense solver's lowest modes,
    /// repeated ones included (FAST at its centre is symmetric: its modes
    /// come in pairs and triples).
    #[test]
    fn lanczos_finds_the_dense_modes() {
        let model = Manipulator::fast();
        for (q, segments) in [
            ([0.0, 0.0, 8.9, 0.0, 0.0, 0.0], 12),
            ([0.7, -0.4, 9.2, 0.03, -0.02, 0.05], 9),
        ] {
            let l = ik(&model, CableModel::Catenary, &q, &KinematicsOptions::default())
                .unwrap()
                .lengths;
            let mut data = Data::new(&model);
            let inertia = *model.inertia().unwrap();
            let mut system = lumped_start(
                &model,
                &q,
                &l,
                &inertia,
                segments,
                &mut data,
                &KinematicsOptions::default(),
            )
            .unwrap();
            let mut lin = Linearised::default();
            system.equilibrium(1e-10, model.weight(), 0.5, 50, &mut lin).unwrap();
            let dense = eigen::dense(&lin.arrow, 20).unwrap();
            let sparse = eigen::lowest(&lin.arrow, 20, &mut eigen::Scratch::default()).unwrap();
            for (a, b) in dense.values.iter().zip(&sparse.values) {
                assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
            }
            // M-orthonormal eigenvectors of the pencil.
            let (k, m) = lin.arrow.dense();
            let phi = &sparse.vectors;
            let gram = phi.transpose() * &m * phi;
            assert!((gram - nalgebra::DMatrix::identity(20, 20)).amax() < 1e-8);
            let kp = &k * phi;
            for (c, &lambda) in sparse.values.iter().enumerate() {
                let r = kp.column(c) - lambda * (&m * phi.column(c));
                assert!(r.amax() < 1e-5 * lambda * (&m * phi.column(c)).amax());
            }
        }
    }
}
