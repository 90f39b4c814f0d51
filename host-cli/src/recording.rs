//! The in-memory recording every reader produces: labels, rate, frames × markers in mm.

use fbm_nostd::params::SignedAxis;

/// A label without its subject prefix (`Derrick:LKNE` → `LKNE`), as the tree and the
/// pictures show it and pooling matches it; the model file keeps the full label.
pub fn short_label(l: &str) -> &str {
    l.rsplit_once(':')
        .map_or(l, |(_, s)| if s.is_empty() { l } else { s })
}

/// A motion-capture recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Marker labels, one per column.
    pub labels: Vec<String>,
    /// Frame rate in Hz.
    pub rate: f32,
    /// `frames × labels.len()` samples in mm, row-major; `None` = missing.
    pub samples: Vec<Option<[f32; 3]>>,
    /// Up axis of the file format's convention (TRC +Y, C3D +Z).
    pub convention_up: SignedAxis,
    /// Channels of the file that are not markers and were left out: (label, reason).
    pub dropped: Vec<(String, String)>,
    /// Labels the reader had to change (empty or duplicate): (label in the file, label used).
    pub renamed: Vec<(String, String)>,
    /// Coordinate units the file declared (samples are always converted to mm).
    pub units: String,
    /// The file's number of the first frame (1 unless the file says otherwise): writers
    /// number the frames from it, so a trimmed or processed copy keeps the original numbers.
    pub first_frame: u32,
    /// What the reader found damaged but could read past (unreadable coordinates, fewer
    /// frames than the header declares), one sentence each naming where; `--strict` refuses
    /// a recording that has any.
    pub warnings: Vec<String>,
    /// The up axis the file itself states (C3D `POINT:Y_SCREEN`, the axis drawn upward on
    /// screen), which `--up auto` takes as given.
    pub declared_up: Option<SignedAxis>,
    /// An up axis the file stated but its frames contradict ([`crate::formats::upaxis`]): not taken,
    /// named in the model's `up_source`.
    pub declared_up_set_aside: Option<SignedAxis>,
}

impl Recording {
    /// A recording in mm of these labels and samples, with nothing dropped, renamed or
    /// damaged, frames numbered from 1 and no up axis stated by the file (what generated and
    /// test recordings are; readers set the rest with `..Recording::new(…)`).
    pub fn new(
        labels: Vec<String>,
        rate: f32,
        samples: Vec<Option<[f32; 3]>>,
        convention_up: SignedAxis,
    ) -> Self {
        Recording {
            labels,
            rate,
            samples,
            convention_up,
            dropped: Vec::new(),
            renamed: Vec::new(),
            units: "mm".into(),
            first_frame: 1,
            warnings: Vec::new(),
            declared_up: None,
            declared_up_set_aside: None,
        }
    }

    /// Sets the file's declared up axis aside (its frames contradict it).
    pub fn set_declared_up_aside(&mut self) {
        self.declared_up_set_aside = self.declared_up.take();
    }

    /// Number of markers.
    pub fn markers(&self) -> usize {
        self.labels.len()
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.samples.len().checked_div(self.markers()).unwrap_or(0)
    }

    /// Frame `n`.
    pub fn frame(&self, n: usize) -> &[Option<[f32; 3]>] {
        let m = self.markers();
        &self.samples[n * m..(n + 1) * m]
    }

    /// Iterates over frames.
    pub fn iter_frames(&self) -> impl Iterator<Item = &[Option<[f32; 3]>]> {
        self.samples.chunks_exact(self.markers().max(1))
    }
}

/// Cells a reader could not read as numbers: how many, and where the first was.
#[derive(Debug, Default)]
pub struct Unreadable {
    /// Cells.
    pub count: usize,
    /// Where the first was (`line 7, column 5`) and its text.
    pub first: Option<(String, String)>,
}

impl Unreadable {
    /// Counts one cell; `place` names it (called for the first only).
    pub fn add(&mut self, place: impl FnOnce() -> String, text: &str) {
        self.count += 1;
        if self.first.is_none() {
            self.first = Some((place(), text.to_string()));
        }
    }

    /// The warning, if any cell was unreadable.
    pub fn warning(&self, name: &str) -> Option<String> {
        let (place, text) = self.first.as_ref()?;
        let what = match self.count {
            1 => "1 coordinate is not a number and was".to_string(),
            n => format!("{n} coordinates are not numbers and were"),
        };
        Some(format!(
            "{name}: {what} read as missing; the first is `{text}` at {place}"
        ))
    }
}

/// Makes every label usable and distinct: an empty one becomes `M<column>` (1-based), a
/// repeated one `<label>#<n>`. Returns the changes as (label in the file, label used).
pub fn unique_labels(labels: &mut [String]) -> Vec<(String, String)> {
    let mut seen = std::collections::BTreeMap::<String, usize>::new();
    let mut renamed = Vec::new();
    for (i, l) in labels.iter_mut().enumerate() {
        let base = if l.is_empty() {
            format!("M{}", i + 1)
        } else {
            l.clone()
        };
        let n = seen.entry(base.clone()).or_insert(0);
        *n += 1;
        let used = if *n > 1 { format!("{base}#{n}") } else { base };
        if used != *l {
            renamed.push((std::mem::replace(l, used.clone()), used));
        }
    }
    renamed
}

/// Which markers and frames of a recording to use (`--markers`, `--exclude`, `--frames`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// Keep only labels matching one of these glob patterns (all when empty).
    pub markers: Vec<String>,
    /// Drop labels matching one of these glob patterns.
    pub exclude: Vec<String>,
    /// First and last frame, 1-based and inclusive.
    pub frames: Option<(usize, usize)>,
}

/// Parses `A..B` (1-based, inclusive; either side may be left out).
pub fn parse_frames(s: &str) -> crate::error::Result<(usize, usize)> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| crate::err!("--frames `{s}`: expected A..B, e.g. 100..2500"))?;
    let num = |x: &str, d: usize| -> crate::error::Result<usize> {
        if x.trim().is_empty() {
            Ok(d)
        } else {
            x.trim()
                .parse()
                .map_err(|_| crate::err!("--frames `{s}`: `{x}` is not a frame number"))
        }
    };
    let (a, b) = (num(a, 1)?, num(b, usize::MAX)?);
    if a == 0 || a > b {
        crate::bail!("--frames `{s}`: frames are numbered from 1 and A must not exceed B");
    }
    Ok((a, b))
}

impl Recording {
    /// The recording restricted to `sel`; markers left out are listed in `dropped`.
    pub fn select(&self, sel: &Selection) -> crate::error::Result<Recording> {
        let plan = self.plan(sel, self.frames())?;
        let mut samples = Vec::with_capacity((plan.end - plan.first) * plan.cols.len());
        for f in plan.first..plan.end {
            let frame = self.frame(f);
            samples.extend(plan.cols.iter().map(|&c| frame[c]));
        }
        Ok(self.selected(&plan, samples))
    }

    /// The columns and frames `sel` keeps of this recording's labels and `n` frames.
    pub fn plan(&self, sel: &Selection, n: usize) -> crate::error::Result<Plan> {
        let compile = |v: &[String]| -> crate::error::Result<Vec<glob::Pattern>> {
            v.iter()
                .map(|p| {
                    glob::Pattern::new(p).map_err(|e| crate::err!("marker pattern `{p}`: {e}"))
                })
                .collect()
        };
        let (keep_p, drop_p) = (compile(&sel.markers)?, compile(&sel.exclude)?);
        let mut dropped = self.dropped.clone();
        let mut cols = Vec::new();
        for (i, l) in self.labels.iter().enumerate() {
            if !keep_p.is_empty() && !keep_p.iter().any(|p| p.matches(l)) {
                dropped.push((l.clone(), "not selected by --markers".into()));
            } else if drop_p.iter().any(|p| p.matches(l)) {
                dropped.push((l.clone(), "excluded by --exclude".into()));
            } else {
                cols.push(i);
            }
        }
        let (a, b) = sel.frames.unwrap_or((1, n));
        if self.labels.is_empty() {
            crate::bail!(
                "the file holds no marker trajectories{}; fbm infers structure from markers",
                match self.dropped.first() {
                    None => String::new(),
                    Some((l, why)) => format!(
                        " ({} channels were left out as not markers, the first {l}: {why})",
                        self.dropped.len()
                    ),
                }
            );
        }
        if cols.is_empty() {
            let shown: Vec<&str> = self.labels.iter().take(8).map(String::as_str).collect();
            crate::bail!(
                "no marker is left by --markers {} --exclude {}; the recording's labels are {}{}",
                if sel.markers.is_empty() {
                    "(all)".into()
                } else {
                    sel.markers.join(",")
                },
                if sel.exclude.is_empty() {
                    "(none)".into()
                } else {
                    sel.exclude.join(",")
                },
                shown.join(", "),
                if self.labels.len() > 8 { ", …" } else { "" }
            );
        }
        if a == 0 || b < a {
            crate::bail!(
                "--frames {a}..{b}: frames are numbered from 1 and the range must not end before it starts"
            );
        }
        if a > n {
            crate::bail!("--frames starts at {a} but the recording has {n} frames");
        }
        Ok(Plan {
            cols,
            dropped,
            first: a - 1,
            end: b.min(n),
        })
    }

    /// This recording's description restricted to `plan`, holding `samples`.
    pub fn selected(&self, plan: &Plan, samples: Vec<Option<[f32; 3]>>) -> Recording {
        Recording {
            labels: plan.cols.iter().map(|&c| self.labels[c].clone()).collect(),
            rate: self.rate,
            samples,
            convention_up: self.convention_up,
            dropped: plan.dropped.clone(),
            renamed: self.renamed.clone(),
            units: self.units.clone(),
            first_frame: self.first_frame.saturating_add(plan.first as u32),
            warnings: self.warnings.clone(),
            declared_up: self.declared_up,
            declared_up_set_aside: self.declared_up_set_aside,
        }
    }
}

/// What a [`Selection`] keeps: columns of the file's markers and a range of frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Columns kept, in file order.
    pub cols: Vec<usize>,
    /// Channels left out, with the reason (the reader's and the selection's).
    pub dropped: Vec<(String, String)>,
    /// First frame kept (0-based).
    pub first: usize,
    /// One past the last frame kept.
    pub end: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_by_pattern_and_frames() {
        let rec = Recording::new(
            vec!["LASI".into(), "RASI".into(), "LKNE".into()],
            100.0,
            (0..12).map(|i| Some([i as f32, 0.0, 0.0])).collect(),
            SignedAxis::Z,
        );
        let sel = Selection {
            markers: vec!["*ASI".into(), "LKNE".into()],
            exclude: vec!["R*".into()],
            frames: Some((2, 3)),
        };
        let r = rec.select(&sel).unwrap();
        assert_eq!(r.labels, vec!["LASI", "LKNE"]);
        assert_eq!(
            r.samples,
            vec![
                Some([3.0, 0.0, 0.0]),
                Some([5.0, 0.0, 0.0]),
                Some([6.0, 0.0, 0.0]),
                Some([8.0, 0.0, 0.0])
            ]
        );
        assert_eq!(
            r.dropped,
            vec![("RASI".to_string(), "excluded by --exclude".to_string())]
        );
        assert_eq!(parse_frames("..10").unwrap(), (1, 10));
        assert!(
            parse_frames("5..2").is_err()
                && parse_frames("0..2").is_err()
                && parse_frames("x").is_err()
        );
        assert!(rec
            .select(&Selection {
                frames: Some((9, 10)),
                ..Selection::default()
            })
            .is_err());
    }
}
