//! Whether a recording moves enough to infer from, judged as the core judges it (the 90th
//! percentile of the pairs' R^E against [`MIN_MOTION_RANGE`]), with the user's parameters,
//! on at most [`MOTION_FRAMES`] evenly spaced frames: what pooling asks of each recording
//! before it is pooled ([`crate::prepare::pool`]).

use crate::infer::exact::exact_ranges;
use crate::infer::pipeline::marker_pass;
use crate::recording::Recording;
use fbm_nostd::params::Params;

pub use fbm_nostd::infer::MIN_MOTION_RANGE;

/// Frames of a recording the check takes at most (evenly spaced), so that a long recording
/// costs no more than a short one. Measured on every recording of the shared data: the figure
/// from 2 000 frames is within 1.2 mm (0.3 %) of the one from all frames on the seven longer
/// than that (AlbertoINT 330.7 against 331.6 mm, 128analogchannels 4564.2 against 4565.4 mm),
/// far from the 20 mm it is judged by.
pub const MOTION_FRAMES: usize = 2000;

/// The 90th percentile of `rec`'s exact R^E (levels of `p`) over the pairs of its markers
/// present in at least `p.min_visibility` of [`MOTION_FRAMES`] evenly spaced frames. NaN when
/// no pair is known (too few frames or markers), which counts as no motion.
pub fn motion_p90(rec: &Recording, p: &Params) -> f32 {
    let m = rec.markers();
    let step = rec.frames().div_ceil(MOTION_FRAMES).max(1);
    let frames: Vec<&[Option<[f32; 3]>]> = rec.iter_frames().step_by(step).collect();
    let shown = |c: usize| frames.iter().filter(|f| f[c].is_some()).count();
    let used: Vec<bool> = (0..m)
        .map(|c| shown(c) as f32 >= p.min_visibility * frames.len() as f32)
        .collect();
    let thin = Recording {
        samples: frames.iter().flat_map(|f| f.iter().copied()).collect(),
        ..Recording::new(rec.labels.clone(), rec.rate, Vec::new(), rec.convention_up)
    };
    let Ok((_, samples)) = marker_pass(&thin, p) else {
        return f32::NAN;
    };
    let ranges = exact_ranges(&samples, m, p);
    let mut e = Vec::new();
    let mut k = 0;
    for a in 0..m {
        for b in a + 1..m {
            let r = ranges[k].e;
            k += 1;
            if used[a] && used[b] && r.is_finite() {
                e.push(r);
            }
        }
    }
    fbm_nostd::infer::motion_p90(&mut e)
}

/// Whether a recording with this [`motion_p90`] moves.
pub fn moves(p90: f32) -> bool {
    p90 >= MIN_MOTION_RANGE
}
