//! A C3D written over the C3D it was read from: every byte of the input is kept (header,
//! every parameter group, events, analog channels, point channels the recording left out)
//! except the point words of the recording's markers whose samples changed, and, where the
//! recording covers only some of the file's frames, the frame range (header words 4–5,
//! `POINT:FRAMES`, `TRIAL:ACTUAL_*_FIELD`) with the analog samples of those frames.
//!
//! A changed sample is written in the file's own encoding (processor, float or scaled
//! integer, units). Its fourth word says how it came to be, as the C3D user guide has it: a
//! sample the input lacked (filled) gets 0, "valid, not measured by the cameras" (camera mask
//! and residual 0); a measured sample moved (smoothed) keeps its input's fourth word; a sample
//! the recording removed is written missing, (0, 0, 0) with −1.

use super::c3d::{self, Layout, Param, Processor};
use super::c3d_write::{field_words, short_frame, Out};
use crate::bail;
use crate::error::Result;
use crate::recording::Recording;

/// The bytes of `input` (a C3D file named `name`) with `rec`'s samples written into it;
/// an error when `rec` is not a selection of that file's channels and frames.
pub fn rewrite(input: &[u8], name: &str, rec: &Recording) -> Result<Vec<u8>> {
    let mut layout = c3d::layout(input, input.len(), name)?;
    let (at, fb, n) = (layout.data_at, layout.frame_bytes, layout.frames);
    let frame = |f: usize| &input[at + f * fb..at + (f + 1) * fb];
    let honour = layout.settle(|each| (0..n).try_for_each(|f| each(frame(f))))?;
    let columns = columns(&layout, rec, name)?;
    let first = rec.first_frame.saturating_sub(layout.header.first_frame) as usize;
    if rec.first_frame < layout.header.first_frame || first + rec.frames() > n {
        bail!(
            Format,
            "{name}: the recording's frames {}–{} are not among the file's {}–{}",
            rec.first_frame,
            rec.first_frame as usize + rec.frames().saturating_sub(1),
            layout.header.first_frame,
            layout.header.first_frame as usize + n.saturating_sub(1)
        );
    }
    let mut out = input[..at].to_vec();
    if first != 0 || rec.frames() != n {
        frame_range(&mut out, name, layout.proc, rec)?;
    }
    let mut was = Vec::with_capacity(layout.channels.len());
    for (f, got) in (first..).zip(rec.iter_frames()) {
        let start = out.len();
        out.extend_from_slice(frame(f));
        was.clear();
        layout.decode(frame(f), honour, &mut was);
        for (m, &(k, channel)) in columns.iter().enumerate() {
            if got[m] != was[k] {
                let words = point_words(&layout, frame(f), channel, got[m], was[k].is_some());
                let at = start + 4 * channel * layout.word;
                out[at..at + words.len()].copy_from_slice(&words);
            }
        }
    }
    if first == 0 && rec.frames() == n {
        out.extend_from_slice(&input[at + n * fb..]);
    }
    while !out.len().is_multiple_of(512) {
        out.push(0);
    }
    Ok(out)
}

/// For each of `rec`'s markers, its place among the layout's kept channels and the file's
/// point channel it is.
fn columns(layout: &Layout, rec: &Recording, name: &str) -> Result<Vec<(usize, usize)>> {
    rec.labels
        .iter()
        .map(|l| match layout.header.labels.iter().position(|h| h == l) {
            Some(k) => Ok((k, layout.channels[k])),
            None => bail!(
                Format,
                "{name}: the recording's marker {l} is not a channel of the file"
            ),
        })
        .collect()
}

/// The four words of point `channel` holding `sample` (mm), in the file's encoding; the
/// fourth word from `frame` where the sample `measured` was only moved.
fn point_words(
    layout: &Layout,
    frame: &[u8],
    channel: usize,
    sample: Option<[f32; 3]>,
    measured: bool,
) -> Vec<u8> {
    let mut o = Out::new(layout.proc);
    let raw = sample.map(|p| p.map(|c| c / layout.coord_scale));
    let fits = |r: &[f32; 3]| layout.float || r.iter().all(|c| c.abs() <= 32_767.0);
    match raw.filter(fits) {
        Some(xyz) => {
            let w = layout.word;
            let fourth_at = 4 * channel * w + 3 * w;
            xyz.iter().for_each(|&c| o.value(c, layout.float));
            if measured {
                o.b.extend_from_slice(&frame[fourth_at..fourth_at + w]);
            } else {
                o.value(0.0, layout.float);
            }
        }
        None => {
            [0.0, 0.0, 0.0, -1.0]
                .iter()
                .for_each(|&c| o.value(c, layout.float));
        }
    }
    o.b
}

/// Sets the frame range of the C3D prefix `out` (header and parameters) to `rec`'s.
fn frame_range(out: &mut [u8], name: &str, proc: Processor, rec: &Recording) -> Result<()> {
    let first = rec.first_frame.max(1) as usize;
    let last = first + rec.frames().saturating_sub(1);
    let (_, params, _) = c3d::sections(out, name)?;
    let mut o = Out::new(proc);
    o.i16(short_frame(first) as i16);
    o.i16(short_frame(last) as i16);
    out[6..10].copy_from_slice(&o.b);
    let patch = |out: &mut [u8], p: Option<&Param>, words: &[u16]| {
        let Some(p) = p.filter(|p| p.data.len() >= 2 * words.len()) else {
            return;
        };
        let mut o = Out::new(proc);
        match p.kind {
            2 => words.iter().for_each(|&w| o.i16(w as i16)),
            4 if words.len() == 1 && p.data.len() >= 4 => o.f32(words[0] as f32),
            _ => return,
        }
        out[p.at..p.at + o.b.len()].copy_from_slice(&o.b);
    };
    let get = |n: &str| c3d::param(&params, if n == "FRAMES" { "POINT" } else { "TRIAL" }, n);
    patch(out, get("FRAMES"), &[short_frame(rec.frames())]);
    patch(out, get("ACTUAL_START_FIELD"), &field_words(first));
    patch(out, get("ACTUAL_END_FIELD"), &field_words(last));
    Ok(())
}

/// The bytes of `input` (a C3D file named `name`, read with its unlabelled channels kept:
/// [`c3d::read_with_unlabelled`]) relabelled: its point channels, in file order, become
/// `rec`'s columns and then empty channels `*N`, each sample the four words of the input's
/// channel it came from (`source`: per sample of `rec`, the column of the input recording, so
/// a measured sample keeps its residual and camera words exactly) or missing, and
/// `POINT:LABELS` says the new labels. Everything else is kept: analog data, events, every
/// other parameter. An error when `rec` has more columns than the file has point channels,
/// covers other frames, or a label is longer than the file's label width.
pub fn relabel(
    input: &[u8],
    name: &str,
    rec: &Recording,
    source: &[Option<u32>],
) -> Result<Vec<u8>> {
    let mut layout = c3d::layout(input, input.len(), name)?;
    layout.keep_unlabelled();
    let (at, fb, n) = (layout.data_at, layout.frame_bytes, layout.frames);
    let slots = layout.point_channels();
    if rec.markers() > slots || rec.frames() != n || source.len() != rec.samples.len() {
        bail!(
            Format,
            "{name}: {} labelled channels over {} frames do not fit the file's {slots} point channels over {n} frames",
            rec.markers(),
            rec.frames()
        );
    }
    let mut out = input[..at].to_vec();
    relabel_params(&mut out, name, &rec.labels, slots)?;
    let w = 4 * layout.word;
    let missing = point_words(&layout, &input[at..at + fb], 0, None, false);
    let m = rec.markers();
    for f in 0..n {
        let frame = &input[at + f * fb..at + (f + 1) * fb];
        let start = out.len();
        out.extend_from_slice(frame);
        for slot in 0..slots {
            let from = (slot < m)
                .then(|| source[f * m + slot])
                .flatten()
                .and_then(|c| layout.channels.get(c as usize).copied());
            let words = match from {
                Some(c) => &frame[c * w..(c + 1) * w],
                None => &missing[..],
            };
            out[start + slot * w..start + (slot + 1) * w].copy_from_slice(words);
        }
    }
    out.extend_from_slice(&input[at + n * fb..]);
    while !out.len().is_multiple_of(512) {
        out.push(0);
    }
    Ok(out)
}

/// `POINT:LABELS` (and `LABELS2` …) of the C3D prefix `out` set to `labels`, then `*N` for the
/// `slots` left over, each padded to the parameter's width.
fn relabel_params(out: &mut [u8], name: &str, labels: &[String], slots: usize) -> Result<()> {
    let (_, params, _) = c3d::sections(out, name)?;
    let mut all: Vec<String> = labels.to_vec();
    all.extend(
        (labels.len()..slots).map(|i| format!("*{}", i - labels.len() + all_unlabelled(labels))),
    );
    let mut next = 0;
    for k in 1.. {
        let key = if k == 1 {
            "LABELS".to_string()
        } else {
            format!("LABELS{k}")
        };
        let Some(p) = c3d::param(&params, "POINT", &key) else {
            break;
        };
        let (width, count) = match p.dims[..] {
            [w, c] => (w, c),
            [w] => (w, 1),
            _ => bail!(Format, "{name}: POINT:{key} is not a list of labels"),
        };
        for i in 0..count {
            let label = all.get(next).map_or("", String::as_str);
            if label.len() > width {
                bail!(
                    Format,
                    "{name}: the label {label} is longer than the file's {width} characters"
                );
            }
            let at = p.at + i * width;
            let mut padded = label.as_bytes().to_vec();
            padded.resize(width, b' ');
            out[at..at + width].copy_from_slice(&padded);
            next += 1;
        }
    }
    if next < slots {
        bail!(
            Format,
            "{name}: POINT:LABELS holds {next} labels for {slots} point channels"
        );
    }
    Ok(())
}

/// How many of `labels` are unlabelled channels `*N` already (the next number for the rest).
fn all_unlabelled(labels: &[String]) -> usize {
    labels.iter().filter(|l| l.starts_with('*')).count()
}
