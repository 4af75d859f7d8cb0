//! Model files: the schema of docs/spec.md, "General robots", read and
//! checked field by field into a core model. This is the schema's one
//! reader: the Python package hands it its dicts and files as TOML tables.
//!
//! The sections:
//! - `[platform]`: `mass_kg`, `inertia_kg_m2` (three moments or a
//!   symmetric 3x3; none for a model without dynamics) and `radius_m` for
//!   the parametric layout;
//! - the cables, in one of three layouts: the parametric FAST one of eqs.
//!   18-19 (`[towers]` `radius_m` and `height_m` with the platform's
//!   radius), `[geometry]` (`towers`, `platform_points`, `attachment`) or
//!   `[[cables]]` tables (`anchor_m`, `attachment_m` and any `[cable]` key
//!   for that cable);
//! - `[cable]`, the defaults of every cable: `ea_n`, or `diameter_m` with
//!   `youngs_modulus_pa`; `weight_n_per_m` or `density_kg_per_m`;
//!   `tension_min_n` (default 0), `tension_max_n` (default none),
//!   `pulley = { radius_m }` (default none), `damping_n_s` (default 0);
//! - `[environment]`: `gravity_m_per_s2` and `ground_z_m` (default none);
//! - `[solver]`: `home_pose`, where FK starts without a guess;
//! - `[model]`, `[workspace]` and `[calibration]`, checked for their keys
//!   and read by others (the file's name and source, the study's
//!   workspace, what a calibration fitted).
//!
//! Unknown sections and keys, wrong types and impossible values are
//! refused with the field's name and value.

mod cable;
mod fields;
mod layout;

use nalgebra::{Matrix3, Vector3};
use toml::{Table, Value};

use crate::error::CableError;
use crate::model::Manipulator;
use cable::{Keys, CABLE_KEYS};
use fields::{entry, fail, number, section_array, Read};
use layout::Layout;

/// Why a model file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelFileError {
    /// Not TOML.
    #[error("not valid TOML: {0}")]
    Toml(String),
    /// A section the schema does not have.
    #[error("unknown section {section:?} (known: {known})")]
    UnknownSection {
        /// The section's name.
        section: String,
        /// The schema's sections.
        known: String,
    },
    /// A key its section does not have.
    #[error("unknown field {field} (known: {known})")]
    UnknownField {
        /// `section.key`.
        field: String,
        /// The section's keys.
        known: String,
    },
    /// A field is missing, of the wrong type or of an impossible value.
    #[error("field {field}{}: {why}", .value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default())]
    Field {
        /// Where: `section.key`, `cables[i].key`.
        field: String,
        /// The value as given (TOML), none for a missing field.
        value: Option<String>,
        /// What is wrong with it.
        why: String,
    },
    /// The fields make no robot: the core's reason.
    #[error("the model: {0}")]
    Model(#[from] CableError),
}

/// The sections and their keys (`[[cables]]` is checked cable by cable).
const SECTIONS: &[(&str, &[&str])] = &[
    (
        "calibration",
        &["parameters", "length_offsets_m", "residual_mm", "measurements", "prior"],
    ),
    ("cable", CABLE_KEYS),
    ("environment", &["gravity_m_per_s2", "ground_z_m"]),
    ("geometry", &["towers", "platform_points", "attachment"]),
    ("model", &["name", "description", "source"]),
    ("platform", &["mass_kg", "radius_m", "inertia_kg_m2"]),
    ("solver", &["home_pose"]),
    ("towers", &["radius_m", "height_m"]),
    (
        "workspace",
        &[
            "radius_m",
            "bottom_m",
            "crown_radius_m",
            "thickness_m",
            "tilt_deg",
            "center_m",
        ],
    ),
];

/// A model file read: the model, and the layout's distinct platform points
/// with each cable's point among them.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct ModelFile {
    /// The robot.
    pub model: Manipulator,
    /// The distinct platform points a_j (m, platform frame).
    pub platform_points: Vec<[f64; 3]>,
    /// Each cable's platform point, an index into `platform_points`.
    pub attachment: Vec<usize>,
}

fn check_keys(doc: &Table) -> Read<()> {
    for (name, body) in doc {
        if name == "cables" {
            continue;
        }
        let Some((_, keys)) = SECTIONS.iter().find(|(s, _)| s == name) else {
            let known = SECTIONS.iter().map(|(s, _)| *s).collect::<Vec<_>>().join(", ");
            return Err(ModelFileError::UnknownSection {
                section: name.clone(),
                known,
            });
        };
        let Some(body) = body.as_table() else {
            return fail(name.as_str(), Some(body), "must be a table (a section)");
        };
        if let Some(key) = body.keys().find(|k| !keys.contains(&k.as_str())) {
            let mut known = keys.to_vec();
            known.sort_unstable();
            return Err(ModelFileError::UnknownField {
                field: format!("{name}.{key}"),
                known: known.join(", "),
            });
        }
    }
    Ok(())
}

/// `platform.inertia_kg_m2`: symmetric positive definite, or none.
fn inertia(doc: &Table) -> Read<Option<Matrix3<f64>>> {
    let field = "platform.inertia_kg_m2";
    let Some(v) = entry(doc, "platform", "inertia_kg_m2") else {
        return Ok(None);
    };
    let i = match fields::numeric(v) {
        Some((dims, d)) if dims == [3] => Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2])),
        Some((dims, m)) if dims == [3, 3] => Matrix3::from_row_slice(&m),
        _ => return fail(field, Some(v), "must be [Ixx, Iyy, Izz] or a 3x3 array of numbers"),
    };
    if !i.iter().all(|x| x.is_finite()) {
        return fail(field, Some(v), "must be finite");
    }
    let scale = i.amax();
    if (i - i.transpose()).amax() > 1e-9 * scale {
        return fail(field, Some(v), "must be symmetric");
    }
    let sym = (i + i.transpose()) * 0.5;
    if scale == 0.0 || sym.symmetric_eigenvalues().min() <= 0.0 {
        return fail(field, Some(v), "must be positive definite");
    }
    Ok(Some(sym))
}

/// A model file's tables as a checked model.
///
/// # Errors
/// [`ModelFileError`] naming the first section or field that is unknown,
/// missing, of the wrong type or of an impossible value, or the core's
/// reason the fields make no robot.
pub fn read(doc: &Table) -> Read<ModelFile> {
    check_keys(doc)?;
    let mass = number(doc, "platform", "mass_kg", true)?;
    let gravity = number(doc, "environment", "gravity_m_per_s2", true)?;
    let layout = Layout::read(doc)?;
    let defaults = doc.get("cable").and_then(Value::as_table).cloned().unwrap_or_default();
    let specs = (0..layout.anchors.len())
        .map(|i| {
            let (at, own, merged) = match &layout.own {
                Some(own) => {
                    let mut merged = defaults.clone();
                    merged.extend(own[i].clone());
                    (format!("cables[{i}]"), &own[i], merged)
                }
                None => ("cable".to_owned(), &defaults, defaults.clone()),
            };
            let keys = Keys {
                at: &at,
                own,
                merged: &merged,
            };
            let attachment = layout.platform_points[layout.attachment[i]];
            keys.spec(layout.anchors[i], attachment, gravity)
        })
        .collect::<Read<Vec<_>>>()?;
    let inertia = inertia(doc)?;
    let (home, _) = section_array(doc, "solver", "home_pose", &[Some(6)])?;
    let home: [f64; 6] = [home[0], home[1], home[2], home[3], home[4], home[5]];
    let ground = match entry(doc, "environment", "ground_z_m") {
        Some(_) => number(doc, "environment", "ground_z_m", false)?,
        None => f64::NEG_INFINITY,
    };
    let mut model = Manipulator::new(specs, mass, gravity, home)?.with_ground(ground)?;
    if let Some(i) = inertia {
        model = model.with_inertia(i)?;
    }
    Ok(ModelFile {
        model,
        platform_points: layout.platform_points,
        attachment: layout.attachment,
    })
}

/// A model file's text as a checked model (see [`read`]).
///
/// # Errors
/// [`ModelFileError::Toml`] for text that is not TOML, else as [`read`].
pub fn from_toml(text: &str) -> Read<ModelFile> {
    let doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ModelFileError::Toml(e.to_string()))?;
    read(&doc)
}

/// The shipped FAST 40 m model file (the Python package's data).
const FAST_40M: &str = include_str!("../../../../python/fastcable/data/models/fast-40m.toml");

impl Manipulator {
    /// The FAST 40 m similarity model (Table 1) with its geometry of eqs.
    /// 18-19: the shipped model file `fast-40m.toml`, the Python package's
    /// own, read by [`crate::model_file`].
    #[must_use]
    // The file is the package's, checked by the tests of both languages:
    // it reads, or nothing builds.
    #[allow(clippy::expect_used)]
    pub fn fast() -> Self {
        from_toml(FAST_40M).expect("the shipped fast-40m.toml reads").model
    }
}
