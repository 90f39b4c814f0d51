//! What is done to a recording between reading it and inferring from it, in this order:
//!
//! read ([`crate::formats`]) → **clean** (the selection of markers and frames, single-frame
//! spikes read as missing: [`despike`]; label swaps named: [`swaps`]) → **pool** (several
//! recordings of one subject as one: [`pool`]) → infer ([`crate::infer`]) → apply (joints,
//! smoothing, exports: [`crate::apply::joints`], [`crate::apply::smooth`],
//! [`crate::apply::export`]).
//!
//! [`Input`] is that path for every command, `fbm batch` and the Python package. The file's
//! own up axis is judged while reading (`formats::upaxis`), on the raw frames, so that the
//! whole and the streamed C3D readers agree.

pub mod despike;
pub mod pool;
pub mod stream;
pub mod swaps;

use crate::bail;
use crate::error::{Context, Result};
use crate::formats;
use crate::infer::settings::Settings;
use crate::progress::Progress;
use crate::recording::{Recording, Selection};
use std::path::Path;

/// How a recording is read for inference: which markers and frames, whether a damaged file
/// is refused, whether single-frame spikes are kept. Every command and `fbm batch` read
/// through it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Input {
    /// `--markers`, `--exclude`, `--frames`.
    pub selection: Selection,
    /// `--strict`: refuse a file the reader found damaged.
    pub strict: bool,
    /// `--keep-spikes`: keep single-frame spikes ([`despike`]) as recorded.
    pub keep_spikes: bool,
}

impl Input {
    /// Reads `path` (progress on `bar`), refuses it under `--strict` if the reader found
    /// damage, applies the selection, reads spikes as missing unless asked to keep them, and
    /// warns of label swaps.
    pub fn load_with(&self, path: &Path, bar: &dyn Progress) -> Result<Recording> {
        Ok(self.load_with_spikes(path, bar)?.0)
    }

    /// [`Input::load_with`], with where the spikes read as missing were (frame, marker; none
    /// when they are kept).
    pub fn load_with_spikes(
        &self,
        path: &Path,
        bar: &dyn Progress,
    ) -> Result<(Recording, Vec<(usize, usize)>)> {
        let rec = formats::read_recording_with(path, bar)?;
        self.refuse_damage(&rec.warnings)?;
        let name = path.display().to_string();
        let plan = rec
            .plan(&self.selection, rec.frames())
            .with_context(|| name.clone())?
            .named(&name);
        let mut rec = rec.take(&plan);
        let spikes = match self.keep_spikes {
            true => Vec::new(),
            false => despike::despike_with_warning(&mut rec, &name),
        };
        swaps::warn_swaps(&mut rec, &name);
        Ok((rec, spikes))
    }

    /// Reads every file of `files` as [`Input::load_with`] does (each with a fresh progress
    /// from `bar`) and pools them in order (one recording is itself), judging each one's
    /// motion with `settings` ([`pool::pool`]).
    pub fn load_all<P: AsRef<Path>, B: Progress>(
        &self,
        files: &[P],
        settings: &Settings,
        bar: impl Fn() -> B,
    ) -> Result<Recording> {
        let recs = files
            .iter()
            .map(|f| {
                let f = f.as_ref();
                Ok((f.display().to_string(), self.load_with(f, &bar())?))
            })
            .collect::<Result<Vec<_>>>()?;
        pool::pool(recs, settings)
    }

    /// Under `--strict`, refuses a recording whose reader found damage (its `warnings`).
    pub fn refuse_damage(&self, warnings: &[String]) -> Result<()> {
        if self.strict && !warnings.is_empty() {
            bail!(
                "{}\n(refused because of --strict; without it those samples are read as missing)",
                warnings.join("\n")
            );
        }
        Ok(())
    }
}
