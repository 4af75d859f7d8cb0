//! The pose helpers: the rotation vector inverts the exponential map at

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]
//! every angle, small ones to rounding.

use approx::assert_relative_eq;
use fastcable_core::pose::rotation_vector;
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

fn exp(theta: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    Rotation3::new(*theta).into_inner()
}

proptest! {
    #[test]
    fn the_rotation_vector_inverts_the_exponential(
        axis in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        angle in 0.0..std::f64::consts::PI,
    ) {
        let a = Vector3::new(axis.0, axis.1, axis.2);
        prop_assume!(a.norm() > 1e-3);
        let theta = a.normalize() * angle;
        let back = rotation_vector(&exp(&theta));
        prop_assert!((exp(&back) - exp(&theta)).norm() < 1e-14, "{theta} -> {back}");
        if angle < 3.1 {
            prop_assert!((back - theta).norm() < 1e-13, "{theta} -> {back}");
        }
    }

    #[test]
    fn small_rotations_keep_their_digits(
        axis in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        exponent in -15.0..-3.0f64,
    ) {
        let a = Vector3::new(axis.0, axis.1, axis.2);
        prop_assume!(a.norm() > 1e-3);
        let theta = a.normalize() * 10f64.powf(exponent);
        let back = rotation_vector(&exp(&theta));
        prop_assert!((back - theta).norm() <= 1e-14 * theta.norm(), "{theta} -> {back}");
    }
}

#[test]
fn a_half_turn_and_no_turn() {
    let theta = Vector3::new(0.0, 0.0, std::f64::consts::PI);
    let back = rotation_vector(&exp(&theta));
    assert_relative_eq!(back.norm(), std::f64::consts::PI, epsilon = 1e-12);
    assert_relative_eq!((exp(&back) - exp(&theta)).norm(), 0.0, epsilon = 1e-12);
    assert_eq!(rotation_vector(&nalgebra::Matrix3::identity()), Vector3::zeros());
}
