//! Runs the core on a [`Recording`]: the exact (reference) mode with true percentiles, and
//! the streaming mode with the core's estimators, both on all cores. Both share the core's
//! per-marker pass and every stage after the ranges.

pub use super::settings::Mode;
use crate::bail;
use crate::error::Result;
pub use crate::infer::exact::{exact_ranges, exact_ranges_with};
use crate::progress::Progress;
use crate::recording::Recording;
use fbm_nostd::error::Invalid;
use fbm_nostd::gmm::Join;
use fbm_nostd::infer::infer_from_ranges_with;
use fbm_nostd::params::{Params, Statistic};
use fbm_nostd::ranges::{self, MarkerSample, PairRanges, PairState, RangeConfig};
use fbm_nostd::steady::{MarkerSummary, Tracker};
use fbm_nostd::{pairs, Model};
use rayon::prelude::*;

/// Most markers the host handles in one recording.
pub const HOST_CAPACITY: usize = 512;

/// The host's model type.
pub type HostModel = Model<HOST_CAPACITY>;

/// [`Join`] on rayon's pool: the two EM starts of each mixture fit run at once.
pub struct Threads;

impl Join for Threads {
    fn join<A: Send, B: Send>(
        &self,
        a: impl FnOnce() -> A + Send,
        b: impl FnOnce() -> B + Send,
    ) -> (A, B) {
        rayon::join(a, b)
    }
}

/// Everything inference produced: the model and the ranges it was built on.
#[derive(Debug)]
pub struct Outcome {
    /// The model.
    pub model: Box<HostModel>,
    /// R^E and R^C of every pair.
    pub ranges: Vec<PairRanges>,
}

/// Refuses a recording with fewer frames than a pair's range needs samples: no pair could
/// ever be measured, and saying so beats "no pair is visible together often enough".
fn too_short(rec: &Recording, p: &Params) -> Result<()> {
    let n = rec.frames();
    if n > 0 && n < p.min_common as usize {
        bail!(
            "{n} frames are too few: inference needs at least {} (each pair's range needs that many frames with both markers); use a longer recording or a wider --frames",
            p.min_common
        );
    }
    Ok(())
}

/// The per-marker pass of the core over the whole recording: every frame's samples.
pub fn marker_pass(
    rec: &Recording,
    params: &Params,
) -> Result<(Box<MarkerSummary<HOST_CAPACITY>>, Vec<MarkerSample>)> {
    let mut tracker = Box::new(Tracker::<HOST_CAPACITY>::new(
        rec.markers(),
        params.min_visibility,
    )?);
    let mut all = Vec::with_capacity(rec.samples.len());
    for frame in rec.iter_frames() {
        all.extend_from_slice(tracker.push(frame)?);
    }
    Ok((Box::new(tracker.summary().clone()), all))
}

/// Streaming ranges: the pair table split in chunks, each chunk fed every frame in order
/// (bit-identical to one engine feeding the whole table).
pub fn streaming_ranges(samples: &[MarkerSample], m: usize, p: &Params) -> Vec<PairRanges> {
    streaming_ranges_with(samples, m, p, crate::progress::QUIET)
}

/// [`streaming_ranges`], advancing `bar` in pair-frames.
pub fn streaming_ranges_with(
    samples: &[MarkerSample],
    m: usize,
    p: &Params,
    bar: &dyn Progress,
) -> Vec<PairRanges> {
    let cfg = RangeConfig::new(p);
    let table = stream_table(samples, m, PairState::EMPTY, &cfg, bar);
    table.iter().map(|s| ranges::finish_pair(&cfg, s)).collect()
}

/// [`streaming_ranges`] with the previous estimator ([`ranges::p2`]) through the same loops:
/// the baseline of the benchmarks and the accuracy study.
pub fn baseline_ranges(samples: &[MarkerSample], m: usize, p: &Params) -> Vec<PairRanges> {
    let cfg = ranges::p2::baseline_config(p);
    let empty = ranges::p2::BaselinePair::default();
    let table = stream_table(samples, m, empty, &cfg, crate::progress::QUIET);
    table.iter().map(|s| ranges::finish_pair(&cfg, s)).collect()
}

/// A pair table of `empty` states fed every frame of `samples`, [`TABLE_BLOCK`] frames at a
/// time, the table split over the threads as `fbm replay` does (bit-identical to one
/// table fed frame by frame).
fn stream_table<P: ranges::Pair>(
    samples: &[MarkerSample],
    m: usize,
    empty: P,
    cfg: &RangeConfig<P::Q>,
    bar: &dyn Progress,
) -> Vec<P> {
    let mut table = vec![empty; pairs(m)];
    bar.start((pairs(m) * samples.len() / m.max(1)) as u64);
    for (b, block) in samples.chunks(TABLE_BLOCK * m.max(1)).enumerate() {
        let frame = (b * TABLE_BLOCK) as u32;
        ranges::update_block(cfg, block, m, &mut table, frame, &Threads);
        bar.advance((block.len() / m.max(1) * pairs(m)) as u64);
    }
    table
}

/// Standard deviation of every pair's distance over its common frames (two-pass in `f64`,
/// pairs in table order); unknown (infinite) below `min_common` samples.
pub fn distance_sd(samples: &[MarkerSample], m: usize, min_common: u32) -> Vec<f32> {
    let frames: Vec<&[MarkerSample]> = samples.chunks_exact(m.max(1)).collect();
    (0..pairs(m))
        .into_par_iter()
        .map(|p| {
            let (a, b) = fbm_nostd::pair_at(m, p);
            let d = || frames.iter().filter_map(|f| ranges::distance(&f[a], &f[b]));
            let (n, sum) = d().fold((0usize, 0.0f64), |(n, s), x| (n + 1, s + f64::from(x)));
            if n < min_common.max(2) as usize {
                return f32::INFINITY;
            }
            let mean = sum / n as f64;
            let var = d().map(|x| (f64::from(x) - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            var.sqrt() as f32
        })
        .collect()
}

/// The marker pass and the exact ranges together, a block of frames at a time: the marker
/// samples of one block are held, never every frame's (the same ranges as
/// [`exact_ranges`] on all of them, block for block).
fn exact_by_blocks(
    rec: &Recording,
    params: &Params,
    bar: &dyn Progress,
) -> Result<(Box<MarkerSummary<HOST_CAPACITY>>, Vec<PairRanges>)> {
    let m = rec.markers();
    let mut tracker = Box::new(Tracker::<HOST_CAPACITY>::new(m, params.min_visibility)?);
    let mut pass = crate::infer::exact::ExactPass::new(m, params, rec.frames());
    let block_len = crate::infer::exact::ExactPass::BLOCK * m;
    let mut block = Vec::with_capacity(block_len);
    bar.start(rec.frames() as u64);
    for frame in rec.iter_frames() {
        block.extend_from_slice(tracker.push(frame)?);
        if block.len() == block_len {
            pass.push_block(&block);
            bar.advance(crate::infer::exact::ExactPass::BLOCK as u64);
            block.clear();
        }
    }
    if !block.is_empty() {
        pass.push_block(&block);
        bar.advance((block.len() / m) as u64);
    }
    bar.finish();
    Ok((Box::new(tracker.summary().clone()), pass.finish(params)))
}

/// The marker pass and the ranges of every pair: everything before the stages of
/// `infer_from_ranges`.
pub fn prepare(
    rec: &Recording,
    params: &Params,
    mode: Mode,
) -> Result<(Box<MarkerSummary<HOST_CAPACITY>>, Vec<PairRanges>)> {
    prepare_with(rec, params, mode, crate::progress::QUIET)
}

/// [`prepare`], showing the ranges' progress on `bar`.
pub fn prepare_with(
    rec: &Recording,
    params: &Params,
    mode: Mode,
    bar: &dyn Progress,
) -> Result<(Box<MarkerSummary<HOST_CAPACITY>>, Vec<PairRanges>)> {
    too_short(rec, params)?;
    let m = rec.markers();
    if mode == Mode::Exact && params.statistic == Statistic::Range && m >= 2 {
        return exact_by_blocks(rec, params, bar);
    }
    let (summary, samples) = marker_pass(rec, params)?;
    let mut ranges = if m < 2 {
        Vec::new()
    } else {
        match mode {
            Mode::Exact => exact_ranges_with(&samples, m, params, bar),
            Mode::Streaming => streaming_ranges_with(&samples, m, params, bar),
        }
    };
    if params.statistic == Statistic::Sd {
        if mode != Mode::Exact {
            return Err(fbm_nostd::Error::InvalidParameter(Invalid::Statistic).into());
        }
        for (r, sd) in ranges
            .iter_mut()
            .zip(distance_sd(&samples, m, params.min_common))
        {
            r.e = 4.0 * sd;
        }
    }
    bar.finish();
    Ok((summary, ranges))
}

/// The engine's storage for `m` markers, owned (the core takes it as slices).
pub struct Buffers {
    /// Pair states.
    pub pairs: Vec<PairState>,
    /// The ranges, once the engine has finished.
    pub ranges: Vec<PairRanges>,
}

impl Buffers {
    /// Zeroed buffers for `m` markers.
    pub fn new(m: usize) -> Self {
        Self {
            pairs: vec![PairState::EMPTY; pairs(m)],
            ranges: vec![PairRanges::UNKNOWN; pairs(m)],
        }
    }

    /// The core's view of them.
    pub fn storage(&mut self) -> fbm_nostd::engine::Storage<'_> {
        fbm_nostd::engine::Storage {
            pairs: &mut self.pairs,
            ranges: &mut self.ranges,
        }
    }
}

/// Runs inference on a recording.
pub fn infer(rec: &Recording, params: &Params, mode: Mode) -> Result<Outcome> {
    infer_with(rec, params, mode, crate::progress::QUIET)
}

/// [`infer`], showing the ranges' progress on `bar`.
pub fn infer_with(
    rec: &Recording,
    params: &Params,
    mode: Mode,
    bar: &dyn Progress,
) -> Result<Outcome> {
    let (summary, ranges) = prepare_with(rec, params, mode, bar)?;
    let mut scratch = vec![0.0f32; fbm_nostd::scratch_len(rec.markers())];
    let mut model = Box::new(infer_from_ranges_with(
        &summary,
        params,
        &ranges,
        &mut scratch,
        &Threads,
    )?);
    super::linkage::retree(&mut model, &ranges, params, rec)?;
    Ok(Outcome { model, ranges })
}

/// Frames of samples already in memory each split of the table takes at a time (fewer
/// splits than a replay's blocks; the progress bar moves once a block).
const TABLE_BLOCK: usize = 4096;

/// Frames the host replay hands the engine at a time (256 frames of 64 markers are 2 MB of
/// samples).
pub const REPLAY_BLOCK: usize = 256;

/// The core engine fed frame by frame, exactly as a device is: the reference a device's
/// model must equal (its tree by ranges: [`super::linkage::retree`] completes a
/// [`Tree::Function`](fbm_nostd::params::Tree::Function) tree from the frames).
pub fn replay(rec: &Recording, params: &Params) -> Result<Outcome> {
    replay_with(rec.markers(), params, |f| rec.iter_frames().try_for_each(f))
}

/// [`replay`] of `markers` markers on the frames `walk` hands over once, in order (a file
/// read frame by frame).
pub fn replay_with(
    markers: usize,
    params: &Params,
    walk: impl FnOnce(&mut dyn FnMut(&[Option<[f32; 3]>]) -> Result<()>) -> Result<()>,
) -> Result<Outcome> {
    let mut buffers = Buffers::new(markers);
    let mut engine = Box::new(fbm_nostd::Engine::<HOST_CAPACITY>::new(
        *params,
        markers,
        buffers.storage(),
    )?);
    // Frames go in by blocks, the pair table split over the threads: the same state, bit for
    // bit, as one push_frame per frame (the device's way).
    let block_len = REPLAY_BLOCK * markers.max(1);
    let mut block: Vec<Option<[f32; 3]>> = Vec::with_capacity(block_len);
    let mut samples = vec![MarkerSample::MISSING; block_len];
    walk(&mut |frame| {
        if frame.len() != markers {
            return Err(fbm_nostd::Error::FrameWidth {
                expected: fbm_nostd::error::count(markers),
                got: fbm_nostd::error::count(frame.len()),
            }
            .into());
        }
        block.extend_from_slice(frame);
        if block.len() >= block_len {
            engine.push_block(&block, &mut samples, &Threads)?;
            block.clear();
        }
        Ok(())
    })?;
    if !block.is_empty() {
        engine.push_block(&block, &mut samples, &Threads)?;
    }
    let model = Box::new(engine.finish()?);
    Ok(Outcome {
        model,
        ranges: buffers.ranges,
    })
}
