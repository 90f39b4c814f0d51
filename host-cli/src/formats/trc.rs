//! TRC (OpenSim / Motion Analysis Cortex / Vicon Nexus exports) reader and writer.
//!
//! Accepted variants, all seen in exported files: tab- or whitespace-separated cells; a byte
//! order mark; CRLF line ends; `Units` mm, cm or m (also spelled out); `DataRate` missing but
//! `CameraRate` given; label cells aligned every third column (with the two blank cells after
//! each label) or, in whitespace-separated files, one after another; empty label cells (named
//! `M<column>` and reported), repeated labels (made unique and reported); `NumMarkers`
//! disagreeing with the columns (the label and `X1 Y1 Z1 …` rows win); a blank line before
//! the data; short rows (blank trailing columns); missing samples as empty fields, `NaN`, or
//! exactly (0, 0, 0).

use crate::bail;
use crate::error::{Context, Result};
use crate::progress::Progress;
use crate::recording::{unique_labels, Recording, Unreadable};
use fbm_nostd::params::SignedAxis;
use std::fmt::Write as _;
use std::path::Path;

/// Millimetres per unit of a `Units` field.
fn unit_scale(units: &str) -> Option<f32> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" | "" | "millimeters" | "millimetres" => Some(1.0),
        "cm" | "centimeters" | "centimetres" => Some(10.0),
        "m" | "meters" | "metres" => Some(1000.0),
        _ => None,
    }
}

/// How the cells of a file are separated.
#[derive(Clone, Copy, PartialEq)]
enum Cells {
    Tabs,
    Whitespace,
}

impl Cells {
    fn split(self, line: &str) -> Vec<&str> {
        match self {
            Cells::Tabs => line.split('\t').map(str::trim).collect(),
            Cells::Whitespace => line.split_whitespace().collect(),
        }
    }
}

/// Marker labels from the label row (line 4) and the coordinate row (line 5).
fn marker_labels(cells: Cells, label_row: &str, coord_row: &str) -> Vec<String> {
    let row = cells.split(label_row);
    let mut labels: Vec<String> = match cells {
        // Aligned: a label above each X column, blank cells above Y and Z.
        Cells::Tabs => row
            .iter()
            .skip(2)
            .step_by(3)
            .map(|l| l.to_string())
            .collect(),
        Cells::Whitespace => row.iter().skip(2).map(|l| l.to_string()).collect(),
    };
    while labels.last().is_some_and(|l| l.is_empty()) {
        labels.pop();
    }
    let coords = cells
        .split(coord_row)
        .iter()
        .filter(|c| !c.is_empty())
        .count()
        / 3;
    if coords > labels.len() {
        labels.resize(coords, String::new());
    }
    labels
}

/// Parses TRC text; `name` is used in messages.
pub fn parse(text: &str, name: &str) -> Result<Recording> {
    parse_with(text, name, crate::progress::QUIET)
}

/// [`parse`], advancing `bar` over the data rows.
pub fn parse_with(text: &str, name: &str, bar: &dyn Progress) -> Result<Recording> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 || !lines[0].trim_start().starts_with("PathFileType") {
        bail!(Format, "{name}: not a TRC file (the first line must start with `PathFileType`, and 5 header lines are needed)");
    }
    let cells = if lines[1].contains('\t') {
        Cells::Tabs
    } else {
        Cells::Whitespace
    };
    let keys = cells.split(lines[1]);
    let vals = cells.split(lines[2]);
    let get = |k: &str| {
        keys.iter()
            .position(|x| x.eq_ignore_ascii_case(k))
            .and_then(|i| vals.get(i).copied())
            .filter(|v| !v.is_empty())
    };
    let number = |v: &str| v.split_whitespace().next()?.parse::<f32>().ok();
    let rate: f32 = get("DataRate")
        .and_then(number)
        .or_else(|| get("CameraRate").and_then(number))
        .with_context(|| {
            format!("{name}: line 3 has no readable DataRate or CameraRate; add the frame rate in Hz there")
        })?;
    let units = get("Units").unwrap_or("mm");
    let scale = unit_scale(units)
        .with_context(|| format!("{name}: unknown Units `{units}` (expected mm, cm or m)"))?;
    let mut labels = marker_labels(cells, lines[3], lines[4]);
    if labels.is_empty() {
        bail!(
            Format,
            "{name}: line 4 names no markers and line 5 has no X1 Y1 Z1 columns"
        );
    }
    let renamed = unique_labels(&mut labels);
    let Rows {
        samples,
        bad,
        frames,
    } = rows(&lines[5..], cells, labels.len(), scale, name, bar)?;
    if samples.is_empty() {
        bail!(
            Format,
            "{name}: the header is there but no data rows follow"
        );
    }
    let mut warnings: Vec<String> = bad.warning(name).into_iter().collect();
    if let Some(declared) = get("NumFrames").and_then(|v| v.trim().parse::<usize>().ok()) {
        if declared > frames {
            warnings.push(format!(
                "{name}: the header declares {declared} frames (NumFrames) but {frames} rows follow: the file may be truncated"
            ));
        }
    }
    Ok(Recording {
        renamed,
        units: units.to_string(),
        first_frame: first_frame_number(&lines[5..], cells),
        warnings,
        ..Recording::new(labels, rate, samples, SignedAxis::Y)
    })
}

/// The `Frame#` of the first data row (1 when it is missing or not a whole number).
fn first_frame_number(rows: &[&str], cells: Cells) -> u32 {
    rows.iter()
        .map(|l| cells.split(l))
        .find(|c| c.iter().any(|v| !v.trim().is_empty()))
        .and_then(|c| c.first()?.trim().parse::<u32>().ok())
        .filter(|&f| f >= 1)
        .unwrap_or(1)
}

/// The data rows (from line 6 on): `m` samples each, in mm.
/// The data rows read: samples, unreadable cells, and how many rows there were.
struct Rows {
    samples: Vec<Option<[f32; 3]>>,
    bad: Unreadable,
    frames: usize,
}

fn rows(
    lines: &[&str],
    cells: Cells,
    m: usize,
    scale: f32,
    name: &str,
    bar: &dyn Progress,
) -> Result<Rows> {
    let mut samples = Vec::with_capacity(lines.len() * m);
    let mut bad = Unreadable::default();
    let mut frames = 0;
    bar.start(lines.len() as u64);
    for (ln, line) in lines.iter().enumerate() {
        if ln % 4096 == 0 {
            bar.reach(ln as u64);
        }
        if line.trim().is_empty() {
            continue;
        }
        frames += 1;
        let row = cells.split(line);
        if row[0].parse::<f64>().is_err() {
            bail!(
                Format,
                "{name}: line {}: frame number `{}` is not a number",
                ln + 6,
                row[0]
            );
        }
        for k in 0..m {
            let mut coord = |d: usize| {
                let cell = row.get(2 + 3 * k + d)?;
                let v = cell.parse::<f32>().ok();
                if v.is_none() && !cell.trim().is_empty() {
                    bad.add(
                        || format!("line {}, column {}", ln + 6, 3 + 3 * k + d),
                        cell,
                    );
                }
                v
            };
            let xyz = match (coord(0), coord(1), coord(2)) {
                (Some(x), Some(y), Some(z)) => Some([x, y, z]),
                _ => None,
            };
            samples.push(
                xyz.filter(|v| v.iter().all(|c| c.is_finite()) && *v != [0.0, 0.0, 0.0])
                    .map(|v| v.map(|c| c * scale)),
            );
        }
    }
    Ok(Rows {
        samples,
        bad,
        frames,
    })
}

/// Reads a TRC file, advancing `bar` over its rows.
pub fn read(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the file", path.display()))?;
    parse_with(&text, &path.display().to_string(), bar)
}

/// Renders a recording as OpenSim-style TRC text in mm (missing samples as empty fields).
pub fn render(rec: &Recording, file_name: &str) -> String {
    let (n, m) = (rec.frames(), rec.markers());
    let mut s = String::new();
    let _ = writeln!(s, "PathFileType\t4\t(X/Y/Z)\t{file_name}");
    s.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
    let first = rec.first_frame.max(1) as usize;
    let _ = writeln!(
        s,
        "{:.2}\t{:.2}\t{n}\t{m}\tmm\t{:.2}\t{first}\t{n}",
        rec.rate, rec.rate, rec.rate
    );
    s.push_str("Frame#\tTime");
    for l in &rec.labels {
        let _ = write!(s, "\t{l}\t\t");
    }
    s.push_str("\n\t");
    for k in 1..=m {
        let _ = write!(s, "\tX{k}\tY{k}\tZ{k}");
    }
    s.push_str("\n\n");
    for (f, frame) in rec.iter_frames().enumerate() {
        let number = first + f;
        let _ = write!(s, "{number}\t{:.5}", (number - 1) as f64 / rec.rate as f64);
        for p in frame {
            match p {
                Some(p) => {
                    let _ = write!(s, "\t{:.3}\t{:.3}\t{:.3}", p[0], p[1], p[2]);
                }
                None => s.push_str("\t\t\t"),
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_with_missing_and_units() {
        let rec = Recording::new(
            vec!["A".into(), "B".into()],
            120.0,
            vec![
                Some([1.0, 2.0, 3.0]),
                None,
                Some([4.5, 5.0, -6.25]),
                Some([0.0, 0.0, 1.0]),
            ],
            SignedAxis::Y,
        );
        let text = render(&rec, "x.trc");
        assert_eq!(parse(&text, "x.trc").unwrap(), rec);
        let metres = text.replacen("\tmm\t", "\tm\t", 1);
        let r = parse(&metres, "x.trc").unwrap();
        assert_eq!(r.samples[0], Some([1000.0, 2000.0, 3000.0]));
    }

    #[test]
    fn errors_name_the_file() {
        let e = parse("hello\n", "bad.trc").unwrap_err().to_string();
        assert!(e.contains("bad.trc") && e.contains("PathFileType"), "{e}");
        let header_only = "PathFileType\t4\t(X/Y/Z)\tx\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n";
        let e = parse(header_only, "h.trc").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
    }

    /// A Cortex-style export: BOM, CRLF, `Units` spelled out, no DataRate, an empty label,
    /// a repeated label, NumMarkers stale, a blank line, a short row, NaN and (0, 0, 0).
    #[test]
    fn cortex_and_nexus_quirks() {
        let text = "\u{feff}PathFileType\t4\t(X/Y/Z)\tc.trc\r\n\
            CameraRate\tNumFrames\tNumMarkers\tUnits\r\n\
            120\t3\t2\tmeters\r\n\
            Frame#\tTime\tA\t\t\t\t\t\tA\t\t\t\r\n\
            \t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\t\r\n\
            \r\n\
            1\t0\t1\t2\t3\t4\t5\t6\t7\t8\t9\r\n\
            2\t0.008\t1\t2\t3\tNaN\tNaN\tNaN\t0\t0\t0\r\n\
            3\t0.016\t1\t2\t3\t4\t5\r\n";
        let r = parse(text, "c.trc").unwrap();
        assert_eq!(r.labels, ["A", "M2", "A#2"]);
        assert_eq!(
            r.renamed,
            [
                (String::new(), "M2".to_string()),
                ("A".to_string(), "A#2".to_string())
            ]
        );
        assert_eq!(r.rate, 120.0);
        assert_eq!(r.frames(), 3);
        assert_eq!(r.samples[0], Some([1000.0, 2000.0, 3000.0]));
        assert_eq!(r.samples[2], Some([7000.0, 8000.0, 9000.0]));
        assert_eq!(&r.samples[4..6], &[None, None]);
        assert_eq!(&r.samples[7..9], &[None, None]);
    }

    /// A hand-written, whitespace-separated file with labels one after another.
    #[test]
    fn whitespace_separated() {
        let text = "PathFileType 4 (X/Y/Z) w.trc\nDataRate CameraRate NumFrames NumMarkers Units\n\
            60 60 2 2 cm\nFrame# Time P Q\n X1 Y1 Z1 X2 Y2 Z2\n1 0 1 1 1 2 2 2\n2 0.0167 1 1 1.5 2 2 2\n";
        let r = parse(text, "w.trc").unwrap();
        assert_eq!(r.labels, ["P", "Q"]);
        assert_eq!(r.rate, 60.0);
        assert_eq!(r.samples[2], Some([10.0, 10.0, 15.0]));
        assert_eq!(r.samples[3], Some([20.0, 20.0, 20.0]));
    }
}
