//! `fbm._core`: the Python face of the `fbm` library. Recordings cross as NumPy arrays
//! (`float32`, frames × markers × 3, NaN where missing); models cross as the same
//! `fbm-model/1` document the command writes, byte for byte. The work runs with the GIL
//! released. `python/fbm/__init__.py` re-exports it; `_core.pyi` types it.

mod convert;
mod labelling;
mod params;

use convert::{points_array, recording_from_array, signed_axis};
use fbm::apply::{export, joints, smooth as host_smooth};
use fbm::infer::document::ModelJson;
use fbm::infer::run::{self, json_bytes};
use fbm::prepare::Input;
use fbm::recording::Recording as HostRecording;
use fbm::report::tree::tree_text;
use numpy::{PyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

pyo3::create_exception!(
    _core,
    FbmError,
    PyException,
    "An error fbm reports: the file, what is wrong and what to do (the command's message)."
);

/// The command's message of an error: its whole chain, as `fbm` prints it after `error: `.
fn fbm_error(e: fbm::error::Error) -> PyErr {
    FbmError::new_err(format!("{e:#}"))
}

/// A recording: labels, rate and the points, with what the reader noticed.
#[pyclass(module = "fbm", frozen)]
struct Recording {
    /// What the reader found besides the samples (the samples themselves are `points`).
    meta: HostRecording,
    /// Name used as the model's source.
    #[pyo3(get)]
    name: String,
    /// frames × markers × 3, float32, mm, NaN where missing.
    #[pyo3(get)]
    points: Py<PyArray3<f32>>,
}

#[pymethods]
impl Recording {
    /// A recording of `points` (frames × markers × 3, mm, NaN where missing).
    #[new]
    #[pyo3(signature = (points, labels, rate, *, convention_up = "+z", name = "recording"))]
    fn new(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        labels: Vec<String>,
        rate: f32,
        convention_up: &str,
        name: &str,
    ) -> PyResult<Self> {
        let up = signed_axis(convention_up)?;
        let rec = recording_from_array(points, labels, rate, up)?;
        Ok(Self::from_host(py, rec, name.to_string()))
    }

    /// Marker labels, one per column of `points`.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.meta.labels.clone()
    }

    /// Frame rate in Hz.
    #[getter]
    fn rate(&self) -> f32 {
        self.meta.rate
    }

    /// Units the file declared (points are always in mm).
    #[getter]
    fn units(&self) -> String {
        self.meta.units.clone()
    }

    /// The file's number of its first frame.
    #[getter]
    fn first_frame(&self) -> u32 {
        self.meta.first_frame
    }

    /// What the reader found damaged but read past, one sentence each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.meta.warnings.clone()
    }

    /// Channels that are not markers and were left out, as (label, reason).
    #[getter]
    fn dropped(&self) -> Vec<(String, String)> {
        self.meta.dropped.clone()
    }

    /// The up axis of the file format's convention (`+y` for TRC, `+z` for C3D).
    #[getter]
    fn convention_up(&self) -> String {
        self.meta.convention_up.to_string()
    }

    fn __len__(&self) -> usize {
        self.frames()
    }

    fn __repr__(&self) -> String {
        format!(
            "<fbm.Recording {}: {} frames × {} markers at {} Hz>",
            self.name,
            self.frames(),
            self.meta.labels.len(),
            self.meta.rate
        )
    }
}

impl Recording {
    /// Hands `rec`'s samples to NumPy (moved, not copied) and keeps the rest.
    fn from_host(py: Python<'_>, mut rec: HostRecording, name: String) -> Self {
        let samples = std::mem::take(&mut rec.samples);
        let points = points_array(py, &samples, rec.labels.len());
        Recording {
            meta: rec,
            name,
            points,
        }
    }

    fn frames(&self) -> usize {
        Python::attach(|py| self.points.bind(py).shape()[0])
    }

    /// The host recording: the metadata with the samples read back from `points`.
    fn to_host(&self, py: Python<'_>) -> PyResult<HostRecording> {
        let data = recording_from_array(
            self.points.bind(py).as_any(),
            self.meta.labels.clone(),
            self.meta.rate,
            self.meta.convention_up,
        )?;
        Ok(HostRecording {
            samples: data.samples,
            ..self.meta.clone()
        })
    }
}

/// An inferred model: the `fbm-model/1` document.
#[pyclass(module = "fbm", frozen)]
struct Model {
    doc: ModelJson,
    json: String,
}

#[pymethods]
impl Model {
    /// A model from its `fbm-model/1` JSON text (as `fbm infer -o` writes it).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let doc = ModelJson::parse(text, "the model JSON")
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Model::new(doc)
    }

    /// Each segment's marker labels, in segment order (0 = the top of the body).
    #[getter]
    fn segments(&self) -> Vec<Vec<String>> {
        self.doc
            .segments
            .iter()
            .map(|s| s.markers.clone())
            .collect()
    }

    /// Each segment's parent segment id (`None` for the root).
    #[getter]
    fn parents(&self) -> Vec<Option<u16>> {
        self.doc.segments.iter().map(|s| s.parent).collect()
    }

    /// The root segment's id.
    #[getter]
    fn root(&self) -> Option<u16> {
        self.doc
            .segments
            .iter()
            .position(|s| s.parent.is_none())
            .map(|i| i as u16)
    }

    /// Labels of every marker of the recording, in file order.
    #[getter]
    fn markers(&self) -> Vec<String> {
        self.doc.markers.clone()
    }

    /// The warnings the model carries, one sentence each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.doc.warnings.clone()
    }

    /// The thresholds T_R and T_C in mm.
    #[getter]
    fn thresholds(&self) -> (f32, f32) {
        (self.doc.thresholds.range_e, self.doc.thresholds.range_c)
    }

    /// The `fbm-model/1` JSON, byte for byte what `fbm infer -o` writes.
    fn to_json(&self) -> String {
        self.json.clone()
    }

    /// The document as Python dicts and lists (`json.loads(model.to_json())`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.json)
    }

    /// The tree as text, segments indented under their parents (what `fbm infer` prints).
    fn tree(&self) -> String {
        tree_text(&self.doc)
    }

    fn __repr__(&self) -> String {
        format!(
            "<fbm.Model of {}: {} segments, {} markers>",
            self.doc.source.file,
            self.doc.segments.len(),
            self.doc.markers.len()
        )
    }
}

impl Model {
    fn new(doc: ModelJson) -> PyResult<Self> {
        let bytes = json_bytes(&doc).map_err(fbm_error)?;
        let json = String::from_utf8(bytes).map_err(|e| FbmError::new_err(e.to_string()))?;
        Ok(Model { doc, json })
    }
}

/// Reads a recording (.c3d, .trc, .csv/.tsv) as `fbm infer` does.
///
/// `markers` / `exclude`: glob patterns of labels to keep / leave out; `frames`: (first,
/// last), inclusive, counted from 1 (the recording's first frame is 1 whatever the file
/// numbers it; `Recording.first_frame` is the file's number of the first frame kept);
/// `strict`: refuse a file the reader found damaged instead of reading the damaged samples
/// as missing; `keep_spikes`: keep single-frame spikes (≥ 25 mm
/// off the path and back), which are otherwise read as missing; `unlabelled`: keep a C3D
/// file's unlabelled channels (`*12`) beside the labelled ones, as `label` wants them, and
/// read every sample as it is (no other option then). Raises `FbmError` with the command's
/// message for a file fbm cannot read.
#[pyfunction]
#[pyo3(signature = (path, *, markers = None, exclude = None, frames = None, strict = false, keep_spikes = false, unlabelled = false))]
#[allow(clippy::too_many_arguments)]
fn read(
    py: Python<'_>,
    path: PathBuf,
    markers: Option<Patterns>,
    exclude: Option<Patterns>,
    frames: Option<(usize, usize)>,
    strict: bool,
    keep_spikes: bool,
    unlabelled: bool,
) -> PyResult<Recording> {
    if unlabelled {
        if markers.is_some() || exclude.is_some() || frames.is_some() || strict || keep_spikes {
            return Err(PyValueError::new_err(
                "unlabelled=True reads every channel and sample as it is: give no other option",
            ));
        }
        let rec = py
            .detach(|| fbm::formats::read_candidates(&path, fbm::progress::QUIET))
            .map_err(fbm_error)?;
        return Ok(Recording::from_host(py, rec, file_name(&path)));
    }
    let input = Input {
        selection: fbm::recording::Selection {
            markers: markers.map(Patterns::into_vec).unwrap_or_default(),
            exclude: exclude.map(Patterns::into_vec).unwrap_or_default(),
            frames: frames.map(|(a, b)| fbm::recording::Frames::counted(a, b)),
        },
        strict,
        keep_spikes,
    };
    let rec = py
        .detach(|| input.load_with(&path, fbm::progress::QUIET))
        .map_err(fbm_error)?;
    Ok(Recording::from_host(py, rec, file_name(&path)))
}

/// Glob patterns of labels: one string, or a sequence of them.
#[derive(FromPyObject)]
enum Patterns {
    One(String),
    Many(Vec<String>),
}

impl Patterns {
    fn into_vec(self) -> Vec<String> {
        match self {
            Patterns::One(p) => vec![p],
            Patterns::Many(v) => v,
        }
    }
}

/// The file name a model names its source by.
fn file_name(path: &std::path::Path) -> String {
    path.file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("recording")
        .to_string()
}

/// Infers the model of `points` (or of a `Recording`).
///
/// `points`: frames × markers × 3 (float32 or float64, mm, NaN where a marker is missing),
/// with one label per marker and the frame rate in Hz; or a `Recording` alone.
/// `convention_up`: the up axis of the data's convention (`+z` for C3D data, `+y` for TRC),
/// which `up="auto"` starts from; `name`: the model's source name. Any other keyword is a
/// parameter by its name in the model's `params` block (`fbm.default_params()`), e.g.
/// `mode="streaming"`, `up="+z"`, `split_ratio=0`, `root_marker="C7"`, and `method=` a whole
/// method (`fbm`, `fbm-threshold`, `paper`, `kirk`, `variance`). Runs with the GIL released.
#[pyfunction]
#[pyo3(signature = (points, labels = None, rate = None, *, convention_up = "+z", name = "recording", **params))]
fn infer(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    labels: Option<Vec<String>>,
    rate: Option<f32>,
    convention_up: &str,
    name: &str,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let (rec, name) = host_recording(py, points, labels, rate, convention_up, name)?;
    model_of(py, &rec, &name, params, |rec, name, s| {
        run::infer(&[name], rec, s, fbm::progress::QUIET)
    })
}

/// Replays `points` (or a `Recording`) through the streaming engine frame by frame, as a
/// device does: the model a device must equal, byte for byte the one `fbm replay -o` writes
/// (always the streaming mode). Arguments and keywords are `infer`'s. Runs with the GIL
/// released.
#[pyfunction]
#[pyo3(signature = (points, labels = None, rate = None, *, convention_up = "+z", name = "recording", **params))]
fn replay(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    labels: Option<Vec<String>>,
    rate: Option<f32>,
    convention_up: &str,
    name: &str,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let (rec, name) = host_recording(py, points, labels, rate, convention_up, name)?;
    model_of(py, &rec, &name, params, |rec, name, s| {
        run::replay(&[name], rec, s)
    })
}

/// The model `run` makes of `rec` with the settings of `params`, with the GIL released.
fn model_of(
    py: Python<'_>,
    rec: &HostRecording,
    name: &str,
    params: Option<&Bound<'_, PyDict>>,
    run: impl Fn(
            &HostRecording,
            &str,
            &fbm::infer::settings::Settings,
        ) -> fbm::error::Result<run::Inferred>
        + Sync,
) -> PyResult<Model> {
    let settings = params::settings(params)?;
    let got = py.detach(|| run(rec, name, &settings)).map_err(fbm_error)?;
    Model::new(got.model)
}

/// The host recording of `infer`'s first arguments (a Recording, or points, labels and
/// rate), and its name.
fn host_recording(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    labels: Option<Vec<String>>,
    rate: Option<f32>,
    convention_up: &str,
    name: &str,
) -> PyResult<(HostRecording, String)> {
    if let Ok(r) = points.cast::<Recording>() {
        if labels.is_some() || rate.is_some() {
            return Err(PyValueError::new_err(
                "a Recording carries its own labels and rate: pass it alone",
            ));
        }
        let r = r.get();
        return Ok((r.to_host(py)?, r.name.clone()));
    }
    let (Some(labels), Some(rate)) = (labels, rate) else {
        return Err(PyValueError::new_err(
            "give labels and rate with a points array: infer(points, labels, rate)",
        ));
    };
    let rec = recording_from_array(points, labels, rate, signed_axis(convention_up)?)?;
    Ok((rec, name.to_string()))
}

/// Infers the model of one recording file, or of several of one subject pooled.
///
/// The model is byte for byte the one `fbm infer PATH... -o` writes; several files are
/// pooled (markers matched by label), so a range-of-motion trial separates what a walk
/// merges. Keywords are the parameters `infer` takes (the file says its own up convention
/// and name).
#[pyfunction]
#[pyo3(signature = (path, *more, **params))]
fn infer_file(
    py: Python<'_>,
    path: PathBuf,
    more: Vec<PathBuf>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let settings = params::settings(params)?;
    let files: Vec<PathBuf> = std::iter::once(path).chain(more).collect();
    let got = py
        .detach(|| {
            let rec = Input::default().load_all(&files, &settings, || fbm::progress::Quiet)?;
            run::infer(&files, &rec, &settings, fbm::progress::QUIET)
        })
        .map_err(fbm_error)?;
    Model::new(got.model)
}

/// The model given, or the default one inferred now.
fn model_or_default(
    py: Python<'_>,
    rec: &HostRecording,
    name: &str,
    model: Option<&Model>,
) -> PyResult<ModelJson> {
    match model {
        Some(m) => Ok(m.doc.clone()),
        None => py
            .detach(|| run::infer(&[name], rec, &Default::default(), fbm::progress::QUIET))
            .map(|got| got.model)
            .map_err(fbm_error),
    }
}

/// Joint centres of a model's tree on a recording: the document `fbm skeleton -o` writes,
/// and every joint's trajectory.
#[pyfunction]
#[pyo3(signature = (recording, model = None, *, method = "score"))]
fn skeleton<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    model: Option<&Bound<'py, Model>>,
    method: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let method = joints::method_by_name(method).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown joint method `{method}`; use \"score\" or \"sphere\""
        ))
    })?;
    let r = recording.get();
    let rec = r.to_host(py)?;
    let doc = model_or_default(py, &rec, &r.name, model.map(|m| m.get()))?;
    let name = r.name.clone();
    let (json, joints_rec) = py
        .detach(|| -> fbm::error::Result<_> {
            let core = joints::model_from_json(&doc, &rec, &name)?;
            let (out, motion) = export::skeleton(&core, &rec, method, &name)?;
            let joints_rec = export::joint_recording(&core, &rec, &motion, false);
            Ok((String::from_utf8(json_bytes(&out)?)?, joints_rec))
        })
        .map_err(fbm_error)?;
    let out = PyDict::new(py);
    out.set_item("document", from_json(py, &json)?)?;
    out.set_item("json", json)?;
    out.set_item("labels", PyList::new(py, &joints_rec.labels)?)?;
    let points = points_array(py, &joints_rec.samples, joints_rec.labels.len());
    out.set_item("trajectories", points)?;
    Ok(out)
}

/// Low-passes every marker at a cut-off set by how rigidly it rides its segment (as
/// `fbm smooth`); returns the smoothed recording and the per-marker report.
#[pyfunction]
#[pyo3(signature = (recording, model = None, *, cutoff_min = None, cutoff_max = None, causal = false))]
fn smooth<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    model: Option<&Bound<'py, Model>>,
    cutoff_min: Option<f32>,
    cutoff_max: Option<f32>,
    causal: bool,
) -> PyResult<(Recording, Bound<'py, PyAny>)> {
    let d = fbm_nostd::filter::Cutoffs::DEFAULT;
    let c = fbm_nostd::filter::Cutoffs {
        min: cutoff_min.unwrap_or(d.min),
        max: cutoff_max.unwrap_or(d.max),
    };
    let r = recording.get();
    let mut rec = r.to_host(py)?;
    let doc = model_or_default(py, &rec, &r.name, model.map(|m| m.get()))?;
    let name = r.name.clone();
    let report = py
        .detach(|| -> fbm::error::Result<_> {
            let core = joints::model_from_json(&doc, &rec, &name)?;
            let report = host_smooth::smooth(&core, &mut rec, c, causal)?;
            Ok(String::from_utf8(json_bytes(&report)?)?)
        })
        .map_err(fbm_error)?;
    let report = from_json(py, &report)?;
    Ok((Recording::from_host(py, rec, r.name.clone()), report))
}

/// Repairs the recording's artefacts (unless `repair` is false: samples further than
/// `artefact_k` × their normal distance from where their rigid partners carry them removed,
/// swapped labels exchanged back) and fills its gaps where it can (as `fbm fill`): each marker
/// carried by its most rigid partners and the model's joint centres, else Gløersen &
/// Federolf's R2 (`method`: "auto", "rigid", "r2" or "linear"); gaps longer than `max_gap`
/// seconds stay missing. Returns the filled recording and the report of every artefact and
/// gap.
#[pyfunction]
#[pyo3(signature = (recording, model = None, *, method = "auto", max_gap = None, repair = true, artefact_k = fbm::apply::artefacts::K))]
fn fill<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    model: Option<&Bound<'py, Model>>,
    method: &str,
    max_gap: Option<f64>,
    repair: bool,
    artefact_k: f32,
) -> PyResult<(Recording, Bound<'py, PyAny>)> {
    let m = fbm::apply::fill::Method::by_key(method).ok_or_else(|| {
        PyValueError::new_err(format!(
            "unknown fill method `{method}`; use \"auto\", \"rigid\", \"r2\" or \"linear\""
        ))
    })?;
    if let Some(s) = max_gap.filter(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(PyValueError::new_err(format!(
            "max_gap {s}: give a positive number of seconds"
        )));
    }
    if !(artefact_k.is_finite() && artefact_k > 0.0) {
        return Err(PyValueError::new_err(format!(
            "artefact_k {artefact_k}: give a positive number"
        )));
    }
    let r = recording.get();
    let mut rec = r.to_host(py)?;
    let given = model.is_some();
    let doc = model_or_default(py, &rec, &r.name, model.map(|m| m.get()))?;
    let name = r.name.clone();
    let longest = max_gap.map(|s| (s * f64::from(rec.rate)).floor() as usize);
    let (out, report) = py
        .detach(|| -> fbm::error::Result<_> {
            let core = joints::model_from_json(&doc, &rec, &name)?;
            let found =
                fbm::apply::artefacts::find(&mut rec, Some(&core), !given, &[], artefact_k, repair);
            let (out, mut report) =
                fbm::apply::fill::fill_recording(&rec, Some(&core), m, longest, &name)?;
            report.artefacts = found;
            Ok((out, String::from_utf8(json_bytes(&report)?)?))
        })
        .map_err(fbm_error)?;
    let report = from_json(py, &report)?;
    Ok((Recording::from_host(py, out, r.name.clone()), report))
}

/// The names of the parameters `infer` takes, with their default values (the model's
/// `params` block).
#[pyfunction]
fn default_params<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_string(&fbm::infer::settings::Settings::default())
        .map_err(|e| FbmError::new_err(e.to_string()))?;
    from_json(py, &json)
}

/// JSON text as Python dicts and lists (`json.loads`).
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FbmError", m.py().get_type::<FbmError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Recording>()?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(infer, m)?)?;
    m.add_function(wrap_pyfunction!(infer_file, m)?)?;
    m.add_function(wrap_pyfunction!(replay, m)?)?;
    m.add_function(wrap_pyfunction!(skeleton, m)?)?;
    m.add_function(wrap_pyfunction!(smooth, m)?)?;
    m.add_function(wrap_pyfunction!(fill, m)?)?;
    m.add_function(wrap_pyfunction!(labelling::subject, m)?)?;
    m.add_function(wrap_pyfunction!(labelling::label, m)?)?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    Ok(())
}
