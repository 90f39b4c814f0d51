//! Pictures of a model: the skeleton over the steady pose (two views) and the relationship
//! classes (histograms of the ranges with the fitted mixture and the thresholds), as SVG, and
//! an HTML report holding both with the tree and the warnings.
//!
//! Written as plain SVG text: plotters, the usual crate, needs a font backend (system fonts
//! through font-kit, or a font file shipped with the tool) to lay out any chart with text,
//! and these pictures are only dots, lines, rectangles and labels.

use crate::formats::recording::Recording;
use crate::infer::document::{GmmJson, ModelJson};
use crate::infer::joints::pose_at;
use crate::report::tree::tree_text;
use fbm_nostd::params::Domain;
use fbm_nostd::ranges::PairRanges;
use fbm_nostd::{pair_at, pairs};
use std::fmt::Write as _;

/// Colours of the segments, in turn (a qualitative palette readable on white).
const PALETTE: [&str; 12] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#bcbd22", "#7f7f7f", "#393b79", "#637939",
];

const VIEW_W: f32 = 420.0;
const VIEW_H: f32 = 520.0;
const MARGIN: f32 = 24.0;

/// The escape of `s` for SVG/HTML text.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Position of every model marker at the steady frame; a marker missing there takes its
/// nearest frame in time (as the core fills the steady pose).
fn steady_pose(model: &ModelJson, rec: &Recording) -> Vec<Option<[f32; 3]>> {
    let pose = pose_at(rec, model.steady_frame as usize);
    model
        .markers
        .iter()
        .map(|l| rec.labels.iter().position(|x| x == l).and_then(|k| pose[k]))
        .collect()
}

/// Index of the up axis and its sign from the model's `+y`-style name.
fn up_axis(model: &ModelJson) -> (usize, f32) {
    let name = model.axis.up.as_str();
    let sign = if name.starts_with('-') { -1.0 } else { 1.0 };
    let axis = match name.trim_start_matches(['+', '-']) {
        "x" => 0,
        "y" => 1,
        _ => 2,
    };
    (axis, sign)
}

/// Two horizontal unit directions: the widest spread of the pose first, then across it.
fn horizontal_axes(points: &[[f32; 3]], up: usize) -> [[f32; 3]; 2] {
    let (i, j) = ((up + 1) % 3, (up + 2) % 3);
    let n = points.len().max(1) as f32;
    let (mi, mj) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[i] / n, b + p[j] / n));
    let (mut sii, mut sjj, mut sij) = (0.0f32, 0.0f32, 0.0f32);
    for p in points {
        let (di, dj) = (p[i] - mi, p[j] - mj);
        sii += di * di;
        sjj += dj * dj;
        sij += di * dj;
    }
    // Principal direction of the 2 × 2 covariance.
    let angle = 0.5 * (2.0 * sij).atan2(sii - sjj);
    let mut first = [0.0; 3];
    first[i] = angle.cos();
    first[j] = angle.sin();
    let mut second = [0.0; 3];
    second[i] = -angle.sin();
    second[j] = angle.cos();
    [first, second]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Maps model coordinates (horizontal, up) into one view's pixels, same scale on both axes.
struct Frame {
    x0: f32,
    y0: f32,
    scale: f32,
    left: f32,
}

impl Frame {
    fn fit(points: &[(f32, f32)], left: f32) -> Self {
        let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
        for &(x, y) in points {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let span = ((hi.0 - lo.0) / (VIEW_W - 2.0 * MARGIN))
            .max((hi.1 - lo.1) / (VIEW_H - 3.0 * MARGIN))
            .max(1e-3);
        let scale = 1.0 / span;
        Self {
            x0: 0.5 * (lo.0 + hi.0) - 0.5 * (VIEW_W - 2.0 * MARGIN) / scale,
            y0: hi.1,
            scale,
            left,
        }
    }

    fn px(&self, (x, y): (f32, f32)) -> (f32, f32) {
        (
            self.left + MARGIN + (x - self.x0) * self.scale,
            2.0 * MARGIN + (self.y0 - y) * self.scale,
        )
    }
}

/// The skeleton over the steady pose, seen along each horizontal direction in turn.
pub fn skeleton_svg(model: &ModelJson, rec: &Recording) -> String {
    let pose = steady_pose(model, rec);
    let (up, sign) = up_axis(model);
    let known: Vec<[f32; 3]> = pose.iter().flatten().copied().collect();
    let axes = horizontal_axes(&known, up);
    let seg_of = segment_of(model);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"9\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        w = 2.0 * VIEW_W,
        h = VIEW_H
    );
    for (v, axis) in axes.iter().enumerate() {
        let flat: Vec<Option<(f32, f32)>> = pose
            .iter()
            .map(|p| p.map(|p| (dot(p, *axis), sign * p[up])))
            .collect();
        let joints: Vec<Option<(f32, f32)>> = model
            .segments
            .iter()
            .map(|g| {
                g.joint
                    .as_ref()
                    .map(|j| (dot(j.centre, *axis), sign * j.centre[up]))
            })
            .collect();
        let all: Vec<(f32, f32)> = flat.iter().chain(&joints).flatten().copied().collect();
        let f = Frame::fit(&all, v as f32 * VIEW_W);
        let _ = writeln!(
            s,
            "<text x=\"{:.0}\" y=\"16\" font-size=\"12\">{} view (up {})</text>",
            f.left + MARGIN,
            ["widest", "across"][v],
            esc(&model.axis.up)
        );
        draw_view(&mut s, model, &flat, &seg_of, &f);
        draw_joints(&mut s, model, &flat, &joints, &f);
    }
    s.push_str("</svg>\n");
    s
}

/// Segment index of every model marker (`None` for markers in no segment).
fn segment_of(model: &ModelJson) -> Vec<Option<usize>> {
    model
        .markers
        .iter()
        .map(|l| model.segments.iter().position(|g| g.markers.contains(l)))
        .collect()
}

/// Centroid of a segment's markers in one view.
fn centroid(model: &ModelJson, seg: usize, flat: &[Option<(f32, f32)>]) -> Option<(f32, f32)> {
    let pts: Vec<(f32, f32)> = model.segments[seg]
        .markers
        .iter()
        .filter_map(|l| model.markers.iter().position(|x| x == l))
        .filter_map(|k| flat[k])
        .collect();
    let n = pts.len() as f32;
    (n > 0.0).then(|| {
        let (x, y) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        (x / n, y / n)
    })
}

fn draw_view(
    s: &mut String,
    model: &ModelJson,
    flat: &[Option<(f32, f32)>],
    seg_of: &[Option<usize>],
    f: &Frame,
) {
    let centres: Vec<Option<(f32, f32)>> = (0..model.segments.len())
        .map(|g| centroid(model, g, flat).map(|c| f.px(c)))
        .collect();
    // Parent links (through the joint centre where there is one: drawn by draw_joints), then
    // each marker tied to its segment's centre, then the markers.
    for (g, seg) in model.segments.iter().enumerate() {
        if seg.joint.is_some() {
            continue;
        }
        if let (Some(p), Some(a)) = (seg.parent, centres[g]) {
            if let Some(Some(b)) = centres.get(p as usize) {
                let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#444\" stroke-width=\"3\" stroke-opacity=\"0.6\"/>", a.0, a.1, b.0, b.1);
            }
        }
    }
    for (k, p) in flat.iter().enumerate() {
        let (Some(p), Some(g)) = (p, seg_of[k]) else {
            continue;
        };
        if let Some(c) = centres[g] {
            let q = f.px(*p);
            let colour = PALETTE[g % PALETTE.len()];
            let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{colour}\" stroke-width=\"1\"/>", q.0, q.1, c.0, c.1);
        }
    }
    for (k, p) in flat.iter().enumerate() {
        let Some(p) = p else { continue };
        let q = f.px(*p);
        let colour = seg_of[k].map_or("#bbbbbb", |g| PALETTE[g % PALETTE.len()]);
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"{colour}\"><title>{}</title></circle>\n<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#333\">{}</text>",
            q.0,
            q.1,
            esc(&model.markers[k]),
            q.0 + 5.0,
            q.1 - 3.0,
            esc(crate::report::tree::short_label(&model.markers[k]))
        );
    }
}

/// The values a relationship's mixture was fitted to: the ranges of pairs of markers the
/// model used, in the fit's domain.
fn fitted_values(model: &ModelJson, ranges: &[PairRanges], coherence: bool) -> Vec<f32> {
    let m = model.markers.len();
    let used: Vec<bool> = model
        .markers
        .iter()
        .map(|l| !model.excluded.iter().any(|e| &e.marker == l))
        .collect();
    let log = model.params.gmm_domain == Domain::Log;
    (0..pairs(m).min(ranges.len()))
        .filter_map(|k| {
            let (a, b) = pair_at(m, k);
            let r = if coherence { ranges[k].c } else { ranges[k].e };
            (used[a] && used[b] && r.is_finite() && r >= 0.05).then_some(r)
        })
        .map(|r| if log { r.ln() } else { r })
        .collect()
}

const PLOT_W: f32 = 560.0;
const PLOT_H: f32 = 220.0;

/// Histogram of the fitted values with the mixture's components and the threshold.
fn classes_panel(s: &mut String, top: f32, title: &str, v: &[f32], g: &GmmJson, t: f32) {
    let log = g.domain == Domain::Log;
    let tx = if log { t.max(1e-6).ln() } else { t };
    let (lo, hi) = v
        .iter()
        .chain(std::iter::once(&tx))
        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let (lo, hi) = (
        lo - 0.05 * (hi - lo).max(1e-3),
        hi + 0.05 * (hi - lo).max(1e-3),
    );
    let bins = 48usize;
    let width = (hi - lo) / bins as f32;
    let mut count = vec![0usize; bins];
    for &x in v {
        count[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let n = v.len().max(1) as f32;
    let density = |x: f32, k: usize| {
        let z = (x - g.means[k]) / g.sds[k];
        g.weights[k] * (-0.5 * z * z).exp() / (g.sds[k] * (2.0 * std::f32::consts::PI).sqrt())
    };
    let curve: Vec<f32> = (0..=200)
        .map(|i| lo + (hi - lo) * i as f32 / 200.0)
        .map(|x| (0..g.means.len()).map(|k| density(x, k)).sum())
        .collect();
    let peak = count
        .iter()
        .map(|&c| c as f32 / (n * width))
        .chain(curve.iter().copied())
        .fold(1e-9f32, f32::max);
    let (left, base) = (50.0, top + PLOT_H);
    let xp = |x: f32| left + (x - lo) / (hi - lo) * PLOT_W;
    let yp = |d: f32| base - d / peak * (PLOT_H - 20.0);
    let _ = writeln!(
        s,
        "<text x=\"{left}\" y=\"{:.0}\" font-size=\"12\">{}</text>",
        top + 12.0,
        esc(title)
    );
    for (b, &c) in count.iter().enumerate() {
        let x = lo + b as f32 * width;
        let y = yp(c as f32 / (n * width));
        let _ = writeln!(
            s,
            "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#9ecae1\"/>",
            xp(x),
            (xp(x + width) - xp(x) - 0.5).max(0.5),
            base - y
        );
    }
    for k in 0..g.means.len() {
        let pts: String = (0..=200)
            .map(|i| lo + (hi - lo) * i as f32 / 200.0)
            .map(|x| format!("{:.1},{:.1} ", xp(x), yp(density(x, k))))
            .collect();
        let colour = PALETTE[k % PALETTE.len()];
        let _ = writeln!(
            s,
            "<polyline points=\"{pts}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>"
        );
    }
    let x = xp(tx);
    let _ = writeln!(s, "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{base:.1}\" stroke=\"black\" stroke-dasharray=\"4 3\"/>\n<text x=\"{:.1}\" y=\"{:.1}\">threshold {t:.2} mm</text>", top + 16.0, x + 4.0, top + 28.0);
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{base}\" x2=\"{:.0}\" y2=\"{base}\" stroke=\"#333\"/>",
        left + PLOT_W
    );
    for i in 0..=4 {
        let x = lo + (hi - lo) * i as f32 / 4.0;
        let label = if log { x.exp() } else { x };
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{label:.1}</text>",
            xp(x),
            base + 14.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"end\">mm{}</text>",
        left + PLOT_W,
        base + 28.0,
        if log { " (log scale)" } else { "" }
    );
}

/// The relationship classes: R^E and R^C histograms with the fitted mixtures and thresholds.
pub fn classes_svg(model: &ModelJson, ranges: &[PairRanges]) -> String {
    let h = 2.0 * (PLOT_H + 60.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"10\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        w = PLOT_W + 80.0
    );
    let e = fitted_values(model, ranges, false);
    let c = fitted_values(model, ranges, true);
    let te = format!("R^E (range of distance), {} pairs", e.len());
    let tc = format!("R^C (range of coherence), {} pairs", c.len());
    classes_panel(
        &mut s,
        10.0,
        &te,
        &e,
        &model.gmm.range_e,
        model.thresholds.range_e,
    );
    classes_panel(
        &mut s,
        PLOT_H + 70.0,
        &tc,
        &c,
        &model.gmm.range_c,
        model.thresholds.range_c,
    );
    s.push_str("</svg>\n");
    s
}

/// One HTML page: the tree, the warnings and both pictures.
pub fn report_html(model: &ModelJson, rec: &Recording, ranges: &[PairRanges]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>fbm: {f}</title>\n<style>body{{font-family:sans-serif;margin:2em}}pre{{background:#f6f6f6;padding:1em}}</style></head><body>\n<h1>{f}</h1>\n<h2>Segments</h2>\n<pre>{tree}</pre>\n",
        f = esc(&model.source.file),
        tree = esc(&tree_text(model))
    );
    let _ = writeln!(
        s,
        "<h2>Skeleton over the steady pose (frame {})</h2>\n{}",
        model.steady_frame + 1,
        skeleton_svg(model, rec)
    );
    let _ = writeln!(
        s,
        "<h2>Relationship classes</h2>\n{}",
        classes_svg(model, ranges)
    );
    s.push_str("</body></html>\n");
    s
}

/// Bones from each parent's centre through the joint centre to the child's centre, and the
/// joint centres as white diamonds named `J<child id>`.
fn draw_joints(
    s: &mut String,
    model: &ModelJson,
    flat: &[Option<(f32, f32)>],
    joints: &[Option<(f32, f32)>],
    f: &Frame,
) {
    for (g, seg) in model.segments.iter().enumerate() {
        let (Some(p), Some(j)) = (seg.parent, joints[g]) else {
            continue;
        };
        let j = f.px(j);
        for end in [centroid(model, p as usize, flat), centroid(model, g, flat)]
            .into_iter()
            .flatten()
        {
            let e = f.px(end);
            let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#444\" stroke-width=\"3\" stroke-opacity=\"0.6\"/>", j.0, j.1, e.0, e.1);
        }
    }
    for (g, j) in joints.iter().enumerate() {
        let Some(j) = j else { continue };
        let (x, y) = f.px(*j);
        let _ = writeln!(
            s,
            "<path d=\"M{:.1} {:.1} l5 5 l-5 5 l-5 -5 z\" fill=\"white\" stroke=\"black\" stroke-width=\"1.2\"><title>J{g}: joint of segment {g}</title></path>\n<text x=\"{:.1}\" y=\"{:.1}\" font-weight=\"bold\" fill=\"black\">J{g}</text>",
            x,
            y - 5.0,
            x + 7.0,
            y + 11.0
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_horizontal_direction_follows_the_spread() {
        // Points spread along x (up = y): the first direction is ±x, the second ±z.
        let pts = [[-100.0, 0.0, 1.0], [100.0, 5.0, -1.0], [0.0, 10.0, 0.0]];
        let [a, b] = horizontal_axes(&pts, 1);
        assert!(a[0].abs() > 0.99 && a[1] == 0.0, "{a:?}");
        assert!(b[2].abs() > 0.99 && b[1] == 0.0, "{b:?}");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(esc("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
