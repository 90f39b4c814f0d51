//! `infer`'s keyword parameters: the model's `params` block by name (`fbm.default_params()`
//! lists them), over the defaults, with `method=` for a whole method as `--method` gives it.

use fbm::infer::method::Method;
use fbm::infer::settings::Settings;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use serde_json::Value;

/// The settings of `kwargs`: `method` first, then each parameter over it.
pub fn settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut base = Settings::default();
    let Some(kwargs) = kwargs else {
        return Ok(base);
    };
    if let Some(m) = kwargs.get_item("method")? {
        base = method(&m.extract::<String>()?)?.apply(base);
    }
    let mut doc = serde_json::to_value(&base).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let Value::Object(fields) = &mut doc else {
        return Err(PyValueError::new_err("settings are not a JSON object"));
    };
    let known: Vec<String> = fields.keys().cloned().collect();
    for (key, value) in kwargs.iter() {
        let key: String = key.extract()?;
        if key == "method" {
            continue;
        }
        let Some(slot) = fields.get_mut(&key) else {
            return Err(PyTypeError::new_err(format!(
                "unknown parameter `{key}`; the parameters are method, {} (fbm.default_params() \
                 gives their defaults)",
                known.join(", ")
            )));
        };
        *slot = json_of(&value).map_err(|(finite, e)| match finite {
            true => PyTypeError::new_err(format!("parameter `{key}`: {e}")),
            false => PyValueError::new_err(format!("parameter `{key}`: {e}")),
        })?;
        // Checked one at a time, so the message names the parameter at fault.
        let single = serde_json::to_value(&base)
            .map(|mut v| {
                v[&key] = slot.clone();
                v
            })
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        serde_json::from_value::<Settings>(single)
            .map_err(|e| PyValueError::new_err(format!("parameter `{key}`: {e}")))?;
    }
    serde_json::from_value(doc).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A whole method by its command-line name.
fn method(name: &str) -> PyResult<Method> {
    Method::ALL
        .into_iter()
        .find(|m| m.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            PyValueError::new_err(format!(
                "unknown method `{name}`; the methods are {}",
                names.join(", ")
            ))
        })
}

/// A Python value as JSON: None, bools, numbers, strings and sequences of them. The error
/// says whether the value was of a kind no parameter takes (`true`: a type error) or a
/// number that is not finite (`false`: a value error).
fn json_of(v: &Bound<'_, PyAny>) -> Result<Value, (bool, String)> {
    if v.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = v.cast::<pyo3::types::PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Value::from(i));
    }
    if let Ok(f) = v.extract::<f64>() {
        return serde_json::Number::from_f64(f)
            .map(Value::Number)
            .ok_or_else(|| (false, format!("{f} is not a finite number")));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::String(s));
    }
    if v.cast::<PyList>().is_ok() || v.cast::<PyTuple>().is_ok() {
        let items: Vec<Bound<'_, PyAny>> = v
            .try_iter()
            .map_err(|e| (true, e.to_string()))?
            .collect::<PyResult<_>>()
            .map_err(|e| (true, e.to_string()))?;
        return items
            .iter()
            .map(json_of)
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array);
    }
    Err((
        true,
        format!(
            "a {} is not a parameter value (numbers, strings, booleans, None or lists of them)",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ),
    ))
}
