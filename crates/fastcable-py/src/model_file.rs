//! Model files: a configuration (dict or file) read by the core's schema
//! reader, `fastcable_core::model_file`, into a `ModelFile` result.

use fastcable_core::model_file::{self, ModelFileError};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

use crate::arrays::{array2, Array2};
use crate::model::Model;

/// A configuration read: the model (whose `anchors` and `attachments`
/// are its own), its arrays by name.
#[pyclass(frozen, module = "fastcable._core", name = "ModelFile")]
pub(crate) struct ModelFile {
    /// The robot.
    #[pyo3(get)]
    model: Py<Model>,
    platform_points: Vec<[f64; 3]>,
    attachment: Vec<usize>,
}

/// One value per cable of `model`, as an (m,) array.
fn per_cable<'py>(
    py: Python<'py>,
    model: &Model,
    f: impl Fn(&fastcable_core::CableSpec) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, model.inner.cables().iter().map(f).collect())
}

#[pymethods]
impl ModelFile {
    /// The distinct platform points a_j (k, 3), m, platform frame.
    #[getter]
    fn platform_points<'py>(&self, py: Python<'py>) -> PyResult<Array2<'py>> {
        array2(py, self.platform_points.concat(), 3)
    }
    /// Each cable's platform point (m,), an index into `platform_points`.
    #[getter]
    fn attachment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let i = self.attachment.iter().map(|&j| i64::try_from(j).unwrap_or(i64::MAX));
        PyArray1::from_vec(py, i.collect())
    }
    /// Axial stiffness EA0 of each cable (m,), N.
    #[getter]
    fn ea<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.cable.ea)
    }
    /// Weight per unstrained metre of each cable (m,), N/m.
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.cable.w)
    }
    /// Lower tension limit of each cable (m,), N.
    #[getter]
    fn tension_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.tension_min)
    }
    /// Upper tension limit of each cable (m,), N; inf for none.
    #[getter]
    fn tension_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.tension_max)
    }
    /// Radius of each cable's pulley (m,), m; 0 for none.
    #[getter]
    fn pulley_radius<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.pulley_radius)
    }
    /// Axial damping BA of each cable (m,), N s.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        per_cable(py, self.model.get(), |c| c.damping)
    }
    /// Platform mass, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.model.get().inner.mass()
    }
    /// Gravity, m/s^2.
    #[getter]
    fn gravity(&self) -> f64 {
        self.model.get().inner.gravity()
    }
    /// Height of the ground, m; -inf for none.
    #[getter]
    fn ground(&self) -> f64 {
        self.model.get().inner.ground()
    }
    /// FK's default starting pose (6,).
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.model.get().inner.home())
    }
    /// The platform's inertia (3, 3), kg m^2, about its centre of mass in
    /// platform axes; None for a model without dynamics.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> PyResult<Option<Array2<'py>>> {
        self.model
            .get()
            .inner
            .inertia()
            .map(|i| array2(py, i.transpose().iter().copied().collect(), 3))
            .transpose()
    }
}

/// The deepest nesting of a configuration's values read: a section, an
/// array of cables, a cable's table, a pulley's table, a matrix's row.
const DEPTH: usize = 16;

/// `obj`, found at `at` in a configuration, as a TOML value: tables from
/// mappings with string keys, arrays from lists and tuples, numbers,
/// strings and booleans; integers beyond 64 bits as the nearest double
/// (infinite beyond its range). Nested deeper than [`DEPTH`], which no
/// field of the schema is, it is refused.
fn to_toml(obj: &Bound<'_, PyAny>, at: &str, depth: usize) -> PyResult<Value> {
    if depth > DEPTH {
        return Err(PyValueError::new_err(format!(
            "field {at}: nested deeper than {DEPTH} levels, which no field of a model is"
        )));
    }
    let field = |k: &str| {
        if at.is_empty() {
            k.to_owned()
        } else {
            format!("{at}.{k}")
        }
    };
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Integer(i));
        }
        let big = obj.extract::<f64>().unwrap_or_else(|_| {
            let negative = obj.lt(0).unwrap_or(false);
            if negative {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            }
        });
        return Ok(Value::Float(big));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.cast::<PyString>() else {
                return Err(PyValueError::new_err(format!(
                    "field {at}: key {} must be a string",
                    k.repr()?
                )));
            };
            let k = k.to_str()?.to_owned();
            let value = to_toml(&v, &field(&k), depth + 1)?;
            t.insert(k, value);
        }
        return Ok(Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_toml(&v?, &format!("{at}[{i}]"), depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    // Other real numbers (fractions, decimals) as the nearest double.
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    Err(PyValueError::new_err(format!(
        "field {at} = {}: must be a number, a string, an array or a table",
        obj.repr()?
    )))
}

/// A configuration (a dict of sections, as a model file reads) checked
/// field by field and read into a model by the core's schema reader.
#[pyfunction]
pub(crate) fn read_model(py: Python<'_>, config: &Bound<'_, PyDict>) -> PyResult<ModelFile> {
    let Value::Table(doc) = to_toml(config.as_any(), "", 0)? else {
        return Err(PyValueError::new_err("a configuration must be a table"));
    };
    let file = py
        .detach(|| model_file::read(&doc))
        .map_err(|e: ModelFileError| PyValueError::new_err(e.to_string()))?;
    Ok(ModelFile {
        model: Py::new(py, Model::wrap(file.model))?,
        platform_points: file.platform_points,
        attachment: file.attachment,
    })
}
