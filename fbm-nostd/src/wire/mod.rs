//! The device/host wire protocol (feature `wire`): one set of message types for both ends.
//!
//! A packet is `Packet { seq, body }` in postcard, followed by its CRC-32 (ISO-HDLC, little
//! endian), COBS-encoded and framed by zero bytes on both sides ([`link`]). Each direction
//! numbers its packets from 0. The host sends `Hello`, `Config`, one `Frame` per frame and
//! `End`; the device answers `Hello`, `Progress` (every [`PROGRESS_EVERY`] packets: the next
//! sequence number it expects, a cumulative acknowledgement), `Nack` when a packet is corrupt
//! or missing (the host goes back to that number: go-back-N, so frames reach the engine once
//! each and in order), and after `End` the model in parts ([`model`]) and `Stats`; the host
//! asks again with `SendModel` if any of it was damaged, and ends with `Close`. Errors end
//! the session with `Error`. The device side is [`device::Device`].

pub mod device;
pub mod link;
pub mod model;

use crate::error::Error;
use crate::params::Params;
use core::fmt;
use serde::{Deserialize, Serialize};

/// Protocol version; both ends must agree.
pub const VERSION: u16 = 2;

/// Most markers a `Frame` carries.
pub const MAX_MARKERS: usize = 64;

/// Largest postcard encoding of a packet, in bytes.
pub const MAX_PACKET: usize = 1024;

/// Largest packet on the wire: CRC, COBS overhead and the two delimiters included.
pub const MAX_ENCODED: usize = MAX_PACKET + 4 + MAX_PACKET.div_ceil(254) + 2;

/// The device acknowledges progress after this many accepted packets.
pub const PROGRESS_EVERY: u16 = 16;

/// One packet: a sequence number (per direction, wrapping) and a message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Packet {
    /// Sequence number.
    pub seq: u16,
    /// Message.
    pub body: Body,
}

/// The messages. (A `Frame` is far larger than the rest; packets live one at a time on the
/// stack, so boxing it would only add an allocation the core cannot make.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)]
pub enum Body {
    /// Host: the protocol it speaks. Device: the same, with its capacities.
    Hello(Hello),
    /// Host: markers per frame and the inference parameters.
    Config {
        /// Markers per frame.
        markers: u16,
        /// Parameters (validated by the device too).
        params: Params,
    },
    /// Host: one frame.
    Frame(Frame),
    /// Host: no more frames; run the later stages and send the model.
    End {
        /// Frames sent.
        frames: u32,
    },
    /// Host: send the model (and the statistics) again.
    SendModel,
    /// Host: the model arrived; the session is over.
    Close,
    /// Device: every packet before `next` was accepted.
    Progress {
        /// Next sequence number expected.
        next: u16,
        /// Frames fed to the engine.
        frames: u32,
    },
    /// Device: a packet was corrupt or missing; send again from `expected`.
    Nack {
        /// Next sequence number expected.
        expected: u16,
        /// What was wrong.
        fault: LinkFault,
    },
    /// Device: one part of the model.
    Model(model::ModelPart),
    /// Device: the session failed.
    Error(Fault),
    /// Device: what the session cost.
    Stats(Stats),
}

/// Protocol version and, from the device, its capacities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// Protocol version ([`VERSION`]).
    pub version: u16,
    /// Most markers the device takes (0 from the host).
    pub max_markers: u16,
    /// Bytes of pair storage the device holds for `max_markers`.
    pub pair_bytes: u32,
}

/// One frame: which markers are present (bit k = marker k) and their positions in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Frame index from 0.
    pub index: u32,
    /// Presence bits.
    pub present: u64,
    /// Positions of the present markers (mm), in marker order.
    pub xyz: heapless::Vec<[f32; 3], MAX_MARKERS>,
}

impl Frame {
    /// The frame of `samples` (a non-finite coordinate counts as missing).
    pub fn from_samples(index: u32, samples: &[Option<[f32; 3]>]) -> Result<Self, Fault> {
        if samples.len() > MAX_MARKERS {
            return Err(Fault::TooManyMarkers {
                markers: samples.len() as u16,
                capacity: MAX_MARKERS as u16,
            });
        }
        let mut f = Frame {
            index,
            present: 0,
            xyz: heapless::Vec::new(),
        };
        for (k, s) in samples.iter().enumerate() {
            if let Some(p) = s.filter(|p| p.iter().all(|c| c.is_finite())) {
                f.present |= 1u64 << k;
                f.xyz.push(p).map_err(|_| Fault::Protocol)?;
            }
        }
        Ok(f)
    }

    /// Writes the frame's samples for `out.len()` markers into `out`.
    pub fn samples(&self, out: &mut [Option<[f32; 3]>]) -> Result<(), Fault> {
        if out.len() > MAX_MARKERS {
            return Err(Fault::TooManyMarkers {
                markers: out.len().min(u16::MAX as usize) as u16,
                capacity: MAX_MARKERS as u16,
            });
        }
        let declared = self.present.count_ones() as usize;
        let beyond = out.len() < 64 && self.present >> out.len() != 0;
        if declared != self.xyz.len() || beyond {
            return Err(Fault::Protocol);
        }
        let mut next = self.xyz.iter();
        for (k, s) in out.iter_mut().enumerate() {
            *s = if self.present & (1u64 << k) != 0 {
                next.next().copied()
            } else {
                None
            };
        }
        Ok(())
    }
}

/// What was wrong with bytes received.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinkFault {
    /// Not valid COBS.
    Cobs,
    /// The CRC did not match.
    Crc,
    /// Valid bytes that are no packet.
    Decode,
    /// Longer than [`MAX_ENCODED`] before a delimiter.
    Overlong,
    /// A sequence number was skipped (a packet was lost).
    Gap,
}

impl fmt::Display for LinkFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LinkFault::Cobs => "bytes that are not valid COBS",
            LinkFault::Crc => "a packet whose CRC does not match",
            LinkFault::Decode => "a packet with a valid CRC that is no message of this protocol",
            LinkFault::Overlong => "a packet longer than the protocol allows",
            LinkFault::Gap => "a skipped sequence number (a lost packet)",
        })
    }
}

/// Why a session failed: the protocol's own faults, and the core's errors carried whole.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Fault {
    /// The other end speaks another protocol version.
    Version {
        /// The device's version.
        device: u16,
    },
    /// More markers than a frame (or the device) holds.
    TooManyMarkers {
        /// Markers asked for.
        markers: u16,
        /// Capacity.
        capacity: u16,
    },
    /// A message out of place, or a frame whose presence bits and positions disagree.
    Protocol,
    /// `End` counted other frames than the device received.
    FrameCount {
        /// Frames the device received.
        received: u32,
        /// Frames the host sent.
        sent: u32,
    },
    /// The host went silent.
    Timeout,
    /// The core failed: the same error a local run reports.
    Core(Error),
}

impl From<Error> for Fault {
    fn from(e: Error) -> Self {
        Fault::Core(e)
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Version { device } => write!(
                f,
                "protocol mismatch: the device speaks version {device}, this end {VERSION}; flash a matching firmware"
            ),
            Fault::TooManyMarkers { markers, capacity } => write!(
                f,
                "{markers} markers, but the device holds at most {capacity}; select fewer with --markers/--exclude"
            ),
            Fault::Protocol => f.write_str(
                "protocol error: a message out of place or a malformed frame; check that host and firmware are of the same version",
            ),
            Fault::FrameCount { received, sent } => write!(
                f,
                "the device received {received} frames, the host sent {sent}"
            ),
            Fault::Timeout => f.write_str("the device timed out waiting for the host"),
            Fault::Core(e) => e.fmt(f),
        }
    }
}

/// What a device session cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Frames fed to the engine.
    pub frames: u32,
    /// Marker pairs.
    pub pairs: u32,
    /// Clock ticks spent in `push_frame` (0 without a clock).
    pub push_ticks: u64,
    /// Clock ticks spent in `finish`.
    pub finish_ticks: u64,
    /// Clock rate in Hz (0 without a clock).
    pub tick_hz: u32,
    /// Bytes of static storage of the device (pair table, ranges, scratch).
    pub static_bytes: u32,
    /// Packets that arrived corrupt.
    pub corrupt: u16,
    /// Packets that arrived twice (ignored).
    pub duplicates: u16,
    /// Negative acknowledgements sent.
    pub nacks: u16,
}

#[cfg(test)]
mod tests;
