//! One cable's elastic catenary: forces from geometry, shape, end
//! tensions and profile, over numpy arrays.

use fastcable_core::batch;
use fastcable_core::{catenary, Cable};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array2, slice, Array2};
use crate::errors::{each_row, failure_report, to_pyerr};

/// The elastic catenary forward problem of one cable: (H, V_A), the values
/// of a batch of that one cable, raising as it would (row 0).
#[pyfunction]
#[pyo3(signature = (span, height, l0, ea, w, *, tolerance, max_iterations))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn catenary_forces_one(
    py: Python<'_>,
    span: f64,
    height: f64,
    l0: f64,
    ea: f64,
    w: f64,
    tolerance: f64,
    max_iterations: u32,
) -> PyResult<(f64, f64)> {
    let opts = catenary::SolverOptions {
        tolerance,
        max_iterations,
    };
    let sol = py
        .detach(|| catenary::solve(span, height, l0, Cable { ea, w }, None, &opts))
        .map_err(|e| to_pyerr(py, &e, Some(0)))?;
    Ok((sol.forces.horizontal, sol.forces.vertical_a))
}

/// Elastic catenary forward problem over flat arrays of equal length: "H",
/// "V_A", "iterations", "residual" and "status" by name.
#[pyfunction]
#[pyo3(signature = (span, height, l0, ea, w, *, tolerance, max_iterations, raise_errors))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn catenary_forces<'py>(
    py: Python<'py>,
    span: PyReadonlyArray1<'py, f64>,
    height: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
    tolerance: f64,
    max_iterations: u32,
    raise_errors: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, h, l, e, ww) = (
        slice(&span, "span")?,
        slice(&height, "height")?,
        slice(&l0, "l0")?,
        slice(&ea, "ea")?,
        slice(&w, "w")?,
    );
    let opts = catenary::SolverOptions {
        tolerance,
        max_iterations,
    };
    let rows = py.detach(|| batch::catenary_solve_batch(s, h, l, e, ww, &opts));
    let n = rows.len();
    let (mut hh, mut va) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut its, mut res) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let status = each_row(py, &rows, raise_errors, |r| {
        let (forces, (iterations, residual)) = match r {
            Ok(v) => (v.forces, (v.iterations, v.residual)),
            Err(e) => (
                catenary::EndForces {
                    horizontal: f64::NAN,
                    vertical_a: f64::NAN,
                },
                failure_report(e),
            ),
        };
        hh.push(forces.horizontal);
        va.push(forces.vertical_a);
        its.push(iterations);
        res.push(residual);
    })?;
    let out = PyDict::new(py);
    out.set_item("H", PyArray1::from_vec(py, hh))?;
    out.set_item("V_A", PyArray1::from_vec(py, va))?;
    out.set_item("iterations", PyArray1::from_vec(py, its))?;
    out.set_item("residual", PyArray1::from_vec(py, res))?;
    out.set_item("status", PyArray1::from_vec(py, status))?;
    Ok(out)
}

/// Elastic catenary shape problem over flat arrays: "span", "height" and
/// "status" by name.
#[pyfunction]
#[pyo3(signature = (horizontal, vertical_a, l0, ea, w, *, raise_errors))]
#[allow(clippy::type_complexity)]
pub(crate) fn catenary_shape<'py>(
    py: Python<'py>,
    horizontal: PyReadonlyArray1<'py, f64>,
    vertical_a: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
    raise_errors: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (hh, va, l, e, ww) = (
        slice(&horizontal, "H")?,
        slice(&vertical_a, "V_A")?,
        slice(&l0, "l0")?,
        slice(&ea, "ea")?,
        slice(&w, "w")?,
    );
    let rows = py.detach(|| batch::catenary_shape_batch(hh, va, l, e, ww));
    let (mut span, mut height) = (Vec::with_capacity(rows.len()), Vec::with_capacity(rows.len()));
    let status = each_row(py, &rows, raise_errors, |r| {
        let (s, h) = r.map_or((f64::NAN, f64::NAN), |v| *v);
        span.push(s);
        height.push(h);
    })?;
    let out = PyDict::new(py);
    out.set_item("span", PyArray1::from_vec(py, span))?;
    out.set_item("height", PyArray1::from_vec(py, height))?;
    out.set_item("status", PyArray1::from_vec(py, status))?;
    Ok(out)
}

/// End tensions, tangent angles and stretched length of cables under given
/// end forces: "tension_a", "tension_b", "angle_a", "angle_b",
/// "stretched_length" and "status" by name; without `raise_errors` a failed
/// cable's values are NaN.
#[pyfunction]
#[pyo3(signature = (horizontal, vertical_a, l0, ea, w, *, raise_errors = true))]
pub(crate) fn catenary_ends<'py>(
    py: Python<'py>,
    horizontal: PyReadonlyArray1<'py, f64>,
    vertical_a: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
    raise_errors: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (hh, va, l, e, ww) = (
        slice(&horizontal, "H")?,
        slice(&vertical_a, "V_A")?,
        slice(&l0, "l0")?,
        slice(&ea, "ea")?,
        slice(&w, "w")?,
    );
    let rows = py.detach(|| batch::catenary_ends_batch(hh, va, l, e, ww));
    let n = rows.len();
    let mut columns = [(); 5].map(|()| Vec::with_capacity(n));
    let status = each_row(py, &rows, raise_errors, |r| {
        let v = r.map_or([f64::NAN; 5], |(t, s)| {
            [t.tension_a, t.tension_b, t.angle_a, t.angle_b, *s]
        });
        for (column, x) in columns.iter_mut().zip(v) {
            column.push(x);
        }
    })?;
    let out = PyDict::new(py);
    let names = ["tension_a", "tension_b", "angle_a", "angle_b", "stretched_length"];
    for (name, column) in names.into_iter().zip(columns) {
        out.set_item(name, PyArray1::from_vec(py, column))?;
    }
    out.set_item("status", PyArray1::from_vec(py, status))?;
    Ok(out)
}

/// Profile points (x, z) of one cable, shape (n, 2).
#[pyfunction]
pub(crate) fn catenary_profile<'py>(
    py: Python<'py>,
    horizontal: f64,
    vertical_a: f64,
    l0: f64,
    ea: f64,
    w: f64,
    n: usize,
) -> PyResult<Array2<'py>> {
    let f = catenary::EndForces { horizontal, vertical_a };
    let pts = catenary::profile(f, l0, Cable { ea, w }, n).map_err(|e| to_pyerr(py, &e, None))?;
    array2(py, pts.into_iter().flatten().collect(), 2)
}
