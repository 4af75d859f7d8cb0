//! The FAST 40 m single-pose paths of the criterion benches, one of them N
//! times: `ir_paths PATH N`. `benches/ab_ir.sh` runs it under callgrind for
//! two commits, where instruction counts compare exactly what wall-clock
//! medians on a shared machine cannot.

use std::hint::black_box;
use std::process::ExitCode;

use fastcable_core::{
    catenary, fk, ik, Cable, CableModel, Data, FkSolution, IkSolution, KinematicsOptions, Manipulator, Pose,
};

/// The paths, by the names `benches/ab_ir.sh` prints.
const PATHS: [&str; 6] = [
    "catenary_solve",
    "ik_catenary",
    "ik_line",
    "fk_default",
    "fk_trajectory",
    "fk_line",
];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let (Some(path), Some(Ok(n))) = (args.get(1), args.get(2).map(|s| s.parse::<usize>())) else {
        eprintln!("usage: ir_paths PATH N, PATH one of {PATHS:?}");
        return ExitCode::FAILURE;
    };
    if !PATHS.contains(&path.as_str()) {
        eprintln!("unknown path {path:?}: one of {PATHS:?}");
        return ExitCode::FAILURE;
    }
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [1.2, -0.7, 8.9, 0.02, -0.03, 0.01];
    let near: Pose = [1.19, -0.69, 8.91, 0.021, -0.031, 0.011];
    let (Ok(cat), Ok(line)) = (
        ik::ik(&m, CableModel::Catenary, &q, &opts),
        ik::ik(&m, CableModel::Line, &q, &opts),
    ) else {
        eprintln!("the benches' pose does not solve");
        return ExitCode::FAILURE;
    };
    let (lc, ll) = (cat.lengths, line.lengths);
    let mut data = Data::new(&m);
    let mut ik_out = IkSolution::new(&m);
    let mut fk_out = FkSolution::new(&m);
    let cable = Cable {
        ea: 8.0425e6,
        w: 0.5145 * 9.81,
    };
    let copts = catenary::SolverOptions::default();
    let mut failed = 0_usize;
    for _ in 0..n {
        let ok = match path.as_str() {
            "catenary_solve" => {
                catenary::solve(black_box(19.57), black_box(9.6), black_box(21.805), cable, None, &copts).is_ok()
            }
            "ik_catenary" => {
                ik::ik_into(&m, CableModel::Catenary, black_box(&q), &mut data, &opts, &mut ik_out).is_ok()
            }
            "ik_line" => ik::ik_into(&m, CableModel::Line, black_box(&q), &mut data, &opts, &mut ik_out).is_ok(),
            "fk_default" => {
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
                .is_ok()
            }
            "fk_trajectory" => {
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
                .is_ok()
            }
            _ => {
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
                .is_ok()
            }
        };
        failed += usize::from(!ok);
    }
    if failed > 0 {
        eprintln!("{failed} of {n} calls failed");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
