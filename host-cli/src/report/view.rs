//! `fbm view`: one self-contained HTML file that plays a recording in 3-D with its model
//! (markers coloured by segment, translucent hulls, the tree through the joint centres).
//!
//! The page is `view.html` (hand-written WebGL 1, no library: points, lines and triangles
//! are all it draws, so a 3-D engine would be most of the file for nothing it uses) with the
//! data in it as JSON. Positions are packed as 16-bit integers about the recording's centre
//! (one step = the largest extent ÷ 64 000, 0.16 mm for a 10 m volume; −32 768 = missing),
//! little-endian, base64url: 8 bytes a marker-frame in the file, 60 markers × 10 000 frames
//! in 4.8 MB. Frames are decimated only when asked (`--every N`).

use crate::apply::export;
use crate::apply::joints::{self, pose_at};
use crate::infer::document::ModelJson;
use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use crate::report::{hull, palette, tree::short_label};
use base64::Engine as _;
use serde_json::json;

/// The bits of `filled` (per sample of `rec`) of the frames kept, one per frame-marker in
/// the page's order, and how many are set.
fn filled_bits(filled: &[bool], frames: &[usize], m: usize) -> (Vec<u8>, usize) {
    let mut bits = vec![0u8; (frames.len() * m).div_ceil(8)];
    let mut count = 0;
    for (row, &f) in frames.iter().enumerate() {
        for i in 0..m {
            if filled.get(f * m + i).copied().unwrap_or(false) {
                let k = row * m + i;
                bits[k / 8] |= 1 << (k % 8);
                count += 1;
            }
        }
    }
    (bits, count)
}

/// The page, with `__FBM_DATA__` where the data goes.
const TEMPLATE: &str = include_str!("view.html");

/// The packed value of a missing sample.
const MISSING: i16 = i16::MIN;

/// Steps on each side of the centre the packing uses (of the 32 767 an `i16` has).
const HALF_STEPS: f32 = 32_000.0;

/// What the page shows.
pub struct View<'a> {
    /// The recording (selection applied).
    pub rec: &'a Recording,
    /// Its model.
    pub model: &'a ModelJson,
    /// `[frame][segment]` joint centre with the parent, where known.
    pub joints: Option<&'a [Vec<Option<[f32; 3]>>]>,
    /// Keep every `every`-th frame (1: all).
    pub every: usize,
    /// Per sample of `rec` (frame-major), whether it was filled (drawn hollow); `None`: none.
    pub filled: Option<&'a [bool]>,
}

/// The page of `doc` (with `model`, the core model it describes) over `rec`, the tree drawn
/// through joint centres fitted by `method` (none for a model of one segment), keeping every
/// `every`-th frame.
pub fn page(
    rec: &Recording,
    doc: &ModelJson,
    model: &HostModel,
    method: fbm_nostd::skeleton::Method,
    every: usize,
    filled: Option<&[bool]>,
) -> Page {
    let motion =
        joints::fit(model, rec, method).and_then(|mut sk| export::play(model, rec, &mut sk));
    let mut page = html(&View {
        rec,
        model: doc,
        joints: motion.as_ref().ok().map(|m| m.joints.as_slice()),
        every,
        filled,
    });
    page.no_joints = motion.err().map(|e| format!("{e:#}"));
    page
}

/// A page and what it could not show.
pub struct Page {
    /// The self-contained HTML.
    pub html: String,
    /// Present samples left out because they lie far beyond the bulk of the samples.
    pub outside: usize,
    /// Why the tree is drawn between segment centres only (no joint centres), if it is.
    pub no_joints: Option<String>,
}

/// The self-contained HTML page of `v`.
pub fn html(v: &View) -> Page {
    let data = data(v);
    let outside = data["outside"].as_u64().unwrap_or(0) as usize;
    // Inside <script>: no `</` can close it, and no `//` appears anywhere in the page.
    let data = data.to_string().replace('/', "\\/").replace('<', "\\u003c");
    Page {
        html: TEMPLATE.replace("__FBM_DATA__", &data),
        outside,
        no_joints: None,
    }
}

/// The page's data (the schema `view.html` reads).
fn data(v: &View) -> serde_json::Value {
    let (rec, model) = (v.rec, v.model);
    let every = v.every.max(1);
    let frames: Vec<usize> = (0..rec.frames()).step_by(every).collect();
    let m = rec.markers();
    let index = |l: &String| rec.labels.iter().position(|x| x == l);
    let joint_rows: Vec<&[Option<[f32; 3]>]> = match v.joints {
        Some(j) => frames
            .iter()
            .filter_map(|&f| j.get(f))
            .map(Vec::as_slice)
            .collect(),
        None => Vec::new(),
    };
    let all = frames
        .iter()
        .flat_map(|&f| rec.frame(f).iter())
        .chain(joint_rows.iter().flat_map(|r| r.iter()))
        .flatten();
    let pack = Packing::of(all);
    let mut positions = Vec::with_capacity(frames.len() * m * 6);
    let mut outside = 0;
    for &f in &frames {
        outside += pack.push(rec.frame(f), &mut positions);
    }
    let joints = (!joint_rows.is_empty()).then(|| {
        let mut out = Vec::with_capacity(joint_rows.len() * model.segments.len() * 6);
        for row in &joint_rows {
            pack.push(row, &mut out);
        }
        b64(&out)
    });
    let filled = v.filled.map(|f| filled_bits(f, &frames, m));
    let pose = pose_at(rec, model.steady_frame as usize);
    let segments: Vec<serde_json::Value> = model
        .segments
        .iter()
        .enumerate()
        .map(|(g, s)| {
            let members: Vec<usize> = s.markers.iter().filter_map(index).collect();
            let hull = segment_hull(&members, &pose);
            // Three or more markers on one line have no hull: the line's two ends.
            let line = (hull.is_empty() && members.len() >= 3)
                .then(|| segment_ends(&members, &pose))
                .flatten();
            json!({
                "id": g,
                "name": segment_name(&s.markers),
                "color": palette::colour(g),
                "markers": members,
                "parent": s.parent,
                "hull": hull,
                "line": line,
            })
        })
        .collect();
    json!({
        "title": model.source.file,
        "rate": rec.rate,
        "frames": frames.len(),
        "markers": m,
        "first_frame": rec.first_frame,
        "labels": rec.labels.iter().map(|l| short_label(l)).collect::<Vec<_>>(),
        "origin": pack.origin,
        "step": pack.step,
        "positions": b64(&positions),
        "up": up_vector(&model.axis.up),
        "segments": segments,
        "root": model.segments.iter().position(|s| s.parent.is_none()),
        "joints": joints,
        "decimated": every,
        "recording_frames": rec.frames(),
        "outside": outside,
        "filled": filled.as_ref().filter(|f| f.1 > 0).map(|f| b64(&f.0)),
        "filled_samples": filled.as_ref().map_or(0, |f| f.1),
    })
}

/// A segment's name in the legend: its first markers' short labels.
pub fn segment_name(markers: &[String]) -> String {
    let shown: Vec<&str> = markers.iter().take(3).map(|l| short_label(l)).collect();
    match markers.len() {
        0..=3 => shown.join(" "),
        n => format!("{} +{}", shown.join(" "), n - 3),
    }
}

/// The segment's markers that have a place in the steady pose, with it.
fn placed(members: &[usize], pose: &[Option<[f32; 3]>]) -> Vec<(usize, [f32; 3])> {
    members
        .iter()
        .filter_map(|&k| pose.get(k).copied().flatten().map(|p| (k, p)))
        .collect()
}

/// The hull of a segment's markers at the steady pose, as triangles of marker indices.
fn segment_hull(members: &[usize], pose: &[Option<[f32; 3]>]) -> Vec<[usize; 3]> {
    let placed = placed(members, pose);
    let points: Vec<[f32; 3]> = placed.iter().map(|&(_, p)| p).collect();
    hull::triangles(&points)
        .into_iter()
        .map(|t| t.map(|i| placed[i].0))
        .collect()
}

/// The two markers farthest apart of a segment's placed markers at the steady pose.
fn segment_ends(members: &[usize], pose: &[Option<[f32; 3]>]) -> Option<[usize; 2]> {
    let placed = placed(members, pose);
    let d = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>();
    let mut best: Option<(f32, [usize; 2])> = None;
    for (i, &(a, pa)) in placed.iter().enumerate() {
        for &(b, pb) in &placed[i + 1..] {
            if best.is_none_or(|(bd, _)| d(pa, pb) > bd) {
                best = Some((d(pa, pb), [a, b]));
            }
        }
    }
    best.map(|(_, e)| e)
}

/// The unit vector of a `+z`-style axis name (`+z` if unreadable).
fn up_vector(name: &str) -> [f32; 3] {
    name.parse()
        .unwrap_or(fbm_nostd::params::SignedAxis::Z)
        .vector()
}

/// Positions as 16-bit steps about a centre.
struct Packing {
    origin: [f32; 3],
    step: f32,
}

/// Share of samples at each end of an axis the packing's extent may leave out: a marker
/// thrown metres off for a few frames (a swap, a ghost) must not coarsen everyone's steps.
const TAIL: f64 = 0.001;

impl Packing {
    /// The packing that holds the bulk of `points`: per axis, the span between the 0.1 % and
    /// 99.9 % values widened by itself on each side, within the points' own extent. Samples
    /// beyond it are packed as missing ([`Packing::push`] counts them).
    fn of<'p>(points: impl Iterator<Item = &'p [f32; 3]>) -> Self {
        let mut axes: [Vec<f32>; 3] = Default::default();
        for p in points {
            for k in 0..3 {
                axes[k].push(p[k]);
            }
        }
        if axes[0].is_empty() {
            return Packing {
                origin: [0.0; 3],
                step: 1.0,
            };
        }
        let bounds = axes.map(|mut v| {
            let n = v.len();
            let at = |v: &mut Vec<f32>, q: f64| {
                let i = ((n - 1) as f64 * q).round() as usize;
                *v.select_nth_unstable_by(i, f32::total_cmp).1
            };
            let (lo, hi) = (at(&mut v, TAIL), at(&mut v, 1.0 - TAIL));
            let (min, max) = (at(&mut v, 0.0), at(&mut v, 1.0));
            let span = hi - lo;
            ((lo - span).max(min), (hi + span).min(max))
        });
        let extent = bounds.iter().map(|(lo, hi)| hi - lo).fold(0.0f32, f32::max);
        Packing {
            origin: bounds.map(|(lo, hi)| 0.5 * (lo + hi)),
            step: (0.5 * extent / HALF_STEPS).max(1e-4),
        }
    }

    /// Appends the packed `samples` (little-endian `i16` triples) to `out`; returns how many
    /// present samples lay beyond the packing and were packed as missing.
    fn push(&self, samples: &[Option<[f32; 3]>], out: &mut Vec<u8>) -> usize {
        let mut outside = 0;
        for s in samples {
            let q = s.map(|p| [0, 1, 2].map(|k| ((p[k] - self.origin[k]) / self.step).round()));
            let q = match q {
                Some(q) if q.iter().all(|v| v.abs() <= HALF_STEPS + 1.0) => q.map(|v| v as i16),
                Some(_) => {
                    outside += 1;
                    [MISSING; 3]
                }
                None => [MISSING; 3],
            };
            for v in q {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        outside
    }
}

/// base64url without padding: no `/` or `+` in the page.
fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_round_trips_within_half_a_step() {
        let pts = [
            [-5000.0, 0.0, 10.0],
            [5000.0, 1800.0, 2.5],
            [12.3, 456.7, 891.0],
        ];
        let p = Packing::of(pts.iter());
        let mut out = Vec::new();
        assert_eq!(p.push(&[Some(pts[2]), None], &mut out), 0);
        let q: Vec<i16> = out
            .chunks(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect();
        for k in 0..3 {
            let back = p.origin[k] + p.step * q[k] as f32;
            assert!(
                (back - pts[2][k]).abs() <= 0.5 * p.step + 1e-3,
                "{back} vs {}",
                pts[2][k]
            );
        }
        assert_eq!(&q[3..], &[MISSING; 3]);
        assert!(p.step < 0.16, "{}", p.step);
    }

    #[test]
    fn a_few_far_samples_neither_coarsen_the_packing_nor_are_drawn() {
        // 10 000 samples in a 2 m box, 5 of them thrown 200 m off.
        let mut pts: Vec<[f32; 3]> = (0..10_000)
            .map(|i| [(i % 100) as f32 * 20.0, (i / 100) as f32 * 20.0, 900.0])
            .collect();
        for p in pts.iter_mut().take(5) {
            p[0] = 2.0e5;
        }
        let p = Packing::of(pts.iter());
        // The bulk spans 2 m: steps of 2 × 2 m ÷ 64 000, not 200 m ÷ 64 000.
        assert!(p.step < 0.07, "step {} mm", p.step);
        let samples: Vec<Option<[f32; 3]>> = pts.iter().copied().map(Some).collect();
        assert_eq!(p.push(&samples, &mut Vec::new()), 5);
    }

    #[test]
    fn markers_on_a_line_are_drawn_end_to_end() {
        let pose = [
            Some([0.0, 0.0, 0.0]),
            Some([20.0, 0.0, 0.0]),
            Some([10.0, 0.0, 0.0]),
            None,
        ];
        assert!(segment_hull(&[0, 1, 2], &pose).is_empty());
        assert_eq!(segment_ends(&[0, 1, 2, 3], &pose), Some([0, 1]));
        assert_eq!(segment_ends(&[3], &pose), None);
    }

    #[test]
    fn filled_samples_are_one_bit_each_in_the_kept_frames() {
        // 3 frames of 3 markers; filled: frame 0 marker 2, frame 2 marker 0 and 1.
        let filled = [false, false, true, false, false, false, true, true, false];
        let (bits, n) = filled_bits(&filled, &[0, 1, 2], 3);
        assert_eq!((bits, n), (vec![0b1100_0100, 0], 3));
        // Every second frame kept: frames 0 and 2 are the page's rows 0 and 1.
        let (bits, n) = filled_bits(&filled, &[0, 2], 3);
        assert_eq!((bits, n), (vec![0b0001_1100], 3));
    }

    #[test]
    fn names_and_axes() {
        let l = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(segment_name(&l(&["S:A", "S:B"])), "A B");
        assert_eq!(segment_name(&l(&["A", "B", "C", "D", "E"])), "A B C +2");
        assert_eq!(up_vector("-y"), [0.0, -1.0, 0.0]);
        assert_eq!(b64(&[0xfb, 0xff]), "-_8");
    }
}
