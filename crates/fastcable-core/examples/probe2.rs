#![allow(missing_docs, clippy::unwrap_used)]
use fastcable_core::*;
fn main() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q: Pose = [
        2.8513948917151444,
        -2.057899790041498,
        9.579719808572818,
        0.0907378841668171,
        -0.08986065184564547,
        0.06140782219547919,
    ];
    let ic = ik(&m, CableModel::Line, &q, &opts).unwrap();
    println!("T {:?}", ic.tension());
    let mut d = Data::new();
    let f = fk(&m, CableModel::Line, &ic.lengths, None, &mut d, &opts);
    println!("{f:?}");
}
