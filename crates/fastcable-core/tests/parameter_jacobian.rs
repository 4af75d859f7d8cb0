//! The parameter Jacobian of equilibrium poses against central differences
//! of FK: every parameter of a perturbed model re-solved, for both cable
//! models, fixed anchors and pulleys.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::parameter_jacobian::{parameter_columns, pose_parameter_jacobian, PARAMETERS_PER_CABLE};
use fastcable_core::*;

fn with_pulleys(model: &Manipulator, radius: f64) -> Manipulator {
    let cables = model.cables().iter().map(|c| c.with_pulley(radius)).collect();
    Manipulator::new(cables, model.mass(), model.gravity(), *model.home()).unwrap()
}

/// The model with parameter column `c` moved by `step`.
fn perturbed(model: &Manipulator, c: usize, step: f64) -> (Manipulator, usize, f64) {
    let mut cables: Vec<CableSpec> = model.cables().to_vec();
    let mut mass = model.mass();
    let mut length = (usize::MAX, 0.0);
    if c == 0 {
        mass += step;
    } else {
        let (i, p) = ((c - 1) / PARAMETERS_PER_CABLE, (c - 1) % PARAMETERS_PER_CABLE);
        let s = &mut cables[i];
        match p {
            0 => length = (i, step),
            1 => s.cable.w += step,
            2 => s.cable.ea += step,
            3..=5 => s.anchor[p - 3] += step,
            _ => s.attachment[p - 6] += step,
        }
    }
    let out = Manipulator::new(cables, mass, model.gravity(), *model.home()).unwrap();
    (out, length.0, length.1)
}

/// A step for column `c`: relative for mass, w and EA, 0.1 mm for points and lengths.
fn step_of(model: &Manipulator, c: usize) -> f64 {
    if c == 0 {
        return 1e-4 * model.mass();
    }
    let (i, p) = ((c - 1) / PARAMETERS_PER_CABLE, (c - 1) % PARAMETERS_PER_CABLE);
    let cable = model.cables()[i].cable;
    match p {
        1 => 1e-4 * cable.w,
        2 => 1e-4 * cable.ea,
        _ => 1e-4,
    }
}

fn check(model: &Manipulator, kind: CableModel, pose: Pose) {
    let opts = KinematicsOptions::default();
    let lengths = ik(model, kind, &pose, &opts).unwrap().lengths;
    let mut data = Data::new(model);
    let q = fk(model, kind, &lengths, Some(&pose), &mut data, &opts).unwrap().pose;
    let cols = parameter_columns(model.n_cables());
    let mut jac = vec![0.0; 6 * cols];
    pose_parameter_jacobian(model, kind, &q, &lengths, &mut data, &opts, &mut jac).unwrap();
    for c in 0..cols {
        let h = step_of(model, c);
        let solve = |s: f64| {
            let (m, i, dl) = perturbed(model, c, s);
            let mut l = lengths.clone();
            if i < l.len() {
                l[i] += dl;
            }
            fk(&m, kind, &l, Some(&q), &mut Data::new(&m), &opts).unwrap().pose
        };
        let (p, n) = (solve(h), solve(-h));
        for r in 0..6 {
            let diff = (p[r] - n[r]) / (2.0 * h);
            let exact = jac[r * cols + c];
            // the differences' truncation (relative h^2) and FK's tolerance
            // over the step; the scale: a column's largest entry
            let scale = (0..6).map(|k| jac[k * cols + c].abs()).fold(0.0, f64::max);
            assert!(
                (diff - exact).abs() <= 1e-5 * scale + 1e-9,
                "{kind:?} column {c} row {r}: {exact} vs differences {diff}"
            );
        }
    }
}

const POSES: [Pose; 3] = [
    [0.0, 0.0, 8.9, 0.0, 0.0, 0.0],
    [1.21, -0.7, 8.9, 0.03, -0.03, 0.01],
    [-1.5, 0.9, 9.3, -0.05, -0.08, 0.02],
];

#[test]
fn catenary_columns_match_differences_of_fk() {
    for q in POSES {
        check(&Manipulator::fast(), CableModel::Catenary, q);
    }
}

#[test]
fn catenary_over_pulleys_matches_differences_of_fk() {
    let model = with_pulleys(&Manipulator::fast(), 0.3);
    for q in POSES {
        check(&model, CableModel::Catenary, q);
    }
}

#[test]
fn line_columns_match_differences_of_fk() {
    for q in POSES {
        check(&Manipulator::fast(), CableModel::Line, q);
        check(&with_pulleys(&Manipulator::fast(), 0.3), CableModel::Line, q);
    }
}

/// Scaling the mass, every w and every EA together leaves the pose where it
/// is (the forces scale with them): the columns' weighted sum vanishes.
#[test]
fn mass_weight_and_stiffness_scale_together() {
    let model = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q = POSES[1];
    let lengths = ik(&model, CableModel::Catenary, &q, &opts).unwrap().lengths;
    let mut data = Data::new(&model);
    let q = fk(&model, CableModel::Catenary, &lengths, Some(&q), &mut data, &opts)
        .unwrap()
        .pose;
    let cols = parameter_columns(6);
    let mut jac = vec![0.0; 6 * cols];
    pose_parameter_jacobian(&model, CableModel::Catenary, &q, &lengths, &mut data, &opts, &mut jac).unwrap();
    for r in 0..6 {
        let row = &jac[r * cols..(r + 1) * cols];
        let mut sum = row[0] * model.mass();
        let mut scale = (row[0] * model.mass()).abs();
        for (i, c) in model.cables().iter().enumerate() {
            let b = 1 + PARAMETERS_PER_CABLE * i;
            sum += row[b + 1] * c.cable.w + row[b + 2] * c.cable.ea;
            scale = scale
                .max((row[b + 1] * c.cable.w).abs())
                .max((row[b + 2] * c.cable.ea).abs());
        }
        assert!(sum.abs() <= 1e-9 * scale, "row {r}: {sum} of {scale}");
    }
}

#[test]
fn a_wrong_output_size_is_refused() {
    let model = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q = POSES[0];
    let lengths = ik(&model, CableModel::Catenary, &q, &opts).unwrap().lengths;
    let mut out = vec![0.0; 10];
    let err = pose_parameter_jacobian(
        &model,
        CableModel::Catenary,
        &q,
        &lengths,
        &mut Data::new(&model),
        &opts,
        &mut out,
    );
    assert!(matches!(err, Err(CableError::InvalidInput { name: "out", .. })));
}
