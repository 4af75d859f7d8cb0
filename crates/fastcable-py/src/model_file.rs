//! Model files read by the core: the Rust side of the shipped models.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::model::Model;

/// A model file's text read by the core's own reader
/// (`fastcable_core::model_file`): the Rust side of the shipped models,
/// which the tests hold to the Python package's reading of the same files.
#[pyfunction]
pub(crate) fn model_from_toml(text: &str) -> PyResult<Model> {
    fastcable_core::model_file::from_toml(text)
        .map(Model::wrap)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}
