//! The schema reader on the shipped model files and on broken copies of
//! them: every shipped file reads, and every refusal names its field.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fastcable_core::model_file::{self, ModelFileError};
use fastcable_core::Manipulator;

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/fastcable/data/models");

fn shipped(name: &str) -> String {
    std::fs::read_to_string(format!("{MODELS}/{name}.toml")).expect("a shipped model file")
}

#[test]
fn every_shipped_model_reads() {
    for entry in std::fs::read_dir(MODELS).expect("the models folder") {
        let path = entry.expect("an entry").path();
        let text = std::fs::read_to_string(&path).expect("a model file");
        let file = model_file::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let m = file.model.n_cables();
        assert!(m >= 6);
        assert_eq!(file.attachment.len(), m);
        for (c, &j) in file.model.cables().iter().zip(&file.attachment) {
            let p = file.platform_points[j];
            assert_eq!([c.attachment.x, c.attachment.y, c.attachment.z], p);
        }
    }
}

#[test]
fn the_fast_layout_is_that_of_eqs_18_and_19() {
    let file = model_file::from_toml(&shipped("fast-40m")).expect("fast-40m reads");
    assert_eq!(file.attachment, [0, 0, 1, 1, 2, 2]);
    assert_eq!(file.platform_points.len(), 3);
    let fast = Manipulator::fast();
    for (a, b) in fast.cables().iter().zip(file.model.cables()) {
        assert_eq!(a.anchor, b.anchor);
        assert_eq!(a.attachment, b.attachment);
    }
    let b = file.model.cables()[1].anchor;
    approx::assert_relative_eq!(b.x, 20.0 * (std::f64::consts::PI / 3.0).cos(), max_relative = 1e-15);
    approx::assert_relative_eq!(b.z, 18.0);
    assert!(file.model.inertia().is_some());
    assert_eq!(file.model.ground(), 0.0);
}

#[test]
fn per_cable_tables_override_the_defaults() {
    let text = shipped("cogiro");
    let file = model_file::from_toml(&text).expect("cogiro reads");
    assert_eq!(file.attachment, (0..8).collect::<Vec<_>>());
    assert!(file.model.has_pulleys());
}

/// The error of fast-40m's text with `old` replaced by `new`.
fn broken(old: &str, new: &str) -> ModelFileError {
    let text = shipped("fast-40m");
    assert!(text.contains(old), "{old:?} is not in fast-40m.toml");
    match model_file::from_toml(&text.replacen(old, new, 1)) {
        Ok(_) => panic!("{old:?} -> {new:?} read"),
        Err(e) => e,
    }
}

#[test]
fn refusals_name_the_field() {
    for (old, new, field) in [
        ("mass_kg = 213.0", "mass_kg = 213.0\ncolour = 3", "platform.colour"),
        ("mass_kg = 213.0", "mass_kg = \"213\"", "platform.mass_kg"),
        ("mass_kg = 213.0", "mass_kg = -1.0", "platform.mass_kg"),
        ("mass_kg = 213.0", "", "platform.mass_kg"),
        ("mass_kg = 213.0", "mass_kg = nan", "platform.mass_kg"),
        ("[solver]", "[pulleys]\nradius_m = 0.1\n\n[solver]", "pulleys"),
        (
            "gravity_m_per_s2 = 9.81",
            "gravity_m_per_s2 = 0",
            "environment.gravity_m_per_s2",
        ),
        ("home_pose = [", "home_pose = [1.0, ", "solver.home_pose"),
        ("[towers]", "[towers]\nfoo = 1", "towers.foo"),
    ] {
        let msg = broken(old, new).to_string();
        assert!(msg.contains(field), "{old:?} -> {new:?}: {msg}");
    }
}

#[test]
fn a_value_is_shown_as_given_and_a_missing_one_as_missing() {
    let msg = broken("mass_kg = 213.0", "mass_kg = \"heavy\"").to_string();
    assert_eq!(msg, "field platform.mass_kg = \"heavy\": must be a number");
    let msg = broken("mass_kg = 213.0", "").to_string();
    assert_eq!(msg, "field platform.mass_kg: missing");
}

#[test]
fn conflicting_and_impossible_cables_are_refused() {
    // Both ways of giving a cable's stiffness, or a limit below the other.
    let e = broken("[cable]", "[cable]\nea_n = 1e6");
    assert!(e.to_string().contains("not both"), "{e}");
    let e = broken("[cable]", "[cable]\ntension_min_n = 10.0\ntension_max_n = 5.0");
    assert!(e.to_string().contains("cable.tension_max_n"), "{e}");
    let e = broken("[cable]", "[cable]\npulley = { radius = 0.1 }");
    assert!(e.to_string().contains("cable.pulley"), "{e}");
    // A layout given twice.
    let e = broken(
        "[towers]",
        "[[cables]]\nanchor_m = [0, 0, 1]\nattachment_m = [0, 0, 0]\n\n[towers]",
    );
    assert!(e.to_string().contains("not both"), "{e}");
}

#[test]
fn an_inertia_must_be_symmetric_positive_definite() {
    let text = shipped("fast-40m");
    let line = text
        .lines()
        .find(|l| l.starts_with("inertia_kg_m2"))
        .expect("fast-40m has an inertia");
    for (bad, why) in [
        ("[[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]", "symmetric"),
        ("[1.0, -1.0, 1.0]", "positive definite"),
        ("[1.0, 1.0]", "3x3"),
        ("[1.0, inf, 1.0]", "finite"),
    ] {
        let e = model_file::from_toml(&text.replacen(line, &format!("inertia_kg_m2 = {bad}"), 1))
            .err()
            .unwrap_or_else(|| panic!("{bad} read"));
        let msg = e.to_string();
        assert!(
            msg.contains("platform.inertia_kg_m2") && msg.contains(why),
            "{bad}: {msg}"
        );
    }
}

#[test]
fn text_that_is_not_toml_is_refused_as_such() {
    assert!(matches!(model_file::from_toml("[towers"), Err(ModelFileError::Toml(_))));
}
