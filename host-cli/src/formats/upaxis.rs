//! Whether a file's own statement of up (C3D `POINT:Y_SCREEN`, a display setting that some
//! writers fill in by default) is contradicted by its frames: it would lay flat a body that
//! the format's convention stands upright. Measured: the A.R.T. sample of C3D.ORG declares +Y
//! for a subject standing along +Z (extents 1.4 m along z, 0.4 m along y), and was inferred
//! lying down and rooted at a foot; no other shared or C3D.ORG file is affected.
//!
//! Both readers of C3D (whole, and streamed for `fbm replay`) judge the same raw frames, every
//! file's channels before any selection or despiking, so they always agree.

use crate::recording::Contradiction;
use fbm_nostd::params::SignedAxis;

/// Frames judged at most (evenly spaced): the rule compares medians of per-frame extents,
/// which a thousand frames settle; judged on every frame instead, the four files of the
/// shared data whose declaration is judged (C3D.ORG sample 37, A.R.T.) get the same
/// decisions (measured with the ratios in [`UpEvidence::declared_is_flat`]).
const FRAMES: usize = 1000;

/// How many times larger the body's extent along the convention's axis must be than along
/// the declared one to set the declaration aside. Measured on every file of the shared data
/// that declares another axis than its convention's (the A.R.T. files of C3D.ORG sample 37,
/// median per-frame extents over all frames): set aside at 3.30 (a person standing along +Z,
/// declared +Y) and 2.24 (the same with hands), kept at 1.45 and 1.20 (two persons, tools);
/// twice lies between.
pub const FLAT_RATIO: f32 = 2.0;

/// The evidence of the frames pushed: per-frame extents and lowest markers along the
/// convention's axis and the declared one.
#[derive(Clone, Debug)]
pub struct UpEvidence {
    axes: [SignedAxis; 2],
    extent: [Vec<f32>; 2],
    lowest: [Vec<f32>; 2],
    /// The channel highest along the declared axis in the last judged frame, and how often
    /// that changed (a motionless object holding the top is no floor).
    top: Option<usize>,
    top_switches: u32,
    step: usize,
    seen: usize,
}

/// Whether `declared` could be contradicted at all: a declaration of the convention's own
/// signed axis (the common case) never is, so its frames need not be read for it; another
/// axis, or the convention's axis pointing the other way (`-Z` in a C3D file), is judged.
pub fn worth_judging(convention: SignedAxis, declared: SignedAxis) -> bool {
    convention != declared
}

/// How much steadier the extreme markers at the declared axis's top must be than those at
/// its bottom for the declaration to count as upside down: the core's floor rule
/// (`fbm_nostd::tdcb::choose_up`) lets another axis replace the convention at the same
/// ratio, less than half.
pub const FLOOR_RATIO: f32 = 0.5;

impl UpEvidence {
    /// Evidence on `declared` against `convention` over a file of `frames` frames.
    pub fn new(convention: SignedAxis, declared: SignedAxis, frames: usize) -> Self {
        Self {
            axes: [convention, declared],
            extent: Default::default(),
            lowest: Default::default(),
            top: None,
            top_switches: 0,
            step: frames.div_ceil(FRAMES).max(1),
            seen: 0,
        }
    }

    /// Whether the next frame pushed is judged (every `step`-th).
    pub fn wants_next(&self) -> bool {
        self.seen.is_multiple_of(self.step)
    }

    /// The next frame of the file (judged or not: frames are counted).
    pub fn push(&mut self, frame: &[Option<[f32; 3]>]) {
        let judged = self.wants_next();
        self.seen += 1;
        if !judged {
            return;
        }
        let present: Vec<[f32; 3]> = frame.iter().flatten().copied().collect();
        if present.len() < 2 {
            return;
        }
        self.note_top(frame);
        for (k, a) in self.axes.iter().enumerate() {
            let d = (a.axis % 3) as usize;
            let sign = if a.negative { -1.0 } else { 1.0 };
            let lo = present
                .iter()
                .map(|p| sign * p[d])
                .fold(f32::INFINITY, f32::min);
            let hi = present
                .iter()
                .map(|p| sign * p[d])
                .fold(f32::NEG_INFINITY, f32::max);
            self.extent[k].push(hi - lo);
            self.lowest[k].push(lo);
        }
    }

    /// Notes which channel is highest along the declared axis.
    fn note_top(&mut self, frame: &[Option<[f32; 3]>]) {
        let a = self.axes[1];
        let (d, sign) = ((a.axis % 3) as usize, if a.negative { -1.0 } else { 1.0 });
        let top = frame
            .iter()
            .enumerate()
            .filter_map(|(c, p)| p.map(|p| (c, sign * p[d])))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(c, _)| c);
        if self.top.is_some() && top != self.top {
            self.top_switches += 1;
        }
        self.top = top;
    }

    /// How the frames contradict the declared axis, if they do: it lays an upright body flat
    /// ([`UpEvidence::declared_is_flat`]) or it is upside down
    /// ([`UpEvidence::declared_is_upside_down`]).
    pub fn contradiction(&self) -> Option<Contradiction> {
        if self.declared_is_flat() {
            Some(Contradiction::Flat)
        } else if self.declared_is_upside_down() {
            Some(Contradiction::UpsideDown)
        } else {
            None
        }
    }

    /// True when the declared axis points down: the per-frame extreme marker at its top end
    /// (the lowest along the opposite direction) is under [`FLOOR_RATIO`] times as variable
    /// as the one at its bottom end, and is not one motionless object holding the top: the
    /// floor, where feet, paws and wheels stand, is at the declared top. Measured: no file of
    /// the shared data declares such an axis; the rule finds generated rigs written with
    /// `POINT:Y_SCREEN` `-Z` and keeps those written with `+Z` (tests).
    pub fn declared_is_upside_down(&self) -> bool {
        if !worth_judging(self.axes[0], self.axes[1]) || self.extent[1].len() < 2 {
            return false;
        }
        let top_lowest: Vec<f32> = self.lowest[1]
            .iter()
            .zip(&self.extent[1])
            .map(|(lo, ext)| -(lo + ext))
            .collect();
        let (bottom, top) = (sd(&self.lowest[1]), sd(&top_lowest));
        self.top_switches > 0 && top < FLOOR_RATIO * bottom
    }

    /// True when the body's median per-frame extent along the convention's axis is over
    /// [`FLAT_RATIO`] times that along the declared axis, and its lowest marker is steadier along the convention's
    /// axis (a floor there, not along the declared one): an upright body the declared axis
    /// would lay flat. A small animal recorded in a lab whose up is the declared axis is long
    /// along a horizontal axis, but its floor is along the declared one, so it stays.
    pub fn declared_is_flat(&self) -> bool {
        if !worth_judging(self.axes[0], self.axes[1]) || self.extent[0].len() < 2 {
            return false;
        }
        let [conv, decl] = [0, 1].map(|k| median(&self.extent[k]));
        let [conv_floor, decl_floor] = [0, 1].map(|k| sd(&self.lowest[k]));
        conv > FLAT_RATIO * decl && conv_floor < decl_floor
    }
}

fn median(v: &[f32]) -> f32 {
    let mut v = v.to_vec();
    v.sort_unstable_by(f32::total_cmp);
    v[v.len() / 2]
}

fn sd(v: &[f32]) -> f32 {
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    (v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n).sqrt() as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    const Y: SignedAxis = SignedAxis {
        axis: 1,
        negative: false,
    };

    /// Five markers over 200 frames: a pole 1.6 m along `tall` whose lowest marker stays at 0
    /// there, 0.3 m wide along `wide`, walking 2 m along the third axis and bobbing 50 mm
    /// along `wide`.
    fn frames(tall: usize, wide: usize) -> Vec<Vec<Option<[f32; 3]>>> {
        let walk = 3 - tall - wide;
        (0..200)
            .map(|f| {
                (0..5)
                    .map(|m| {
                        let mut p = [0.0f32; 3];
                        p[tall] = 400.0 * m as f32;
                        p[wide] = 300.0 * (m % 2) as f32 + 50.0 * (f as f32 / 7.0).sin();
                        p[walk] = 10.0 * f as f32;
                        Some(p)
                    })
                    .collect()
            })
            .collect()
    }

    /// Whether `declared` would lay flat the body of frames `fr` (a C3D file's, +Z up).
    fn flat(fr: &[Vec<Option<[f32; 3]>>], declared: SignedAxis) -> bool {
        let mut e = UpEvidence::new(SignedAxis::Z, declared, fr.len());
        for f in fr {
            e.push(f);
        }
        e.declared_is_flat()
    }

    #[test]
    fn a_declared_axis_that_lays_an_upright_body_flat_is_found() {
        assert!(flat(&frames(2, 1), Y), "standing along z, y declared");
        assert!(!flat(&frames(1, 2), Y), "standing along y as declared");
        assert!(
            !flat(&frames(2, 1), SignedAxis::Z),
            "the convention declared"
        );
    }

    #[test]
    fn a_long_animal_on_the_declared_floor_keeps_the_declared_axis() {
        // Long along z (the format's up), low along y (the lab's up), its paws on y = 0 while
        // it walks along x and sways along z.
        let fr: Vec<Vec<Option<[f32; 3]>>> = (0..200)
            .map(|f| {
                (0..5)
                    .map(|m| {
                        Some([
                            10.0 * f as f32,
                            30.0 * (m % 2) as f32,
                            60.0 * m as f32 + 20.0 * (f as f32 / 5.0).sin(),
                        ])
                    })
                    .collect()
            })
            .collect();
        assert!(!flat(&fr, Y));
    }
}
