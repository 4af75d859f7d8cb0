//! Model files (TOML) read into core models: the shipped robots, for the
//! Rust side. The schema is that of docs/spec.md, "General robots"; the
//! Python package reads and checks it in full (`fastcable.config`), and a
//! test holds the two readers to the same model for every shipped file.
//!
//! Read here: `[platform]` (`mass_kg`, `inertia_kg_m2` as three moments or
//! a symmetric 3x3, `radius_m` for the parametric layout); the cables, one
//! of three layouts: the parametric FAST one of eqs. 18-19 (`[towers]`
//! `radius_m` and `height_m` with the platform's radius), `[geometry]`
//! (`towers`, `platform_points`, `attachment`) or `[[cables]]` tables
//! (`anchor_m`, `attachment_m`); `[cable]` defaults, which a cable's table
//! may override (`ea_n` or `diameter_m` with `youngs_modulus_pa`;
//! `weight_n_per_m` or `density_kg_per_m`; `tension_min_n`,
//! `tension_max_n`, `pulley = { radius_m }`, `damping_n_s`);
//! `[environment]` (`gravity_m_per_s2`, default 9.81, and `ground_z_m`);
//! `[solver]` `home_pose`. The sections the model does not use (`[model]`,
//! `[workspace]`, `[calibration]`) are skipped.

use nalgebra::{Matrix3, Vector3};
use toml::{Table, Value};

use crate::catenary::Cable;
use crate::error::CableError;
use crate::model::{CableSpec, Manipulator, MIN_CABLES};

/// Why a model file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelFileError {
    /// Not TOML.
    #[error("not valid TOML: {0}")]
    Toml(String),
    /// A field is missing or of the wrong type; the message names it.
    #[error("{0}")]
    Field(String),
    /// The fields make no robot: the core's reason.
    #[error("the model: {0}")]
    Model(#[from] CableError),
}

type Read<T> = std::result::Result<T, ModelFileError>;

fn field(msg: impl Into<String>) -> ModelFileError {
    ModelFileError::Field(msg.into())
}

fn number(v: &Value, name: &str) -> Read<f64> {
    match v {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => Err(field(format!("{name} must be a number"))),
    }
}

fn numbers(v: &Value, name: &str) -> Read<Vec<f64>> {
    v.as_array()
        .ok_or_else(|| field(format!("{name} must be an array of numbers")))?
        .iter()
        .map(|x| number(x, name))
        .collect()
}

fn point(v: &Value, name: &str) -> Read<[f64; 3]> {
    numbers(v, name)?
        .try_into()
        .map_err(|_| field(format!("{name} must hold 3 numbers")))
}

fn points(v: &Value, name: &str) -> Read<Vec<[f64; 3]>> {
    v.as_array()
        .ok_or_else(|| field(format!("{name} must be an array of points")))?
        .iter()
        .map(|p| point(p, name))
        .collect()
}

/// The table `name` of `doc`, empty where absent.
fn section(doc: &Table, name: &str) -> Read<Table> {
    match doc.get(name) {
        None => Ok(Table::new()),
        Some(Value::Table(t)) => Ok(t.clone()),
        Some(_) => Err(field(format!("[{name}] must be a table"))),
    }
}

fn get(t: &Table, key: &str, name: &str) -> Read<Option<f64>> {
    t.get(key).map(|v| number(v, name)).transpose()
}

/// Whether `key` decides among `keys`: a cable's own keys say how its EA
/// (or w) is given where it has any of them, else the merged ones do.
fn chooses(own: &Table, merged: &Table, keys: &[&str], key: &str) -> bool {
    let from = if keys.iter().any(|k| own.contains_key(*k)) {
        own
    } else {
        merged
    };
    from.contains_key(key)
}

/// One cable's properties: its own table `own` over the `[cable]` defaults
/// (`merged` holds both).
fn cable_spec(
    anchor: [f64; 3],
    attachment: [f64; 3],
    own: &Table,
    merged: &Table,
    gravity: f64,
    at: &str,
) -> Read<CableSpec> {
    let key = |k: &str| format!("{at}.{k}");
    let need = |k: &str| get(merged, k, &key(k))?.ok_or_else(|| field(format!("{at}.{k} is missing")));
    let ea = if chooses(own, merged, &["ea_n", "diameter_m", "youngs_modulus_pa"], "ea_n") {
        need("ea_n")?
    } else {
        let (d, e) = (need("diameter_m")?, need("youngs_modulus_pa")?);
        e * std::f64::consts::PI * d * d / 4.0
    };
    let w = if chooses(own, merged, &["weight_n_per_m", "density_kg_per_m"], "weight_n_per_m") {
        need("weight_n_per_m")?
    } else {
        need("density_kg_per_m")? * gravity
    };
    let own = merged;
    let pulley = match own.get("pulley") {
        None => 0.0,
        Some(Value::Table(p)) => get(p, "radius_m", &key("pulley.radius_m"))?.unwrap_or(0.0),
        Some(_) => return Err(field(format!("{at}.pulley must be a table"))),
    };
    Ok(CableSpec::new(anchor, attachment, Cable { ea, w })
        .with_limits(
            get(own, "tension_min_n", &key("tension_min_n"))?.unwrap_or(0.0),
            get(own, "tension_max_n", &key("tension_max_n"))?.unwrap_or(f64::INFINITY),
        )
        .with_pulley(pulley)
        .with_damping(get(own, "damping_n_s", &key("damping_n_s"))?.unwrap_or(0.0)))
}

/// One cable of a layout: its anchor and attachment (m) and its own table
/// (empty for the layouts without one).
type Placed = ([f64; 3], [f64; 3], Table);

/// The cables of the file's layout, in order.
fn layout(doc: &Table, platform: &Table) -> Read<Vec<Placed>> {
    if let Some(cables) = doc.get("cables") {
        let cables = cables.as_array().ok_or_else(|| field("[[cables]] must be tables"))?;
        return cables
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let own = c
                    .as_table()
                    .ok_or_else(|| field(format!("cables[{i}] must be a table")))?;
                let get = |k: &str| {
                    own.get(k)
                        .ok_or_else(|| field(format!("cables[{i}].{k} is missing")))
                        .and_then(|v| point(v, &format!("cables[{i}].{k}")))
                };
                Ok((get("anchor_m")?, get("attachment_m")?, own.clone()))
            })
            .collect();
    }
    if let Some(Value::Table(g)) = doc.get("geometry") {
        let need = |k: &str| g.get(k).ok_or_else(|| field(format!("geometry.{k} is missing")));
        let anchors = points(need("towers")?, "geometry.towers")?;
        let platform_points = points(need("platform_points")?, "geometry.platform_points")?;
        let which = need("attachment")?
            .as_array()
            .ok_or_else(|| field("geometry.attachment must be an array of indices"))?;
        if which.len() != anchors.len() {
            return Err(field("geometry.attachment must name one platform point per tower"));
        }
        return anchors
            .into_iter()
            .zip(which)
            .map(|(b, j)| {
                let a = j
                    .as_integer()
                    .and_then(|j| usize::try_from(j).ok())
                    .and_then(|j| platform_points.get(j))
                    .ok_or_else(|| field("geometry.attachment must index platform_points"))?;
                Ok((b, *a, Table::new()))
            })
            .collect();
    }
    // The parametric FAST layout: tower i at angle (i - 1) pi / 3 (eq. 18),
    // platform point j at (4 j - 3) pi / 6 (eq. 19), cable i on point ceil(i / 2).
    let towers = section(doc, "towers")?;
    let need = |t: &Table, k: &str, name: &str| get(t, k, name)?.ok_or_else(|| field(format!("{name} is missing")));
    let r_b = need(&towers, "radius_m", "towers.radius_m")?;
    let h = need(&towers, "height_m", "towers.height_m")?;
    let r_a = need(platform, "radius_m", "platform.radius_m")?;
    use std::f64::consts::PI;
    Ok((0..MIN_CABLES)
        .map(|i| {
            let a = i as f64 * PI / 3.0;
            let j = i / 2 + 1;
            let b = (4 * j - 3) as f64 * PI / 6.0;
            (
                [r_b * a.cos(), r_b * a.sin(), h],
                [r_a * b.cos(), r_a * b.sin(), 0.0],
                Table::new(),
            )
        })
        .collect())
}

fn inertia(v: &Value) -> Read<Matrix3<f64>> {
    let name = "platform.inertia_kg_m2";
    let rows = v.as_array().ok_or_else(|| field(format!("{name} must be an array")))?;
    if rows.iter().all(|r| r.is_array()) {
        let m: Vec<f64> = rows
            .iter()
            .map(|r| numbers(r, name))
            .collect::<Read<Vec<Vec<f64>>>>()?
            .concat();
        let m: [f64; 9] = m.try_into().map_err(|_| field(format!("{name} must be 3x3")))?;
        Ok(Matrix3::from_row_slice(&m))
    } else {
        let d: [f64; 3] = numbers(v, name)?
            .try_into()
            .map_err(|_| field(format!("{name} must hold 3 moments or a 3x3")))?;
        Ok(Matrix3::from_diagonal(&Vector3::from(d)))
    }
}

/// A model file's text as a core model.
///
/// # Errors
/// [`ModelFileError`] naming the field that is missing or unreadable, or
/// the core's reason the fields make no robot.
pub fn from_toml(text: &str) -> Read<Manipulator> {
    let doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ModelFileError::Toml(e.to_string()))?;
    let platform = section(&doc, "platform")?;
    let defaults = section(&doc, "cable")?;
    let env = section(&doc, "environment")?;
    let solver = section(&doc, "solver")?;
    let mass = get(&platform, "mass_kg", "platform.mass_kg")?.ok_or_else(|| field("platform.mass_kg is missing"))?;
    let gravity = get(&env, "gravity_m_per_s2", "environment.gravity_m_per_s2")?.unwrap_or(9.81);
    let home: [f64; 6] = solver
        .get("home_pose")
        .ok_or_else(|| field("solver.home_pose is missing"))
        .and_then(|v| numbers(v, "solver.home_pose"))?
        .try_into()
        .map_err(|_| field("solver.home_pose must hold 6 numbers"))?;
    let specs = layout(&doc, &platform)?
        .into_iter()
        .enumerate()
        .map(|(i, (anchor, attachment, own))| {
            let mut merged = defaults.clone();
            merged.extend(own.clone());
            cable_spec(anchor, attachment, &own, &merged, gravity, &format!("cables[{i}]"))
        })
        .collect::<Read<Vec<CableSpec>>>()?;
    let mut model = Manipulator::new(specs, mass, gravity, home)?;
    if let Some(z) = get(&env, "ground_z_m", "environment.ground_z_m")? {
        model = model.with_ground(z)?;
    }
    if let Some(v) = platform.get("inertia_kg_m2") {
        model = model.with_inertia(inertia(v)?)?;
    }
    Ok(model)
}

/// The shipped FAST 40 m model file (the Python package's data).
const FAST_40M: &str = include_str!("../../../python/fastcable/data/models/fast-40m.toml");

impl Manipulator {
    /// The FAST 40 m similarity model (Table 1) with its geometry of eqs.
    /// 18-19: the shipped model file `fast-40m.toml`, the Python package's
    /// own, read by [`crate::model_file`].
    #[must_use]
    // The file is the package's, checked by the tests of both languages:
    // it reads, or nothing builds.
    #[allow(clippy::expect_used)]
    pub fn fast() -> Self {
        from_toml(FAST_40M).expect("the shipped fast-40m.toml reads")
    }
}
