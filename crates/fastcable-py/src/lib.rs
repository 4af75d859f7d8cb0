//! Python bindings of fastcable-core: numpy in and out, errors mapped to
//! Python exceptions in one place, the GIL released around every solve.
//!
//! The Python package (`python/fastcable`) normalises every argument to a
//! C-contiguous float64 array of the right shape before calling in here, and
//! broadcasts; this crate only moves data and maps errors. No algorithm
//! lives here.

mod arrays;
mod catenary;
mod errors;
mod model;
mod model_file;
mod modes;
mod options;
mod pose;
mod scratch;
mod simulate;
mod tracker;

use pyo3::prelude::*;

use errors::{ConvergenceError, SingularConfigurationError, SlackCableError};
use model::Model;

#[pymodule(name = "_core")]
fn fastcable_core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add(
        "STATUS",
        fastcable_core::error::STATUS
            .into_iter()
            .collect::<std::collections::HashMap<i8, &str>>(),
    )?;
    m.add_function(wrap_pyfunction!(model_file::read_model, m)?)?;
    m.add_function(wrap_pyfunction!(catenary::catenary_forces, m)?)?;
    m.add_function(wrap_pyfunction!(catenary::catenary_forces_one, m)?)?;
    m.add_function(wrap_pyfunction!(catenary::catenary_shape, m)?)?;
    m.add_function(wrap_pyfunction!(catenary::catenary_ends, m)?)?;
    m.add_function(wrap_pyfunction!(catenary::catenary_profile, m)?)?;
    m.add_function(wrap_pyfunction!(modes::cable_modes, m)?)?;
    m.add_function(wrap_pyfunction!(modes::modes_pose, m)?)?;
    m.add_function(wrap_pyfunction!(modes::modes, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_batch, m)?)?;
    m.add_class::<Model>()?;
    m.add_class::<model_file::ModelFile>()?;
    m.add_class::<modes::ModesPose>()?;
    m.add_class::<modes::ModesBatch>()?;
    m.add_class::<modes::PyCableModes>()?;
    m.add_class::<simulate::Simulator>()?;
    m.add_class::<simulate::SimRecord>()?;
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
