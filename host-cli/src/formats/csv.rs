//! CSV/TSV recordings: the documented `frame,time,<label>_x,<label>_y,<label>_z,…` layout and
//! the Vicon Nexus CSV export (its `Trajectories` block).
//!
//! Plain layout: optional leading `# key: value` lines (`rate`, `units` = mm, cm or m), then a
//! header row `frame,time,A_x,A_y,A_z,B_x,…`, then one row per frame. Comma, tab or semicolon
//! separated (detected from the header). Empty or NaN fields are missing samples. Without a
//! `# rate:` line the rate comes from the median step of the `time` column.
//!
//! Nexus: a `Trajectories` line, the rate, a row of labels (`Subject:LFHD` every third column),
//! a `Frame,Sub Frame,X,Y,Z,…` row, a units row, then data until an empty line. Other blocks
//! (Devices, Model Outputs) are ignored; the `Subject:` prefix is kept.

use crate::bail;
use crate::error::{Context, Result};
use crate::progress::Progress;
use crate::recording::{Recording, Unreadable};
use fbm_nostd::params::SignedAxis;
use std::path::Path;

fn scale_of(units: &str, name: &str) -> Result<f32> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" | "" => Ok(1.0),
        "cm" => Ok(10.0),
        "m" => Ok(1000.0),
        u => bail!(Format, "{name}: unknown units `{u}` (mm, cm or m expected)"),
    }
}

fn field(s: Option<&str>) -> Option<f32> {
    s.and_then(|v| v.trim().parse::<f32>().ok())
        .filter(|v| v.is_finite())
}

fn rows(text: &str, delim: u8, bar: &dyn Progress) -> Vec<Vec<String>> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delim)
        .from_reader(text.as_bytes());
    bar.start(text.len() as u64);
    let mut out = Vec::new();
    let mut record = csv::StringRecord::new();
    while let Ok(true) = r.read_record(&mut record) {
        out.push(record.iter().map(str::to_string).collect());
        if out.len() % 4096 == 0 {
            bar.reach(record.position().map_or(0, |p| p.byte()));
        }
    }
    out
}

fn delimiter(header: &str) -> u8 {
    [b'\t', b';', b',']
        .into_iter()
        .max_by_key(|&d| header.bytes().filter(|&b| b == d).count())
        .unwrap_or(b',')
}

/// Samples of `m` markers from data rows whose coordinates start at column `first`, and the
/// cells that were not numbers (named by data row and column).
fn samples(
    data: &[Vec<String>],
    first: usize,
    m: usize,
    scale: f32,
) -> (Vec<Option<[f32; 3]>>, Unreadable) {
    let mut out = Vec::with_capacity(data.len() * m);
    let mut bad = Unreadable::default();
    for (r, row) in data.iter().enumerate() {
        for k in 0..m {
            let mut c = |d: usize| {
                let cell = row.get(first + 3 * k + d).map(String::as_str);
                let v = field(cell);
                if let (None, Some(t)) = (v, cell) {
                    let t = t.trim();
                    if !t.is_empty() && !t.eq_ignore_ascii_case("nan") {
                        bad.add(
                            || format!("data row {}, column {}", r + 1, first + 3 * k + d + 1),
                            t,
                        );
                    }
                }
                v
            };
            out.push(match (c(0), c(1), c(2)) {
                (Some(x), Some(y), Some(z)) => Some([x * scale, y * scale, z * scale]),
                _ => None,
            });
        }
    }
    (out, bad)
}

/// The recording of both layouts: coordinates from column 2 on, Z up (as C3D, the format
/// these exports come from).
fn recording(
    data: &[Vec<String>],
    mut labels: Vec<String>,
    rate: f32,
    scale: f32,
    units: &str,
    name: &str,
) -> Recording {
    let (samples, bad) = samples(data, 2, labels.len(), scale);
    // Empty and repeated labels renamed as every reader does (`X#2`), and reported.
    let renamed = crate::recording::unique_labels(&mut labels);
    Recording {
        renamed,
        units: units.trim().to_string(),
        // The frame column's first number, as the file counts (1 if it is not a whole number).
        first_frame: data
            .first()
            .and_then(|r| r.first()?.trim().parse::<u32>().ok())
            .filter(|&f| f >= 1)
            .unwrap_or(1),
        warnings: bad.warning(name).into_iter().collect(),
        ..Recording::new(labels, rate, samples, SignedAxis::Z)
    }
}

/// Parses the plain layout.
fn parse_plain(text: &str, name: &str, bar: &dyn Progress) -> Result<Recording> {
    let mut rate = None;
    let mut scale = 1.0;
    let mut units = String::from("mm");
    let mut body = String::new();
    for line in text.lines() {
        if let Some(c) = line.trim_start().strip_prefix('#') {
            if let Some((k, v)) = c.split_once(':') {
                match k.trim().to_ascii_lowercase().as_str() {
                    "rate" => {
                        rate = Some(
                            v.trim()
                                .parse::<f32>()
                                .with_context(|| format!("{name}: `# rate:` is not a number"))?,
                        )
                    }
                    "units" => {
                        scale = scale_of(v, name)?;
                        units = v.trim().to_string();
                    }
                    _ => {}
                }
            }
        } else if !line.trim().is_empty() {
            body.push_str(line);
            body.push('\n');
        }
    }
    let header_line = body
        .lines()
        .next()
        .with_context(|| format!("{name}: empty file"))?;
    let all = rows(&body, delimiter(header_line), bar);
    let header = &all[0];
    if header.len() < 5 || !header[0].trim().eq_ignore_ascii_case("frame") {
        bail!(Format, "{name}: the header must start with `frame,time,` followed by <label>_x,<label>_y,<label>_z columns");
    }
    let mut labels = Vec::new();
    for c in header[2..].chunks(3) {
        let base = |s: &str, axis: &str| s.trim().strip_suffix(axis).map(str::to_string);
        match (
            c.first().and_then(|s| base(s, "_x")),
            c.get(1).and_then(|s| base(s, "_y")),
            c.get(2).and_then(|s| base(s, "_z")),
        ) {
            (Some(a), Some(b), Some(z)) if a == b && b == z => labels.push(a),
            _ => {
                bail!(Format,
                "{name}: header column `{}` is not part of a <label>_x,<label>_y,<label>_z triple",
                c.join(",")
            )
            }
        }
    }
    let data = &all[1..];
    if data.is_empty() {
        bail!(
            Format,
            "{name}: the header is there but no data rows follow"
        );
    }
    let rate = match rate {
        Some(r) => r,
        None => rate_from_times(data, name)?,
    };
    Ok(recording(data, labels, rate, scale, &units, name))
}

fn rate_from_times(data: &[Vec<String>], name: &str) -> Result<f32> {
    let t: Vec<f32> = data
        .iter()
        .filter_map(|r| field(r.get(1).map(String::as_str)))
        .collect();
    let mut dt: Vec<f32> = t
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    if dt.is_empty() {
        bail!(
            Format,
            "{name}: no `# rate:` line and the time column does not increase; add `# rate: HZ`"
        );
    }
    dt.sort_by(f32::total_cmp);
    Ok(1.0 / dt[dt.len() / 2])
}

/// Parses the `Trajectories` block of a Nexus export.
fn parse_nexus(text: &str, name: &str, bar: &dyn Progress) -> Result<Recording> {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| {
            l.trim()
                .trim_matches(',')
                .eq_ignore_ascii_case("trajectories")
        })
        .with_context(|| format!("{name}: no `Trajectories` block"))?;
    let rate: f32 = field(
        lines
            .get(start + 1)
            .map(|l| l.split(',').next().unwrap_or("")),
    )
    .with_context(|| format!("{name}: the line after `Trajectories` must hold the frame rate"))?;
    // Trajectories, rate, labels, axes, units: data start five lines down, end at a blank line.
    let data_from = start + 5;
    let end = lines
        .iter()
        .skip(data_from)
        .position(|l| l.trim().trim_matches(',').is_empty())
        .map_or(lines.len(), |p| p + data_from);
    let block = lines.get(start + 2..end).unwrap_or(&[]).join("\n");
    let all = rows(&block, b',', bar);
    if all.len() < 3 {
        bail!(
            Format,
            "{name}: the Trajectories block has no label, axis and units rows"
        );
    }
    let labels: Vec<String> = all[0]
        .iter()
        .skip(2)
        .step_by(3)
        .map(|s| s.trim().to_string())
        .take_while(|s| !s.is_empty())
        .collect();
    let units = all[2].get(2).map(String::as_str).unwrap_or("mm");
    let scale = scale_of(units, name)?;
    let data = &all[3..];
    if labels.is_empty() || data.is_empty() {
        bail!(
            Format,
            "{name}: the Trajectories block names no markers or has no data rows"
        );
    }
    Ok(recording(data, labels, rate, scale, units, name))
}

/// Parses CSV text of either layout.
pub fn parse(text: &str, name: &str) -> Result<Recording> {
    parse_with(text, name, crate::progress::QUIET)
}

/// [`parse`], advancing `bar` over the text.
pub fn parse_with(text: &str, name: &str, bar: &dyn Progress) -> Result<Recording> {
    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let nexus = first
        .trim()
        .trim_matches(',')
        .eq_ignore_ascii_case("trajectories")
        || text.lines().take(200).any(|l| {
            l.trim()
                .trim_matches(',')
                .eq_ignore_ascii_case("trajectories")
        });
    let rec = if nexus {
        parse_nexus(text, name, bar)?
    } else {
        parse_plain(text, name, bar)?
    };
    if rec.rate.is_nan() || rec.rate <= 0.0 {
        bail!(Format, "{name}: frame rate {} is not positive", rec.rate);
    }
    Ok(rec)
}

/// Reads a CSV/TSV file, advancing `bar` over it.
pub fn read(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the file", path.display()))?;
    parse_with(&text, &path.display().to_string(), bar)
}

/// Renders a recording in the plain layout.
pub fn render(rec: &Recording) -> String {
    use std::fmt::Write as _;
    let mut s = format!("# rate: {}\n# units: mm\nframe,time", rec.rate);
    for l in &rec.labels {
        let _ = write!(s, ",{l}_x,{l}_y,{l}_z");
    }
    s.push('\n');
    let first = rec.first_frame.max(1) as usize;
    for (f, frame) in rec.iter_frames().enumerate() {
        let number = first + f;
        let _ = write!(s, "{number},{:.5}", (number - 1) as f64 / rec.rate as f64);
        for p in frame {
            match p {
                Some(p) => {
                    let _ = write!(s, ",{:.3},{:.3},{:.3}", p[0], p[1], p[2]);
                }
                None => s.push_str(",,,"),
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
    fn plain_layout_round_trips_with_missing_samples() {
        let rec = Recording::new(
            vec!["A".into(), "B".into()],
            50.0,
            vec![
                Some([1.0, 2.0, 3.0]),
                None,
                Some([4.5, 5.0, -6.25]),
                Some([0.0, 0.0, 1.0]),
            ],
            SignedAxis::Z,
        );
        assert_eq!(parse(&render(&rec), "x.csv").unwrap(), rec);
    }

    #[test]
    fn plain_layout_rate_from_time_units_and_tabs() {
        let text = "# units: m\nframe\ttime\tA_x\tA_y\tA_z\n1\t0.00\t1\t2\t3\n2\t0.01\tNaN\t2\t3\n3\t0.02\t1\t2\t3.5\n";
        let r = parse(text, "t.tsv").unwrap();
        assert!((r.rate - 100.0).abs() < 0.01);
        assert_eq!(
            r.samples,
            vec![
                Some([1000.0, 2000.0, 3000.0]),
                None,
                Some([1000.0, 2000.0, 3500.0])
            ]
        );
    }

    #[test]
    fn nexus_trajectories_block() {
        let text = "Devices\n1000\n,,Force\n\nTrajectories\n100\n,,Sub:LFHD,,,Sub:RFHD,,\nFrame,Sub Frame,X,Y,Z,X,Y,Z\n,,mm,mm,mm,mm,mm,mm\n1,0,1,2,3,4,5,6\n2,0,1.5,2,3,,,\n\nModel Outputs\n100\n";
        let r = parse(text, "n.csv").unwrap();
        assert_eq!(r.labels, vec!["Sub:LFHD", "Sub:RFHD"]);
        assert_eq!(r.rate, 100.0);
        assert_eq!(
            r.samples,
            vec![
                Some([1.0, 2.0, 3.0]),
                Some([4.0, 5.0, 6.0]),
                Some([1.5, 2.0, 3.0]),
                None
            ]
        );
    }

    #[test]
    fn bad_headers_name_the_problem() {
        let e = parse("x,y\n1,2\n", "b.csv").unwrap_err().to_string();
        assert!(e.contains("b.csv") && e.contains("frame,time"), "{e}");
        let e = parse("frame,time,A_x,A_y,A_z\n", "h.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no data rows"), "{e}");
    }
}
