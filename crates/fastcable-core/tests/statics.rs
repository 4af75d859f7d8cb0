//! The wrench's derivatives: along the twist at any orientation, and in
//! the Euler angles away from their singularity, against central
//! differences.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use fastcable_core::force::{cable_force, CableModel};
use fastcable_core::geometry::CableGeometry;
use fastcable_core::pose::{rotation, Pose};
use fastcable_core::statics::{pose_jacobian, twist_jacobian, wrench_of_force};
use fastcable_core::{Manipulator, SolverOptions};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

/// The cables' wrench on the platform at `position`, `rot`, and each
/// cable's geometry, force and d force / d(B - A) there.
#[allow(clippy::type_complexity)]
fn wrench(
    m: &Manipulator,
    lengths: &[f64],
    position: &Vector3<f64>,
    rot: &Matrix3<f64>,
) -> (Vector6<f64>, Vec<CableGeometry>, Vec<(Vector3<f64>, Matrix3<f64>)>) {
    let mut w = Vector6::zeros();
    let (mut geometry, mut forces) = (Vec::new(), Vec::new());
    for (spec, &l0) in m.cables().iter().zip(lengths) {
        let lever = rot * spec.attachment;
        let g = CableGeometry::new(position + lever, lever, &spec.anchor);
        let f = cable_force(CableModel::Catenary, &g, l0, spec, None, &SolverOptions::default()).unwrap();
        w += wrench_of_force(&lever, &f.force);
        forces.push((f.force, f.jacobian));
        geometry.push(g);
    }
    (w, geometry, forces)
}

fn lengths_at(m: &Manipulator, q: &Pose) -> Vec<f64> {
    let r = rotation(q);
    let p = Vector3::new(q[0], q[1], q[2]);
    // Each cable 0.1 % longer than its chord: taut, sagging, off equilibrium.
    m.cables()
        .iter()
        .map(|c| (c.anchor - p - r * c.attachment).norm() * 1.001)
        .collect()
}

#[test]
fn the_twist_jacobian_is_the_wrench_derivative_at_any_orientation() {
    let m = Manipulator::fast();
    // Pitched a quarter turn: the Euler angles' rate matrix is singular.
    for beta in [0.0, 0.3, std::f64::consts::FRAC_PI_2] {
        let q: Pose = [0.4, -0.3, 8.9, 0.2, beta, -0.1];
        let l = lengths_at(&m, &q);
        let (p0, r0) = (Vector3::new(q[0], q[1], q[2]), rotation(&q));
        let (_, geometry, forces) = wrench(&m, &l, &p0, &r0);
        let j = twist_jacobian(&geometry, forces.iter().copied());
        let eps = 1e-6;
        for k in 0..6 {
            let moved = |s: f64| {
                let mut d = Vector6::zeros();
                d[k] = s * eps;
                let p = p0 + Vector3::new(d[0], d[1], d[2]);
                let r = Rotation3::new(Vector3::new(d[3], d[4], d[5])).into_inner() * r0;
                wrench(&m, &l, &p, &r).0
            };
            let fd = (moved(1.0) - moved(-1.0)) / (2.0 * eps);
            let scale = j.column(k).norm().max(1.0);
            assert!(
                (j.column(k) - fd).norm() < 1e-5 * scale,
                "beta {beta}, column {k}: {} vs {}",
                j.column(k).transpose(),
                fd.transpose()
            );
        }
        if beta < 1.0 {
            // Away from the singularity the Euler-angle Jacobian is the
            // same derivative through the angles' rate matrix.
            let je = pose_jacobian(&q, &geometry, forces.iter().copied());
            for k in 0..6 {
                let moved = |s: f64| {
                    let mut qq = q;
                    qq[k] += s * eps;
                    wrench(&m, &l, &Vector3::new(qq[0], qq[1], qq[2]), &rotation(&qq)).0
                };
                let fd = (moved(1.0) - moved(-1.0)) / (2.0 * eps);
                assert!(
                    (je.column(k) - fd).norm() < 1e-5 * je.column(k).norm().max(1.0),
                    "euler column {k}"
                );
            }
        }
    }
}
