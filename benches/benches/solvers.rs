//! Criterion benchmarks of the core solvers on the FAST similarity model.
//!
//! `cargo bench -p fastcable-benches` prints the median time of: one
//! elastic-catenary solve of a FAST-size cable (cold, from the built-in
//! guesses), catenary and line IK of one pose, catenary and line FK of one
//! length set, the same for the shipped 8-cable CoGiRo (with and without
//! its pulleys) and for FAST over 0.15 m pulleys, the wrench-feasibility
//! margin of one pose, a 10^5-pose catenary IK batch on 1 and on 2
//! threads, and IK and the margins of rings of 8, 16 and 32 cables.

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fastcable_core::{
    batch, catenary, feasibility, fk, ik, Cable, CableModel, Data, FkSolution, IkSolution, KinematicsOptions,
    Manipulator, Pose,
};

fn workspace_poses(n: usize) -> Vec<Pose> {
    // A deterministic spread over the default workspace (golden-angle spiral).
    (0..n)
        .map(|k| {
            let t = (k as f64 + 0.5) / n as f64;
            let r = 2.0 * t.sqrt();
            let phi = k as f64 * 2.399_963_229_728_653;
            let rc = (4.0 + 0.09) / 0.6;
            let zc = 8.4 + rc - (rc * rc - r * r).sqrt();
            let z = zc + ((k * 7919) % 1000) as f64 / 1000.0;
            let tilt = -(6.0f64).to_radians() * r / 2.0;
            // small-angle form of the tilt about (-sin phi, cos phi, 0)
            [
                r * phi.cos(),
                r * phi.sin(),
                z,
                -tilt * phi.sin(),
                tilt * phi.cos(),
                0.0,
            ]
        })
        .collect()
}

fn single_cable(c: &mut Criterion) {
    let cable = Cable {
        ea: 8.0425e6,
        w: 0.5145 * 9.81,
    };
    let opts = catenary::SolverOptions::default();
    c.bench_function("catenary_solve_fast_cable", |b| {
        b.iter(|| catenary::solve(black_box(19.57), black_box(9.6), black_box(21.805), cable, None, &opts))
    });
}

fn kinematics(c: &mut Criterion) {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [1.2, -0.7, 8.9, 0.02, -0.03, 0.01];
    let lc = ik::ik(&m, CableModel::Catenary, &q, &opts).unwrap().lengths;
    let ll = ik::ik(&m, CableModel::Line, &q, &opts).unwrap().lengths;
    // One scratch state and one output for all calls, as a control loop keeps them.
    let mut data = Data::new(&m);
    let mut ik_out = IkSolution::new(&m);
    let mut fk_out = FkSolution::new(&m);
    c.bench_function("ik_catenary_pose", |b| {
        b.iter(|| ik::ik_into(&m, CableModel::Catenary, black_box(&q), &mut data, &opts, &mut ik_out))
    });
    c.bench_function("ik_line_pose", |b| {
        b.iter(|| ik::ik_into(&m, CableModel::Line, black_box(&q), &mut data, &opts, &mut ik_out))
    });
    // FK from a cold start: the warm starts are forgotten before each call.
    c.bench_function("fk_catenary_pose_default_guess", |b| {
        b.iter(|| {
            data.reset();
            fk::fk_into(
                &m,
                CableModel::Catenary,
                black_box(&lc),
                None,
                &mut data,
                &opts,
                &mut fk_out,
            )
        })
    });
    let near: Pose = [1.19, -0.69, 8.91, 0.021, -0.031, 0.011];
    c.bench_function("fk_catenary_pose_trajectory_guess", |b| {
        b.iter(|| {
            data.reset();
            fk::fk_into(
                &m,
                CableModel::Catenary,
                black_box(&lc),
                Some(&near),
                &mut data,
                &opts,
                &mut fk_out,
            )
        })
    });
    // A control loop's FK: each call's lengths are those of a pose 1 cm and
    // 10 mrad from the last answer, which is the guess, with the scratch
    // state (and its cables' warm starts) kept from that call.
    let next: Pose = [1.21, -0.7, 8.9, 0.03, -0.03, 0.01];
    let ln = ik::ik(&m, CableModel::Catenary, &next, &opts).unwrap().lengths;
    let ends = [(q, lc.clone()), (next, ln)];
    let mut turn = 0;
    data.reset();
    fk::fk_into(&m, CableModel::Catenary, &lc, Some(&q), &mut data, &opts, &mut fk_out).unwrap();
    c.bench_function("fk_catenary_pose_tracking", |b| {
        b.iter(|| {
            turn = 1 - turn;
            let (from, to) = (&ends[1 - turn].0, &ends[turn].1);
            fk::fk_into(
                &m,
                CableModel::Catenary,
                black_box(to),
                Some(from),
                &mut data,
                &opts,
                &mut fk_out,
            )
        })
    });
    c.bench_function("fk_line_pose", |b| {
        b.iter(|| {
            data.reset();
            fk::fk_into(
                &m,
                CableModel::Line,
                black_box(&ll),
                None,
                &mut data,
                &opts,
                &mut fk_out,
            )
        })
    });
}

fn scaling(c: &mut Criterion) {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let poses = workspace_poses(100_000);
    let mut g = c.benchmark_group("ik_catenary_batch_1e5");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| pool.install(|| batch::ik_batch(&m, CableModel::Catenary, black_box(&poses), &opts)))
        });
    }
    g.finish();
}

/// The shipped 8-cable CoGiRo (with and without its 50 mm pulleys) and
/// FAST with 0.15 m pulleys: the same per-pose calls.
fn general_robots(c: &mut Criterion) {
    let path = std::path::Path::new(fastcable_benches::MODELS).join("cogiro.toml");
    let cogiro = fastcable_benches::load_model(&path).unwrap();
    let fixed = {
        let cables = cogiro.cables().iter().map(|c| c.with_pulley(0.0)).collect();
        Manipulator::new(cables, cogiro.mass(), cogiro.gravity(), *cogiro.home()).unwrap()
    };
    let fast_pulleys = {
        let fast = Manipulator::fast();
        let cables = fast.cables().iter().map(|c| c.with_pulley(0.15)).collect();
        Manipulator::new(cables, fast.mass(), fast.gravity(), *fast.home()).unwrap()
    };
    let opts = KinematicsOptions::default();
    let cases: [(&str, &Manipulator, Pose); 3] = [
        ("cogiro", &cogiro, [0.5, -0.3, 2.2, 0.02, -0.01, 0.03]),
        ("cogiro_no_pulleys", &fixed, [0.5, -0.3, 2.2, 0.02, -0.01, 0.03]),
        ("fast_pulleys", &fast_pulleys, [1.2, -0.7, 8.9, 0.02, -0.03, 0.01]),
    ];
    for (name, m, q) in cases {
        let mut data = Data::new(m);
        let mut ik_out = IkSolution::new(m);
        let mut fk_out = FkSolution::new(m);
        let lengths = ik::ik(m, CableModel::Catenary, &q, &opts).unwrap().lengths;
        let near: Pose = std::array::from_fn(|k| q[k] + if k < 3 { 0.01 } else { 0.001 });
        c.bench_function(&format!("ik_catenary_pose_{name}"), |b| {
            b.iter(|| ik::ik_into(m, CableModel::Catenary, black_box(&q), &mut data, &opts, &mut ik_out))
        });
        c.bench_function(&format!("ik_line_pose_{name}"), |b| {
            b.iter(|| ik::ik_into(m, CableModel::Line, black_box(&q), &mut data, &opts, &mut ik_out))
        });
        c.bench_function(&format!("fk_catenary_pose_default_guess_{name}"), |b| {
            b.iter(|| {
                data.reset();
                fk::fk_into(
                    m,
                    CableModel::Catenary,
                    black_box(&lengths),
                    None,
                    &mut data,
                    &opts,
                    &mut fk_out,
                )
            })
        });
        c.bench_function(&format!("fk_catenary_pose_trajectory_guess_{name}"), |b| {
            b.iter(|| {
                data.reset();
                fk::fk_into(
                    m,
                    CableModel::Catenary,
                    black_box(&lengths),
                    Some(&near),
                    &mut data,
                    &opts,
                    &mut fk_out,
                )
            })
        });
    }
}

/// Wrench-feasibility margins of one pose: FAST (six cables, both cable
/// models) with limits, CoGiRo's line model (the LP over 8 cables) and its
/// catenary (the SLP), on one pose and over 1000 poses of its workspace on
/// one thread (every third one infeasible).
fn feasibility(c: &mut Criterion) {
    let opts = KinematicsOptions::default();
    let fast = {
        let m = Manipulator::fast();
        let cables = m.cables().iter().map(|c| c.with_limits(300.0, 1100.0)).collect();
        Manipulator::new(cables, m.mass(), m.gravity(), *m.home()).unwrap()
    };
    let path = std::path::Path::new(fastcable_benches::MODELS).join("cogiro.toml");
    let cogiro = fastcable_benches::load_model(&path).unwrap();
    let cases: [(&str, &Manipulator, CableModel, Pose); 4] = [
        (
            "wrench_margin_line_pose",
            &fast,
            CableModel::Line,
            [1.2, -0.7, 8.9, 0.02, -0.03, 0.01],
        ),
        (
            "wrench_margin_catenary_pose",
            &fast,
            CableModel::Catenary,
            [1.2, -0.7, 8.9, 0.02, -0.03, 0.01],
        ),
        (
            "wrench_margin_line_pose_cogiro",
            &cogiro,
            CableModel::Line,
            [0.5, -0.3, 2.2, 0.02, -0.01, 0.03],
        ),
        (
            "wrench_margin_catenary_pose_cogiro",
            &cogiro,
            CableModel::Catenary,
            [0.5, -0.3, 2.2, 0.02, -0.01, 0.03],
        ),
    ];
    for (name, m, kind, q) in cases {
        let free = feasibility::without_limits(m).unwrap();
        let mut data = Data::new(m);
        let mut out = IkSolution::new(m);
        c.bench_function(name, |b| {
            b.iter(|| feasibility::wrench_margin(m, &free, kind, black_box(&q), &mut data, &opts, &mut out))
        });
    }
    // A fixed spread of poses: x, y within 5 m of the centre, z 1-4 m,
    // angles within 0.2 rad (a quasi-random sequence, no dependency).
    let poses: Vec<Pose> = (0..1000)
        .map(|k| {
            let u = |a: f64| ((f64::from(k) + 0.5) * a).fract();
            [
                10.0 * u(0.618_034) - 5.0,
                7.0 * u(0.414_214) - 3.5,
                1.0 + 3.0 * u(0.732_051),
                0.4 * u(0.236_068) - 0.2,
                0.4 * u(0.645_751) - 0.2,
                0.4 * u(0.316_625) - 0.2,
            ]
        })
        .collect();
    let free = feasibility::without_limits(&cogiro).unwrap();
    let mut data = Data::new(&cogiro);
    let mut out = IkSolution::new(&cogiro);
    c.bench_function("wrench_margin_catenary_cogiro_1000_poses", |b| {
        b.iter(|| {
            poses
                .iter()
                .map(|q| {
                    feasibility::wrench_margin(
                        &cogiro,
                        &free,
                        CableModel::Catenary,
                        black_box(q),
                        &mut data,
                        &opts,
                        &mut out,
                    )
                    .map_or(f64::NAN, |v| v.max(-1e9))
                })
                .sum::<f64>()
        })
    });
}

/// A ring of m cables with FAST's cable (the family of
/// `benches/bench_many_cables.py`): anchors on a 20 m circle at 18 m,
/// attachments on the platform's 0.5 m circle turned by +-0.3 rad and
/// raised by +-0.1 m in turn, 40 kg of platform per cable, limits 50-5000 N.
fn ring(m: usize) -> Manipulator {
    let cable = Manipulator::fast().cables()[0].cable;
    let cables = (0..m)
        .map(|i| {
            let theta = std::f64::consts::TAU * i as f64 / m as f64;
            let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
            let a = theta + 0.3 * sign;
            fastcable_core::CableSpec::new(
                [20.0 * theta.cos(), 20.0 * theta.sin(), 18.0],
                [0.5 * a.cos(), 0.5 * a.sin(), 0.1 * sign],
                cable,
            )
            .with_limits(50.0, 5000.0)
        })
        .collect();
    Manipulator::new(cables, 40.0 * m as f64, 9.81, [0.0, 0.0, 9.0, 0.0, 0.0, 0.0]).unwrap()
}

/// IK and the margins of the ring family, each per pose over the same 64
/// poses (x, y within 1 m, z 8-9 m, tilts within 0.03 rad), each call cold
/// as a batch's rows are: the margins' cost against IK's at each number of
/// cables, side by side in one run.
fn many_cables(c: &mut Criterion) {
    let opts = KinematicsOptions::default();
    let poses: Vec<Pose> = (0..64)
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
        .collect();
    for m in [8usize, 16, 32] {
        let robot = ring(m);
        let free = feasibility::without_limits(&robot).unwrap();
        let mut data = Data::new(&robot);
        let mut out = IkSolution::new(&robot);
        let mut g = c.benchmark_group(format!("ring_{m}_64_poses"));
        g.sample_size(20);
        for kind in [CableModel::Line, CableModel::Catenary] {
            let name = if kind == CableModel::Line { "line" } else { "catenary" };
            g.bench_function(format!("ik_{name}"), |b| {
                b.iter(|| {
                    poses
                        .iter()
                        .filter(|q| {
                            // Cold, as each row of a batch.
                            data.reset();
                            ik::ik_into(&robot, kind, black_box(q), &mut data, &opts, &mut out).is_ok()
                        })
                        .count()
                })
            });
            g.bench_function(format!("margin_{name}"), |b| {
                b.iter(|| {
                    poses
                        .iter()
                        .map(|q| {
                            data.reset();
                            feasibility::wrench_margin(&robot, &free, kind, black_box(q), &mut data, &opts, &mut out)
                                .map_or(f64::NAN, |v| v.max(-1e9))
                        })
                        .sum::<f64>()
                })
            });
        }
        g.finish();
    }
}

criterion_group!(
    benches,
    single_cable,
    kinematics,
    general_robots,
    feasibility,
    scaling,
    many_cables
);
criterion_main!(benches);
