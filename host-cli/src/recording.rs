//! The in-memory recording every reader produces: labels, rate, frames × markers in mm.

use fbm_nostd::params::SignedAxis;

/// A motion-capture recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Marker labels, one per column.
    pub labels: Vec<String>,
    /// Frame rate in Hz.
    pub rate: f32,
    /// `frames × labels.len()` samples in mm, row-major; `None` = missing.
    pub samples: Vec<Option<[f32; 3]>>,
    /// Up axis of the file format's convention (TRC +Y, C3D +Z).
    pub convention_up: SignedAxis,
    /// Channels of the file that are not markers and were left out: (label, reason).
    pub dropped: Vec<(String, String)>,
}

impl Recording {
    /// Number of markers.
    pub fn markers(&self) -> usize {
        self.labels.len()
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.samples.len().checked_div(self.markers()).unwrap_or(0)
    }

    /// Frame `n`.
    pub fn frame(&self, n: usize) -> &[Option<[f32; 3]>] {
        let m = self.markers();
        &self.samples[n * m..(n + 1) * m]
    }

    /// Iterates over frames.
    pub fn iter_frames(&self) -> impl Iterator<Item = &[Option<[f32; 3]>]> {
        self.samples.chunks_exact(self.markers().max(1))
    }
}
