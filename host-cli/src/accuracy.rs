//! Accuracy sweeps over synthetic rigs: generate, infer, score against the generator's truth.
//! Used by the end-to-end tests (with bounds) and by `fbm sweep` (tables in `docs/`).

use crate::eval::{score, Score};
use crate::model_json::to_json;
use crate::pipeline::{self, Mode};
use crate::synth::{self, RigKind, SynthOptions};
use anyhow::Result;
use fbm_nostd::params::Params;

/// One generated case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// Generator settings.
    pub synth: SynthOptions,
}

/// The result of one case under one parameter set.
#[derive(Clone, Debug)]
pub struct Row {
    /// The case.
    pub case: Case,
    /// Scores.
    pub score: Score,
    /// Segments found.
    pub segments: usize,
}

/// The standard grid: every rig × noise × gap share × seed, 5 000 frames at 100 Hz.
pub fn grid(
    rigs: &[RigKind],
    noise: &[f64],
    gaps: &[f64],
    seeds: std::ops::Range<u64>,
    frames: usize,
) -> Vec<Case> {
    let mut out = Vec::new();
    for &rig in rigs {
        for &n in noise {
            for &g in gaps {
                for seed in seeds.clone() {
                    out.push(Case {
                        synth: SynthOptions {
                            rig,
                            frames,
                            noise: n,
                            gaps: g,
                            seed,
                            ..SynthOptions::default()
                        },
                    });
                }
            }
        }
    }
    out
}

/// Runs one case with `params` (the file's convention comes from the generator's axes).
pub fn run_case(case: &Case, params: &Params, mode: Mode) -> Result<Row> {
    let (rec, truth) = synth::generate(&case.synth);
    let p = Params {
        convention_up: rec.convention_up,
        ..*params
    };
    let out = pipeline::infer(&rec, &p, mode)?;
    let json = to_json(&out.model, &rec, "synthetic", &p, "sweep");
    Ok(Row {
        case: *case,
        segments: json.segments.len(),
        score: score(&json, &truth),
    })
}

/// Name of a rig.
pub fn rig_name(r: RigKind) -> &'static str {
    match r {
        RigKind::Human => "human",
        RigKind::Quadruped => "quadruped",
        RigKind::Arm => "arm",
    }
}
