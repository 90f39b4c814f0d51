//! The host's side of a device session (`fbm stream`): the recording goes out frame by
//! frame in the core's wire protocol, the model comes back, and the result is the same model
//! `fbm replay` computes, or an error that says what went wrong. The byte transport is a
//! [`Link`]: a QEMU socket, a serial port, or an in-process device for tests.

use crate::error::{Context, Result};
use crate::infer::pipeline::HOST_CAPACITY;
use crate::progress::Progress;
use crate::recording::Recording;
use crate::{bail, err};
use fbm_nostd::params::Params;
use fbm_nostd::wire::link::{encode, Decoder};
use fbm_nostd::wire::model::Builder;
use fbm_nostd::wire::{Body, Fault, Frame, Hello, Packet, Stats, MAX_ENCODED, VERSION};
use fbm_nostd::Model;
use std::time::{Duration, Instant};

/// Packets in flight beyond the last acknowledged one.
const WINDOW: u32 = 32;
/// Silent waits (each `timeout` long) before the session is given up.
const RETRIES: u32 = 4;
/// Times the model is asked for again after damage.
const MODEL_TRIES: u32 = 4;

/// A byte transport to a device.
pub trait Link {
    /// Sends all of `bytes`.
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()>;
    /// Receives what is there within `wait` into `buf`; 0 when nothing came.
    fn recv(&mut self, buf: &mut [u8], wait: Duration) -> std::io::Result<usize>;
}

/// Any blocking reader/writer whose reads time out (a socket or a serial port).
pub struct IoLink<T>(pub T);

impl<T: std::io::Read + std::io::Write> Link for IoLink<T> {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.0.write_all(bytes)?;
        self.0.flush()
    }

    fn recv(&mut self, buf: &mut [u8], _wait: Duration) -> std::io::Result<usize> {
        match self.0.read(buf) {
            Ok(0) => Err(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                "the device closed the link",
            )),
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }
}

/// What a session produced.
#[derive(Debug)]
pub struct Session {
    /// The device's model.
    pub model: Box<Model<HOST_CAPACITY>>,
    /// The device's `Hello`.
    pub hello: Hello,
    /// The device's statistics.
    pub stats: Stats,
    /// Packets the host sent again (after a Nack or a silence).
    pub resent: u32,
    /// Damaged packets from the device.
    pub damaged: u32,
}

/// The host's packet number `i` of a session of `n` frames (0 Hello, 1 Config, frames, End).
fn packet(i: u32, rec: &Recording, params: &Params) -> Result<Packet> {
    let n = rec.frames() as u32;
    let body = match i {
        0 => Body::Hello(Hello {
            version: VERSION,
            max_markers: 0,
            pair_bytes: 0,
        }),
        1 => Body::Config {
            markers: rec.markers() as u16,
            params: *params,
        },
        i if i < n + 2 => {
            let f = i - 2;
            Body::Frame(Frame::from_samples(f, rec.frame(f as usize)).map_err(fault_error)?)
        }
        _ => Body::End { frames: n },
    };
    Ok(Packet {
        seq: i as u16,
        body,
    })
}

/// A device's fault as an error: the same message as the same error of a local run.
pub fn fault_error(f: Fault) -> crate::error::Error {
    crate::err!(Device, "{f}")
}

/// The state of one session on the host.
struct Host<'a, L: Link> {
    link: &'a mut L,
    decoder: Decoder,
    buf: [u8; MAX_ENCODED],
    inbox: std::collections::VecDeque<Result<Packet, fbm_nostd::wire::LinkFault>>,
    in_seq: Option<u16>,
    /// Damage or a gap since the flag was last cleared.
    broken: bool,
    wait: Duration,
    resent: u32,
    damaged: u32,
}

/// What arrived from the device: a packet, or `None` for a damaged one.
type Arrival = Option<Packet>;

impl<L: Link> Host<'_, L> {
    fn send(&mut self, p: &Packet) -> Result<()> {
        let mut out = [0u8; MAX_ENCODED];
        let n =
            encode(p, &mut out).map_err(|e| crate::err!(Device, "cannot encode a packet: {e}"))?;
        self.link
            .send(&out[..n])
            .context("cannot write to the device")
    }

    /// The next arrival within the wait, or `Ok(None)` after a silence.
    fn next(&mut self) -> Result<Option<Arrival>> {
        let deadline = Instant::now() + self.wait;
        loop {
            if let Some(r) = self.inbox.pop_front() {
                return Ok(Some(self.check(r)));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            let n = self
                .link
                .recv(&mut self.buf, left.min(Duration::from_millis(50)))
                .context("cannot read from the device")?;
            for i in 0..n {
                if let Some(r) = self.decoder.push(self.buf[i]) {
                    self.inbox.push_back(r);
                }
            }
        }
    }

    /// A packet (`None` if damaged); damage and sequence gaps set `broken`.
    fn check(&mut self, r: Result<Packet, fbm_nostd::wire::LinkFault>) -> Arrival {
        let Ok(p) = r else {
            self.damaged += 1;
            self.broken = true;
            self.in_seq = None;
            return None;
        };
        if self.in_seq.is_some_and(|s| s.wrapping_add(1) != p.seq) {
            self.damaged += 1;
            self.broken = true;
        }
        self.in_seq = Some(p.seq);
        Some(p)
    }
}

/// Runs a session: sends the recording, returns the device's model.
pub fn run(
    link: &mut impl Link,
    rec: &Recording,
    params: &Params,
    wait: Duration,
    bar: &dyn Progress,
) -> Result<Session> {
    let mut h = Host {
        link,
        decoder: Decoder::new(),
        buf: [0; MAX_ENCODED],
        inbox: Default::default(),
        in_seq: None,
        broken: false,
        wait,
        resent: 0,
        damaged: 0,
    };
    let total = rec.frames() as u32 + 3;
    bar.start(rec.frames() as u64);
    let (mut acked, mut next, mut silences) = (0u32, 0u32, 0);
    let mut hello = None;
    let mut early = Vec::new();
    let give_up = 4 * total + 256;
    while acked < total {
        if h.resent > give_up {
            bail!(Device,
                "the link is too damaged: {} packets sent again for {total}; check the cable, the baud rate and the port",
                h.resent
            );
        }
        while next < total && next < acked + WINDOW {
            h.send(&packet(next, rec, params)?)?;
            next += 1;
        }
        let Some(arrival) = h.next()? else {
            silences += 1;
            if silences > RETRIES {
                bail!(
                    Device,
                    "timeout: the device sent nothing for {:.0} s",
                    wait.as_secs_f32()
                );
            }
            h.resent += next - acked;
            next = acked;
            continue;
        };
        silences = 0;
        let Some(p) = arrival else { continue };
        let index = |s: u16| acked + s.wrapping_sub(acked as u16) as u32;
        match p.body {
            Body::Hello(d) if d.version != VERSION => {
                return Err(fault_error(Fault::Version { device: d.version }))
            }
            Body::Hello(d) => {
                if rec.markers() > d.max_markers as usize {
                    return Err(fault_error(Fault::TooManyMarkers {
                        markers: rec.markers() as u16,
                        capacity: d.max_markers,
                    }));
                }
                hello = Some(d);
            }
            Body::Progress { next: n, frames } => {
                acked = acked.max(index(n));
                bar.reach(frames as u64);
            }
            Body::Nack { expected, .. } => {
                let e = index(expected);
                h.resent += next.saturating_sub(e);
                acked = acked.max(e);
                next = e;
            }
            Body::Error(f) => return Err(fault_error(f)),
            Body::Model(_) | Body::Stats(_) => early.push(p),
            _ => bail!(Device, "protocol mismatch: the device sent a host message"),
        }
    }
    bar.finish();
    let hello =
        hello.ok_or_else(|| err!(Device, "protocol mismatch: the device never said Hello"))?;
    let (model, stats) = receive_model(&mut h, early, total)?;
    check_model(&model, rec.markers())?;
    Ok(Session {
        model,
        hello,
        stats,
        resent: h.resent,
        damaged: h.damaged,
    })
}

/// A device's model must fit the recording sent: as many markers, every index inside.
fn check_model(model: &Model<HOST_CAPACITY>, markers: usize) -> Result<()> {
    if model.markers != markers {
        bail!(Device,
            "the device sent a model of {} markers for a recording of {markers}; check that the firmware matches this fbm",
            model.markers
        );
    }
    if !model.indices_valid() {
        bail!(Device, "the device sent a model with marker or segment indices out of range; check that the firmware matches this fbm");
    }
    Ok(())
}

/// Collects the model parts and the statistics, asking again after any damage.
fn receive_model<L: Link>(
    h: &mut Host<'_, L>,
    early: Vec<Packet>,
    mut seq: u32,
) -> Result<(Box<Model<HOST_CAPACITY>>, Stats)> {
    let mut pending: std::collections::VecDeque<Packet> = early.into();
    for _ in 0..MODEL_TRIES {
        let mut builder = Box::new(Builder::<HOST_CAPACITY>::new());
        let mut fits = true;
        loop {
            let arrival = match pending.pop_front() {
                Some(p) => Some(p),
                None => match h.next()? {
                    Some(a) => a,
                    None => break,
                },
            };
            match arrival.map(|p| p.body) {
                Some(Body::Model(part)) => fits &= builder.push(part).is_ok(),
                Some(Body::Stats(stats)) if fits && !h.broken => {
                    let model = builder.finish().map_err(|e| {
                        crate::err!(Device, "protocol mismatch: the model did not assemble: {e}")
                    })?;
                    let close = Packet {
                        seq: seq as u16,
                        body: Body::Close,
                    };
                    h.send(&close)?;
                    return Ok((Box::new(model), stats));
                }
                Some(Body::Stats(_)) => break,
                Some(Body::Error(f)) => return Err(fault_error(f)),
                _ => {}
            }
        }
        h.broken = false;
        h.send(&Packet {
            seq: seq as u16,
            body: Body::SendModel,
        })?;
        h.resent += 1;
        seq += 1;
    }
    bail!(
        Device,
        "the model arrived damaged {MODEL_TRIES} times; check the link"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::infer::settings::Settings;
    use crate::study::synth::{generate, RigKind, SynthOptions};

    /// A way to make a model lie.
    type Lie = fn(&mut Model<HOST_CAPACITY>, u16);

    /// A device that lies (wrong marker count, an index past the markers or the segments) is
    /// refused with an error before any label is looked up; the truthful model passes.
    #[test]
    fn a_lying_device_model_is_an_error_not_a_panic() {
        let (rec, _) = generate(&SynthOptions {
            rig: RigKind::Arm,
            frames: 600,
            ..SynthOptions::default()
        });
        let p = Settings::default().params(&rec).unwrap();
        let good = crate::infer::pipeline::replay(&rec, &p).unwrap().model;
        assert!(check_model(&good, rec.markers()).is_ok());
        let m = rec.markers() as u16;
        let lies: [(&str, Lie); 5] = [
            ("count", |x, _| x.markers += 1),
            ("order", |x, m| x.order[0] = m),
            ("segment", |x, _| x.segment_of[0] = x.segments.len() as u16),
            ("parent", |x, _| x.segments[1].parent = Some(999)),
            ("top", |x, m| x.axis.top = m + 5),
        ];
        for (what, lie) in lies {
            let mut bad = good.clone();
            lie(&mut bad, m);
            let e = check_model(&bad, rec.markers()).unwrap_err().to_string();
            assert!(e.contains("the device sent a model"), "{what}: {e}");
        }
    }
}
