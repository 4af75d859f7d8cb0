//! The FAST 40 m ring-down of `benches/bench_dynamics.py`, in Rust alone,
//! for profiling the integrator: `ringdown MODEL REPEATS [RTOL]`, MODEL
//! `lumped` (40 segments a cable), `catenary` (quasi-static cables) or
//! `trigonometric` (quasi-static cables, the trigonometric integrator at
//! RTOL, default 0.01, atol RTOL / 1000). Prints the
//! median and the fastest wall time of a 5 s run sampled every 10 ms, its steps, rejected
//! steps and Newton iterations.

use std::process::ExitCode;
use std::time::Instant;

use fastcable_core::dynamics::{Integrator, ModeModel, SimOptions, Simulation};
use fastcable_core::{ik, CableModel, KinematicsOptions, Manipulator};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let mut opts = SimOptions::default();
    let which = match args.get(1).map(String::as_str) {
        Some("lumped") => ModeModel::Lumped,
        Some("catenary") => ModeModel::QuasiStatic(CableModel::Catenary),
        Some("trigonometric") => {
            opts.integrator = Integrator::Trigonometric;
            opts.rtol = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.01);
            opts.atol = opts.rtol * 1e-3;
            opts.max_step = 0.5;
            ModeModel::QuasiStatic(CableModel::Catenary)
        }
        _ => {
            eprintln!("usage: ringdown lumped|catenary|trigonometric [REPEATS] [RTOL]");
            return ExitCode::FAILURE;
        }
    };
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let m = Manipulator::fast();
    let home = *m.home();
    let Ok(sol) = ik::ik(&m, CableModel::Catenary, &home, &KinematicsOptions::default()) else {
        eprintln!("IK failed at the home pose");
        return ExitCode::FAILURE;
    };
    let mut start = home;
    start[0] += 1e-3;
    start[2] += 1e-3;
    let times: Vec<f64> = (0..=500).map(|i| f64::from(i) * 0.01).collect();
    let lengths: Vec<f64> = times.iter().flat_map(|_| sol.lengths.iter().copied()).collect();
    let wrench = vec![[0.0; 6]; times.len()];
    let mut walls = Vec::new();
    for _ in 0..repeats {
        let t0 = Instant::now();
        let run = Simulation::new(&m, which, &start, &[0.0; 6], &sol.lengths, 40, false, &opts)
            .and_then(|mut sim| sim.run(&times, &lengths, &wrench, |_| {}).map(|()| sim));
        walls.push(t0.elapsed().as_secs_f64());
        match run {
            Ok(sim) if walls.len() == repeats => {
                walls.sort_by(f64::total_cmp);
                let wall = walls[walls.len() / 2];
                let (steps, rejected) = sim.steps();
                println!(
                    "median {:.2} ms ({:.0}x real time), fastest {:.2} ms; {steps} steps, {rejected} rejected, {} Newton iterations",
                    wall * 1e3,
                    5.0 / wall,
                    walls[0] * 1e3,
                    sim.iterations()
                );
            }
            Ok(_) => {}
            Err(e) => {
                eprintln!("the run failed: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
