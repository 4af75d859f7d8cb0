#![allow(missing_docs, clippy::unwrap_used)]
use fastcable_core::*;
fn main() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [1.2, -0.7, 8.9, 0.02, -0.03, 0.01];
    let ic = ik(&m, CableModel::Line, &q, &opts).unwrap();
    let mut acc = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..100000 {
        let mut d = Data::new();
        let f = fk(&m, CableModel::Line, &ic.lengths, None, &mut d, &opts).unwrap();
        acc += f.pose[0];
    }
    println!("{acc} {:?}", t.elapsed() / 100000);
    let t = std::time::Instant::now();
    let mut x = 1.0f64;
    for i in 0..10_000_000 {
        x = (x + i as f64 * 1e-9).ln_1p() + 1.0;
    }
    println!("{x} ln1p {:?}", t.elapsed() / 10_000_000);
}
