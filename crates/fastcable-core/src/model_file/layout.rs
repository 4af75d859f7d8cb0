//! Where the cables run: one of the three layouts of a model file.

use std::f64::consts::PI;

use toml::{Table, Value};

use super::cable::CABLE_KEYS;
use super::fields::{array, entry, fail, number, point, points, section_array, within, Read};
use crate::model::MIN_CABLES;

/// The cables' geometry: each cable's anchor (m, inertial frame), the
/// distinct platform points (m, platform frame), each cable's point among
/// them, and each cable's own table where the layout has one.
pub(super) struct Layout {
    pub(super) anchors: Vec<[f64; 3]>,
    pub(super) platform_points: Vec<[f64; 3]>,
    pub(super) attachment: Vec<usize>,
    pub(super) own: Option<Vec<Table>>,
}

impl Layout {
    /// The layout of `doc`: `[[cables]]` tables, a `[geometry]` section, or
    /// else the parametric FAST one.
    pub(super) fn read(doc: &Table) -> Read<Self> {
        let layout = if let Some(cables) = doc.get("cables") {
            for other in ["geometry", "towers"] {
                if doc.contains_key(other) {
                    return fail(other, None, "give either [[cables]] or this section, not both");
                }
            }
            if entry(doc, "platform", "radius_m").is_some() {
                return fail("platform.radius_m", None, "the parametric layout needs no [[cables]]");
            }
            Self::cables(cables)?
        } else if let Some(geometry) = doc.get("geometry") {
            Self::geometry(doc, geometry)?
        } else {
            Self::parametric(doc)?
        };
        let m = layout.anchors.len();
        if m < MIN_CABLES {
            let n = Value::Integer(i64::try_from(m).unwrap_or(i64::MAX));
            return fail("cables", Some(&n), "a 6-DOF platform needs at least 6 cables");
        }
        for (k, b) in layout.anchors.iter().enumerate() {
            if layout.anchors[..k].contains(b) {
                let field = if layout.own.is_some() {
                    format!("cables[{k}].anchor_m")
                } else {
                    "geometry.towers".to_owned()
                };
                let shown = Value::Array(b.iter().map(|&x| Value::Float(x)).collect());
                return fail(field, Some(&shown), "two anchor points (towers) coincide");
            }
        }
        Ok(layout)
    }

    /// `[[cables]]`: each table's `anchor_m`, `attachment_m` and own keys.
    fn cables(cables: &Value) -> Read<Self> {
        let tables = cables
            .as_array()
            .and_then(|c| c.iter().map(Value::as_table).collect::<Option<Vec<_>>>());
        let Some(tables) = tables else {
            return fail("cables", Some(cables), "must be a list of tables ([[cables]])");
        };
        let (mut anchors, mut attachments, mut own) = (Vec::new(), Vec::new(), Vec::new());
        for (i, c) in tables.into_iter().enumerate() {
            for (key, v) in c {
                if !CABLE_KEYS.contains(&key.as_str()) && key != "anchor_m" && key != "attachment_m" {
                    return fail(format!("cables[{i}].{key}"), Some(v), "unknown field");
                }
            }
            anchors.push(point(c.get("anchor_m"), &format!("cables[{i}].anchor_m"))?);
            attachments.push(point(c.get("attachment_m"), &format!("cables[{i}].attachment_m"))?);
            own.push(c.clone());
        }
        Ok(Self {
            attachment: (0..attachments.len()).collect(),
            anchors,
            platform_points: attachments,
            own: Some(own),
        })
    }

    /// `[geometry]`: `towers` (m x 3), `platform_points` (k x 3) and each
    /// cable's `attachment` among them.
    fn geometry(doc: &Table, geometry: &Value) -> Read<Self> {
        let (towers, m) = section_array(doc, "geometry", "towers", &[None, Some(3)])?;
        if m < MIN_CABLES {
            return fail(
                "geometry.towers",
                entry(doc, "geometry", "towers"),
                "a 6-DOF platform needs at least 6 cables (rows)",
            );
        }
        let (platform, k) = section_array(doc, "geometry", "platform_points", &[None, Some(3)])?;
        for (name, values) in [("towers", &towers), ("platform_points", &platform)] {
            let field = format!("geometry.{name}");
            if values.iter().any(|x| x.abs() > crate::model::MAX_COORDINATE_M) {
                return fail(
                    field,
                    entry(doc, "geometry", name),
                    "coordinates must be within +-1e6 m",
                );
            }
        }
        let field = "geometry.attachment";
        let Some(which) = geometry.get("attachment") else {
            return fail(field, None, "missing");
        };
        let (indices, _) = array(which, field, &[Some(m)])?;
        let attachment = indices
            .iter()
            .map(|&j| {
                // An index, as an integer or an integral float, within the points.
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let i = j as usize;
                (j == j.round() && j >= 0.0 && i < k).then_some(i)
            })
            .collect::<Option<Vec<usize>>>();
        let Some(attachment) = attachment else {
            return fail(field, Some(which), "must be indices of platform_points");
        };
        Ok(Self {
            anchors: points(&towers),
            platform_points: points(&platform),
            attachment,
            own: None,
        })
    }

    /// The parametric FAST layout: tower i at angle (i - 1) pi / 3 (eq.
    /// 18), platform point j at (4 j - 3) pi / 6 (eq. 19), cable i on
    /// point ceil(i / 2) (1-based).
    fn parametric(doc: &Table) -> Read<Self> {
        let read = |section: &str, key: &str, positive: bool| {
            let field = format!("{section}.{key}");
            within(number(doc, section, key, positive)?, &field, entry(doc, section, key))
        };
        let r_a = read("platform", "radius_m", true)?;
        let r_b = read("towers", "radius_m", true)?;
        let h = read("towers", "height_m", false)?;
        let anchors = (0..MIN_CABLES)
            .map(|i| {
                let a = f64::from(u8::try_from(i).unwrap_or(0)) * PI / 3.0;
                [r_b * a.cos(), r_b * a.sin(), h]
            })
            .collect();
        let platform_points = [1.0, 5.0, 9.0]
            .into_iter()
            .map(|n: f64| {
                let b = n * PI / 6.0;
                [r_a * b.cos(), r_a * b.sin(), 0.0]
            })
            .collect();
        Ok(Self {
            anchors,
            platform_points,
            attachment: (0..MIN_CABLES).map(|i| i / 2).collect(),
            own: None,
        })
    }
}
