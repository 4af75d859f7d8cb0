#![allow(missing_docs, clippy::unwrap_used)]
use fastcable_core::*;
fn main() {
    let cable = Cable {
        ea: 8.0425e6,
        w: 0.5145 * 9.81,
    };
    let o = SolverOptions::default();
    let s = catenary::solve(19.57, 9.6, 21.805, cable, None, &o).unwrap();
    println!("{s:?}");
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [1.2, -0.7, 8.9, 0.02, -0.03, 0.01];
    let ic = ik(&m, CableModel::Catenary, &q, &opts).unwrap();
    println!("ik its {}", ic.iterations);
    let mut d = Data::new();
    let f = fk(&m, CableModel::Catenary, &ic.lengths, None, &mut d, &opts).unwrap();
    println!(
        "fk its {} res {} err {:e}",
        f.iterations,
        f.residual,
        (f.pose[0] - q[0]).abs()
    );
    let f = fk(&m, CableModel::Line, &ic.lengths, None, &mut d, &opts).unwrap();
    println!("fk line its {} res {}", f.iterations, f.residual);
}
