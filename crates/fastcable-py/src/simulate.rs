//! Bindings of the simulation in time: a running simulator, the states a
//! run records, and independent runs in parallel.

use fastcable_core::dynamics::{self, Integrator, Payout, Run, Sample, SimOptions, Simulation};
use fastcable_core::{CableError, Pose};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{array_nd, poses_with_lengths, row_of, slice, Array1};
use crate::errors::to_pyerr;
use crate::model::Model;
use crate::options::{mode_model, solve_options};

/// "uniform" or "end" (the end segment alone).
fn parse_payout(name: &str) -> PyResult<Payout> {
    match name {
        "uniform" => Ok(Payout::Uniform),
        "end" => Ok(Payout::EndSegment),
        other => Err(PyValueError::new_err(format!(
            "payout must be \"uniform\" or \"end\", got {other:?}"
        ))),
    }
}

fn parse_integrator(name: &str) -> PyResult<Integrator> {
    match name {
        "implicit" => Ok(Integrator::Implicit),
        "trigonometric" => Ok(Integrator::Trigonometric),
        other => Err(PyValueError::new_err(format!(
            "integrator must be \"implicit\" or \"trigonometric\", got {other:?}"
        ))),
    }
}

/// The rows of a (k, 6) wrench table.
fn wrench_rows(wrench: &PyReadonlyArray2<'_, f64>, k: usize) -> PyResult<Vec<[f64; 6]>> {
    let w = wrench.as_array();
    if w.shape() != [k, 6] {
        return Err(PyValueError::new_err(format!("wrench must have shape ({k}, 6)")));
    }
    Ok((0..k).map(|i| std::array::from_fn(|j| w[[i, j]])).collect())
}

/// A running simulation (one thread at a time).
#[pyclass(module = "fastcable._core", name = "Simulator")]
pub(crate) struct Simulator {
    inner: Simulation,
    m: usize,
}

/// The states a run recorded, one row per time.
#[pyclass(frozen, module = "fastcable._core", name = "SimRecord")]
pub(crate) struct SimRecord {
    t: Vec<f64>,
    poses: Vec<f64>,
    velocities: Vec<f64>,
    tension_platform: Vec<f64>,
    tension_anchor: Vec<f64>,
    energy: Vec<f64>,
    /// The lengths a controller gave at each time (empty for a table's run).
    lengths: Vec<f64>,
    m: usize,
    /// A batch run's steps taken and rejected, and its first violation.
    steps: (u64, u64),
    violation: Option<(f64, usize, f64)>,
}

#[pymethods]
impl SimRecord {
    /// Steps taken (a batch run's; 0 for a single simulation's records).
    #[getter]
    fn steps(&self) -> u64 {
        self.steps.0
    }
    /// Steps rejected (as `steps`).
    #[getter]
    fn rejected(&self) -> u64 {
        self.steps.1
    }
    /// A batch run's first tension outside its limits, (t, cable, tension).
    #[getter]
    fn violation(&self) -> Option<(f64, usize, f64)> {
        self.violation
    }
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.t)
    }
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(py, self.poses.clone(), &[self.t.len(), 6])
    }
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(py, self.velocities.clone(), &[self.t.len(), 6])
    }
    #[getter]
    fn tension_platform<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(py, self.tension_platform.clone(), &[self.t.len(), self.m])
    }
    #[getter]
    fn tension_anchor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(py, self.tension_anchor.clone(), &[self.t.len(), self.m])
    }
    #[getter]
    fn energy<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.energy)
    }
    /// The lengths a controller gave at each time, (k, m); (0, m) for a
    /// table's run.
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(py, self.lengths.clone(), &[self.lengths.len() / self.m.max(1), self.m])
    }
}

/// A run under a controller fails in the run or in the controller (whose
/// Python exception goes on unchanged).
enum LoopError {
    Run(CableError),
    Controller(PyErr),
}

impl From<CableError> for LoopError {
    fn from(e: CableError) -> Self {
        Self::Run(e)
    }
}

impl SimRecord {
    fn with_capacity(k: usize, m: usize) -> Self {
        Self {
            t: Vec::with_capacity(k),
            poses: Vec::with_capacity(6 * k),
            velocities: Vec::with_capacity(6 * k),
            tension_platform: Vec::with_capacity(m * k),
            tension_anchor: Vec::with_capacity(m * k),
            energy: Vec::with_capacity(k),
            lengths: Vec::new(),
            m,
            steps: (0, 0),
            violation: None,
        }
    }

    fn push(&mut self, s: &Sample) {
        self.t.push(s.t);
        self.poses.extend_from_slice(&s.pose);
        self.velocities.extend_from_slice(&s.velocity);
        self.tension_platform.extend_from_slice(&s.tension_platform);
        self.tension_anchor.extend_from_slice(&s.tension_anchor);
        self.energy.push(s.energy);
    }
}

#[pymethods]
impl Simulator {
    /// A simulation of `model` from `pose` (6,) with `velocity` (6,) and
    /// commanded `lengths` (m,), for cable "lumped", "catenary" or "line".
    #[new]
    #[pyo3(signature = (model, cable, pose, velocity, lengths, *, segments, settle, rtol, atol, max_step, start = 0.0, payout = "uniform", tolerance = 1e-12, integrator = "implicit"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        model: &Model,
        cable: &str,
        pose: PyReadonlyArray1<'_, f64>,
        velocity: PyReadonlyArray1<'_, f64>,
        lengths: PyReadonlyArray1<'_, f64>,
        segments: usize,
        settle: bool,
        rtol: f64,
        atol: f64,
        max_step: f64,
        start: f64,
        payout: &str,
        tolerance: f64,
        integrator: &str,
    ) -> PyResult<Self> {
        let which = mode_model(cable)?;
        let payout = parse_payout(payout)?;
        let integrator = parse_integrator(integrator)?;
        let q: Pose = row_of(&pose, "initial")?;
        let v: [f64; 6] = row_of(&velocity, "initial")?;
        let l = slice(&lengths, "lengths")?;
        let kinematics = solve_options(tolerance)?;
        let opts = SimOptions {
            rtol,
            atol,
            max_step,
            kinematics,
            payout,
            integrator,
            ..SimOptions::default()
        };
        let robot = &model.inner;
        let inner = py
            .detach(|| {
                Simulation::new(robot, which, &q, &v, l, segments, settle, &opts).and_then(|s| s.starting_at(start))
            })
            .map_err(|e| to_pyerr(py, &e, None))?;
        Ok(Self {
            inner,
            m: robot.n_cables(),
        })
    }

    /// Advances through `times` (k,), the commanded lengths reaching row i
    /// of `lengths` (k, m) and the wrench row i of `wrench` (k, 6) at
    /// times[i] (linear in between), recording the state at each time.
    fn run(
        &mut self,
        py: Python<'_>,
        times: PyReadonlyArray1<'_, f64>,
        lengths: PyReadonlyArray2<'_, f64>,
        wrench: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<SimRecord> {
        let t = slice(&times, "t")?;
        let (w, l) = poses_with_lengths(&wrench, &lengths, self.m)?;
        if w.len() != t.len() {
            return Err(PyValueError::new_err("t, lengths and wrench must have the same rows"));
        }
        let m = self.m;
        let inner = &mut self.inner;
        let mut record = SimRecord::with_capacity(t.len(), m);
        let out = py.detach(|| inner.run(t, l, w, |s| record.push(&s)));
        out.map_err(|e| to_pyerr(py, &e, None))?;
        Ok(record)
    }

    /// Advances through `times` (k,) under `controller(t, pose, velocity)`,
    /// called with the state reached at each time (pose (6,), velocity
    /// (6,)) and returning the lengths (m,) that hold from then to the
    /// next time; the wrench reaches row i of `wrench` (k, 6) at times[i].
    /// The GIL is released except while the controller runs.
    fn run_controlled(
        &mut self,
        py: Python<'_>,
        times: PyReadonlyArray1<'_, f64>,
        wrench: PyReadonlyArray2<'_, f64>,
        controller: Py<PyAny>,
    ) -> PyResult<SimRecord> {
        // Copied: the controller runs Python, which could write to them.
        let t = slice(&times, "t")?.to_vec();
        let w = wrench_rows(&wrench, t.len())?;
        let m = self.m;
        let inner = &mut self.inner;
        let mut record = SimRecord::with_capacity(t.len(), m);
        let call = |s: &Sample| -> Result<Vec<f64>, LoopError> {
            Python::attach(|py| {
                let pose = PyArray1::from_slice(py, &s.pose);
                let velocity = PyArray1::from_slice(py, &s.velocity);
                let out = controller.call1(py, (s.t, pose, velocity))?;
                let lengths: PyReadonlyArray1<'_, f64> = out.extract(py)?;
                Ok(lengths.as_slice()?.to_vec())
            })
            .map_err(LoopError::Controller)
        };
        let out = py.detach(|| inner.run_controlled(&t, &w, call, |s| record.push(&s)));
        match out {
            Ok(commanded) => {
                record.lengths = commanded;
                Ok(record)
            }
            Err(LoopError::Run(e)) => Err(to_pyerr(py, &e, None)),
            Err(LoopError::Controller(e)) => Err(e),
        }
    }

    /// The state now, as a record of one row.
    fn sample(&self) -> SimRecord {
        let mut record = SimRecord::with_capacity(1, self.m);
        record.push(&self.inner.sample());
        record
    }

    /// Steps taken so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps().0
    }

    /// Steps rejected so far (their error too large or Newton not converged).
    #[getter]
    fn rejected(&self) -> u64 {
        self.inner.steps().1
    }

    /// The first tension outside its limits: (time, cable index, tension), or None.
    #[getter]
    fn violation(&self) -> Option<(f64, usize, f64)> {
        self.inner.violation()
    }
}

/// Independent simulations in parallel (the GIL released): `models` (one
/// per run), their start poses and velocities (k, 12), the shared times
/// (n_t,) and lengths (n_t, m), and each run's wrenches (k, n_t, 6) flat
/// as (k * n_t, 6) (or (0, 6) for none). One record per run; failed runs
/// raise (row = run) unless `raise_errors` is false, then give None.
#[pyfunction]
#[pyo3(signature = (models, cable, starts, settle, times, lengths, wrenches, *, segments, rtol, atol, max_step, tolerance = 1e-12, raise_errors = true, integrator = "implicit"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_batch(
    py: Python<'_>,
    models: Vec<PyRef<'_, Model>>,
    cable: &str,
    starts: PyReadonlyArray2<'_, f64>,
    settle: bool,
    times: PyReadonlyArray1<'_, f64>,
    lengths: PyReadonlyArray2<'_, f64>,
    wrenches: PyReadonlyArray2<'_, f64>,
    segments: usize,
    rtol: f64,
    atol: f64,
    max_step: f64,
    tolerance: f64,
    raise_errors: bool,
    integrator: &str,
) -> PyResult<Vec<Option<SimRecord>>> {
    let which = mode_model(cable)?;
    let integrator = parse_integrator(integrator)?;
    let t = slice(&times, "t")?;
    let first = models
        .first()
        .ok_or_else(|| PyValueError::new_err("need at least one run"))?;
    let m = first.inner.n_cables();
    if models.iter().any(|r| r.inner.n_cables() != m) {
        return Err(PyValueError::new_err("every run's robot must have the same cables"));
    }
    let start = starts.as_array();
    if start.shape() != [models.len(), 12] {
        return Err(PyValueError::new_err(format!(
            "starts must have shape ({}, 12)",
            models.len()
        )));
    }
    let l = lengths
        .as_slice()
        .map_err(|_| PyValueError::new_err("lengths must be a C-contiguous float64 array"))?;
    let w = wrenches.as_array();
    let per = if w.shape()[0] == 0 { 0 } else { t.len() };
    if w.shape()[1] != 6 || w.shape()[0] != per * models.len() {
        return Err(PyValueError::new_err(
            "wrenches must have shape (runs * n_t, 6) or (0, 6)",
        ));
    }
    let rows: Vec<[f64; 6]> = (0..w.shape()[0]).map(|i| std::array::from_fn(|k| w[[i, k]])).collect();
    let kinematics = solve_options(tolerance)?;
    let opts = SimOptions {
        rtol,
        atol,
        max_step,
        kinematics,
        integrator,
        ..SimOptions::default()
    };
    let runs: Vec<Run<'_>> = models
        .iter()
        .enumerate()
        .map(|(i, r)| Run {
            model: &r.inner,
            pose: std::array::from_fn(|k| start[[i, k]]),
            velocity: std::array::from_fn(|k| start[[i, 6 + k]]),
            settle,
            wrench: &rows[i * per..(i + 1) * per],
        })
        .collect();
    let out = py.detach(|| dynamics::simulate_batch(&runs, which, t, l, segments, &opts));
    let mut records = Vec::with_capacity(out.len());
    for (i, r) in out.into_iter().enumerate() {
        match r {
            Ok(run) => {
                let mut record = SimRecord::with_capacity(run.samples.len(), m);
                for s in &run.samples {
                    record.push(s);
                }
                record.steps = run.steps;
                record.violation = run.violation;
                records.push(Some(record));
            }
            Err(e) if raise_errors => return Err(to_pyerr(py, &e, Some(i))),
            Err(_) => records.push(None),
        }
    }
    Ok(records)
}
