//! numpy arrays in and out: C-contiguous float64 views of the shapes the
//! core takes, and a batch's rows back as arrays.

use fastcable_core::batch::{Report, Rows};
use fastcable_core::Pose;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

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

/// The blocks of a batch's rows as (n, size) arrays, the solver's report
/// per row (the failure's where a row failed), and the status codes; raises
/// for the first failed row when `raise_errors`.
#[allow(clippy::type_complexity)]
pub(crate) fn split_rows<'py>(
    py: Python<'py>,
    rows: &Rows,
    sizes: &[usize],
    raise_errors: bool,
) -> PyResult<(
    Vec<Array2<'py>>,
    Bound<'py, PyArray1<u32>>,
    Array1<'py>,
    Bound<'py, PyArray1<i8>>,
)> {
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
    let mut blocks = Vec::with_capacity(sizes.len());
    let mut offset = 0;
    for &size in sizes {
        let mut v = Vec::with_capacity(n * size);
        for i in 0..n {
            v.extend_from_slice(&rows.row(i)[offset..offset + size]);
        }
        blocks.push(array2(py, v, size)?);
        offset += size;
    }
    Ok((
        blocks,
        PyArray1::from_vec(py, its),
        PyArray1::from_vec(py, res),
        PyArray1::from_vec(py, status),
    ))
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

pub(crate) fn points3(a: &PyReadonlyArray2<'_, f64>, name: &str, m: usize) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.shape() != [m, 3] {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape ({m}, 3), got {:?}",
            v.shape()
        )));
    }
    Ok((0..m).map(|i| [v[[i, 0]], v[[i, 1]], v[[i, 2]]]).collect())
}

pub(crate) fn per_cable(v: &[f64], name: &str, m: usize) -> PyResult<()> {
    if v.len() == m {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name} must have {m} values, got {}",
            v.len()
        )))
    }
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

/// A batch's rows as one (n, width) array.
pub(crate) fn one_block<'py>(py: Python<'py>, rows: &Rows, raise_errors: bool) -> PyResult<Array2<'py>> {
    let (mut blocks, ..) = split_rows(py, rows, &[rows.width()], raise_errors)?;
    blocks
        .pop()
        .ok_or_else(|| PyRuntimeError::new_err("a batch of one block"))
}
