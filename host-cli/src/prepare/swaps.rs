//! Label swaps: two markers that exchange places from one frame to the next (the labelling
//! gave each the other's trajectory from there on). Inference reads them as markers leaving
//! their segments (`docs/robustness.md`: ARI 0.95, no other warning), so the reading says
//! where it happened.
//!
//! Two markers at least [`MIN_APART_MM`] apart swap at frame f when each lands within
//! [`TOLERANCE`] × their separation of where the other was at f − 1: both would have to cross
//! nine tenths of the gap between them in one frame, in opposite directions.

/// Markers closer than this never count as swapping (mm).
pub const MIN_APART_MM: f32 = 50.0;

/// Each must land this close to the other's last place, as a share of their separation.
pub const TOLERANCE: f32 = 0.1;

use crate::prepare::despike::dist;

/// Finds swaps in frames fed one at a time.
#[derive(Clone, Debug, Default)]
pub struct SwapFinder {
    prev: Vec<Option<[f32; 3]>>,
    frame: usize,
    /// (frame index from 0, marker, marker) of every swap found.
    pub found: Vec<(usize, usize, usize)>,
}

impl SwapFinder {
    /// Takes the next frame.
    pub fn push(&mut self, frame: &[Option<[f32; 3]>]) {
        if self.prev.len() == frame.len() {
            // Only markers that moved at least the least separation can be in a swap.
            let moved: Vec<usize> = (0..frame.len())
                .filter(|&k| match (self.prev[k], frame[k]) {
                    (Some(p), Some(s)) => dist(p, s) >= (1.0 - TOLERANCE) * MIN_APART_MM,
                    _ => false,
                })
                .collect();
            for (i, &a) in moved.iter().enumerate() {
                for &b in &moved[i + 1..] {
                    if let (Some(pa), Some(pb), Some(sa), Some(sb)) =
                        (self.prev[a], self.prev[b], frame[a], frame[b])
                    {
                        let apart = dist(pa, pb);
                        if apart >= MIN_APART_MM
                            && dist(sa, pb) <= TOLERANCE * apart
                            && dist(sb, pa) <= TOLERANCE * apart
                        {
                            self.found.push((self.frame, a, b));
                        }
                    }
                }
            }
        }
        self.prev.clear();
        self.prev.extend_from_slice(frame);
        self.frame += 1;
    }

    /// The warning naming the first swap and how many there were (`None` if none);
    /// `first_frame` is the file's number of the first frame fed.
    pub fn warning(&self, labels: &[String], first_frame: u32, name: &str) -> Option<String> {
        let &(f, a, b) = self.found.first()?;
        let more = match self.found.len() {
            1 => String::new(),
            n => format!(" ({n} swaps in all)"),
        };
        Some(format!(
            "{name}: markers {} and {} exchange places at frame {} (the file's numbering){more}: a labelling error; correct the labels, or infer from the frames on one side of it (--frames @A..B takes the file's numbers)",
            labels[a],
            labels[b],
            first_frame as usize + f
        ))
    }
}

/// The swaps of a whole recording, as a warning on it.
pub fn warn_swaps(rec: &mut crate::recording::Recording, name: &str) {
    let mut finder = SwapFinder::default();
    for frame in rec.iter_frames() {
        finder.push(frame);
    }
    if let Some(w) = finder.warning(&rec.labels, rec.first_frame, name) {
        rec.warnings.push(w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(frames: &[[[f32; 3]; 2]]) -> Vec<(usize, usize, usize)> {
        let mut f = SwapFinder::default();
        for fr in frames {
            f.push(&[Some(fr[0]), Some(fr[1])]);
        }
        f.found
    }

    #[test]
    fn an_exchange_is_found_and_fast_motion_is_not() {
        let (a, b) = ([0.0, 0.0, 0.0], [300.0, 0.0, 0.0]);
        let swapped = feed(&[[a, b], [a, b], [[300.5, 0.0, 0.0], [0.5, 0.0, 0.0]]]);
        assert_eq!(swapped, vec![(2, 0, 1)]);
        // Both move 150 mm a frame towards each other (15 m/s): no swap.
        assert!(feed(&[[a, b], [[150.0, 0.0, 0.0], [150.0, 1.0, 0.0]]]).is_empty());
        // Markers 30 mm apart trading places: too close to tell.
        assert!(feed(&[[a, [30.0, 0.0, 0.0]], [[30.0, 0.0, 0.0], a]]).is_empty());
    }
}
