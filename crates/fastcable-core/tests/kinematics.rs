//! Manipulator tests: round trips, symmetry, stiffness, batches.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::batch::{fk_batch, fk_sequence, ik_batch};
use fastcable_core::*;
use proptest::prelude::*;

/// Poses of the default workspace (docs/spec.md): tilted towards the axis by
/// 6 deg * r / 2 m (small-angle Euler form), plus up to 10 mrad of free tilt.
fn workspace_pose() -> impl Strategy<Value = Pose> {
    (
        0.0..1.0f64,
        0.0..std::f64::consts::TAU,
        0.0..1.0f64,
        -0.01..0.01f64,
        -0.01..0.01f64,
        -0.01..0.01f64,
    )
        .prop_map(|(u, phi, dz, a, b, g)| {
            let r = 2.0 * u.sqrt();
            let rc = (4.0 + 0.09) / 0.6;
            let zc = 8.4 + rc - (rc * rc - r * r).sqrt();
            let theta = -(6.0f64).to_radians() * r / 2.0;
            [
                r * phi.cos(),
                r * phi.sin(),
                zc + dz,
                -theta * phi.sin() + a,
                theta * phi.cos() + b,
                g,
            ]
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn round_trip_both_models(q in workspace_pose()) {
        let m = Manipulator::fast();
        let opts = KinematicsOptions::default();
        for kind in [CableModel::Line, CableModel::Catenary] {
            let ik = ik(&m, kind, &q, &opts).unwrap();
            let fk = fk(&m, kind, &ik.lengths, None, &mut Data::new(&m), &opts).unwrap();
            for k in 0..6 {
                prop_assert!((fk.pose[k] - q[k]).abs() < 1e-9, "{kind:?} {k}: {:?} vs {q:?}", fk.pose);
            }
        }
    }

    /// K = -dW/dq: central differences of the net wrench at fixed lengths.
    #[test]
    fn stiffness_matches_central_differences(q in workspace_pose()) {
        let m = Manipulator::fast();
        let opts = KinematicsOptions::default();
        let l = ik(&m, CableModel::Catenary, &q, &opts).unwrap().lengths;
        let mut d = Data::new(&m);
        let k = stiffness(&m, CableModel::Catenary, &q, &l, &mut d, &opts).unwrap();
        let scale = k.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
        for j in 0..6 {
            let h = 1e-6;
            let (mut qp, mut qm) = (q, q);
            qp[j] += h;
            qm[j] -= h;
            let wp = net_wrench(&m, CableModel::Catenary, &qp, &l, &mut d, &opts).unwrap();
            let wm = net_wrench(&m, CableModel::Catenary, &qm, &l, &mut d, &opts).unwrap();
            for i in 0..6 {
                let fd = -(wp[i] - wm[i]) / (2.0 * h);
                prop_assert!((k[i][j] - fd).abs() < 1e-6 * scale, "K[{i}][{j}] = {} vs {fd}", k[i][j]);
            }
        }
    }
}

#[test]
fn centre_pose_shares_the_weight_equally() {
    let m = Manipulator::fast();
    let s = ik(
        &m,
        CableModel::Catenary,
        &[0.0, 0.0, 8.4, 0.0, 0.0, 0.0],
        &KinematicsOptions::default(),
    )
    .unwrap();
    for f in &s.forces {
        approx::assert_relative_eq!(f.vertical_a, m.weight() / 6.0, max_relative = 1e-12);
        approx::assert_relative_eq!(f.horizontal, s.forces[0].horizontal, max_relative = 1e-12);
    }
}

#[test]
fn line_model_error_at_the_centre_is_centimetres_in_z() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q = [0.0, 0.0, 8.4, 0.0, 0.0, 0.0];
    let l = ik(&m, CableModel::Line, &q, &opts).unwrap().lengths;
    let p = fk(&m, CableModel::Catenary, &l, None, &mut Data::new(&m), &opts)
        .unwrap()
        .pose;
    let dz = p[2] - q[2];
    assert!((0.01..0.1).contains(&dz), "eps_z = {dz}");
    assert!(p[0].abs() < 1e-9 && p[1].abs() < 1e-9);
}

#[test]
fn far_pose_is_slack_not_wrong() {
    let m = Manipulator::fast();
    for q in [[15.0, 0.0, 9.0, 0.0, 0.0, 0.0], [0.0, 0.0, 19.0, 0.0, 0.0, 0.0]] {
        for kind in [CableModel::Line, CableModel::Catenary] {
            match ik(&m, kind, &q, &KinematicsOptions::default()) {
                Err(CableError::SlackCable { cable, tension }) => assert!(cable < 6 && tension <= 0.0),
                other => panic!("{kind:?} {q:?}: expected SlackCable, got {other:?}"),
            }
        }
    }
}

/// Near the workspace's edge, poses whose line-model tension is small for
/// the cable's weight: IK solves them or names the cable they need slack
/// (the first two ran out of iterations in IK once; the third's lengths
/// were beyond FK's default starts).
#[test]
fn edge_poses_get_an_answer() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    for q in [
        [
            1.18365946,
            -4.82181729,
            8.76706979,
            0.0363268521,
            -0.103508971,
            -0.155914972,
        ],
        [
            -5.216755,
            4.01985845,
            11.6279577,
            0.177373202,
            0.0513579508,
            0.193484423,
        ],
    ] {
        match ik(&m, CableModel::Catenary, &q, &opts) {
            Ok(_) | Err(CableError::SlackCable { .. }) => {}
            other => panic!("{q:?}: expected an answer, got {other:?}"),
        }
    }
    let q = [
        -2.98080278,
        2.57064309,
        5.67563256,
        -0.04153314,
        -0.02563156,
        0.02868348,
    ];
    let l = ik(&m, CableModel::Catenary, &q, &opts).unwrap().lengths;
    let mut data = Data::new(&m);
    let back = fk(&m, CableModel::Catenary, &l, None, &mut data, &opts).unwrap();
    for k in 0..6 {
        assert!((back.pose[k] - q[k]).abs() < 1e-9, "{:?} vs {q:?}", back.pose);
    }
}

#[test]
fn batches_match_single_calls_and_thread_counts() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let poses: Vec<Pose> = (0..400)
        .map(|k| {
            let t = k as f64 / 400.0;
            [
                1.8 * (7.0 * t).cos(),
                1.8 * (5.0 * t).sin(),
                8.5 + 0.8 * t,
                0.02 * t,
                -0.03 * t,
                0.01,
            ]
        })
        .collect();
    let ik_all = ik_batch(&m, CableModel::Catenary, &poses, &opts);
    assert!(ik_all.reports().iter().all(Result::is_ok));
    // The first m values of an IK row are its lengths.
    let lengths: Vec<f64> = (0..poses.len()).flat_map(|i| ik_all.row(i)[..6].to_vec()).collect();
    let fk_par = fk_batch(&m, CableModel::Catenary, &lengths, &[], &opts).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let fk_one = pool
        .install(|| fk_batch(&m, CableModel::Catenary, &lengths, &[], &opts))
        .unwrap();
    assert_eq!(fk_par, fk_one);
    for i in 0..poses.len() {
        assert!(fk_par.reports()[i].is_ok(), "row {i}");
        let single = fk(
            &m,
            CableModel::Catenary,
            &lengths[6 * i..6 * i + 6],
            None,
            &mut Data::new(&m),
            &opts,
        )
        .unwrap();
        assert_eq!(fk_par.row(i)[..6], single.pose, "row {i}");
        let ik_single = ik(&m, CableModel::Catenary, &poses[i], &opts).unwrap();
        assert_eq!(ik_all.row(i)[..6], ik_single.lengths[..], "row {i}");
    }
    let seq = fk_sequence(&m, CableModel::Catenary, &lengths, Some(&poses[0]), &opts).unwrap();
    for (i, q) in poses.iter().enumerate() {
        assert!(seq.reports()[i].is_ok());
        for k in 0..6 {
            assert!((seq.row(i)[k] - q[k]).abs() < 1e-9);
        }
    }
}

#[test]
fn bad_lengths_and_guesses_are_refused_by_name() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let mut d = Data::new(&m);
    match fk(
        &m,
        CableModel::Catenary,
        &[21.8, 21.8, -1.0, 21.8, 21.8, 21.8],
        None,
        &mut d,
        &opts,
    ) {
        Err(CableError::InvalidInput { name, .. }) => assert_eq!(name, "lengths"),
        other => panic!("{other:?}"),
    }
    let guess = [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0];
    match fk(&m, CableModel::Catenary, &[21.8; 6], Some(&guess), &mut d, &opts) {
        Err(CableError::InvalidInput { name, .. }) => assert_eq!(name, "guess"),
        other => panic!("{other:?}"),
    }
    match ik(&m, CableModel::Line, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0], &opts) {
        Err(CableError::InvalidInput { name, .. }) => assert_eq!(name, "poses"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn euler_convention_is_rz_ry_rx() {
    let q = [0.0, 0.0, 0.0, 0.3, -0.2, 0.1];
    let r = pose::rotation(&q);
    let (a, b, g) = (q[3], q[4], q[5]);
    let rx = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos());
    let ry = nalgebra::Matrix3::new(b.cos(), 0.0, b.sin(), 0.0, 1.0, 0.0, -b.sin(), 0.0, b.cos());
    let rz = nalgebra::Matrix3::new(g.cos(), -g.sin(), 0.0, g.sin(), g.cos(), 0.0, 0.0, 0.0, 1.0);
    assert!((r - rz * ry * rx).amax() < 1e-15);
}

#[test]
fn pose_history_extrapolates_a_smooth_motion_and_not_a_jump() {
    use fastcable_core::fk::PoseHistory;
    let mut h = PoseHistory::default();
    assert_eq!(h.guess(), None);
    h.push([0.0, 0.0, 8.0, 0.0, 0.0, 0.0]);
    assert_eq!(h.guess(), Some([0.0, 0.0, 8.0, 0.0, 0.0, 0.0]));
    h.push([0.01, 0.0, 8.0, 0.0, 0.0, 0.002]);
    assert_eq!(h.guess(), Some([0.02, 0.0, 8.0, 0.0, 0.0, 0.004]));
    // A step of more than 5 cm is a jump: the latest answer alone.
    h.push([0.2, 0.0, 8.0, 0.0, 0.0, 0.002]);
    assert_eq!(h.guess(), Some([0.2, 0.0, 8.0, 0.0, 0.0, 0.002]));
    h.clear();
    assert_eq!(h.guess(), None);
}

#[test]
fn fk_along_a_line_started_from_its_history_returns_its_poses() {
    use fastcable_core::fk::PoseHistory;
    let model = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let mut data = Data::new(&model);
    let mut history = PoseHistory::default();
    let mut sol = fastcable_core::FkSolution::new(&model);
    for k in 0..20 {
        let q: Pose = [0.01 * f64::from(k), -0.005 * f64::from(k), 8.6, 0.0, 0.0, 0.0];
        let l = ik::ik(&model, CableModel::Catenary, &q, &opts).unwrap().lengths;
        let guess = history.guess();
        fk::fk_into(
            &model,
            CableModel::Catenary,
            &l,
            guess.as_ref(),
            &mut data,
            &opts,
            &mut sol,
        )
        .unwrap();
        history.push(sol.pose);
        for (a, b) in sol.pose.iter().zip(&q) {
            assert!((a - b).abs() < 1e-9, "{:?} {:?}", sol.pose, q);
        }
    }
}
