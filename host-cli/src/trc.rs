//! TRC (OpenSim / Motion Analysis) reader and writer: tab-separated, `Units` mm, cm or m,
//! empty or NaN fields are missing samples.

use crate::recording::Recording;
use anyhow::{bail, Context, Result};
use fbm_nostd::params::SignedAxis;
use std::fmt::Write as _;
use std::path::Path;

/// Millimetres per unit of a `Units` field.
fn unit_scale(units: &str) -> Option<f32> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" | "" => Some(1.0),
        "cm" => Some(10.0),
        "m" => Some(1000.0),
        _ => None,
    }
}

/// Parses TRC text; `name` is used in messages.
pub fn parse(text: &str, name: &str) -> Result<Recording> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        bail!("{name}: not a TRC file (the first line must start with `PathFileType`, and 5 header lines are needed)");
    }
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let vals: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let get = |k: &str| {
        keys.iter()
            .position(|x| x.eq_ignore_ascii_case(k))
            .and_then(|i| vals.get(i).copied())
    };
    let rate: f32 = get("DataRate")
        .or_else(|| get("CameraRate"))
        .and_then(|v| v.parse().ok())
        .with_context(|| format!("{name}: line 3 has no readable DataRate"))?;
    let units = get("Units").unwrap_or("mm");
    let scale = unit_scale(units)
        .with_context(|| format!("{name}: unknown Units `{units}` (expected mm, cm or m)"))?;
    let label_cells: Vec<&str> = lines[3].split('\t').collect();
    let mut labels = Vec::new();
    let mut c = 2;
    while c < label_cells.len() {
        let l = label_cells[c].trim();
        if !l.is_empty() {
            labels.push(l.to_string());
        }
        c += 3;
    }
    let declared = get("NumMarkers").and_then(|v| v.parse::<usize>().ok());
    if let Some(d) = declared {
        if d < labels.len() {
            labels.truncate(d);
        }
    }
    if labels.is_empty() {
        bail!("{name}: line 4 names no markers");
    }
    let m = labels.len();
    let mut samples = Vec::new();
    for (ln, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split('\t').collect();
        if cells[0].trim().parse::<f64>().is_err() {
            bail!(
                "{name}: line {}: frame number `{}` is not a number",
                ln + 1,
                cells[0].trim()
            );
        }
        for k in 0..m {
            let xyz: Option<Vec<f32>> = (0..3)
                .map(|d| {
                    cells
                        .get(2 + 3 * k + d)
                        .and_then(|v| v.trim().parse::<f32>().ok())
                })
                .collect();
            samples.push(
                xyz.filter(|v| v.iter().all(|x| x.is_finite()))
                    .map(|v| [v[0] * scale, v[1] * scale, v[2] * scale]),
            );
        }
    }
    if samples.is_empty() {
        bail!("{name}: the header is there but no data rows follow");
    }
    Ok(Recording {
        labels,
        rate,
        samples,
        convention_up: SignedAxis::Y,
        dropped: Vec::new(),
        units: units.trim().to_string(),
    })
}

/// Reads a TRC file.
pub fn read(path: &Path) -> Result<Recording> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the file", path.display()))?;
    parse(&text, &path.display().to_string())
}

/// Renders a recording as OpenSim-style TRC text in mm (missing samples as empty fields).
pub fn render(rec: &Recording, file_name: &str) -> String {
    let (n, m) = (rec.frames(), rec.markers());
    let mut s = String::new();
    let _ = writeln!(s, "PathFileType\t4\t(X/Y/Z)\t{file_name}");
    s.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
    let _ = writeln!(
        s,
        "{:.2}\t{:.2}\t{n}\t{m}\tmm\t{:.2}\t1\t{n}",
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
        let _ = write!(s, "{}\t{:.5}", f + 1, f as f64 / rec.rate as f64);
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
        let rec = Recording {
            labels: vec!["A".into(), "B".into()],
            rate: 120.0,
            samples: vec![
                Some([1.0, 2.0, 3.0]),
                None,
                Some([4.5, 5.0, -6.25]),
                Some([0.0, 0.0, 1.0]),
            ],
            convention_up: SignedAxis::Y,
            dropped: Vec::new(),
            units: "mm".into(),
        };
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
}
