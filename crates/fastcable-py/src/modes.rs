//! Bindings of the modes: of a robot (one pose or a batch) and of one
//! cable, as named result objects.

use fastcable_core::dynamics::{self, CableModes, ModeOptions, Modes};
use fastcable_core::{Cable, Pose};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::arrays::{array_nd, poses_with_lengths, row_of, slice, Array1};
use crate::errors::to_pyerr;
use crate::model::Model;
use crate::options::{mode_model, solve_options};

fn mode_options(segments: Option<usize>, tolerance: f64) -> PyResult<ModeOptions> {
    let kinematics = solve_options(tolerance)?;
    Ok(ModeOptions {
        segments,
        kinematics,
        ..ModeOptions::default()
    })
}

/// The modes of one pose.
#[pyclass(frozen, module = "fastcable._core", name = "ModesPose")]
pub(crate) struct ModesPose {
    inner: Modes,
    m: usize,
}

#[pymethods]
impl ModesPose {
    #[getter]
    fn frequency_hz<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.frequency_hz)
    }
    #[getter]
    fn platform_shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let n = self.inner.platform_shape.len();
        array_nd(py, self.inner.platform_shape.as_flattened().to_vec(), &[n, 6])
    }
    #[getter]
    fn platform_energy<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.platform_energy)
    }
    #[getter]
    fn cable_energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(
            py,
            self.inner.cable_energy.clone(),
            &[self.inner.frequency_hz.len(), self.m],
        )
    }
    #[getter]
    fn out_of_plane<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        array_nd(
            py,
            self.inner.out_of_plane.clone(),
            &[self.inner.frequency_hz.len(), self.m],
        )
    }
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.pose)
    }
    #[getter]
    fn segments(&self) -> usize {
        self.inner.segments
    }
    #[getter]
    fn change(&self) -> f64 {
        self.inner.change
    }
    #[getter]
    fn iterations(&self) -> u32 {
        self.inner.iterations
    }
    /// Every cable's nodes at rest, (m, N + 1, 3); (m, 0, 3) for the quasi-static models.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let per = self.inner.nodes.first().map_or(0, Vec::len);
        let v: Vec<f64> = self
            .inner
            .nodes
            .iter()
            .flatten()
            .flat_map(|p| p.iter().copied())
            .collect();
        array_nd(py, v, &[self.m, per, 3])
    }
    /// Each mode's node displacements, (n, m, N + 1, 3).
    #[getter]
    fn node_shapes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let per = self.inner.nodes.first().map_or(0, Vec::len);
        let v: Vec<f64> = self
            .inner
            .node_shapes
            .iter()
            .flatten()
            .flatten()
            .flat_map(|p| p.iter().copied())
            .collect();
        array_nd(py, v, &[self.inner.node_shapes.len(), self.m, per, 3])
    }
}

/// The modes of many poses, row by row; failed rows NaN with their status.
#[pyclass(frozen, module = "fastcable._core", name = "ModesBatch")]
pub(crate) struct ModesBatch {
    rows: Vec<Result<Modes, fastcable_core::CableError>>,
    n: usize,
    m: usize,
}

impl ModesBatch {
    fn column<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        shape: &[usize],
        f: impl Fn(&Modes, &mut Vec<f64>),
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let mut v = Vec::with_capacity(self.rows.len() * width);
        for r in &self.rows {
            match r {
                Ok(modes) => f(modes, &mut v),
                Err(_) => v.extend(std::iter::repeat_n(f64::NAN, width)),
            }
        }
        let mut full = vec![self.rows.len()];
        full.extend_from_slice(shape);
        array_nd(py, v, &full)
    }
}

#[pymethods]
impl ModesBatch {
    #[getter]
    fn frequency_hz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, self.n, &[self.n], |m, v| v.extend(&m.frequency_hz))
    }
    #[getter]
    fn platform_shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, 6 * self.n, &[self.n, 6], |m, v| {
            v.extend(m.platform_shape.as_flattened())
        })
    }
    #[getter]
    fn platform_energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, self.n, &[self.n], |m, v| v.extend(&m.platform_energy))
    }
    #[getter]
    fn cable_energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, self.n * self.m, &[self.n, self.m], |m, v| v.extend(&m.cable_energy))
    }
    #[getter]
    fn out_of_plane<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, self.n * self.m, &[self.n, self.m], |m, v| v.extend(&m.out_of_plane))
    }
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, 6, &[6], |m, v| v.extend(&m.pose))
    }
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        self.column(py, 1, &[], |m, v| v.push(m.segments as f64))
    }
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        let s: Vec<i8> = self
            .rows
            .iter()
            .map(|r| r.as_ref().err().map_or(0, fastcable_core::CableError::status))
            .collect();
        PyArray1::from_vec(py, s)
    }
}

/// The `n` lowest modes of `model` about the equilibrium of `lengths` (m,)
/// near `pose` (6,), for cable "lumped", "catenary" or "line", on the
/// model's scratch state.
#[pyfunction]
#[pyo3(signature = (model, pose, lengths, cable, n, *, segments = None, tolerance = 1e-12))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn modes_pose(
    py: Python<'_>,
    model: &Model,
    pose: PyReadonlyArray1<'_, f64>,
    lengths: PyReadonlyArray1<'_, f64>,
    cable: &str,
    n: usize,
    segments: Option<usize>,
    tolerance: f64,
) -> PyResult<ModesPose> {
    let which = mode_model(cable)?;
    let opts = mode_options(segments, tolerance)?;
    let q: Pose = row_of(&pose, "poses")?;
    let l = slice(&lengths, "lengths")?;
    let robot = &model.inner;
    let inner = model
        .with_scratch(|s| {
            py.detach(|| {
                s.data.reset();
                dynamics::modes(robot, which, &q, l, n, &mut s.data, &opts)
            })
        })
        .map_err(|e| to_pyerr(py, &e, Some(0)))?;
    Ok(ModesPose {
        inner,
        m: robot.n_cables(),
    })
}

/// [`modes_pose`] of poses (k, 6) with lengths (k, m), in parallel (the GIL
/// released); raises for the first failed row unless `raise_errors` is
/// false.
#[pyfunction]
#[pyo3(signature = (model, poses, lengths, cable, n, *, segments = None, tolerance = 1e-12, raise_errors = true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn modes(
    py: Python<'_>,
    model: &Model,
    poses: PyReadonlyArray2<'_, f64>,
    lengths: PyReadonlyArray2<'_, f64>,
    cable: &str,
    n: usize,
    segments: Option<usize>,
    tolerance: f64,
    raise_errors: bool,
) -> PyResult<ModesBatch> {
    let which = mode_model(cable)?;
    let opts = mode_options(segments, tolerance)?;
    let robot = &model.inner;
    let (q, l) = poses_with_lengths(&poses, &lengths, robot.n_cables())?;
    let rows = py.detach(|| dynamics::modes_batch(robot, which, q, l, n, &opts));
    if raise_errors {
        if let Some((i, Err(e))) = rows.iter().enumerate().find(|(_, r)| r.is_err()) {
            return Err(to_pyerr(py, e, Some(i)));
        }
    }
    Ok(ModesBatch {
        rows,
        n,
        m: robot.n_cables(),
    })
}

/// The modes of one cable with both ends fixed.
#[pyclass(frozen, module = "fastcable._core", name = "CableModes")]
pub(crate) struct PyCableModes {
    inner: CableModes,
}

#[pymethods]
impl PyCableModes {
    #[getter]
    fn in_plane_hz<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.in_plane_hz)
    }
    #[getter]
    fn out_of_plane_hz<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.inner.out_of_plane_hz)
    }
    #[getter]
    fn segments(&self) -> usize {
        self.inner.segments
    }
    #[getter]
    fn change(&self) -> f64 {
        self.inner.change
    }
    #[getter]
    #[allow(non_snake_case)]
    fn H(&self) -> f64 {
        self.inner.forces.horizontal
    }
    #[getter]
    #[allow(non_snake_case)]
    fn V_A(&self) -> f64 {
        self.inner.forces.vertical_a
    }
}

/// The `n` lowest in-plane and out-of-plane modes of one cable.
#[pyfunction]
#[pyo3(signature = (span, height, l0, ea, w, gravity, n, *, segments = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn cable_modes(
    py: Python<'_>,
    span: f64,
    height: f64,
    l0: f64,
    ea: f64,
    w: f64,
    gravity: f64,
    n: usize,
    segments: Option<usize>,
) -> PyResult<PyCableModes> {
    let opts = ModeOptions {
        segments,
        ..ModeOptions::default()
    };
    let inner = py
        .detach(|| dynamics::cable_modes(span, height, l0, Cable { ea, w }, gravity, n, &opts))
        .map_err(|e| to_pyerr(py, &e, None))?;
    Ok(PyCableModes { inner })
}
