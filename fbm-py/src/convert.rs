//! Recordings between NumPy and the host: frames × markers × 3 `float32` with NaN where a
//! marker is missing, checked with messages that say what to pass instead.

use fbm::recording::Recording;
use fbm_nostd::params::SignedAxis;
use numpy::ndarray::{Array3, ArrayView3};
use numpy::{
    dtype, IntoPyArray, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The samples of `m` markers as a frames × m × 3 array (NaN where missing), handed to NumPy
/// without a copy.
pub fn points_array(py: Python<'_>, samples: &[Option<[f32; 3]>], m: usize) -> Py<PyArray3<f32>> {
    let frames = samples.len().checked_div(m).unwrap_or(0);
    let mut flat = Vec::with_capacity(frames * m * 3);
    for s in samples {
        flat.extend_from_slice(&s.unwrap_or([f32::NAN; 3]));
    }
    // The shape holds exactly these values, so this cannot fail.
    let array =
        Array3::from_shape_vec((frames, m, 3), flat).unwrap_or_else(|_| Array3::zeros((0, m, 3)));
    array.into_pyarray(py).unbind()
}

/// A recording of `points` (frames × markers × 3, float32 or float64, mm, NaN = missing).
pub fn recording_from_array(
    points: &Bound<'_, PyAny>,
    labels: Vec<String>,
    rate: f32,
    convention_up: SignedAxis,
) -> PyResult<Recording> {
    let Ok(array) = points.cast::<PyUntypedArray>() else {
        return Err(PyTypeError::new_err(format!(
            "points must be a NumPy array of shape (frames, markers, 3), not {}; \
             numpy.asarray(points, dtype=numpy.float32) makes one",
            points.get_type().name()?
        )));
    };
    let shape = array.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(PyValueError::new_err(shape_message(&shape)));
    }
    if labels.len() != shape[1] {
        return Err(PyValueError::new_err(format!(
            "{} labels for {} markers: give one label per column of points (shape {:?})",
            labels.len(),
            shape[1],
            shape
        )));
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(PyValueError::new_err(format!(
            "rate must be the frame rate in Hz, a positive number, not {rate}"
        )));
    }
    let py = points.py();
    let samples = if array.dtype().is_equiv_to(&dtype::<f32>(py)) {
        let a = points.cast::<PyArray3<f32>>()?.readonly();
        samples_of(a.as_array(), |v| v)
    } else if array.dtype().is_equiv_to(&dtype::<f64>(py)) {
        let a = points.cast::<PyArray3<f64>>()?.readonly();
        samples_of(a.as_array(), |v| v as f32)
    } else {
        return Err(PyTypeError::new_err(format!(
            "points must be float32 or float64 (mm, NaN where missing), not {}; \
             points.astype(numpy.float32) converts it (in the machine's byte order)",
            array.dtype()
        )));
    };
    // Empty and repeated labels renamed as the file readers do (`X#2`), and reported in the
    // model's warnings.
    let mut labels = labels;
    let renamed = fbm::recording::unique_labels(&mut labels);
    Ok(Recording {
        renamed,
        ..Recording::new(labels, rate, samples, convention_up)
    })
}

/// What to pass instead of an array of `shape`.
fn shape_message(shape: &[usize]) -> String {
    let mut text = format!(
        "points must have shape (frames, markers, 3), not {}",
        shape_text(shape)
    );
    if shape.len() == 3 && (shape[0] == 4 || shape[0] == 3) {
        text += &format!(
            "; ezc3d's c3d[\"data\"][\"points\"] is ({}, markers, frames): pass \
             points[:3].transpose(2, 1, 0)",
            shape[0]
        );
    } else if shape.len() == 2 && shape[1].is_multiple_of(3) {
        text += &format!(
            "; a table of X Y Z columns becomes one with points.reshape(-1, {}, 3)",
            shape[1] / 3
        );
    }
    text
}

/// `shape` as Python writes a tuple.
fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    match parts.len() {
        1 => format!("({},)", parts[0]),
        _ => format!("({})", parts.join(", ")),
    }
}

/// The samples of a frames × markers × 3 view: a marker with any non-finite coordinate is
/// missing in that frame.
fn samples_of<T: Copy>(a: ArrayView3<'_, T>, f32_of: impl Fn(T) -> f32) -> Vec<Option<[f32; 3]>> {
    let (frames, m, _) = a.dim();
    let mut out = Vec::with_capacity(frames * m);
    for f in 0..frames {
        for k in 0..m {
            let p = [
                f32_of(a[[f, k, 0]]),
                f32_of(a[[f, k, 1]]),
                f32_of(a[[f, k, 2]]),
            ];
            out.push(p.iter().all(|v| v.is_finite()).then_some(p));
        }
    }
    out
}

/// `+z`, `-y`, … as a signed axis.
pub fn signed_axis(text: &str) -> PyResult<SignedAxis> {
    text.parse()
        .map_err(|e| PyValueError::new_err(format!("`{text}` is no axis: {e}")))
}
