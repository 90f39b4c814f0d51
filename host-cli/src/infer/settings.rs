//! The one source of an inference's parameters on the host: [`Settings`] is every choice
//! that does not depend on the recording, as the model file records it (`params`), and
//! [`Settings::params`] is the one constructor of the core's [`Params`] from it and the
//! recording. A model's own JSON therefore reproduces it (`fbm infer --params-from`).

use crate::error::{Context, Result};
use crate::recording::Recording;
use fbm_nostd::params::{
    CoherenceRule, Crossing, Domain, Levels, Params, Root, Segmentation, Statistic, Tree, Up,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the ranges are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// True type-7 percentiles of every pair's samples (reference).
    Exact,
    /// The core's bounded-memory estimators, as a device computes them.
    Streaming,
}

/// Every parameter of an inference that changes its result, in the model file's names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// How the ranges are computed.
    pub mode: Mode,
    /// R^E percentile levels (lower, upper).
    pub levels_e: [f32; 2],
    /// R^C percentile levels (lower, upper).
    pub levels_c: [f32; 2],
    /// s_R of eq. 9.
    pub s_r: f32,
    /// s_G of eq. 9.
    pub s_g: f32,
    /// Parent candidates per marker.
    pub candidates: u8,
    /// Domain of the mixture fits.
    pub gmm_domain: Domain,
    /// Kind of o(g1, g2).
    pub crossing: Crossing,
    /// Gap search on.
    pub natural_break: bool,
    /// Rule for T_C.
    pub coherence_rule: CoherenceRule,
    /// EM iteration cap.
    pub em_iterations: u16,
    /// EM stopping tolerance (change of mean log-likelihood per value).
    pub em_tolerance: f32,
    /// Streaming: each pair takes every stride-th frame.
    pub stride: u8,
    /// `auto` or a signed axis (`+z`, `-y`, …).
    #[serde(with = "up_text")]
    pub up: Up,
    /// Label of the marker forced as the top of the body.
    pub root_marker: Option<String>,
    /// Share of frames a marker must be present in.
    pub min_visibility: f32,
    /// TDCB buckets.
    pub buckets: u8,
    /// Fixed T_R in mm (`null`: the mixture rule).
    pub t_r: Option<f32>,
    /// Fixed T_C in mm (`null`: the mixture rule).
    pub t_c: Option<f32>,
    /// Fewest common samples for a finite range.
    pub min_common: u32,
    /// Which statistic of the distance stands for R^E.
    pub statistic: Statistic,
    /// How markers are grouped into segments.
    pub segmentation: Segmentation,
    /// How segments get their parents.
    pub tree: Tree,
    /// Spanning: which segment the tree hangs from (`hub` or `top`; a model written before
    /// this choice hung from the top, which a file without it reads back).
    #[serde(default = "top")]
    pub root: Root,
    /// Spectral: which nearest range sets a marker's local scale.
    pub scale_neighbour: u8,
    /// Spectral: the gap split ratio (0 = no split).
    pub split_ratio: f32,
    /// Spectral: the split's scale is at least this many times the recording's median
    /// nearest range (0 = the cluster's own scale only; models written before it existed
    /// split that way).
    #[serde(default)]
    pub split_floor: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Self::recorded(&Params::default(), Mode::Exact, &[])
    }
}

impl Settings {
    /// The settings of `p` as run in `mode`, the root marker named by `labels`. Every field of
    /// `p` is named here, so a new parameter cannot be left out of the model file.
    pub fn recorded(p: &Params, mode: Mode, labels: &[String]) -> Self {
        let Params {
            levels_e,
            levels_c,
            s_r,
            s_g,
            candidates,
            domain,
            em_iterations,
            em_tolerance,
            coherence_rule,
            crossing,
            natural_break,
            t_r,
            t_c,
            up,
            // A property of the file, not a choice: the reader sets it again.
            convention_up: _,
            root_marker,
            min_visibility,
            buckets,
            min_common,
            stride,
            statistic,
            segmentation,
            tree,
            root,
            scale_neighbour,
            split_ratio,
            split_floor,
        } = *p;
        Self {
            mode,
            levels_e: [levels_e.lo, levels_e.hi],
            levels_c: [levels_c.lo, levels_c.hi],
            s_r,
            s_g,
            candidates,
            gmm_domain: domain,
            crossing,
            natural_break,
            coherence_rule,
            em_iterations,
            em_tolerance,
            stride,
            up,
            root_marker: root_marker.map(|i| {
                labels
                    .get(i as usize)
                    .cloned()
                    .unwrap_or_else(|| format!("#{i}"))
            }),
            min_visibility,
            buckets,
            t_r,
            t_c,
            min_common,
            statistic,
            segmentation,
            tree,
            root,
            scale_neighbour,
            split_ratio,
            split_floor,
        }
    }

    /// The core's parameters for `rec`: its up convention, the root marker's index among its
    /// labels; validated. The only place a [`Params`] is built from settings.
    pub fn params(&self, rec: &Recording) -> Result<Params> {
        let root_marker = match &self.root_marker {
            None => None,
            Some(r) => Some(root_index(r, &rec.labels)?),
        };
        let level = |l: [f32; 2]| Levels { lo: l[0], hi: l[1] };
        let p = Params {
            levels_e: level(self.levels_e),
            levels_c: level(self.levels_c),
            s_r: self.s_r,
            s_g: self.s_g,
            candidates: self.candidates,
            domain: self.gmm_domain,
            em_iterations: self.em_iterations,
            em_tolerance: self.em_tolerance,
            coherence_rule: self.coherence_rule,
            crossing: self.crossing,
            natural_break: self.natural_break,
            t_r: self.t_r,
            t_c: self.t_c,
            // A file's own statement of up (C3D POINT:Y_SCREEN) stands in for the format's
            // convention: `auto` keeps it unless the floor clearly says otherwise, as it keeps
            // a convention (a dancer declared +Z stands along X on a floor 5 mm steady); the
            // reader has set aside one that would lay an upright body flat or turn it upside
            // down (`upaxis` of the readers).
            up: self.up,
            convention_up: rec.declared_up.unwrap_or(rec.convention_up),
            root_marker,
            min_visibility: self.min_visibility,
            buckets: self.buckets,
            min_common: self.min_common,
            stride: self.stride,
            statistic: self.statistic,
            segmentation: self.segmentation,
            tree: self.tree,
            root: self.root,
            scale_neighbour: self.scale_neighbour,
            split_ratio: self.split_ratio,
            split_floor: self.split_floor,
        };
        p.validate().context("invalid parameters")?;
        Ok(p)
    }

    /// The core's parameters for judging `rec`'s motion before it is pooled
    /// ([`crate::infer::motion`]): these settings without the root marker, which names a
    /// label of the pooled whole, not necessarily of each recording.
    pub fn motion_params(&self, rec: &Recording) -> Result<Params> {
        Settings {
            root_marker: None,
            ..self.clone()
        }
        .params(rec)
    }

    /// These settings with the paper's method as written (see [`Params::paper`]).
    pub fn paper(self) -> Self {
        let p = Params::default().paper();
        Self {
            gmm_domain: p.domain,
            crossing: p.crossing,
            natural_break: p.natural_break,
            coherence_rule: p.coherence_rule,
            segmentation: p.segmentation,
            tree: p.tree,
            root: p.root,
            ..self
        }
    }

    /// The settings a model file recorded (its `params`), to infer the same model again.
    pub fn from_model_file(path: &Path) -> Result<Self> {
        Ok(super::document::ModelJson::read(path)?.params)
    }
}

/// A model file without `root` was hung from the top.
fn top() -> Root {
    Root::Top
}

/// The index of the marker labelled `label`, as written or without its subject prefix
/// (`RPSI` names `Derrick:RPSI` when one label alone ends so).
fn root_index(label: &str, labels: &[String]) -> Result<u16> {
    let bare = || {
        let mut it = labels
            .iter()
            .enumerate()
            .filter(|(_, l)| crate::recording::short_label(l) == label);
        match (it.next(), it.next()) {
            (Some((i, _)), None) => Some(i),
            _ => None,
        }
    };
    let i = labels
        .iter()
        .position(|l| l == label)
        .or_else(bare)
        .with_context(|| {
            format!(
                "--root-marker `{label}` is not a marker of the recording (labels: {})",
                crate::recording::some_labels(labels, 40)
            )
        })?;
    u16::try_from(i).context("--root-marker: marker index beyond 65 535")
}

/// Serde of [`Up`] as its text.
mod up_text {
    use fbm_nostd::params::Up;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(up: &Up, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(up)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Up, D::Error> {
        let text = String::deserialize(d)?;
        text.parse::<Up>()
            .map_err(|e| serde::de::Error::custom(format!("`{text}`: {e}")))
    }
}

#[cfg(test)]
mod tests {

    use super::*;
    use fbm_nostd::params::SignedAxis;

    fn rec(labels: &[&str]) -> Recording {
        Recording::new(
            labels.iter().map(|s| s.to_string()).collect(),
            100.0,
            vec![],
            SignedAxis::Y,
        )
    }

    #[test]
    fn settings_round_trip_every_parameter_through_json() {
        let r = rec(&["A", "B", "C"]);
        let p = Params {
            t_r: Some(30.0),
            t_c: Some(0.5),
            min_common: 40,
            root_marker: Some(2),
            up: Up::Fixed(SignedAxis {
                axis: 0,
                negative: true,
            }),
            stride: 4,
            convention_up: SignedAxis::Y,
            ..Params::default().paper()
        };
        let s = Settings::recorded(&p, Mode::Streaming, &r.labels);
        let text = serde_json::to_string(&s).unwrap();
        let back: Settings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.params(&r).unwrap(), p);
        assert!(text.contains(r#""up":"-x""#) && text.contains(r#""root_marker":"C""#));
        assert!(text.contains(r#""gmm_domain":"linear""#) && text.contains(r#""t_r":30.0"#));
    }

    #[test]
    fn a_root_marker_not_in_the_recording_is_an_error_naming_it() {
        let s = Settings {
            root_marker: Some("NOPE".into()),
            ..Settings::default()
        };
        let e = format!("{:#}", s.params(&rec(&["A", "B"])).unwrap_err());
        assert!(e.contains("`NOPE`") && e.contains("A, B"), "{e}");
        // Named without the subject prefix, when one label alone ends so.
        let s = Settings {
            root_marker: Some("RPSI".into()),
            ..Settings::default()
        };
        let p = s.params(&rec(&["S:LPSI", "S:RPSI"])).unwrap();
        assert_eq!(p.root_marker, Some(1));
        assert!(
            s.params(&rec(&["A:RPSI", "B:RPSI"])).is_err(),
            "two subjects: ambiguous"
        );
    }

    #[test]
    fn up_parses_every_axis_and_refuses_others() {
        for (t, axis, negative) in [("x", 0, false), ("+Y", 1, false), ("-z", 2, true)] {
            assert_eq!(t.parse(), Ok(Up::Fixed(SignedAxis { axis, negative })));
            assert_eq!(t.parse::<SignedAxis>().map(Up::Fixed), t.parse());
        }
        assert_eq!("AUTO".parse(), Ok(Up::Auto));
        assert_eq!(Up::Fixed(SignedAxis::Z).to_string(), "+z");
        assert!("w"
            .parse::<Up>()
            .unwrap_err()
            .to_string()
            .contains("expected auto"));
        assert!("auto".parse::<SignedAxis>().is_err());
    }
}
