//! The device's side of a session, independent of how bytes move: packets in (or what was
//! wrong with them), packets out through a callback. The firmware drives it from its UART;
//! a host test drives it in memory.

use super::model::parts;
use super::{Body, Fault, Hello, LinkFault, Packet, Stats, PROGRESS_EVERY, VERSION};
use crate::engine::{Engine, Storage};
use crate::model::Model;

/// A clock for the statistics.
pub trait Clock {
    /// Ticks now.
    fn now(&self) -> u64;
    /// Ticks from `start` to now.
    fn since(&self, start: u64) -> u64;
    /// Ticks per second (0 when unknown).
    fn hz(&self) -> u32;
}

/// No clock: every duration is 0.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoClock;

impl Clock for NoClock {
    fn now(&self) -> u64 {
        0
    }
    fn since(&self, _: u64) -> u64 {
        0
    }
    fn hz(&self) -> u32 {
        0
    }
}

/// Where the session is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Waiting for `Config`.
    Waiting,
    /// Taking frames.
    Streaming,
    /// The model was sent; `SendModel` sends it again.
    Finished,
    /// The host closed the session after receiving the model.
    Closed,
    /// An error was sent; the session is over.
    Failed,
}

/// `a` comes after `b` in wrapping sequence order.
fn after(a: u16, b: u16) -> bool {
    (a.wrapping_sub(b) as i16) > 0
}

/// A device session for up to `M` markers over caller-owned storage.
pub struct Device<'a, const M: usize, C: Clock> {
    storage: Option<Storage<'a>>,
    engine: Option<Engine<'a, M>>,
    model: Option<Model<M>>,
    clock: C,
    phase: Phase,
    expected: u16,
    nacked: Option<u16>,
    told_duplicate: bool,
    accepted: u16,
    out_seq: u16,
    stats: Stats,
    markers: usize,
    frame: [Option<[f32; 3]>; M],
}

impl<'a, const M: usize, C: Clock> Device<'a, M, C> {
    /// A session over `storage` (sized for `M` markers), timed by `clock`; `static_bytes` is
    /// reported in the statistics.
    pub fn new(storage: Storage<'a>, clock: C, static_bytes: u32) -> Self {
        Self {
            storage: Some(storage),
            engine: None,
            model: None,
            clock,
            phase: Phase::Waiting,
            expected: 0,
            nacked: None,
            told_duplicate: false,
            accepted: 0,
            out_seq: 0,
            stats: Stats {
                static_bytes,
                ..Stats::default()
            },
            markers: 0,
            frame: [None; M],
        }
    }

    /// Where the session is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The statistics so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The device's `Hello`: its version and capacities (sent at start and on request).
    pub fn hello(&mut self, send: &mut impl FnMut(&Packet)) {
        let pair_bytes = Storage::bytes(M);
        self.send(
            send,
            Body::Hello(Hello {
                version: VERSION,
                max_markers: M as u16,
                pair_bytes: pair_bytes.min(u32::MAX as usize) as u32,
            }),
        );
    }

    /// Reports a fault of the device itself (a timeout, say) and ends the session.
    pub fn fail(&mut self, fault: Fault, send: &mut impl FnMut(&Packet)) {
        self.phase = Phase::Failed;
        self.send(send, Body::Error(fault));
    }

    fn send(&mut self, send: &mut impl FnMut(&Packet), body: Body) {
        let p = Packet {
            seq: self.out_seq,
            body,
        };
        self.out_seq = self.out_seq.wrapping_add(1);
        send(&p);
    }

    fn nack(&mut self, fault: LinkFault, send: &mut impl FnMut(&Packet)) {
        self.stats.nacks = self.stats.nacks.saturating_add(1);
        self.nacked = Some(self.expected);
        let expected = self.expected;
        self.send(send, Body::Nack { expected, fault });
    }

    /// Takes what the link delivered: a packet, or what was wrong with one.
    pub fn receive(&mut self, input: Result<Packet, LinkFault>, send: &mut impl FnMut(&Packet)) {
        if self.phase == Phase::Failed {
            return;
        }
        let packet = match input {
            Ok(p) => p,
            Err(fault) => {
                self.stats.corrupt = self.stats.corrupt.saturating_add(1);
                return self.nack(fault, send);
            }
        };
        if packet.seq != self.expected {
            if after(packet.seq, self.expected) {
                // A packet was lost: ask once for it; what follows it is dropped until it comes.
                if self.nacked != Some(self.expected) {
                    self.nack(LinkFault::Gap, send);
                }
            } else {
                // A packet again (the host went back after a silence): say once where we are.
                self.stats.duplicates = self.stats.duplicates.saturating_add(1);
                if !self.told_duplicate && self.phase != Phase::Finished {
                    self.told_duplicate = true;
                    self.progress(send);
                }
            }
            return;
        }
        self.expected = self.expected.wrapping_add(1);
        self.nacked = None;
        self.told_duplicate = false;
        self.accepted = self.accepted.wrapping_add(1);
        let more = self.handle(packet.body, send);
        if more && self.accepted.is_multiple_of(PROGRESS_EVERY) {
            self.progress(send);
        }
    }

    fn progress(&mut self, send: &mut impl FnMut(&Packet)) {
        let (next, frames) = (self.expected, self.stats.frames);
        self.send(send, Body::Progress { next, frames });
    }

    /// Acts on an accepted message; false when the session ended.
    fn handle(&mut self, body: Body, send: &mut impl FnMut(&Packet)) -> bool {
        let outcome = match (self.phase, body) {
            (_, Body::Hello(h)) if h.version != VERSION => Err(Fault::Version { device: VERSION }),
            (Phase::Waiting, Body::Hello(_)) => {
                self.hello(send);
                Ok(())
            }
            (Phase::Waiting, Body::Config { markers, params }) => self.configure(markers, params),
            (Phase::Streaming, Body::Frame(f)) => self.push(&f),
            (Phase::Streaming, Body::End { frames }) => self.end(frames, send),
            (Phase::Finished, Body::SendModel) => {
                self.send_model(send);
                Ok(())
            }
            (Phase::Finished, Body::Close) => {
                self.phase = Phase::Closed;
                Ok(())
            }
            _ => Err(Fault::Protocol),
        };
        match outcome {
            Ok(()) => self.phase == Phase::Waiting || self.phase == Phase::Streaming,
            Err(f) => {
                self.fail(f, send);
                false
            }
        }
    }

    fn configure(&mut self, markers: u16, params: crate::params::Params) -> Result<(), Fault> {
        let m = markers as usize;
        if m > M {
            return Err(Fault::TooManyMarkers {
                markers,
                capacity: M as u16,
            });
        }
        let storage = self.storage.take().ok_or(Fault::Protocol)?;
        self.engine = Some(Engine::new(params, m, storage)?);
        self.markers = m;
        self.stats.pairs = crate::pairs(m) as u32;
        self.phase = Phase::Streaming;
        Ok(())
    }

    fn push(&mut self, f: &super::Frame) -> Result<(), Fault> {
        let engine = self.engine.as_mut().ok_or(Fault::Protocol)?;
        if f.index != self.stats.frames {
            return Err(Fault::Protocol);
        }
        let frame = self.frame.get_mut(..self.markers).ok_or(Fault::Protocol)?;
        f.samples(frame)?;
        let t = self.clock.now();
        engine.push_frame(frame)?;
        self.stats.push_ticks += self.clock.since(t);
        self.stats.frames += 1;
        Ok(())
    }

    fn end(&mut self, frames: u32, send: &mut impl FnMut(&Packet)) -> Result<(), Fault> {
        if frames != self.stats.frames {
            return Err(Fault::FrameCount {
                received: self.stats.frames,
                sent: frames,
            });
        }
        self.progress(send);
        let engine = self.engine.take().ok_or(Fault::Protocol)?;
        let t = self.clock.now();
        let model = engine.finish()?;
        self.stats.finish_ticks = self.clock.since(t);
        self.stats.tick_hz = self.clock.hz();
        self.model = Some(model);
        self.phase = Phase::Finished;
        self.send_model(send);
        Ok(())
    }

    fn send_model(&mut self, send: &mut impl FnMut(&Packet)) {
        if let Some(model) = self.model.take() {
            parts(&model, |part| self.send(send, Body::Model(part)));
            self.model = Some(model);
        }
        let stats = self.stats;
        self.send(send, Body::Stats(stats));
    }
}
