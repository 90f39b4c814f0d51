//! C3D reader of the project's own (c3d.org user guide). `c3dio` mis-walks real parameter
//! sections (see `../shared/C3D.md`: junk after the last parameter, zero-dimension parameters,
//! no `LABELS2`, a residual sign bug), and the format is small: this reader decodes Intel, DEC
//! and MIPS files, integer and float storage, more than 65 535 frames (from the data size and
//! `POINT:FRAMES`/`TRIAL`), more than 255 points (`LABELS2…`), `POINT:UNITS` m/cm/mm.
//! A sample is missing when its fourth word is negative (the standard's invalid point), a
//! coordinate is not finite, or it is exactly (0, 0, 0) (writers that store a gap with a
//! residual of 0); a file whose every sample is marked invalid has its residuals ignored, with
//! a warning. The cases where this differs from ezc3d are in `docs/c3d.md`. Non-marker point channels
//! (labels listed in `POINT:ANGLES`, `FORCES`, `MOMENTS`, `POWERS`, `SCALARS`, `REACTIONS`,
//! unlabelled `*NN` channels) are dropped and reported.

use super::channels;
use crate::bail;
use crate::error::{Context, Result};
use crate::formats::upaxis;
use crate::progress::Progress;
use crate::recording::Recording;
use fbm_nostd::params::SignedAxis;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Byte order and float format of a file (parameter section byte 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Processor {
    /// Little-endian IEEE (84).
    Intel,
    /// Little-endian integers, VAX F-floats (85).
    Dec,
    /// Big-endian IEEE (86).
    Mips,
}

impl Processor {
    pub(super) fn u16(self, b: &[u8]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes([b[0], b[1]]),
            _ => u16::from_le_bytes([b[0], b[1]]),
        }
    }

    fn i16(self, b: &[u8]) -> i16 {
        self.u16(b) as i16
    }

    fn f32(self, b: &[u8]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Mips => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Dec => {
                // VAX F-float: two little-endian words, high word first; exponent bias 128.
                let hi = u16::from_le_bytes([b[0], b[1]]) as u32;
                let lo = u16::from_le_bytes([b[2], b[3]]) as u32;
                if hi & 0x7f80 == 0 {
                    0.0
                } else {
                    f32::from_bits((hi << 16) | lo) / 4.0
                }
            }
        }
    }
}

/// A parameter's raw value.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Element type: −1 char, 1 byte, 2 int16, 4 float.
    pub kind: i8,
    /// Dimensions.
    pub dims: Vec<usize>,
    /// Raw bytes.
    pub data: Vec<u8>,
    /// Where the raw bytes lie in the file (to patch a value in place).
    pub at: usize,
}

/// Parsed parameter section: (GROUP, NAME) upper-case → value.
pub type Params = BTreeMap<(String, String), Param>;

fn strings(p: &Param) -> Vec<String> {
    if p.kind != -1 {
        return Vec::new();
    }
    let len = p.dims.first().copied().unwrap_or(0).max(1);
    if p.dims.len() <= 1 {
        return vec![String::from_utf8_lossy(&p.data)
            .trim_matches(|c: char| c == ' ' || c == '\0')
            .to_string()];
    }
    p.data
        .chunks(len)
        .map(|c| {
            String::from_utf8_lossy(c)
                .trim_matches(|c: char| c == ' ' || c == '\0')
                .to_string()
        })
        .collect()
}

fn number(p: &Param, proc: Processor) -> Option<f32> {
    match p.kind {
        1 => p.data.first().map(|&b| b as f32),
        2 if p.data.len() >= 2 => Some(proc.u16(&p.data) as f32),
        4 if p.data.len() >= 4 => Some(proc.f32(&p.data)),
        _ => None,
    }
}

/// Walks the parameter records; ends at a zero-length name or a zero offset, as ezc3d does.
fn parse_params(b: &[u8], start: usize, proc: Processor, name: &str) -> Result<Params> {
    let mut groups: BTreeMap<u8, String> = BTreeMap::new();
    let mut raw: Vec<(i8, String, Param)> = Vec::new();
    let mut at = start + 4;
    while at + 2 <= b.len() {
        let nlen = (b[at] as i8).unsigned_abs() as usize;
        let gid = b[at + 1] as i8;
        if nlen == 0 || gid == 0 {
            break;
        }
        let name_end = at + 2 + nlen;
        if name_end + 2 > b.len() {
            bail!(
                Format,
                "{name}: parameter section truncated; the file is damaged"
            );
        }
        let pname = String::from_utf8_lossy(&b[at + 2..name_end])
            .trim()
            .to_ascii_uppercase();
        let offset = proc.i16(&b[name_end..name_end + 2]);
        let body = name_end + 2;
        if gid < 0 {
            groups.insert(gid.unsigned_abs(), pname);
        } else if body + 2 <= b.len() {
            let kind = b[body] as i8;
            let nd = b[body + 1] as usize;
            let dims: Vec<usize> = b
                .get(body + 2..body + 2 + nd)
                .unwrap_or(&[])
                .iter()
                .map(|&d| d as usize)
                .collect();
            // Checked: a damaged record's dimensions can multiply past usize (then, like a
            // record running past the file, it has no value).
            let size = dims
                .iter()
                .try_fold(kind.unsigned_abs() as usize, |a, &d| a.checked_mul(d));
            let data_at = body + 2 + nd;
            let data = size
                .and_then(|n| b.get(data_at..data_at.checked_add(n)?))
                .map(<[u8]>::to_vec)
                .unwrap_or_default();
            raw.push((
                gid,
                pname,
                Param {
                    kind,
                    dims,
                    data,
                    at: data_at,
                },
            ));
        }
        if offset <= 0 {
            break;
        }
        at = name_end + offset as usize;
    }
    Ok(raw
        .into_iter()
        .filter_map(|(g, n, p)| groups.get(&g.unsigned_abs()).map(|gn| ((gn.clone(), n), p)))
        .collect())
}

/// The point channels of the C3D file at `path` labelled `wanted` (without their subject
/// prefix), whatever the drop policy says of them: the computed points a study compares
/// with (Plug-in Gait's bone points). A label the file lacks is left out.
pub fn read_channels(path: &Path, wanted: &[&str]) -> Result<Recording> {
    let b =
        std::fs::read(path).with_context(|| format!("{}: cannot read the file", path.display()))?;
    let name = path.display().to_string();
    let mut layout = layout(&b, b.len(), &name)?;
    let short = crate::recording::short_label;
    let found: Vec<(usize, String)> = wanted
        .iter()
        .filter_map(|w| {
            let i = layout.all_labels.iter().position(|l| short(l) == *w)?;
            Some((i, w.to_string()))
        })
        .collect();
    layout.channels = found.iter().map(|(i, _)| *i).collect();
    layout.header.labels = found.into_iter().map(|(_, l)| l).collect();
    decode_all(layout, &b, crate::progress::QUIET)
}

/// The C3D file at `path` as [`read`] reads it, but keeping its unlabelled channels (`*NN`,
/// or no label) beside the labelled ones, in file order: the candidates `fbm label` names.
/// Computed quantities and model outputs are still left out.
pub fn read_with_unlabelled(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    let b =
        std::fs::read(path).with_context(|| format!("{}: cannot read the file", path.display()))?;
    let name = path.display().to_string();
    let mut layout = layout(&b, b.len(), &name)?;
    layout.keep_unlabelled();
    decode_all(layout, &b, bar)
}

impl Layout {
    /// Keeps the unlabelled point channels (`*NN`, or no label) beside the kept ones, in
    /// file order, as [`read_with_unlabelled`] reads them.
    pub fn keep_unlabelled(&mut self) {
        let unlabelled = |l: &String| l.is_empty() || l.starts_with('*');
        let mut keep: Vec<(usize, String)> = self
            .channels
            .iter()
            .copied()
            .zip(self.header.labels.iter().cloned())
            .collect();
        for (i, l) in self.all_labels.iter().enumerate() {
            if unlabelled(l) && !self.channels.contains(&i) {
                let shown = if l.is_empty() {
                    format!("*#{}", i + 1)
                } else {
                    l.clone()
                };
                keep.push((i, shown));
            }
        }
        keep.sort_by_key(|x| x.0);
        self.channels = keep.iter().map(|x| x.0).collect();
        let mut labels: Vec<String> = keep.into_iter().map(|x| x.1).collect();
        self.header.renamed = crate::recording::unique_labels(&mut labels);
        self.header.labels = labels;
        self.header
            .dropped
            .retain(|(l, _)| !(l.starts_with('*') || l.starts_with('#')));
    }

    /// The file's point channels, all of them (`POINT:USED`).
    pub fn point_channels(&self) -> usize {
        self.all_labels.len()
    }
}

/// Every frame of `b` decoded by `layout` (advancing `bar`): the recording.
fn decode_all(mut layout: Layout, b: &[u8], bar: &dyn Progress) -> Result<Recording> {
    let (at, fb, n) = (layout.data_at, layout.frame_bytes, layout.frames);
    let frame = |f: usize| &b[at + f * fb..at + (f + 1) * fb];
    let honour = layout.settle(|each| (0..n).try_for_each(|f| each(frame(f))))?;
    bar.start(n as u64);
    let mut samples = Vec::with_capacity(n * layout.channels.len());
    for f in 0..n {
        if f % 4096 == 0 {
            bar.reach(f as u64);
        }
        layout.decode(frame(f), honour, &mut samples);
    }
    Ok(Recording {
        samples,
        ..layout.header
    })
}

/// Parses C3D bytes; `name` is used in messages.
pub fn parse(b: &[u8], name: &str) -> Result<Recording> {
    parse_with(b, name, crate::progress::QUIET)
}

/// [`parse`], advancing `bar` over the frames.
pub fn parse_with(b: &[u8], name: &str, bar: &dyn Progress) -> Result<Recording> {
    decode_all(layout(b, b.len(), name)?, b, bar)
}

/// Samples with real coordinates, valid and marked invalid by their fourth word.
#[derive(Clone, Copy, Debug, Default)]
pub struct MarkTally {
    valid: usize,
    marked: usize,
}

impl MarkTally {
    /// False when every sample with real coordinates is marked invalid: a writer that never
    /// fills the residual (C3D.ORG's sample_16 files: every residual −1, the coordinates a
    /// smooth motion), whose marks are then ignored. A file with no such sample keeps the
    /// standard's rule.
    pub fn informative(&self) -> bool {
        self.valid > 0 || self.marked == 0
    }
}

/// Where a C3D file's frames lie and how to decode them, with everything else the file says
/// as a [`Recording`] without samples (`header`): what [`parse`] and the streamed reading
/// (`prepare::stream`) share.
pub struct Layout {
    /// Labels, rate, units, dropped channels, warnings …; `samples` empty.
    pub header: Recording,
    /// Byte offset of the first frame.
    pub data_at: usize,
    /// Bytes per frame (points and analog samples).
    pub frame_bytes: usize,
    /// Frames to read.
    pub frames: usize,
    /// Analog samples a frame (all channels), which the reader leaves out.
    pub analog_words: usize,
    pub(super) proc: Processor,
    pub(super) float: bool,
    pub(super) word: usize,
    pub(super) channels: Vec<usize>,
    /// Every point channel's label, kept or not.
    all_labels: Vec<String>,
    pub(super) coord_scale: f32,
    pub(super) name: String,
}

/// How many of a C3D file's first bytes hold its header and parameter section, all
/// [`layout`] reads: the parameters start at block `first_byte` and span at most 255 blocks
/// (their count is one byte), so never more than 256 blocks past it (`len`: the file's length).
pub fn prefix_len(first_byte: u8, len: usize) -> usize {
    ((first_byte.max(1) as usize - 1 + 256) * 512).min(len)
}

/// Reads the header and parameters in `b` (at least the file's first [`prefix_len`] bytes)
/// of a file of `len` bytes.
pub fn layout(b: &[u8], len: usize, name: &str) -> Result<Layout> {
    let (proc, params, pblock) = sections(b, name)?;
    let get = |g: &str, n: &str| param(&params, g, n);
    let (points, used_note) = point_count(
        proc.u16(&b[2..4]) as usize,
        get("POINT", "USED").and_then(|p| number(p, proc)),
        name,
    );
    let analog_words = proc.u16(&b[4..6]) as usize;
    let (first, last) = (proc.u16(&b[6..8]) as usize, proc.u16(&b[8..10]) as usize);
    let (scale, scale_note) = point_scale(
        proc.f32(&b[12..16]),
        get("POINT", "SCALE").and_then(|p| number(p, proc)),
        name,
    );
    let data_block = data_start(
        proc.u16(&b[16..18]) as usize,
        get("POINT", "DATA_START").and_then(|p| number(p, proc)),
        pblock,
    );
    let rate = get("POINT", "RATE")
        .and_then(|p| number(p, proc))
        .unwrap_or_else(|| proc.f32(&b[20..24]));
    if rate.is_nan() || rate <= 0.0 {
        bail!(
            Format,
            "{name}: frame rate {rate} is not positive; the header or POINT:RATE is damaged"
        );
    }
    let float = scale < 0.0;
    let word = if float { 4 } else { 2 };
    let (data_at, frame_bytes) = data_bytes(points, analog_words, word, data_block, len, name)?;
    let fit = (len - data_at) / frame_bytes;
    let (mut frames, first_frame) = frame_count(&params, proc, first, last);
    if frames == 0 {
        bail!(Format, "{name}: the file holds no frames of marker data (header frames {first}–{last}); fbm infers structure from marker trajectories");
    }
    let mut warnings: Vec<String> = scale_note.into_iter().chain(used_note).collect();
    if frames > fit {
        warnings.push(format!(
            "{name}: the header announces {frames} frames but the file holds {fit}: the file is truncated; the {fit} frames there were read"
        ));
        frames = fit;
    }
    let labels = point_labels(&params, points);
    let (units, to_mm) = units(&params, name)?;
    let coord_scale = if float { to_mm } else { scale * to_mm };
    let non_marker: BTreeSet<String> = channels::NON_MARKER_GROUPS
        .iter()
        .filter_map(|g| get("POINT", g))
        .flat_map(strings)
        .filter(|s| !s.is_empty())
        .collect();
    let kept = channels::markers(&labels, &non_marker, name);
    warnings.extend(kept.warning);
    let (keep, dropped) = (kept.keep, kept.dropped);
    let mut kept: Vec<String> = keep.iter().map(|(_, l)| l.clone()).collect();
    let renamed = crate::recording::unique_labels(&mut kept);
    let channels: Vec<usize> = keep.iter().map(|(i, _)| *i).collect();
    Ok(Layout {
        header: Recording {
            labels: kept,
            rate,
            samples: Vec::new(),
            convention_up: SignedAxis::Z,
            dropped,
            renamed,
            units,
            first_frame,
            warnings,
            declared_up: get("POINT", "Y_SCREEN")
                .and_then(|p| strings(p).into_iter().next())
                .and_then(|s| s.trim().parse().ok()),
            declared_up_set_aside: None,
            pooled: 1,
        },
        data_at,
        frame_bytes,
        frames,
        analog_words,
        proc,
        float,
        word,
        channels,
        all_labels: labels,
        coord_scale,
        name: name.to_string(),
    })
}

/// Where the point data start and how many bytes a frame holds, checked against the file.
fn data_bytes(
    points: usize,
    analog_words: usize,
    word: usize,
    data_block: usize,
    len: usize,
    name: &str,
) -> Result<(usize, usize)> {
    let corrupt = || {
        crate::err!(
            Format,
            "{name}: corrupt header: the point data's size overflows; the file is damaged"
        )
    };
    let frame_bytes = points
        .checked_mul(4)
        .and_then(|v| v.checked_add(analog_words))
        .and_then(|v| v.checked_mul(word))
        .ok_or_else(corrupt)?;
    let data_at = data_block
        .saturating_sub(1)
        .checked_mul(512)
        .ok_or_else(corrupt)?;
    if data_at > len {
        bail!(Format, "{name}: the point data (block {data_block}) lie past the end of the file; the file is truncated");
    }
    if points == 0 {
        bail!(Format,
            "{name}: the file holds no marker data (0 point channels{}); fbm infers structure from marker trajectories",
            if analog_words > 0 { ", analog channels only" } else { "" }
        );
    }
    Ok((data_at, frame_bytes))
}

/// The frame count and the first frame's number. The header's first and last frame numbers
/// are the count, as the standard and ezc3d have it. POINT:FRAMES (16 bits) and the 32-bit
/// TRIAL:ACTUAL_*_FIELD exist for what the header cannot say: no count (0) or more than
/// 65 535 frames. Where a file's POINT:FRAMES disagrees with its header (C3D.ORG's Dance1
/// and golfswing1 say one frame more than their first–last range) the header wins.
fn frame_count(params: &Params, proc: Processor, first: usize, last: usize) -> (usize, u32) {
    let get = |g: &str, n: &str| param(params, g, n);
    let mut frames = (last + 1).saturating_sub(first);
    let mut first_frame = first.max(1) as u32;
    if frames == 0 || last >= 65_535 {
        if let Some(f) = get("POINT", "FRAMES").and_then(|p| number(p, proc)) {
            frames = frames.max(f as usize);
        }
    }
    let counted = frames;
    if let (Some(s), Some(e)) = (
        get("TRIAL", "ACTUAL_START_FIELD"),
        get("TRIAL", "ACTUAL_END_FIELD"),
    ) {
        let long = |p: &Param| {
            (p.data.len() >= 4).then(|| {
                proc.u16(&p.data[0..2]) as usize | ((proc.u16(&p.data[2..4]) as usize) << 16)
            })
        };
        if let (Some(s), Some(e)) = (long(s), long(e)) {
            if counted >= 65_535 || counted == 0 {
                frames = frames.max((e + 1).saturating_sub(s));
            }
            if s >= 1 {
                first_frame = s as u32;
            }
        }
    }
    (frames, first_frame)
}

/// The point labels, `POINT:LABELS` then `LABELS2`, `LABELS3` …, one per point channel.
fn point_labels(params: &Params, points: usize) -> Vec<String> {
    let mut labels: Vec<String> = param(params, "POINT", "LABELS")
        .map(strings)
        .unwrap_or_default();
    for k in 2.. {
        match param(params, "POINT", &format!("LABELS{k}")) {
            Some(p) => labels.extend(strings(p)),
            None => break,
        }
    }
    labels.resize(points, String::new());
    labels
}

/// `POINT:UNITS` and the factor to millimetres.
fn units(params: &Params, name: &str) -> Result<(String, f32)> {
    let units = param(params, "POINT", "UNITS")
        .map(strings)
        .and_then(|v| v.into_iter().next())
        .unwrap_or_else(|| "mm".into());
    let to_mm = match units.to_ascii_lowercase().as_str() {
        "m" => 1000.0,
        "cm" => 10.0,
        "mm" | "" => 1.0,
        other => bail!(
            Format,
            "{name}: unknown POINT:UNITS `{other}` (m, cm or mm expected)"
        ),
    };
    Ok((units, to_mm))
}

/// The parameter `group:name`.
pub(super) fn param<'a>(params: &'a Params, group: &str, name: &str) -> Option<&'a Param> {
    params.get(&(group.to_string(), name.to_string()))
}

/// The header's check, the processor type and the parameters (with the parameter block's
/// number): everything the rest of the layout reads.
pub(super) fn sections(b: &[u8], name: &str) -> Result<(Processor, Params, usize)> {
    if b.len() < 512 || b[1] != 0x50 {
        bail!(
            Format,
            "{name}: not a C3D file (byte 2 of the header must be 0x50)"
        );
    }
    let pblock = (b[0] as usize).max(1);
    let ps = (pblock - 1) * 512;
    if ps + 4 > b.len() {
        bail!(
            Format,
            "{name}: the parameter section lies past the end of the file; the file is truncated"
        );
    }
    let proc = match b[ps + 3] {
        84 => Processor::Intel,
        85 => Processor::Dec,
        86 => Processor::Mips,
        other => {
            bail!(
                Format,
                "{name}: unknown processor type {other} (84 Intel, 85 DEC, 86 MIPS expected)"
            )
        }
    };
    let params = parse_params(b, ps, proc, name)?;
    Ok((proc, params, pblock))
}

impl Layout {
    fn value(&self, b: &[u8], at: usize) -> f32 {
        if self.float {
            self.proc.f32(&b[at..at + 4])
        } else {
            self.proc.i16(&b[at..at + 2]) as f32
        }
    }

    /// Raw coordinates of channel `i` in `frame` (one frame's bytes), and whether its fourth
    /// word marks it invalid. The fourth word holds the camera mask (high byte) and the
    /// residual (low byte); the standard marks an invalid point by a negative word. In float
    /// files the word is stored as a float: negative (−1.0; −32 768.0 in Codamotion's file)
    /// or the unsigned value of a word with its sign bit set (65 535.0 in Qualisys and DEC
    /// files) is invalid.
    pub(super) fn point(&self, frame: &[u8], i: usize) -> ([f32; 3], bool) {
        let (at, w) = (4 * i * self.word, self.word);
        let xyz = [
            self.value(frame, at),
            self.value(frame, at + w),
            self.value(frame, at + 2 * w),
        ];
        let fourth = self.value(frame, at + 3 * w);
        let invalid = if self.float {
            // A float that is no 16-bit word (1.7e38 in C3D.ORG's sample_30) says nothing.
            fourth < 0.0 || ((32_768.0..=65_535.0).contains(&fourth) && fourth.fract() == 0.0)
        } else {
            fourth < 0.0
        };
        (xyz, invalid)
    }

    /// Counts `frame`'s kept samples with non-zero, finite coordinates into `t`: valid ones
    /// and those marked invalid.
    /// What the frames tell about the whole file before any is used, read from `frames`
    /// (which hands each raw frame of the file, in order, to the function it is given; called
    /// once or twice): whether the file's invalid marks are honoured (its residuals may be
    /// never filled, [`MarkTally`]), and whether its declared up axis is set aside for laying
    /// the body flat ([`upaxis`]). The whole and the streamed readers both call it, so they
    /// read every file alike. Returns whether the marks are honoured.
    pub fn settle(
        &mut self,
        frames: impl Fn(&mut dyn FnMut(&[u8]) -> Result<()>) -> Result<()>,
    ) -> Result<bool> {
        let mut tally = MarkTally::default();
        frames(&mut |b| {
            self.tally_marks(b, &mut tally);
            Ok(())
        })?;
        let honour = tally.informative();
        if !honour {
            self.note_residuals_ignored();
        }
        let conv = self.header.convention_up;
        if let Some(a) = self
            .header
            .declared_up
            .filter(|&a| upaxis::worth_judging(conv, a))
        {
            let mut e = upaxis::UpEvidence::new(conv, a, self.frames);
            let mut all = Vec::new();
            frames(&mut |b| {
                all.clear();
                if e.wants_next() {
                    self.decode(b, honour, &mut all);
                }
                e.push(&all);
                Ok(())
            })?;
            if let Some(why) = e.contradiction() {
                self.header.set_declared_up_aside(why);
            }
        }
        Ok(honour)
    }

    fn tally_marks(&self, frame: &[u8], t: &mut MarkTally) {
        for &i in &self.channels {
            let (xyz, invalid) = self.point(frame, i);
            if xyz != [0.0, 0.0, 0.0] && xyz.iter().all(|c| c.is_finite()) {
                t.marked += invalid as usize;
                t.valid += !invalid as usize;
            }
        }
    }

    /// Adds the warning that the file's invalid marks were ignored.
    fn note_residuals_ignored(&mut self) {
        self.header.warnings.push(format!(
            "{}: every sample's residual is negative (the standard's mark of an invalid point) while the coordinates vary: the writer did not fill the residual, so it was ignored and only (0, 0, 0) or non-finite coordinates read as missing",
            self.name
        ));
    }

    /// Appends the kept channels' samples of `frame` (mm; `None` where missing; the fourth
    /// word's mark taken only when `honour`).
    pub fn decode(&self, frame: &[u8], honour: bool, out: &mut Vec<Option<[f32; 3]>>) {
        for &i in &self.channels {
            let (xyz, invalid) = self.point(frame, i);
            let missing =
                (honour && invalid) || xyz.iter().any(|c| !c.is_finite()) || xyz == [0.0, 0.0, 0.0];
            out.push((!missing).then(|| xyz.map(|c| c * self.coord_scale)));
        }
    }
}

/// The number of point channels: the header's (word 2, the layout of every frame), unless it
/// is 0, then `POINT:USED`. C3D.ORG's kyowadengyo says 11 in the header and 12 in
/// `POINT:USED` (with 11 labels): read with 12 channels a frame, its markers jump 6 800 units
/// a frame (median); with 11, 368 (1.2 m/s at 60 Hz), and the header's 152 frames fit.
fn point_count(header: usize, param: Option<f32>, name: &str) -> (usize, Option<String>) {
    match param.map(|v| v as usize) {
        Some(p) if header == 0 => (p, None),
        Some(p) if p != header => (
            header,
            Some(format!(
                "{name}: the header says {header} point channels and POINT:USED {p}; the header's, which lays out every frame, was used"
            )),
        ),
        _ => (header, None),
    }
}

/// The point scale: the header's (word 7, the scale the data were stored with), unless it is
/// 0 or not finite, then `POINT:SCALE`. Where the two disagree a note says which was used:
/// C3D.ORG's MACsample says 0.0551 in the header and 0.0215 in `POINT:SCALE`; the header's
/// gives a 1.5 m tall walker, the parameter's a 0.6 m one.
fn point_scale(header: f32, param: Option<f32>, name: &str) -> (f32, Option<String>) {
    let usable = |v: f32| v.is_finite() && v != 0.0;
    match param {
        Some(p) if !usable(header) && usable(p) => (p, None),
        Some(p) if usable(p) && (p - header).abs() > 1e-6 * header.abs() => (
            header,
            Some(format!(
                "{name}: the header's point scale {header} and POINT:SCALE {p} disagree; the header's, which the data were stored with, was used"
            )),
        ),
        _ => (header, None),
    }
}

/// The first block of the point data: the header's word 9, as ezc3d and the standard read
/// it, unless it is 0 or points into the header or parameter section, then `POINT:DATA_START`.
/// (C3D.ORG's Dance1 and golfswing1 say `DATA_START` 1, the header block: taken, the frames
/// would be shifted by nine and start with the parameter bytes.)
fn data_start(header: usize, param: Option<f32>, pblock: usize) -> usize {
    let valid = |v: usize| v > pblock;
    match param.map(|v| v as usize) {
        Some(p) if !valid(header) && valid(p) => p,
        _ => header,
    }
}

/// The [`layout`] of the C3D file at `path`, reading only its header and parameters (the
/// first [`prefix_len`] bytes), not its frames.
pub fn read_layout(path: &Path) -> Result<Layout> {
    use std::io::{Read, Seek, SeekFrom};
    let name = path.display().to_string();
    let cannot = || format!("{name}: cannot read the file");
    let mut f = std::fs::File::open(path).with_context(cannot)?;
    let len = f.metadata().with_context(cannot)?.len() as usize;
    let mut first = [0u8; 1];
    f.read_exact(&mut first).with_context(cannot)?;
    let mut prefix = vec![0u8; prefix_len(first[0], len)];
    f.seek(SeekFrom::Start(0)).with_context(cannot)?;
    f.read_exact(&mut prefix).with_context(cannot)?;
    layout(&prefix, len, &name)
}

/// Reads a C3D file, advancing `bar` over its frames.
pub fn read(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    let b =
        std::fs::read(path).with_context(|| format!("{}: cannot read the file", path.display()))?;
    parse_with(&b, &path.display().to_string(), bar)
}
