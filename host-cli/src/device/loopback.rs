//! A device in this process: the core's device session behind a [`Link`], for tests and
//! for checking the protocol without hardware.

use super::session::Link;
use fbm_nostd::engine::Storage;
use fbm_nostd::ranges::{PairRanges, PairState};
use fbm_nostd::wire::device::{Device, NoClock};
use fbm_nostd::wire::link::{encode, Decoder};
use fbm_nostd::wire::{Packet, MAX_ENCODED};
use std::collections::VecDeque;
use std::time::Duration;

/// Markers the in-process device holds (as the firmware).
pub const MARKERS: usize = 64;

/// The device, its decoder and the bytes it has sent.
pub struct Loopback {
    device: Device<'static, MARKERS, NoClock>,
    decoder: Decoder,
    out: VecDeque<u8>,
}

impl Default for Loopback {
    fn default() -> Self {
        Self::new()
    }
}

impl Loopback {
    /// A fresh device (its storage lives as long as the process: tests only).
    pub fn new() -> Self {
        let n = fbm_nostd::pairs(MARKERS);
        let storage = Storage {
            pairs: Vec::leak(vec![PairState::EMPTY; n]),
            ranges: Vec::leak(vec![PairRanges::UNKNOWN; n]),
        };
        let mut l = Self {
            device: Device::new(storage, NoClock, 0),
            decoder: Decoder::new(),
            out: VecDeque::new(),
        };
        let out = &mut l.out;
        l.device.hello(&mut |p: &Packet| push(out, p));
        l
    }
}

fn push(out: &mut VecDeque<u8>, p: &Packet) {
    let mut buf = [0u8; MAX_ENCODED];
    if let Ok(n) = encode(p, &mut buf) {
        out.extend(&buf[..n]);
    }
}

impl Link for Loopback {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        for &b in bytes {
            if let Some(r) = self.decoder.push(b) {
                let out = &mut self.out;
                self.device.receive(r, &mut |p: &Packet| push(out, p));
            }
        }
        Ok(())
    }

    fn recv(&mut self, buf: &mut [u8], _: Duration) -> std::io::Result<usize> {
        let n = buf.len().min(self.out.len());
        for (b, x) in buf.iter_mut().zip(self.out.drain(..n)) {
            *b = x;
        }
        Ok(n)
    }
}
