//! `fbm info`: what a recording holds, before any inference.

use crate::recording::Recording;
use serde::Serialize;
use std::fmt::Write as _;

/// One marker column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MarkerInfo {
    /// Label.
    pub label: String,
    /// Frames in which it is present.
    pub present: usize,
    /// Share of frames in which it is present.
    pub visibility: f64,
}

/// A channel left out, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExcludedInfo {
    /// Label.
    pub label: String,
    /// Why.
    pub reason: String,
}

/// A label the reader changed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RenamedInfo {
    /// The label in the file (empty for an unnamed column).
    pub label: String,
    /// The label used.
    pub used: String,
}

/// The summary of a recording.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Info {
    /// File as given.
    pub file: String,
    /// Frames.
    pub frames: usize,
    /// The file's number of the first frame.
    pub first_frame: u32,
    /// Frame rate (Hz).
    pub rate: f32,
    /// Units the file declared (coordinates are used in mm).
    pub units: String,
    /// Up axis of the file's convention.
    pub convention_up: String,
    /// Marker columns.
    pub markers: Vec<MarkerInfo>,
    /// Channels left out.
    pub excluded: Vec<ExcludedInfo>,
    /// Labels made usable (empty) or distinct (repeated).
    pub renamed: Vec<RenamedInfo>,
    /// What the reader found damaged and read past.
    pub warnings: Vec<String>,
}

/// Summarises `rec`.
pub fn info(rec: &Recording, file: &str) -> Info {
    let (n, m) = (rec.frames(), rec.markers());
    let mut present = vec![0usize; m];
    for frame in rec.iter_frames() {
        for (k, s) in frame.iter().enumerate() {
            present[k] += s.is_some() as usize;
        }
    }
    Info {
        file: file.into(),
        frames: n,
        first_frame: rec.first_frame,
        rate: rec.rate,
        units: rec.units.clone(),
        convention_up: rec.convention_up.to_string(),
        markers: rec
            .labels
            .iter()
            .zip(&present)
            .map(|(l, &p)| MarkerInfo {
                label: l.clone(),
                present: p,
                visibility: p as f64 / n.max(1) as f64,
            })
            .collect(),
        excluded: rec
            .dropped
            .iter()
            .map(|(l, r)| ExcludedInfo {
                label: l.clone(),
                reason: r.clone(),
            })
            .collect(),
        renamed: rec
            .renamed
            .iter()
            .map(|(l, u)| RenamedInfo {
                label: l.clone(),
                used: u.clone(),
            })
            .collect(),
        warnings: rec.warnings.clone(),
    }
}

/// The summary as text; excluded channels one per line with `verbose`, else a line per reason.
pub fn text(i: &Info, verbose: bool) -> String {
    let mut s = format!(
        "{}: {} frames{} at {} Hz ({:.2} s), units {}, convention {} up, {} markers\n",
        i.file,
        i.frames,
        match i.first_frame {
            1 => String::new(),
            f => format!(
                " (numbered {} by the file; --frames A..B counts from 1, --frames @A..B takes these numbers)",
                crate::recording::file_numbers(f, i.frames)
            ),
        },
        i.rate,
        i.frames as f32 / i.rate,
        i.units,
        i.convention_up,
        i.markers.len()
    );
    for m in &i.markers {
        let _ = writeln!(
            s,
            "  {:<24} {:>6.1} % visible ({} frames)",
            m.label,
            100.0 * m.visibility,
            m.present
        );
    }
    if verbose {
        for e in &i.excluded {
            let _ = writeln!(s, "  excluded: {}: {}", e.label, e.reason);
        }
    } else {
        let mut reasons: Vec<(&str, Vec<&str>)> = Vec::new();
        for e in &i.excluded {
            match reasons.iter_mut().find(|(r, _)| *r == e.reason) {
                Some((_, v)) => v.push(&e.label),
                None => reasons.push((&e.reason, vec![&e.label])),
            }
        }
        for (reason, labels) in &reasons {
            let more = if labels.len() > 4 { ", …" } else { "" };
            let shown: Vec<&str> = labels.iter().take(4).copied().collect();
            let _ = writeln!(
                s,
                "  excluded: {} {}, {reason}: {}{more}",
                labels.len(),
                if labels.len() == 1 {
                    "channel"
                } else {
                    "channels"
                },
                shown.join(", ")
            );
        }
        if !i.excluded.is_empty() {
            let _ = writeln!(s, "  (--verbose lists every excluded channel)");
        }
    }
    for r in &i.renamed {
        let why = if r.label.is_empty() {
            "the column has no label".to_string()
        } else {
            format!("`{}` appears more than once", r.label)
        };
        let _ = writeln!(s, "  renamed: {} ({why})", r.used);
    }
    for w in &i.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}
