//! Adversarial input over the public API: every call returns Ok with finite
//! numbers or a documented error; none panics or hangs.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::catenary::{self, Cable, EndForces, SolverOptions};
use fastcable_core::*;
use proptest::prelude::*;

/// Mostly ordinary magnitudes, with NaN, infinities, zeros, extremes and subnormals mixed in.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -30.0..30.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(1e-300),
        1 => Just(5e-324),
        2 => any::<f64>(),
    ]
}

fn positive_wild() -> impl Strategy<Value = f64> {
    prop_oneof![3 => 1e-3..1e9f64, 1 => wild()]
}

fn finite_forces(f: &EndForces) -> bool {
    f.horizontal.is_finite() && f.vertical_a.is_finite()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10_000))]

    #[test]
    fn catenary_solve_never_panics(l in wild(), h in wild(), l0 in positive_wild(), ea in positive_wild(), w in positive_wild()) {
        match catenary::solve(l, h, l0, Cable { ea, w }, None, &SolverOptions::default()) {
            Ok(s) => prop_assert!(finite_forces(&s.forces) && s.forces.horizontal >= 0.0 && s.residual.is_finite()),
            Err(CableError::InvalidInput { .. } | CableError::NotConverged { .. }) => {}
            Err(e) => prop_assert!(false, "undocumented error {e:?}"),
        }
    }

    #[test]
    fn catenary_shape_never_panics(hf in wild(), va in wild(), l0 in positive_wild(), ea in positive_wild(), w in positive_wild()) {
        let f = EndForces { horizontal: hf, vertical_a: va };
        match catenary::shape(f, l0, Cable { ea, w }) {
            // Finite input can still overflow to inf for absurd forces; never NaN.
            Ok((l, h)) => prop_assert!(!l.is_nan() && !h.is_nan(), "{l} {h}"),
            Err(CableError::InvalidInput { .. }) => {}
            Err(e) => prop_assert!(false, "undocumented error {e:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2_000))]

    #[test]
    fn ik_never_panics(q in proptest::array::uniform6(wild()), catenary in any::<bool>()) {
        let m = Manipulator::fast();
        let kind = if catenary { CableModel::Catenary } else { CableModel::Line };
        match ik(&m, kind, &q, &KinematicsOptions::default()) {
            Ok(s) => prop_assert!(s.lengths.iter().all(|l| l.is_finite() && *l > 0.0)),
            Err(
                CableError::InvalidInput { .. }
                | CableError::SlackCable { .. }
                | CableError::Singular { .. }
                | CableError::NotConverged { .. },
            ) => {}
            Err(e) => prop_assert!(false, "undocumented error {e:?}"),
        }
    }

    #[test]
    fn fk_never_panics(l in proptest::array::uniform6(prop_oneof![3 => 15.0..30.0f64, 1 => wild()]), catenary in any::<bool>()) {
        let m = Manipulator::fast();
        let kind = if catenary { CableModel::Catenary } else { CableModel::Line };
        match fk(&m, kind, &l, None, &mut Data::new(&m), &KinematicsOptions::default()) {
            Ok(s) => prop_assert!(s.pose.iter().all(|v| v.is_finite())),
            Err(
                CableError::InvalidInput { .. }
                | CableError::SlackCable { .. }
                | CableError::Singular { .. }
                | CableError::NotConverged { .. }
                | CableError::Flipped { .. }
                | CableError::Unstable { .. },
            ) => {}
            Err(e) => prop_assert!(false, "undocumented error {e:?}"),
        }
    }

    #[test]
    fn parameter_jacobian_never_panics(
        q in proptest::array::uniform6(prop_oneof![3 => -2.0..2.0f64, 1 => wild()]),
        l in proptest::array::uniform6(prop_oneof![3 => 15.0..30.0f64, 1 => wild()]),
        catenary in any::<bool>(),
    ) {
        let m = Manipulator::fast();
        let kind = if catenary { CableModel::Catenary } else { CableModel::Line };
        let mut out = vec![0.0; 6 * fastcable_core::parameter_jacobian::parameter_columns(6)];
        let q = [q[0], q[1], 8.9 + q[2], 0.1 * q[3], 0.1 * q[4], 0.1 * q[5]];
        match fastcable_core::parameter_jacobian::pose_parameter_jacobian(&m, kind, &q, &l, &mut Data::new(&m), &KinematicsOptions::default(), &mut out) {
            Ok(()) => prop_assert!(out.iter().all(|v| v.is_finite())),
            Err(
                CableError::InvalidInput { .. }
                | CableError::SlackCable { .. }
                | CableError::Singular { .. }
                | CableError::NotConverged { .. },
            ) => {}
            Err(e) => prop_assert!(false, "undocumented error {e:?}"),
        }
    }
}
