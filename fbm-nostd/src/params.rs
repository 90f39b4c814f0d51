//! Inference parameters, validated once before any stage runs.

use crate::error::{Error, Invalid};

/// Domain in which the relationship GMM is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Domain {
    /// The ranges themselves, as the paper does.
    #[cfg_attr(feature = "clap", value(help = "The ranges themselves (the paper)."))]
    Linear,
    /// Natural logarithms of the ranges (DESIGN §12 default).
    #[cfg_attr(feature = "clap", value(help = "Their logarithms."))]
    Log,
}

/// How the threshold T_C of R^C is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum CoherenceRule {
    /// Eq. 9 on the R^C mixture alone, as the paper.
    #[cfg_attr(feature = "clap", value(help = "Eq. 9 alone (the paper)."))]
    Eq9,
    /// Eq. 9, raised to cover the R^C of the pairs that R^E calls same-segment (their
    /// log-mean + 3 SD), so gradient noise does not split rigid segments (DESIGN §12 note).
    #[cfg_attr(
        feature = "clap",
        value(help = "Raised to cover the R^C of pairs R^E calls same-segment.")
    )]
    Calibrated,
}

/// Which intersection of the first two GMM components is o(g1, g2) in eq. 9.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Crossing {
    /// w1·N1 = w2·N2, the paper's classification boundary (eq. 8).
    #[cfg_attr(
        feature = "clap",
        value(help = "Of the weighted components (the paper's eq. 8 boundary).")
    )]
    Weighted,
    /// N1 = N2: the same boundary without the class sizes, which depend on how many markers
    /// each segment carries rather than on how rigid it is.
    #[cfg_attr(feature = "clap", value(help = "Of equal-weight components."))]
    Balanced,
}

/// How markers are grouped into segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Segmentation {
    /// The paper's incremental clustering: a marker joins the first seed (TDCB order) whose
    /// R^E and R^C to it are within T_R and T_C ([`crate::cluster`]).
    #[cfg_attr(
        feature = "clap",
        value(help = "The paper's threshold clustering from seeds in TDCB order.")
    )]
    Threshold,
    /// Local-scale spectral clustering of R^E with a gap split ([`crate::spectral`]).
    #[cfg_attr(
        feature = "clap",
        value(help = "Local-scale spectral clustering of R^E with a gap split.")
    )]
    Spectral,
}

/// Which statistic of each pair's distance stands for R^E.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Statistic {
    /// The percentile range (paper eq. 2), as the streaming core computes it.
    #[cfg_attr(
        feature = "clap",
        value(help = "The percentile range of the distance (paper eq. 2).")
    )]
    Range,
    /// 4 × the standard deviation of the distance (Kirk et al. 2005; the factor puts it on
    /// the scale of a range for the motion check; the clustering is scale-free). Computed by
    /// the host's exact mode only: the streaming core refuses it.
    #[cfg_attr(
        feature = "clap",
        value(help = "4 × the SD of the distance (exact mode only).")
    )]
    Sd,
}

/// How segments get their parents.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Tree {
    /// The paper's bottom-up voting of each segment's markers ([`crate::parents`]).
    #[cfg_attr(feature = "clap", value(help = "The paper's bottom-up parent voting."))]
    Voting,
    /// A minimum spanning tree over the closest cross-segment ranges ([`crate::spanning`]).
    #[cfg_attr(
        feature = "clap",
        value(
            help = "A minimum spanning tree over the closest cross-segment ranges, from the top."
        )
    )]
    Spanning,
    /// Edges by function ([`crate::linkage`]): the minimum spanning tree over the joint fits
    /// of candidate segment pairs, a second pass over the frames after the model. The engine
    /// alone (a device, which keeps no frames) builds [`Tree::Spanning`]'s tree; the host,
    /// which holds the frames, completes it with [`crate::infer::retree`].
    #[cfg_attr(
        feature = "clap",
        value(
            help = "Segments joined where they share a centre of rotation: a spanning tree over joint fits."
        )
    )]
    Function,
}

/// Which segment the spanning tree hangs from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Root {
    /// The hub: the segment from which the tree is shallowest (a human's pelvis or trunk, a
    /// quadruped's trunk), ties to the larger segment, then the one nearer the top.
    #[cfg_attr(
        feature = "clap",
        value(help = "The segment from which the tree is shallowest (pelvis or trunk).")
    )]
    Hub,
    /// The segment at the top of the body (the first in TDCB order that is no prop).
    #[cfg_attr(feature = "clap", value(help = "The segment at the top of the body."))]
    Top,
}

/// A coordinate axis with a sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SignedAxis {
    /// 0 = x, 1 = y, 2 = z.
    pub axis: u8,
    /// True for the negative direction.
    pub negative: bool,
}

impl SignedAxis {
    /// +X.
    pub const X: Self = Self {
        axis: 0,
        negative: false,
    };
    /// +Y (TRC / OpenSim convention).
    pub const Y: Self = Self {
        axis: 1,
        negative: false,
    };
    /// +Z (C3D convention).
    pub const Z: Self = Self {
        axis: 2,
        negative: false,
    };

    /// The unit vector of this axis.
    pub fn vector(self) -> [f32; 3] {
        let mut v = [0.0; 3];
        v[(self.axis % 3) as usize] = if self.negative { -1.0 } else { 1.0 };
        v
    }
}

/// `+x`, `-z`, …: how files, flags and models write an axis.
impl core::fmt::Display for SignedAxis {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let sign = if self.negative { '-' } else { '+' };
        write!(f, "{sign}{}", ['x', 'y', 'z'][(self.axis % 3) as usize])
    }
}

/// Text that is not an axis (`x`, `+y`, `-z`, any case) or an up rule (also `auto`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotAnAxis {
    /// An up rule was expected (`auto` was also allowed).
    pub up: bool,
}

impl core::fmt::Display for NotAnAxis {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let auto = if self.up { "auto, " } else { "" };
        write!(f, "expected {auto}x, y, z, -x, -y or -z")
    }
}

impl core::error::Error for NotAnAxis {}

/// Parses `x`, `+y`, `-z` (any case).
impl core::str::FromStr for SignedAxis {
    type Err = NotAnAxis;
    fn from_str(s: &str) -> Result<Self, NotAnAxis> {
        let (negative, a) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s.strip_prefix('+').unwrap_or(s)),
        };
        let axis = match a.as_bytes() {
            [b'x' | b'X'] => 0,
            [b'y' | b'Y'] => 1,
            [b'z' | b'Z'] => 2,
            _ => return Err(NotAnAxis { up: false }),
        };
        Ok(Self { axis, negative })
    }
}

/// How the recording's up direction is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Up {
    /// The file's convention unless the data clearly say otherwise (see [`crate::tdcb`]).
    Auto,
    /// This axis, whatever the data say.
    Fixed(SignedAxis),
}

/// `auto` or the axis.
impl core::fmt::Display for Up {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Up::Auto => f.write_str("auto"),
            Up::Fixed(a) => a.fmt(f),
        }
    }
}

/// Parses `auto` (any case) or an axis.
impl core::str::FromStr for Up {
    type Err = NotAnAxis;
    fn from_str(s: &str) -> Result<Self, NotAnAxis> {
        if s.eq_ignore_ascii_case("auto") {
            return Ok(Up::Auto);
        }
        s.parse().map(Up::Fixed).map_err(|_| NotAnAxis { up: true })
    }
}

/// Lower and upper percentile levels of one range measure, as fractions in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Levels {
    /// Lower level, e.g. 0.005.
    pub lo: f32,
    /// Upper level, e.g. 0.995.
    pub hi: f32,
}

/// Every tunable number of the pipeline. `Params::default()` is the documented default.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Params {
    /// Percentile levels of R^E (paper: 0.5 and 99.5).
    pub levels_e: Levels,
    /// Percentile levels of R^C (paper: 1 and 99).
    pub levels_c: Levels,
    /// Threshold tuning of R^E (eq. 9).
    pub s_r: f32,
    /// Threshold tuning of R^C (eq. 9).
    pub s_g: f32,
    /// Parent candidates proposed per marker (f).
    pub candidates: u8,
    /// GMM fitting domain.
    pub domain: Domain,
    /// EM iteration cap.
    pub em_iterations: u16,
    /// EM stops once the mean log-likelihood per value changes by less than this.
    pub em_tolerance: f32,
    /// Rule for T_C.
    pub coherence_rule: CoherenceRule,
    /// Kind of o(g1, g2).
    pub crossing: Crossing,
    /// Move the boundary into a clear empty gap above the first class when there is one.
    pub natural_break: bool,
    /// Fixed T_R in mm, overriding the mixture rule (an operator's choice).
    pub t_r: Option<f32>,
    /// Fixed T_C in mm, overriding the mixture rule.
    pub t_c: Option<f32>,
    /// Up direction rule.
    pub up: Up,
    /// Up axis of the file's convention (C3D +Z, TRC +Y), used by `Up::Auto`.
    pub convention_up: SignedAxis,
    /// Marker index forced as the top of the body (P0); with the spanning tree its segment is
    /// also the root, the tree re-hung from it.
    pub root_marker: Option<u16>,
    /// Share of frames a marker must be present in to take part.
    pub min_visibility: f32,
    /// Number of top-down buckets of the TDCB order.
    pub buckets: u8,
    /// Fewest common samples for a finite range.
    pub min_common: u32,
    /// Which statistic of the distance stands for R^E.
    pub statistic: Statistic,
    /// How markers are grouped into segments.
    pub segmentation: Segmentation,
    /// How segments get their parents.
    pub tree: Tree,
    /// Spanning: which segment the tree hangs from, unless `root_marker` names one (its
    /// segment is then the root).
    pub root: Root,
    /// Spectral: which nearest range sets a marker's local scale (1–8; 2 = second nearest).
    pub scale_neighbour: u8,
    /// Spectral: a cluster splits where its top average-linkage merge exceeds this many times
    /// the median of its members' nearest within-cluster ranges (0 = never).
    pub split_ratio: f32,
    /// Spectral: the gap split compares with at least this many times the recording's
    /// median nearest range (its noise floor), so a cluster as tight as the recording's
    /// tightest pairs is not cut by its own last tenths of a millimetre (0 = the cluster's
    /// own scale only).
    pub split_floor: f32,
    /// Streaming: each pair's estimators take every `stride`-th frame, the pairs staggered so
    /// that every frame updates 1/stride of them (1 = every frame; a device trades accuracy
    /// for real time with 2–4). Exact mode always uses every frame.
    pub stride: u8,
}

/// Default EM tolerance (see docs/speed.md for how it was chosen).
const EM_TOLERANCE: f32 = 1e-5;

impl Default for Params {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Params {
    /// The documented defaults (the same as `Params::default()`, usable in constants).
    pub const DEFAULT: Self = Self {
        levels_e: Levels {
            lo: 0.005,
            hi: 0.995,
        },
        levels_c: Levels { lo: 0.01, hi: 0.99 },
        s_r: 1.0,
        s_g: 1.0,
        candidates: 2,
        domain: Domain::Log,
        em_iterations: 200,
        em_tolerance: EM_TOLERANCE,
        coherence_rule: CoherenceRule::Calibrated,
        crossing: Crossing::Balanced,
        natural_break: true,
        t_r: None,
        t_c: None,
        up: Up::Auto,
        convention_up: SignedAxis::Z,
        root_marker: None,
        min_visibility: 0.5,
        buckets: 10,
        min_common: 16,
        stride: 1,
        statistic: Statistic::Range,
        segmentation: Segmentation::Spectral,
        tree: Tree::Function,
        root: Root::Hub,
        scale_neighbour: 2,
        split_ratio: 3.0,
        split_floor: 1.0,
    };

    /// The EM stopping rule of these parameters.
    pub fn em(&self) -> crate::gmm::Em {
        crate::gmm::Em {
            iterations: self.em_iterations,
            tolerance: self.em_tolerance,
        }
    }

    /// These parameters with the paper's method as written (Skurowski & Pawlyta 2016 §3.2):
    /// GMM on the ranges themselves, o(g1, g2) of the weighted components, no gap search,
    /// T_C by eq. 9 alone, threshold clustering and parent voting.
    pub fn paper(self) -> Self {
        Self {
            domain: Domain::Linear,
            crossing: Crossing::Weighted,
            natural_break: false,
            coherence_rule: CoherenceRule::Eq9,
            segmentation: Segmentation::Threshold,
            tree: Tree::Voting,
            root: Root::Top,
            ..self
        }
    }

    /// The spectral constants of these parameters.
    pub fn spectral(&self) -> crate::spectral::Spectral {
        crate::spectral::Spectral {
            scale_neighbour: self.scale_neighbour,
            split_ratio: self.split_ratio,
            split_floor: self.split_floor,
        }
    }

    /// Checks every field; the stages assume a validated set.
    pub fn validate(&self) -> Result<(), Error> {
        for l in [self.levels_e, self.levels_c] {
            let ok = l.lo.is_finite()
                && l.hi.is_finite()
                && (0.001..=0.1).contains(&l.lo)
                && (0.9..=0.999).contains(&l.hi);
            if !ok {
                return Err(Error::InvalidParameter(Invalid::Levels));
            }
        }
        if [self.t_r, self.t_c]
            .iter()
            .flatten()
            .any(|t| !(t.is_finite() && *t >= 0.0))
        {
            return Err(Error::InvalidParameter(Invalid::Threshold));
        }
        if !self.s_r.is_finite() || !self.s_g.is_finite() {
            return Err(Error::InvalidParameter(Invalid::Tuning));
        }
        if self.candidates == 0 || self.candidates > 8 {
            return Err(Error::InvalidParameter(Invalid::Candidates));
        }
        if self.em_iterations == 0 {
            return Err(Error::InvalidParameter(Invalid::EmIterations));
        }
        if !(self.em_tolerance.is_finite() && self.em_tolerance >= 0.0) {
            return Err(Error::InvalidParameter(Invalid::EmTolerance));
        }
        if !(0.0..=1.0).contains(&self.min_visibility) {
            return Err(Error::InvalidParameter(Invalid::MinVisibility));
        }
        if self.buckets == 0 {
            return Err(Error::InvalidParameter(Invalid::Buckets));
        }
        if !(1..=16).contains(&self.stride) {
            return Err(Error::InvalidParameter(Invalid::Stride));
        }
        if !(1..=8).contains(&self.scale_neighbour) {
            return Err(Error::InvalidParameter(Invalid::ScaleNeighbour));
        }
        if !(self.split_floor.is_finite() && self.split_floor >= 0.0) {
            return Err(Error::InvalidParameter(Invalid::SplitFloor));
        }
        if !(self.split_ratio.is_finite() && self.split_ratio >= 0.0) {
            return Err(Error::InvalidParameter(Invalid::SplitRatio));
        }
        if self.min_common < 2 {
            return Err(Error::InvalidParameter(Invalid::MinCommon));
        }
        Ok(())
    }
}
