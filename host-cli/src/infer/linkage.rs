//! The tree by function on the host ([`fbm_nostd::linkage`]): after the model, the core's
//! [`Linkage`] fits a joint to every candidate pair of segments over the recording's frames,
//! and the tree becomes the minimum spanning tree over what those fits cost. The engine (a
//! device) keeps no frames for this second pass: the host, which holds them, runs it for the
//! exact, streaming and replayed models alike.

use super::pipeline::{HostModel, HOST_CAPACITY};
use crate::error::Result;
use crate::recording::Recording;
use fbm_nostd::linkage::{step, Cost, Linkage, PairFit, NEIGHBOURS, PASSES};
use fbm_nostd::params::{Params, Tree};
use fbm_nostd::ranges::PairRanges;
use rayon::prelude::*;

/// Re-trees `model` (built on `ranges` from `rec` with `p`) by function, when `p` asks for it
/// ([`Tree::Function`]); any other tree is left as it is.
pub fn retree(
    model: &mut HostModel,
    ranges: &[PairRanges],
    p: &Params,
    rec: &Recording,
) -> Result<()> {
    if p.tree != Tree::Function || model.segments.len() < 2 {
        return Ok(());
    }
    let reference = crate::apply::joints::pose_at(rec, model.steady_frame as usize);
    let (pairs, mut fits) = candidates(model, ranges)?;
    let edges = {
        let mut l = Linkage::<HOST_CAPACITY>::new(model, &reference, &pairs, &mut fits);
        // The segment poses of the frames the fits take (at most FIT_FRAMES), once, on all
        // cores (the rigid fits are most of the work), then fed to both passes in frame order,
        // the pairs split over the threads: the same sums as push_frame, bit for bit.
        let g = l.segments().max(1);
        let frames: Vec<&[Option<[f32; 3]>]> =
            rec.iter_frames().step_by(step(model.frames)).collect();
        let mut poses = vec![None; frames.len() * g];
        poses
            .par_chunks_mut(g)
            .zip(frames.par_iter())
            .for_each(|(out, frame)| l.poses_into(frame, out));
        for _ in 0..PASSES {
            l.push_block(&frames, &poses, &super::pipeline::Threads);
            l.end_pass();
        }
        costs(&l, &pairs)
    };
    let mut weights = vec![((0, 0), 0.0); edges.len()];
    fbm_nostd::infer::retree(model, ranges, p, &edges, &mut weights)?;
    Ok(())
}

/// Candidate segment pairs and a fit for each.
type Candidates = (Vec<(u16, u16)>, Vec<PairFit>);

/// The candidate pairs of `model` and a fit for each.
fn candidates(model: &HostModel, ranges: &[PairRanges]) -> Result<Candidates> {
    let mut pairs = vec![(0u16, 0u16); model.segments.len() * (NEIGHBOURS + 1)];
    let n = fbm_nostd::infer::tree_candidates(model, ranges, &mut pairs)?;
    pairs.truncate(n);
    Ok((pairs, vec![PairFit::default(); n]))
}

/// Each pair's cost after the last pass.
fn costs(l: &Linkage<HOST_CAPACITY>, pairs: &[(u16, u16)]) -> Vec<((u16, u16), Cost)> {
    let costs = (0..pairs.len()).filter_map(|k| l.cost(k));
    pairs.iter().copied().zip(costs).collect()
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
    if p.tree != Tree::Function || model.segments.len() < 2 {
        return Ok(());
    }
    let (pairs, mut fits) = candidates(model, ranges)?;
    let edges = {
        let mut l = Linkage::<HOST_CAPACITY>::new(model, reference, &pairs, &mut fits);
        let every = step(model.frames);
        for _ in 0..PASSES {
            let mut at = 0usize;
            walk(&mut |frame| {
                if at.is_multiple_of(every) {
                    l.push_frame(frame);
                }
                at += 1;
                Ok(())
            })?;
            l.end_pass();
        }
        costs(&l, &pairs)
    };
    let mut weights = vec![((0, 0), 0.0); edges.len()];
    fbm_nostd::infer::retree(model, ranges, p, &edges, &mut weights)?;
    Ok(())
}
