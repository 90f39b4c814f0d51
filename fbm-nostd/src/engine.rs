//! The streaming engine: frames in one at a time, a [`Model`] out, in caller-owned storage.

use crate::error::{count, Buffer, Error};
use crate::infer::infer_from_ranges;
use crate::model::Model;
use crate::params::Params;
use crate::ranges::{self, MarkerSample, PairRanges, PairState, RangeConfig};
use crate::steady::Tracker;

/// Caller-owned buffers sized for `m` markers (see [`Storage::check`]).
#[derive(Debug)]
pub struct Storage<'a> {
    /// Streaming state of every pair: `pairs(m)` entries, 112 bytes each.
    pub pairs: &'a mut [PairState],
    /// Final ranges: `pairs(m)` entries, 8 bytes each.
    pub ranges: &'a mut [PairRanges],
}

impl Storage<'_> {
    /// Bytes of storage for `m` markers: pair states and ranges. The later stages need no
    /// more: once the ranges are out, the pair table is their workspace (28 floats a pair,
    /// more than [`crate::scratch_len`] for every marker count).
    pub const fn bytes(m: usize) -> usize {
        crate::pairs(m) * (core::mem::size_of::<PairState>() + core::mem::size_of::<PairRanges>())
    }

    /// Checks that every buffer holds what `m` markers need.
    pub fn check(&self, m: usize) -> Result<(), Error> {
        let need = crate::pairs(m);
        for (what, got) in [
            (Buffer::Pairs, self.pairs.len()),
            (Buffer::Ranges, self.ranges.len()),
        ] {
            if got < need {
                return Err(Error::BufferTooSmall {
                    what,
                    needed: count(need),
                    got: count(got),
                });
            }
        }
        Ok(())
    }
}

/// Streaming FBM inference for up to `M` markers.
#[derive(Debug)]
pub struct Engine<'a, const M: usize> {
    params: Params,
    cfg: RangeConfig,
    tracker: Tracker<M>,
    storage: Storage<'a>,
}

impl<'a, const M: usize> Engine<'a, M> {
    /// An engine for `markers` markers; clears `storage`.
    pub fn new(params: Params, markers: usize, storage: Storage<'a>) -> Result<Self, Error> {
        params.validate()?;
        if params.statistic != crate::params::Statistic::Range {
            return Err(Error::InvalidParameter(crate::error::Invalid::Statistic));
        }
        storage.check(markers)?;
        let tracker = Tracker::new(markers, params.min_visibility)?;
        let n = crate::pairs(markers);
        storage.pairs[..n].fill(PairState::EMPTY);
        Ok(Self {
            cfg: RangeConfig::new(&params),
            params,
            tracker,
            storage,
        })
    }

    /// Feeds one frame: one entry per marker, `None` (or a non-finite value) when missing.
    pub fn push_frame(&mut self, frame: &[Option<[f32; 3]>]) -> Result<(), Error> {
        let index = self.tracker.summary().frames;
        let samples = self.tracker.push(frame)?;
        let n = crate::pairs(samples.len());
        ranges::update_pairs(&self.cfg, samples, &mut self.storage.pairs[..n], 0, index);
        Ok(())
    }

    /// Feeds a block of consecutive frames (`markers` entries each, laid end to end), the
    /// pair table split through `join` (a host's threads; [`crate::gmm::Serial`] on a device):
    /// the same state, bit for bit, as [`Engine::push_frame`] on each frame. `samples` holds
    /// the block's marker samples (at least `frames.len()` entries).
    pub fn push_block<J: crate::gmm::Join + Sync>(
        &mut self,
        frames: &[Option<[f32; 3]>],
        samples: &mut [MarkerSample],
        join: &J,
    ) -> Result<(), Error> {
        let m = self.tracker.summary().markers;
        if m == 0 || samples.len() < frames.len() {
            return Err(Error::BufferTooSmall {
                what: Buffer::Scratch,
                needed: count(frames.len()),
                got: count(samples.len()),
            });
        }
        let first = self.frames();
        for (frame, out) in frames.chunks(m).zip(samples.chunks_mut(m)) {
            out[..frame.len()].copy_from_slice(self.tracker.push(frame)?);
        }
        let n = crate::pairs(m);
        let used = frames.len() / m * m;
        ranges::update_block(
            &self.cfg,
            &samples[..used],
            m,
            &mut self.storage.pairs[..n],
            first,
            join,
        );
        Ok(())
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> u32 {
        self.tracker.summary().frames
    }

    /// Runs every later stage and returns the model.
    pub fn finish(self) -> Result<Model<M>, Error> {
        let Engine {
            params,
            cfg,
            tracker,
            storage,
        } = self;
        let summary = tracker.summary();
        let n = crate::pairs(summary.markers);
        let (table, ranges) = (&mut storage.pairs[..n], &mut storage.ranges[..n]);
        for (out, state) in ranges.iter_mut().zip(table.iter()) {
            *out = ranges::finish_pair(&cfg, state);
        }
        // The states are spent: their bytes become the later stages' f32 workspace.
        let work: &mut [f32] =
            bytemuck::try_cast_slice_mut(table).map_err(|_| Error::BufferTooSmall {
                what: Buffer::Scratch,
                needed: count(crate::scratch_len(summary.markers)),
                got: 0,
            })?;
        infer_from_ranges(summary, &params, ranges, work)
    }
}
