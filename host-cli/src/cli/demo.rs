//! `fbm demo`: the whole job on built-in generated rigs, with no input of one's own.

use super::eval::score_text;
use super::infer::infer;
use super::output::{emit, json_bytes, parse_picture, write_picture};
use super::synth::write_synth;
use anyhow::Result;
use fbm::apply::joints::MODEL_METHOD;
use fbm::formats::write_atomic;
use fbm::infer::settings::Settings;
use fbm::report::plot;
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
        // The 3-D viewer and the paper's figures.
        let core = fbm::apply::joints::model_from_json(&got.model, &rec, name)?;
        let view = out.join(format!("{name}.view.html"));
        let page = fbm::report::view::page(&rec, &got.model, &core, MODEL_METHOD, 1, None);
        write_atomic(&view, page.html.as_bytes())?;
        let matrices = out.join(format!("{name}.matrices.svg"));
        write_atomic(
            &matrices,
            plot::matrices_svg(&got.model, &got.ranges).as_bytes(),
        )?;
        let classes = out.join(format!("{name}.classes.svg"));
        write_atomic(
            &classes,
            plot::classes_svg(&got.model, &got.ranges).as_bytes(),
        )?;
        emit(&tree_text(&got.model));
        emit(&score_text(&eval::score(&got.model, &truth)));
        let written: Vec<String> = [
            &trc_path,
            &truth_path,
            &model_path,
            &svg,
            &html,
            &view,
            &matrices,
            &classes,
        ]
        .iter()
        .map(|p| p.display().to_string())
        .collect();
        emit(&format!(
            "  wrote {}\n  open {} in a browser to see it move\n\n",
            written.join(", "),
            view.display()
        ));
    }
    Ok(())
}
