//! Segment colours that stay distinct for many segments: every picture and the viewer take
//! segment `g`'s colour from here, so a segment has one colour everywhere.
//!
//! The first ten are Tableau 10 (the qualitative palette readers know); from the eleventh on,
//! hues step by the golden angle (137.5°, so no two neighbours in the sequence are close) on
//! three rings of lightness and saturation, which keeps 40 and more segments apart.

/// Tableau 10, readable on white.
const FIRST: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];

/// Lightness and saturation rings the golden-angle hues cycle through.
const RINGS: [(f64, f64); 3] = [(0.42, 0.75), (0.62, 0.65), (0.30, 0.55)];

/// Colour of segment `g`, as `#rrggbb`.
pub fn colour(g: usize) -> String {
    if let Some(c) = FIRST.get(g) {
        return (*c).to_string();
    }
    let k = g - FIRST.len();
    let hue = (k as f64 * 137.507_764 + 20.0) % 360.0;
    let (l, s) = RINGS[k % RINGS.len()];
    let [r, gr, b] = hsl(hue, s, l);
    format!("#{r:02x}{gr:02x}{b:02x}")
}

/// Grey of markers in no segment.
pub const UNUSED: &str = "#b0b0b0";

/// HSL (hue in degrees, saturation and lightness in 0–1) as 8-bit RGB.
fn hsl(h: f64, s: f64, l: f64) -> [u8; 3] {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    [r, g, b].map(|v| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb(c: &str) -> [f64; 3] {
        let v = u32::from_str_radix(&c[1..], 16).unwrap();
        [(v >> 16) as f64, ((v >> 8) & 255) as f64, (v & 255) as f64]
    }

    #[test]
    fn forty_segments_get_forty_distinct_colours() {
        let c: Vec<[f64; 3]> = (0..40).map(|g| rgb(&colour(g))).collect();
        let mut closest = f64::MAX;
        for i in 0..40 {
            for j in 0..i {
                let d: f64 = (0..3)
                    .map(|k| (c[i][k] - c[j][k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                closest = closest.min(d);
            }
        }
        // In 8-bit RGB; 20 is a difference anyone sees side by side.
        assert!(closest > 20.0, "closest pair of colours {closest:.1} apart");
    }

    #[test]
    fn hsl_matches_known_colours() {
        assert_eq!(hsl(0.0, 1.0, 0.5), [255, 0, 0]);
        assert_eq!(hsl(120.0, 1.0, 0.5), [0, 255, 0]);
        assert_eq!(hsl(240.0, 1.0, 0.25), [0, 0, 128]);
    }
}
