//! The readable tree of a model: segments indented under their parents, then the excluded
//! markers and the warnings (what `fbm infer` prints).

use crate::infer::document::ModelJson;
use fbm_nostd::params::Domain;
use std::fmt::Write as _;

pub use crate::recording::short_label;

/// The subject prefix every marker label shares, if any (`Derrick:`).
fn common_prefix(m: &ModelJson) -> Option<&str> {
    let first = m.markers.first()?.rsplit_once(':')?.0;
    m.markers
        .iter()
        .all(|l| l.rsplit_once(':').is_some_and(|(p, _)| p == first))
        .then_some(first)
}

/// The readable tree: segments indented under their parents.
pub fn tree_text(m: &ModelJson) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} markers, {} frames at {} Hz, {} segments (T_R = {:.2} mm, T_C = {:.2} mm, {} GMM)",
        m.source.file,
        m.source.markers,
        m.source.frames,
        m.source.rate,
        m.segments.len(),
        m.thresholds.range_e,
        m.thresholds.range_c,
        match m.params.gmm_domain {
            Domain::Linear => "linear",
            Domain::Log => "log",
        }
    );
    if let Some(p) = common_prefix(m) {
        let _ = writeln!(s, "  (labels shown without their subject prefix `{p}:`)");
    }
    let short = |v: &[String]| -> String {
        v.iter()
            .map(|l| short_label(l))
            .collect::<Vec<_>>()
            .join(" ")
    };
    // Iterative depth-first walk (bounded by the number of segments).
    let mut stack: Vec<(u16, usize)> = m
        .segments
        .iter()
        .filter(|x| x.parent.is_none())
        .map(|x| (x.id, 0))
        .collect();
    let mut guard = 0;
    while let Some((id, depth)) = stack.pop() {
        guard += 1;
        if guard > m.segments.len() {
            break;
        }
        let seg = &m.segments[id as usize];
        let ext = if seg.extended.is_empty() {
            String::new()
        } else {
            format!("  (+ {})", short(&seg.extended))
        };
        let mut notes = Vec::new();
        if let Some(c) = seg.confidence {
            notes.push(format!("confidence {c:.2}"));
        }
        let notes = if notes.is_empty() {
            String::new()
        } else {
            format!("  [{}]", notes.join(", "))
        };
        let _ = writeln!(
            s,
            "{}[{}] {}{}{}",
            "  ".repeat(depth + 1),
            seg.id,
            short(&seg.markers),
            ext,
            notes
        );
        for c in m.segments.iter().rev().filter(|x| x.parent == Some(id)) {
            stack.push((c.id, depth + 1));
        }
    }
    if m.segments.iter().any(|g| !g.extended.is_empty()) {
        let _ = writeln!(
            s,
            "  (+ …): markers of the parent segment that also move with this one (its extended set)"
        );
    }
    for e in &m.excluded {
        let _ = writeln!(s, "  excluded: {} ({})", e.marker, e.reason);
    }
    for w in &m.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}
