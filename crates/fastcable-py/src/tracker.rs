//! A one-pose-at-a-time solver for control loops: its own scratch state and
//! outputs, the previous FK pose as the next FK's start, and nothing
//! allocated in Rust per call.

use fastcable_core::fk::PoseHistory;
use fastcable_core::{fk, ik, CableModel, Data, FkSolution, IkSolution, KinematicsOptions, Manipulator, Pose};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{row_of, slice, Array1};
use crate::errors::to_pyerr;
use crate::model::Model;
use crate::options::{kinematics_options, parse_model};

/// Which solve the tracker's last-solve getters describe.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Last {
    None,
    Ik,
    Fk,
}

/// IK and FK of one pose or length set per call, warm-started from the
/// previous call (see `Manipulator.tracker`).
#[pyclass(module = "fastcable._core", name = "Tracker")]
pub(crate) struct Tracker {
    model: Manipulator,
    kind: CableModel,
    opts: KinematicsOptions,
    data: Data,
    ik: IkSolution,
    fk: FkSolution,
    /// The last converged FK poses: the next FK starts from their
    /// extrapolation.
    history: PoseHistory,
    last: Last,
}

/// `x` as a float64 array: itself when it is one, else converted by the
/// package's own argument check (a ValueError naming `name` if it cannot be).
fn float_array<'py>(x: &Bound<'py, PyAny>, name: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
    if let Ok(a) = x.cast::<PyArray1<f64>>() {
        return Ok(a.readonly());
    }
    let converted = x
        .py()
        .import("fastcable._arrays")?
        .getattr("as_float_array")?
        .call1((x, name))?;
    converted
        .cast_into::<PyArray1<f64>>()
        .map(|a| a.readonly())
        .map_err(|_| PyValueError::new_err(format!("{name} must be one row of numbers")))
}

/// `values` into `out` (length checked) or a new array.
fn write_out<'py>(
    py: Python<'py>,
    values: &[f64],
    out: Option<Bound<'py, PyArray1<f64>>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let Some(out) = out else {
        return Ok(PyArray1::from_slice(py, values));
    };
    {
        let mut w: PyReadwriteArray1<'_, f64> = out.try_readwrite()?;
        let dst = w
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("out must be a C-contiguous float64 array"))?;
        if dst.len() != values.len() {
            return Err(PyValueError::new_err(format!(
                "out must have shape ({},), got ({},)",
                values.len(),
                dst.len()
            )));
        }
        dst.copy_from_slice(values);
    }
    Ok(out)
}

#[pymethods]
impl Tracker {
    #[new]
    #[pyo3(signature = (model, cable, *, tolerance, max_iterations, distribution))]
    fn new(model: &Model, cable: &str, tolerance: f64, max_iterations: u32, distribution: &str) -> PyResult<Self> {
        let model = model.inner.clone();
        Ok(Self {
            kind: parse_model(cable)?,
            opts: kinematics_options(tolerance, max_iterations, distribution)?,
            data: Data::new(&model),
            ik: IkSolution::new(&model),
            fk: FkSolution::new(&model),
            model,
            history: PoseHistory::default(),
            last: Last::None,
        })
    }

    /// The unstrained lengths (m,) that hold the platform at `pose` (6,),
    /// written into `out` (m,) when given (and returned).
    #[pyo3(signature = (pose, out = None))]
    fn ik<'py>(
        &mut self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q: Pose = row_of(&float_array(pose, "pose")?, "pose")?;
        let Self {
            model,
            kind,
            opts,
            data,
            ik: solution,
            last,
            ..
        } = self;
        *last = Last::None;
        py.detach(|| ik::ik_into(model, *kind, &q, data, opts, solution))
            .map_err(|e| to_pyerr(py, &e, None))?;
        *last = Last::Ik;
        write_out(py, &solution.lengths, out)
    }

    /// The equilibrium pose (6,) on cables of unstrained `lengths` (m,),
    /// from the last two calls' poses extrapolated linearly (the previous
    /// pose after one call or a jump; the model's default start on the first
    /// call, after `reset` and after a failure), written into `out` (6,)
    /// when given (and returned).
    #[pyo3(signature = (lengths, out = None))]
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        lengths: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let lengths = float_array(lengths, "lengths")?;
        let l = slice(&lengths, "lengths")?;
        let m = self.model.n_cables();
        if l.len() != m {
            return Err(PyValueError::new_err(format!(
                "lengths must have shape ({m},), got ({},)",
                lengths.len()
            )));
        }
        let Self {
            model,
            kind,
            opts,
            data,
            fk: solution,
            history,
            last,
            ..
        } = self;
        *last = Last::None;
        let guess = history.guess();
        // A failure forgets the history: the next call starts afresh.
        let mut kept = std::mem::take(history);
        py.detach(|| fk::fk_into(model, *kind, l, guess.as_ref(), data, opts, solution))
            .map_err(|e| to_pyerr(py, &e, None))?;
        kept.push(solution.pose);
        *history = kept;
        *last = Last::Fk;
        write_out(py, &solution.pose, out)
    }

    /// Forgets the warm starts: the next FK starts from the model's default.
    fn reset(&mut self) {
        self.data.reset();
        self.history.clear();
        self.last = Last::None;
    }

    /// Horizontal tensions H (m,) of the last solve (N).
    #[getter(H)]
    fn horizontal<'py>(&self, py: Python<'py>) -> PyResult<Array1<'py>> {
        let v: Vec<f64> = self.forces()?.iter().map(|f| f.horizontal).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// Vertical forces at the platform V_A (m,) of the last solve (N).
    #[getter(V_A)]
    fn vertical<'py>(&self, py: Python<'py>) -> PyResult<Array1<'py>> {
        let v: Vec<f64> = self.forces()?.iter().map(|f| f.vertical_a).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// Newton iterations of the last solve.
    #[getter]
    fn iterations(&self) -> PyResult<u32> {
        match self.last {
            Last::Ik => Ok(self.ik.iterations),
            Last::Fk => Ok(self.fk.iterations),
            Last::None => Err(no_solve()),
        }
    }

    /// Final scaled residual of the last solve.
    #[getter]
    fn residual(&self) -> PyResult<f64> {
        match self.last {
            Last::Ik => Ok(self.ik.residual),
            Last::Fk => Ok(self.fk.residual),
            Last::None => Err(no_solve()),
        }
    }

    /// The cable model, "catenary" or "line".
    #[getter]
    fn cable(&self) -> &'static str {
        match self.kind {
            CableModel::Line => "line",
            _ => "catenary",
        }
    }
}

impl Tracker {
    fn forces(&self) -> PyResult<&[fastcable_core::EndForces]> {
        match self.last {
            Last::Ik => Ok(&self.ik.forces),
            Last::Fk => Ok(&self.fk.forces),
            Last::None => Err(no_solve()),
        }
    }
}

fn no_solve() -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err("no solve yet (or the last one failed)")
}
