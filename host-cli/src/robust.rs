//! Drivers that feed arbitrary bytes to every input `fbm` takes from outside: the C3D, TRC and
//! CSV readers, the device's side of the wire protocol, the host's reassembly of a model from
//! the device, and the core's engine. Each returns without a panic, a hang or an unbounded
//! allocation on any input; that is the property the fuzz targets (`fuzz/`, `cargo fuzz` on
//! nightly) and the stable proptest properties (`tests/robust_inputs.rs`) check.

use crate::formats::{c3d as c3d_reader, csv as csv_reader, trc as trc_reader};
use crate::infer::pipeline::Buffers;
use fbm_nostd::engine::Engine;
use fbm_nostd::wire::device::{Device, NoClock};
use fbm_nostd::wire::link::{encode, Decoder};
use fbm_nostd::wire::model::Builder;
use fbm_nostd::wire::{Body, Packet, MAX_ENCODED};
use fbm_nostd::Params;

/// Markers of the engine and device the drivers build.
pub const MARKERS: usize = 8;

/// Frames the engine driver feeds at most (bounds the time per input).
pub const MAX_FRAMES: usize = 4096;

/// The C3D reader on `data`.
pub fn c3d(data: &[u8]) {
    let _ = c3d_reader::parse(data, "fuzz.c3d");
}

/// The TRC reader on `data` (as text, invalid UTF-8 replaced, as the reader's caller does).
pub fn trc(data: &[u8]) {
    let _ = trc_reader::parse(&String::from_utf8_lossy(data), "fuzz.trc");
}

/// The CSV/TSV reader on `data`.
pub fn csv(data: &[u8]) {
    let _ = csv_reader::parse(&String::from_utf8_lossy(data), "fuzz.csv");
}

/// Packets from `data`: after a first byte that is even, the bytes as they arrive on the wire
/// (framing, COBS and CRC checked by the decoder); odd, a sequence of postcard-encoded
/// packets, framed here with a valid CRC so that the session logic behind the CRC is reached.
fn packets(data: &[u8], mut each: impl FnMut(Result<Packet, fbm_nostd::wire::LinkFault>)) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut decoder = Decoder::new();
    let mut feed = |bytes: &[u8], each: &mut dyn FnMut(_)| {
        for &b in bytes {
            if let Some(r) = decoder.push(b) {
                each(r);
            }
        }
    };
    if mode % 2 == 0 {
        feed(rest, &mut each);
        return;
    }
    let mut rest = rest;
    while let Ok((p, tail)) = postcard::take_from_bytes::<Packet>(rest) {
        let mut buf = [0u8; MAX_ENCODED];
        if let Ok(n) = encode(&p, &mut buf) {
            feed(&buf[..n], &mut each);
        }
        if tail.len() == rest.len() {
            break;
        }
        rest = tail;
    }
}

/// The device's session (`MARKERS` markers) receiving the packets of `data`.
pub fn wire_device(data: &[u8]) {
    let mut buffers = Buffers::new(MARKERS);
    let mut device = Device::<MARKERS, _>::new(buffers.storage(), NoClock, 0);
    let mut sent = 0usize;
    let mut send = |_: &Packet| sent += 1;
    device.hello(&mut send);
    packets(data, |r| device.receive(r, &mut send));
}

/// The host's reassembly of a model from the device's packets in `data` (model parts in any
/// order, any values), then the check that it is whole.
pub fn wire_model(data: &[u8]) {
    let mut builder = Box::new(Builder::<64>::new());
    let mut broken = false;
    packets(data, |r| {
        if let Ok(Packet {
            body: Body::Model(part),
            ..
        }) = r
        {
            broken |= builder.push(part).is_err();
        }
    });
    if !broken {
        let _ = builder.finish();
    }
}

/// The core's engine: the first byte picks 2–`MARKERS` markers, then every 13 bytes are one
/// sample (a flag byte, odd = missing, and three little-endian `f32`, any bits).
pub fn engine(data: &[u8]) {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let m = 2 + first as usize % (MARKERS - 1);
    let mut buffers = Buffers::new(m);
    let Ok(mut engine) = Engine::<MARKERS>::new(Params::default(), m, buffers.storage()) else {
        return;
    };
    let f32_at = |c: &[u8], i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
    let mut frame = [None; MARKERS];
    for (k, c) in rest.chunks_exact(13).take(MAX_FRAMES * m).enumerate() {
        frame[k % m] = (c[0] % 2 == 0).then(|| [f32_at(c, 1), f32_at(c, 5), f32_at(c, 9)]);
        if k % m == m - 1 && engine.push_frame(&frame[..m]).is_err() {
            return;
        }
    }
    let _ = engine.finish();
}
