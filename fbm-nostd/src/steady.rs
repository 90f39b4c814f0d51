//! Per-marker pass over the frames: gradients, visibility, speed and the steady frame
//! (paper §3.3, DESIGN §5), in one streaming pass with O(M) state.
//!
//! The steady frame is the frame with the smallest mean gradient length over the markers
//! tracked in it, among frames where at least `min_visibility` of the markers are tracked
//! (with complete data this is DESIGN's "smallest Σ L_k over frames with every marker").
//! If no frame qualifies, the frame with the most tracked markers wins. Markers missing in
//! the chosen frame take their nearest-in-time present sample, found on the fly.

use crate::error::{count, Error};
use crate::ranges::MarkerSample;

/// Summary of the marker pass, the input of every stage after `ranges`.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerSummary<const M: usize> {
    /// Markers per frame.
    pub markers: usize,
    /// Frames seen.
    pub frames: u32,
    /// Frames in which each marker is present.
    pub present: [u32; M],
    /// Sum of gradient lengths per marker (mm).
    pub speed_sum: [f32; M],
    /// Number of gradients per marker.
    pub speed_count: [u32; M],
    /// Steady-frame index (0-based).
    pub steady_frame: u32,
    /// Steady pose (mm); markers never seen stay at the origin with `steady_known` false.
    pub steady_pose: [[f32; 3]; M],
    /// Whether the steady pose of a marker is known.
    pub steady_known: [bool; M],
    /// Markers whose steady position was filled from another frame.
    pub steady_filled: u16,
    /// Per-frame lowest marker along +x, +y, +z, −x, −y, −z: running statistics.
    pub floor: [Welford; 6],
    /// Per signed axis, how often the lowest marker was another one than in the frame before:
    /// a floor people stand on is touched by one foot, then the other; a motionless object
    /// holding the extreme (a prop, starting blocks) keeps it frame after frame.
    pub floor_switches: [u32; 6],
    /// The lowest marker of the last counted frame, per signed axis.
    pub floor_last: [u16; 6],
    /// Σ over the counted frames of each frame's marker scatter about its centroid (per
    /// marker: xx, yy, zz, xy, xz, yz in mm²): its first principal component is the body's
    /// main axis over the whole recording, which one pose (a leg raised, an arabesque) does
    /// not turn.
    pub scatter: [f32; 6],
    /// Frames summed into `scatter`.
    pub scatter_frames: u32,
}

impl<const M: usize> MarkerSummary<M> {
    /// The body's main axis over the whole recording (unit, sign arbitrary): PC1 of the
    /// summed per-frame scatter; `None` before any frame counted.
    pub fn whole_axis(&self) -> Option<[f32; 3]> {
        if self.scatter_frames == 0 {
            return None;
        }
        let [xx, yy, zz, xy, xz, yz] = self.scatter;
        let cov = nalgebra::Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        crate::tdcb::principal(cov)
    }
}

/// Running mean and variance (Welford), in f32 with a fixed update order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Welford {
    /// Samples.
    pub n: u32,
    /// Mean.
    pub mean: f32,
    /// Sum of squared deviations.
    pub m2: f32,
}

impl Welford {
    /// Adds a sample.
    pub fn push(&mut self, x: f32) {
        self.n = self.n.saturating_add(1);
        let d = x - self.mean;
        self.mean += d / self.n as f32;
        self.m2 += d * (x - self.mean);
    }

    /// Population standard deviation (+∞ without samples).
    pub fn sd(&self) -> f32 {
        if self.n == 0 {
            f32::INFINITY
        } else {
            libm::sqrtf((self.m2 / self.n as f32).max(0.0))
        }
    }
}

/// Streaming per-marker tracker.
#[derive(Clone, Debug)]
pub struct Tracker<const M: usize> {
    summary: MarkerSummary<M>,
    samples: [MarkerSample; M],
    need: u16,
    best: Option<(bool, u16, f32)>,
    gap: [u32; M],
    pending: [bool; M],
    last_pos: [[f32; 3]; M],
    last_frame: [u32; M],
    seen: [bool; M],
}

impl<const M: usize> Tracker<M> {
    /// A tracker for `markers` markers, where a steady frame needs `min_visibility` of them.
    pub fn new(markers: usize, min_visibility: f32) -> Result<Self, Error> {
        if markers > M {
            return Err(Error::TooManyMarkers {
                markers: count(markers),
                capacity: count(M),
            });
        }
        let need = libm::ceilf(min_visibility.clamp(0.0, 1.0) * markers as f32) as u16;
        Ok(Self {
            summary: MarkerSummary {
                markers,
                frames: 0,
                present: [0; M],
                speed_sum: [0.0; M],
                speed_count: [0; M],
                steady_frame: 0,
                steady_pose: [[0.0; 3]; M],
                steady_known: [false; M],
                steady_filled: 0,
                floor: [Welford::default(); 6],
                floor_switches: [0; 6],
                floor_last: [u16::MAX; 6],
                scatter: [0.0; 6],
                scatter_frames: 0,
            },
            samples: [MarkerSample::MISSING; M],
            need: need.max(1),
            best: None,
            gap: [u32::MAX; M],
            pending: [false; M],
            last_pos: [[0.0; 3]; M],
            last_frame: [0; M],
            seen: [false; M],
        })
    }

    /// Takes one frame (one entry per marker, `None` = missing) and returns its samples.
    pub fn push(&mut self, frame: &[Option<[f32; 3]>]) -> Result<&[MarkerSample], Error> {
        let m = self.summary.markers;
        if frame.len() != m {
            return Err(Error::FrameWidth {
                expected: count(m),
                got: count(frame.len()),
            });
        }
        let n = self.summary.frames;
        let (mut tracked, mut sum, mut present) = (0u16, 0.0f32, 0u16);
        let mut low = [f32::INFINITY; 6];
        let mut who = [u16::MAX; 6];
        for (k, pos) in frame.iter().enumerate() {
            let s = MarkerSample::next(&self.samples[k], *pos);
            self.samples[k] = s;
            if s.present {
                self.summary.present[k] += 1;
                present += 1;
                for d in 0..3 {
                    for (i, v) in [(d, s.pos[d]), (d + 3, -s.pos[d])] {
                        if v < low[i] {
                            (low[i], who[i]) = (v, k as u16);
                        }
                    }
                }
            }
            if s.tracked {
                tracked += 1;
                sum += s.len;
                self.summary.speed_sum[k] += s.len;
                self.summary.speed_count[k] += 1;
            }
        }
        if present >= self.need {
            self.add_scatter();
            for (w, &x) in self.summary.floor.iter_mut().zip(low.iter()) {
                w.push(x);
            }
            let s = &mut self.summary;
            for ((last, n), &now) in s.floor_last.iter_mut().zip(&mut s.floor_switches).zip(&who) {
                if *last != u16::MAX && *last != now {
                    *n = n.saturating_add(1);
                }
                *last = now;
            }
        }
        let key = (
            tracked >= self.need,
            tracked,
            if tracked > 0 {
                sum / tracked as f32
            } else {
                f32::INFINITY
            },
        );
        if tracked > 0 && self.better(key) {
            self.best = Some(key);
            self.select(n);
        } else {
            self.fill_after(n);
        }
        self.remember(n);
        self.summary.frames = n.saturating_add(1);
        Ok(&self.samples[..m])
    }

    /// Adds the scatter of this frame's present markers about their centroid, per marker
    /// ([`crate::tdcb::scatter`]).
    fn add_scatter(&mut self) {
        let m = self.summary.markers;
        let here = self.samples[..m]
            .iter()
            .filter(|s| s.present)
            .map(|s| s.pos);
        let c = crate::tdcb::scatter(here);
        let terms = [
            c[(0, 0)],
            c[(1, 1)],
            c[(2, 2)],
            c[(0, 1)],
            c[(0, 2)],
            c[(1, 2)],
        ];
        if terms.iter().all(|v| v.is_finite()) {
            for (s, t) in self.summary.scatter.iter_mut().zip(terms) {
                *s += t;
            }
            self.summary.scatter_frames += 1;
        }
    }

    fn better(&self, key: (bool, u16, f32)) -> bool {
        let Some(best) = self.best else { return true };
        match (key.0, best.0) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => key.2 < best.2,
            (false, false) => key.1 > best.1 || (key.1 == best.1 && key.2 < best.2),
        }
    }

    /// Frame `n` becomes the steady frame.
    fn select(&mut self, n: u32) {
        let s = &mut self.summary;
        s.steady_frame = n;
        s.steady_filled = 0;
        for k in 0..s.markers {
            let sample = &self.samples[k];
            if sample.present {
                s.steady_pose[k] = sample.pos;
                s.steady_known[k] = true;
                self.gap[k] = 0;
                self.pending[k] = false;
            } else {
                self.pending[k] = true;
                if self.seen[k] {
                    // Filled from its last frame before (or a nearer one after, below).
                    s.steady_filled += 1;
                    s.steady_pose[k] = self.last_pos[k];
                    s.steady_known[k] = true;
                    self.gap[k] = n - self.last_frame[k];
                } else {
                    s.steady_known[k] = false;
                    self.gap[k] = u32::MAX;
                }
            }
        }
    }

    /// A marker missing in the steady frame takes its first later sample if that is nearer.
    fn fill_after(&mut self, n: u32) {
        let s = &mut self.summary;
        for k in 0..s.markers {
            if self.pending[k] && self.samples[k].present {
                self.pending[k] = false;
                let gap = n - s.steady_frame;
                if gap < self.gap[k] {
                    // A marker not seen before the steady frame is filled for the first
                    // time: counted now, so that one never present is never counted.
                    if !s.steady_known[k] {
                        s.steady_filled += 1;
                    }
                    self.gap[k] = gap;
                    s.steady_pose[k] = self.samples[k].pos;
                    s.steady_known[k] = true;
                }
            }
        }
    }

    fn remember(&mut self, n: u32) {
        for k in 0..self.summary.markers {
            if self.samples[k].present {
                self.last_pos[k] = self.samples[k].pos;
                self.last_frame[k] = n;
                self.seen[k] = true;
            }
        }
    }

    /// The summary so far.
    pub fn summary(&self) -> &MarkerSummary<M> {
        &self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_frame_is_the_stillest_and_gaps_are_filled_nearest() {
        let mut t = Tracker::<2>::new(2, 0.5).unwrap();
        // Marker 0 moves fast, then rests at frame 3..5; marker 1 is missing at frame 4.
        let xs = [0.0, 10.0, 20.0, 30.0, 30.0, 31.0, 60.0];
        for (f, &x) in xs.iter().enumerate() {
            let m1 = if f == 4 {
                None
            } else {
                Some([f as f32 * 100.0, 0.0, 0.0])
            };
            t.push(&[Some([x, 0.0, 0.0]), m1]).unwrap();
        }
        let s = t.summary();
        assert_eq!(s.frames, 7);
        // Frame 4: marker 0 still (L = 0), marker 1 not tracked -> mean 0 with 1 of 2 tracked.
        assert_eq!(s.steady_frame, 4);
        assert_eq!(s.steady_filled, 1);
        // Nearest sample of marker 1: frame 3 and frame 5 are equally near; earlier wins.
        assert_eq!(s.steady_pose[1], [300.0, 0.0, 0.0]);
        assert_eq!(s.present, [7, 6]);
    }

    #[test]
    fn a_marker_never_present_is_not_counted_as_filled() {
        // As above, with marker 2 never present and marker 3 present only from frame 6 on.
        let mut t = Tracker::<4>::new(4, 0.0).unwrap();
        let xs = [0.0, 10.0, 20.0, 30.0, 30.0, 31.0, 60.0];
        for (f, &x) in xs.iter().enumerate() {
            let m1 = (f != 4).then_some([f as f32 * 100.0, 0.0, 0.0]);
            let m3 = (f >= 6).then_some([5.0, 5.0, 5.0]);
            t.push(&[Some([x, 0.0, 0.0]), m1, None, m3]).unwrap();
        }
        let s = t.summary();
        assert_eq!(s.steady_frame, 4);
        // Marker 1 (from frame 3) and marker 3 (from frame 6) were filled; marker 2 was not.
        assert_eq!(s.steady_filled, 2);
        assert_eq!(s.steady_known, [true, true, false, true]);
        assert_eq!(s.steady_pose[3], [5.0, 5.0, 5.0]);
    }

    #[test]
    fn rejects_wrong_width_and_capacity() {
        assert!(Tracker::<2>::new(3, 0.5).is_err());
        let mut t = Tracker::<4>::new(3, 0.5).unwrap();
        assert_eq!(
            t.push(&[None, None]).unwrap_err(),
            Error::FrameWidth {
                expected: 3,
                got: 2
            }
        );
    }
}
