//! The redundant robots' wrench-feasibility margins: the catenary margin's
//! distribution balances the platform and meets every cable's limits by
//! the margin (the lowest and highest tension along each cable from its
//! own end forces), at vertices of the program and on its faces; and the
//! margins do not depend on the order the cables are listed in.

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fastcable_core::{
    catenary, feasibility, stiffness, CableModel, CableSpec, Data, IkSolution, KinematicsOptions, Manipulator, Pose,
};

/// The ring family of the benches: m cables with FAST's cable from a 20 m
/// circle at 18 m to the platform's 0.5 m circle, turned by +-0.3 rad and
/// raised by +-0.1 m in turn, 40 kg a cable, limits 50-5000 N; `order`
/// lists the cables' indices in the model.
fn ring(m: usize, order: &[usize]) -> Manipulator {
    let cable = Manipulator::fast().cables()[0].cable;
    let cables = order
        .iter()
        .map(|&i| {
            let theta = std::f64::consts::TAU * i as f64 / m as f64;
            let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
            let a = theta + 0.3 * sign;
            CableSpec::new(
                [20.0 * theta.cos(), 20.0 * theta.sin(), 18.0],
                [0.5 * a.cos(), 0.5 * a.sin(), 0.1 * sign],
                cable,
            )
            .with_limits(50.0, 5000.0)
        })
        .collect();
    Manipulator::new(cables, 40.0 * m as f64, 9.81, [0.0, 0.0, 9.0, 0.0, 0.0, 0.0]).unwrap()
}

/// Quasi-random poses within 1 m of (0, 0, 8.5), tilts within 0.03 rad.
fn poses(n: u32) -> Vec<Pose> {
    (0..n)
        .map(|k| {
            let u = |a: f64| ((f64::from(k) + 0.5) * a).fract();
            [
                2.0 * u(0.618_034) - 1.0,
                2.0 * u(0.414_214) - 1.0,
                8.0 + u(0.732_051),
                0.06 * u(0.236_068) - 0.03,
                0.06 * u(0.645_751) - 0.03,
                0.06 * u(0.316_625) - 0.03,
            ]
        })
        .collect()
}

/// A 24-cable pose whose optimum is on a face the program's vertices cycle
/// around (three of them).
const FACE: Pose = [
    -0.756_623_915_984_946_6,
    -0.900_220_328_028_731_8,
    8.551_696_309_421_684,
    0.003_809_768_525_962_251,
    -0.000_866_934_871_852_395_6,
    -0.025_891_463_041_344_084,
];

fn margin(model: &Manipulator, kind: CableModel, q: &Pose, out: &mut IkSolution) -> f64 {
    let free = feasibility::without_limits(model).unwrap();
    let mut data = Data::new(model);
    feasibility::wrench_margin(model, &free, kind, q, &mut data, &KinematicsOptions::default(), out).unwrap()
}

#[test]
fn the_catenary_distribution_balances_and_meets_the_limits_by_the_margin() {
    for m in [8usize, 16, 24] {
        let order: Vec<usize> = (0..m).collect();
        let model = ring(m, &order);
        let mut cases = poses(12);
        if m == 24 {
            cases.push(FACE);
        }
        for q in &cases {
            let mut out = IkSolution::new(&model);
            let s = margin(&model, CableModel::Catenary, q, &mut out);
            assert!(s.is_finite(), "m {m} at {q:?}: {s}");
            // The net wrench of those lengths at the pose, by the statics.
            let mut data = Data::new(&model);
            let opts = KinematicsOptions::default();
            let net = stiffness::net_wrench(&model, CableModel::Catenary, q, &out.lengths, &mut data, &opts).unwrap();
            let force = net[..3].iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(force <= 1e-7 * model.weight(), "m {m} at {q:?}: net force {force} N");
            // Every cable within its limits by the margin, one of them on it.
            let mut least = f64::INFINITY;
            for (i, spec) in model.cables().iter().enumerate() {
                let (low, high) = catenary::tension_range(out.forces[i], out.lengths[i], spec.cable);
                let gap = (low - spec.tension_min).min(spec.tension_max - high);
                assert!(gap >= s - 1e-6, "m {m} cable {i}: {gap} below the margin {s}");
                least = least.min(gap);
            }
            assert!((least - s).abs() <= 1e-6, "m {m}: {least} against {s}");
        }
    }
}

#[test]
fn margins_do_not_depend_on_the_cables_order() {
    let m = 16;
    let order: Vec<usize> = (0..m).collect();
    let reversed: Vec<usize> = (0..m).rev().collect();
    let shuffled: Vec<usize> = (0..m).map(|i| (7 * i + 3) % m).collect();
    let models = [ring(m, &order), ring(m, &reversed), ring(m, &shuffled)];
    for q in &poses(8) {
        for kind in [CableModel::Line, CableModel::Catenary] {
            let values: Vec<f64> = models
                .iter()
                .map(|model| margin(model, kind, q, &mut IkSolution::new(model)))
                .collect();
            for v in &values[1..] {
                assert!((v - values[0]).abs() <= 1e-8, "{kind:?} at {q:?}: {values:?}");
            }
        }
    }
}
