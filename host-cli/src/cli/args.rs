//! Command-line arguments shared by several `fbm` commands.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, ValueEnum};
use fbm_host::io::read_recording_with;
use fbm_host::pipeline::Mode;
use fbm_host::recording::{parse_frames, Recording, Selection};
use fbm_host::synth::RigKind;
use fbm_nostd::params::{CoherenceRule, Crossing, Domain, Params, SignedAxis, Up};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum DomainArg {
    Linear,
    Log,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum CrossingArg {
    Weighted,
    Balanced,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum CoherenceArg {
    Eq9,
    Calibrated,
}

#[derive(Args, Clone)]
pub(crate) struct ParamArgs {
    /// Use the core's streaming estimators instead of exact percentiles.
    #[arg(long)]
    pub(crate) streaming: bool,
    /// Threshold tuning of R^E (paper eq. 9; 1 = pure GMM).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub(crate) s_r: f32,
    /// Threshold tuning of R^C.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub(crate) s_g: f32,
    /// Parent candidates proposed per marker.
    #[arg(long, default_value_t = 2)]
    pub(crate) candidates: u8,
    /// Domain of the GMM fit.
    #[arg(long, value_enum, default_value = "log")]
    pub(crate) gmm_domain: DomainArg,
    /// o(g1, g2) of eq. 9: crossing of the weighted components (paper) or of equal-weight ones.
    #[arg(long, value_enum, default_value = "balanced")]
    pub(crate) crossing: CrossingArg,
    /// Do not move the boundary into a clear empty gap above the first class.
    #[arg(long)]
    pub(crate) no_natural_break: bool,
    /// T_C by eq. 9 alone (paper) or raised to cover the R^C of pairs R^E calls same-segment.
    #[arg(long, value_enum, default_value = "calibrated")]
    pub(crate) coherence_rule: CoherenceArg,
    /// The paper's method as written: linear GMM, weighted crossing, no gap, T_C by eq. 9.
    #[arg(long)]
    pub(crate) paper: bool,
    /// Fixed T_R in mm instead of the mixture rule (an operator's choice).
    #[arg(long)]
    pub(crate) t_r: Option<f32>,
    /// Fixed T_C in mm instead of the mixture rule.
    #[arg(long)]
    pub(crate) t_c: Option<f32>,
    /// Up axis: auto (the file's convention unless the data clearly say otherwise), x, y, z, -x, -y, -z.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub(crate) up: String,
    /// Label of the marker at the top of the body.
    #[arg(long)]
    pub(crate) root_marker: Option<String>,
    /// Share of frames (0–1) a marker must be present in.
    #[arg(long, default_value_t = 0.5)]
    pub(crate) min_visibility: f32,
    /// EM iteration cap of each mixture fit.
    #[arg(long, default_value_t = Params::default().em_iterations)]
    pub(crate) em_iterations: u16,
    /// EM stops once the mean log-likelihood per value changes by less than this.
    #[arg(long, default_value_t = Params::default().em_tolerance)]
    pub(crate) em_tolerance: f32,
    /// Streaming (--streaming, replay, stream): each pair takes every N-th frame, the pairs
    /// staggered, so a device does 1/N of the work per frame (1–16; exact mode uses all).
    #[arg(long, default_value_t = Params::default().stride)]
    pub(crate) stride: u8,
}

#[derive(Args, Clone, Default)]
pub(crate) struct SelectArgs {
    /// Use only markers whose labels match these glob patterns (comma-separated), e.g. "L*,RASI".
    #[arg(long, value_delimiter = ',')]
    pub(crate) markers: Vec<String>,
    /// Leave out markers whose labels match these glob patterns (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub(crate) exclude: Vec<String>,
    /// Use frames A..B only (1-based, inclusive; either side may be left out).
    #[arg(long)]
    pub(crate) frames: Option<String>,
}

impl SelectArgs {
    /// Reads `file` (a progress bar unless `quiet`) and applies the selection.
    pub(crate) fn load(&self, file: &Path, quiet: bool) -> Result<Recording> {
        let bar = super::actions::progress(quiet, "reading");
        let rec = read_recording_with(file, &bar)?;
        let sel = Selection {
            markers: self.markers.clone(),
            exclude: self.exclude.clone(),
            frames: self.frames.as_deref().map(parse_frames).transpose()?,
        };
        rec.select(&sel)
            .with_context(|| format!("{}", file.display()))
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Format {
    Text,
    Json,
}

#[derive(Args)]
pub(crate) struct InferArgs {
    /// Recording (.c3d, .trc, .csv/.tsv).
    pub(crate) file: PathBuf,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Write the fbm-model/1 JSON here.
    #[arg(short, long)]
    pub(crate) output: Option<PathBuf>,
    /// Write a picture: FILE.svg the skeleton over the steady pose, FILE.html a report with
    /// the tree, the skeleton and the relationship classes (histograms, mixture, thresholds).
    #[arg(long)]
    pub(crate) picture: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) opts: ParamArgs,
}

impl InferArgs {
    /// Writes the outputs asked for and prints the tree.
    pub(crate) fn write(&self, got: &super::actions::Inferred, rec: &Recording) -> Result<()> {
        if let Some(o) = &self.output {
            fbm_host::io::write_atomic(o, &super::actions::json_bytes(&got.model)?)?;
        }
        if let Some(p) = &self.picture {
            super::actions::write_picture(p, got, rec)?;
        }
        super::actions::emit(&fbm_host::model_json::tree_text(&got.model));
        Ok(())
    }
}

#[derive(Args)]
pub(crate) struct StreamArgs {
    /// Recording (.c3d, .trc, .csv/.tsv).
    pub(crate) file: PathBuf,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Write the device's fbm-model/1 JSON here (byte for byte what `fbm replay` writes).
    #[arg(short, long)]
    pub(crate) output: Option<PathBuf>,
    /// Run the firmware under QEMU (mps2-an386) and talk to it over its UART socket.
    #[arg(long, conflicts_with = "port")]
    pub(crate) qemu: bool,
    /// Firmware image for --qemu (default: build firmware-example/ and use it).
    #[arg(long, requires = "qemu")]
    pub(crate) firmware: Option<PathBuf>,
    /// Count instructions under QEMU (-icount shift=0: guest time = instructions; slower).
    #[arg(long, requires = "qemu")]
    pub(crate) icount: bool,
    /// Serial port of a device, e.g. /dev/ttyACM0.
    #[arg(long, required_unless_present = "qemu")]
    pub(crate) port: Option<String>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = 115_200)]
    pub(crate) baud: u32,
    /// Seconds of silence from the device before a retry (four retries, then an error).
    #[arg(long, default_value_t = 10.0)]
    pub(crate) timeout: f32,
    #[command(flatten)]
    pub(crate) opts: ParamArgs,
}

#[derive(Args)]
pub(crate) struct SynthArgs {
    /// Rig.
    #[arg(long, value_enum, default_value = "human")]
    pub(crate) rig: RigKind,
    /// Frames.
    #[arg(long, default_value_t = 5000)]
    pub(crate) frames: usize,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 100.0)]
    pub(crate) rate: f64,
    /// Noise (mm, standard deviation per coordinate).
    #[arg(long, default_value_t = 1.0)]
    pub(crate) noise: f64,
    /// Share of samples missing, 0–0.95.
    #[arg(long, default_value_t = 0.0)]
    pub(crate) gaps: f64,
    /// Soft-tissue wobble amplitude, mm.
    #[arg(long, default_value_t = 2.0)]
    pub(crate) soft: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Up axis of the written coordinates: z or y.
    #[arg(long, default_value = "y")]
    pub(crate) up: String,
    /// Output recording (.trc, .c3d or .csv, by extension).
    #[arg(short, long)]
    pub(crate) output: PathBuf,
    /// Output truth JSON.
    #[arg(long)]
    pub(crate) truth: Option<PathBuf>,
}

pub(crate) fn parse_axis(s: &str) -> Result<SignedAxis> {
    let (neg, a) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let axis = match a.to_ascii_lowercase().as_str() {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => bail!("--up `{s}`: expected auto, x, y, z, -x, -y or -z"),
    };
    Ok(SignedAxis {
        axis,
        negative: neg,
    })
}

impl ParamArgs {
    pub(crate) fn params(&self, rec: &Recording) -> Result<Params> {
        let mut p = Params {
            s_r: self.s_r,
            s_g: self.s_g,
            candidates: self.candidates,
            domain: match self.gmm_domain {
                DomainArg::Linear => Domain::Linear,
                DomainArg::Log => Domain::Log,
            },
            crossing: match self.crossing {
                CrossingArg::Weighted => Crossing::Weighted,
                CrossingArg::Balanced => Crossing::Balanced,
            },
            natural_break: !self.no_natural_break,
            t_r: self.t_r,
            t_c: self.t_c,
            coherence_rule: match self.coherence_rule {
                CoherenceArg::Eq9 => CoherenceRule::Eq9,
                CoherenceArg::Calibrated => CoherenceRule::Calibrated,
            },
            convention_up: rec.convention_up,
            min_visibility: self.min_visibility,
            em_iterations: self.em_iterations,
            em_tolerance: self.em_tolerance,
            stride: self.stride,
            ..Params::default()
        };
        if self.paper {
            p = p.paper();
        }
        if self.up != "auto" {
            p.up = Up::Fixed(parse_axis(&self.up)?);
        }
        if let Some(r) = &self.root_marker {
            let i = rec.labels.iter().position(|l| l == r).with_context(|| {
                format!(
                    "--root-marker `{r}` is not a marker of the recording (labels: {})",
                    rec.labels.join(", ")
                )
            })?;
            p.root_marker = Some(i as u16);
        }
        p.validate()
            .map_err(|e| anyhow::anyhow!("invalid parameters: {e}"))?;
        Ok(p)
    }

    pub(crate) fn mode(&self) -> Mode {
        if self.streaming {
            Mode::Streaming
        } else {
            Mode::Exact
        }
    }
}

/// The defaults of every parameter flag, as clap declares them.
#[derive(Parser)]
pub(crate) struct Defaults {
    #[command(flatten)]
    pub(crate) opts: ParamArgs,
}
