//! Typed errors of the core: small, `Copy`, one variant per way inference can fail. With the
//! `serde` feature they serialize, so a device sends the very error a host would have had.

use core::fmt;

/// A parameter that [`crate::Params::validate`] refused, with its valid range as the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Invalid {
    /// Percentile levels outside lower [0.001, 0.1], upper [0.9, 0.999].
    Levels,
    /// A fixed threshold that is negative or not finite.
    Threshold,
    /// s_R or s_G not finite.
    Tuning,
    /// Parent candidates outside 1..=8.
    Candidates,
    /// An EM iteration cap of 0.
    EmIterations,
    /// An EM tolerance that is negative or not finite.
    EmTolerance,
    /// A minimum visibility outside [0, 1].
    MinVisibility,
    /// No TDCB buckets.
    Buckets,
    /// A streaming stride outside 1..=16.
    Stride,
    /// Fewer than 2 common samples asked for a range.
    MinCommon,
    /// A local-scale neighbour outside 1..=8.
    ScaleNeighbour,
    /// A split ratio that is negative or not finite.
    SplitRatio,
    /// A statistic the streaming core does not compute.
    Statistic,
    /// Filter cut-offs that are not 0 < min ≤ max below half the frame rate.
    Cutoff,
    /// A split floor that is negative or not finite.
    SplitFloor,
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Invalid::Levels => "percentile levels: lower in [0.001, 0.1], upper in [0.9, 0.999]",
            Invalid::Threshold => "fixed thresholds (--t-r, --t-c) must be finite and >= 0 mm",
            Invalid::Tuning => "--s-r and --s-g must be finite",
            Invalid::Candidates => "--candidates must be in 1..=8",
            Invalid::EmIterations => "--em-iterations must be > 0",
            Invalid::EmTolerance => "--em-tolerance must be finite and >= 0",
            Invalid::MinVisibility => "--min-visibility must be in [0, 1]",
            Invalid::Buckets => "buckets must be > 0",
            Invalid::Stride => "--stride must be in 1..=16",
            Invalid::MinCommon => "min_common must be >= 2",
            Invalid::ScaleNeighbour => "--scale-neighbour must be in 1..=8",
            Invalid::SplitRatio => "--split-ratio must be finite and >= 0",
            Invalid::SplitFloor => "--split-floor must be finite and >= 0",
            Invalid::Cutoff => {
                "cut-offs must be finite with 0 < --cutoff-min <= --cutoff-max, below half the frame rate"
            }
            Invalid::Statistic => {
                "the distance SD (--method kirk|variance) is computed in exact mode only"
            }
        })
    }
}

/// A caller-owned buffer of the engine or of `infer_from_ranges`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Buffer {
    /// The per-pair streaming state.
    Pairs,
    /// The per-pair ranges.
    Ranges,
    /// The per-pair scratch of the mixture fits.
    Scratch,
}

impl fmt::Display for Buffer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Buffer::Pairs => "pairs",
            Buffer::Ranges => "ranges",
            Buffer::Scratch => "scratch",
        })
    }
}

/// Why inference could not produce a model.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Error {
    /// The recording has more markers than the engine's capacity.
    TooManyMarkers {
        /// Markers in the recording.
        markers: u32,
        /// Compile-time capacity.
        capacity: u32,
    },
    /// A caller-owned buffer is shorter than required.
    BufferTooSmall {
        /// Which buffer.
        what: Buffer,
        /// Required length.
        needed: u32,
        /// Length given.
        got: u32,
    },
    /// A frame had a different number of markers than configured.
    FrameWidth {
        /// Markers expected.
        expected: u32,
        /// Markers given.
        got: u32,
    },
    /// A parameter is out of its valid range.
    InvalidParameter(Invalid),
    /// No frame was pushed.
    NoFrames,
    /// Fewer than 3 markers are usable (present often enough).
    TooFewMarkers {
        /// Usable markers.
        usable: u32,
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

/// A count as the error's `u32` (saturating: counts that large are errors anyway).
pub fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::TooManyMarkers { markers, capacity } => write!(
                f,
                "{markers} markers exceed this build's capacity of {capacity}; select fewer markers (--markers, --exclude)"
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
