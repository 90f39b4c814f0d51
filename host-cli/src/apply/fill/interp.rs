//! Linear interpolation across a gap, between the last sample before it and the first after;
//! a gap at either end of the recording has only one side and stays missing.

use super::gaps;
use crate::recording::Recording;

/// `rec` with every inner gap filled linearly.
pub fn fill(rec: &Recording) -> Recording {
    let mut out = rec.clone();
    let m = rec.markers();
    for g in gaps(rec) {
        if g.start == 0 || g.end >= rec.frames() {
            continue;
        }
        let (Some(a), Some(b)) = (rec.frame(g.start - 1)[g.marker], rec.frame(g.end)[g.marker])
        else {
            continue;
        };
        let span = (g.end - g.start + 1) as f32;
        for f in g.start..g.end {
            let w = (f - g.start + 1) as f32 / span;
            out.samples[f * m + g.marker] = Some([0, 1, 2].map(|k| a[k] + w * (b[k] - a[k])));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::recording;
    use super::*;

    #[test]
    fn a_straight_line_is_filled_exactly_and_the_ends_stay_missing() {
        let rec = recording(20, 1, |f, _| {
            let gone = (5..9).contains(&f) || f >= 17;
            (!gone).then_some([2.0 * f as f32, 1.0, -(f as f32)])
        });
        let out = fill(&rec);
        for f in 5..9 {
            let p = out.frame(f)[0].unwrap();
            assert!((p[0] - 2.0 * f as f32).abs() < 1e-4 && (p[2] + f as f32).abs() < 1e-4);
        }
        assert!(out.frame(18)[0].is_none());
        assert_eq!(out.frame(3)[0], rec.frame(3)[0]);
    }
}
