//! A C3D recording read frame by frame from its file, each time it is walked, never whole:
//! what `fbm replay` uses on one C3D file, so that the host holds the core's budget and one
//! frame, not the recording (`docs/scale.md`). The frames are those [`super::Input`] gives
//! in memory (the same selection, the same spikes read as missing), in the same order,
//! decoded by the same [`Layout`], whose `settle` judges the file's marks and declared up on
//! the same raw frames as the whole reader.

use crate::error::{Context, Result};
use crate::formats::c3d::{self, Layout};
use crate::prepare::despike::{spike_warning, Despiker};
use crate::prepare::swaps::SwapFinder;
use crate::prepare::Input;
use crate::recording::{Plan, Recording};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// A C3D file opened for streamed reading.
pub struct Streamed {
    /// Everything but the samples, as the selection leaves it (`samples` empty); after a walk
    /// with spikes read as missing, its warnings count them.
    pub header: Recording,
    path: PathBuf,
    layout: Layout,
    honour: bool,
    plan: Plan,
    despike: bool,
    /// Whether a walk has put the spike and swap warnings in the header (every walk gives
    /// the same frames, so the first one tells).
    warned: bool,
}

impl Streamed {
    /// Opens `path` as `input` asks, when it is a C3D file (`None` for the formats that are
    /// read whole). Reads the header and parameters, then the frames once to learn whether
    /// the file fills its invalid marks.
    pub fn open(path: &Path, input: &Input) -> Result<Option<Streamed>> {
        let c3d = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
        if !c3d {
            return Ok(None);
        }
        crate::formats::check_file(path)?;
        let name = path.display().to_string();
        let mut layout = c3d::read_layout(path)?;
        let (at, fb, n) = (layout.data_at, layout.frame_bytes, layout.frames);
        let honour = layout.settle(|each| each_frame(path, at, fb, 0, n, each))?;
        input.refuse_damage(&layout.header.warnings)?;
        let plan = layout
            .header
            .plan(&input.selection, layout.frames)
            .with_context(|| name.clone())?
            .named(&name);
        Ok(Some(Streamed {
            header: layout.header.selected(&plan, Vec::new()),
            path: path.to_path_buf(),
            layout,
            honour,
            plan,
            despike: !input.keep_spikes,
            warned: false,
        }))
    }

    /// Frames the walk gives.
    pub fn frames(&self) -> usize {
        self.plan.end - self.plan.first
    }

    /// Reads the file again and hands every selected frame to `f`, in order; the first walk
    /// also looks for label swaps and puts the warnings of spikes read as missing and of swaps
    /// in the header.
    pub fn walk(&mut self, mut f: impl FnMut(&[Option<[f32; 3]>]) -> Result<()>) -> Result<()> {
        let (layout, plan) = (&self.layout, &self.plan);
        let mut all = Vec::with_capacity(layout.header.labels.len());
        let mut frame = Vec::with_capacity(plan.cols.len());
        let mut despiker = self.despike.then(Despiker::default);
        let mut swaps = (!self.warned).then(SwapFinder::default);
        let mut out = |fr: &[Option<[f32; 3]>]| {
            if let Some(s) = swaps.as_mut() {
                s.push(fr);
            }
            f(fr)
        };
        let (at, fb) = (layout.data_at, layout.frame_bytes);
        each_frame(&self.path, at, fb, plan.first, plan.end, &mut |b| {
            all.clear();
            layout.decode(b, self.honour, &mut all);
            frame.clear();
            frame.extend(plan.cols.iter().map(|&c| all[c]));
            match despiker.as_mut() {
                Some(d) => d.push(&frame, &mut out),
                None => out(&frame),
            }
        })?;
        if let Some(d) = despiker.as_mut() {
            d.finish(&mut out)?;
        }
        if let Some(swaps) = swaps {
            let (name, h) = (self.path.display().to_string(), &mut self.header);
            let spikes = despiker.and_then(|d| spike_warning(&d.found, &h.labels, &name));
            let swapped = swaps.warning(&h.labels, h.first_frame, &name);
            h.warnings.extend(spikes.into_iter().chain(swapped));
            self.warned = true;
        }
        Ok(())
    }
}

/// Reads frames `first..end` (of `frame_bytes` each, the first at byte `data_at`) of the C3D
/// file at `path` one at a time into a reused buffer.
fn each_frame(
    path: &Path,
    data_at: usize,
    frame_bytes: usize,
    first: usize,
    end: usize,
    f: &mut dyn FnMut(&[u8]) -> Result<()>,
) -> Result<()> {
    let cannot = || format!("{}: cannot read the file", path.display());
    let mut file = File::open(path).with_context(cannot)?;
    let at = data_at + first * frame_bytes;
    file.seek(SeekFrom::Start(at as u64)).with_context(cannot)?;
    let mut r = BufReader::with_capacity(1 << 20, file);
    let mut buf = vec![0u8; frame_bytes];
    for _ in first..end {
        r.read_exact(&mut buf).with_context(cannot)?;
        f(&buf)?;
    }
    Ok(())
}
