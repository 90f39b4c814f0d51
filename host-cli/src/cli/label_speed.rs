//! `fbm label-speed`: the labeller timed on a generated trial of the size (2 000
//! frames; a generated human's 54 markers cut, occluded, swapped and haunted by ghosts as
//! `fbm label-bench`'s default faults do, so about 75 trajectories at a time and more pieces),
//! beside the nearest-neighbour tracker on the same trial in the same process (figures, not
//! a test).

use super::bench::fastest_of;
use anyhow::Result;
use clap::Args;
use fbm::apply::label::{self, Scale};
use fbm::study::label::{faults, learn_recording, nearest_neighbour, Level, Told};
use fbm::study::synth::{generate, SynthOptions};

/// The arguments of `label-speed`.
#[derive(Args, Debug)]
pub(crate) struct LabelSpeedArgs {
    /// Frames of the generated trial.
    #[arg(long, default_value_t = 2000)]
    frames: usize,
    /// Timed runs of each; the fastest counts.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeat: u32,
}

impl LabelSpeedArgs {
    /// `fbm label-speed`.
    pub(crate) fn run(&self) -> Result<()> {
        let trial = |seed| {
            let o = SynthOptions {
                frames: self.frames,
                noise: 1.0,
                seed,
                ..SynthOptions::default()
            };
            generate(&o).0
        };
        let repeat = self.repeat as usize;
        let first = trial(0);
        let (t_learn, subject) =
            fastest_of(repeat, || Ok(learn_recording(&first, &["seed 0".into()])?))?;
        let f = faults(&trial(1), Level::Default, 23);
        let (t_label, got) =
            fastest_of(repeat, || Ok(label::label(&f.rec, &subject, Scale::Same)))?;
        let (t_nn, _) = fastest_of(repeat, || Ok(nearest_neighbour(&f, Told::FirstFrame)))?;
        let at_once = (0..f.rec.frames())
            .map(|fr| f.rec.frame(fr).iter().filter(|s| s.is_some()).count())
            .max()
            .unwrap_or(0);
        let ms = |t: f64| format!("{:.0} ms", t * 1e3);
        super::output::emit(&format!(
            "generated: {} frames, {} trajectories ({} pieces, up to {at_once} at once), {} threads\n  \
             subject learnt from another trial (fbm infer --subject): {}\n  \
             fbm label:                                             {}  ({:.1} µs per frame)\n  \
             nearest-neighbour tracker:                             {}  ({:.1}x faster than fbm label, and told the first frame's labels)\n",
            f.rec.frames(),
            f.rec.markers(),
            got.fragments.len(),
            rayon::current_num_threads(),
            ms(t_learn),
            ms(t_label),
            t_label * 1e6 / f.rec.frames().max(1) as f64,
            ms(t_nn),
            t_label / t_nn.max(1e-9),
        ));
        Ok(())
    }
}
