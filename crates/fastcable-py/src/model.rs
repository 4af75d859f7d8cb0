//! `Model`: a cable robot with its single-pose scratch state, and its
//! kinematics, statics and feasibility calls.

use fastcable_core::batch;
use fastcable_core::{feasibility, fk, ik, Manipulator, Pose};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

use crate::arrays::{array2, named_rows, poses_with_lengths, row_of, rows6, rows_m, slice, wrench_rows, Array2};
use crate::errors::to_pyerr;
use crate::options::{fk_options, kinematics_options, parse_model, solve_options};
use crate::scratch::Scratch;

/// A cable robot (immutable, safe to use from several threads).
#[pyclass(frozen, module = "fastcable._core", name = "Model")]
pub(crate) struct Model {
    pub(crate) inner: Manipulator,
    /// The scratch state of its single-pose calls.
    pub(crate) scratch: Mutex<Scratch>,
    /// The robot under its weight alone with its copy without tension
    /// limits (the wrench margin's loads; empty if they could not be built,
    /// which each call then reports).
    pub(crate) weight_only: Vec<(Manipulator, Manipulator)>,
}

impl Model {
    /// The model of `inner`, with its scratch state and its weight-only loads.
    pub(crate) fn wrap(inner: Manipulator) -> Self {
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

#[pymethods]
impl Model {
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

    /// IK of poses (n, 6): the fields of `batch::ik_fields` by name, each
    /// (n, *shape), with iterations, residual and status (n,).
    #[pyo3(signature = (poses, cable, *, tolerance, max_iterations, raise_errors, distribution = "min_norm"))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        cable: &str,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
        distribution: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let opts = kinematics_options(tolerance, max_iterations, distribution)?;
        let model = &self.inner;
        let rows = py.detach(|| batch::ik_batch(model, kind, q, &opts));
        named_rows(py, &rows, raise_errors)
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
    ) -> PyResult<crate::pose::IkPose> {
        let kind = parse_model(cable)?;
        let opts = kinematics_options(tolerance, max_iterations, distribution)?;
        let q: Pose = row_of(&pose, "poses")?;
        let model = &self.inner;
        self.with_scratch(|s| {
            let Scratch { data, ik: out, .. } = s;
            py.detach(|| {
                data.reset();
                ik::ik_into(model, kind, &q, data, &opts, out)
            })
            .map_err(|e| to_pyerr(py, &e, Some(0)))?;
            Ok(crate::pose::IkPose::new(out.clone()))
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
    ) -> PyResult<crate::pose::FkPose> {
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
            Ok(crate::pose::FkPose::new(out.clone()))
        })
    }

    /// FK of length sets (n, m) from guesses (0, 6), (1, 6) or (n, 6).
    /// `sequence` warm-starts each row from the previous one (serial) and
    /// takes at most one guess, for its first row. The fields of
    /// `batch::fk_fields` by name, with iterations, residual and status.
    #[pyo3(signature = (lengths, cable, guesses, *, sequence, tolerance, max_iterations, raise_errors))]
    #[allow(clippy::too_many_arguments)]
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
    ) -> PyResult<Bound<'py, PyDict>> {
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
        named_rows(py, &rows, raise_errors)
    }

    /// Wrench-feasibility margins of poses (n, 6) under each of the external
    /// wrenches (k, 6) (k = 0: the weight alone): "margin" (n,) (N), "worst"
    /// (n,) (the index of the wrench that sets it) and the status codes;
    /// raises for the first failed row when `raise_errors`, else NaN.
    #[pyo3(signature = (poses, cable, wrenches, *, tolerance, max_iterations, raise_errors))]
    #[allow(clippy::too_many_arguments)]
    fn wrench_margin<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        cable: &str,
        wrenches: PyReadonlyArray2<'py, f64>,
        tolerance: f64,
        max_iterations: u32,
        raise_errors: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let loads = wrench_rows(&wrenches)?;
        let opts = kinematics_options(tolerance, max_iterations, "min_norm")?;
        let model = &self.inner;
        let rows = py
            .detach(|| batch::wrench_margin_batch(model, kind, q, &loads, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        named_rows(py, &rows, raise_errors)
    }

    /// The unstrained lengths (n, m) that hold each of `poses` (n, 6) with the
    /// same row of `wrenches` (n, 6) applied besides the weight. Raises for the
    /// first failed row (`row` names it).
    #[pyo3(signature = (poses, wrenches, cable, *, tolerance = 1e-12))]
    fn ik_loaded<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray2<'py, f64>,
        wrenches: PyReadonlyArray2<'py, f64>,
        cable: &str,
        tolerance: f64,
    ) -> PyResult<Array2<'py>> {
        let kind = parse_model(cable)?;
        let q = rows6(&poses, "poses")?;
        let w = rows6(&wrenches, "wrenches")?;
        if q.len() != w.len() {
            return Err(PyValueError::new_err(format!(
                "wrenches must have one row per pose: {} rows for {} poses",
                w.len(),
                q.len()
            )));
        }
        let opts = solve_options(tolerance)?;
        let robot = &self.inner;
        let m = robot.n_cables();
        let out = py.detach(|| {
            let mut out = Vec::with_capacity(q.len() * m);
            for (i, (qi, wi)) in q.iter().zip(w).enumerate() {
                match fastcable_core::ik::ik_loaded(robot, kind, qi, wi, &opts) {
                    Ok(s) => out.extend_from_slice(&s.lengths),
                    Err(e) => return Err((i, e)),
                }
            }
            Ok(out)
        });
        let out = out.map_err(|(i, e)| to_pyerr(py, &e, Some(i)))?;
        array2(py, out, m)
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
        let opts = kinematics_options(tolerance, max_iterations, "min_norm")?;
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
    /// in the Euler angles or (`twist`) along the twist, on the model's
    /// scratch state: the values of a batch of that one row, raising as it
    /// would (row 0).
    #[pyo3(signature = (pose, lengths, cable, *, tolerance, twist = false))]
    fn stiffness_pose<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray1<'py, f64>,
        lengths: PyReadonlyArray1<'py, f64>,
        cable: &str,
        tolerance: f64,
        twist: bool,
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
                    if twist {
                        fastcable_core::stiffness::twist_stiffness(model, kind, &q, l, &mut s.data, &opts)
                    } else {
                        fastcable_core::stiffness::stiffness(model, kind, &q, l, &mut s.data, &opts)
                    }
                })
            })
            .map_err(|e| to_pyerr(py, &e, Some(0)))?;
        PyArray1::from_slice(py, k.as_flattened()).reshape([6, 6])
    }

    /// Stiffness matrices "stiffness" (n, 6, 6) at poses (n, 6) and lengths
    /// (n, m), in the Euler angles or (`twist`) along the twist; with
    /// `wrench`, the net wrenches "wrench" (n, 6) instead. The
    /// cables' solves close to `tolerance` of their chords; failed rows raise
    /// (row-numbered) or, without `raise_errors`, are NaN.
    #[pyo3(signature = (poses, lengths, cable, *, wrench = false, tolerance = 1e-12, raise_errors = true, twist = false))]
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
        twist: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let (q, l) = poses_with_lengths(&poses, &lengths, model.n_cables())?;
        let opts = solve_options(tolerance)?;
        let what = match (wrench, twist) {
            (true, _) => batch::Statics::Wrench,
            (false, true) => batch::Statics::TwistStiffness,
            (false, false) => batch::Statics::Stiffness,
        };
        let rows = py
            .detach(|| batch::stiffness_batch(model, kind, q, l, what, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        named_rows(py, &rows, raise_errors)
    }

    /// Parameter Jacobians of equilibrium poses (n, 6) with their lengths
    /// (n, m): "matrix" (n, 6, 1 + 9 m), d pose / d parameters
    /// (fastcable_core::parameter_jacobian's layout). Failed rows raise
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
    ) -> PyResult<Bound<'py, PyDict>> {
        let kind = parse_model(cable)?;
        let model = &self.inner;
        let (q, l) = poses_with_lengths(&poses, &lengths, model.n_cables())?;
        let opts = solve_options(tolerance)?;
        let rows = py
            .detach(|| batch::parameter_jacobian_batch(model, kind, q, l, &opts))
            .map_err(|e| to_pyerr(py, &e, None))?;
        named_rows(py, &rows, raise_errors)
    }
}
