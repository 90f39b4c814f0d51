//! The skeleton picture (`fbm render`, `--picture FILE.svg`): the model over the steady pose
//! in a frontal and a sagittal view, as SVG a reader can take in at a glance.
//!
//! - Segments in the palette's colours (distinct for 40 and more), each with a translucent
//!   hull of its markers in each view and a row in the legend (id, markers, parent).
//! - The tree: bones from each parent's centre through the joint centre (a diamond `J<id>`)
//!   to the child's centre; the root ringed.
//! - Labels without the subject prefix, placed where they overlap no other label or marker
//!   (one that finds no room is left out; every marker's full label shows on hover).
//! - A scale bar in each view.
//!
//! Which view is which: the horizontal direction in which the pose spreads widest is the
//! body's left–right axis when it stands (so the view across it is frontal), and its long
//! axis when that axis (the TDCB main axis PC1) lies horizontally, as a quadruped's does (so
//! that view is sagittal).

use crate::apply::joints::pose_at;
use crate::infer::document::ModelJson;
use crate::recording::Recording;
use crate::report::tree::short_label;
use crate::report::view::segment_name;
use crate::report::{hull, palette};
use std::fmt::Write as _;

const VIEW_W: f32 = 440.0;
const VIEW_H: f32 = 560.0;
const MARGIN: f32 = 28.0;
const LEGEND_W: f32 = 250.0;
const ROW: f32 = 15.0;
/// Label font size and the width of one of its characters (sans-serif, estimated).
const FONT: f32 = 9.0;
const CHAR_W: f32 = 5.2;

/// The escape of `s` for SVG/HTML text.
pub fn esc(s: &str) -> String {
    printable(s)
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The steady frame as the file numbers its frames (its first frame number on), within the
/// recording.
pub fn steady_number(model: &ModelJson, rec: &Recording) -> u64 {
    let last = rec.frames().saturating_sub(1) as u64;
    rec.first_frame as u64 + (model.steady_frame as u64).min(last)
}

/// `s` with each control character (not allowed in XML at all) as U+FFFD.
pub fn printable(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() && !matches!(c, '\t' | '\n') {
                '\u{fffd}'
            } else {
                c
            }
        })
        .collect()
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

/// Index of the up axis and its sign from the model's `+y`-style name (`+z` if unreadable).
fn up_axis(model: &ModelJson) -> (usize, f32) {
    let a = (model.axis.up.parse()).unwrap_or(fbm_nostd::params::SignedAxis::Z);
    (a.axis as usize, if a.negative { -1.0 } else { 1.0 })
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

/// Maps view coordinates (horizontal, up; mm) into one view's pixels, one scale for both.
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
        if lo.0 > hi.0 {
            (lo, hi) = ((0.0, 0.0), (1.0, 1.0));
        }
        let (w, h) = (VIEW_W - 2.0 * MARGIN, VIEW_H - 4.0 * MARGIN);
        let scale = 1.0 / ((hi.0 - lo.0) / w).max((hi.1 - lo.1) / h).max(1e-3);
        Self {
            x0: 0.5 * (lo.0 + hi.0) - 0.5 * w / scale,
            y0: 0.5 * (lo.1 + hi.1) + 0.5 * h / scale,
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

/// The picture of `model` over the steady pose of `rec`.
pub fn skeleton_svg(model: &ModelJson, rec: &Recording) -> String {
    let pose = steady_pose(model, rec);
    let (up, sign) = up_axis(model);
    let known: Vec<[f32; 3]> = pose.iter().flatten().copied().collect();
    let [widest, across] = horizontal_axes(&known, up);
    // (name, direction drawn left to right, direction looked along).
    let views = if lies_along(model.axis.pc1, up, widest) {
        [("sagittal", widest, across), ("frontal", across, widest)]
    } else {
        [("frontal", widest, across), ("sagittal", across, widest)]
    };
    let g = model.segments.len();
    let rows = g + 3;
    let columns = if rows as f32 * ROW + 60.0 > VIEW_H {
        2.0
    } else {
        1.0
    };
    let per_column = (rows as f32 / columns).ceil();
    let width = 2.0 * VIEW_W + columns * LEGEND_W;
    let height = VIEW_H.max(per_column * ROW + 70.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" font-family=\"sans-serif\" font-size=\"{FONT}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{MARGIN}\" y=\"18\" font-size=\"13\" font-weight=\"bold\">{} — {} segments, steady frame {}</text>\n",
        esc(&model.source.file),
        g,
        steady_number(model, rec)
    );
    let seg_of = segment_of(model);
    for (v, (name, right, along)) in views.iter().enumerate() {
        let flat: Vec<Option<(f32, f32)>> = pose
            .iter()
            .map(|p| p.map(|p| (dot(p, *right), sign * p[up])))
            .collect();
        let near = near_markers(&flat);
        // A joint centre far outside the markers (a failed fit, a hand-edited model) is left
        // out rather than shrinking the body to a dot.
        let joints: Vec<Option<(f32, f32)>> = model
            .segments
            .iter()
            .map(|s| {
                s.joint
                    .as_ref()
                    .map(|j| (dot(j.centre, *right), sign * j.centre[up]))
                    .filter(|&p| near(p))
            })
            .collect();
        let all: Vec<(f32, f32)> = flat.iter().chain(&joints).flatten().copied().collect();
        let f = Frame::fit(&all, v as f32 * VIEW_W);
        let _ = writeln!(
            s,
            "<g class=\"view\" data-view=\"{name}\">\n<text x=\"{:.0}\" y=\"40\" font-size=\"12\">{} view (looking along {}; up {})</text>",
            f.left + MARGIN,
            capitalised(name),
            axis_text(*along),
            esc(&model.axis.up)
        );
        let px: Vec<Option<(f32, f32)>> = flat.iter().map(|p| p.map(|p| f.px(p))).collect();
        let jpx: Vec<Option<(f32, f32)>> = joints.iter().map(|p| p.map(|p| f.px(p))).collect();
        draw_hulls(&mut s, model, &px);
        draw_bones(&mut s, model, &px, &jpx);
        draw_markers(&mut s, model, &px, &seg_of);
        draw_joints(&mut s, model, &jpx);
        draw_root(&mut s, model, &px);
        draw_labels(&mut s, model, &px, &jpx, f.left);
        draw_scale(&mut s, &f);
        s.push_str("</g>\n");
    }
    draw_legend(&mut s, model, 2.0 * VIEW_W, per_column as usize);
    s.push_str("</svg>\n");
    s
}

/// Whether a point lies within the markers' box widened by half its size on each side.
fn near_markers(flat: &[Option<(f32, f32)>]) -> impl Fn((f32, f32)) -> bool {
    let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
    for &(x, y) in flat.iter().flatten() {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let pad = 0.5 * (hi.0 - lo.0).max(hi.1 - lo.1).max(0.0);
    move |(x, y)| x >= lo.0 - pad && x <= hi.0 + pad && y >= lo.1 - pad && y <= hi.1 + pad
}

/// Whether the body's main axis `pc1` lies more horizontal than vertical (more than 45° from
/// `up`) and within 60° of `widest`.
fn lies_along(pc1: [f32; 3], up: usize, widest: [f32; 3]) -> bool {
    let vertical = pc1[up].abs();
    let horizontal = dot(pc1, widest).abs();
    let norm = dot(pc1, pc1).sqrt().max(1e-9);
    vertical / norm < std::f32::consts::FRAC_1_SQRT_2 && horizontal / norm > 0.5
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// A horizontal direction as the lab axes it mostly is, e.g. `+x` or `−0.71x +0.71y`.
fn axis_text(d: [f32; 3]) -> String {
    let names = ["x", "y", "z"];
    if let Some(k) = (0..3).find(|&k| d[k].abs() > 0.97) {
        return format!("{}{}", if d[k] < 0.0 { "−" } else { "+" }, names[k]);
    }
    (0..3)
        .filter(|&k| d[k].abs() > 0.01)
        .map(|k| format!("{:+.2}{}", d[k], names[k]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Segment index of every model marker (`None` for markers in no segment).
fn segment_of(model: &ModelJson) -> Vec<Option<usize>> {
    model
        .markers
        .iter()
        .map(|l| model.segments.iter().position(|g| g.markers.contains(l)))
        .collect()
}

/// The placed points of segment `g`'s markers.
fn members(model: &ModelJson, g: usize, px: &[Option<(f32, f32)>]) -> Vec<(f32, f32)> {
    model.segments[g]
        .markers
        .iter()
        .filter_map(|l| model.markers.iter().position(|x| x == l))
        .filter_map(|k| px[k])
        .collect()
}

/// Centre of segment `g`'s placed markers.
fn centre(model: &ModelJson, g: usize, px: &[Option<(f32, f32)>]) -> Option<(f32, f32)> {
    let pts = members(model, g, px);
    let n = pts.len() as f32;
    (n > 0.0).then(|| {
        let (x, y) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        (x / n, y / n)
    })
}

/// One translucent hull per segment of three or more markers.
fn draw_hulls(s: &mut String, model: &ModelJson, px: &[Option<(f32, f32)>]) {
    for g in 0..model.segments.len() {
        let pts = members(model, g, px);
        if pts.len() < 3 {
            continue;
        }
        let ring = outline(&pts);
        let points: String = ring
            .iter()
            .map(|&i| format!("{:.1},{:.1} ", pts[i].0, pts[i].1))
            .collect();
        let c = palette::colour(g);
        let _ = writeln!(s, "<polygon class=\"hull\" data-segment=\"{g}\" points=\"{}\" fill=\"{c}\" fill-opacity=\"0.18\" stroke=\"{c}\" stroke-opacity=\"0.7\" stroke-linejoin=\"round\"/>", points.trim_end());
    }
}

/// Indices of the convex outline of `p` in order; the two ends when they lie on a line.
fn outline(p: &[(f32, f32)]) -> Vec<usize> {
    let wide: Vec<(f64, f64)> = p.iter().map(|&(x, y)| (x as f64, y as f64)).collect();
    hull::outline(&wide)
}

/// Bones: parent centre → joint centre → child centre, or centre to centre without a joint.
fn draw_bones(
    s: &mut String,
    model: &ModelJson,
    px: &[Option<(f32, f32)>],
    joints: &[Option<(f32, f32)>],
) {
    for (g, seg) in model.segments.iter().enumerate() {
        let Some(p) = seg.parent else { continue };
        let (Some(a), Some(b)) = (centre(model, p as usize, px), centre(model, g, px)) else {
            continue;
        };
        let path = match joints[g] {
            Some(j) => vec![a, j, b],
            None => vec![a, b],
        };
        let points: String = path
            .iter()
            .map(|q| format!("{:.1},{:.1} ", q.0, q.1))
            .collect();
        let _ = writeln!(s, "<polyline class=\"bone\" data-segment=\"{g}\" points=\"{}\" fill=\"none\" stroke=\"#333\" stroke-width=\"2.5\" stroke-opacity=\"0.65\" stroke-linejoin=\"round\"/>", points.trim_end());
    }
}

fn draw_markers(
    s: &mut String,
    model: &ModelJson,
    px: &[Option<(f32, f32)>],
    seg_of: &[Option<usize>],
) {
    for (k, q) in px.iter().enumerate() {
        let Some(q) = q else { continue };
        let (colour, seg) = match seg_of[k] {
            Some(g) => (palette::colour(g), format!(" (S{g})")),
            None => (palette::UNUSED.to_string(), " (not used)".to_string()),
        };
        let _ = writeln!(
            s,
            "<circle class=\"marker\" cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"{colour}\" stroke=\"white\" stroke-width=\"0.8\"><title>{}{seg}</title></circle>",
            q.0,
            q.1,
            esc(&model.markers[k])
        );
    }
}

/// Joint centres as white diamonds.
fn draw_joints(s: &mut String, model: &ModelJson, joints: &[Option<(f32, f32)>]) {
    for (g, j) in joints.iter().enumerate() {
        let Some((x, y)) = j else { continue };
        let parent = model.segments[g]
            .parent
            .map_or(String::new(), |p| format!(" with S{p}"));
        let _ = writeln!(
            s,
            "<path class=\"joint\" d=\"M{x:.1} {:.1} l5 5 l-5 5 l-5 -5 z\" fill=\"white\" stroke=\"black\" stroke-width=\"1.2\"><title>J{g}: joint of S{g}{parent}</title></path>",
            y - 5.0
        );
    }
}

/// A ring round the root segment's centre.
fn draw_root(s: &mut String, model: &ModelJson, px: &[Option<(f32, f32)>]) {
    let Some(r) = model.segments.iter().position(|g| g.parent.is_none()) else {
        return;
    };
    let Some((x, y)) = centre(model, r, px) else {
        return;
    };
    let _ = writeln!(
        s,
        "<circle class=\"root\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"9\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"><title>root: S{r}</title></circle>"
    );
}

/// A box in pixels: left, top, right, bottom.
type Rect = (f32, f32, f32, f32);

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Labels beside their markers (and `J<id>` beside joints) where they overlap nothing.
fn draw_labels(
    s: &mut String,
    model: &ModelJson,
    px: &[Option<(f32, f32)>],
    joints: &[Option<(f32, f32)>],
    left: f32,
) {
    let dots: Vec<Rect> = px
        .iter()
        .chain(joints)
        .flatten()
        .map(|&(x, y)| (x - 4.0, y - 4.0, x + 4.0, y + 4.0))
        .collect();
    let mut taken: Vec<Rect> = Vec::new();
    if let Some((x, y)) = model
        .segments
        .iter()
        .position(|g| g.parent.is_none())
        .and_then(|r| centre(model, r, px))
    {
        taken.push((x - 10.0, y - 10.0, x + 10.0, y + 10.0));
    }
    let mut items: Vec<(String, (f32, f32), &str)> = Vec::new();
    for (g, j) in joints.iter().enumerate() {
        if let Some(q) = j {
            items.push((format!("J{g}"), *q, "joint-label"));
        }
    }
    for (k, q) in px.iter().enumerate() {
        if let Some(q) = q {
            items.push((short_label(&model.markers[k]).to_string(), *q, "label"));
        }
    }
    let (lo, hi) = (left + 2.0, left + VIEW_W - 2.0);
    for (text, (x, y), class) in items {
        let w = CHAR_W * text.chars().count() as f32;
        let h = FONT + 1.0;
        // Right, left, above, below; then the same farther out.
        let spots = [
            (6.0, -h / 2.0),
            (-6.0 - w, -h / 2.0),
            (-w / 2.0, -h - 5.0),
            (-w / 2.0, 5.0),
            (6.0, -h - 3.0),
            (6.0, 3.0),
            (-6.0 - w, -h - 3.0),
            (-6.0 - w, 3.0),
            (12.0, -h / 2.0),
            (-12.0 - w, -h / 2.0),
        ];
        let found = spots
            .iter()
            .map(|&(dx, dy)| (x + dx, y + dy, x + dx + w, y + dy + h))
            .find(|&b| {
                b.0 >= lo
                    && b.2 <= hi
                    && b.1 >= 44.0
                    && !taken.iter().any(|&t| overlaps(t, b))
                    && !dots.iter().any(|&d| overlaps(d, b))
            });
        let Some(b) = found else { continue };
        taken.push(b);
        let weight = if class == "joint-label" {
            " font-weight=\"bold\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<text class=\"{class}\" x=\"{:.1}\" y=\"{:.1}\" fill=\"#222\"{weight}>{}</text>",
            b.0,
            b.3 - 2.0,
            esc(&text)
        );
    }
}

/// A scale bar of a round length near a fifth of the view's width, bottom left.
fn draw_scale(s: &mut String, f: &Frame) {
    let target = 0.2 * (VIEW_W - 2.0 * MARGIN) / f.scale;
    let length = [
        10.0, 20.0, 50.0, 100.0, 200.0, 250.0, 500.0, 1000.0, 2000.0, 5000.0,
    ]
    .into_iter()
    .min_by(|a: &f32, b: &f32| {
        (a.ln() - target.ln())
            .abs()
            .total_cmp(&(b.ln() - target.ln()).abs())
    })
    .unwrap_or(100.0);
    let (x, y) = (f.left + MARGIN, VIEW_H - 18.0);
    let w = length * f.scale;
    let _ = writeln!(
        s,
        "<g class=\"scale\"><path d=\"M{x:.1} {:.1} v5 h{w:.1} v-5\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{length} mm</text></g>",
        y - 5.0,
        x + w / 2.0,
        y - 8.0
    );
}

/// The legend: one row per segment (colour, id, markers, parent), then the symbols.
fn draw_legend(s: &mut String, model: &ModelJson, left: f32, per_column: usize) {
    let _ = writeln!(
        s,
        "<g class=\"legend\">\n<text x=\"{:.0}\" y=\"40\" font-size=\"12\">Segments</text>",
        left + 10.0
    );
    let row = |i: usize| {
        let (c, r) = (i / per_column.max(1), i % per_column.max(1));
        (left + 10.0 + c as f32 * LEGEND_W, 56.0 + r as f32 * ROW)
    };
    for (g, seg) in model.segments.iter().enumerate() {
        let (x, y) = row(g);
        let parent = match seg.parent {
            Some(p) => format!("← S{p}"),
            None => "root".into(),
        };
        let _ = writeln!(
            s,
            "<g class=\"legend-row\" data-segment=\"{g}\"><rect x=\"{x:.0}\" y=\"{:.0}\" width=\"11\" height=\"11\" fill=\"{}\"/><text x=\"{:.0}\" y=\"{y:.0}\"><tspan font-weight=\"bold\">S{g}</tspan> {} ({}) {parent}</text></g>",
            y - 9.0,
            palette::colour(g),
            x + 16.0,
            esc(&segment_name(&seg.markers)),
            seg.markers.len()
        );
    }
    let n = model.segments.len();
    let (x, y) = row(n);
    let _ = writeln!(s, "<path d=\"M{:.0} {:.0} l5 5 l-5 5 l-5 -5 z\" fill=\"white\" stroke=\"black\"/><text x=\"{:.0}\" y=\"{y:.0}\">joint centre J&lt;id&gt; (with the parent)</text>", x + 5.0, y - 10.0, x + 16.0);
    let (x, y) = row(n + 1);
    let _ = writeln!(s, "<circle cx=\"{:.0}\" cy=\"{:.0}\" r=\"5\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/><text x=\"{:.0}\" y=\"{y:.0}\">root of the tree</text>", x + 5.0, y - 4.0, x + 16.0);
    let (x, y) = row(n + 2);
    let _ = writeln!(s, "<circle cx=\"{:.0}\" cy=\"{:.0}\" r=\"3.5\" fill=\"{}\"/><text x=\"{:.0}\" y=\"{y:.0}\">marker in no segment</text>\n</g>", x + 5.0, y - 4.0, palette::UNUSED, x + 16.0);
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
        assert_eq!(esc("L\u{1}KNE"), "L\u{fffd}KNE");
    }

    #[test]
    fn outlines_and_axes() {
        let sq = [
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (5.0, 5.0),
        ];
        let mut o = outline(&sq);
        o.sort();
        assert_eq!(o, vec![0, 1, 2, 3]);
        assert_eq!(outline(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).len(), 2);
        assert_eq!(axis_text([0.0, 0.0, -1.0]), "−z");
        assert_eq!(capitalised("frontal"), "Frontal");
        // A quadruped's main axis runs along its widest spread; a standing body's is up.
        assert!(lies_along([0.95, 0.0, 0.3], 2, [1.0, 0.0, 0.0]));
        assert!(!lies_along([0.1, 0.0, 0.99], 2, [1.0, 0.0, 0.0]));
    }
}
