//! Arguments shared by several `fbm` commands: which part of the recording to use, and the
//! parameters of inference. Every default is the core's (`Params::default()`), and every
//! enumerated value is parsed by clap, so a bad flag fails before any file is read.

use super::output::progress;
use anyhow::Result;
use clap::Args;
use fbm::infer::document::ModelJson;
use fbm::infer::method::Method;
use fbm::infer::pipeline::HostModel;
use fbm::infer::settings::{Mode, Settings};
use fbm::prepare::Input;
use fbm::recording::{parse_frames, Frames, Recording, Selection};
use fbm_nostd::params::{
    CoherenceRule, Crossing, Domain, Params, Root, Segmentation, Statistic, Tree, Up,
};
use std::path::{Path, PathBuf};

const D: Params = Params::DEFAULT;

/// The parameter flags of every command that infers.
#[derive(Args, Clone, Debug)]
pub(crate) struct ParamArgs {
    /// Use the core's streaming estimators instead of exact percentiles.
    #[arg(long, help_heading = "Streaming")]
    pub(crate) streaming: bool,
    /// Streaming (--streaming, replay, stream): each pair takes every N-th frame, the pairs
    /// staggered, so a device does 1/N of the work per frame (1–16; exact mode uses all).
    #[arg(long, default_value_t = D.stride, help_heading = "Streaming")]
    pub(crate) stride: u8,
    /// Threshold tuning of R^E (paper eq. 9; 1 = pure GMM; larger merges more).
    #[arg(long, default_value_t = D.s_r, allow_negative_numbers = true, help_heading = "Thresholds")]
    pub(crate) s_r: f32,
    /// Threshold tuning of R^C.
    #[arg(long, default_value_t = D.s_g, allow_negative_numbers = true, help_heading = "Thresholds")]
    pub(crate) s_g: f32,
    /// Fixed T_R in mm instead of the mixture rule (an operator's choice).
    #[arg(long, help_heading = "Thresholds")]
    pub(crate) t_r: Option<f32>,
    /// Fixed T_C in mm instead of the mixture rule.
    #[arg(long, help_heading = "Thresholds")]
    pub(crate) t_c: Option<f32>,
    /// Domain of the GMM fit.
    #[arg(long, value_enum, default_value_t = D.domain, help_heading = "Thresholds")]
    pub(crate) gmm_domain: Domain,
    /// o(g1, g2) of eq. 9: crossing of the weighted components (paper) or of equal-weight ones.
    #[arg(long, value_enum, default_value_t = D.crossing, help_heading = "Thresholds")]
    pub(crate) crossing: Crossing,
    /// Do not move the boundary into a clear empty gap above the first class.
    #[arg(long, help_heading = "Thresholds")]
    pub(crate) no_natural_break: bool,
    /// T_C by eq. 9 alone (paper) or raised to cover the R^C of pairs R^E calls same-segment.
    #[arg(long, value_enum, default_value_t = D.coherence_rule, help_heading = "Thresholds")]
    pub(crate) coherence_rule: CoherenceRule,
    /// The paper's method as written: linear GMM, weighted crossing, no gap, T_C by eq. 9,
    /// threshold clustering, parent voting.
    #[arg(long, help_heading = "Thresholds")]
    pub(crate) paper: bool,
    /// A whole method: FBM's default, its threshold variant, the paper, or a peer (Kirk et al.
    /// 2005; a distance-variance threshold). Sets the segment, tree and threshold choices.
    #[arg(long, value_enum, help_heading = "Segments", conflicts_with_all = ["paper", "segmentation", "tree", "statistic", "scale_neighbour", "split_ratio", "split_floor"])]
    pub(crate) method: Option<Method>,
    /// Which statistic of each pair's distance stands for R^E.
    #[arg(long, value_enum, default_value_t = D.statistic, help_heading = "Segments")]
    pub(crate) statistic: Statistic,
    /// How markers are grouped into segments.
    #[arg(long, value_enum, default_value_t = D.segmentation, help_heading = "Segments")]
    pub(crate) segmentation: Segmentation,
    /// Spectral: which nearest range sets a marker's local scale (1–8).
    #[arg(long, default_value_t = D.scale_neighbour, help_heading = "Segments")]
    pub(crate) scale_neighbour: u8,
    /// Spectral: split a cluster where its top average-linkage merge exceeds this many times
    /// the median of its members' nearest ranges (0 = never).
    #[arg(long, default_value_t = D.split_ratio, help_heading = "Segments")]
    pub(crate) split_ratio: f32,
    /// Spectral: the split compares with at least this many times the recording's median
    /// nearest range, its noise floor (0 = the cluster's own scale only).
    #[arg(long, default_value_t = D.split_floor, help_heading = "Segments")]
    pub(crate) split_floor: f32,
    /// How segments get their parents.
    #[arg(long, value_enum, default_value_t = D.tree, help_heading = "Tree")]
    pub(crate) tree: Tree,
    /// Spanning: which segment the tree hangs from (--root-marker names one instead).
    #[arg(long, value_enum, default_value_t = D.root, help_heading = "Tree")]
    pub(crate) root: Root,
    /// Voting: parent candidates proposed per marker.
    #[arg(long, default_value_t = D.candidates, help_heading = "Tree")]
    pub(crate) candidates: u8,
    /// EM iteration cap of each mixture fit.
    #[arg(long, default_value_t = D.em_iterations, help_heading = "EM")]
    pub(crate) em_iterations: u16,
    /// EM stops once the mean log-likelihood per value changes by less than this.
    #[arg(long, default_value_t = D.em_tolerance, help_heading = "EM")]
    pub(crate) em_tolerance: f32,
    /// Up axis: auto (the file's convention unless the data clearly say otherwise), x, y, z,
    /// -x, -y, -z.
    #[arg(
        long,
        default_value = "auto",
        allow_hyphen_values = true,
        help_heading = "Orientation"
    )]
    pub(crate) up: Up,
    /// Label of a marker at the top of the body; with the spanning tree its segment is also
    /// the root (the tree hung from it).
    #[arg(long, help_heading = "Orientation")]
    pub(crate) root_marker: Option<String>,
    /// Share of frames (0–1) a marker must be present in.
    #[arg(long, default_value_t = D.min_visibility, help_heading = "Input selection")]
    pub(crate) min_visibility: f32,
}

impl ParamArgs {
    /// The settings these flags ask for, over the defaults of the parameters no flag sets.
    pub(crate) fn settings(&self) -> Settings {
        // Every field named: a new setting is a compile error here until it has a flag or
        // is taken from the defaults on purpose.
        let d = Settings::default();
        let s = Settings {
            mode: if self.streaming {
                Mode::Streaming
            } else {
                Mode::Exact
            },
            s_r: self.s_r,
            s_g: self.s_g,
            candidates: self.candidates,
            gmm_domain: self.gmm_domain,
            crossing: self.crossing,
            natural_break: !self.no_natural_break,
            coherence_rule: self.coherence_rule,
            em_iterations: self.em_iterations,
            em_tolerance: self.em_tolerance,
            stride: self.stride,
            up: self.up,
            root_marker: self.root_marker.clone(),
            min_visibility: self.min_visibility,
            t_r: self.t_r,
            t_c: self.t_c,
            segmentation: self.segmentation,
            tree: self.tree,
            root: self.root,
            scale_neighbour: self.scale_neighbour,
            split_ratio: self.split_ratio,
            split_floor: self.split_floor,
            statistic: self.statistic,
            // Not flags: the documented defaults.
            levels_e: d.levels_e,
            levels_c: d.levels_c,
            buckets: d.buckets,
            min_common: d.min_common,
        };
        match (self.method, self.paper) {
            (Some(m), _) => m.apply(s),
            (None, true) => s.paper(),
            (None, false) => s,
        }
    }
}

/// The parameters: flags, or a model file's own (`--params-from`), never both.
#[derive(Args, Clone, Debug)]
pub(crate) struct Parameters {
    #[command(flatten)]
    pub(crate) flags: ParamArgs,
    /// Take every parameter from this model file's `params` (the model it was inferred
    /// with is reproduced byte for byte); no parameter flag may be given with it.
    #[arg(
        long,
        value_name = "MODEL.json",
        conflicts_with = "ParamArgs",
        help_heading = "Parameters"
    )]
    pub(crate) params_from: Option<PathBuf>,
}

impl Parameters {
    /// The settings of the flags or of `--params-from`.
    pub(crate) fn settings(&self) -> Result<Settings> {
        match &self.params_from {
            Some(path) => Ok(Settings::from_model_file(path)?),
            None => Ok(self.flags.settings()),
        }
    }
}

/// `--markers`, `--exclude`, `--frames`.
#[derive(Args, Clone, Debug, Default)]
pub(crate) struct SelectArgs {
    /// Use only markers whose labels match these glob patterns (comma-separated), e.g. "L*,RASI";
    /// a pattern matches a label with or without its subject prefix (`R*` selects `Derrick:RASI`).
    #[arg(long, value_delimiter = ',', help_heading = "Input selection")]
    pub(crate) markers: Vec<String>,
    /// Leave out markers whose labels match these glob patterns (comma-separated).
    #[arg(long, value_delimiter = ',', help_heading = "Input selection")]
    pub(crate) exclude: Vec<String>,
    /// Use frames A..B only, inclusive, either side may be left out: A..B counts from 1 (the
    /// recording's first frame is 1), @A..B takes the file's own frame numbers (those fbm
    /// info shows), e.g. --frames @2735..2767.
    #[arg(long, value_parser = parse_frames_arg, value_name = "A..B|@A..B", help_heading = "Input selection")]
    pub(crate) frames: Option<Frames>,
    /// Refuse a recording the reader found damaged (unreadable coordinates, fewer frames
    /// than its header declares) instead of reading the damaged samples as missing.
    #[arg(long, help_heading = "Input selection")]
    pub(crate) strict: bool,
    /// Keep single-frame spikes (a sample thrown ≥ 25 mm off its neighbours' path and back)
    /// instead of reading them as missing.
    #[arg(long, help_heading = "Input selection")]
    pub(crate) keep_spikes: bool,
}

fn parse_frames_arg(s: &str) -> Result<Frames, String> {
    parse_frames(s).map_err(|e| format!("{e:#}"))
}

impl SelectArgs {
    /// Reads every file of `files`, applies the selection to each, and pools them in order
    /// (one recording is itself).
    pub(crate) fn load_all(
        &self,
        files: &[PathBuf],
        settings: &Settings,
        quiet: bool,
    ) -> Result<Recording> {
        Ok(self
            .input()
            .load_all(files, settings, || progress(quiet, "reading"))?)
    }

    /// How these flags ask for a recording to be read.
    pub(crate) fn input(&self) -> Input {
        Input {
            selection: Selection {
                markers: self.markers.clone(),
                exclude: self.exclude.clone(),
                frames: self.frames,
            },
            strict: self.strict,
            keep_spikes: self.keep_spikes,
        }
    }

    /// Reads `file` (a progress bar unless `quiet`) as the flags ask.
    pub(crate) fn load(&self, file: &Path, quiet: bool) -> Result<Recording> {
        Ok(self.input().load_with(file, &progress(quiet, "reading"))?)
    }
}

/// A recording and the model a later stage works on (`skeleton`, `smooth`).
#[derive(Args, Debug)]
pub(crate) struct ModelInput {
    /// Recording (.c3d, .trc, .csv/.tsv).
    pub(crate) file: PathBuf,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// A model inferred earlier from this recording (fbm infer -o); without it the model is
    /// inferred now with the default parameters (for others, run fbm infer with them first).
    #[arg(long, help_heading = "Input selection")]
    pub(crate) model: Option<PathBuf>,
}

impl ModelInput {
    /// The files read: the recording and the model, if given.
    pub(crate) fn inputs(&self) -> Vec<&Path> {
        std::iter::once(self.file.as_path())
            .chain(self.model.as_deref())
            .collect()
    }

    /// The recording (selection applied), the model document at `--model` (checked against
    /// the recording's labels) or one inferred now, and the core model it describes.
    pub(crate) fn load(&self, quiet: bool) -> Result<(Recording, ModelJson, Box<HostModel>)> {
        let rec = self.select.load(&self.file, quiet)?;
        let (doc, core) = self.model_for(&rec, quiet)?;
        Ok((rec, doc, core))
    }

    /// The recording as [`ModelInput::load`] reads it, with where the spikes read as missing
    /// were (frame, marker; none under `--keep-spikes`).
    pub(crate) fn read_with_spikes(&self, quiet: bool) -> Result<(Recording, Vec<(usize, usize)>)> {
        let bar = progress(quiet, "reading");
        Ok(self.select.input().load_with_spikes(&self.file, &bar)?)
    }

    /// The model document at `--model` (checked against `rec`'s labels) or one inferred now,
    /// and the core model it describes.
    pub(crate) fn model_for(
        &self,
        rec: &Recording,
        quiet: bool,
    ) -> Result<(ModelJson, Box<HostModel>)> {
        let doc: ModelJson = match &self.model {
            Some(path) => ModelJson::read(path)?,
            None => super::infer::infer(&[&self.file], rec, &Settings::default(), quiet)?.model,
        };
        let name = self
            .model
            .as_ref()
            .unwrap_or(&self.file)
            .display()
            .to_string();
        let core = fbm::apply::joints::model_from_json(&doc, rec, &name)?;
        Ok((doc, core))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        p: Parameters,
    }

    fn parse(args: &[&str]) -> Result<T, clap::Error> {
        T::try_parse_from(std::iter::once("fbm").chain(args.iter().copied()))
    }

    #[test]
    fn no_flags_are_the_core_defaults() {
        assert_eq!(
            parse(&[]).unwrap().p.settings().unwrap(),
            Settings::default()
        );
    }

    #[test]
    fn paper_and_flags_reach_the_settings() {
        let s = parse(&[
            "--paper",
            "--t-r",
            "30",
            "--stride",
            "4",
            "--streaming",
            "--up",
            "-x",
        ])
        .unwrap()
        .p
        .settings()
        .unwrap();
        assert_eq!(s.gmm_domain, Domain::Linear);
        assert_eq!(s.coherence_rule, CoherenceRule::Eq9);
        assert_eq!((s.t_r, s.stride, s.mode), (Some(30.0), 4, Mode::Streaming));
        assert_eq!(s.up.to_string(), "-x");
    }

    #[test]
    fn bad_values_fail_while_parsing() {
        for bad in [
            &["--up", "w"][..],
            &["--gmm-domain", "cubic"],
            &["--frames", "9..3"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn params_from_conflicts_with_parameter_flags() {
        assert!(parse(&["--params-from", "m.json"]).is_ok());
        let e = parse(&["--params-from", "m.json", "--s-r", "2"])
            .err()
            .unwrap();
        assert_eq!(e.kind(), clap::error::ErrorKind::ArgumentConflict);
    }
}
