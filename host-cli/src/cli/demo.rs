//! `fbm demo`: the whole job on built-in generated rigs, with no input of one's own.

use super::eval::score_text;
use super::infer::infer;
use super::output::{emit, json_bytes, parse_picture, write_picture};
use super::synth::write_synth;
use anyhow::Result;
use fbm::formats::write_atomic;
use fbm::infer::settings::Settings;
use fbm::report::tree::tree_text;
use fbm::study::eval;
use fbm::study::synth::{RigKind, SynthOptions};
use fbm_nostd::params::SignedAxis;
use std::path::Path;

/// `fbm demo`: a human and a quadruped generated, inferred with the defaults, scored, and
/// written with their pictures to `out`.
pub(crate) fn run(out: &Path) -> Result<()> {
    let settings = Settings::default();
    for (rig, name) in [(RigKind::Human, "human"), (RigKind::Quadruped, "quadruped")] {
        let o = SynthOptions {
            rig,
            frames: 6000,
            noise: 1.0,
            gaps: 0.05,
            soft: 2.0,
            seed: 7,
            up: SignedAxis::Y,
            ..SynthOptions::default()
        };
        let trc_path = out.join(format!("{name}.trc"));
        let truth_path = out.join(format!("{name}.truth.json"));
        let (rec, truth) = write_synth(&o, &trc_path, Some(&truth_path))?;
        let got = infer(&[&trc_path], &rec, &settings, true)?;
        let model_path = out.join(format!("{name}.model.json"));
        write_atomic(&model_path, &json_bytes(&got.model)?)?;
        let svg = out.join(format!("{name}.skeleton.svg"));
        let html = out.join(format!("{name}.report.html"));
        for p in [&svg, &html] {
            let picture = parse_picture(&p.to_string_lossy()).map_err(anyhow::Error::msg)?;
            write_picture(&picture, &got, &rec)?;
        }
        emit(&tree_text(&got.model));
        emit(&score_text(&eval::score(&got.model, &truth)));
        emit(&format!(
            "  wrote {}, {}, {}, {} and {}\n\n",
            trc_path.display(),
            truth_path.display(),
            model_path.display(),
            svg.display(),
            html.display()
        ));
    }
    Ok(())
}
