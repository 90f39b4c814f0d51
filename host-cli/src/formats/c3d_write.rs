//! C3D writer of the project's own: Intel, DEC or MIPS, float or integer storage; missing
//! samples written as (0, 0, 0) with residual −1 (what Vicon, Qualisys and ezc3d use); more
//! than 255 points in `LABELS2…`; more than 65 535 frames in `TRIAL:ACTUAL_*_FIELD`.
//! `c3dio` writes files other readers reject (`../shared/C3D.md`), hence this. A recording
//! read from a C3D is written over that file instead ([`super::c3d_rewrite`]), which keeps its
//! analog data, parameters and events.

use crate::formats::c3d::Processor;
use crate::recording::Recording;
use fbm_nostd::params::SignedAxis;

/// How a file is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Encoding {
    /// Byte order and float format.
    pub processor: Processor,
    /// Float (true) or scaled 16-bit integer storage.
    pub float: bool,
}

impl Encoding {
    /// Intel, float: the most widely read combination.
    pub const DEFAULT: Self = Self {
        processor: Processor::Intel,
        float: true,
    };
}

/// Bytes in a processor's encoding.
pub(super) struct Out {
    p: Processor,
    /// The bytes so far.
    pub(super) b: Vec<u8>,
}

impl Out {
    /// No bytes yet, encoded for `p`.
    pub(super) fn new(p: Processor) -> Self {
        Self { p, b: Vec::new() }
    }
    /// `v` as a float word or a 16-bit integer word (rounded).
    pub(super) fn value(&mut self, v: f32, float: bool) {
        if float {
            self.f32(v);
        } else {
            self.i16(v.round().clamp(-32_768.0, 32_767.0) as i16);
        }
    }
    fn u8(&mut self, v: u8) {
        self.b.push(v);
    }
    pub(super) fn i16(&mut self, v: i16) {
        let bytes = match self.p {
            Processor::Mips => v.to_be_bytes(),
            _ => v.to_le_bytes(),
        };
        self.b.extend_from_slice(&bytes);
    }
    pub(super) fn f32(&mut self, v: f32) {
        let bytes = match self.p {
            Processor::Intel => v.to_le_bytes(),
            Processor::Mips => v.to_be_bytes(),
            Processor::Dec => {
                // VAX F-float: the IEEE bits of 4·v with the two 16-bit halves swapped.
                let bits = if v == 0.0 { 0 } else { (v * 4.0).to_bits() };
                let (hi, lo) = ((bits >> 16) as u16, bits as u16);
                let (h, l) = (hi.to_le_bytes(), lo.to_le_bytes());
                [h[0], h[1], l[0], l[1]]
            }
        };
        self.b.extend_from_slice(&bytes);
    }
    fn pad(&mut self) {
        while !self.b.len().is_multiple_of(512) {
            self.b.push(0);
        }
    }
}

/// A frame number or count in a 16-bit word: saturated (`TRIAL:ACTUAL_*_FIELD` hold it in
/// full, [`field_words`]).
pub(super) fn short_frame(x: usize) -> u16 {
    x.min(65_535) as u16
}

/// A frame number as `TRIAL:ACTUAL_*_FIELD` holds it: low word, high word.
pub(super) fn field_words(x: usize) -> [u16; 2] {
    [(x & 0xffff) as u16, (x >> 16) as u16]
}

/// A parameter value.
enum Val {
    Int(Vec<i16>),
    Float(f32),
    Strings(Vec<String>),
}

fn group(o: &mut Out, id: i8, name: &str) {
    o.u8(name.len() as u8);
    o.u8((-id) as u8);
    o.b.extend_from_slice(name.as_bytes());
    o.i16(3); // offset field (2) + description length (1)
    o.u8(0);
}

fn param(o: &mut Out, id: i8, name: &str, v: &Val, last: bool) {
    o.u8(name.len() as u8);
    o.u8(id as u8);
    o.b.extend_from_slice(name.as_bytes());
    let mut body = Out {
        p: o.p,
        b: Vec::new(),
    };
    match v {
        Val::Int(xs) => {
            body.u8(2);
            if xs.len() == 1 {
                body.u8(0);
            } else {
                body.u8(1);
                body.u8(xs.len() as u8);
            }
            for &x in xs {
                body.i16(x);
            }
        }
        Val::Float(x) => {
            body.u8(4);
            body.u8(0);
            body.f32(*x);
        }
        Val::Strings(s) => {
            let len = s.iter().map(String::len).max().unwrap_or(1).max(1);
            body.u8(-1i8 as u8);
            body.u8(2);
            body.u8(len as u8);
            body.u8(s.len() as u8);
            for x in s {
                let mut bytes = x.as_bytes().to_vec();
                bytes.resize(len, b' ');
                body.b.extend_from_slice(&bytes);
            }
        }
    }
    body.u8(0); // description length
    o.i16(if last { 0 } else { 2 + body.b.len() as i16 });
    o.b.extend_from_slice(&body.b);
}

/// Encodes `rec` as a C3D file: the parameters, the parameter section, the header that
/// points to the data, then the frames.
pub fn render(rec: &Recording, e: Encoding) -> Vec<u8> {
    let max_abs = rec
        .samples
        .iter()
        .flatten()
        .flat_map(|p| p.iter())
        .fold(1.0f32, |a, &c| a.max(c.abs()));
    let scale = if e.float { -1.0 } else { max_abs / 32000.0 };
    let ps = parameter_section(&parameters(rec, scale), e.processor);
    // DATA_START is known only now; it is not written as a parameter (the header holds it).
    let data_block = 2 + ps.len() / 512;
    let mut out = header(rec, e.processor, scale, data_block);
    out.extend_from_slice(&ps);
    out.extend_from_slice(&frames(rec, e, scale));
    out
}

/// The POINT, ANALOG and TRIAL parameters of `rec` (group id, name, value).
fn parameters(rec: &Recording, scale: f32) -> Vec<(i8, String, Val)> {
    let (n, m) = (rec.frames(), rec.markers());
    let labels: Vec<String> = rec
        .labels
        .iter()
        .map(|l| l.chars().take(255).collect())
        .collect();
    let mut params: Vec<(i8, String, Val)> = vec![
        (1, "USED".into(), Val::Int(vec![m as i16])),
        (1, "SCALE".into(), Val::Float(scale)),
        (1, "RATE".into(), Val::Float(rec.rate)),
        (1, "FRAMES".into(), Val::Int(vec![short_frame(n) as i16])),
        (1, "UNITS".into(), Val::Strings(vec!["mm".into()])),
    ];
    // The axes drawn right and up on screen, as Vicon and Qualisys write them: up is the
    // recording's own (the samples are written in its axes), so a reader need not guess.
    let up = rec.declared_up.unwrap_or(rec.convention_up);
    let right = SignedAxis {
        axis: if up.axis == 0 { 1 } else { 0 },
        negative: false,
    };
    for (name, a) in [("X_SCREEN", right), ("Y_SCREEN", up)] {
        let text = a.to_string().to_ascii_uppercase();
        params.push((1, name.into(), Val::Strings(vec![text])));
    }
    for (k, chunk) in labels.chunks(255).enumerate() {
        let name = if k == 0 {
            "LABELS".to_string()
        } else {
            format!("LABELS{}", k + 1)
        };
        params.push((1, name, Val::Strings(chunk.to_vec())));
    }
    params.push((2, "USED".into(), Val::Int(vec![0])));
    params.push((2, "RATE".into(), Val::Float(rec.rate)));
    let split = |x: usize| field_words(x).map(|w| w as i16).to_vec();
    let first = rec.first_frame.max(1) as usize;
    params.push((3, "ACTUAL_START_FIELD".into(), Val::Int(split(first))));
    params.push((3, "ACTUAL_END_FIELD".into(), Val::Int(split(first + n - 1))));
    params
}

/// The parameter section (from block 2, whole blocks) holding `params`.
fn parameter_section(params: &[(i8, String, Val)], processor: Processor) -> Vec<u8> {
    let mut ps = Out {
        p: processor,
        b: vec![1, 0x50, 0, 0],
    };
    ps.b[3] = match processor {
        Processor::Intel => 84,
        Processor::Dec => 85,
        Processor::Mips => 86,
    };
    for (id, name) in [(1, "POINT"), (2, "ANALOG"), (3, "TRIAL")] {
        group(&mut ps, id, name);
    }
    let count = params.len();
    for (i, (id, name, v)) in params.iter().enumerate() {
        param(&mut ps, *id, name, v, i + 1 == count);
    }
    ps.pad();
    ps.b[2] = (ps.b.len() / 512) as u8;
    ps.b
}

/// The header block: point count, frame numbers, scale, where the data start, the rate.
fn header(rec: &Recording, processor: Processor, scale: f32, data_block: usize) -> Vec<u8> {
    let (n, m) = (rec.frames(), rec.markers());
    let first = rec.first_frame.max(1) as usize;
    let mut h = Out {
        p: processor,
        b: vec![2, 0x50],
    };
    h.i16(m as i16);
    h.i16(0);
    // First and last frame numbers (16-bit; TRIAL:ACTUAL_*_FIELD hold them in full).
    h.i16(short_frame(first) as i16);
    h.i16(short_frame(first + n - 1) as i16);
    h.i16(10);
    h.f32(scale);
    h.i16(data_block as u16 as i16);
    h.i16(0);
    h.f32(rec.rate);
    h.pad();
    h.b
}

/// The frames: each sample as x, y, z and a residual (−1 where missing), floats or integers
/// scaled by `scale`, padded to whole blocks.
fn frames(rec: &Recording, e: Encoding, scale: f32) -> Vec<u8> {
    let mut d = Out {
        p: e.processor,
        b: Vec::with_capacity(rec.frames() * rec.markers() * 16),
    };
    for frame in rec.iter_frames() {
        for s in frame {
            let (xyz, residual) = match s {
                Some(p) => (*p, 0.0),
                None => ([0.0; 3], -1.0),
            };
            if e.float {
                xyz.iter().for_each(|&c| d.f32(c));
                d.f32(residual);
            } else {
                xyz.iter()
                    .for_each(|&c| d.i16((c / scale).round().clamp(-32767.0, 32767.0) as i16));
                d.i16(residual as i16);
            }
        }
    }
    d.pad();
    d.b
}
