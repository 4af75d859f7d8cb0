#![allow(missing_docs, clippy::unwrap_used)]
use fastcable_core::*;
fn main() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [
        2.0819444783852257,
        -2.1256138432880682,
        9.779116566614684,
        0.12576547648393385,
        -0.04376269055309161,
        0.07161438005404383,
    ];
    let ic = ik(&m, CableModel::Line, &q, &opts).unwrap();
    let mut d = Data::new();
    let f = fk(&m, CableModel::Line, &ic.lengths, None, &mut d, &opts);
    println!("{f:?}");
}
