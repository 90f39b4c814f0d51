extern crate std;

use super::device::{Device, NoClock, Phase};
use super::link::{encode, Decoder};
use super::model::{parts, Builder};
use super::*;
use crate::engine::Storage;
use crate::ranges::{PairRanges, PairState};
use std::vec::Vec;

/// A three-link chain swinging in a plane, with a marker missing now and then: enough
/// motion for a model with three segments.
fn chain_frames(n: usize) -> Vec<Vec<Option<[f32; 3]>>> {
    (0..n)
        .map(|t| {
            let t = t as f32 * 0.02;
            let (a, b) = (0.8 * libm::sinf(t), 0.7 * libm::sinf(1.7 * t + 0.4));
            let mut f = Vec::new();
            let (x0, y0) = (10.0 * libm::sinf(0.3 * t), 1000.0);
            for k in 0..4 {
                f.push(Some([
                    x0 + 40.0 * k as f32,
                    y0 + 30.0 * (k % 2) as f32,
                    5.0 * k as f32,
                ]));
            }
            let (x1, y1) = (x0 + 300.0 * libm::sinf(a), y0 - 300.0 * libm::cosf(a));
            for k in 1..=3 {
                let r = 90.0 * k as f32;
                f.push(Some([
                    x0 + r * libm::sinf(a) + 15.0,
                    y0 - r * libm::cosf(a),
                    20.0 * k as f32,
                ]));
            }
            for k in 1..=3 {
                let r = 80.0 * k as f32;
                f.push(Some([
                    x1 + r * libm::sinf(a + b),
                    y1 - r * libm::cosf(a + b) - 12.0,
                    -15.0 * k as f32,
                ]));
            }
            if (t * 50.0) as usize % 37 == 5 {
                f[5] = None;
            }
            f
        })
        .collect()
}

const M: usize = 16;

struct Tables {
    pairs: Vec<PairState>,
    ranges: Vec<PairRanges>,
}

impl Tables {
    fn new() -> Self {
        let n = crate::pairs(M);
        Self {
            pairs: std::vec![PairState::EMPTY; n],
            ranges: std::vec![PairRanges::UNKNOWN; n],
        }
    }
    fn storage(&mut self) -> Storage<'_> {
        Storage {
            pairs: &mut self.pairs,
            ranges: &mut self.ranges,
        }
    }
}

fn engine_model(frames: &[Vec<Option<[f32; 3]>>]) -> crate::Model<M> {
    let mut t = Tables::new();
    let mut e =
        crate::Engine::<M>::new(crate::Params::default(), frames[0].len(), t.storage()).unwrap();
    for f in frames {
        e.push_frame(f).unwrap();
    }
    e.finish().unwrap()
}

fn wire_bytes(p: &Packet) -> Vec<u8> {
    let mut out = [0u8; MAX_ENCODED];
    let n = encode(p, &mut out).unwrap();
    out[..n].to_vec()
}

fn decode_all(bytes: &[u8]) -> Vec<Result<Packet, LinkFault>> {
    let mut d = Decoder::new();
    bytes.iter().filter_map(|&b| d.push(b)).collect()
}

#[test]
fn every_message_survives_the_link() {
    let frames = chain_frames(3);
    let frame = Frame::from_samples(7, &frames[0]).unwrap();
    let bodies = [
        Body::Hello(Hello {
            version: VERSION,
            max_markers: 64,
            pair_bytes: 225_792,
        }),
        Body::Config {
            markers: 10,
            params: crate::Params::default().paper(),
        },
        Body::Frame(frame),
        Body::End { frames: 3 },
        Body::SendModel,
        Body::Progress {
            next: 17,
            frames: 15,
        },
        Body::Nack {
            expected: 3,
            fault: LinkFault::Crc,
        },
        Body::Error(Fault::Core(crate::Error::NoMotion {
            median_speed: 0.25,
            p90_range: 3.5,
        })),
        Body::Error(Fault::Core(crate::Error::InvalidParameter(
            crate::error::Invalid::Stride,
        ))),
        Body::Stats(Stats {
            frames: 3,
            pairs: 45,
            push_ticks: 1 << 40,
            ..Stats::default()
        }),
    ];
    for (i, body) in bodies.into_iter().enumerate() {
        let p = Packet {
            seq: 65_530u16.wrapping_add(i as u16),
            body,
        };
        let b = wire_bytes(&p);
        assert_eq!(b[0], 0);
        assert_eq!(*b.last().unwrap(), 0);
        assert!(
            !b[1..b.len() - 1].contains(&0),
            "COBS leaves no zero inside"
        );
        assert_eq!(decode_all(&b), [Ok(p)]);
    }
}

#[test]
fn a_full_frame_of_64_markers_fits() {
    let f: Vec<Option<[f32; 3]>> = (0..64).map(|k| Some([k as f32, -1e30, f32::MAX])).collect();
    let p = Packet {
        seq: 1,
        body: Body::Frame(Frame::from_samples(u32::MAX, &f).unwrap()),
    };
    assert!(wire_bytes(&p).len() <= MAX_ENCODED);
    let too_many = std::vec![None; 65];
    assert!(Frame::from_samples(0, &too_many).is_err());
}

#[test]
fn frames_round_trip_with_missing_markers_and_reject_inconsistent_bits() {
    let mut s: Vec<Option<[f32; 3]>> = chain_frames(1).remove(0);
    s[2] = None;
    s[9] = Some([f32::NAN, 0.0, 0.0]);
    let f = Frame::from_samples(0, &s).unwrap();
    let mut back = std::vec![Some([9.0; 3]); s.len()];
    f.samples(&mut back).unwrap();
    s[9] = None;
    assert_eq!(back, s);
    let mut bad = f.clone();
    bad.present |= 1 << 2;
    assert_eq!(bad.samples(&mut back), Err(Fault::Protocol));
    let mut narrow = std::vec![None; 4];
    assert_eq!(f.samples(&mut narrow), Err(Fault::Protocol));
}

#[test]
fn damaged_bytes_are_reported_and_the_next_packet_still_decodes() {
    let a = wire_bytes(&Packet {
        seq: 1,
        body: Body::End { frames: 12 },
    });
    let b = wire_bytes(&Packet {
        seq: 2,
        body: Body::SendModel,
    });
    for i in 1..a.len() - 1 {
        for flip in [0x01u8, 0x80, 0xff] {
            let mut bytes = a.clone();
            bytes[i] ^= flip;
            bytes.extend_from_slice(&b);
            let got = decode_all(&bytes);
            // Whatever the damage did, the damaged packet is never accepted as the original
            // or anything else valid, and the next one arrives intact.
            assert_eq!(
                got.last(),
                Some(&Ok(Packet {
                    seq: 2,
                    body: Body::SendModel
                })),
                "byte {i}"
            );
            assert!(
                got[..got.len() - 1].iter().all(|r| r.is_err()),
                "byte {i} ^ {flip:#x}: {got:?}"
            );
        }
    }
    // A dropped byte, and garbage longer than any packet.
    let mut dropped = a.clone();
    dropped.remove(3);
    assert!(decode_all(&dropped)[0].is_err());
    let mut long = std::vec![7u8; MAX_ENCODED + 10];
    long.extend_from_slice(&b);
    let got = decode_all(&long);
    assert_eq!(got[0], Err(LinkFault::Overlong));
    assert_eq!(
        got[1],
        Ok(Packet {
            seq: 2,
            body: Body::SendModel
        })
    );
}

#[test]
fn model_parts_rebuild_the_same_model_at_any_capacity() {
    let model = engine_model(&chain_frames(600));
    assert!(model.segments.len() >= 3, "{:?}", model.segments);
    let mut same = Builder::<M>::new();
    let mut larger = Builder::<128>::new();
    let mut count = 0;
    parts(&model, |p| {
        let b = wire_bytes(&Packet {
            seq: 0,
            body: Body::Model(p.clone()),
        });
        assert!(b.len() <= MAX_ENCODED);
        same.push(p.clone()).unwrap();
        larger.push(p).unwrap();
        count += 1;
    });
    assert_eq!(same.finish().unwrap(), model);
    let big = larger.finish().unwrap();
    assert_eq!(big.segments, model.segments);
    assert_eq!(big.order, model.order);
    assert_eq!(&big.status[..model.markers], &model.status[..model.markers]);
    assert_eq!(big.range_e, model.range_e);
    assert_eq!(big.warnings, model.warnings);
    // A part missing or out of place is refused.
    let mut all = Vec::new();
    parts(&model, |p| all.push(p));
    let mut short = Builder::<M>::new();
    for p in &all[..all.len() - 1] {
        short.push(p.clone()).unwrap();
    }
    assert!(short.finish().is_err());
    let mut swapped = Builder::<M>::new();
    swapped.push(all[0].clone()).unwrap();
    let results: Vec<bool> = all[1..]
        .iter()
        .rev()
        .map(|p| swapped.push(p.clone()).is_ok())
        .collect();
    assert!(results.contains(&false) || swapped.finish().is_err());
    assert!(
        Builder::<4>::new().push(all[0].clone()).is_err(),
        "too many markers for 4"
    );
    assert!(count > 10);
}

/// A host that feeds packets to the device, optionally damaging chosen packets, going back
/// on Nack: returns the device's model.
fn session(frames: &[Vec<Option<[f32; 3]>>], damage: &[u16]) -> (crate::Model<M>, Stats) {
    let mut t = Tables::new();
    let mut dev = Device::<M, NoClock>::new(t.storage(), NoClock, 0);
    let mut out: Vec<Packet> = Vec::new();
    let mut host: Vec<Packet> = std::vec![
        Packet {
            seq: 0,
            body: Body::Hello(Hello {
                version: VERSION,
                max_markers: 0,
                pair_bytes: 0
            })
        },
        Packet {
            seq: 1,
            body: Body::Config {
                markers: frames[0].len() as u16,
                params: crate::Params::default()
            }
        },
    ];
    for (i, f) in frames.iter().enumerate() {
        let body = Body::Frame(Frame::from_samples(i as u32, f).unwrap());
        host.push(Packet {
            seq: host.len() as u16,
            body,
        });
    }
    host.push(Packet {
        seq: host.len() as u16,
        body: Body::End {
            frames: frames.len() as u32,
        },
    });
    let mut damaged: Vec<u16> = damage.to_vec();
    let mut next = 0usize;
    let mut guard = 0;
    while dev.phase() != Phase::Finished && dev.phase() != Phase::Failed {
        guard += 1;
        assert!(guard < 10 * host.len(), "no progress");
        let p = &host[next.min(host.len() - 1)];
        let mut bytes = wire_bytes(p);
        if let Some(k) = damaged.iter().position(|&s| s == p.seq) {
            damaged.remove(k);
            bytes[4] ^= 0x5a;
        }
        next += 1;
        let mut d = Decoder::new();
        for b in bytes {
            if let Some(r) = d.push(b) {
                dev.receive(r, &mut |p: &Packet| out.push(p.clone()));
            }
        }
        if let Some(Packet {
            body: Body::Nack { expected, .. },
            ..
        }) = out.last()
        {
            next = *expected as usize;
            out.pop();
        }
    }
    let mut b = Builder::<M>::new();
    let mut stats = None;
    for p in out {
        match p.body {
            Body::Model(part) => b.push(part).unwrap(),
            Body::Stats(s) => stats = Some(s),
            _ => {}
        }
    }
    (b.finish().unwrap(), stats.unwrap())
}

#[test]
fn a_device_session_gives_the_engine_model_even_after_damage() {
    let frames = chain_frames(400);
    let want = engine_model(&frames);
    let (clean, stats) = session(&frames, &[]);
    assert_eq!(clean, want);
    assert_eq!((stats.frames, stats.corrupt, stats.nacks), (400, 0, 0));
    let (repaired, stats) = session(&frames, &[1, 2, 57, 58, 300, 402]);
    assert_eq!(repaired, want);
    assert_eq!(stats.corrupt, 6);
    assert!(stats.nacks >= 6);
}

#[test]
fn config_errors_end_the_session_with_a_fault() {
    let mut t = Tables::new();
    let mut dev = Device::<M, NoClock>::new(t.storage(), NoClock, 0);
    let mut out = Vec::new();
    let config = Body::Config {
        markers: 40,
        params: crate::Params::default(),
    };
    dev.receive(
        Ok(Packet {
            seq: 0,
            body: config,
        }),
        &mut |p: &Packet| out.push(p.body.clone()),
    );
    assert_eq!(
        out,
        [Body::Error(Fault::TooManyMarkers {
            markers: 40,
            capacity: M as u16
        })]
    );
    assert_eq!(dev.phase(), Phase::Failed);
    let mut t = Tables::new();
    let mut dev = Device::<M, NoClock>::new(t.storage(), NoClock, 0);
    let mut out = Vec::new();
    let old = Body::Hello(Hello {
        version: VERSION + 1,
        max_markers: 0,
        pair_bytes: 0,
    });
    dev.receive(Ok(Packet { seq: 0, body: old }), &mut |p: &Packet| {
        out.push(p.body.clone())
    });
    assert_eq!(out, [Body::Error(Fault::Version { device: VERSION })]);
}

fn hex(bytes: &[u8]) -> std::string::String {
    bytes.iter().map(|b| std::format!("{b:02x}")).collect()
}

/// The bytes on the wire are a contract with deployed devices: these fixed messages encode
/// to the committed bytes (docs/embedded.md works the frame through by hand). A change here
/// is a protocol change and needs a new [`VERSION`].
#[test]
fn fixed_messages_encode_to_the_frozen_bytes() {
    let mut xyz = heapless::Vec::new();
    xyz.push([1.0, 2.0, 3.0]).unwrap();
    xyz.push([-0.5, 0.25, 1000.0]).unwrap();
    let frame = Packet {
        seq: 7,
        body: Body::Frame(Frame {
            index: 3,
            present: 0b101,
            xyz,
        }),
    };
    let fault = Packet {
        seq: 300,
        body: Body::Error(Fault::Core(crate::Error::TooFewMarkers { usable: 2 })),
    };
    let mut out = [0u8; MAX_ENCODED];
    let frozen = [(frame, FROZEN_FRAME), (fault, FROZEN_FAULT)];
    for (packet, want) in frozen {
        let n = encode(&packet, &mut out).unwrap();
        std::println!("{}", hex(&out[..n]));
        assert_eq!(hex(&out[..n]), want, "{packet:?}");
        let mut d = Decoder::new();
        let back: Vec<_> = out[..n].iter().filter_map(|&b| d.push(b)).collect();
        assert_eq!(back, [Ok(packet)]);
    }
}

const FROZEN_FRAME: &str =
    "000607020305020103803f0101024001034040010102bf0103803e01077a448bfe995900";
const FROZEN_FAULT: &str = "000bac02090505025e3b664d00";
