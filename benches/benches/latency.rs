//! Single-call latency of the FAST 40 m solvers along a trajectory, in Rust:
//! each call timed on its own, beside a control payload of fixed work.
//!
//! The trajectory is `bench_realtime.py`'s Lissajous path over the default
//! workspace (10^5 poses, steps of about 1 cm). Per call, as a control loop
//! makes them with one scratch state:
//!
//! * catenary IK of the pose;
//! * catenary FK of the pose's lengths from the previous answer (its warm
//!   start kept);
//!
//! and the control: a fixed arithmetic loop calibrated to the FK's median.
//! The control's work is the same every call, so its tail is what the
//! machine (interrupts, preemption, frequency) adds to any call of that
//! length; the solvers' tails against it tell their own variation apart.
//!
//!     cargo bench -p fastcable-benches --bench latency
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::time::Instant;

use fastcable_core::{fk, ik, CableModel, Data, FkSolution, IkSolution, KinematicsOptions, Manipulator, Pose};

/// `n` poses along a Lissajous path over FAST's default workspace.
fn trajectory(n: usize) -> Vec<Pose> {
    let turns = n as f64 / 4000.0;
    (0..n)
        .map(|k| {
            let t = k as f64 / (n - 1) as f64;
            let x = 1.5 * (2.0 * std::f64::consts::PI * turns * t).sin();
            let y = 1.2 * (2.0 * std::f64::consts::PI * 1.3 * turns * t).sin();
            let r = x.hypot(y);
            let rc = (2.0f64.powi(2) + 0.3f64.powi(2)) / (2.0 * 0.3);
            let z = 8.4 + rc - (rc * rc - r * r).sqrt() + 0.3;
            let tilt = -6.0f64.to_radians() * r / 2.0;
            let phi = y.atan2(x);
            [x, y, z, -tilt * phi.sin(), tilt * phi.cos(), 0.0]
        })
        .collect()
}

/// p50, p99, p99.9 and the maximum of `ns`, in µs.
fn percentiles(ns: &mut [u64]) -> [f64; 4] {
    ns.sort_unstable();
    let at = |p: f64| ns[((ns.len() - 1) as f64 * p).round() as usize] as f64 * 1e-3;
    [at(0.5), at(0.99), at(0.999), at(1.0)]
}

/// A fixed amount of arithmetic: `rounds` dependent multiply-adds.
fn payload(rounds: u32) -> f64 {
    let mut x = black_box(0.5f64);
    for _ in 0..rounds {
        x = x.mul_add(0.999_999, 1e-7);
    }
    x
}

fn main() {
    // `cargo bench` passes its own flags; a number among them is the count.
    let n: usize = std::env::args().skip(1).find_map(|v| v.parse().ok()).unwrap_or(100_000);
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let poses = trajectory(n);
    let mut data = Data::new(&m);
    let mut ik_out = IkSolution::new(&m);
    let mut fk_out = FkSolution::new(&m);
    let lengths: Vec<Vec<f64>> = poses
        .iter()
        .map(|q| {
            ik::ik_into(&m, CableModel::Catenary, q, &mut data, &opts, &mut ik_out).expect("IK of the path");
            ik_out.lengths.clone()
        })
        .collect();
    let (mut ik_ns, mut fk_ns, mut control_ns) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut ik_its, mut fk_its) = (Vec::with_capacity(n), Vec::with_capacity(n));
    // Two passes, the first to warm the caches and the branch predictors.
    for pass in 0..2 {
        ik_ns.clear();
        fk_ns.clear();
        ik_its.clear();
        fk_its.clear();
        data.reset();
        let mut previous = poses[0];
        for (q, l) in poses.iter().zip(&lengths) {
            let t0 = Instant::now();
            ik::ik_into(&m, CableModel::Catenary, black_box(q), &mut data, &opts, &mut ik_out).expect("IK");
            let t1 = Instant::now();
            fk::fk_into(
                &m,
                CableModel::Catenary,
                black_box(l),
                Some(&previous),
                &mut data,
                &opts,
                &mut fk_out,
            )
            .expect("FK");
            let t2 = Instant::now();
            previous = fk_out.pose;
            if pass == 1 {
                ik_ns.push((t1 - t0).as_nanos() as u64);
                fk_ns.push((t2 - t1).as_nanos() as u64);
                ik_its.push(ik_out.iterations);
                fk_its.push(fk_out.iterations);
            }
        }
    }
    let fk = percentiles(&mut fk_ns.clone());
    // The control payload's rounds for the FK's median.
    let mut rounds = 1000u32;
    loop {
        let t = Instant::now();
        for _ in 0..1000 {
            black_box(payload(rounds));
        }
        let each = t.elapsed().as_secs_f64() * 1e6 / 1000.0;
        if (each - fk[0]).abs() <= 0.02 * fk[0] || rounds > 1 << 24 {
            break;
        }
        rounds = (f64::from(rounds) * fk[0] / each).max(1.0) as u32;
    }
    for _ in 0..n {
        let t = Instant::now();
        black_box(payload(rounds));
        control_ns.push(t.elapsed().as_nanos() as u64);
    }
    println!("FAST 40 m, {n} trajectory calls, one thread: latency per call (µs)");
    println!(
        "{:40} {:>7} {:>7} {:>7} {:>8} {:>10}",
        "", "p50", "p99", "p99.9", "max", "p99.9/p50"
    );
    for (name, ns) in [
        ("catenary IK", &mut ik_ns),
        ("catenary FK from the previous answer", &mut fk_ns),
        ("control: fixed work of the FK's median", &mut control_ns),
    ] {
        let [p50, p99, p999, max] = percentiles(ns);
        println!("{name:40} {p50:7.2} {p99:7.2} {p999:7.2} {max:8.1} {:9.2}x", p999 / p50);
    }
    let max = |v: &[u32]| v.iter().copied().max().unwrap_or(0);
    let median = |v: &[u32]| {
        let mut s = v.to_vec();
        s.sort_unstable();
        s[s.len() / 2]
    };
    println!(
        "Newton iterations per call: IK median {} max {}; FK median {} max {}",
        median(&ik_its),
        max(&ik_its),
        median(&fk_its),
        max(&fk_its)
    );
}
