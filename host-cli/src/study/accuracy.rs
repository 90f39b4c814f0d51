//! Accuracy sweeps over synthetic rigs and real recordings: generate (or read), infer, score
//! against the truth. Used by the end-to-end tests (with bounds) and by `fbm sweep`, which
//! writes the tables in `docs/`.

use crate::error::Result;
use crate::infer::document::segments_json;
use crate::infer::method::Method;
use crate::infer::pipeline::{self, HostModel, Mode};
use crate::infer::settings::Settings;
use crate::recording::Recording;
use crate::study::eval::{score, Score};
use crate::study::synth::{self, RigKind, SynthOptions, Truth};
use fbm_nostd::infer::infer_from_ranges;
use fbm_nostd::params::{CoherenceRule, Crossing, Domain};
use fbm_nostd::ranges::PairRanges;

/// A named set of method choices compared in the sweep.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Short name for tables.
    pub name: &'static str,
    /// Parameters (the recording's own convention is added by [`Settings::params`]).
    pub params: Settings,
}

/// The variants of `docs/accuracy.md`: the paper, DESIGN §12's log-domain change, this
/// project's default (spectral segments, spanning tree), its threshold stage with the paper's
/// clustering and voting, and that variant with each threshold change undone (the thresholds
/// decide the segments only under threshold clustering).
pub fn variants() -> Vec<Variant> {
    let d = Settings::default();
    let t = Method::FbmThreshold.apply(d.clone());
    vec![
        Variant {
            name: "paper (linear, weighted o12, eq. 9)",
            params: d.clone().paper(),
        },
        Variant {
            name: "paper + log domain",
            params: Settings {
                gmm_domain: Domain::Log,
                ..d.clone().paper()
            },
        },
        Variant {
            name: "fbm default (spectral segments, spanning tree)",
            params: d.clone(),
        },
        Variant {
            name: "fbm without the split's noise floor (--split-floor 0)",
            params: Settings {
                split_floor: 0.0,
                ..d
            },
        },
        Variant {
            name: "fbm thresholds, threshold clustering, voting",
            params: t.clone(),
        },
        Variant {
            name: "thresholds: linear domain",
            params: Settings {
                gmm_domain: Domain::Linear,
                ..t.clone()
            },
        },
        Variant {
            name: "thresholds: weighted o12",
            params: Settings {
                crossing: Crossing::Weighted,
                ..t.clone()
            },
        },
        Variant {
            name: "thresholds: no natural break",
            params: Settings {
                natural_break: false,
                ..t.clone()
            },
        },
        Variant {
            name: "thresholds: weighted o12, no natural break",
            params: Settings {
                crossing: Crossing::Weighted,
                natural_break: false,
                ..t.clone()
            },
        },
        Variant {
            name: "thresholds: T_C by eq. 9",
            params: Settings {
                coherence_rule: CoherenceRule::Eq9,
                ..t
            },
        },
    ]
}

/// The standard grid: every rig × noise × gap share × seed.
pub fn grid(
    rigs: &[RigKind],
    noise: &[f64],
    gaps: &[f64],
    seeds: std::ops::Range<u64>,
    frames: usize,
) -> Vec<SynthOptions> {
    let mut out = Vec::new();
    for &rig in rigs {
        for &n in noise {
            for &g in gaps {
                for seed in seeds.clone() {
                    out.push(SynthOptions {
                        rig,
                        frames,
                        noise: n,
                        gaps: g,
                        seed,
                        ..SynthOptions::default()
                    });
                }
            }
        }
    }
    out
}

/// Ranges and marker pass of a recording, computed once and scored under many variants.
pub struct Prepared {
    rec: Recording,
    mode: Mode,
    summary: Box<fbm_nostd::steady::MarkerSummary<{ pipeline::HOST_CAPACITY }>>,
    ranges: Vec<PairRanges>,
}

impl Prepared {
    /// Runs the marker pass and the ranges of `mode` (they do not depend on the variants).
    pub fn new(rec: Recording, mode: Mode) -> Result<Self> {
        let p = Settings::default().params(&rec)?;
        let (summary, ranges) = pipeline::prepare(&rec, &p, mode)?;
        Ok(Self {
            rec,
            mode,
            summary,
            ranges,
        })
    }

    /// The model under `settings` (their mode is this preparation's).
    pub fn model(&self, settings: &Settings) -> Result<Box<HostModel>> {
        let p = settings.params(&self.rec)?;
        let mut scratch = vec![0.0; fbm_nostd::scratch_len(self.rec.markers())];
        let mut model = Box::new(infer_from_ranges(
            &self.summary,
            &p,
            &self.ranges,
            &mut scratch,
        )?);
        crate::infer::linkage::retree(&mut model, &self.ranges, &p, &self.rec)?;
        Ok(model)
    }

    /// Scores the model under `params` against `truth`.
    pub fn score(&self, settings: &Settings, truth: &Truth) -> Result<(Score, usize)> {
        let m = self.model(settings)?;
        let p = settings.params(&self.rec)?;
        let json = segments_json(&m, &self.rec, "recording", &p, self.mode);
        Ok((score(&json, truth), json.segments.len()))
    }
}

/// Scores of one generated case under default parameters (exact mode).
pub fn run_case(o: &SynthOptions) -> Result<(Score, usize)> {
    let (rec, truth) = synth::generate(o);
    Prepared::new(rec, Mode::Exact)?.score(&Settings::default(), &truth)
}

/// Name of a rig.
pub fn rig_name(r: RigKind) -> &'static str {
    match r {
        RigKind::Human => "human",
        RigKind::Quadruped => "quadruped",
        RigKind::Arm => "arm",
    }
}

/// Per-pair relative error of streaming against exact ranges, and agreement of segments.
#[derive(Clone, Copy, Debug)]
pub struct StreamingErrors {
    /// Median relative error of R^E.
    pub median_e: f64,
    /// 95th percentile relative error of R^E.
    pub p95_e: f64,
    /// Median relative error of R^C.
    pub median_c: f64,
    /// 95th percentile relative error of R^C.
    pub p95_c: f64,
    /// Adjusted Rand index between the exact and the streaming segmentation.
    pub ari: f64,
}

fn quantile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    if i + 1 >= v.len() {
        v[i]
    } else {
        v[i] + (h - i as f64) * (v[i + 1] - v[i])
    }
}

/// Streaming against exact on one generated recording.
pub fn streaming_errors(o: &SynthOptions) -> Result<StreamingErrors> {
    let (rec, _) = synth::generate(o);
    let exact = Prepared::new(rec.clone(), Mode::Exact)?;
    let stream = Prepared::new(rec, Mode::Streaming)?;
    let rel = |f: fn(&PairRanges) -> f32| -> Vec<f64> {
        exact
            .ranges
            .iter()
            .zip(&stream.ranges)
            .filter(|(x, _)| f(x).is_finite() && f(x) > 0.0)
            .map(|(x, s)| ((f(s) - f(x)) as f64 / f(x) as f64).abs())
            .collect()
    };
    let (mut e, mut c) = (rel(|r| r.e), rel(|r| r.c));
    let s = Settings::default();
    let (a, b) = (exact.model(&s)?, stream.model(&s)?);
    let seg = |m: &HostModel| {
        (0..m.markers)
            .map(|i| m.segment(i).map_or(usize::MAX - i, |s| s as usize))
            .collect::<Vec<_>>()
    };
    Ok(StreamingErrors {
        median_e: quantile(&mut e, 0.5),
        p95_e: quantile(&mut e, 0.95),
        median_c: quantile(&mut c, 0.5),
        p95_c: quantile(&mut c, 0.95),
        ari: crate::study::eval::adjusted_rand_index(&seg(&a), &seg(&b)),
    })
}
