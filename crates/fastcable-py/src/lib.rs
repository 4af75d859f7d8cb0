//! Python bindings of fastcable-core: numpy in and out, errors mapped to
//! Python exceptions in one place, the GIL released around every solve.
//!
//! The Python package (`python/fastcable`) normalises every argument to a
//! C-contiguous float64 array of the right shape before calling in here, and
//! broadcasts; this crate only moves data and maps errors. No algorithm
//! lives here.

mod dynamics;
mod pose;
mod tracker;

use nalgebra::Vector6;
use std::sync::Mutex;

use fastcable_core::batch::{self, Report, Rows};
use fastcable_core::{
    catenary, feasibility, fk, ik, Cable, CableError, CableModel, CableSpec, Data, Distribution, FkSolution,
    IkSolution, KinematicsOptions, Manipulator, Pose,
};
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

/// Row status codes, the same as `fastcable._errors.STATUS`.
pub(crate) fn status_code(e: &CableError) -> i8 {
    match e {
        CableError::InvalidInput { .. } => 1,
        CableError::NotConverged { .. } | CableError::Flipped { .. } | CableError::Unstable { .. } => 2,
        CableError::SlackCable { .. } => 3,
        CableError::Singular { .. } => 4,
        _ => 5,
    }
}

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

pub(crate) fn parse_model(name: &str) -> PyResult<CableModel> {
    match name {
        "catenary" => Ok(CableModel::Catenary),
        "line" => Ok(CableModel::Line),
        other => Err(PyValueError::new_err(format!(
            "cable must be \"catenary\" or \"line\", got {other:?}"
        ))),
    }
}

/// The blocks of a batch's rows as (n, size) arrays, the solver's report
/// per row (the failure's where a row failed), and the status codes; raises
/// for the first failed row when `raise_errors`.
#[allow(clippy::type_complexity)]
fn split_rows<'py>(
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

/// The elastic catenary forward problem of one cable: (H, V_A), the values
/// of a batch of that one cable, raising as it would (row 0).
#[pyfunction]
#[pyo3(signature = (span, height, l0, ea, w, *, tolerance, max_iterations))]
#[allow(clippy::too_many_arguments)]
fn catenary_forces_one(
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
/// end forces. Returns (T_A, T_B, angle_A, angle_B, stretched_length,
/// status); without `raise_errors` a failed cable's values are NaN.
#[pyfunction]
#[pyo3(signature = (horizontal, vertical_a, l0, ea, w, *, raise_errors = true))]
#[allow(clippy::type_complexity)]
fn catenary_ends<'py>(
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

/// A cable robot (immutable, safe to use from several threads).
#[pyclass(frozen, module = "fastcable._core", name = "Model")]
pub(crate) struct Model {
    pub(crate) inner: Manipulator,
    /// The scratch state of its single-pose calls.
    scratch: Mutex<Scratch>,
    /// The robot under its weight alone with its copy without tension
    /// limits (the wrench margin's loads; empty if they could not be built,
    /// which each call then reports).
    weight_only: Vec<(Manipulator, Manipulator)>,
}

/// One solve's scratch state and outputs.
struct Scratch {
    data: Data,
    ik: IkSolution,
    fk: FkSolution,
}

impl Scratch {
    fn new(model: &Manipulator) -> Self {
        Self {
            data: Data::new(model),
            ik: IkSolution::new(model),
            fk: FkSolution::new(model),
        }
    }
}

impl Model {
    fn wrap(inner: Manipulator) -> Self {
        let scratch = Mutex::new(Scratch::new(&inner));
        let weight_only = feasibility::loads(&inner, &[]).unwrap_or_default();
        Self {
            inner,
            scratch,
            weight_only,
        }
    }

    /// `f` on the model's own scratch state, or on a fresh one while another
    /// thread holds it.
    pub(crate) fn with_scratch<R>(&self, f: impl FnOnce(&mut Scratch) -> R) -> R {
        match self.scratch.try_lock() {
            Ok(mut s) => f(&mut s),
            Err(_) => f(&mut Scratch::new(&self.inner)),
        }
    }
}

/// External wrenches (k, 6) as vectors.
fn wrench_rows(a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vector6<f64>>> {
    Ok(rows6(a, "wrench")?
        .iter()
        .map(|w| Vector6::from_column_slice(w))
        .collect())
}

/// A pose (6,) or a length set (m,) from a 1-D float64 array.
pub(crate) fn row_of<const N: usize>(a: &PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<[f64; N]> {
    slice(a, name)?
        .try_into()
        .map_err(|_| PyValueError::new_err(format!("{name} must have shape ({N},), got ({},)", a.len())))
}

pub(crate) fn options(tolerance: f64, max_iterations: u32, distribution: &str) -> PyResult<KinematicsOptions> {
    let distribution = match distribution {
        "min_norm" => Distribution::MinNorm,
        "closest_to_mean" => Distribution::ClosestToMean,
        other => {
            return Err(PyValueError::new_err(format!(
                "distribution must be \"min_norm\" or \"closest_to_mean\", got {other:?}"
            )))
        }
    };
    let opts = KinematicsOptions {
        length_tolerance: tolerance,
        max_iterations,
        distribution,
        ..KinematicsOptions::default()
    };
    opts.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(opts)
}

/// FK's options: `tolerance` is the accuracy of the answer's pose (m, rad),
/// the statics solved to the default (rounding) tolerances where they are
/// reached first.
pub(crate) fn fk_options(tolerance: f64, max_iterations: u32) -> PyResult<KinematicsOptions> {
    let opts = KinematicsOptions {
        step_tolerance: tolerance,
        max_iterations,
        ..KinematicsOptions::default()
    };
    opts.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(opts)
}

/// The options of a call that evaluates the cables at given lengths: the
/// default iterations and distribution, `tolerance` for the statics and for
/// each cable's solve.
pub(crate) fn solve_options(tolerance: f64) -> PyResult<KinematicsOptions> {
    let mut opts = options(tolerance, KinematicsOptions::default().max_iterations, "min_norm")?;
    opts.cable.tolerance = tolerance;
    Ok(opts)
}

fn points3(a: &PyReadonlyArray2<'_, f64>, name: &str, m: usize) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.shape() != [m, 3] {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape ({m}, 3), got {:?}",
            v.shape()
        )));
    }
    Ok((0..m).map(|i| [v[[i, 0]], v[[i, 1]], v[[i, 2]]]).collect())
}

fn per_cable(v: &[f64], name: &str, m: usize) -> PyResult<()> {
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
fn rows_m<'a>(a: &'a PyReadonlyArray2<'_, f64>, name: &str, m: usize) -> PyResult<&'a [f64]> {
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

#[pymethods]
impl Model {
    /// Build from per-cable arrays: anchors (m, 3) in the inertial frame
    /// (pulley entry points where a cable has one), attachments (m, 3) in the
    /// platform frame, ea (m,), w (m,), tension_min (m,), tension_max (m,)
    /// (inf for none), pulley_radius (m,) (0 for none); mass, gravity,
    /// home (6,), ground height (-inf for none); the platform's inertia (9
    /// values, row-major, about the centre of mass in platform axes; None
    /// for a model without dynamics) and each cable's axial damping (m,).
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        anchors: PyReadonlyArray2<'_, f64>,
        attachments: PyReadonlyArray2<'_, f64>,
        ea: Vec<f64>,
        w: Vec<f64>,
        tension_min: Vec<f64>,
        tension_max: Vec<f64>,
        pulley_radius: Vec<f64>,
        mass: f64,
        gravity: f64,
        home: Vec<f64>,
        ground: f64,
        inertia: Option<Vec<f64>>,
        damping: Vec<f64>,
    ) -> PyResult<Self> {
        let m = anchors.as_array().shape()[0];
        let b = points3(&anchors, "anchors", m)?;
        let a = points3(&attachments, "attachments", m)?;
        for (v, name) in [
            (&ea, "ea"),
            (&w, "w"),
            (&tension_min, "tension_min"),
            (&tension_max, "tension_max"),
            (&pulley_radius, "pulley_radius"),
            (&damping, "damping"),
        ] {
            per_cable(v, name, m)?;
        }
        let home: [f64; 6] = home
            .as_slice()
            .try_into()
            .map_err(|_| PyValueError::new_err(format!("home must have 6 values, got {}", home.len())))?;
        let cables = (0..m)
            .map(|i| {
                CableSpec::new(b[i], a[i], Cable { ea: ea[i], w: w[i] })
                    .with_limits(tension_min[i], tension_max[i])
                    .with_pulley(pulley_radius[i])
                    .with_damping(damping[i])
            })
            .collect();
        let inertia = inertia
            .map(|v| {
                <[f64; 9]>::try_from(v.as_slice())
                    .map(|a| nalgebra::Matrix3::from_row_slice(&a))
                    .map_err(|_| PyValueError::new_err(format!("inertia must have 9 values, got {}", v.len())))
            })
            .transpose()?;
        let inner = Manipulator::new(cables, mass, gravity, home)
            .and_then(|m| m.with_ground(ground))
            .and_then(|m| match inertia {
                Some(i) => m.with_inertia(i),
                None => Ok(m),
            })
            .map_err(|e| to_pyerr(py, &e, None))?;
        Ok(Self::wrap(inner))
    }

    /// The embedded FAST similarity model.
    #[staticmethod]
    fn fast() -> Self {
        Self::wrap(Manipulator::fast())
    }

    /// The number of cables m.
    #[getter]
    fn n_cables(&self) -> usize {
        self.inner.n_cables()
    }

    /// Anchor points B_i (m, 3), m, inertial frame.
    #[getter]
    fn anchors<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        let v = self
            .inner
            .cables()
            .iter()
            .flat_map(|c| [c.anchor.x, c.anchor.y, c.anchor.z]);
        array2(py, v.collect(), 3)
    }

    /// Attachment points a_i (m, 3), m, platform frame.
    #[getter]
    fn attachments<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        let v = self
            .inner
            .cables()
            .iter()
            .flat_map(|c| [c.attachment.x, c.attachment.y, c.attachment.z]);
        array2(py, v.collect(), 3)
    }

    /// IK of poses (n, 6). Returns (lengths, H, V_A, span, height, chord,
    /// active, exit_points, wrap_angles, iterations, residual, status), each
    /// (n, m), exit_points (n, 3m), or (n,).
    #[pyo3(signature = (poses, cable, *, tolerance, max_iterations, raise_errors, distribution = "min_norm"))]
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        cable: &str,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
        distribution: &str,
    ) -> PyResult<(
        Array2<'py>,
        Array2<'py>,
        Array2<'py>,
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
        let opts = options(tolerance, max_iterations, distribution)?;
        let model = &self.inner;
        let m = model.n_cables();
        let rows = py.detach(|| batch::ik_batch(model, kind, q, &opts));
        let sizes = [m, m, m, m, m, m, m, 3 * m, m];
        let (blocks, its, res, status) = split_rows(py, &rows, &sizes, raise_errors)?;
        let [lengths, hh, va, span, height, chord, active, exits, wraps]: [Array2<'py>; 9] = blocks
            .try_into()
            .map_err(|_| PyRuntimeError::new_err("IK rows have nine blocks"))?;
        Ok((
            lengths, hh, va, span, height, chord, active, exits, wraps, its, res, status,
        ))
    }

    /// IK of one pose (6,) on the model's scratch state: the values of a
    /// batch of that one row, raising as it would (row 0); the fields become
    /// arrays when read (see `IkPose`).
    #[pyo3(signature = (pose, cable, *, tolerance, max_iterations, distribution))]
    fn ik_pose(
        &self,
        py: Python<'_>,
        pose: PyReadonlyArray1<'_, f64>,
        cable: &str,
        tolerance: f64,
        max_iterations: u32,
        distribution: &str,
    ) -> PyResult<pose::IkPose> {
        let kind = parse_model(cable)?;
        let opts = options(tolerance, max_iterations, distribution)?;
        let q: Pose = row_of(&pose, "poses")?;
        let model = &self.inner;
        self.with_scratch(|s| {
            let Scratch { data, ik: out, .. } = s;
            py.detach(|| {
                data.reset();
                ik::ik_into(model, kind, &q, data, &opts, out)
            })
            .map_err(|e| to_pyerr(py, &e, Some(0)))?;
            Ok(pose::IkPose::new(out.clone()))
        })
    }

    /// FK of one length set (m,) from `guess` (6,) or the default start, on
    /// the model's scratch state: the values of a batch of that one row,
    /// raising as it would (row 0); the fields become arrays when read (see
    /// `FkPose`).
    #[pyo3(signature = (lengths, cable, guess, *, tolerance, max_iterations))]
    fn fk_pose(
        &self,
        py: Python<'_>,
        lengths: PyReadonlyArray1<'_, f64>,
        cable: &str,
        guess: Option<PyReadonlyArray1<'_, f64>>,
        tolerance: f64,
        max_iterations: u32,
    ) -> PyResult<pose::FkPose> {
        let kind = parse_model(cable)?;
        let opts = fk_options(tolerance, max_iterations)?;
        let model = &self.inner;
        let m = model.n_cables();
        let l = slice(&lengths, "lengths")?;
        if l.len() != m {
            return Err(PyValueError::new_err(format!(
                "lengths must have shape ({m},), got ({},)",
                l.len()
            )));
        }
        let guess: Option<Pose> = guess.as_ref().map(|g| row_of(g, "guess")).transpose()?;
        self.with_scratch(|s| {
            let Scratch { data, fk: out, .. } = s;
            py.detach(|| {
                data.reset();
                fk::fk_into(model, kind, l, guess.as_ref(), data, &opts, out)
            })
            .map_err(|e| to_pyerr(py, &e, Some(0)))?;
            Ok(pose::FkPose::new(out.clone()))
        })
    }

    /// FK of length sets (n, m) from guesses (0, 6), (1, 6) or (n, 6).
    /// `sequence` warm-starts each row from the previous one (serial) and
    /// takes at most one guess, for its first row.
    /// Returns (poses, H, V_A, exit_points (n, 3m), wrap_angles, iterations,
    /// residual, status).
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
        Array2<'py>,
        Array2<'py>,
        Bound<'py, PyArray1<u32>>,
        Array1<'py>,
        Bound<'py, PyArray1<i8>>,
    )> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let m = model.n_cables();
        let l = rows_m(&lengths, "lengths", m)?;
        let g = rows6(&guesses, "guess")?;
        let n = l.len() / m;
        if g.len() > 1 && g.len() != n {
            return Err(PyValueError::new_err(format!(
                "guess must have 1 or {n} rows, got {}",
                g.len()
            )));
        }
        if sequence && g.len() > 1 {
            return Err(PyValueError::new_err(format!(
                "guess: a sequence starts from one pose (its first row's guess), got {} rows",
                g.len()
            )));
        }
        let opts = fk_options(tolerance, max_iterations)?;
        let rows = py
            .detach(|| {
                if sequence {
                    batch::fk_sequence(model, kind, l, g.first(), &opts)
                } else {
                    batch::fk_batch(model, kind, l, g, &opts)
                }
            })
            .map_err(|e| to_pyerr(py, &e, None))?;
        let (blocks, its, res, status) = split_rows(py, &rows, &[6, m, m, 3 * m, m], raise_errors)?;
        let [poses, hh, va, exits, wraps]: [Array2<'py>; 5] = blocks
            .try_into()
            .map_err(|_| PyRuntimeError::new_err("FK rows have five blocks"))?;
        Ok((poses, hh, va, exits, wraps, its, res, status))
    }

    /// Wrench-feasibility margins (n,) (N) of poses (n, 6) under each of
    /// the external wrenches (k, 6) (k = 0: the weight alone), the index of
    /// the wrench that sets each (n,), and the status codes: raises for the
    /// first failed row when `raise_errors`, else NaN.
    #[pyo3(signature = (poses, cable, wrenches, *, tolerance, max_iterations, raise_errors))]
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn wrench_margin<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        cable: &str,
        wrenches: PyReadonlyArray2<'py, f64>,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
    ) -> PyResult<(Array1<'py>, Array1<'py>, Bound<'py, PyArray1<i8>>)> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let loads = wrench_rows(&wrenches)?;
        let opts = options(tolerance, max_iterations, "min_norm")?;
        let model = &self.inner;
        let rows = py
            .detach(|| batch::wrench_margin_batch(model, kind, q, &loads, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        let (blocks, _, _, status) = split_rows(py, &rows, &[1, 1], raise_errors)?;
        let [margin, worst]: [Array2<'py>; 2] = blocks
            .try_into()
            .map_err(|_| PyRuntimeError::new_err("margin rows have two blocks"))?;
        Ok((margin.reshape([q.len()])?, worst.reshape([q.len()])?, status))
    }

    /// The wrench-feasibility margin (N) of one pose (6,) under `wrenches`
    /// (k, 6; none: the weight alone) and the index of the one that sets it,
    /// on the model's scratch state: the values of a batch of that one row,
    /// raising as it would (row 0).
    #[pyo3(signature = (pose, cable, wrenches, *, tolerance, max_iterations))]
    fn wrench_margin_pose(
        &self,
        py: Python<'_>,
        pose: PyReadonlyArray1<'_, f64>,
        cable: &str,
        wrenches: PyReadonlyArray2<'_, f64>,
        tolerance: f64,
        max_iterations: u32,
    ) -> PyResult<(f64, usize)> {
        let kind = parse_model(cable)?;
        let q: Pose = row_of(&pose, "poses")?;
        let opts = options(tolerance, max_iterations, "min_norm")?;
        let given = wrench_rows(&wrenches)?;
        let built;
        let loads = if given.is_empty() && !self.weight_only.is_empty() {
            &self.weight_only
        } else {
            built = feasibility::loads(&self.inner, &given).map_err(|e| to_pyerr(py, &e, None))?;
            &built
        };
        self.with_scratch(|s| {
            let Scratch { data, ik: out, .. } = s;
            py.detach(|| feasibility::worst_margin(loads, kind, &q, data, &opts, out))
                .map_err(|e| to_pyerr(py, &e, Some(0)))
        })
    }

    /// The stiffness matrix (6, 6) at one pose (6,) with its lengths (m,),
    /// on the model's scratch state: the values of a batch of that one row,
    /// raising as it would (row 0).
    #[pyo3(signature = (pose, lengths, cable, *, tolerance))]
    fn stiffness_pose<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray1<'py, f64>,
        lengths: PyReadonlyArray1<'py, f64>,
        cable: &str,
        tolerance: f64,
    ) -> PyResult<Array2<'py>> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let q: Pose = row_of(&pose, "poses")?;
        let l = slice(&lengths, "lengths")?;
        let opts = solve_options(tolerance)?;
        let k = self
            .with_scratch(|s| {
                py.detach(|| {
                    s.data.reset();
                    fastcable_core::stiffness::stiffness(model, kind, &q, l, &mut s.data, &opts)
                })
            })
            .map_err(|e| to_pyerr(py, &e, Some(0)))?;
        PyArray1::from_slice(py, k.as_flattened()).reshape([6, 6])
    }

    /// Stiffness matrices (n, 6, 6) flattened to (n, 36) at poses (n, 6) and
    /// lengths (n, m); with `wrench`, the net wrenches (n, 6) instead. The
    /// cables' solves close to `tolerance` of their chords; failed rows raise
    /// (row-numbered) or, without `raise_errors`, are NaN.
    #[pyo3(signature = (poses, lengths, cable, *, wrench = false, tolerance = 1e-12, raise_errors = true))]
    #[allow(clippy::too_many_arguments)]
    fn stiffness<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        lengths: PyReadonlyArray2<'py, f64>,
        cable: &str,
        wrench: bool,
        tolerance: f64,
        raise_errors: bool,
    ) -> PyResult<Array2<'py>> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let (q, l) = poses_with_lengths(&poses, &lengths, model.n_cables())?;
        let opts = solve_options(tolerance)?;
        let rows = py
            .detach(|| batch::stiffness_batch(model, kind, q, l, wrench, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        one_block(py, &rows, raise_errors)
    }

    /// Parameter Jacobians of equilibrium poses (n, 6) with their lengths
    /// (n, m): (n, 6 (1 + 9 m)), each row d pose / d parameters row-major
    /// (fastcable_core::sensitivity's layout). Failed rows raise
    /// (row-numbered) or, without `raise_errors`, are NaN.
    #[pyo3(signature = (poses, lengths, cable, *, tolerance = 1e-12, raise_errors = true))]
    fn parameter_jacobian<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        lengths: PyReadonlyArray2<'py, f64>,
        cable: &str,
        tolerance: f64,
        raise_errors: bool,
    ) -> PyResult<Array2<'py>> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let (q, l) = poses_with_lengths(&poses, &lengths, model.n_cables())?;
        let opts = solve_options(tolerance)?;
        let rows = py
            .detach(|| batch::parameter_jacobian_batch(model, kind, q, l, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        one_block(py, &rows, raise_errors)
    }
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
fn one_block<'py>(py: Python<'py>, rows: &Rows, raise_errors: bool) -> PyResult<Array2<'py>> {
    let (mut blocks, ..) = split_rows(py, rows, &[rows.width()], raise_errors)?;
    blocks
        .pop()
        .ok_or_else(|| PyRuntimeError::new_err("a batch of one block"))
}

#[pymodule(name = "_core")]
fn fastcable_core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(catenary_forces, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_forces_one, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_shape, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_ends, m)?)?;
    m.add_function(wrap_pyfunction!(catenary_profile, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::cable_modes, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::modes_pose, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::modes, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::ik_loaded, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::simulate_batch, m)?)?;
    m.add_class::<Model>()?;
    m.add_class::<dynamics::ModesPose>()?;
    m.add_class::<dynamics::ModesBatch>()?;
    m.add_class::<dynamics::PyCableModes>()?;
    m.add_class::<dynamics::Simulator>()?;
    m.add_class::<dynamics::SimRecord>()?;
    m.add_class::<tracker::Tracker>()?;
    m.add_class::<pose::IkPose>()?;
    m.add_class::<pose::FkPose>()?;
    m.add("ConvergenceError", py.get_type::<ConvergenceError>())?;
    m.add("SlackCableError", py.get_type::<SlackCableError>())?;
    m.add(
        "SingularConfigurationError",
        py.get_type::<SingularConfigurationError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
