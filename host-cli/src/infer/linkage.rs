//! The tree by function on the host ([`fbm_nostd::linkage`]): after the model, the core's
//! [`Linkage`] fits a joint to every candidate pair of segments over the recording's frames,
//! and the tree becomes the minimum spanning tree over what those fits cost. The engine (a
//! device) keeps no frames for this second pass: the host, which holds them, runs it for the
//! exact, streaming and replayed models alike.

use super::pipeline::{HostModel, HOST_CAPACITY};
use crate::error::Result;
use crate::recording::Recording;
use fbm_nostd::linkage::{Linkage, PairFit, NEIGHBOURS, PASSES};
use fbm_nostd::params::{Params, Tree};
use fbm_nostd::ranges::PairRanges;

/// Re-trees `model` (built on `ranges` from `rec` with `p`) by function, when `p` asks for it
/// ([`Tree::Function`]); any other tree is left as it is.
pub fn retree(
    model: &mut HostModel,
    ranges: &[PairRanges],
    p: &Params,
    rec: &Recording,
) -> Result<()> {
    let reference = crate::apply::joints::pose_at(rec, model.steady_frame as usize);
    retree_with(model, ranges, p, &reference, |f| {
        rec.iter_frames().try_for_each(f)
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
    if p.tree != Tree::Function || model.segments.len() < 2 {
        return Ok(());
    }
    let mut pairs = vec![(0u16, 0u16); model.segments.len() * (NEIGHBOURS + 1)];
    let n = fbm_nostd::infer::tree_candidates(model, ranges, &mut pairs)?;
    pairs.truncate(n);
    let mut fits = vec![PairFit::default(); n];
    let edges = {
        let mut l = Linkage::<HOST_CAPACITY>::new(model, reference, &pairs, &mut fits);
        for _ in 0..PASSES {
            walk(&mut |frame| {
                l.push_frame(frame);
                Ok(())
            })?;
            l.end_pass();
        }
        let costs = (0..n).filter_map(|k| l.cost(k));
        pairs.iter().copied().zip(costs).collect::<Vec<_>>()
    };
    let mut weights = vec![((0, 0), 0.0); edges.len()];
    fbm_nostd::infer::retree(model, ranges, p, &edges, &mut weights)?;
    Ok(())
}
