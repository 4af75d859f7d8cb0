//! Python bindings of fastcable-core: numpy in and out, errors mapped to
//! Python exceptions in one place, the GIL released around every solve.
//!
//! The Python package (`python/fastcable`) normalises every argument to a
//! C-contiguous float64 array of the right shape before calling in here, and
//! broadcasts; this crate only moves data and maps errors. No algorithm
//! lives here.

use fastcable_core::{batch, catenary, fk, Cable, CableError, CableModel, KinematicsOptions, Manipulator, N_CABLES};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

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
    "A pose or length set needs a slack or compressed cable (attributes: cable, tension, row)."
);
create_exception!(
    fastcable,
    SingularConfigurationError,
    PyValueError,
    "The wrench matrix or a Jacobian is singular at this configuration (attribute: row)."
);

/// Row status codes, shared with `fastcable._errors.STATUS`.
fn status_code(e: &CableError) -> i8 {
    match e {
        CableError::InvalidInput { .. } => 1,
        CableError::NotConverged { .. } | CableError::Flipped { .. } | CableError::Unstable { .. } => 2,
        CableError::SlackCable { .. } => 3,
        CableError::Singular { .. } => 4,
        _ => 5,
    }
}

/// The one place where core errors become Python exceptions.
fn to_pyerr(py: Python<'_>, e: &CableError, row: Option<usize>) -> PyErr {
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

/// Per-row results split for the arrays: the values (None where a row
/// failed), the status codes, and the solver's report (iterations, residual)
/// of the failed rows that have one.
struct Rows<T> {
    values: Vec<Option<T>>,
    status: Vec<i8>,
    failed: Vec<(u32, f64)>,
}

/// One pass over per-row results: `row` receives each in order, and the
/// status codes come back. Raises for the first failed row when
/// `raise_errors`, else leaves failed rows to the caller's NaN fill.
/// Batches of cheap rows (single cables) write their columns here directly:
/// intermediate arrays would cost them more than the solves.
fn each_row<T>(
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
                status.push(status_code(e));
            }
        }
    }
    Ok(status)
}

/// The solver's report (iterations, residual) of a failed row: 0 and NaN
/// for errors before any iteration.
fn failure_report(e: &CableError) -> (u32, f64) {
    match *e {
        CableError::NotConverged { iterations, residual }
        | CableError::Flipped {
            iterations, residual, ..
        }
        | CableError::Unstable { iterations, residual } => (iterations, residual),
        _ => (0, f64::NAN),
    }
}

fn collect<T: Copy>(py: Python<'_>, rows: Vec<Result<T, CableError>>, raise_errors: bool) -> PyResult<Rows<T>> {
    let (mut values, mut failed) = (Vec::with_capacity(rows.len()), Vec::with_capacity(rows.len()));
    let status = each_row(py, &rows, raise_errors, |r| match r {
        Ok(v) => {
            values.push(Some(*v));
            failed.push((0, f64::NAN));
        }
        Err(e) => {
            values.push(None);
            failed.push(failure_report(e));
        }
    })?;
    Ok(Rows { values, status, failed })
}

fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    // numpy's as_slice also accepts Fortran order; only C order is read row-major.
    if !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name} must be a C-contiguous float64 array"
        )));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a C-contiguous float64 array")))
}

fn rows6<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [[f64; 6]]> {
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

fn parse_model(name: &str) -> PyResult<CableModel> {
    match name {
        "catenary" => Ok(CableModel::Catenary),
        "line" => Ok(CableModel::Line),
        other => Err(PyValueError::new_err(format!(
            "cable must be \"catenary\" or \"line\", got {other:?}"
        ))),
    }
}

/// One (6,) row per result, NaN where the row failed, flattened.
fn rows_of<T>(values: &[Option<T>], f: impl Fn(&T) -> [f64; 6]) -> Vec<f64> {
    values
        .iter()
        .flat_map(|v| v.as_ref().map_or([f64::NAN; 6], &f))
        .collect()
}

/// Iterations and residual per row: the solution's, or where the row failed
/// the solver's last report (0 and NaN for errors before any iteration).
fn report_of<T>(rows: &Rows<T>, f: impl Fn(&T) -> (u32, f64)) -> (Vec<u32>, Vec<f64>) {
    rows.values
        .iter()
        .zip(&rows.failed)
        .map(|(v, failed)| v.as_ref().map_or(*failed, &f))
        .unzip()
}

type Array1<'py> = Bound<'py, PyArray1<f64>>;
type Array2<'py> = Bound<'py, PyArray2<f64>>;

fn array2<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Array2<'py>> {
    let n = v.len() / cols;
    PyArray1::from_vec(py, v).reshape([n, cols])
}

/// Elastic catenary forward problem over flat arrays of equal length.
/// Returns (H, V_A, iterations, residual, status).
#[pyfunction]
#[pyo3(signature = (span, height, l0, ea, w, *, tolerance, max_iterations, raise_errors))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn catenary_forces<'py>(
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
fn catenary_shape<'py>(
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
/// end forces. Returns (T_A, T_B, angle_A, angle_B, stretched_length).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn catenary_ends<'py>(
    py: Python<'py>,
    horizontal: PyReadonlyArray1<'py, f64>,
    vertical_a: PyReadonlyArray1<'py, f64>,
    l0: PyReadonlyArray1<'py, f64>,
    ea: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Array1<'py>, Array1<'py>, Array1<'py>, Array1<'py>, Array1<'py>)> {
    let (hh, va, l, e, ww) = (
        slice(&horizontal, "H")?,
        slice(&vertical_a, "V_A")?,
        slice(&l0, "l0")?,
        slice(&ea, "ea")?,
        slice(&w, "w")?,
    );
    let n = hh.len();
    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    for i in 0..n {
        let f = catenary::EndForces {
            horizontal: hh[i],
            vertical_a: va[i],
        };
        let c = Cable { ea: e[i], w: ww[i] };
        catenary::shape(f, l[i], c).map_err(|err| to_pyerr(py, &err, Some(i)))?;
        let t = catenary::end_tensions(f, l[i], c);
        out[0][i] = t.tension_a;
        out[1][i] = t.tension_b;
        out[2][i] = t.angle_a;
        out[3][i] = t.angle_b;
        out[4][i] = catenary::stretched_length(f, l[i], c);
        if !(0..5).all(|k| out[k][i].is_finite()) {
            let e = CableError::InvalidInput {
                name: "H",
                value: hh[i],
                reason: "the end tensions or stretched length leave floating point range",
            };
            return Err(to_pyerr(py, &e, Some(i)));
        }
    }
    let [a, b, c, d, s] = out;
    Ok((
        PyArray1::from_vec(py, a),
        PyArray1::from_vec(py, b),
        PyArray1::from_vec(py, c),
        PyArray1::from_vec(py, d),
        PyArray1::from_vec(py, s),
    ))
}

/// Profile points (x, z) of one cable, shape (n, 2).
#[pyfunction]
fn catenary_profile<'py>(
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

/// A six-cable manipulator (immutable, shared between threads).
#[pyclass(frozen, module = "fastcable._core", name = "Model")]
struct Model {
    inner: Manipulator,
}

fn options(tolerance: f64, max_iterations: u32) -> KinematicsOptions {
    KinematicsOptions {
        length_tolerance: tolerance,
        max_iterations,
        ..KinematicsOptions::default()
    }
}

fn fixed<const N: usize>(v: &[f64], name: &str) -> PyResult<[f64; N]> {
    v.try_into()
        .map_err(|_| PyValueError::new_err(format!("{name} must have {N} values, got {}", v.len())))
}

#[pymethods]
impl Model {
    /// Build from arrays: towers (6, 3), platform_points (k, 3), attachment
    /// (6,) point indices, ea (6,), w (6,), mass, gravity, home (6,), ground
    /// height (-inf for none).
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        towers: PyReadonlyArray2<'_, f64>,
        platform_points: PyReadonlyArray2<'_, f64>,
        attachment: Vec<usize>,
        ea: Vec<f64>,
        w: Vec<f64>,
        mass: f64,
        gravity: f64,
        home: Vec<f64>,
        ground: f64,
    ) -> PyResult<Self> {
        let t = towers.as_array();
        let p = platform_points.as_array();
        if t.shape() != [N_CABLES, 3] {
            return Err(PyValueError::new_err(format!(
                "towers must have shape (6, 3), got {:?}",
                t.shape()
            )));
        }
        if p.ndim() != 2 || p.shape()[1] != 3 {
            return Err(PyValueError::new_err(format!(
                "platform_points must have shape (k, 3), got {:?}",
                p.shape()
            )));
        }
        let towers: [[f64; 3]; N_CABLES] = std::array::from_fn(|i| [t[[i, 0]], t[[i, 1]], t[[i, 2]]]);
        let points: Vec<[f64; 3]> = (0..p.shape()[0]).map(|j| [p[[j, 0]], p[[j, 1]], p[[j, 2]]]).collect();
        let attachment: [usize; N_CABLES] = attachment
            .try_into()
            .map_err(|_| PyValueError::new_err("attachment must have 6 values"))?;
        let ea = fixed::<N_CABLES>(&ea, "ea")?;
        let w = fixed::<N_CABLES>(&w, "w")?;
        let cables = std::array::from_fn(|i| Cable { ea: ea[i], w: w[i] });
        let home = fixed::<6>(&home, "home")?;
        let inner = Manipulator::new(towers, &points, attachment, cables, mass, gravity, home)
            .and_then(|m| m.with_ground(ground))
            .map_err(|e| to_pyerr(py, &e, None))?;
        Ok(Self { inner })
    }

    /// The embedded FAST similarity model.
    #[staticmethod]
    fn fast() -> Self {
        Self {
            inner: Manipulator::fast(),
        }
    }

    /// IK of poses (n, 6). Returns (lengths, H, V_A, span, height, chord,
    /// iterations, residual, status), each (n, 6) or (n,).
    #[pyo3(signature = (poses, cable, *, tolerance, max_iterations, raise_errors))]
    #[allow(clippy::type_complexity)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        cable: &str,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
    ) -> PyResult<(
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
        Bound<'py, PyArray1<u32>>,
        Array1<'py>,
        Bound<'py, PyArray1<i8>>,
    )> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let opts = options(tolerance, max_iterations);
        let model = &self.inner;
        let rows = py.detach(|| batch::ik_batch(model, kind, q, &opts));
        let rows = collect(py, rows, raise_errors)?;
        let values = &rows.values;
        let lengths = rows_of(values, |s| s.lengths);
        let hh = rows_of(values, |s| s.forces.map(|f| f.horizontal));
        let va = rows_of(values, |s| s.forces.map(|f| f.vertical_a));
        let span = rows_of(values, |s| s.span);
        let height = rows_of(values, |s| s.height);
        let chord = rows_of(values, |s| s.chord);
        let (its, res) = report_of(&rows, |s| (s.iterations, s.residual));
        Ok((
            array2(py, lengths, 6)?,
            array2(py, hh, 6)?,
            array2(py, va, 6)?,
            array2(py, span, 6)?,
            array2(py, height, 6)?,
            array2(py, chord, 6)?,
            PyArray1::from_vec(py, its),
            PyArray1::from_vec(py, res),
            PyArray1::from_vec(py, rows.status),
        ))
    }

    /// FK of length sets (n, 6) from guesses (0, 6), (1, 6) or (n, 6).
    /// `sequence` warm-starts each row from the previous one (serial).
    /// Returns (poses, H, V_A, iterations, residual, status).
    #[pyo3(signature = (lengths, cable, guesses, *, sequence, tolerance, max_iterations, raise_errors))]
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        lengths: PyReadonlyArray2<'py, f64>,
        cable: &str,
        guesses: PyReadonlyArray2<'py, f64>,
        sequence: bool,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
    ) -> PyResult<(
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
        Bound<'py, PyArray1<u32>>,
        Array1<'py>,
        Bound<'py, PyArray1<i8>>,
    )> {
        let kind = parse_model(cable)?;
        let l = rows6(&lengths, "lengths")?;
        let g = rows6(&guesses, "guess")?;
        if g.len() > 1 && g.len() != l.len() {
            return Err(PyValueError::new_err(format!(
                "guess must have 1 or {} rows, got {}",
                l.len(),
                g.len()
            )));
        }
        let opts = options(tolerance, max_iterations);
        let model = &self.inner;
        let rows = py.detach(|| {
            if sequence {
                batch::fk_sequence(model, kind, l, g.first(), &opts)
            } else {
                batch::fk_batch(model, kind, l, g, &opts)
            }
        });
        let rows = collect(py, rows, raise_errors)?;
        let values = &rows.values;
        let poses = rows_of(values, |s| s.pose);
        let hh = rows_of(values, |s| s.forces.map(|f| f.horizontal));
        let va = rows_of(values, |s| s.forces.map(|f| f.vertical_a));
        let (its, res) = report_of(&rows, |s| (s.iterations, s.residual));
        Ok((
            array2(py, poses, 6)?,
            array2(py, hh, 6)?,
            array2(py, va, 6)?,
            PyArray1::from_vec(py, its),
            PyArray1::from_vec(py, res),
            PyArray1::from_vec(py, rows.status),
        ))
    }

    /// Stiffness matrices (n, 6, 6) flattened to (n, 36) at poses (n, 6) and lengths (n, 6).
    #[pyo3(signature = (poses, lengths, cable, *, wrench = false))]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        lengths: PyReadonlyArray2<'py, f64>,
        cable: &str,
        wrench: bool,
    ) -> PyResult<Array2<'py>> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let l = rows6(&lengths, "lengths")?;
        if q.len() != l.len() {
            return Err(PyValueError::new_err(
                "poses and lengths must have the same number of rows",
            ));
        }
        let opts = KinematicsOptions::default();
        let model = &self.inner;
        let rows: Vec<Result<Vec<f64>, CableError>> = py.detach(|| {
            q.iter()
                .zip(l)
                .map(|(q, l)| {
                    if wrench {
                        fk::net_wrench(model, kind, q, l, &opts).map(|w| w.to_vec())
                    } else {
                        fk::stiffness(model, kind, q, l, &opts).map(|k| k.iter().flatten().copied().collect())
                    }
                })
                .collect()
        });
        let cols = if wrench { 6 } else { 36 };
        let mut out = Vec::with_capacity(rows.len() * cols);
        for (i, r) in rows.into_iter().enumerate() {
            out.extend(r.map_err(|e| to_pyerr(py, &e, Some(i)))?);
        }
        array2(py, out, cols)
    }

    /// Tower points B_i (6, 3), m.
    #[getter]
    fn towers<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        array2(
            py,
            self.inner.towers().iter().flat_map(|v| [v.x, v.y, v.z]).collect(),
            3,
        )
    }
    /// Platform points a_j (k, 3), m, platform frame.
    #[getter]
    fn platform_points<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        array2(
            py,
            self.inner
                .platform_points()
                .iter()
                .flat_map(|v| [v.x, v.y, v.z])
                .collect(),
            3,
        )
    }
}

#[pymodule(name = "_core")]
fn fastcable_core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(catenary_forces, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_shape, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_ends, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_profile, m)?)?;
    m.add_class::<Model>()?;
    m.add("ConvergenceError", py.get_type::<ConvergenceError>())?;
    m.add("SlackCableError", py.get_type::<SlackCableError>())?;
    m.add(
        "SingularConfigurationError",
        py.get_type::<SingularConfigurationError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
