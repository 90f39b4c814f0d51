//! The paper's figures of a model, as SVG drawn with `plotters`: the relationship matrices
//! R^E and R^C as heat maps with the segments' boundaries (paper Fig. 3), and each measure's
//! histogram with the four fitted components, their sum, μ1, o(g1, g2) and the threshold
//! (Fig. 4). Text is written as SVG `<text>` (plotters' SVG backend needs no font).

use crate::infer::document::{GmmJson, ModelJson};
use crate::report::palette;
use crate::report::render::printable;
use crate::report::tree::short_label;
use fbm_nostd::params::Domain;
use fbm_nostd::ranges::PairRanges;
use fbm_nostd::{pair_at, pair_of, pairs};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Which relationship.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// R^E, the range of the distance.
    Distance,
    /// R^C, the range of the coherence.
    Coherence,
}

impl Measure {
    fn of(self, r: &PairRanges) -> f32 {
        match self {
            Measure::Distance => r.e,
            Measure::Coherence => r.c,
        }
    }

    fn title(self) -> &'static str {
        match self {
            Measure::Distance => "R^E, range of distance",
            Measure::Coherence => "R^C, range of coherence",
        }
    }

    fn gmm(self, model: &ModelJson) -> &GmmJson {
        match self {
            Measure::Distance => &model.gmm.range_e,
            Measure::Coherence => &model.gmm.range_c,
        }
    }

    fn threshold(self, model: &ModelJson) -> f32 {
        match self {
            Measure::Distance => model.thresholds.range_e,
            Measure::Coherence => model.thresholds.range_c,
        }
    }
}

/// The markers in the matrices' order: segment by segment (ids in cluster order, seeded in
/// TDCB order), each segment's markers in TDCB order; and where each segment starts.
fn matrix_order(model: &ModelJson) -> (Vec<usize>, Vec<usize>) {
    let mut order = Vec::new();
    let mut starts = Vec::new();
    for s in &model.segments {
        starts.push(order.len());
        order.extend(
            s.markers
                .iter()
                .filter_map(|l| model.markers.iter().position(|x| x == l)),
        );
    }
    (order, starts)
}

const CELL_AREA: u32 = 520;
const LABELS: u32 = 64;
const BAR: u32 = 70;

/// Both relationship matrices side by side (paper Fig. 3).
pub fn matrices_svg(model: &ModelJson, ranges: &[PairRanges]) -> String {
    let w = 2 * (CELL_AREA + LABELS + BAR) + 20;
    let h = CELL_AREA + 80;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(w / 2);
        for (area, m) in [(left, Measure::Distance), (right, Measure::Coherence)] {
            let _ = matrix(&area, model, ranges, m);
        }
        let _ = root.present();
    }
    s
}

type Drawn = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// One heat map: log colour of the range in mm, segment boundaries, a colour bar.
fn matrix(
    area: &DrawingArea<SVGBackend, Shift>,
    model: &ModelJson,
    ranges: &[PairRanges],
    m: Measure,
) -> Drawn {
    let (order, starts) = matrix_order(model);
    let n = order.len().max(1);
    let markers = model.markers.len();
    let value = |i: usize, j: usize| -> Option<f32> {
        (i != j)
            .then(|| ranges.get(pair_of(markers, order[i], order[j])))
            .flatten()
            .map(|r| m.of(r))
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    let (lo, hi) = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter_map(|(i, j)| value(i, j))
        .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let (llo, lhi) = (lo.max(0.01).log10(), hi.max(0.02).log10());
    let colour = |v: f32| {
        let t = ((v.max(0.01).log10() - llo) / (lhi - llo).max(1e-6)).clamp(0.0, 1.0);
        ViridisRGB::get_color(t)
    };
    let title = format!("{} (mm, log colour), {} markers", m.title(), order.len());
    area.draw(&Text::new(
        title,
        (LABELS as i32, 8),
        ("sans-serif", 15).into_font(),
    ))?;
    let cell = CELL_AREA as f32 / n as f32;
    let at = |i: usize| LABELS as i32 + (i as f32 * cell).round() as i32;
    let top = |i: usize| 34 + (i as f32 * cell).round() as i32;
    for i in 0..n {
        for j in 0..n {
            let fill = match value(i, j) {
                Some(v) => colour(v).filled(),
                None if i == j => WHITE.filled(),
                None => RGBColor(200, 200, 200).filled(),
            };
            area.draw(&Rectangle::new(
                [(at(j), top(i)), (at(j + 1), top(i + 1))],
                fill,
            ))?;
        }
    }
    // Segment boundaries and ids.
    let font = ("sans-serif", (cell * 0.9).clamp(5.0, 11.0) as u32).into_font();
    for (g, &s) in starts.iter().enumerate() {
        let e = starts.get(g + 1).copied().unwrap_or(n);
        if e == s {
            continue;
        }
        let style = ShapeStyle::from(&BLACK).stroke_width(1);
        area.draw(&Rectangle::new([(at(s), top(s)), (at(e), top(e))], style))?;
        let c = palette::colour(g);
        let rgb = hex(&c);
        area.draw(&Rectangle::new(
            [(at(s), top(n) + 3), (at(e), top(n) + 9)],
            rgb.filled(),
        ))?;
        area.draw(&Text::new(
            format!("S{g}"),
            ((at(s) + at(e)) / 2, top(n) + 11),
            font.clone()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    // Marker labels down the left side.
    for (i, &k) in order.iter().enumerate() {
        area.draw(&Text::new(
            printable(short_label(&model.markers[k])),
            (LABELS as i32 - 4, (top(i) + top(i + 1)) / 2),
            TextStyle::from(font.clone()).pos(Pos::new(HPos::Right, VPos::Center)),
        ))?;
    }
    colour_bar(area, (at(n) + 16, top(0)), (llo, lhi))
}

/// A vertical colour bar from 10^lo to 10^hi mm at `(x, y)`.
fn colour_bar(
    area: &DrawingArea<SVGBackend, Shift>,
    (x, y): (i32, i32),
    (lo, hi): (f32, f32),
) -> Drawn {
    let h = CELL_AREA as i32;
    for k in 0..h {
        let t = 1.0 - k as f32 / h as f32;
        let c = ViridisRGB::get_color(t);
        area.draw(&Rectangle::new(
            [(x, y + k), (x + 14, y + k + 1)],
            c.filled(),
        ))?;
    }
    let font = ("sans-serif", 11).into_font();
    for tick in 0..=4 {
        let l = lo + (hi - lo) * tick as f32 / 4.0;
        let ty = y + h - (h as f32 * tick as f32 / 4.0) as i32;
        let v = 10f32.powf(l);
        area.draw(&Text::new(
            number(v),
            (x + 18, ty),
            TextStyle::from(font.clone()).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    area.draw(&Text::new("mm", (x, y - 14), font))
}

/// A readable number: two decimals below 10, one below 100, whole numbers above.
fn number(v: f32) -> String {
    if v >= 1.0 && v == v.round() {
        format!("{v:.0}")
    } else if v < 10.0 {
        format!("{v:.2}")
    } else if v < 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.0}")
    }
}

/// `#rrggbb` as a colour.
fn hex(c: &str) -> RGBColor {
    let v = u32::from_str_radix(c.trim_start_matches('#'), 16).unwrap_or(0);
    RGBColor((v >> 16) as u8, (v >> 8) as u8, v as u8)
}

/// The values a relationship's mixture was fitted to, in the fit's domain, as the core takes
/// them: the finite ranges of pairs of used markers (R^E from
/// [`fbm_nostd::infer::MIN_MEASURED_RANGE`] up; every R^C), logarithms floored at 10⁻⁶ of
/// their median as `threshold::relationship` floors them.
pub fn fitted_values(model: &ModelJson, ranges: &[PairRanges], m: Measure) -> Vec<f32> {
    let n = model.markers.len();
    let used: Vec<bool> = model
        .markers
        .iter()
        .map(|l| !model.excluded.iter().any(|e| &e.marker == l))
        .collect();
    let least = match m {
        Measure::Distance => fbm_nostd::infer::MIN_MEASURED_RANGE,
        Measure::Coherence => f32::MIN,
    };
    let mut v: Vec<f32> = (0..pairs(n).min(ranges.len()))
        .filter_map(|k| {
            let (a, b) = pair_at(n, k);
            let r = m.of(&ranges[k]);
            (used[a] && used[b] && r.is_finite() && r >= least).then_some(r)
        })
        .collect();
    if model.params.gmm_domain == Domain::Log && !v.is_empty() {
        let mut sorted = v.clone();
        sorted.sort_unstable_by(f32::total_cmp);
        let median =
            fbm_nostd::ranges::percentile_type7(sorted.len() as u32, 0.5, |i| sorted[i as usize]);
        let floor = (1e-6 * median).max(1e-12);
        for x in &mut v {
            *x = x.max(floor).ln();
        }
    }
    v
}

const HIST_W: u32 = 760;
const HIST_H: u32 = 330;

/// Both measures' histograms with the mixture and the thresholds (paper Fig. 4).
pub fn classes_svg(model: &ModelJson, ranges: &[PairRanges]) -> String {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (HIST_W, 2 * HIST_H)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (upper, lower) = root.split_vertically(HIST_H);
        for (area, m) in [(upper, Measure::Distance), (lower, Measure::Coherence)] {
            let v = fitted_values(model, ranges, m);
            let _ = histogram(&area, &v, m.gmm(model), m.threshold(model), m);
        }
        let _ = root.present();
    }
    s
}

/// The weighted density of component `k` of `g` at `x`.
fn density(g: &GmmJson, k: usize, x: f32) -> f32 {
    let z = (x - g.means[k]) / g.sds[k];
    g.weights[k] * (-0.5 * z * z).exp() / (g.sds[k] * (2.0 * std::f32::consts::PI).sqrt())
}

/// One measure: the histogram of `v` (density), each component, the sum, and the lines.
fn histogram(
    area: &DrawingArea<SVGBackend, Shift>,
    v: &[f32],
    g: &GmmJson,
    t: f32,
    m: Measure,
) -> Result<(), Box<dyn std::error::Error>> {
    let log = g.domain == Domain::Log;
    let to = |mm: f32| if log { mm.max(1e-6).ln() } else { mm };
    let lines = [
        ("μ1", g.means.first().copied().unwrap_or(0.0), BLUE.mix(0.8)),
        ("o(g1,g2)", to(g.o12), RGBColor(230, 120, 0).mix(1.0)),
        ("threshold", to(t), RED.mix(1.0)),
    ];
    let (mut lo, mut hi) = v
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    for (_, x, _) in &lines {
        lo = lo.min(*x);
        hi = hi.max(*x);
    }
    if lo > hi {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.04 * (hi - lo).max(1e-3);
    let (lo, hi) = (lo - pad, hi + pad);
    let bins = 60usize;
    let width = (hi - lo) / bins as f32;
    let mut count = vec![0usize; bins];
    for &x in v {
        count[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let n = v.len().max(1) as f32;
    let xs: Vec<f32> = (0..=300)
        .map(|i| lo + (hi - lo) * i as f32 / 300.0)
        .collect();
    let sum: Vec<f32> = xs
        .iter()
        .map(|&x| (0..g.means.len()).map(|k| density(g, k, x)).sum())
        .collect();
    let peak = count
        .iter()
        .map(|&c| c as f32 / (n * width))
        .chain(sum.iter().copied())
        .fold(1e-9f32, f32::max)
        * 1.08;
    let caption = format!(
        "{}: {} pairs, {} GMM",
        m.title(),
        v.len(),
        if log { "log-domain" } else { "linear" },
    );
    // Values are in the fit's domain; the axis is in mm (log-scaled for a log-domain fit).
    let mm = |x: f32| if log { x.exp() } else { x };
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(caption, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(34)
        .y_label_area_size(52);
    let mix = Mixture {
        count: &count,
        bins: (lo, width, n),
        g,
        xs: &xs,
        sum: &sum,
        lines: &lines,
        peak,
        log,
    };
    if log {
        mix.draw(builder.build_cartesian_2d((mm(lo)..mm(hi)).log_scale(), 0f32..peak)?)
    } else {
        mix.draw(builder.build_cartesian_2d(lo..hi, 0f32..peak)?)
    }
}

/// What one measure's chart shows, in the fit's domain.
struct Mixture<'m> {
    /// Histogram counts.
    count: &'m [usize],
    /// The first bin's start, the bin width and the number of values.
    bins: (f32, f32, f32),
    g: &'m GmmJson,
    /// Where the curves are evaluated, and the mixture's sum there.
    xs: &'m [f32],
    sum: &'m [f32],
    /// μ1, o(g1, g2) and the threshold.
    lines: &'m [(&'m str, f32, RGBAColor)],
    peak: f32,
    log: bool,
}

impl Mixture<'_> {
    /// Draws the histogram, the components, their sum and the lines on `chart` (x in mm).
    fn draw<'a, 'b: 'a, X>(
        &self,
        mut chart: ChartContext<
            'a,
            SVGBackend<'b>,
            Cartesian2d<X, plotters::coord::types::RangedCoordf32>,
        >,
    ) -> Result<(), Box<dyn std::error::Error>>
    where
        X: Ranged<ValueType = f32> + plotters::coord::ranged1d::ValueFormatter<f32>,
    {
        let log = self.log;
        let mm = |x: f32| if log { x.exp() } else { x };
        let (lo, width, n) = self.bins;
        let (g, xs, sum, peak) = (self.g, self.xs, self.sum, self.peak);
        let x_desc = if log {
            "range (mm, log scale)"
        } else {
            "range (mm)"
        };
        let count = self.count;
        let lines = self.lines;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(10)
            .x_label_formatter(&|x| number(*x))
            .y_desc("density")
            .x_desc(x_desc)
            .draw()?;
        chart.draw_series(count.iter().enumerate().map(|(b, &c)| {
            let x = lo + b as f32 * width;
            Rectangle::new(
                [(mm(x), 0.0), (mm(x + width * 0.95), c as f32 / (n * width))],
                RGBColor(190, 210, 230).filled(),
            )
        }))?;
        for k in 0..g.means.len() {
            let c = hex(&palette::colour(k));
            chart
                .draw_series(LineSeries::new(
                    xs.iter().map(|&x| (mm(x), density(g, k, x))),
                    c.stroke_width(2),
                ))?
                .label(format!("g{} (weight {:.2})", k + 1, g.weights[k]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        chart
            .draw_series(LineSeries::new(
                xs.iter().map(|&x| mm(x)).zip(sum.iter().copied()),
                BLACK.stroke_width(2),
            ))?
            .label("sum")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
        for &(name, x, c) in lines {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(mm(x), 0.0), (mm(x), peak)],
                    6,
                    4,
                    c.stroke_width(2),
                ))?
                .label(format!("{name} = {} mm", number(mm(x))))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 12))
            .draw()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(number(2.71), "2.71");
        assert_eq!(number(12.64), "12.6");
        assert_eq!(number(10.0), "10");
        assert_eq!(number(123.4), "123");
        assert_eq!(hex("#4e79a7"), RGBColor(0x4e, 0x79, 0xa7));
    }
}
