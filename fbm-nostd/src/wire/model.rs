//! A [`Model`] as a sequence of small parts, and its reassembly at the other end: the same
//! model, field for field, whatever the two ends' capacities (`M`) are.

use crate::model::{MarkerStatus, Model, Segment, Warning};
use crate::tdcb::Axis;
use crate::threshold::Relationship;
use serde::{Deserialize, Serialize};

/// Marker indices per `Order` part.
pub const ORDER_CHUNK: usize = 16;

/// What comes first: sizes, and how many parts follow it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Head {
    /// Markers per frame.
    pub markers: u16,
    /// Frames processed.
    pub frames: u32,
    /// Steady frame.
    pub steady_frame: u32,
    /// Main axis.
    pub axis: Axis,
    /// Segments.
    pub segments: u16,
    /// Used markers (length of the TDCB order).
    pub order: u16,
    /// Warnings kept.
    pub warnings: u16,
    /// Warnings that did not fit.
    pub warnings_dropped: u16,
    /// Parts after this one.
    pub parts: u16,
}

/// One part of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ModelPart {
    /// Sizes and the axis.
    Head(Head),
    /// The relationship model of R^E (`coherence` false) or R^C.
    Relationship {
        /// Which measure.
        coherence: bool,
        /// Its mixture and thresholds.
        value: Relationship,
    },
    /// One marker's status, presence and segment.
    Marker {
        /// Marker index.
        index: u16,
        /// Status.
        status: MarkerStatus,
        /// Frames present.
        present: u32,
        /// Segment id (`cluster::NONE` when not used).
        segment: u16,
    },
    /// A run of the TDCB order.
    Order {
        /// Position of the first.
        start: u16,
        /// Marker indices.
        markers: heapless::Vec<u16, ORDER_CHUNK>,
    },
    /// One segment.
    Segment {
        /// Segment id.
        id: u16,
        /// The segment.
        segment: Segment,
    },
    /// One warning.
    Warning(Warning),
}

/// Number of parts after the head.
fn parts_after_head<const M: usize>(m: &Model<M>) -> usize {
    2 + m.markers + m.order.len().div_ceil(ORDER_CHUNK) + m.segments.len() + m.warnings.len()
}

/// The parts of `model`, head first; `emit` takes each in turn.
pub fn parts<const M: usize>(model: &Model<M>, mut emit: impl FnMut(ModelPart)) {
    let small = |n: usize| n.min(u16::MAX as usize) as u16;
    emit(ModelPart::Head(Head {
        markers: small(model.markers),
        frames: model.frames,
        steady_frame: model.steady_frame,
        axis: model.axis,
        segments: small(model.segments.len()),
        order: small(model.order.len()),
        warnings: small(model.warnings.len()),
        warnings_dropped: model.warnings_dropped,
        parts: small(parts_after_head(model)),
    }));
    for (coherence, value) in [(false, model.range_e), (true, model.range_c)] {
        emit(ModelPart::Relationship { coherence, value });
    }
    let markers = model
        .status
        .iter()
        .zip(&model.present)
        .zip(&model.segment_of);
    for (index, ((&status, &present), &segment)) in markers.take(model.markers).enumerate() {
        emit(ModelPart::Marker {
            index: small(index),
            status,
            present,
            segment,
        });
    }
    for (c, run) in model.order.chunks(ORDER_CHUNK).enumerate() {
        let mut markers = heapless::Vec::new();
        for &i in run {
            // A run has at most ORDER_CHUNK entries: never fails.
            let _ = markers.push(i);
        }
        emit(ModelPart::Order {
            start: small(c * ORDER_CHUNK),
            markers,
        });
    }
    for (id, s) in model.segments.iter().enumerate() {
        emit(ModelPart::Segment {
            id: small(id),
            segment: s.clone(),
        });
    }
    for &w in &model.warnings {
        emit(ModelPart::Warning(w));
    }
}

/// Why parts do not make a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AssemblyError {
    /// A part came before the head, or a second head came.
    NoHead,
    /// The model needs more room than this end's capacity.
    TooLarge,
    /// A part is out of order or out of range.
    OutOfOrder,
    /// Fewer parts than the head announced.
    Incomplete,
}

impl core::fmt::Display for AssemblyError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            AssemblyError::NoHead => {
                "a model part came before the model's head, or a second head came"
            }
            AssemblyError::TooLarge => "the model needs more room than this end holds",
            AssemblyError::OutOfOrder => "a model part is out of order or out of range",
            AssemblyError::Incomplete => "fewer model parts came than the head announced",
        })
    }
}

/// Reassembles a model from its parts, in the order [`parts`] sends them.
#[derive(Debug)]
pub struct Builder<const M: usize> {
    model: Model<M>,
    head: Option<Head>,
    received: usize,
}

impl<const M: usize> Default for Builder<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const M: usize> Builder<M> {
    /// An empty builder.
    pub fn new() -> Self {
        Self {
            model: Model::blank(0, 0),
            head: None,
            received: 0,
        }
    }

    /// Takes the next part.
    pub fn push(&mut self, part: ModelPart) -> Result<(), AssemblyError> {
        let Some(head) = self.head else {
            return self.start(part);
        };
        if self.received >= head.parts as usize {
            return Err(AssemblyError::OutOfOrder);
        }
        self.received += 1;
        let m = &mut self.model;
        match part {
            ModelPart::Head(_) => return Err(AssemblyError::NoHead),
            ModelPart::Relationship { coherence, value } => match coherence {
                false => m.range_e = value,
                true => m.range_c = value,
            },
            ModelPart::Marker {
                index,
                status,
                present,
                segment,
            } => {
                let i = index as usize;
                if i >= m.markers {
                    return Err(AssemblyError::OutOfOrder);
                }
                *m.status.get_mut(i).ok_or(AssemblyError::TooLarge)? = status;
                *m.present.get_mut(i).ok_or(AssemblyError::TooLarge)? = present;
                *m.segment_of.get_mut(i).ok_or(AssemblyError::TooLarge)? = segment;
            }
            ModelPart::Order { start, markers } => {
                if start as usize != m.order.len() {
                    return Err(AssemblyError::OutOfOrder);
                }
                m.order
                    .extend_from_slice(&markers)
                    .map_err(|_| AssemblyError::TooLarge)?;
            }
            ModelPart::Segment { id, segment } => {
                if id as usize != m.segments.len() {
                    return Err(AssemblyError::OutOfOrder);
                }
                m.segments
                    .push(segment)
                    .map_err(|_| AssemblyError::TooLarge)?;
            }
            ModelPart::Warning(w) => m.warnings.push(w).map_err(|_| AssemblyError::TooLarge)?,
        }
        Ok(())
    }

    fn start(&mut self, part: ModelPart) -> Result<(), AssemblyError> {
        let ModelPart::Head(h) = part else {
            return Err(AssemblyError::NoHead);
        };
        if h.markers as usize > M {
            return Err(AssemblyError::TooLarge);
        }
        self.model = Model {
            steady_frame: h.steady_frame,
            axis: h.axis,
            warnings_dropped: h.warnings_dropped,
            ..Model::blank(h.markers as usize, h.frames)
        };
        self.head = Some(h);
        self.received = 0;
        Ok(())
    }

    /// The model, once every announced part has arrived and the sizes agree.
    pub fn finish(self) -> Result<Model<M>, AssemblyError> {
        let h = self.head.ok_or(AssemblyError::NoHead)?;
        let m = self.model;
        let complete = self.received == h.parts as usize
            && m.segments.len() == h.segments as usize
            && m.order.len() == h.order as usize
            && m.warnings.len() == h.warnings as usize;
        if complete {
            Ok(m)
        } else {
            Err(AssemblyError::Incomplete)
        }
    }
}
