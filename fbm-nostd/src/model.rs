//! The inferred model, in bounded storage: segments, parents, extended sets, order,
//! thresholds, GMM parameters, excluded markers and warnings.

use crate::cluster::NONE;
use crate::parents::MAX_EXTENDED;
use crate::tdcb::Axis;
use crate::threshold::Relationship;

/// Most warnings kept (later ones are counted in `warnings_dropped`).
pub const MAX_WARNINGS: usize = 24;

/// Why a marker takes no part in inference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MarkerStatus {
    /// Clustered.
    Used,
    /// Never present.
    NeverPresent,
    /// Present in fewer than `min_visibility` of the frames.
    LowVisibility {
        /// Frames in which it is present.
        present: u32,
    },
}

/// Which range measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Measure {
    /// R^E, distance constancy.
    Distance,
    /// R^C, gradient coherence.
    Coherence,
}

/// Something a user should know about a result that is still valid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Warning {
    /// A marker was excluded for low visibility.
    LowVisibility {
        /// Marker index.
        marker: u16,
    },
    /// Some segments hold one marker each (which: the segments of size 1).
    SingleMarkerSegments {
        /// How many.
        segments: u16,
    },
    /// The body lies horizontally and no root marker was given.
    HorizontalBody,
    /// The up axis was taken from the data, not the file's convention.
    UpFromData {
        /// Axis used (0 = x, 1 = y, 2 = z).
        axis: u8,
    },
    /// The first two GMM components overlap: the threshold is uncertain.
    GmmOverlap {
        /// Measure concerned.
        measure: Measure,
    },
    /// Markers missing in the steady frame were filled from their nearest frame.
    SteadyFrameFilled {
        /// How many.
        markers: u16,
    },
    /// Some pairs had too few common samples and got range +∞.
    UnknownPairs {
        /// How many.
        pairs: u32,
    },
    /// An extended set was truncated to its capacity.
    ExtendedTruncated {
        /// Segment id.
        segment: u16,
    },
    /// Retired, never emitted: "a segment may hold two" from its merge ratio was right on 11
    /// of the 53 segments it named over the labelled recordings (`docs/EVALUATION.md`), and no
    /// threshold did better. Kept so that the variants after it keep their wire numbers.
    MayHoldTwo {
        /// Segment id.
        segment: u16,
    },
}

/// One body segment (a sibling cluster).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Segment {
    /// Seed marker (first in TDCB order).
    pub seed: u16,
    /// Parent segment id, `None` for the root.
    pub parent: Option<u16>,
    /// Markers of the parent segment that also move with this one (multi-parent set).
    pub extended: heapless::Vec<u16, MAX_EXTENDED>,
    /// Number of markers.
    pub size: u16,
    /// How clearly the segment stands apart, 0–1: 1 − (median of its markers' nearest
    /// within-segment R^E) ÷ (its joining cost to the closest other segment); `None` for a
    /// single marker or a lone segment.
    pub confidence: Option<f32>,
    /// Top average-linkage merge of its markers ÷ the median of their nearest within-segment
    /// R^E ([`crate::spectral::merge_ratio`]); `None` below 3 markers. A measure, not a
    /// verdict: it does not tell a merge from a rigid segment's soft tissue.
    pub merge_ratio: Option<f32>,
}

/// The result of inference for up to `M` markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Model<const M: usize> {
    /// Markers per frame.
    pub markers: usize,
    /// Frames processed.
    pub frames: u32,
    /// Status of each marker.
    pub status: [MarkerStatus; M],
    /// Frames in which each marker is present.
    pub present: [u32; M],
    /// Used markers in TDCB order.
    pub order: heapless::Vec<u16, M>,
    /// Segment id of each marker ([`NONE`] when not used).
    pub segment_of: [u16; M],
    /// Segments in cluster order (id = index; 0 is the top of the body).
    pub segments: heapless::Vec<Segment, M>,
    /// Steady-frame index.
    pub steady_frame: u32,
    /// Main axis, up direction and top marker.
    pub axis: Axis,
    /// Relationship model of R^E.
    pub range_e: Relationship,
    /// Relationship model of R^C.
    pub range_c: Relationship,
    /// Warnings.
    pub warnings: heapless::Vec<Warning, MAX_WARNINGS>,
    /// Warnings that did not fit.
    pub warnings_dropped: u16,
}

impl<const M: usize> Model<M> {
    /// A model of `markers` markers and `frames` frames with nothing inferred yet: every
    /// marker used, no segments, zero relationships (what every stage starts from).
    pub fn blank(markers: usize, frames: u32) -> Self {
        let zero = Relationship {
            gmm: crate::gmm::Gmm {
                weights: [0.0; crate::gmm::COMPONENTS],
                means: [0.0; crate::gmm::COMPONENTS],
                sds: [0.0; crate::gmm::COMPONENTS],
                iterations: 0,
                log_likelihood: 0.0,
            },
            domain: crate::params::Domain::Log,
            o12: 0.0,
            gap: None,
            threshold: 0.0,
            eq9: 0.0,
            floor: 0.0,
            median: 0.0,
        };
        Model {
            markers,
            frames,
            status: [MarkerStatus::Used; M],
            present: [0; M],
            order: heapless::Vec::new(),
            segment_of: [NONE; M],
            segments: heapless::Vec::new(),
            steady_frame: 0,
            axis: Axis {
                pc1: [0.0, 0.0, 1.0],
                up: crate::params::SignedAxis::Z,
                up_from_data: false,
                horizontal: false,
                top: 0,
            },
            range_e: zero,
            range_c: zero,
            warnings: heapless::Vec::new(),
            warnings_dropped: 0,
        }
    }

    /// Markers of segment `s` in TDCB order.
    pub fn members(&self, s: u16) -> impl Iterator<Item = u16> + '_ {
        self.order
            .iter()
            .copied()
            .filter(move |&i| self.segment_of.get(i as usize) == Some(&s))
    }

    /// Segment of marker `i`, if used.
    pub fn segment(&self, i: usize) -> Option<u16> {
        self.segment_of.get(i).copied().filter(|&s| s != NONE)
    }

    /// Whether every index the model holds points inside it: markers below `markers`,
    /// segments below the segment count, each used marker in one segment. A model that came
    /// over a link is checked with this before anything looks labels up by its indices.
    pub fn indices_valid(&self) -> bool {
        let (m, g) = (self.markers, self.segments.len());
        let marker = |i: u16| (i as usize) < m;
        let warning_ok = |w: &Warning| match *w {
            Warning::LowVisibility { marker: i } => marker(i),
            Warning::ExtendedTruncated { segment } | Warning::MayHoldTwo { segment } => {
                (segment as usize) < g
            }
            _ => true,
        };
        m <= M
            && self.order.iter().all(|&i| marker(i))
            && self.segment_of[..m]
                .iter()
                .all(|&s| s == NONE || (s as usize) < g)
            && self.segments.iter().all(|s| {
                marker(s.seed)
                    && s.parent.is_none_or(|p| (p as usize) < g)
                    && s.extended.iter().all(|&i| marker(i))
            })
            && marker(self.axis.top)
            && self.warnings.iter().all(warning_ok)
    }

    /// Adds a warning, counting it if the list is full.
    pub fn warn(&mut self, w: Warning) {
        if self.warnings.push(w).is_err() {
            self.warnings_dropped = self.warnings_dropped.saturating_add(1);
        }
    }
}
