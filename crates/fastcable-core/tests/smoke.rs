#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]
use fastcable_core::*;

#[test]
fn smoke() {
    let m = Manipulator::fast();
    let opts = KinematicsOptions::default();
    let q = [0.0, 0.0, 8.4, 0.0, 0.0, 0.0];
    let il = ik_line(&m, &q).unwrap();
    println!("line {:?}", il);
    let ic = ik_catenary(&m, &q, &opts).unwrap();
    println!("cat {:?}", ic);
    let mut d = Data::new();
    let f = fk(&m, CableModel::Catenary, &ic.lengths, None, &mut d, &opts).unwrap();
    println!("fk cat(ik cat) {:?}", f);
    let f2 = fk(&m, CableModel::Catenary, &il.lengths, None, &mut d, &opts).unwrap();
    println!("fk cat(ik line) {:?}", f2);
    let f3 = fk(&m, CableModel::Line, &il.lengths, None, &mut d, &opts).unwrap();
    println!("fk line(ik line) {:?}", f3);
}
