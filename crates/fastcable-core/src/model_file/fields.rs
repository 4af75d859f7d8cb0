//! Typed reads of a model file's values, each error naming its field.

use toml::{Table, Value};

use super::ModelFileError;

pub(super) type Read<T> = std::result::Result<T, ModelFileError>;

/// The error for `field`, shown with its `value` (none for a missing one).
pub(super) fn fail<T>(field: impl Into<String>, value: Option<&Value>, why: impl Into<String>) -> Read<T> {
    Err(ModelFileError::Field {
        field: field.into(),
        value: value.map(ToString::to_string),
        why: why.into(),
    })
}

/// The value of `key` in the table `section` of `doc`, if both are there.
pub(super) fn entry<'a>(doc: &'a Table, section: &str, key: &str) -> Option<&'a Value> {
    doc.get(section).and_then(Value::as_table).and_then(|t| t.get(key))
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        // Integers of a file beyond 2^53 round to the nearest double, as a
        // float literal would.
        #[allow(clippy::cast_precision_loss)]
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `v` as a finite number, positive where asked.
pub(super) fn value(v: &Value, field: &str, positive: bool) -> Read<f64> {
    let Some(x) = as_number(v) else {
        return fail(field, Some(v), "must be a number");
    };
    if !x.is_finite() || (positive && x <= 0.0) {
        let why = if positive {
            "must be finite and > 0"
        } else {
            "must be finite"
        };
        return fail(field, Some(v), why);
    }
    Ok(x)
}

/// `section.key` of `doc` as a finite number, positive where asked.
pub(super) fn number(doc: &Table, section: &str, key: &str, positive: bool) -> Read<f64> {
    let field = format!("{section}.{key}");
    match entry(doc, section, key) {
        Some(v) => value(v, &field, positive),
        None => fail(field, None, "missing"),
    }
}

/// `x` unless it lies beyond the coordinates a robot may have.
pub(super) fn within(x: f64, field: &str, v: Option<&Value>) -> Read<f64> {
    if x.abs() > crate::model::MAX_COORDINATE_M {
        return fail(field, v, "must be within +-1e6 m");
    }
    Ok(x)
}

/// A number, an array of numbers or an array of equal-length arrays of
/// numbers: its shape (empty for a number) and its values in row order;
/// `None` for anything else.
pub(super) fn numeric(v: &Value) -> Option<(Vec<usize>, Vec<f64>)> {
    if let Some(x) = as_number(v) {
        return Some((Vec::new(), vec![x]));
    }
    let items = v.as_array()?;
    if let Some(flat) = items.iter().map(as_number).collect::<Option<Vec<f64>>>() {
        return Some((vec![flat.len()], flat));
    }
    let rows = items.iter().map(Value::as_array).collect::<Option<Vec<_>>>()?;
    let k = rows.first().map_or(0, |r| r.len());
    if rows.iter().any(|r| r.len() != k) {
        return None;
    }
    let flat = rows
        .iter()
        .flat_map(|r| r.iter())
        .map(as_number)
        .collect::<Option<Vec<f64>>>()?;
    Some((vec![rows.len(), k], flat))
}

/// An array shape, `None` for "any length" (shown as `k`).
pub(super) type Shape<'a> = &'a [Option<usize>];

fn shown(shape: Shape<'_>) -> String {
    let dims: Vec<String> = shape
        .iter()
        .map(|d| d.map_or_else(|| "k".to_owned(), |n| n.to_string()))
        .collect();
    if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    }
}

/// `v`, the value of `field`, as a finite, non-empty array of `shape`:
/// its values in row order and its length along the first axis.
pub(super) fn array(v: &Value, field: &str, shape: Shape<'_>) -> Read<(Vec<f64>, usize)> {
    let Some((dims, values)) = numeric(v) else {
        return fail(field, Some(v), "must be an array of numbers");
    };
    let fits = dims.len() == shape.len() && dims.iter().zip(shape).all(|(n, s)| s.is_none_or(|s| s == *n));
    if !fits || values.is_empty() {
        return fail(field, Some(v), format!("must have shape {}", shown(shape)));
    }
    if !values.iter().all(|x| x.is_finite()) {
        return fail(field, Some(v), "must be finite");
    }
    Ok((values, dims[0]))
}

/// `section.key` of `doc` as an array of `shape` (see [`array`]).
pub(super) fn section_array(doc: &Table, section: &str, key: &str, shape: Shape<'_>) -> Read<(Vec<f64>, usize)> {
    let field = format!("{section}.{key}");
    match entry(doc, section, key) {
        Some(v) => array(v, &field, shape),
        None => fail(field, None, "missing"),
    }
}

/// Row-major values of an (n, 3) array as points.
pub(super) fn points(values: &[f64]) -> Vec<[f64; 3]> {
    values.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
}

/// A point (three finite coordinates) of a cable's table.
pub(super) fn point(v: Option<&Value>, field: &str) -> Read<[f64; 3]> {
    let Some(v) = v else {
        return fail(field, None, "missing");
    };
    let Some((dims, p)) = numeric(v) else {
        return fail(field, Some(v), "must be an array of numbers");
    };
    if dims != [3] {
        return fail(field, Some(v), "must have 3 coordinates");
    }
    if !p.iter().all(|x| x.is_finite()) {
        return fail(field, Some(v), "must be finite");
    }
    for &x in &p {
        within(x, field, Some(v))?;
    }
    Ok([p[0], p[1], p[2]])
}
