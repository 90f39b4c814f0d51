//! Typed errors of the core: small, `Copy`, one variant per way inference can fail.

use core::fmt;

/// Why inference could not produce a model.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The recording has more markers than the engine's capacity.
    TooManyMarkers {
        /// Markers in the recording.
        markers: usize,
        /// Compile-time capacity.
        capacity: usize,
    },
    /// A caller-owned buffer is shorter than required.
    BufferTooSmall {
        /// Which buffer.
        what: &'static str,
        /// Required length.
        needed: usize,
        /// Length given.
        got: usize,
    },
    /// A frame had a different number of markers than configured.
    FrameWidth {
        /// Markers expected.
        expected: usize,
        /// Markers given.
        got: usize,
    },
    /// A parameter is out of its valid range.
    InvalidParameter(&'static str),
    /// No frame was pushed.
    NoFrames,
    /// Fewer than 3 markers are usable (present often enough).
    TooFewMarkers {
        /// Usable markers.
        usable: usize,
    },
    /// No pair of usable markers has enough common samples.
    NoCommonSamples,
    /// The markers hardly move: structure inference needs motion.
    NoMotion {
        /// Median over markers of the mean speed, mm per frame.
        median_speed: f32,
        /// 90th percentile of R^E over marker pairs, mm.
        p90_range: f32,
    },
    /// No steady frame with usable markers exists.
    NoSteadyFrame,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::TooManyMarkers { markers, capacity } => write!(
                f,
                "{markers} markers exceed this build's capacity of {capacity}; select fewer markers"
            ),
            Error::BufferTooSmall { what, needed, got } => {
                write!(f, "buffer `{what}` holds {got} entries, {needed} needed")
            }
            Error::FrameWidth { expected, got } => {
                write!(f, "frame has {got} markers, {expected} configured")
            }
            Error::InvalidParameter(p) => write!(f, "parameter out of range: {p}"),
            Error::NoFrames => write!(f, "the recording has no frames"),
            Error::TooFewMarkers { usable } => write!(
                f,
                "only {usable} usable markers (3 needed); lower --min-visibility or fill gaps"
            ),
            Error::NoCommonSamples => write!(
                f,
                "no pair of markers is visible together often enough (16 common samples needed); fill gaps or check that the markers were recorded in the same take"
            ),
            Error::NoMotion {
                median_speed,
                p90_range,
            } => write!(
                f,
                "no motion: median marker speed {median_speed:.3} mm/frame and 90 % of marker pairs change distance by less than {p90_range:.1} mm; structure inference needs motion, e.g. a range-of-motion trial"
            ),
            Error::NoSteadyFrame => write!(f, "no frame shows the usable markers"),
        }
    }
}

impl core::error::Error for Error {}
