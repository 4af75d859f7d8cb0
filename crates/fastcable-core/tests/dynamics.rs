//! Dynamics: the modes of one cable and of the robot, their convergence in
//! the segment count, and their errors.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::dynamics::{cable_modes, modes, ModeModel, ModeOptions};
use fastcable_core::*;
use nalgebra::Matrix3;

fn lengths(model: &Manipulator, q: &Pose) -> Vec<f64> {
    ik(model, CableModel::Catenary, q, &KinematicsOptions::default())
        .unwrap()
        .lengths
}

fn with_segments(segments: usize) -> ModeOptions {
    ModeOptions {
        segments: Some(segments),
        ..ModeOptions::default()
    }
}

/// The lumped model's frequencies and static equilibrium converge as
/// N^-2: each doubling of the segments cuts the change by about four.
#[test]
fn lumped_model_converges_at_second_order() {
    let model = Manipulator::fast();
    let q = [0.5, 0.3, 9.0, 0.02, 0.0, -0.01];
    let l = lengths(&model, &q);
    let mut data = Data::new(&model);
    let runs: Vec<_> = [10, 20, 40, 80]
        .iter()
        .map(|&s| modes(&model, ModeModel::Lumped, &q, &l, 8, &mut data, &with_segments(s)).unwrap())
        .collect();
    for w in runs.windows(3) {
        for k in 0..8 {
            let d1 = w[1].frequency_hz[k] - w[0].frequency_hz[k];
            let d2 = w[2].frequency_hz[k] - w[1].frequency_hz[k];
            let ratio = d1 / d2;
            assert!((3.5..4.5).contains(&ratio), "mode {k}: ratio {ratio}");
        }
        // The equilibrium tends to the catenary's pose q.
        let e1 = (w[1].pose[2] - q[2]).abs();
        let e2 = (w[2].pose[2] - q[2]).abs();
        assert!((3.5..4.5).contains(&(e1 / e2)), "statics ratio {}", e1 / e2);
    }
}

/// With the segments left free, the frequencies are converged to 1e-4.
#[test]
fn default_segments_converge() {
    let model = Manipulator::fast();
    let q = [0.0, 0.0, 8.4, 0.0, 0.0, 0.0];
    let l = lengths(&model, &q);
    let mut data = Data::new(&model);
    let m = modes(&model, ModeModel::Lumped, &q, &l, 6, &mut data, &ModeOptions::default()).unwrap();
    assert!(m.change < 1e-4);
    let finer = modes(
        &model,
        ModeModel::Lumped,
        &q,
        &l,
        6,
        &mut data,
        &with_segments(4 * m.segments),
    )
    .unwrap();
    for (a, b) in m.frequency_hz.iter().zip(&finer.frequency_hz) {
        assert!(((a - b) / b).abs() < 1e-4, "{a} vs {b}");
    }
}

/// Energy shares are shares, and the quasi-static modes carry all of
/// theirs in the platform.
#[test]
fn energy_shares_sum_to_one() {
    let model = Manipulator::fast();
    let q = [0.3, -0.6, 9.3, 0.01, 0.02, 0.0];
    let l = lengths(&model, &q);
    let mut data = Data::new(&model);
    let m = modes(&model, ModeModel::Lumped, &q, &l, 10, &mut data, &with_segments(16)).unwrap();
    for k in 0..10 {
        let cables: f64 = m.cable_energy[6 * k..6 * k + 6].iter().sum();
        assert!((m.platform_energy[k] + cables - 1.0).abs() < 1e-9);
    }
    for kind in [CableModel::Catenary, CableModel::Line] {
        // Each model's own lengths: the catenary's would leave the line model slack.
        let l = ik(&model, kind, &q, &KinematicsOptions::default()).unwrap().lengths;
        let qs = modes(
            &model,
            ModeModel::QuasiStatic(kind),
            &q,
            &l,
            6,
            &mut data,
            &ModeOptions::default(),
        )
        .unwrap();
        assert!(qs.platform_energy.iter().all(|&e| e == 1.0));
        assert!(qs.frequency_hz.windows(2).all(|w| w[0] <= w[1]));
    }
}

/// A model without inertia, bad inertias, negative damping and bad
/// counts are refused by name.
#[test]
fn bad_input_is_refused() {
    let fast = Manipulator::fast();
    let bare = Manipulator::new(fast.cables().to_vec(), fast.mass(), fast.gravity(), *fast.home()).unwrap();
    let q = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0];
    let l = lengths(&fast, &q);
    let mut data = Data::new(&fast);
    let named = |r: Result<_>| match r {
        Err(CableError::InvalidInput { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let m = modes(&bare, ModeModel::Lumped, &q, &l, 6, &mut data, &ModeOptions::default());
    assert_eq!(named(m.map(|_| ())), "inertia_kg_m2");
    for bad in [
        Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        Matrix3::from_diagonal_element(-1.0),
        Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        Matrix3::from_diagonal_element(f64::NAN),
    ] {
        assert_eq!(named(fast.clone().with_inertia(bad).map(|_| ())), "inertia");
    }
    let damped: Vec<_> = fast.cables().iter().map(|c| c.with_damping(-1.0)).collect();
    assert_eq!(named(Manipulator::new(damped, 213.0, 9.81, q).map(|_| ())), "damping");
    for n in [0, 7] {
        let r = modes(
            &fast,
            ModeModel::QuasiStatic(CableModel::Catenary),
            &q,
            &l,
            n,
            &mut data,
            &ModeOptions::default(),
        );
        assert_eq!(named(r.map(|_| ())), "n");
    }
    let r = modes(&fast, ModeModel::Lumped, &q, &l, 6, &mut data, &with_segments(1));
    assert_eq!(named(r.map(|_| ())), "segments");
    let r = cable_modes(
        10.0,
        0.0,
        10.1,
        Cable { ea: 1e6, w: 1.0 },
        0.0,
        3,
        &ModeOptions::default(),
    );
    assert_eq!(named(r.map(|_| ())), "gravity");
}

/// A taut level cable's out-of-plane modes are a string's, f_n = n / (2 L)
/// sqrt(H / mu), to the sag's small correction.
#[test]
fn a_taut_cable_is_a_string() {
    let cable = Cable { ea: 1e8, w: 1.0 };
    let m = cable_modes(10.0, 0.0, 10.001, cable, 9.81, 3, &ModeOptions::default()).unwrap();
    let h = m.forces.horizontal;
    let f1 = (h / (1.0 / 9.81)).sqrt() / 20.0;
    for (k, f) in m.out_of_plane_hz.iter().enumerate() {
        let want = (k + 1) as f64 * f1;
        assert!(((f - want) / want).abs() < 2e-3, "mode {k}: {f} vs {want}");
    }
}

/// Without damping or a moving winch the integrator keeps the energy of
/// a kicked robot; with axial damping it loses it.
#[test]
fn simulation_keeps_the_energy_without_damping() {
    use fastcable_core::dynamics::{SimOptions, Simulation};
    let model = Manipulator::fast();
    let q = [0.3, -0.2, 8.9, 0.01, 0.0, 0.0];
    let l = lengths(&model, &q);
    let kicked = [0.301, -0.2, 8.901, 0.01, 0.0005, 0.0];
    for which in [ModeModel::Lumped, ModeModel::QuasiStatic(CableModel::Catenary)] {
        let mut sim = Simulation::new(&model, which, &kicked, &[0.0; 6], &l, 8, false, &SimOptions::default()).unwrap();
        let e0 = sim.sample().energy;
        sim.advance(3.0, &l, &[0.0; 6]).unwrap();
        let s = sim.sample();
        assert!(((s.energy - e0) / e0).abs() < 1e-9, "{which:?}: {e0} -> {}", s.energy);
        assert!(s.pose.iter().zip(&q).all(|(a, b)| (a - b).abs() < 0.01));
    }
    let damped: Vec<_> = model.cables().iter().map(|c| c.with_damping(100.0)).collect();
    let damped = Manipulator::new(damped, model.mass(), model.gravity(), *model.home())
        .unwrap()
        .with_inertia(*model.inertia().unwrap())
        .unwrap();
    let mut sim = Simulation::new(
        &damped,
        ModeModel::Lumped,
        &kicked,
        &[0.0; 6],
        &l,
        8,
        false,
        &SimOptions::default(),
    )
    .unwrap();
    let e0 = sim.sample().energy;
    sim.advance(3.0, &l, &[0.0; 6]).unwrap();
    assert!(sim.sample().energy < e0 - 1e-3);
}

/// The trigonometric integrator follows a tight implicit run of the same
/// kicked quasi-static robot, in fewer steps, and is refused for lumped
/// cables.
#[test]
fn the_trigonometric_integrator_follows_the_implicit_one() {
    use fastcable_core::dynamics::{Integrator, SimOptions, Simulation};
    let model = Manipulator::fast();
    let q = [0.3, -0.2, 8.9, 0.01, 0.0, 0.0];
    let l = lengths(&model, &q);
    let kicked = [0.31, -0.2, 8.91, 0.01, 0.005, 0.0];
    let which = ModeModel::QuasiStatic(CableModel::Catenary);
    let trig = SimOptions {
        integrator: Integrator::Trigonometric,
        rtol: 1e-3,
        atol: 1e-6,
        max_step: 0.5,
        ..SimOptions::default()
    };
    let tight = SimOptions {
        rtol: 1e-10,
        atol: 1e-13,
        ..SimOptions::default()
    };
    let times: Vec<f64> = (1..=20).map(|i| f64::from(i) * 0.05).collect();
    let table: Vec<f64> = times.iter().flat_map(|_| l.iter().copied()).collect();
    let wrench = vec![[0.0; 6]; times.len()];
    let path = |opts: &SimOptions| {
        let mut sim = Simulation::new(&model, which, &kicked, &[0.0; 6], &l, 8, false, opts).unwrap();
        let mut out = Vec::new();
        sim.run(&times, &table, &wrench, |s| out.push(s.pose)).unwrap();
        (out, sim.steps().0)
    };
    let ((ours, steps), (theirs, tight_steps)) = (path(&trig), path(&tight));
    let worst = ours
        .iter()
        .zip(&theirs)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "{worst} m off a motion of about 1 cm");
    assert!(steps * 10 < tight_steps, "{steps} against {tight_steps}");
    let refused = Simulation::new(&model, ModeModel::Lumped, &kicked, &[0.0; 6], &l, 8, false, &trig);
    assert!(matches!(
        refused,
        Err(CableError::InvalidInput { name: "integrator", .. })
    ));
}

#[test]
fn a_controller_in_the_loop_holds_its_lengths_to_the_next_time() {
    use fastcable_core::dynamics::{Integrator, Sample, SimOptions, Simulation};
    let model = Manipulator::fast();
    let home = *model.home();
    let l = lengths(&model, &home);
    let kicked = [home[0] + 1e-3, home[1], home[2] + 1e-3, 0.0, 0.0, 0.0];
    let which = ModeModel::QuasiStatic(CableModel::Catenary);
    let opts = SimOptions {
        integrator: Integrator::Trigonometric,
        rtol: 1e-3,
        atol: 1e-6,
        max_step: 0.5,
        ..SimOptions::default()
    };
    let times: Vec<f64> = (1..=30).map(|i| f64::from(i) * 0.01).collect();
    let wrench: Vec<[f64; 6]> = times.iter().map(|&t| [0.0, 0.0, -50.0 * t, 0.0, 0.0, 0.0]).collect();
    // Pays cable 0 out 1 mm per 10 ms step from 0.1 s on.
    let law = |s: &Sample| {
        let mut out = l.clone();
        out[0] += 1e-3 * ((s.t - 0.1) / 0.01).round().max(0.0);
        out
    };
    let fresh = || Simulation::new(&model, which, &kicked, &[0.0; 6], &l, 8, false, &opts).unwrap();
    let mut sim = fresh();
    let mut ours: Vec<Sample> = Vec::new();
    let commanded = sim
        .run_controlled(&times, &wrench, |s| Ok::<_, CableError>(law(s)), |s| ours.push(s))
        .unwrap();
    // The same zero-order hold, step by step: each time reached under the
    // last command, then the command set with no time passing.
    let mut by_hand = fresh();
    let mut theirs = Vec::new();
    let mut held = l.clone();
    for (&t, w) in times.iter().zip(&wrench) {
        by_hand.run(&[t], &held, &[*w], |s| theirs.push(s)).unwrap();
        held = law(theirs.last().unwrap());
        by_hand.run(&[t], &held, &[*w], |_| {}).unwrap();
    }
    assert_eq!(ours, theirs);
    assert_eq!(commanded.len(), times.len() * l.len());
    assert!((commanded[commanded.len() - l.len()] - (l[0] + 0.02)).abs() < 1e-12);
    // The paid-out cable's tension falls as its length grows.
    assert!(ours[29].tension_platform[0] < ours[5].tension_platform[0] - 100.0);

    // The controller's own failure ends the run as it is; a wrong number
    // of lengths is refused by name.
    #[derive(Debug, PartialEq)]
    enum Failure {
        Controller,
        Run(CableError),
    }
    impl From<CableError> for Failure {
        fn from(e: CableError) -> Self {
            Self::Run(e)
        }
    }
    let failed = fresh().run_controlled(
        &times,
        &wrench,
        |s| {
            if s.t > 0.05 {
                Err(Failure::Controller)
            } else {
                Ok(l.clone())
            }
        },
        |_| {},
    );
    assert_eq!(failed, Err(Failure::Controller));
    let short = fresh().run_controlled(&times, &wrench, |_| Ok::<_, CableError>(vec![20.0; 5]), |_| {});
    assert!(matches!(short, Err(CableError::InvalidInput { name: "lengths", .. })));
    let unmatched = fresh().run_controlled(&times, &wrench[1..], |_| Ok::<_, CableError>(l.clone()), |_| {});
    assert!(matches!(
        unmatched,
        Err(CableError::InvalidInput { name: "wrench", .. })
    ));
}
