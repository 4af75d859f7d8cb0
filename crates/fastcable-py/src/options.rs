//! The solvers' keyword options and model names, validated into the
//! core's option structs.

use fastcable_core::dynamics::ModeModel;
use fastcable_core::{CableModel, Distribution, KinematicsOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pub(crate) fn parse_model(name: &str) -> PyResult<CableModel> {
    match name {
        "catenary" => Ok(CableModel::Catenary),
        "line" => Ok(CableModel::Line),
        other => Err(PyValueError::new_err(format!(
            "cable must be \"catenary\" or \"line\", got {other:?}"
        ))),
    }
}

/// The options of IK and the calls built on it: `tolerance` for the cable
/// equations, the iteration bound and a redundant robot's distribution.
pub(crate) fn kinematics_options(
    tolerance: f64,
    max_iterations: u32,
    distribution: &str,
) -> PyResult<KinematicsOptions> {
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
    let mut opts = kinematics_options(tolerance, KinematicsOptions::default().max_iterations, "min_norm")?;
    opts.cable.tolerance = tolerance;
    Ok(opts)
}

/// The model of the modes: "lumped", or a quasi-static "catenary" / "line".
pub(crate) fn mode_model(name: &str) -> PyResult<ModeModel> {
    if name == "lumped" {
        Ok(ModeModel::Lumped)
    } else {
        parse_model(name).map(ModeModel::QuasiStatic).map_err(|_| {
            PyValueError::new_err(format!(
                "cable must be \"lumped\", \"catenary\" or \"line\", got {name:?}"
            ))
        })
    }
}
