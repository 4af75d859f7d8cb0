//! numpy arrays in and out: C-contiguous float64 views of the shapes the
//! core takes, and a batch's rows back as arrays.

use fastcable_core::batch::{Report, Rows};
use fastcable_core::Pose;
use nalgebra::Vector6;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{each_row, failure_report};

pub(crate) fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    // numpy's as_slice also accepts Fortran order; only C order is read row-major.
    if !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name} must be a C-contiguous float64 array"
        )));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

pub(crate) fn rows6<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [[f64; 6]]> {
    if a.shape()[1] != 6 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (n, 6), got {:?}",
            a.shape()
        )));
    }
    if !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name} must be a C-contiguous float64 array"
        )));
    }
    let flat = a
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))?;
    let (rows, rest) = flat.as_chunks::<6>();
    debug_assert!(rest.is_empty());
    Ok(rows)
}

/// A batch's answer by name: each of its fields as an (n, *shape) array,
/// beside "iterations" (n,) u32, "residual" (n,) (the solver's report, the
/// failure's where a row failed) and "status" (n,) int8. Raises for the
/// first failed row when `raise_errors`.
pub(crate) fn named_rows<'py>(py: Python<'py>, rows: &Rows, raise_errors: bool) -> PyResult<Bound<'py, PyDict>> {
    let n = rows.len();
    let (mut its, mut res) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let status = each_row(py, rows.reports(), raise_errors, |r| {
        let (i, v) = match r {
            Ok(Report { iterations, residual }) => (*iterations, *residual),
            Err(e) => failure_report(e),
        };
        its.push(i);
        res.push(v);
    })?;
    let out = PyDict::new(py);
    for (k, field) in rows.fields().iter().enumerate() {
        let shape: Vec<usize> = std::iter::once(n).chain(field.shape.iter().copied()).collect();
        out.set_item(field.name, PyArray1::from_vec(py, rows.column(k)).reshape(shape)?)?;
    }
    out.set_item("iterations", PyArray1::from_vec(py, its))?;
    out.set_item("residual", PyArray1::from_vec(py, res))?;
    out.set_item("status", PyArray1::from_vec(py, status))?;
    Ok(out)
}

pub(crate) type Array1<'py> = Bound<'py, PyArray1<f64>>;
pub(crate) type Array2<'py> = Bound<'py, PyArray2<f64>>;

pub(crate) fn array2<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Array2<'py>> {
    let n = v.len() / cols;
    PyArray1::from_vec(py, v).reshape([n, cols])
}

/// A pose (6,) or a length set (m,) from a 1-D float64 array.
pub(crate) fn row_of<const N: usize>(a: &PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<[f64; N]> {
    slice(a, name)?
        .try_into()
        .map_err(|_| PyValueError::new_err(format!("{name} must have shape ({N},), got ({},)", a.len())))
}

/// A (n, m) array's rows as one flat slice, checking m.
pub(crate) fn rows_m<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str, m: usize) -> PyResult<&'a [f64]> {
    if a.shape()[1] != m {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (n, {m}), got {:?}",
            a.shape()
        )));
    }
    if !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name} must be a C-contiguous float64 array"
        )));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

/// Poses (n, 6) and lengths (n, m) of as many rows.
pub(crate) fn poses_with_lengths<'a>(
    poses: &'a PyReadonlyArray2<'_, f64>,
    lengths: &'a PyReadonlyArray2<'_, f64>,
    m: usize,
) -> PyResult<(&'a [Pose], &'a [f64])> {
    let q = rows6(poses, "poses")?;
    let l = rows_m(lengths, "lengths", m)?;
    if q.len() * m != l.len() {
        return Err(PyValueError::new_err(
            "poses and lengths must have the same number of rows",
        ));
    }
    Ok((q, l))
}

/// `v` as an array of `shape` (row-major).
pub(crate) fn array_nd<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, v).reshape(shape)
}

/// External wrenches (k, 6) as vectors.
pub(crate) fn wrench_rows(a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vector6<f64>>> {
    Ok(rows6(a, "wrench")?
        .iter()
        .map(|w| Vector6::from_column_slice(w))
        .collect())
}
