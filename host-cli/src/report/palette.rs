//! Segment colours that stay distinct for many segments: every picture and the viewer take
//! segment `g`'s colour from here, so a segment has one colour everywhere.
//!
//! The first ten are Tableau 10 (the qualitative palette readers know). Each further colour
//! is the one of a grid of candidates (every 8-bit channel in steps of 32, none too light to
//! read on white, none so dark it reads as black) farthest in CIELAB from every colour
//! chosen before it: the greedy construction of Glasbey et al. (2007), deterministic, so 40
//! and more segments stay apart (closest two of 40: ΔE 25.8, as close as Tableau 10's own).

use std::sync::OnceLock;

/// Tableau 10, readable on white.
const FIRST: [[u8; 3]; 10] = [
    [0x4e, 0x79, 0xa7],
    [0xf2, 0x8e, 0x2b],
    [0xe1, 0x57, 0x59],
    [0x76, 0xb7, 0xb2],
    [0x59, 0xa1, 0x4f],
    [0xed, 0xc9, 0x48],
    [0xb0, 0x7a, 0xa1],
    [0xff, 0x9d, 0xa7],
    [0x9c, 0x75, 0x5f],
    [0xba, 0xb0, 0xac],
];

/// Colours made: enough for a model of every marker the host handles.
const COUNT: usize = 64;

/// Lightest CIELAB L* a segment colour may have (white is 100).
const MAX_LIGHTNESS: f64 = 85.0;

/// Darkest L* a segment colour may have: darker ones read as the black of bones and joints.
const MIN_LIGHTNESS: f64 = 30.0;

/// Colour of segment `g`, as `#rrggbb` (past the palette's end, its colours again).
pub fn colour(g: usize) -> String {
    let p = palette();
    let [r, gr, b] = p[g % p.len()];
    format!("#{r:02x}{gr:02x}{b:02x}")
}

/// Grey of markers in no segment.
pub const UNUSED: &str = "#b0b0b0";

/// The palette, made once.
fn palette() -> &'static [[u8; 3]] {
    static P: OnceLock<Vec<[u8; 3]>> = OnceLock::new();
    P.get_or_init(|| {
        let step = |k: usize| (k * 32).min(255) as u8;
        let candidates: Vec<([u8; 3], [f64; 3])> = (0..9 * 9 * 9)
            .map(|i| [step(i / 81), step(i / 9 % 9), step(i % 9)])
            .map(|c| (c, lab(c)))
            .filter(|(_, l)| (MIN_LIGHTNESS..=MAX_LIGHTNESS).contains(&l[0]))
            .collect();
        let mut chosen: Vec<[u8; 3]> = FIRST.to_vec();
        let mut nearest: Vec<f64> = candidates
            .iter()
            .map(|(_, l)| {
                FIRST
                    .iter()
                    .map(|&f| delta(*l, lab(f)))
                    .fold(f64::MAX, f64::min)
            })
            .collect();
        while chosen.len() < COUNT {
            // The farthest candidate; the first of equals, so the order is fixed.
            let (best, _) = nearest
                .iter()
                .enumerate()
                .fold(
                    (0, f64::MIN),
                    |(bi, bd), (i, &d)| if d > bd { (i, d) } else { (bi, bd) },
                );
            let (c, l) = candidates[best];
            chosen.push(c);
            for (n, (_, m)) in nearest.iter_mut().zip(&candidates) {
                *n = n.min(delta(*m, l));
            }
        }
        chosen
    })
}

/// CIE76 colour difference.
fn delta(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// sRGB (8-bit) to CIELAB under D65.
fn lab(c: [u8; 3]) -> [f64; 3] {
    let lin = |v: u8| {
        let v = v as f64 / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let (r, g, b) = (lin(c[0]), lin(c[1]), lin(c[2]));
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
    let f = |t: f64| {
        if t > 0.008856 {
            t.cbrt()
        } else {
            7.787 * t + 16.0 / 116.0
        }
    };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb(c: &str) -> [u8; 3] {
        let v = u32::from_str_radix(&c[1..], 16).unwrap();
        [(v >> 16) as u8, (v >> 8) as u8, v as u8]
    }

    #[test]
    fn forty_segments_get_forty_distinct_colours() {
        let c: Vec<[f64; 3]> = (0..40).map(|g| lab(rgb(&colour(g)))).collect();
        let mut closest = f64::MAX;
        for i in 0..40 {
            for j in 0..i {
                closest = closest.min(delta(c[i], c[j]));
            }
        }
        // CIE76 ΔE; about 2.3 is just noticeable, above 10 two colours read as different
        // (Tableau 10 itself has 25.9 between its closest two).
        assert!(closest > 20.0, "closest pair of colours ΔE {closest:.1}");
        assert!(
            c.iter().all(|l| l[0] <= MAX_LIGHTNESS + 1.0),
            "a colour too light for white"
        );
        assert_eq!(colour(0), "#4e79a7");
    }

    #[test]
    fn lab_of_known_colours() {
        let w = lab([255, 255, 255]);
        assert!(
            (w[0] - 100.0).abs() < 0.1 && w[1].abs() < 0.1 && w[2].abs() < 0.1,
            "{w:?}"
        );
        let r = lab([255, 0, 0]);
        assert!(
            (r[0] - 53.24).abs() < 0.1 && (r[1] - 80.09).abs() < 0.2,
            "{r:?}"
        );
    }
}
