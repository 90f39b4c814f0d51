//! The in-memory recording every reader produces: labels, rate, frames × markers in mm.

use fbm_nostd::params::SignedAxis;

/// The first `n` of `labels`, comma-separated, with `, …` when there are more: how messages
/// name a recording's markers.
pub fn some_labels(labels: &[String], n: usize) -> String {
    let shown: Vec<&str> = labels.iter().take(n).map(String::as_str).collect();
    let more = if labels.len() > n { ", …" } else { "" };
    format!("{}{more}", shown.join(", "))
}

/// Whether a marker pattern matches `label`, as written or without its subject prefix
/// (`R*` selects `Derrick:RASI`, as the tree shows it `RASI`).
fn matches(p: &glob::Pattern, label: &str) -> bool {
    p.matches(label) || p.matches(short_label(label))
}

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
    /// An up axis the file stated but its frames contradict ([`crate::formats::upaxis`]), and
    /// how: not taken, named in the model's `up_source`.
    pub declared_up_set_aside: Option<(SignedAxis, Contradiction)>,
    /// How many recordings were pooled into this one (1: a file read alone).
    pub pooled: usize,
}

/// How a recording's frames contradict the up axis its file declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contradiction {
    /// It would lay an upright body flat (the body is far longer along the format's own up).
    Flat,
    /// It points down: the floor (the steady lowest markers) is at its top end.
    UpsideDown,
}

impl Recording {
    /// The runs of frames where `channel` is present (`present`) or missing, in order.
    pub fn runs(&self, channel: usize, present: bool) -> Vec<std::ops::Range<usize>> {
        let n = self.frames();
        let mut out = Vec::new();
        let mut start = None;
        for f in 0..=n {
            let here = f < n && self.frame(f)[channel].is_some() == present;
            match (here, start) {
                (true, None) => start = Some(f),
                (false, Some(s)) => {
                    out.push(s..f);
                    start = None;
                }
                _ => {}
            }
        }
        out
    }

    /// A recording of these channels (labels and samples) with the rest of `self` (rate,
    /// axes, units, frame numbers), nothing dropped, renamed or damaged: what a command that
    /// builds new channels from a recording writes.
    pub fn with_channels(&self, labels: Vec<String>, samples: Vec<Option<[f32; 3]>>) -> Recording {
        Recording {
            labels,
            samples,
            dropped: Vec::new(),
            renamed: Vec::new(),
            warnings: Vec::new(),
            ..self.clone()
        }
    }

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
            pooled: 1,
        }
    }

    /// Sets the file's declared up axis aside (its frames contradict it, as `why` says).
    pub fn set_declared_up_aside(&mut self, why: Contradiction) {
        self.declared_up_set_aside = self.declared_up.take().map(|a| (a, why));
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
    /// First and last frame, inclusive: counted from 1, or the file's own numbers.
    pub frames: Option<Frames>,
}

/// A range of frames, first and last inclusive, either counted from 1 (the recording's
/// first frame is 1 whatever the file numbers it) or by the frame numbers the file itself
/// gives (`fbm info` shows them; a trimmed C3D or TRC often starts at hundreds or more).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    /// First frame.
    pub first: usize,
    /// Last frame (`usize::MAX`: to the end).
    pub last: usize,
    /// Whether `first` and `last` are the file's own frame numbers (`--frames @A..B`).
    pub file_numbers: bool,
}

impl Frames {
    /// Frames `first..=last` counted from 1.
    pub const fn counted(first: usize, last: usize) -> Self {
        Frames {
            first,
            last,
            file_numbers: false,
        }
    }

    /// As the user wrote it: `A..B`, or `@A..B` for the file's numbers.
    pub fn shown(&self) -> String {
        let end = if self.last == usize::MAX {
            String::new()
        } else {
            self.last.to_string()
        };
        let at = if self.file_numbers { "@" } else { "" };
        format!("{at}{}..{end}", self.first)
    }

    /// The 1-based counted range of a recording whose first frame the file numbers
    /// `first_frame`, with `n` frames (`Err`: the sentence why the range holds none of them).
    fn counted_in(&self, first_frame: u32, n: usize) -> crate::error::Result<(usize, usize)> {
        let numbers = file_numbers(first_frame, n);
        if !self.file_numbers {
            if self.first > n {
                crate::bail!(
                    "--frames {} starts at frame {} but the recording has {n} frames (counted from 1{})",
                    self.shown(),
                    self.first,
                    match first_frame {
                        1 => String::new(),
                        _ => format!(
                            "; the file numbers them {numbers}: give --frames @A..B to select by those numbers"
                        ),
                    }
                );
            }
            return Ok((self.first, self.last));
        }
        let f = first_frame as usize;
        let last_number = f + n.max(1) - 1;
        if self.first > last_number || self.last < f {
            crate::bail!(
                "--frames {}: the file numbers its frames {numbers}, so the range holds none of them (without @, --frames counts from 1)",
                self.shown()
            );
        }
        let a = self.first.max(f) - f + 1;
        let b = self.last.saturating_sub(f).saturating_add(1);
        Ok((a, b))
    }
}

/// `F–L`: the file's numbers of a recording's `n` frames from `first_frame`.
pub fn file_numbers(first_frame: u32, n: usize) -> String {
    let f = first_frame as usize;
    format!("{f}–{}", f + n.max(1) - 1)
}

/// Parses `A..B` (counted from 1, inclusive; either side may be left out) or `@A..B` (the
/// file's own frame numbers, as `fbm info` shows them).
pub fn parse_frames(s: &str) -> crate::error::Result<Frames> {
    let t = s.trim();
    let (file_numbers, t) = match t.strip_prefix('@') {
        Some(rest) => (true, rest),
        None => (false, t),
    };
    let (a, b) = t.split_once("..").ok_or_else(|| {
        crate::err!(
            "--frames `{s}`: expected A..B (counted from 1, e.g. 100..2500) or @A..B (the file's own frame numbers, as fbm info shows them)"
        )
    })?;
    let num = |x: &str, d: usize| -> crate::error::Result<usize> {
        if x.trim().is_empty() {
            Ok(d)
        } else {
            x.trim()
                .parse()
                .map_err(|_| crate::err!("--frames `{s}`: `{x}` is not a frame number"))
        }
    };
    let (a, b) = (
        num(a, if file_numbers { 0 } else { 1 })?,
        num(b, usize::MAX)?,
    );
    if a > b {
        crate::bail!("--frames `{s}`: A must not exceed B");
    }
    if a == 0 && !file_numbers {
        crate::bail!(
            "--frames `{s}`: without @ frames are counted from 1 (the recording's first frame is 1); @A..B takes the file's own numbers"
        );
    }
    Ok(Frames {
        first: a,
        last: b,
        file_numbers,
    })
}

impl Recording {
    /// The recording restricted to `sel`; markers left out are listed in `dropped`.
    pub fn select(&self, sel: &Selection) -> crate::error::Result<Recording> {
        Ok(self.take(&self.plan(sel, self.frames())?))
    }

    /// The recording restricted to `plan` (of this recording's labels and frames).
    pub fn take(&self, plan: &Plan) -> Recording {
        let mut samples = Vec::with_capacity((plan.end - plan.first) * plan.cols.len());
        for f in plan.first..plan.end {
            let frame = self.frame(f);
            samples.extend(plan.cols.iter().map(|&c| frame[c]));
        }
        self.selected(plan, samples)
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
            if !keep_p.is_empty() && !keep_p.iter().any(|p| matches(p, l)) {
                dropped.push((l.clone(), "not selected by --markers".into()));
            } else if drop_p.iter().any(|p| matches(p, l)) {
                dropped.push((l.clone(), "excluded by --exclude".into()));
            } else {
                cols.push(i);
            }
        }
        let warnings: Vec<String> = [
            self.unmatched(&sel.markers, &keep_p, "--markers"),
            self.unmatched(&sel.exclude, &drop_p, "--exclude"),
        ]
        .into_iter()
        .flatten()
        .collect();
        let (a, b) = match &sel.frames {
            Some(r) => r.counted_in(self.first_frame, n)?,
            None => (1, n),
        };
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
            crate::bail!(
                "no marker is left by --markers {} --exclude {}; the recording's labels are {}",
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
                some_labels(&self.labels, 8)
            );
        }
        if a == 0 || b < a {
            crate::bail!(
                "--frames {a}..{b}: frames are counted from 1 and the range must not end before it starts"
            );
        }
        Ok(Plan {
            cols,
            dropped,
            first: a - 1,
            end: b.min(n),
            warnings,
        })
    }

    /// The sentence naming the patterns of `flag` that match no label (a typo, or a marker
    /// this recording does not have), or nothing. When none of `--markers` matches, the
    /// selection is refused instead ([`Recording::plan`]).
    fn unmatched(
        &self,
        written: &[String],
        patterns: &[glob::Pattern],
        flag: &str,
    ) -> Option<String> {
        let none: Vec<&str> = written
            .iter()
            .zip(patterns)
            .filter(|(_, p)| !self.labels.iter().any(|l| matches(p, l)))
            .map(|(w, _)| w.as_str())
            .collect();
        if none.is_empty() {
            return None;
        }
        Some(format!(
            "{flag} {}: {} no marker of this recording (its labels are {}); check the spelling (patterns are globs: * and ?, not regular expressions)",
            none.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", "),
            if none.len() == 1 { "matches" } else { "match" },
            some_labels(&self.labels, 8)
        ))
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
            warnings: self
                .warnings
                .iter()
                .chain(&plan.warnings)
                .cloned()
                .collect(),
            declared_up: self.declared_up,
            declared_up_set_aside: self.declared_up_set_aside,
            pooled: self.pooled,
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
    /// The selection's own warnings: patterns that matched no label.
    pub warnings: Vec<String>,
}

impl Plan {
    /// The plan with its warnings naming the file `name`.
    pub fn named(mut self, name: &str) -> Plan {
        for w in &mut self.warnings {
            *w = format!("{name}: {w}");
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_match_labels_with_or_without_their_subject_prefix() {
        let rec = Recording::new(
            vec![
                "Derrick:RASI".into(),
                "Derrick:LASI".into(),
                "Derrick:RKNE".into(),
            ],
            100.0,
            (0..6).map(|i| Some([i as f32, 0.0, 0.0])).collect(),
            SignedAxis::Z,
        );
        let sel = Selection {
            markers: vec!["R*".into()],
            exclude: vec!["Derrick:*KNE".into()],
            frames: None,
        };
        let r = rec.select(&sel).unwrap();
        assert_eq!(r.labels, vec!["Derrick:RASI"]);
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    }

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
            frames: Some(Frames::counted(2, 3)),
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
        assert_eq!(parse_frames("..10").unwrap(), Frames::counted(1, 10));
        assert!(
            parse_frames("5..2").is_err()
                && parse_frames("0..2").is_err()
                && parse_frames("x").is_err()
        );
        assert!(rec
            .select(&Selection {
                frames: Some(Frames::counted(9, 10)),
                ..Selection::default()
            })
            .is_err());
    }

    #[test]
    fn frames_by_count_or_by_the_files_numbers() {
        let mut rec = Recording::new(
            vec!["A".into()],
            100.0,
            (0..10).map(|i| Some([i as f32, 0.0, 0.0])).collect(),
            SignedAxis::Z,
        );
        rec.first_frame = 701;
        let pick = |s: &str| {
            rec.select(&Selection {
                frames: Some(parse_frames(s).unwrap()),
                ..Selection::default()
            })
        };
        // Counted from 1: the third and fourth frames, numbered 703 and 704 by the file.
        let r = pick("3..4").unwrap();
        assert_eq!((r.samples[0], r.first_frame), (Some([2.0, 0.0, 0.0]), 703));
        // The file's numbers: the same frames.
        assert_eq!(pick("@703..704").unwrap(), r);
        assert_eq!(pick("@..702").unwrap().frames(), 2);
        assert_eq!(pick("@709..").unwrap().frames(), 2);
        assert_eq!(pick("@600..701").unwrap().frames(), 1);
        // Out of the file: each says the numbering it used and the other one.
        let e = pick("@3..4").unwrap_err().to_string();
        assert!(
            e.contains("numbers its frames 701–710") && e.contains("without @"),
            "{e}"
        );
        let e = pick("703..704").unwrap_err().to_string();
        assert!(
            e.contains("has 10 frames (counted from 1") && e.contains("@A..B"),
            "{e}"
        );
        assert!(parse_frames("@0..5").is_ok() && parse_frames("0..5").is_err());
        assert_eq!(parse_frames("@5..").unwrap().shown(), "@5..");
    }
}
