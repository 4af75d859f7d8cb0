//! One cable's elastic catenary: forces from geometry, shape, end
//! tensions and profile, over numpy arrays.

use fastcable_core::batch;
use fastcable_core::{catenary, Cable, CableError};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::arrays::{array2, slice, Array1, Array2};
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

/// Elastic catenary forward problem over flat arrays of equal length.
/// Returns (H, V_A, iterations, residual, status).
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
) -> PyResult<(
    Array1<'py>,
    Array1<'py>,
    Bound<'py, PyArray1<u32>>,
    Array1<'py>,
    Bound<'py, PyArray1<i8>>,
)> {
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
    Ok((
        PyArray1::from_vec(py, hh),
        PyArray1::from_vec(py, va),
        PyArray1::from_vec(py, its),
        PyArray1::from_vec(py, res),
        PyArray1::from_vec(py, status),
    ))
}

/// Elastic catenary shape problem over flat arrays. Returns (span, height, status).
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
) -> PyResult<(Array1<'py>, Array1<'py>, Bound<'py, PyArray1<i8>>)> {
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
    Ok((
        PyArray1::from_vec(py, span),
        PyArray1::from_vec(py, height),
        PyArray1::from_vec(py, status),
    ))
}

/// End tensions, tangent angles and stretched length of cables under given
/// end forces. Returns (T_A, T_B, angle_A, angle_B, stretched_length,
/// status); without `raise_errors` a failed cable's values are NaN.
#[pyfunction]
#[pyo3(signature = (horizontal, vertical_a, l0, ea, w, *, raise_errors = true))]
#[allow(clippy::type_complexity)]
pub(crate) fn catenary_ends<'py>(
    py: Python<'py>,
    horizontal: PyReadonlyArray1<'py, f64>,
    vertical_a: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
    raise_errors: bool,
) -> PyResult<(
    Array1<'py>,
    Array1<'py>,
    Array1<'py>,
    Array1<'py>,
    Array1<'py>,
    Bound<'py, PyArray1<i8>>,
)> {
    let (hh, va, l, e, ww) = (
        slice(&horizontal, "H")?,
        slice(&vertical_a, "V_A")?,
        slice(&l0, "l0")?,
        slice(&ea, "ea")?,
        slice(&w, "w")?,
    );
    let n = hh.len();
    let one = |i: usize| -> Result<[f64; 5], CableError> {
        let f = catenary::EndForces {
            horizontal: hh[i],
            vertical_a: va[i],
        };
        let c = Cable { ea: e[i], w: ww[i] };
        catenary::shape(f, l[i], c)?;
        let t = catenary::end_tensions(f, l[i], c);
        let v = [
            t.tension_a,
            t.tension_b,
            t.angle_a,
            t.angle_b,
            catenary::stretched_length(f, l[i], c),
        ];
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err(CableError::InvalidInput {
                name: "H",
                value: hh[i],
                reason: "the end tensions or stretched length leave floating point range",
            })
        }
    };
    let rows: Vec<Result<[f64; 5], CableError>> = py.detach(|| (0..n).map(one).collect());
    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut i = 0;
    let status = each_row(py, &rows, raise_errors, |r| {
        let v = r.copied().unwrap_or([f64::NAN; 5]);
        for (column, x) in out.iter_mut().zip(v) {
            column[i] = x;
        }
        i += 1;
    })?;
    let [a, b, c, d, s] = out;
    Ok((
        PyArray1::from_vec(py, a),
        PyArray1::from_vec(py, b),
        PyArray1::from_vec(py, c),
        PyArray1::from_vec(py, d),
        PyArray1::from_vec(py, s),
        PyArray1::from_vec(py, status),
    ))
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
