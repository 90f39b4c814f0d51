//! Whole methods by name (`--method`, `fbm eval-suite`): FBM's default, its threshold
//! variant, the paper, and two peers, each a set of [`Settings`] choices.

use super::settings::Settings;
use fbm_nostd::params::{Segmentation, Statistic, Tree};

/// A whole method by name: FBM's default, its threshold variant, the paper, or a peer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// FBM's default: spectral segments of R^E with a gap split, a spanning tree.
    Fbm,
    /// FBM's thresholds (log GMM, balanced crossing, natural break, calibrated T_C) with the
    /// paper's threshold clustering and parent voting: the default before spectral segments.
    FbmThreshold,
    /// The paper as written (Skurowski & Pawlyta 2016).
    Paper,
    /// Kirk et al. 2005: SD of the pair distance, local-scale spectral clustering (third
    /// neighbour), a minimum spanning tree.
    Kirk,
    /// A threshold on the spread (SD, equivalently variance) of the pair distance, the
    /// paper's clustering and voting.
    Variance,
}

impl Method {
    /// Every method, in the order of the evaluation tables.
    pub const ALL: [Method; 5] = [
        Method::Paper,
        Method::FbmThreshold,
        Method::Variance,
        Method::Kirk,
        Method::Fbm,
    ];

    /// Its name on the command line and in tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Fbm => "fbm",
            Method::FbmThreshold => "fbm-threshold",
            Method::Paper => "paper",
            Method::Kirk => "kirk",
            Method::Variance => "variance",
        }
    }

    /// `base` with this method's choices (mode and orientation kept).
    pub fn apply(self, base: Settings) -> Settings {
        let d = Settings::default();
        let fbm = Settings {
            statistic: d.statistic,
            segmentation: d.segmentation,
            tree: d.tree,
            scale_neighbour: d.scale_neighbour,
            split_ratio: d.split_ratio,
            split_floor: d.split_floor,
            gmm_domain: d.gmm_domain,
            crossing: d.crossing,
            natural_break: d.natural_break,
            coherence_rule: d.coherence_rule,
            ..base
        };
        match self {
            Method::Fbm => fbm,
            Method::FbmThreshold => Settings {
                segmentation: Segmentation::Threshold,
                tree: Tree::Voting,
                ..fbm
            },
            Method::Paper => fbm.paper(),
            Method::Kirk => Settings {
                statistic: Statistic::Sd,
                scale_neighbour: 3,
                split_ratio: 0.0,
                ..fbm
            },
            Method::Variance => Settings {
                statistic: Statistic::Sd,
                segmentation: Segmentation::Threshold,
                tree: Tree::Voting,
                ..fbm
            },
        }
    }
}
