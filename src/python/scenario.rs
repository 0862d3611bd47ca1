//! `bumpsurf_rs.Scenario`: a validated scenario, loaded from a file, a JSON string or a
//! dict, with its sections readable as plain Python values.

use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::convert::{from_json, to_json};
use crate::errors::{guarded, py_error};
use bumpsurf::scenario;

/// A validated scenario (the JSON file format; `bumpsurf schema` prints its JSON Schema).
#[pyclass(name = "Scenario", module = "bumpsurf_rs", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    pub inner: scenario::Scenario,
}

impl PyScenario {
    fn section<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let value = self.inner.to_value();
        from_json(py, &value[key])
    }
}

#[pymethods]
impl PyScenario {
    /// Loads and validates a scenario file.
    #[classmethod]
    fn load(_cls: &Bound<'_, PyType>, path: std::path::PathBuf) -> PyResult<Self> {
        guarded(|| {
            Ok(PyScenario {
                inner: scenario::Scenario::load(&path).map_err(py_error)?,
            })
        })
    }

    /// Parses and validates a scenario from JSON text.
    #[classmethod]
    fn from_json(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        guarded(|| {
            Ok(PyScenario {
                inner: scenario::Scenario::from_json(text).map_err(py_error)?,
            })
        })
    }

    /// Validates a scenario given as a dict of plain values (lists, numbers, strings;
    /// numpy arrays are accepted too).
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, PyType>, data: &Bound<'_, PyAny>) -> PyResult<Self> {
        guarded(|| {
            let value = to_json(data, "")?;
            Ok(PyScenario {
                inner: scenario::Scenario::from_value(value).map_err(py_error)?,
            })
        })
    }

    /// The scenario as JSON text, every default filled in.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The scenario as a dict of plain values, every default filled in.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.inner.to_value())
    }

    /// A copy with some fields replaced: `s.replace({"planner": {"seed": 3}})` merges the
    /// given sections into this scenario's and validates the result.
    fn replace(&self, changes: &Bound<'_, PyAny>) -> PyResult<Self> {
        guarded(|| {
            let mut value = self.inner.to_value();
            merge(&mut value, to_json(changes, "")?);
            Ok(PyScenario {
                inner: scenario::Scenario::from_value(value).map_err(py_error)?,
            })
        })
    }

    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name.clone()
    }

    #[getter]
    fn description(&self) -> Option<String> {
        self.inner.description.clone()
    }

    #[getter]
    fn world<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "world")
    }

    #[getter]
    fn robot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "robot")
    }

    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "start")
    }

    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "goal")
    }

    #[getter]
    fn static_obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "static_obstacles")
    }

    #[getter]
    fn moving_obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "moving_obstacles")
    }

    #[getter]
    fn planner<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "planner")
    }

    #[getter]
    fn decision<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "decision")
    }

    #[getter]
    fn sim<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.section(py, "sim")
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, static_obstacles={}, moving_obstacles={})",
            self.inner.name.as_deref().unwrap_or(""),
            self.inner.static_obstacles.len(),
            self.inner.moving_obstacles.len()
        )
    }
}

/// Merges `changes` into `base`: objects key by key, anything else replaced.
fn merge(base: &mut serde_json::Value, changes: serde_json::Value) {
    match (base, changes) {
        (serde_json::Value::Object(b), serde_json::Value::Object(c)) => {
            for (k, v) in c {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// The JSON Schema of the scenario format, as a dict.
#[pyfunction]
pub fn scenario_schema(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    from_json(py, &scenario::json_schema())
}

/// The names of the random world kinds.
#[pyfunction]
pub fn random_kinds() -> Vec<&'static str> {
    bumpsurf::experiment::StaticKind::ALL
        .iter()
        .map(|k| k.name())
        .collect()
}
