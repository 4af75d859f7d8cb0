//! Single-cable tests: limits, symmetry, the Jacobian, hard geometries.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use approx::assert_relative_eq;
use fastcable_core::catenary::{self, evaluate, shape, solve, Cable, EndForces, SolverOptions};
use fastcable_core::CableError;
use proptest::prelude::*;

const FAST: Cable = Cable {
    ea: 8.0425e6,
    w: 0.5145 * 9.81,
};

fn opts() -> SolverOptions {
    SolverOptions::default()
}

/// FAST-like spans: 12-22 m, heights -2..12 m, l0 from 0.2 % below to 5 % above the chord.
fn fast_case() -> impl Strategy<Value = (f64, f64, f64)> {
    (12.0..22.0f64, -2.0..12.0f64, -2e-3..5e-2f64).prop_map(|(l, h, k)| (l, h, l.hypot(h) * (1.0 + k)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn solve_closes_the_geometry((l, h, l0) in fast_case()) {
        let s = solve(l, h, l0, FAST, None, &opts()).unwrap();
        let (ls, hs) = shape(s.forces, l0, FAST).unwrap();
        prop_assert!((ls - l).abs() < 1e-9 && (hs - h).abs() < 1e-9);
        prop_assert!(s.forces.horizontal > 0.0);
        prop_assert!(s.iterations <= 10, "{} iterations", s.iterations);
    }

    /// The refined guess (inextensible catenary under the mean stretch) is
    /// close enough that one Newton step closes FAST's working cables to
    /// the 1e-12 tolerance: the end forces span the workspace's 1st
    /// percentile of H and up, every V_A it takes, and all cable lengths.
    #[test]
    fn working_cables_converge_in_one_newton_step(
        hf in 400.0..1600.0f64, va in -50.0..650.0f64, l0 in 19.5..27.7f64,
    ) {
        let f = EndForces { horizontal: hf, vertical_a: va };
        let (l, h) = shape(f, l0, FAST).unwrap();
        let s = solve(l, h, l0, FAST, None, &opts()).unwrap();
        prop_assert_eq!(s.iterations, 1);
        prop_assert!((s.forces.horizontal - hf).abs() < 1e-8 * hf);
        prop_assert!((s.forces.vertical_a - va).abs() < 1e-8 * hf);
    }

    /// The compliance matrix equals central differences of the shape map.
    #[test]
    fn compliance_matches_central_differences((l, h, l0) in fast_case()) {
        let f = solve(l, h, l0, FAST, None, &opts()).unwrap().forces;
        let ev = evaluate(f, l0, FAST);
        let dh = 1e-6 * f.horizontal.abs().max(1.0);
        let at = |hf: f64, va: f64| evaluate(EndForces { horizontal: hf, vertical_a: va }, l0, FAST);
        let (p, m) = (at(f.horizontal + dh, f.vertical_a), at(f.horizontal - dh, f.vertical_a));
        let (pv, mv) = (at(f.horizontal, f.vertical_a + dh), at(f.horizontal, f.vertical_a - dh));
        let fd = [
            [(p.span - m.span) / (2.0 * dh), (pv.span - mv.span) / (2.0 * dh)],
            [(p.height - m.height) / (2.0 * dh), (pv.height - mv.height) / (2.0 * dh)],
        ];
        let scale = ev.compliance[0][0].abs().max(ev.compliance[1][1].abs());
        for i in 0..2 {
            for j in 0..2 {
                prop_assert!((ev.compliance[i][j] - fd[i][j]).abs() < 1e-6 * scale);
            }
        }
        // and d(L, h)/d l0
        let dl = 1e-6 * l0;
        let (pl, ml) = (evaluate(f, l0 + dl, FAST), evaluate(f, l0 - dl, FAST));
        prop_assert!((ev.d_length[0] - (pl.span - ml.span) / (2.0 * dl)).abs() < 1e-6);
        prop_assert!((ev.d_length[1] - (pl.height - ml.height) / (2.0 * dl)).abs() < 1e-6);
    }

    /// Swapping the ends mirrors the forces: H' = H, V_A' = -V_B.
    #[test]
    fn mirror_symmetry((l, h, l0) in fast_case()) {
        let a = solve(l, h, l0, FAST, None, &opts()).unwrap().forces;
        let b = solve(l, -h, l0, FAST, None, &opts()).unwrap().forces;
        assert_relative_eq!(a.horizontal, b.horizontal, max_relative = 1e-9);
        assert_relative_eq!(b.vertical_a, -(a.vertical_a + FAST.w * l0), epsilon = 1e-7 * a.horizontal);
    }

    /// The potential from the end-point map's evaluation equals the one
    /// that takes its own logarithm, at any forces (V_A of either sign and
    /// V changing sign along the cable) and any end points.
    #[test]
    fn evaluated_potential_is_the_potential(
        hf in 1.0..2000.0f64, va in -800.0..650.0f64, l0 in 5.0..30.0f64, l in 5.0..25.0f64, h in -5.0..12.0f64,
    ) {
        let f = EndForces { horizontal: hf, vertical_a: va };
        let direct = catenary::potential(f, l0, l, h, FAST);
        let evaluated = catenary::potential_evaluated(f, l0, l, h, FAST, &evaluate(f, l0, FAST));
        let scale = (hf + va.abs() + FAST.w * l0) * (l0 + l + h.abs());
        prop_assert!((direct - evaluated).abs() <= 1e-13 * scale, "{direct} vs {evaluated}");
    }

    /// A warm start from a nearby solution gives the same answer, to the
    /// solver's tolerance: both close the geometry within it, so their
    /// forces differ by at most the compliance's inverse applied to twice
    /// that tolerance (taut cables make H steep in the geometry: 0.2 %
    /// stretch moves H by ~1e-6 N per 1e-12 m).
    #[test]
    fn warm_start_agrees((l, h, l0) in fast_case(), dl in -0.05..0.05f64) {
        let cold = solve(l, h, l0, FAST, None, &opts()).unwrap().forces;
        let near = solve(l + dl, h, l0, FAST, None, &opts()).unwrap().forces;
        let warm = solve(l, h, l0, FAST, Some(near), &opts()).unwrap().forces;
        let chord = l.hypot(h);
        let tol = opts().tolerance * chord + 8.0 * f64::EPSILON * l0.max(chord);
        let [[a, b], [_, d]] = evaluate(cold, l0, FAST).compliance;
        let (dh, dv) = (warm.horizontal - cold.horizontal, warm.vertical_a - cold.vertical_a);
        let geometry_gap = (a * dh + b * dv).hypot(b * dh + d * dv);
        prop_assert!(geometry_gap <= 2.0 * tol, "cold {cold:?} warm {warm:?}: {geometry_gap:e} m");
    }
}

#[test]
fn weightless_cable_is_the_elastic_line() {
    let light = Cable { ea: FAST.ea, w: 1e-9 };
    let (l, h) = (18.0, 7.0);
    let chord = f64::hypot(l, h);
    let l0 = chord / (1.0 + 1000.0 / FAST.ea);
    let f = solve(l, h, l0, light, None, &opts()).unwrap().forces;
    let t = fastcable_core::line::line_tension(chord, l0, FAST.ea);
    assert_relative_eq!(f.horizontal, t * l / chord, max_relative = 1e-6);
    assert_relative_eq!(f.vertical_a, t * h / chord, max_relative = 1e-6);
}

#[test]
fn stiff_cable_is_the_inextensible_catenary() {
    // Inextensible: sqrt(l0^2 - h^2) = (2H/w) sinh(w L / (2H)).
    let stiff = Cable { ea: 1e16, w: FAST.w };
    let (l, h, l0) = (20.0, 8.0, 22.0);
    let f = solve(l, h, l0, stiff, None, &opts()).unwrap().forces;
    let lhs = (l0 * l0 - h * h).sqrt();
    let rhs = 2.0 * f.horizontal / stiff.w * (stiff.w * l / (2.0 * f.horizontal)).sinh();
    assert_relative_eq!(lhs, rhs, max_relative = 1e-10);
}

#[test]
fn vertical_cable_in_closed_form() {
    // Taut: V_A from the stretch alone.
    let f = solve(0.0, 10.01, 10.0, FAST, None, &opts()).unwrap().forces;
    assert_eq!(f.horizontal, 0.0);
    let (l, h) = shape(f, 10.0, FAST).unwrap();
    assert_eq!(l, 0.0);
    assert_relative_eq!(h, 10.01, epsilon = 1e-12);
    // Folded: the lower end below the bottom of the loop.
    let f = solve(0.0, 2.0, 10.0, FAST, None, &opts()).unwrap().forces;
    assert!(f.vertical_a < 0.0 && f.vertical_a + FAST.w * 10.0 > 0.0);
    assert_relative_eq!(shape(f, 10.0, FAST).unwrap().1, 2.0, epsilon = 1e-12);
}

#[test]
fn near_vertical_slack_end_converges() {
    for (l, h, l0) in [(1e-4, 9.6, 9.6), (1e-3, -9.6, 9.6), (1e-6, 0.5, 0.5)] {
        let s = solve(l, h, l0, FAST, None, &opts()).unwrap();
        assert!(s.residual <= 1e-9, "{l} {h} {l0}: {}", s.residual);
    }
}

#[test]
fn bad_input_names_the_argument() {
    let cases = [
        (f64::NAN, 1.0, 1.0, FAST, "span"),
        (-1.0, 1.0, 1.0, FAST, "span"),
        (1.0, f64::INFINITY, 1.0, FAST, "height"),
        (1.0, 1.0, 0.0, FAST, "l0"),
        (1.0, 1.0, 1.0, Cable { ea: -1.0, w: 1.0 }, "ea"),
        (1.0, 1.0, 1.0, Cable { ea: 1.0, w: 0.0 }, "w"),
        (0.0, 0.0, 1.0, FAST, "span"),
    ];
    for (l, h, l0, c, name) in cases {
        match solve(l, h, l0, c, None, &opts()) {
            Err(CableError::InvalidInput { name: n, .. }) => assert_eq!(n, name),
            other => panic!("expected InvalidInput({name}), got {other:?}"),
        }
    }
}

#[test]
fn one_iteration_is_not_enough_and_says_so() {
    let o = SolverOptions {
        max_iterations: 1,
        ..SolverOptions::default()
    };
    match solve(19.5, 9.6, 23.0, FAST, None, &o) {
        Err(CableError::NotConverged { iterations, residual }) => {
            assert_eq!(iterations, 1);
            assert!(residual > 0.0);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn profile_runs_from_a_to_b() {
    let f = solve(19.5, 9.6, 21.9, FAST, None, &opts()).unwrap().forces;
    let p = catenary::profile(f, 21.9, FAST, 50).unwrap();
    assert_eq!(p[0], [0.0, 0.0]);
    assert_relative_eq!(p[49][0], 19.5, epsilon = 1e-9);
    assert_relative_eq!(p[49][1], 9.6, epsilon = 1e-9);
    // It sags below the chord.
    assert!(p[25][1] < 9.6 * p[25][0] / 19.5);
}
