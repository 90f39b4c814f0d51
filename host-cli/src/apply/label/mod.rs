//! Labelling (issue 23): a trial's trajectories, labelled or not, broken and swapped, named
//! from the subject's own mesh ([`crate::infer::subject`]), with no template and no trained
//! network. The stages, each a module, in the order the data flows through them:
//!
//! 1. [`Scene`]: the trial cut into **fragments**, each an unbroken piece of one channel;
//! 2. [`seed`]: on a few well-populated frames, every marker found from scratch: each
//!    segment's candidate point sets by their pair distances (and, for a handed segment, its
//!    shape turned but never mirrored), then the whole body by a beam search over segments
//!    judged by every pair's distance range; the fragments through those frames take the
//!    labels the frames agree on;
//! 3. [`grow`]: frame by frame, every label not held is predicted from its rigid partners
//!    that are (Kabsch on its pattern), and a fragment takes the label it follows in nearly
//!    all its frames, one label per frame; then every labelled fragment is checked against
//!    its prediction, cut where it leaves it (a swap, a tracker's jump) and the pieces
//!    labelled again;
//! 4. [`output`]: the labelled recording (the subject's markers in its order, then what was
//!    left unlabelled as `*N` channels) and the report: every fragment's label, confidence,
//!    or why it has none.

pub mod grow;
pub mod output;
pub mod predict;
pub mod seed;
pub mod swaps;

use crate::infer::subject::Subject;
use crate::recording::Recording;

/// No fragment (in [`Scene::holder`]).
pub const FREE: u32 = u32::MAX;

/// One unbroken piece of one channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fragment {
    /// Channel (column of the input recording).
    pub channel: usize,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
}

impl Fragment {
    /// Its frames.
    pub fn frames(&self) -> std::ops::Range<usize> {
        self.start..self.end
    }

    /// How many frames it spans.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether it spans no frame (never, for a fragment of a [`Scene`]).
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// Why a fragment was left unlabelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Unlabelled {
    /// It follows no marker's predicted place: a ghost, or a marker the subject lacks.
    FitsNoMarker,
    /// Two labels fit it about as well.
    Ambiguous,
    /// The label it fits is held by another fragment in some of its frames.
    LabelTaken,
    /// Too few of its frames have a prediction to judge it by (its partners were missing or
    /// unlabelled): a label given would be a guess.
    Unseen,
}

impl Unlabelled {
    /// The reason in words.
    pub fn text(self) -> &'static str {
        match self {
            Unlabelled::FitsNoMarker => {
                "it follows no marker's place: a ghost, or a marker the subject model lacks"
            }
            Unlabelled::Ambiguous => "two labels fit it about as well",
            Unlabelled::LabelTaken => {
                "the label it fits is held by another trajectory in some of its frames"
            }
            Unlabelled::Unseen => "too few of its frames had enough labelled partners to judge it",
        }
    }
}

/// The trial, its fragments and what has been labelled so far.
pub struct Scene<'a> {
    /// The trial.
    pub rec: &'a Recording,
    /// Its fragments, by channel then frame.
    pub fragments: Vec<Fragment>,
    /// Per frame, the fragments present.
    pub at: Vec<Vec<u32>>,
    /// Each fragment's label (a subject marker), if it has one.
    pub label: Vec<Option<usize>>,
    /// Frames × subject markers: the fragment holding each label ([`FREE`]: none).
    pub holder: Vec<u32>,
    /// Subject markers.
    pub labels: usize,
}

impl<'a> Scene<'a> {
    /// `rec` cut into fragments at its gaps, nothing labelled.
    pub fn new(rec: &'a Recording, labels: usize) -> Scene<'a> {
        let n = rec.frames();
        let fragments = (0..rec.markers())
            .flat_map(|channel| {
                rec.runs(channel, true).into_iter().map(move |r| Fragment {
                    channel,
                    start: r.start,
                    end: r.end,
                })
            })
            .collect();
        let mut scene = Scene {
            rec,
            fragments: Vec::new(),
            at: Vec::new(),
            label: Vec::new(),
            holder: vec![FREE; n * labels],
            labels,
        };
        scene.set_fragments(fragments);
        scene
    }

    /// Replaces the fragments (labels cleared), rebuilding the per-frame index.
    fn set_fragments(&mut self, fragments: Vec<Fragment>) {
        let n = self.rec.frames();
        let mut at = vec![Vec::new(); n];
        for (k, g) in fragments.iter().enumerate() {
            for f in g.frames() {
                at[f].push(k as u32);
            }
        }
        self.label = vec![None; fragments.len()];
        self.fragments = fragments;
        self.at = at;
        self.holder.iter_mut().for_each(|h| *h = FREE);
    }

    /// The fragments labelled (`true`) or not, in order.
    pub fn pieces(&self, labelled: bool) -> Vec<u32> {
        (0..self.fragments.len() as u32)
            .filter(|&k| self.label[k as usize].is_some() == labelled)
            .collect()
    }

    /// The position of fragment `k` in frame `f` (which it spans).
    pub fn point(&self, k: u32, f: usize) -> Option<[f32; 3]> {
        let g = self.fragments.get(k as usize)?;
        self.rec.frame(f)[g.channel]
    }

    /// The fragment holding label `l` in frame `f`.
    pub fn held(&self, f: usize, l: usize) -> Option<u32> {
        let h = self.holder[f * self.labels + l];
        (h != FREE).then_some(h)
    }

    /// Whether label `l` is free in every frame of fragment `k`.
    pub fn free_over(&self, k: u32, l: usize) -> bool {
        let g = self.fragments[k as usize];
        g.frames().all(|f| self.held(f, l).is_none_or(|h| h == k))
    }

    /// Gives fragment `k` label `l` (free over its frames: see [`Scene::free_over`]).
    pub fn assign(&mut self, k: u32, l: usize) {
        self.unassign(k);
        let g = self.fragments[k as usize];
        for f in g.frames() {
            self.holder[f * self.labels + l] = k;
        }
        self.label[k as usize] = Some(l);
    }

    /// Takes fragment `k`'s label away.
    pub fn unassign(&mut self, k: u32) {
        if let Some(l) = self.label[k as usize].take() {
            let g = self.fragments[k as usize];
            for f in g.frames() {
                if self.holder[f * self.labels + l] == k {
                    self.holder[f * self.labels + l] = FREE;
                }
            }
        }
    }

    /// Cuts fragment `k` at frame `at` (inside it): `k` keeps the frames before, with its
    /// label, and a new fragment (returned) takes the rest, unlabelled.
    pub fn cut(&mut self, k: u32, at: usize) -> u32 {
        let g = self.fragments[k as usize];
        debug_assert!(g.start < at && at < g.end);
        let new = self.fragments.len() as u32;
        let label = self.label[k as usize];
        self.fragments[k as usize].end = at;
        self.fragments.push(Fragment {
            channel: g.channel,
            start: at,
            end: g.end,
        });
        self.label.push(None);
        for f in at..g.end {
            for x in self.at[f].iter_mut().filter(|x| **x == k) {
                *x = new;
            }
            if let Some(l) = label {
                if self.holder[f * self.labels + l] == k {
                    self.holder[f * self.labels + l] = FREE;
                }
            }
        }
        new
    }
}

/// How the subject's geometry is sized to the trial's subject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// The same subject: distances as learnt.
    Same,
    /// Another subject of the same marker set: one scale factor found from the trial.
    Auto,
}

/// The outcome of labelling a trial.
#[derive(Clone, Debug)]
pub struct Labelling {
    /// The fragments, by channel then frame.
    pub fragments: Vec<Fragment>,
    /// Each fragment's label (subject marker).
    pub label: Vec<Option<usize>>,
    /// Each fragment's confidence, 0–1: the share of its judged frames where it was on its
    /// label's predicted place (0 for an unlabelled fragment).
    pub confidence: Vec<f32>,
    /// Why each unlabelled fragment is (`None` for a labelled one).
    pub why: Vec<Option<Unlabelled>>,
    /// The scale the subject was sized by (1: the same subject).
    pub scale: f32,
    /// Frames the key-frame search labelled from scratch.
    pub key_frames: Vec<usize>,
}

/// Labels `rec`'s trajectories with `subject`'s markers.
pub fn label(rec: &Recording, subject: &Subject, scale: Scale) -> Labelling {
    let mut scene = Scene::new(rec, subject.markers.len());
    let prepared = predict::Prepared::new(subject);
    let (s, key_frames) = seed::seed(&mut scene, &prepared, scale);
    let judged = grow::grow(&mut scene, &prepared, s);
    Labelling {
        fragments: scene.fragments.clone(),
        label: scene.label.clone(),
        confidence: judged.confidence,
        why: judged.why,
        scale: s,
        key_frames,
    }
}
