//! One pose's IK or FK answer, its fields made into arrays only when read:
//! a single-pose call then costs one object, not a dozen arrays.

use fastcable_core::{EndForces, FkSolution, IkSolution};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{array2, Array1, Array2};

fn horizontal<'py>(py: Python<'py>, f: &[EndForces]) -> Array1<'py> {
    PyArray1::from_vec(py, f.iter().map(|f| f.horizontal).collect())
}

fn vertical<'py>(py: Python<'py>, f: &[EndForces]) -> Array1<'py> {
    PyArray1::from_vec(py, f.iter().map(|f| f.vertical_a).collect())
}

fn points<'py>(py: Python<'py>, p: &[nalgebra::Vector3<f64>]) -> PyResult<Array2<'py>> {
    array2(py, p.iter().flat_map(|v| [v.x, v.y, v.z]).collect(), 3)
}

/// IK at one pose: the fields of `IkResult` (m,) and (m, 3), as read.
#[pyclass(frozen, module = "fastcable._core", name = "IkPose")]
pub(crate) struct IkPose {
    s: IkSolution,
}

impl IkPose {
    pub(crate) fn new(s: IkSolution) -> Self {
        Self { s }
    }
}

#[pymethods]
impl IkPose {
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.lengths)
    }
    #[getter(H)]
    fn horizontal<'py>(&self, py: Python<'py>) -> Array1<'py> {
        horizontal(py, &self.s.forces)
    }
    #[getter(V_A)]
    fn vertical<'py>(&self, py: Python<'py>) -> Array1<'py> {
        vertical(py, &self.s.forces)
    }
    #[getter]
    fn span<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.span)
    }
    #[getter]
    fn height<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.height)
    }
    #[getter]
    fn chord<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.chord)
    }
    #[getter]
    fn active<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_vec(py, self.s.active.iter().map(|&a| f64::from(a)).collect())
    }
    #[getter]
    fn exit_points<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        points(py, &self.s.exit_points)
    }
    #[getter]
    fn wrap_angles<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.wrap_angles)
    }
    #[getter]
    fn iterations(&self) -> u32 {
        self.s.iterations
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.s.residual
    }
}

/// FK of one length set: the fields of `FkResult`, as read.
#[pyclass(frozen, module = "fastcable._core", name = "FkPose")]
pub(crate) struct FkPose {
    s: FkSolution,
}

impl FkPose {
    pub(crate) fn new(s: FkSolution) -> Self {
        Self { s }
    }
}

#[pymethods]
impl FkPose {
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.pose)
    }
    #[getter(H)]
    fn horizontal<'py>(&self, py: Python<'py>) -> Array1<'py> {
        horizontal(py, &self.s.forces)
    }
    #[getter(V_A)]
    fn vertical<'py>(&self, py: Python<'py>) -> Array1<'py> {
        vertical(py, &self.s.forces)
    }
    #[getter]
    fn exit_points<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        points(py, &self.s.exit_points)
    }
    #[getter]
    fn wrap_angles<'py>(&self, py: Python<'py>) -> Array1<'py> {
        PyArray1::from_slice(py, &self.s.wrap_angles)
    }
    #[getter]
    fn iterations(&self) -> u32 {
        self.s.iterations
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.s.residual
    }
}
