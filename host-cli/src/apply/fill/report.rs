//! A filled recording and its report (`fbm-fill/1`): every gap, how much of it was filled,
//! and why the rest was not; what `fbm fill --report` writes and `fbm.fill` returns.

use super::{gaps, Gap, Method};
use crate::apply::artefacts::ArtefactJson;
use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use serde::{Deserialize, Serialize};

/// `format` of the report.
pub const FORMAT: &str = "fbm-fill/1";

/// One gap of the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GapJson {
    /// The marker's label.
    pub marker: String,
    /// First missing frame, in the file's numbering.
    pub first_frame: u32,
    /// Last missing frame, in the file's numbering.
    pub last_frame: u32,
    /// Missing frames.
    pub frames: usize,
    /// Samples filled.
    pub filled: usize,
    /// Why the rest were not filled, when some were not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<String>,
}

/// The report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FillReport {
    /// Always [`FORMAT`].
    pub format: String,
    /// The recording.
    pub source: String,
    /// `auto`, `rigid`, `r2` or `linear`.
    pub method: String,
    /// Every gap, marker by marker, in frame order (after the artefacts were repaired).
    pub gaps: Vec<GapJson>,
    /// The artefacts found before filling, in frame order.
    #[serde(default)]
    pub artefacts: Vec<ArtefactJson>,
    /// Markers the trial lacks or never sees, carried in from a subject learnt from the other
    /// trials of a pooled set (`fbm fill --subject`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub carried: Vec<super::subject::CarriedJson>,
}

impl Method {
    /// The method's name in options and reports.
    pub fn key(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Rigid => "rigid",
            Method::R2 => "r2",
            Method::Linear => "linear",
        }
    }

    /// The method named `key` ([`Method::key`]).
    pub fn by_key(key: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.key() == key)
    }
}

/// `rec` (named `source`) filled by `method` with the joint centres of `model`, gaps longer
/// than `max_gap` frames left missing, and the report.
pub fn fill_recording(
    rec: &Recording,
    model: Option<&HostModel>,
    method: Method,
    max_gap: Option<usize>,
    source: &str,
) -> crate::error::Result<(Recording, FillReport)> {
    let mut out = super::fill_with(rec, model, method)?;
    let found = gaps(rec);
    let m = rec.markers();
    let long = |g: &Gap| max_gap.is_some_and(|l| g.end - g.start > l);
    for g in found.iter().filter(|g| long(g)) {
        for f in g.start..g.end {
            out.samples[f * m + g.marker] = None;
        }
    }
    let report = FillReport {
        format: FORMAT.into(),
        source: source.into(),
        method: method.key().into(),
        gaps: found
            .iter()
            .map(|g| gap_json(rec, &out, g, long(g), method))
            .collect(),
        artefacts: Vec::new(),
        carried: Vec::new(),
    };
    Ok((out, report))
}

/// Gap `g` of `rec` as filled in `out`.
fn gap_json(rec: &Recording, out: &Recording, g: &Gap, too_long: bool, method: Method) -> GapJson {
    let m = rec.markers();
    let filled = (g.start..g.end)
        .filter(|&f| out.samples[f * m + g.marker].is_some())
        .count();
    let frames = g.end - g.start;
    let left = if too_long {
        Some("longer than the longest gap to fill (--max-gap)".into())
    } else {
        (filled < frames).then(|| reason(method, rec, g).into())
    };
    GapJson {
        marker: rec.labels[g.marker].clone(),
        first_frame: rec.first_frame + g.start as u32,
        last_frame: rec.first_frame + g.end as u32 - 1,
        frames,
        filled,
        left,
    }
}

/// Why (some of) gap `g` got no prediction from `method`.
fn reason(method: Method, rec: &Recording, g: &Gap) -> &'static str {
    let at_end = g.start == 0 || g.end >= rec.frames();
    let end_frame = if g.start == 0 { 0 } else { rec.frames() - 1 };
    let seen = rec.frame(end_frame).iter().filter(|s| s.is_some()).count();
    if at_end && seen < 3 {
        return "at an end of the recording where fewer than 3 markers are seen";
    }
    match method {
        Method::Linear if at_end => "at an end of the recording: nothing to interpolate to",
        Method::Linear => "no sample on one side",
        Method::Rigid => {
            "fewer than 3 of its rigid partners are present on a side of the gap and through it"
        }
        Method::Auto | Method::R2 => {
            "fewer than 3 of its rigid partners are present through the gap, and the other markers have too few complete frames to learn from"
        }
    }
}

/// The report as text: the artefacts, the totals, then one line per gap not wholly filled
/// (the first ten).
pub fn summary(r: &FillReport) -> String {
    let all: usize = r.gaps.iter().map(|g| g.frames).sum();
    let done: usize = r.gaps.iter().map(|g| g.filled).sum();
    let mut t = artefact_lines(&r.artefacts);
    for c in &r.carried {
        t +=
            &format!(
            "{} {} carried in from the subject by {}: placed in {} frames, {} left to the fill\n",
            c.marker,
            if c.added { "(not in the trial)" } else { "(never seen in the trial)" },
            crate::recording::some_labels(&c.partners, 4),
            c.frames,
            c.missing
        );
    }
    t += &format!(
        "{} gaps, {all} missing samples, {done} filled ({}):\n",
        r.gaps.len(),
        r.method
    );
    let short: Vec<&GapJson> = r.gaps.iter().filter(|g| g.filled < g.frames).collect();
    for g in short.iter().take(SHOWN) {
        t += &format!(
            "  {} frames {}–{}: {} of {} filled ({})\n",
            g.marker,
            g.first_frame,
            g.last_frame,
            g.filled,
            g.frames,
            g.left.as_deref().unwrap_or("")
        );
    }
    if short.len() > SHOWN {
        t += &format!(
            "  … {} more gaps not wholly filled in --report\n",
            short.len() - SHOWN
        );
    }
    t
}

/// The artefacts as text: counts by kind, then the first [`SHOWN`] of them.
fn artefact_lines(found: &[ArtefactJson]) -> String {
    if found.is_empty() {
        return String::new();
    }
    use crate::apply::artefacts::Kind;
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let kinds: Vec<String> = [
        (Kind::Spike, "spike", "spikes"),
        (Kind::Outlier, "outlier", "outliers"),
        (Kind::Swap, "swap", "swaps"),
        (Kind::Moved, "moved marker", "moved markers"),
    ]
    .iter()
    .map(|&(k, one, many)| (found.iter().filter(|a| a.kind == k).count(), one, many))
    .filter(|c| c.0 > 0)
    .map(|(n, one, many)| plural(n, one, many))
    .collect();
    let mut t = format!(
        "{} ({}):\n",
        plural(found.len(), "artefact", "artefacts"),
        kinds.join(", ")
    );
    for a in found.iter().filter(|a| a.kind != Kind::Spike).take(SHOWN) {
        let frames = match a.first_frame == a.last_frame {
            true => format!("frame {}", a.first_frame),
            false => format!("frames {}–{}", a.first_frame, a.last_frame),
        };
        t += &format!(
            "  {} {} {frames}, {:.1} mm off its rigid pattern: {}\n",
            a.kind.name(),
            a.markers.join(" ↔ "),
            a.size_mm,
            a.repair
        );
    }
    let rest = found.iter().filter(|a| a.kind != Kind::Spike).count();
    if rest > SHOWN {
        t += &format!("  … {} more in --report\n", rest - SHOWN);
    }
    t
}

/// Artefacts and gaps not wholly filled listed by [`summary`], at most.
const SHOWN: usize = 10;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_lists_the_first_gaps_not_filled_and_counts_the_rest() {
        let gap = |k: u32| GapJson {
            marker: format!("M{k}"),
            first_frame: 10 * k,
            last_frame: 10 * k + 4,
            frames: 5,
            filled: 0,
            left: Some("why".into()),
        };
        let r = FillReport {
            format: FORMAT.into(),
            source: "x".into(),
            method: "auto".into(),
            gaps: (0..15).map(gap).collect(),
            artefacts: Vec::new(),
            carried: Vec::new(),
        };
        let t = summary(&r);
        assert!(
            t.starts_with("15 gaps, 75 missing samples, 0 filled (auto):\n"),
            "{t}"
        );
        assert_eq!(
            t.lines().filter(|l| l.contains("of 5 filled")).count(),
            SHOWN
        );
        assert!(
            t.contains("… 5 more gaps not wholly filled in --report"),
            "{t}"
        );
    }
}
