//! Labelling from Python: the subject a labelled recording teaches (`fbm-subject/1`, as
//! `fbm infer --subject` writes it) and `label` (as `fbm label`).

use super::{fbm_error, from_json, model_or_default, Model, Recording};
use fbm::apply::label::{output, Scale};
use fbm::infer::run::json_bytes;
use fbm::infer::subject::Subject;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The subject document (`fbm-subject/1`, as dicts and lists) a labelled recording teaches:
/// what `label` needs to name this subject's other trials. `model`: the recording's model
/// (inferred now when not given).
#[pyfunction]
#[pyo3(signature = (recording, model = None))]
pub fn subject<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    model: Option<&Bound<'py, Model>>,
) -> PyResult<Bound<'py, PyAny>> {
    let r = recording.get();
    let rec = r.to_host(py)?;
    let doc = model_or_default(py, &rec, &r.name, model.map(|m| m.get()))?;
    let name = r.name.clone();
    let json = py
        .detach(|| -> fbm::error::Result<String> {
            let s = Subject::learn(&rec, &doc, &[name])?;
            Ok(String::from_utf8(json_bytes(&s)?)?)
        })
        .map_err(fbm_error)?;
    from_json(py, &json)
}

/// Names the trajectories of `recording` with the markers of `subject` (the document
/// `subject()` returns, or `fbm infer --subject` writes, loaded with `json.load`), as
/// `fbm label` does: returns the labelled recording (the subject's markers in its order,
/// then what was left unlabelled as `*0`, `*1` …) and the report (every piece's label,
/// confidence or reason). `scale`: "same", or "auto" for another subject of the same marker
/// set; `check`: the report marks the pieces whose own label disagrees.
#[pyfunction]
#[pyo3(signature = (recording, subject, *, scale = "same", check = false))]
pub fn label<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    subject: &Bound<'py, PyAny>,
    scale: &str,
    check: bool,
) -> PyResult<(Recording, Bound<'py, PyAny>)> {
    let scale = match scale {
        "same" => Scale::Same,
        "auto" => Scale::Auto,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown scale `{other}`; use \"same\" or \"auto\""
            )))
        }
    };
    let text: String = py
        .import("json")?
        .call_method1("dumps", (subject,))?
        .extract()?;
    let subject: Subject = serde_json::from_str(&text).map_err(|e| {
        PyValueError::new_err(format!(
            "not a subject document ({e}); make one with fbm.subject(recording) or `fbm infer LABELLED --subject FILE`"
        ))
    })?;
    let r = recording.get();
    let rec = r.to_host(py)?;
    let name = r.name.clone();
    let (out, report) = py
        .detach(|| -> fbm::error::Result<_> {
            let got = fbm::apply::label::label(&rec, &subject, scale);
            let report = output::report(&rec, &subject, &got, &name, check);
            let out = output::labelled(&rec, &subject, &got);
            Ok((out, String::from_utf8(json_bytes(&report)?)?))
        })
        .map_err(fbm_error)?;
    Ok((
        Recording::from_host(py, out, r.name.clone()),
        from_json(py, &report)?,
    ))
}
