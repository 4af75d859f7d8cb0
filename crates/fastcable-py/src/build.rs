//! The core's `Manipulator` from the per-cable arrays Python passes: the
//! shapes checked, each cable's spec assembled.

use fastcable_core::{Cable, CableError, CableSpec, Manipulator};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{per_cable, points3};
use crate::errors::to_pyerr;

/// The per-cable values (m each): EA (N), w (N/m), the tension limits (N,
/// inf for none), the pulley radius (m, 0 for none) and the axial damping
/// (N s).
pub(crate) struct PerCable {
    pub(crate) ea: Vec<f64>,
    pub(crate) w: Vec<f64>,
    pub(crate) tension_min: Vec<f64>,
    pub(crate) tension_max: Vec<f64>,
    pub(crate) pulley_radius: Vec<f64>,
    pub(crate) damping: Vec<f64>,
}

/// Why a model could not be built: a bad shape here, or the core's refusal.
pub(crate) enum Failure {
    Shape(PyErr),
    Core(CableError),
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Self::Shape(e)
    }
}

impl Failure {
    pub(crate) fn into_pyerr(self, py: Python<'_>) -> PyErr {
        match self {
            Self::Shape(e) => e,
            Self::Core(e) => to_pyerr(py, &e, None),
        }
    }
}

/// Anchors (m, 3) in the inertial frame (pulley entry points where a cable
/// has one), attachments (m, 3) in the platform frame, the per-cable
/// values, mass (kg), gravity (m/s^2), home (6,), the ground height (-inf
/// for none) and the inertia (9 values, row-major, about the centre of mass
/// in platform axes; None for a model without dynamics).
#[allow(clippy::too_many_arguments)]
pub(crate) fn manipulator(
    anchors: &PyReadonlyArray2<'_, f64>,
    attachments: &PyReadonlyArray2<'_, f64>,
    cables: PerCable,
    mass: f64,
    gravity: f64,
    home: &[f64],
    ground: f64,
    inertia: Option<Vec<f64>>,
) -> Result<Manipulator, Failure> {
    let PerCable {
        ea,
        w,
        tension_min,
        tension_max,
        pulley_radius,
        damping,
    } = cables;
    let m = anchors.shape()[0];
    let b = points3(anchors, "anchors", m)?;
    let a = points3(attachments, "attachments", m)?;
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
        .map_err(Failure::Core)?;
    Ok(inner)
}
