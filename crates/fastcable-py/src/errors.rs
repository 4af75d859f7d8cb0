//! Core errors as Python exceptions and per-row status codes: the one
//! place where a `CableError` becomes a `PyErr`.

use fastcable_core::CableError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use pyo3::create_exception;

create_exception!(
    fastcable,
    ConvergenceError,
    PyRuntimeError,
    "An iterative solve did not converge (attributes: iterations, residual, row)."
);
create_exception!(
    fastcable,
    SlackCableError,
    PyValueError,
    "A pose or length set needs a slack or compressed cable, one on the ground, or tensions outside the limits (attributes: cable, tension, row)."
);
create_exception!(
    fastcable,
    SingularConfigurationError,
    PyValueError,
    "The wrench matrix or a Jacobian is singular at this configuration (attribute: row)."
);

/// The one place where core errors become Python exceptions.
pub(crate) fn to_pyerr(py: Python<'_>, e: &CableError, row: Option<usize>) -> PyErr {
    let at = row.map(|r| format!(" (row {r})")).unwrap_or_default();
    let msg = format!("{e}{at}");
    let err = match e {
        CableError::InvalidInput { .. } => PyValueError::new_err(msg),
        CableError::NotConverged { .. } | CableError::Flipped { .. } | CableError::Unstable { .. } => {
            ConvergenceError::new_err(msg)
        }
        CableError::SlackCable { .. } => SlackCableError::new_err(msg),
        CableError::Singular { .. } => SingularConfigurationError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    };
    let v = err.value(py);
    // Attribute assignment on a fresh exception instance cannot fail in practice;
    // if it ever did, the exception itself is still the right one to raise.
    let _ = v.setattr("row", row);
    match *e {
        CableError::InvalidInput { name, value, .. } => {
            let _ = v.setattr("argument", name);
            let _ = v.setattr("value", value);
        }
        CableError::NotConverged { iterations, residual } => {
            let _ = v.setattr("iterations", iterations);
            let _ = v.setattr("residual", residual);
        }
        // Converged, but to a state FK must not return.
        CableError::Flipped {
            iterations, residual, ..
        }
        | CableError::Unstable { iterations, residual } => {
            let _ = v.setattr("iterations", iterations);
            let _ = v.setattr("residual", residual);
        }
        CableError::SlackCable { cable, tension } => {
            let _ = v.setattr("cable", cable);
            let _ = v.setattr("tension", tension);
        }
        _ => {}
    }
    err
}

/// One pass over per-row results: `row` receives each in order, and the
/// status codes come back. Raises for the first failed row when
/// `raise_errors`, else leaves failed rows to the caller's NaN fill.
/// Batches of cheap rows (single cables) write their columns here directly:
/// intermediate arrays would cost them more than the solves.
pub(crate) fn each_row<T>(
    py: Python<'_>,
    rows: &[Result<T, CableError>],
    raise_errors: bool,
    mut row: impl FnMut(Result<&T, &CableError>),
) -> PyResult<Vec<i8>> {
    let mut status = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        match r {
            Ok(v) => {
                row(Ok(v));
                status.push(0);
            }
            Err(e) => {
                if raise_errors {
                    return Err(to_pyerr(py, e, Some(i)));
                }
                row(Err(e));
                status.push(e.status());
            }
        }
    }
    Ok(status)
}

/// The solver's report (iterations, residual) of a failed row: 0 and NaN
/// for errors before any iteration.
pub(crate) fn failure_report(e: &CableError) -> (u32, f64) {
    match *e {
        CableError::NotConverged { iterations, residual }
        | CableError::Flipped {
            iterations, residual, ..
        }
        | CableError::Unstable { iterations, residual } => (iterations, residual),
        _ => (0, f64::NAN),
    }
}
