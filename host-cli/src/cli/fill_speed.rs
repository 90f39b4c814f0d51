//! `fbm fill-speed`: the filler timed on a generated recording of the size (10 000
//! frames, 60 markers, 10 % of the samples missing), stage by stage, beside the published R2
//! baseline and linear interpolation run on the same recording in the same process (figures,
//! not a test).

use super::bench::fastest_of;
use anyhow::{Context, Result};
use clap::Args;
use fbm::apply::artefacts;
use fbm::apply::fill::{default_model, fill_with, Method};
use fbm::recording::Recording;
use fbm::study::synth::{generate, RigKind, SynthOptions};

/// The arguments of `fill-speed`.
#[derive(Args, Debug)]
pub(crate) struct FillSpeedArgs {
    /// Frames of the generated recording.
    #[arg(long, default_value_t = 10_000)]
    frames: usize,
    /// Markers (a generated human's 54, then an arm's beside it).
    #[arg(long, default_value_t = 60, value_parser = clap::value_parser!(u16).range(4..=67))]
    markers: u16,
    /// Share of the samples missing (in gaps).
    #[arg(long, default_value_t = 0.1)]
    missing: f64,
    /// Timed runs of each; the fastest counts.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeat: u32,
}

impl FillSpeedArgs {
    /// `fbm fill-speed`.
    pub(crate) fn run(&self) -> Result<()> {
        if !(0.0..0.9).contains(&self.missing) {
            anyhow::bail!("--missing {}: give a share from 0 to 0.9", self.missing);
        }
        let rec = recording(self.frames, self.markers as usize, self.missing);
        let text = figures(&rec, self.repeat as usize)?;
        super::output::emit(&text);
        Ok(())
    }
}

/// A generated human and an arm beside it (2 m away), `markers` of their columns.
fn recording(frames: usize, markers: usize, missing: f64) -> Recording {
    let of = |rig, seed| {
        let o = SynthOptions {
            rig,
            frames,
            gaps: missing,
            seed,
            noise: 1.0,
            ..SynthOptions::default()
        };
        generate(&o).0
    };
    let (human, arm) = (of(RigKind::Human, 1), of(RigKind::Arm, 2));
    let (h, a) = (human.markers(), markers.saturating_sub(human.markers()));
    let mut labels: Vec<String> = human.labels.iter().take(markers).cloned().collect();
    labels.extend(arm.labels.iter().take(a).map(|l| format!("arm:{l}")));
    let samples = (0..frames)
        .flat_map(|f| {
            let moved = arm.frame(f)[..a]
                .iter()
                .map(|s| s.map(|p| [p[0] + 2000.0, p[1], p[2]]));
            human.frame(f)[..h.min(markers)]
                .iter()
                .copied()
                .chain(moved)
        })
        .collect();
    Recording::new(labels, human.rate, samples, human.convention_up)
}

/// The stages' times as text.
fn figures(rec: &Recording, repeat: usize) -> Result<String> {
    let missing = rec.samples.iter().filter(|s| s.is_none()).count();
    let (t_model, model) = fastest_of(repeat, || default_model(rec).context("no model inferred"))?;
    let (t_find, repaired) = fastest_of(repeat, || {
        let mut r = rec.clone();
        artefacts::find(&mut r, Some(&model), false, &[], artefacts::K, true);
        Ok(r)
    })?;
    let filled = |r: &Recording| r.samples.iter().filter(|s| s.is_some()).count();
    let present = filled(&repaired);
    let time = |method| -> Result<(f64, usize)> {
        let (t, out) = fastest_of(repeat, || Ok(fill_with(&repaired, Some(&model), method)?))?;
        Ok((t, filled(&out) - present))
    };
    let (auto, r2, linear) = (
        time(Method::Auto)?,
        time(Method::R2)?,
        time(Method::Linear)?,
    );
    let ms = |t: f64| format!("{:.0} ms", t * 1e3);
    let total = t_find + auto.0;
    Ok(format!(
        "generated: {} markers, {} frames, {missing} samples missing ({:.1} %), {} threads\n  \
         model inferred (fbm infer's default):  {}\n  \
         artefacts found and repaired:          {}\n  \
         fbm fill (auto, the model given):      {}  ({} samples filled)\n  \
         artefacts + fill:                      {}  ({:.1}x the model's inference)\n  \
         R2 (Gløersen & Federolf) alone:        {}  ({} samples filled: R2 learns from frames with every marker present)\n  \
         linear interpolation alone:            {}  ({} samples filled)\n",
        rec.markers(),
        rec.frames(),
        100.0 * missing as f64 / rec.samples.len() as f64,
        rayon::current_num_threads(),
        ms(t_model),
        ms(t_find),
        ms(auto.0),
        auto.1,
        ms(total),
        total / t_model,
        ms(r2.0),
        r2.1,
        ms(linear.0),
        linear.1,
    ))
}
