//! `fbm synth`: a generated articulated-rig recording with its ground truth.

use anyhow::Result;
use clap::Args;
use fbm::formats::{output_format, render_recording, write_atomic};
use fbm::recording::Recording;
use fbm::study::synth::{self, Motion, RigKind, Skin, SynthOptions, Truth};
use fbm_nostd::params::SignedAxis;
use std::path::{Path, PathBuf};

/// The arguments of `synth`.
#[derive(Args, Debug)]
pub(crate) struct SynthArgs {
    /// Rig.
    #[arg(long, value_enum, default_value = "human")]
    rig: RigKind,
    /// Frames.
    #[arg(long, default_value_t = 5000)]
    frames: usize,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    rate: f64,
    /// Noise (mm, standard deviation per coordinate).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    noise: f64,
    /// Share of samples missing, 0–0.95.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    gaps: f64,
    /// Soft-tissue wobble amplitude, mm.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    soft: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Up axis of the written coordinates: x, y, z, -x, -y or -z (default: the output
    /// format's convention, +y for TRC, +z for C3D and CSV).
    #[arg(long, allow_hyphen_values = true)]
    up: Option<SignedAxis>,
    /// How much the joints move: full (a range-of-motion trial) or walk (elbows and wrists
    /// hardly move).
    #[arg(long, value_enum, default_value = "full")]
    motion: Motion,
    /// Every joint turns ±DEG about each of its axes (hinges about their one), instead of the
    /// rig's own ranges: a joint-centre study at a known range of motion.
    #[arg(long, value_name = "DEG")]
    amplitude: Option<f64>,
    /// How soft tissue moves: independent (each marker on its own) or locked (a segment's
    /// skin moves together with its joints' angles, as real soft-tissue artefact does; the
    /// same displacement size deforms the segment's distances about a quarter as much).
    #[arg(long, value_enum, default_value = "independent")]
    skin: Skin,
    /// Output recording (.trc, .c3d or .csv, by extension).
    #[arg(short, long)]
    output: PathBuf,
    /// Output truth JSON.
    #[arg(long)]
    truth: Option<PathBuf>,
}

impl SynthArgs {
    /// `fbm synth`.
    pub(crate) fn run(&self) -> Result<()> {
        let o = SynthOptions {
            rig: self.rig,
            frames: self.frames,
            rate: self.rate,
            noise: self.noise,
            gaps: self.gaps,
            soft: self.soft,
            seed: self.seed,
            up: self.up.unwrap_or(match output_format(&self.output)? {
                "trc" => SignedAxis::Y,
                _ => SignedAxis::Z,
            }),
            motion: self.motion,
            amplitude: self.amplitude,
            skin: self.skin,
        };
        o.validate()?;
        let (rec, _) = write_synth(&o, &self.output, self.truth.as_deref())?;
        eprintln!(
            "wrote {} ({} markers, {} frames)",
            self.output.display(),
            rec.markers(),
            rec.frames()
        );
        Ok(())
    }
}

/// Generates a recording, writes it in the format of `path`'s extension, and its truth.
pub(crate) fn write_synth(
    o: &SynthOptions,
    path: &Path,
    truth_path: Option<&Path>,
) -> Result<(Recording, Truth)> {
    output_format(path)?;
    let (rec, truth) = synth::generate(o);
    let bytes = render_recording(&rec, path)?;
    write_atomic(path, &bytes)?;
    if let Some(t) = truth_path {
        // Compact: joint trajectories are thousands of numbers.
        write_atomic(t, &serde_json::to_vec(&truth)?)?;
    }
    Ok((rec, truth))
}
