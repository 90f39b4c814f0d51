//! How inference degrades on damaged recordings: a generated human (3 000 frames, 1 mm noise,
//! 2 mm soft tissue) with one kind of damage at a time, scored against its truth. What each
//! case warns is kept next to its scores. `fbm robustness --docs docs` writes
//! `docs/robustness.md`; `tests/tests/robustness.rs` asserts where it must hold.

use crate::error::Result;
use crate::infer::document::segments_json;
use crate::infer::pipeline::{infer, Mode};
use crate::infer::settings::Settings;
use crate::recording::Recording;
use crate::study::eval::{score, Score};
use crate::study::synth::{generate, RigKind, Skin, SynthOptions, Truth};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

/// One kind of damage and its strength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damage {
    /// The clean recording.
    None,
    /// Share of samples missing per marker (the generator's gaps, in runs).
    Gaps(f64),
    /// Camera noise per coordinate, mm.
    Noise(f64),
    /// This many ghost trajectories, each present for a run of 2–10 % of the frames.
    Phantoms(usize),
    /// A reflection on the floor: one stationary marker present in 90 % of frames.
    Reflection,
    /// `LHDA` and `RHDA` (left and right hand) swap labels half-way through.
    LabelSwap,
    /// A rigid four-marker box on the floor, still, beside the subject.
    StillProp,
    /// The same box pushed around the floor (sliding and turning).
    MovingProp,
    /// Share of samples thrown 100–300 mm off for one frame.
    Spikes(f64),
    /// The same, read with `--keep-spikes`.
    SpikesKept(f64),
    /// Frames in the recording.
    Short(usize),
    /// Every joint turns only ± this many degrees.
    Rom(f64),
    /// Soft tissue of this size (mm) moving as the skin model says (the clean case: 2 mm,
    /// independent).
    Soft(Skin, f64),
}

impl Damage {
    /// Every case of the study, in table order.
    pub fn all() -> Vec<Damage> {
        let mut v = vec![Damage::None];
        v.extend([0.1, 0.2, 0.3, 0.4].map(Damage::Gaps));
        v.extend([0.0, 2.0, 3.0, 5.0].map(Damage::Noise));
        v.extend([5, 20].map(Damage::Phantoms));
        v.extend([Damage::Reflection, Damage::LabelSwap]);
        v.extend([Damage::StillProp, Damage::MovingProp]);
        v.extend([0.001, 0.01, 0.03].map(Damage::Spikes));
        v.extend([0.001, 0.01].map(Damage::SpikesKept));
        v.extend([200, 500, 1000].map(Damage::Short));
        v.extend([5.0, 10.0, 20.0].map(Damage::Rom));
        for skin in [Skin::Independent, Skin::Locked] {
            v.extend([8.0, 15.0, 25.0].map(|mm| Damage::Soft(skin, mm)));
        }
        v
    }

    /// What the case is, for the table.
    pub fn describe(&self) -> String {
        match self {
            Damage::None => "none".into(),
            Damage::Gaps(g) => format!("gaps {:.0} %", g * 100.0),
            Damage::Noise(n) => format!("noise {n} mm"),
            Damage::Phantoms(k) => format!("{k} phantom trajectories"),
            Damage::Reflection => "floor reflection (still, 90 %)".into(),
            Damage::LabelSwap => "label swap LHDA ↔ RHDA at half time".into(),
            Damage::StillProp => "still box on the floor (4 markers)".into(),
            Damage::MovingProp => "box pushed on the floor (4 markers)".into(),
            Damage::Spikes(s) => format!("spikes {} % of samples", s * 100.0),
            Damage::SpikesKept(s) => format!("spikes {} %, --keep-spikes", s * 100.0),
            Damage::Short(n) => format!("{n} frames"),
            Damage::Rom(a) => format!("joints ± {a}°"),
            Damage::Soft(Skin::Independent, mm) => {
                format!("soft tissue {mm} mm, each marker on its own")
            }
            Damage::Soft(Skin::Locked, mm) => format!("soft tissue {mm} mm, locked to the joints"),
        }
    }
}

/// A seeded sequence in [0, 1), the generator's own (`ChaCha8Rng`, as `synth` draws its
/// rigs): the study does not change between runs.
struct Draws(ChaCha8Rng);

impl Draws {
    fn next(&mut self) -> f32 {
        self.0.random::<f32>()
    }
}

/// The damaged recording and its truth.
pub fn damaged(d: Damage, seed: u64) -> (Recording, Truth) {
    let mut o = SynthOptions {
        rig: RigKind::Human,
        frames: 3000,
        seed,
        ..SynthOptions::default()
    };
    match d {
        Damage::Gaps(g) => o.gaps = g,
        Damage::Noise(n) => o.noise = n,
        Damage::Short(n) => o.frames = n,
        Damage::Rom(a) => o.amplitude = Some(a),
        Damage::Soft(skin, mm) => (o.skin, o.soft) = (skin, mm),
        _ => {}
    }
    let (mut rec, truth) = generate(&o);
    let mut rng = Draws(ChaCha8Rng::seed_from_u64(seed ^ 0x5eed));
    match d {
        Damage::Phantoms(k) => add_phantoms(&mut rec, k, &mut rng),
        Damage::Reflection => add_reflection(&mut rec, &mut rng),
        Damage::LabelSwap => swap_labels(&mut rec, "LHDA", "RHDA"),
        Damage::StillProp => add_box(&mut rec, false, &mut rng),
        Damage::MovingProp => add_box(&mut rec, true, &mut rng),
        Damage::Spikes(s) | Damage::SpikesKept(s) => add_spikes(&mut rec, s, &mut rng),
        _ => {}
    }
    (rec, truth)
}

/// Appends columns `labels` whose sample in frame `f`, column `k` is `at(f, k)`.
fn append(
    rec: &mut Recording,
    labels: &[String],
    mut at: impl FnMut(usize, usize) -> Option<[f32; 3]>,
) {
    let (m, frames) = (rec.markers(), rec.frames());
    let mut samples = Vec::with_capacity(frames * (m + labels.len()));
    for f in 0..frames {
        samples.extend_from_slice(rec.frame(f));
        samples.extend((0..labels.len()).map(|k| at(f, k)));
    }
    rec.samples = samples;
    rec.labels.extend_from_slice(labels);
}

fn add_phantoms(rec: &mut Recording, k: usize, rng: &mut Draws) {
    let frames = rec.frames();
    let runs: Vec<(usize, usize, [f32; 3])> = (0..k)
        .map(|_| {
            let len = ((0.02 + 0.08 * rng.next()) * frames as f32) as usize;
            let start = (rng.next() * (frames - len) as f32) as usize;
            let at = [
                rng.next() * 1200.0 - 600.0,
                rng.next() * 1200.0 - 600.0,
                rng.next() * 1800.0,
            ];
            (start, len, at)
        })
        .collect();
    let labels: Vec<String> = (1..=k).map(|i| format!("PHANTOM{i}")).collect();
    append(rec, &labels, |f, j| {
        let (s, len, p) = runs[j];
        (f >= s && f < s + len).then(|| {
            let t = (f - s) as f32;
            [p[0] + 0.5 * t, p[1], p[2] + 30.0 * (0.05 * t).sin()]
        })
    });
}

fn add_reflection(rec: &mut Recording, rng: &mut Draws) {
    let at = [800.0, 300.0, 2.0];
    let labels = ["FLOOR".to_string()];
    let noise: Vec<f32> = (0..rec.frames()).map(|_| rng.next()).collect();
    append(rec, &labels, |f, _| {
        (noise[f] < 0.9).then(|| [at[0] + noise[f] - 0.5, at[1], at[2]])
    });
}

fn swap_labels(rec: &mut Recording, a: &str, b: &str) {
    let col = |l: &str| rec.labels.iter().position(|x| x == l).expect("a rig label");
    let (i, j) = (col(a), col(b));
    let m = rec.markers();
    for f in rec.frames() / 2..rec.frames() {
        rec.samples.swap(f * m + i, f * m + j);
    }
}

fn add_box(rec: &mut Recording, moving: bool, rng: &mut Draws) {
    let corners = [
        [0.0, 0.0, 0.0],
        [300.0, 0.0, 0.0],
        [0.0, 200.0, 0.0],
        [0.0, 0.0, 150.0],
    ];
    let labels: Vec<String> = (1..=4).map(|i| format!("BOX{i}")).collect();
    let noise: Vec<f32> = (0..rec.frames() * 12).map(|_| rng.next() - 0.5).collect();
    append(rec, &labels, |f, k| {
        let t = if moving { f as f32 / 100.0 } else { 0.0 };
        let (c, s) = ((0.3 * t).cos(), (0.3 * t).sin());
        let p = corners[k];
        let n = &noise[(f * 4 + k) * 3..(f * 4 + k) * 3 + 3];
        Some([
            c * p[0] - s * p[1] + 700.0 + 300.0 * (0.2 * t).sin() + 0.6 * n[0],
            s * p[0] + c * p[1] + 400.0 + 0.6 * n[1],
            p[2] + 0.6 * n[2],
        ])
    });
}

fn add_spikes(rec: &mut Recording, share: f64, rng: &mut Draws) {
    for s in rec.samples.iter_mut().flatten() {
        if (rng.next() as f64) < share {
            let (r, a, b) = (
                100.0 + 200.0 * rng.next(),
                rng.next() * std::f32::consts::TAU,
                rng.next() * std::f32::consts::PI,
            );
            *s = [
                s[0] + r * a.cos() * b.sin(),
                s[1] + r * a.sin() * b.sin(),
                s[2] + r * b.cos(),
            ];
        }
    }
}

/// Scores of one case.
#[derive(Clone, Debug)]
pub struct Case {
    /// The damage.
    pub damage: Damage,
    /// Scores against the truth (damage markers not scored).
    pub score: Score,
    /// Segments found and true.
    pub segments: (usize, usize),
    /// Markers excluded, by label.
    pub excluded: Vec<String>,
    /// Warnings of the model.
    pub warnings: Vec<String>,
    /// Whether the root segment holds a marker the damage added (a box, a phantom).
    pub added_root: bool,
}

/// Runs one case (exact mode, default parameters, spikes read as missing unless the case
/// keeps them).
pub fn run(d: Damage, seed: u64) -> Result<Case> {
    let (mut rec, truth) = damaged(d, seed);
    // Read as the commands read by default.
    if !matches!(d, Damage::SpikesKept(_)) {
        crate::prepare::despike::despike_with_warning(&mut rec, "robustness");
    }
    crate::prepare::swaps::warn_swaps(&mut rec, "robustness");
    let body = damaged(Damage::None, seed).0.labels;
    let p = Settings::default().params(&rec)?;
    let out = infer(&rec, &p, Mode::Exact)?;
    let json = segments_json(&out.model, &rec, "robustness", &p, Mode::Exact);
    let added_root = json
        .segments
        .iter()
        .filter(|s| s.parent.is_none())
        .flat_map(|s| &s.markers)
        .any(|l| !body.contains(l));
    Ok(Case {
        damage: d,
        score: score(&json, &truth),
        segments: (json.segments.len(), truth.segments.len()),
        excluded: json.excluded.iter().map(|e| e.marker.clone()).collect(),
        warnings: json.warnings.clone(),
        added_root,
    })
}

/// Words of a warning and the kind of warning they mark, tried in order.
const KINDS: [(&str, &str); 8] = [
    ("exchange places", "label swap"),
    ("single-frame spike", "spikes read as missing"),
    ("single marker", "single-marker segment"),
    ("excluded", "marker excluded"),
    ("steady frame", "steady frame filled"),
    ("up axis", "up axis"),
    ("over-split", "many singletons"),
    ("singleton", "many singletons"),
];

/// The kinds of warning a case gave, shortened (marker lists and numbers dropped).
fn kinds(warnings: &[String]) -> String {
    let mut out: Vec<&str> = Vec::new();
    for w in warnings {
        let k = KINDS
            .iter()
            .find(|(words, _)| w.contains(words))
            .map_or("other", |(_, kind)| kind);
        if !out.contains(&k) {
            out.push(k);
        }
    }
    if out.is_empty() {
        "—".into()
    } else {
        out.join(", ")
    }
}

/// Writes `docs/robustness.md`: its head (`robustness.head.md`) and the table of every case
/// over `seeds` generated subjects.
pub fn robustness(docs: &std::path::Path, seeds: u64) -> Result<()> {
    let head = std::fs::read_to_string(docs.join("robustness.head.md")).unwrap_or_default();
    let mut t = String::new();
    writeln!(t, "| damage | ARI (mean, worst) | tree edges | segments found ÷ true | excluded | warnings (kinds) | root holds an added marker |")?;
    writeln!(t, "| --- | --- | --- | --- | --- | --- | --- |")?;
    for d in Damage::all() {
        let cases: Vec<Case> = (1..=seeds).map(|s| run(d, s)).collect::<Result<_>>()?;
        let aris: Vec<f64> = cases.iter().map(|c| c.score.ari).collect();
        let mean = aris.iter().sum::<f64>() / aris.len() as f64;
        let worst = aris.iter().cloned().fold(f64::INFINITY, f64::min);
        let (found, total) = cases.iter().fold((0, 0), |a, c| {
            (a.0 + c.score.edges_found, a.1 + c.score.edges_total)
        });
        let segs: Vec<String> = cases
            .iter()
            .map(|c| format!("{}/{}", c.segments.0, c.segments.1))
            .collect();
        let mut excluded: Vec<String> = cases.iter().flat_map(|c| c.excluded.clone()).collect();
        excluded.sort();
        excluded.dedup();
        let all_warnings: Vec<String> = cases.iter().flat_map(|c| c.warnings.clone()).collect();
        writeln!(
            t,
            "| {} | {mean:.3}, {worst:.3} | {found}/{total} | {} | {} | {} | {} |",
            d.describe(),
            segs.join(", "),
            match excluded.len() {
                0 => "—".to_string(),
                1 => excluded[0].clone(),
                n => format!("{n} ({} …)", excluded[0]),
            },
            kinds(&all_warnings),
            cases.iter().filter(|c| c.added_root).count(),
        )?;
    }
    let text = format!("{head}\n{t}");
    crate::formats::write_atomic(&docs.join("robustness.md"), text.as_bytes())?;
    Ok(())
}
