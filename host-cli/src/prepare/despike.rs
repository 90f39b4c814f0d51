//! Single-frame spikes: a sample thrown far off for one frame (a marker swap inside the
//! camera system's tracker, a reflection taken for the marker for one frame) and back. One
//! per hundred samples is enough to ruin the pair ranges' upper percentiles
//! (`docs/robustness.md`: ARI 1.0 → 0.29), so they are read as missing by default.
//!
//! A sample is a spike when its previous and next samples are present and it lies further
//! from their midpoint than both [`FLOOR_MM`] and [`RATIO`] times the distance between them.
//! Real motion bends a trajectory by acceleration × dt², far less than it advances across two
//! frames (2 × speed × dt) unless the marker nearly stands still, where the floor keeps
//! camera noise from counting.

use crate::recording::Recording;

/// Deviations below this are never spikes (mm): far above camera noise (≤ 5 mm).
pub const FLOOR_MM: f32 = 25.0;

/// A spike lies further from its neighbours' midpoint than this many times their distance.
pub const RATIO: f32 = 2.0;

/// Distance between two points (mm).
pub(crate) fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Whether `s` between `prev` and `next` is a spike.
pub fn is_spike(prev: [f32; 3], s: [f32; 3], next: [f32; 3]) -> bool {
    let mid = [0, 1, 2].map(|c| 0.5 * (prev[c] + next[c]));
    let dev = dist(s, mid);
    dev > FLOOR_MM && dev > RATIO * dist(prev, next)
}

/// Spikes removed from a stream of frames: each frame comes out one frame later, judged
/// against its neighbours as recorded (a spike beside another is judged against the
/// original samples); the first and last frames pass as they are.
#[derive(Clone, Debug, Default)]
pub struct Despiker {
    prev: Option<Vec<Option<[f32; 3]>>>,
    cur: Option<Vec<Option<[f32; 3]>>>,
    /// Spikes found per marker so far.
    pub found: Vec<usize>,
    /// Where they were: (frame index from 0, marker), in frame order.
    pub at: Vec<(usize, usize)>,
    pushed: usize,
}

impl Despiker {
    /// Takes the next frame; hands the one before it, cleaned, to `out`.
    pub fn push<E>(
        &mut self,
        next: &[Option<[f32; 3]>],
        out: &mut impl FnMut(&[Option<[f32; 3]>]) -> Result<(), E>,
    ) -> Result<(), E> {
        self.found.resize(next.len(), 0);
        if let Some(cur) = &self.cur {
            let mut clean = cur.clone();
            if let Some(prev) = &self.prev {
                for (k, s) in clean.iter_mut().enumerate() {
                    if let (Some(p), Some(c), Some(q)) = (prev[k], cur[k], next[k]) {
                        if is_spike(p, c, q) {
                            *s = None;
                            self.found[k] += 1;
                            self.at.push((self.pushed - 1, k));
                        }
                    }
                }
            }
            out(&clean)?;
        }
        self.prev = self.cur.take();
        self.cur = Some(next.to_vec());
        self.pushed += 1;
        Ok(())
    }

    /// Hands the last frame to `out`.
    pub fn finish<E>(
        &mut self,
        out: &mut impl FnMut(&[Option<[f32; 3]>]) -> Result<(), E>,
    ) -> Result<(), E> {
        match self.cur.take() {
            Some(cur) => out(&cur),
            None => Ok(()),
        }
    }
}

/// Reads every spike of `rec` as missing; returns where they were (frame index, marker), in
/// frame order.
pub fn despike_at(rec: &mut Recording) -> Vec<(usize, usize)> {
    let mut d = Despiker::default();
    let mut samples = Vec::with_capacity(rec.samples.len());
    let mut out = |f: &[Option<[f32; 3]>]| -> Result<(), ()> {
        samples.extend_from_slice(f);
        Ok(())
    };
    for f in rec.iter_frames() {
        let _ = d.push(f, &mut out);
    }
    let _ = d.finish(&mut out);
    rec.samples = samples;
    d.at
}

/// The warning naming how many samples of which markers were spikes (`None` if none were).
pub fn spike_warning(found: &[usize], labels: &[String], name: &str) -> Option<String> {
    let total: usize = found.iter().sum();
    if total == 0 {
        return None;
    }
    let mut worst: Vec<(usize, &String)> = found
        .iter()
        .copied()
        .zip(labels)
        .filter(|(n, _)| *n > 0)
        .collect();
    worst.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(b.1)));
    let shown: Vec<String> = worst
        .iter()
        .take(3)
        .map(|(n, l)| format!("{l} {n}"))
        .collect();
    let more = if worst.len() > 3 { " …" } else { "" };
    let what = match (total, worst.len()) {
        (1, _) => "1 sample was a single-frame spike and was".to_string(),
        (n, 1) => format!("{n} samples of 1 marker were single-frame spikes and were"),
        (n, k) => format!("{n} samples of {k} markers were single-frame spikes and were"),
    };
    Some(format!(
        "{name}: {what} read as missing ({}{more}); --keep-spikes keeps them",
        shown.join(", ")
    ))
}

/// [`despike_at`], with a warning on `rec` naming how many samples of which markers were
/// spikes; returns where they were.
pub fn despike_with_warning(rec: &mut Recording, name: &str) -> Vec<(usize, usize)> {
    let at = despike_at(rec);
    let mut found = vec![0; rec.markers()];
    at.iter().for_each(|&(_, k)| found[k] += 1);
    if let Some(w) = spike_warning(&found, &rec.labels, name) {
        rec.warnings.push(w);
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_or_turning_motion_is_no_spike_and_a_jump_and_back_is() {
        // 100 mm a frame in a line (10 m/s at 100 Hz): no spike.
        assert!(!is_spike([0.0; 3], [100.0, 0.0, 0.0], [200.0, 0.0, 0.0]));
        // A hand on a 300 mm circle at 2 turns/s sampled at 50 Hz: 38 m/s², no spike.
        let at = |t: f32| {
            let a = std::f32::consts::TAU * 2.0 * t;
            [300.0 * a.cos(), 300.0 * a.sin(), 0.0]
        };
        assert!(!is_spike(at(0.0), at(0.02), at(0.04)));
        // Out 30 mm and back while the marker stands: a spike; 20 mm is below the floor.
        assert!(is_spike([0.0; 3], [30.0, 0.0, 0.0], [0.5, 0.0, 0.0]));
        assert!(!is_spike([0.0; 3], [20.0, 0.0, 0.0], [0.5, 0.0, 0.0]));
    }

    #[test]
    fn neighbouring_spikes_are_judged_on_the_samples_as_recorded() {
        let frames = [[0.0f32; 3], [200.0, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        let mut rec = Recording::new(
            vec!["A".into()],
            100.0,
            frames.iter().map(|&p| Some(p)).collect(),
            fbm_nostd::params::SignedAxis::Z,
        );
        let mut again = rec.clone();
        assert_eq!(despike_with_warning(&mut rec, "x"), vec![(1, 0)]);
        assert!(
            rec.warnings[0].contains("1 sample was a single-frame spike"),
            "{:?}",
            rec.warnings
        );
        assert_eq!(rec.samples[1], None);
        assert_eq!(despike_at(&mut again), vec![(1, 0)]);
        assert!(rec.samples[0].is_some() && rec.samples[2].is_some() && rec.samples[3].is_some());
    }
}
