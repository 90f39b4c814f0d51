//! A marker missing for a whole trial of a pooled set (issue 22): carried in from the
//! subject learnt from the other trials (`fbm-subject/1`). In every frame where at least
//! three of its pattern's partners are there, the marker is put where they carry it (Kabsch
//! of the pattern's shape); where they are not, it stays missing.

use crate::infer::subject::Subject;
use crate::recording::{short_label, Recording};
use serde::{Deserialize, Serialize};

/// A marker carried in from the subject.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CarriedJson {
    /// The marker.
    pub marker: String,
    /// Whether the trial lacked its channel (added) or had it empty.
    pub added: bool,
    /// Frames it was placed in.
    pub frames: usize,
    /// Frames it stayed missing in (fewer than three partners there).
    pub missing: usize,
    /// The partners that carried it.
    pub partners: Vec<String>,
}

/// `rec` with every subject marker it lacks, or never sees, carried in from its partners;
/// and what was carried.
pub fn carry_in(rec: &Recording, subject: &Subject) -> (Recording, Vec<CarriedJson>) {
    let column = |l: &str| {
        rec.labels
            .iter()
            .position(|x| x == l || short_label(x) == short_label(l))
    };
    let of_subject: Vec<Option<usize>> = subject.markers.iter().map(|l| column(l)).collect();
    let never_seen = |c: usize| rec.iter_frames().all(|row| row[c].is_none());
    let mut out = rec.clone();
    let mut carried = Vec::new();
    for (l, label) in subject.markers.iter().enumerate() {
        let Some(p) = subject.patterns[l].as_ref() else {
            continue;
        };
        if of_subject[l].is_some_and(|c| !never_seen(c)) {
            continue;
        }
        let placed: Vec<Option<[f32; 3]>> = rec
            .iter_frames()
            .map(|row| {
                p.carry(1.0, |j| {
                    of_subject.get(j).copied().flatten().and_then(|c| row[c])
                })
            })
            .collect();
        let frames = placed.iter().filter(|x| x.is_some()).count();
        let added = of_subject[l].is_none();
        let target = match of_subject[l] {
            Some(c) => c,
            None => {
                out = add_column(&out, label);
                out.markers() - 1
            }
        };
        let m = out.markers();
        for (f, x) in placed.iter().enumerate() {
            out.samples[f * m + target] = *x;
        }
        carried.push(CarriedJson {
            marker: label.clone(),
            added,
            frames,
            missing: rec.frames() - frames,
            partners: p
                .partners
                .iter()
                .map(|&j| subject.markers[j].clone())
                .collect(),
        });
    }
    (out, carried)
}

/// `rec` with an empty column `label` after its others.
fn add_column(rec: &Recording, label: &str) -> Recording {
    let m = rec.markers();
    let mut labels = rec.labels.clone();
    labels.push(label.to_string());
    let samples = rec
        .iter_frames()
        .flat_map(|row| {
            row.iter()
                .copied()
                .chain(std::iter::once(None))
                .collect::<Vec<_>>()
        })
        .collect();
    debug_assert_eq!(labels.len(), m + 1);
    Recording {
        labels,
        samples,
        ..rec.clone()
    }
}
