//! Every stage after `ranges`: visibility filter, relationship thresholds, TDCB order,
//! clustering and parents. The streaming engine and the host's exact mode both end here,
//! so they differ only in how the ranges were computed.

use crate::cluster::{self, Thresholds, NONE};
use crate::error::{count, Buffer, Error};
use crate::gmm::{Join, Serial};
use crate::model::{MarkerStatus, Measure, Model, Segment, Warning};
use crate::params::{CoherenceRule, Params, Root, Segmentation, Tree};
use crate::parents::{self, Clusters};
use crate::ranges::{percentile_type7, PairRanges, RangeMatrix};
use crate::steady::MarkerSummary;
use crate::threshold::{self, Relationship};
use crate::{linkage, pairs, spanning, spectral, tdcb};

/// Below this 90th percentile of R^E (mm) a recording counts as motionless. Measured on every
/// recording of the shared data (`docs/design-changes.md`): static trials and still poses
/// reach 0.8–5.9 mm (cadop-pyCGM's static trial 5.9, C3D.ORG sample 26's standing trials 2.6
/// and 3.8), the least moving recording with motion 41.5 mm (a face, C3D.ORG sample 29), the
/// next 95 mm; 20 mm is over three times the stillest static trial and half the face.
pub const MIN_MOTION_RANGE: f32 = 20.0;

/// The 90th percentile of the finite ranges `vals` (sorted in place; NaN when none), the
/// figure [`MIN_MOTION_RANGE`] judges.
pub fn motion_p90(vals: &mut [f32]) -> f32 {
    vals.sort_unstable_by(f32::total_cmp);
    if vals.is_empty() {
        return f32::NAN;
    }
    percentile_type7(vals.len() as u32, 0.9, |i| vals[i as usize])
}

/// R^E below this (mm) comes from computed points (model outputs rigid to float precision):
/// no measured marker pair keeps its distance that steady. Such pairs are clustered but left
/// out of the R^E mixture fit, where a class at zero would pin T_R to it. (R^C of real rigid
/// pairs can be that small, so R^C is fitted whole.)
pub const MIN_MEASURED_RANGE: f32 = 0.05;

/// Runs the stages after `ranges`. `ranges` is the full pair table of `summary.markers`
/// markers; `scratch` holds at least [`crate::scratch_len`] of them.
pub fn infer_from_ranges<const M: usize>(
    summary: &MarkerSummary<M>,
    params: &Params,
    ranges: &[PairRanges],
    scratch: &mut [f32],
) -> Result<Model<M>, Error> {
    infer_from_ranges_with(summary, params, ranges, scratch, &Serial)
}

/// [`infer_from_ranges`] with the mixture fits' independent EM starts run by `join` (a host
/// passes a thread pool's join; the model is the same bit for bit).
pub fn infer_from_ranges_with<const M: usize>(
    summary: &MarkerSummary<M>,
    params: &Params,
    ranges: &[PairRanges],
    scratch: &mut [f32],
    join: &impl Join,
) -> Result<Model<M>, Error> {
    params.validate()?;
    let m = summary.markers;
    if m > M {
        return Err(Error::TooManyMarkers {
            markers: count(m),
            capacity: count(M),
        });
    }
    let r = RangeMatrix::new(m, ranges).ok_or(Error::BufferTooSmall {
        what: Buffer::Ranges,
        needed: count(pairs(m)),
        got: count(ranges.len()),
    })?;
    if scratch.len() < crate::scratch_len(m) {
        return Err(Error::BufferTooSmall {
            what: Buffer::Scratch,
            needed: count(crate::scratch_len(m)),
            got: count(scratch.len()),
        });
    }
    if summary.frames == 0 {
        return Err(Error::NoFrames);
    }
    let mut model = empty_model(summary);
    let used = select_markers(summary, params, &mut model);
    if used.len() < 3 {
        return Err(Error::TooFewMarkers {
            usable: count(used.len()),
        });
    }
    let (range_e, range_c) = relationships(summary, params, &r, &used, scratch, &mut model, join)?;
    model.range_e = range_e;
    model.range_c = range_c;
    if used.iter().any(|&i| !summary.steady_known[i as usize]) {
        return Err(Error::NoSteadyFrame);
    }
    if summary.steady_filled > 0 {
        model.warn(Warning::SteadyFrameFilled {
            markers: summary.steady_filled,
        });
    }
    let floor_sd = summary.floor.map(|w| w.sd());
    let axis = tdcb::main_axis(
        params,
        &summary.steady_pose[..m],
        &used,
        &tdcb::Floor {
            sd: &floor_sd,
            switches: &summary.floor_switches,
        },
        summary.whole_axis(),
    )?;
    model.axis = axis;
    if axis.up_from_data {
        model.warn(Warning::UpFromData { axis: axis.up.axis });
    }
    if axis.horizontal && params.root_marker.is_none() {
        model.warn(Warning::HorizontalBody);
    }
    let mut order = [0u16; M];
    tdcb::order(
        &summary.steady_pose[..m],
        &used,
        &axis,
        params.buckets,
        &mut order[..used.len()],
    );
    model.order.clear();
    let _ = model.order.extend_from_slice(&order[..used.len()]);
    let t = Thresholds {
        e: params.t_r.unwrap_or(range_e.threshold),
        c: params.t_c.unwrap_or(range_c.threshold),
    };
    model.range_e.threshold = t.e;
    model.range_c.threshold = t.c;
    build_tree(&mut model, &r, &t, params, scratch);
    Ok(model)
}

fn empty_model<const M: usize>(summary: &MarkerSummary<M>) -> Model<M> {
    Model {
        present: summary.present,
        steady_frame: summary.steady_frame,
        ..Model::blank(summary.markers, summary.frames)
    }
}

/// Markers present often enough, in index order; the others get their status and warning.
fn select_markers<const M: usize>(
    s: &MarkerSummary<M>,
    p: &Params,
    model: &mut Model<M>,
) -> heapless::Vec<u16, M> {
    let mut used = heapless::Vec::new();
    let need = p.min_visibility * s.frames as f32;
    for k in 0..s.markers {
        let present = s.present[k];
        model.status[k] = if present == 0 {
            MarkerStatus::NeverPresent
        } else if (present as f32) < need {
            model.warn(Warning::LowVisibility { marker: k as u16 });
            MarkerStatus::LowVisibility { present }
        } else {
            let _ = used.push(k as u16);
            MarkerStatus::Used
        };
    }
    used
}

/// Copies the finite ranges of used pairs of one measure into `out`; returns (count, unknown).
fn collect(r: &RangeMatrix, used: &[u16], measure: Measure, out: &mut [f32]) -> (usize, u32) {
    let (mut n, mut unknown) = (0, 0);
    for (x, &a) in used.iter().enumerate() {
        for &b in &used[x + 1..] {
            let v = r.get(a as usize, b as usize);
            let v = if measure == Measure::Distance {
                v.e
            } else {
                v.c
            };
            if !v.is_finite() {
                unknown += 1;
            } else if n < out.len() {
                out[n] = v;
                n += 1;
            }
        }
    }
    (n, unknown)
}

fn relationships<const M: usize>(
    s: &MarkerSummary<M>,
    p: &Params,
    r: &RangeMatrix,
    used: &[u16],
    scratch: &mut [f32],
    model: &mut Model<M>,
    join: &impl Join,
) -> Result<(Relationship, Relationship), Error> {
    let (n, unknown) = collect(r, used, Measure::Distance, scratch);
    if n == 0 {
        return Err(Error::NoCommonSamples);
    }
    if unknown > 0 {
        model.warn(Warning::UnknownPairs { pairs: unknown });
    }
    let vals = &mut scratch[..n];
    let p90 = motion_p90(vals);
    if p90 < MIN_MOTION_RANGE {
        return Err(Error::NoMotion {
            median_speed: median_speed(s, used, scratch),
            p90_range: p90,
        });
    }
    let e = threshold::relationship(
        measured(vals)?,
        p.domain,
        p.s_r,
        p.crossing,
        p.natural_break,
        p.em(),
        join,
    )?;
    let (n, _) = collect(r, used, Measure::Coherence, scratch);
    if n == 0 {
        return Err(Error::NoCommonSamples);
    }
    let mut c = threshold::relationship(
        &mut scratch[..n],
        p.domain,
        p.s_g,
        p.crossing,
        p.natural_break,
        p.em(),
        join,
    )?;
    if p.coherence_rule == CoherenceRule::Calibrated {
        let k = same_by_distance(r, used, e.threshold, scratch);
        if let Some(bound) = threshold::log_upper_fence(&mut scratch[..k]) {
            // Never above the median pair: a few scattered same-segment values must not
            // switch the coherence test off.
            c.threshold = c.threshold.max(bound.min(c.median));
        }
    }
    for (rel, measure) in [(&e, Measure::Distance), (&c, Measure::Coherence)] {
        let g = &rel.gmm;
        if g.means[1] - g.means[0] < g.sds[0].max(g.sds[1]) {
            model.warn(Warning::GmmOverlap { measure });
        }
    }
    Ok((e, c))
}

/// Writes into `out` the finite R^C of used pairs whose R^E is within `t_e`; returns how many.
fn same_by_distance(r: &RangeMatrix, used: &[u16], t_e: f32, out: &mut [f32]) -> usize {
    let mut n = 0;
    for (x, &a) in used.iter().enumerate() {
        for &b in &used[x + 1..] {
            let v = r.get(a as usize, b as usize);
            if v.e <= t_e && v.c.is_finite() && n < out.len() {
                out[n] = v.c;
                n += 1;
            }
        }
    }
    n
}

/// The sorted R^E values from [`MIN_MEASURED_RANGE`] up: what the R^E mixture is fitted to.
fn measured(sorted: &mut [f32]) -> Result<&mut [f32], Error> {
    let first = sorted.partition_point(|&v| v < MIN_MEASURED_RANGE);
    let rest = &mut sorted[first..];
    if rest.is_empty() {
        return Err(Error::NoCommonSamples);
    }
    Ok(rest)
}

/// Median over used markers of the mean gradient length (mm per frame).
fn median_speed<const M: usize>(s: &MarkerSummary<M>, used: &[u16], scratch: &mut [f32]) -> f32 {
    let mut n = 0;
    for &k in used {
        let k = k as usize;
        if s.speed_count[k] > 0 && n < scratch.len() {
            scratch[n] = s.speed_sum[k] / s.speed_count[k] as f32;
            n += 1;
        }
    }
    let v = &mut scratch[..n];
    v.sort_unstable_by(f32::total_cmp);
    if n == 0 {
        return 0.0;
    }
    percentile_type7(n as u32, 0.5, |i| v[i as usize])
}

/// The markers of segment `g` in TDCB order.
fn members_of<const M: usize>(cl: &Clusters, g: usize) -> heapless::Vec<u16, M> {
    let mut members = heapless::Vec::new();
    for &i in cl.order {
        if cl.cluster_of.get(i as usize) == Some(&(g as u16)) {
            let _ = members.push(i);
        }
    }
    members
}

/// A segment of 2 markers or more counts as a rigid prop (a box, a wheelchair frame) when its
/// widest within-segment R^E is below this share of the typical segment's nearest one (the
/// upper median over segments of their members' median nearest R^E): markers on one
/// rigid object keep their distances to the noise of the cameras, markers on skin do not. It
/// only keeps a prop from being the root: a rigid pair on the body (a sternum pair) that is
/// taken for one moves the root to the next segment down, still at the top of the body.
pub const PROP_RATIO: f32 = 0.5;

/// The widest within-segment R^E of each segment into `widest` (NaN below 2 markers), and the
/// median over segments of 2 markers or more of their median nearest within-segment R^E.
fn rigidity<const M: usize>(cl: &Clusters, r: &RangeMatrix, widest: &mut [f32; M]) -> f32 {
    let k = cl.seeds.len().min(M);
    let mut typical = [0.0f32; M];
    let mut n = 0;
    for (g, widest) in widest.iter_mut().enumerate().take(k) {
        let members = members_of::<M>(cl, g);
        let mut w = f32::NAN;
        for (x, &a) in members.iter().enumerate() {
            for &b in &members[x + 1..] {
                let e = r.get(a as usize, b as usize).e;
                w = if w.is_nan() { e } else { w.max(e) };
            }
        }
        *widest = w;
        let near = spectral::nearest_within::<M>(r, &members);
        if near.is_finite() {
            typical[n] = near;
            n += 1;
        }
    }
    let v = &mut typical[..n];
    v.sort_unstable_by(f32::total_cmp);
    if n == 0 {
        f32::NAN
    } else {
        v[n / 2]
    }
}

/// The root of the spanning tree: the segment of the top of the body (segment 0), or when that
/// is a rigid prop ([`PROP_RATIO`]) the first segment in TDCB order that is not.
fn body_root<const M: usize>(model: &Model<M>, cl: &Clusters, r: &RangeMatrix) -> usize {
    let mut widest = [f32::NAN; M];
    let typical = rigidity(cl, r, &mut widest);
    let size = |g: usize| model.segments.get(g).map_or(0, |s| s.size);
    let prop = |g: usize| size(g) >= 2 && widest[g] < PROP_RATIO * typical;
    (0..cl.seeds.len().min(M)).find(|&g| !prop(g)).unwrap_or(0)
}

/// Each segment's confidence and merge ratio (no warning: see [`Warning::MayHoldTwo`]).
fn assess<const M: usize>(model: &mut Model<M>, cl: &Clusters, r: &RangeMatrix, work: &mut [f32]) {
    let k = cl.seeds.len();
    for g in 0..k {
        let members = members_of::<M>(cl, g);
        let within = spectral::nearest_within::<M>(r, &members);
        let closest = (0..k)
            .filter(|&h| h != g)
            .map(|h| spanning::cost(cl, r, &spanning::Weights::DISTANCE, g as u16, h as u16))
            .fold(f32::INFINITY, f32::min);
        let ratio = spectral::merge_ratio::<M>(r, &members, work);
        let known = within.is_finite() && closest.is_finite() && closest > 0.0;
        if let Some(seg) = model.segments.get_mut(g) {
            seg.confidence = known.then(|| (1.0 - within / closest).clamp(0.0, 1.0));
            seg.merge_ratio = ratio.is_finite().then_some(ratio);
        }
    }
}

/// The root `p` asks for, given the tree's `parent`s: the segment of the root marker, the
/// hub ([`spanning::hub`], ties to the larger of the segments' `sizes`) or `top`.
fn chosen_root<const M: usize>(
    sizes: &[u16; M],
    segment_of: &[u16; M],
    p: &Params,
    top: usize,
    parent: &[u16],
) -> usize {
    let k = parent.len();
    let forced = p
        .root_marker
        .and_then(|i| segment_of.get(i as usize))
        .map(|&g| g as usize)
        .filter(|&g| g < k);
    match (forced, p.root) {
        (Some(g), _) => g,
        (None, Root::Hub) => spanning::hub::<M>(parent, |g| sizes[g]),
        (None, Root::Top) => top,
    }
}

/// The model's segments as the parent stage sees them: its seeds (into `seeds`) and ranges.
fn clusters_of<'a, const M: usize>(
    model: &'a Model<M>,
    ranges: &'a [PairRanges],
    seeds: &'a mut [u16; M],
) -> Result<(Clusters<'a>, RangeMatrix<'a>), Error> {
    let m = model.markers;
    let r = RangeMatrix::new(m, ranges).ok_or(Error::BufferTooSmall {
        what: Buffer::Ranges,
        needed: count(pairs(m)),
        got: count(ranges.len()),
    })?;
    let k = model.segments.len().min(M);
    for (s, seg) in seeds.iter_mut().zip(model.segments.iter()) {
        *s = seg.seed;
    }
    let cl = Clusters {
        order: &model.order,
        cluster_of: &model.segment_of,
        seeds: &seeds[..k],
    };
    Ok((cl, r))
}

/// The thresholds `model` was segmented with.
fn thresholds_of<const M: usize>(model: &Model<M>) -> Thresholds {
    Thresholds {
        e: model.range_e.threshold,
        c: model.range_c.threshold,
    }
}

/// The candidate segment pairs of the tree by function ([`linkage::candidates`]) of `model`,
/// built on `ranges`, into `out`; returns how many.
pub fn tree_candidates<const M: usize>(
    model: &Model<M>,
    ranges: &[PairRanges],
    out: &mut [(u16, u16)],
) -> Result<usize, Error> {
    let mut seeds = [0u16; M];
    let (cl, r) = clusters_of(model, ranges, &mut seeds)?;
    let mut edges = [(0u16, 0u16); M];
    let mut n = 0;
    for (c, seg) in model.segments.iter().enumerate().take(M) {
        if let Some(p) = seg.parent {
            edges[n] = (c as u16, p);
            n += 1;
        }
    }
    let t = thresholds_of(model);
    Ok(linkage::candidates::<M>(&cl, &r, &t, &edges[..n], out))
}

/// Re-trees `model` by function: its parents become the minimum spanning tree over `edges`
/// (segment pair, [`linkage::Linkage::cost`]) weighed by [`linkage::Cost::weight`], hung as
/// `p` says (root marker, hub or top of the body), each segment's extended set taken anew
/// from its new parent (`ranges`: the ranges the model was built on; the weights go into
/// `weights`, one per edge, at most `M` × ([`linkage::NEIGHBOURS`] + 1) used).
pub fn retree<const M: usize>(
    model: &mut Model<M>,
    ranges: &[PairRanges],
    p: &Params,
    edges: &[((u16, u16), linkage::Cost)],
    weights: &mut [((u16, u16), f32)],
) -> Result<(), Error> {
    let mut seeds = [0u16; M];
    let snapshot = model.clone();
    let (cl, r) = clusters_of(&snapshot, ranges, &mut seeds)?;
    let t = thresholds_of(&snapshot);
    let w = spanning::Weights::of(&t);
    let n = edges.len().min(weights.len());
    for (out, &((a, b), cost)) in weights.iter_mut().zip(edges.iter()) {
        *out = ((a, b), cost.weight(spanning::cost(&cl, &r, &w, a, b)));
    }
    let k = cl.seeds.len();
    let mut sizes = [0u16; M];
    for (s, seg) in sizes.iter_mut().zip(model.segments.iter()) {
        *s = seg.size;
    }
    let top = body_root(&snapshot, &cl, &r);
    let mut parent = [NONE; M];
    let hang = |tree: &[u16]| chosen_root::<M>(&sizes, &snapshot.segment_of, p, top, tree);
    linkage::tree::<M>(k, &mut weights[..n], &mut parent[..k], hang);
    for (c, &up) in parent.iter().enumerate().take(k) {
        let link = parents::link(&cl, &r, &t, c, up, cl.order);
        let truncated = Warning::ExtendedTruncated { segment: c as u16 };
        if link.dropped > 0 && !model.warnings.contains(&truncated) {
            model.warn(truncated);
        }
        if let Some(seg) = model.segments.get_mut(c) {
            seg.parent = (link.parent != NONE).then_some(link.parent);
            seg.extended = link.extended;
        }
    }
    Ok(())
}

/// Segments, parents and segment records.
fn build_tree<const M: usize>(
    model: &mut Model<M>,
    r: &RangeMatrix,
    t: &Thresholds,
    p: &Params,
    work: &mut [f32],
) {
    let mut seeds = [0u16; M];
    let m = model.markers;
    let k = match p.segmentation {
        Segmentation::Threshold => {
            cluster::cluster(&model.order, r, t, &mut model.segment_of[..m], &mut seeds)
        }
        Segmentation::Spectral => spectral::segments::<M>(
            &model.order,
            r,
            &p.spectral(),
            work,
            &mut model.segment_of[..m],
            &mut seeds,
        ),
    };
    let order = model.order.clone();
    let segment_of = model.segment_of;
    let cl = Clusters {
        order: &order,
        cluster_of: &segment_of,
        seeds: &seeds[..k],
    };
    model.segments.clear();
    for (c, &seed) in seeds.iter().enumerate().take(k) {
        let size = segment_of
            .iter()
            .take(m)
            .filter(|&&s| s == c as u16)
            .count();
        let _ = model.segments.push(Segment {
            seed,
            parent: None,
            extended: heapless::Vec::new(),
            size: size as u16,
            confidence: None,
            merge_ratio: None,
        });
    }
    assess(model, &cl, r, work);
    let mut sizes = [0u16; M];
    for (s, seg) in sizes.iter_mut().zip(model.segments.iter()) {
        *s = seg.size;
    }
    let mut dropped = [0u16; M];
    let root = match p.tree {
        Tree::Spanning | Tree::Function => body_root(model, &cl, r),
        Tree::Voting => 0,
    };
    let on_link = |c: usize, link: parents::Link| {
        if let Some(seg) = model.segments.get_mut(c) {
            seg.parent = (link.parent != NONE).then_some(link.parent);
            seg.extended = link.extended;
            dropped[c] = link.dropped;
        }
    };
    match p.tree {
        Tree::Voting => {
            let (mut parent, mut votes, mut sums) = ([NONE; M], [0u16; M], [0.0f32; M]);
            let scratch = parents::Scratch {
                parent: &mut parent,
                votes: &mut votes,
                sums: &mut sums,
            };
            parents::parents(&cl, r, t, p.candidates as usize, scratch, on_link);
        }
        Tree::Spanning | Tree::Function => {
            let hang = |parent: &[u16]| chosen_root::<M>(&sizes, &segment_of, p, root, parent);
            spanning::spanning::<M>(&cl, r, t, root, hang, on_link)
        }
    }
    let singles = model.segments.iter().filter(|s| s.size == 1).count();
    if singles > 0 {
        model.warn(Warning::SingleMarkerSegments {
            segments: singles as u16,
        });
    }
    for (c, &d) in dropped.iter().enumerate().take(k) {
        if d > 0 {
            model.warn(Warning::ExtendedTruncated { segment: c as u16 });
        }
    }
}
