//! The tree by function on the host ([`fbm_nostd::linkage`]): after the model, the core's
//! [`Linkage`] fits a joint to every candidate pair of segments over the recording's frames,
//! and the tree becomes the minimum spanning tree over what those fits cost. The engine (a
//! device) keeps no frames for this second pass: the host, which holds them, runs it for the
//! exact, streaming and replayed models alike.

use super::pipeline::{HostModel, HOST_CAPACITY};
use crate::error::Result;
use crate::recording::Recording;
use fbm_nostd::linkage::{step, Linkage, PairFit, NEIGHBOURS, PASSES};
use fbm_nostd::params::{Params, Tree};
use fbm_nostd::ranges::PairRanges;
use rayon::prelude::*;

/// The host's linkage type.
type HostLinkage<'a> = Linkage<'a, HOST_CAPACITY>;

/// Re-trees `model` (built on `ranges` from `rec` with `p`) by function, when `p` asks for it
/// ([`Tree::Function`]); any other tree is left as it is.
pub fn retree(
    model: &mut HostModel,
    ranges: &[PairRanges],
    p: &Params,
    rec: &Recording,
) -> Result<()> {
    if !wanted(model, p) {
        return Ok(());
    }
    let reference = crate::apply::joints::pose_at(rec, model.steady_frame as usize);
    let frames: Vec<&[Option<[f32; 3]>]> = rec.iter_frames().step_by(step(model.frames)).collect();
    // The segment poses of the frames the fits take (at most FIT_FRAMES), found once, on all
    // cores (the rigid fits are most of the work), then fed to both passes in frame order,
    // the pairs split over the threads: the same sums as push_frame, bit for bit.
    let mut poses: Option<Vec<_>> = None;
    by_function(model, ranges, p, &reference, |l| {
        let g = l.segments().max(1);
        let poses = poses.get_or_insert_with(|| {
            let mut out = vec![None; frames.len() * g];
            out.par_chunks_mut(g)
                .zip(frames.par_iter())
                .for_each(|(out, frame)| l.poses_into(frame, out));
            out
        });
        l.push_block(&frames, poses, &super::pipeline::Threads);
        Ok(())
    })
}

/// [`retree`] on frames that `walk` hands over once per pass (a file read again each time),
/// with the steady `reference` pose found beforehand.
pub fn retree_with(
    model: &mut HostModel,
    ranges: &[PairRanges],
    p: &Params,
    reference: &[Option<[f32; 3]>],
    mut walk: impl FnMut(&mut dyn FnMut(&[Option<[f32; 3]>]) -> Result<()>) -> Result<()>,
) -> Result<()> {
    if !wanted(model, p) {
        return Ok(());
    }
    let every = step(model.frames);
    by_function(model, ranges, p, reference, |l| {
        let mut at = 0usize;
        walk(&mut |frame| {
            if at.is_multiple_of(every) {
                l.push_frame(frame);
            }
            at += 1;
            Ok(())
        })
    })
}

/// Whether `model` is to be re-treed: a tree by function asked for, two segments at least.
fn wanted(model: &HostModel, p: &Params) -> bool {
    p.tree == Tree::Function && model.segments.len() >= 2
}

/// The fits of `model`'s candidate pairs, each of the [`PASSES`] fed by `pass`, then the core's
/// tree over their costs.
fn by_function(
    model: &mut HostModel,
    ranges: &[PairRanges],
    p: &Params,
    reference: &[Option<[f32; 3]>],
    mut pass: impl FnMut(&mut HostLinkage) -> Result<()>,
) -> Result<()> {
    let mut pairs = vec![(0u16, 0u16); model.segments.len() * (NEIGHBOURS + 1)];
    let n = fbm_nostd::infer::tree_candidates(model, ranges, &mut pairs)?;
    pairs.truncate(n);
    let mut fits = vec![PairFit::default(); n];
    let edges: Vec<_> = {
        let mut l = HostLinkage::new(model, reference, &pairs, &mut fits);
        for _ in 0..PASSES {
            pass(&mut l)?;
            l.end_pass();
        }
        let costs = (0..n).filter_map(|k| l.cost(k));
        pairs.iter().copied().zip(costs).collect()
    };
    let mut weights = vec![((0, 0), 0.0); edges.len()];
    fbm_nostd::infer::retree(model, ranges, p, &edges, &mut weights)?;
    Ok(())
}
