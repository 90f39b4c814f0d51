//! `fbm fill-bench`: the gap fillers ([`crate::apply::fill`]) side by side on gaps cut out of
//! the labelled recordings, where the samples removed are the truth: `docs/fill.md`.
//!
//! Protocols (seeds fixed, so every run cuts the same gaps):
//! - one marker, one gap of 0.1, 0.5, 1 or 2 s, [`CASES`] cases per recording and length;
//! - Tits, Tilmanne & Dutoit 2018's: 5 random markers, each with 1–10 gaps of 2 s, all in one
//!   copy, [`COPIES`] copies per recording;
//! - two markers of one inferred segment missing together for 1 s, [`CASES`] cases.
//!
//! A marker is a candidate when present in at least [`PRESENT`] of the frames; only samples
//! present in the recording are removed and scored.

use crate::apply::fill::{default_model, fill_with, Method};
use crate::error::Result;
use crate::formats::{read_recording, write_atomic};
use crate::infer::pipeline::HostModel;
use crate::recording::Recording;
use crate::study::applications::labelled_motion_trials;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;

/// Cases per recording of the one-marker and the two-marker protocols.
pub const CASES: usize = 5;
/// Copies per recording of Tits et al.'s protocol.
pub const COPIES: usize = 2;
/// Share of the frames a candidate marker is present in.
pub const PRESENT: f64 = 0.9;

/// The removed samples of one case: (frame, marker).
type Cut = Vec<(usize, usize)>;

/// Errors (mm) of one method over a protocol, and the samples it left missing.
#[derive(Clone, Debug, Default)]
pub struct Errors {
    /// One per removed sample the method filled.
    pub errors: Vec<f64>,
    /// Removed samples it left missing.
    pub unfilled: usize,
    /// Its errors on the removed samples every method but linear filled (linear leaves the
    /// recording's ends), so that every method is scored on the same samples.
    pub common: Vec<f64>,
}

impl Errors {
    /// Mean, RMSE and 95th percentile (mm) of every error, NaN without errors.
    pub fn summary(&self) -> (f64, f64, f64) {
        stats(&self.errors)
    }

    /// [`Errors::summary`] of the errors on the common samples.
    pub fn common_summary(&self) -> (f64, f64, f64) {
        stats(&self.common)
    }

    /// Share of the removed samples filled.
    pub fn coverage(&self) -> f64 {
        let all = self.errors.len() + self.unfilled;
        self.errors.len() as f64 / all.max(1) as f64
    }
}

/// Mean, RMSE and 95th percentile (mm), NaN without errors.
fn stats(errors: &[f64]) -> (f64, f64, f64) {
    let n = errors.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mean = errors.iter().sum::<f64>() / n as f64;
    let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
    let mut s = errors.to_vec();
    s.sort_by(f64::total_cmp);
    (mean, rmse, s[((n - 1) as f64 * 0.95).round() as usize])
}

/// The protocols, by name.
pub const PROTOCOLS: [&str; 6] = [
    "one marker, 0.1 s",
    "one marker, 0.5 s",
    "one marker, 1 s",
    "one marker, 2 s",
    "Tits et al. 2018: 5 markers, 1–10 gaps of 2 s",
    "two markers of one segment, 1 s",
];

/// Markers present in at least [`PRESENT`] of `rec`'s frames.
fn candidates(rec: &Recording) -> Vec<usize> {
    let n = rec.frames().max(1) as f64;
    (0..rec.markers())
        .filter(|&i| {
            (0..rec.frames())
                .filter(|&f| rec.frame(f)[i].is_some())
                .count() as f64
                >= PRESENT * n
        })
        .collect()
}

/// One gap of `len` frames of each of `markers`, from a random start.
fn cut_together(rec: &Recording, markers: &[usize], len: usize, rng: &mut ChaCha8Rng) -> Cut {
    let n = rec.frames();
    let start = rng.random_range(0..=n - len);
    markers
        .iter()
        .flat_map(|&i| (start..start + len).map(move |f| (f, i)))
        .filter(|&(f, i)| rec.frame(f)[i].is_some())
        .collect()
}

/// The cases of protocol `k` on `rec` (empty when the recording is too short for it).
fn cases(k: usize, rec: &Recording, segments: &[Vec<usize>], rng: &mut ChaCha8Rng) -> Vec<Cut> {
    let (n, rate) = (rec.frames(), f64::from(rec.rate));
    let pool = candidates(rec);
    let frames_of = |s: f64| ((s * rate).round() as usize).max(1);
    let fits = |len: usize| len * 3 <= n && !pool.is_empty();
    match k {
        0..=3 => {
            let len = frames_of([0.1, 0.5, 1.0, 2.0][k]);
            if !fits(len) {
                return Vec::new();
            }
            (0..CASES)
                .map(|_| {
                    let i = pool[rng.random_range(0..pool.len())];
                    cut_together(rec, &[i], len, rng)
                })
                .collect()
        }
        4 => {
            let len = frames_of(2.0);
            if !fits(len) || pool.len() < 5 {
                return Vec::new();
            }
            (0..COPIES)
                .map(|_| {
                    let mut chosen = pool.clone();
                    let mut cut = Cut::new();
                    for _ in 0..5 {
                        let i = chosen.swap_remove(rng.random_range(0..chosen.len()));
                        for _ in 0..rng.random_range(1..=10) {
                            cut.extend(cut_together(rec, &[i], len, rng));
                        }
                    }
                    cut.sort_unstable();
                    cut.dedup();
                    cut
                })
                .collect()
        }
        _ => {
            let len = frames_of(1.0);
            let groups: Vec<Vec<usize>> = segments
                .iter()
                .map(|s| {
                    s.iter()
                        .copied()
                        .filter(|i| pool.contains(i))
                        .collect::<Vec<_>>()
                })
                .filter(|s| s.len() >= 4)
                .collect();
            if !fits(len) || groups.is_empty() {
                return Vec::new();
            }
            (0..CASES)
                .map(|_| {
                    let mut s = groups[rng.random_range(0..groups.len())].clone();
                    let a = s.swap_remove(rng.random_range(0..s.len()));
                    let b = s[rng.random_range(0..s.len())];
                    cut_together(rec, &[a, b], len, rng)
                })
                .collect()
        }
    }
}

/// `rec` less the samples of `cut`.
fn without(rec: &Recording, cut: &Cut) -> Recording {
    let mut out = rec.clone();
    let m = rec.markers();
    for &(f, i) in cut {
        out.samples[f * m + i] = None;
    }
    out
}

/// The error (mm) of `method` at each removed sample of one case (`gapped`: `rec` less the
/// `cut`, `model` inferred from it; `None`: not filled).
fn score(
    rec: &Recording,
    gapped: &Recording,
    model: Option<&HostModel>,
    cut: &Cut,
    method: Method,
) -> Result<Vec<Option<f64>>> {
    let filled = fill_with(gapped, model, method)?;
    let m = rec.markers();
    Ok(cut
        .iter()
        .map(|&(f, i)| {
            let (a, b) = (filled.samples[f * m + i]?, rec.samples[f * m + i]?);
            Some(
                (0..3)
                    .map(|k| (f64::from(a[k]) - f64::from(b[k])).powi(2))
                    .sum::<f64>()
                    .sqrt(),
            )
        })
        .collect())
}

/// The segments (marker columns) of `rec`'s default model (none without one).
fn segments(rec: &Recording) -> Vec<Vec<usize>> {
    default_model(rec).map_or_else(Vec::new, |model| {
        (0..model.segments.len() as u16)
            .map(|g| model.members(g).map(|i| i as usize).collect())
            .collect()
    })
}

/// Every protocol's errors per method (`[protocol][method]`, methods as [`Method::ALL`]) on
/// the recordings at `paths`, and how many recordings each protocol ran on.
pub fn bench(paths: &[std::path::PathBuf]) -> Result<(Vec<Vec<Errors>>, Vec<usize>)> {
    let mut all = vec![vec![Errors::default(); Method::ALL.len()]; PROTOCOLS.len()];
    let mut used = vec![0; PROTOCOLS.len()];
    for (r, path) in paths.iter().enumerate() {
        let rec = read_recording(path)?;
        let segs = segments(&rec);
        for k in 0..PROTOCOLS.len() {
            let mut rng = ChaCha8Rng::seed_from_u64((r * PROTOCOLS.len() + k) as u64);
            let cuts = cases(k, &rec, &segs, &mut rng);
            used[k] += usize::from(!cuts.is_empty());
            for cut in &cuts {
                // One gapped copy and one model of it for every method.
                let gapped = without(&rec, cut);
                let model = default_model(&gapped);
                let got: Vec<Vec<Option<f64>>> = Method::ALL
                    .iter()
                    .map(|&method| score(&rec, &gapped, model.as_deref(), cut, method))
                    .collect::<Result<_>>()?;
                for (j, errors) in got.iter().enumerate() {
                    let e = &mut all[k][j];
                    e.errors.extend(errors.iter().flatten());
                    e.unfilled += errors.iter().filter(|x| x.is_none()).count();
                    // The samples every method but linear filled: the same samples for all.
                    let common = (0..errors.len()).filter(|&s| {
                        got.iter()
                            .zip(Method::ALL)
                            .all(|(g, m)| m == Method::Linear || g[s].is_some())
                    });
                    e.common.extend(common.filter_map(|s| errors[s]));
                }
            }
        }
        eprintln!("fill-bench: {}", path.display());
    }
    Ok((all, used))
}

/// `fbm fill-bench`: `docs/fill.md` from the labelled motion recordings of `data` (and those
/// `docs/truth` labels).
pub fn fill_bench(docs: &Path, data: &Path) -> Result<()> {
    let paths: Vec<_> = labelled_motion_trials(docs, data)
        .into_iter()
        .map(|(_, p, _)| p)
        .collect();
    let (all, used) = bench(&paths)?;
    let mut out = std::fs::read_to_string(docs.join("fill.head.md")).unwrap_or_default();
    let _ = writeln!(out, "{} labelled motion recordings. Error: the distance (mm) between a removed sample and its prediction; mean, RMSE and 95th percentile over every removed sample a method filled, and the share it filled; then the same on the samples that every method but linear filled (R2 fills fewer than FBM, so only these compare like with like).\n", paths.len());
    for (k, name) in PROTOCOLS.iter().enumerate() {
        let _ = writeln!(out, "### {name} ({} recordings)\n", used[k]);
        let _ = writeln!(out, "| method | mean | RMSE | 95th percentile | filled | on the common samples: mean, 95th percentile |");
        let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- |");
        for (j, m) in Method::ALL.iter().enumerate() {
            let e = &all[k][j];
            let (mean, rmse, p95) = e.summary();
            let (cm, _, cp) = e.common_summary();
            let _ = writeln!(
                out,
                "| {} | {mean:.1} mm | {rmse:.1} mm | {p95:.1} mm | {:.1} % | {cm:.1} mm, {cp:.1} mm ({} samples) |",
                m.name(),
                100.0 * e.coverage(),
                e.common.len()
            );
        }
        out.push('\n');
    }
    write_atomic(&docs.join("fill.md"), out.as_bytes())
}
