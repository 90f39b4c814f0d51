//! `fbm label-bench` (issue 23, item 4): the subject learnt from one labelled trial (or
//! several pooled) labels another trial of the same subject after the published fault models
//! are applied to it, and a nearest-neighbour tracker that starts from a correctly labelled
//! first frame labels the same faulted trial, in the same run. Faults, from a fixed seed:
//!
//! - `clean`: labels stripped and the channel order shuffled;
//! - `default`: as `clean`, and one marker moved 15 mm on its segment from a third of the trial
//!   on (re-stuck); up to 5 swaps, where two markers pass within 50 mm the trajectories
//!   exchange from that frame on; up to 50 random cuts, each followed by an occlusion of
//!   10–60 frames; ghost fragments (three streams, so 0–3 at a time, 10–100 frames each, riding
//!   30–200 mm from a real marker); every trajectory split at its gaps.
//!
//! Scored per real-marker sample: right, wrong, left unlabelled; ghost samples rejected;
//! trajectory pieces entirely right; frames entirely right; swaps repaired; left–right
//! exchanges.

use crate::apply::artefacts::pattern;
use crate::apply::label::{self, Scale};
use crate::error::Result;
use crate::infer::subject::Subject;
use crate::recording::{short_label, Recording};
use fbm_nostd::skeleton::rigid::{kabsch, vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

/// A sample of no marker (missing).
pub const NONE: u32 = u32::MAX;

/// A ghost's sample.
pub const GHOST: u32 = u32::MAX - 1;

/// The fault levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Labels stripped, channels shuffled.
    Clean,
    /// The module's full list.
    Default,
}

impl Level {
    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Level::Clean => "clean",
            Level::Default => "default",
        }
    }
}

/// A faulted trial and its truth.
pub struct Faulted {
    /// Unlabelled channels `*0` ….
    pub rec: Recording,
    /// Per sample (frame × channel): the true marker (column of the labelled trial), [`GHOST`]
    /// or [`NONE`].
    pub truth: Vec<u32>,
    /// Swaps injected: (marker, marker, frame).
    pub swaps: Vec<(usize, usize, usize)>,
}

/// A channel under construction: per frame, the sample and its truth.
type Channel = Vec<Option<([f32; 3], u32)>>;

/// `rec` (labelled) with the faults of `level` from `seed`.
pub fn faults(rec: &Recording, level: Level, seed: u64) -> Faulted {
    let (n, m) = (rec.frames(), rec.markers());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ch: Vec<Channel> = (0..m)
        .map(|i| {
            (0..n)
                .map(|f| rec.frame(f)[i].map(|p| (p, i as u32)))
                .collect()
        })
        .collect();
    let mut swaps = Vec::new();
    if level == Level::Default {
        restick(rec, &mut ch, &mut rng);
        swaps = swap(&mut ch, &mut rng);
        cut(&mut ch, &mut rng);
        ghosts(rec, &mut ch, &mut rng);
        ch = ch.into_iter().flat_map(split).collect();
    }
    // Shuffle (Fisher–Yates).
    for i in (1..ch.len()).rev() {
        let j = rng.random_range(0..=i);
        ch.swap(i, j);
    }
    let w = ch.len();
    let mut samples = vec![None; n * w];
    let mut truth = vec![NONE; n * w];
    for (c, col) in ch.iter().enumerate() {
        for (f, s) in col.iter().enumerate() {
            if let Some((p, t)) = s {
                samples[f * w + c] = Some(*p);
                truth[f * w + c] = *t;
            }
        }
    }
    let labels = (0..w).map(|i| format!("*{i}")).collect();
    Faulted {
        rec: rec.with_channels(labels, samples),
        truth,
        swaps,
    }
}

/// One marker moved 15 mm on its segment (carried by its three most rigid partners) from a
/// third of the trial on.
fn restick(rec: &Recording, ch: &mut [Channel], rng: &mut ChaCha8Rng) {
    let (n, m) = (rec.frames(), rec.markers());
    let partners = pattern::partners(rec, &[]);
    let from = n / 3;
    let Some(x) = (0..m)
        .map(|k| (k + rng.random_range(0..m)) % m)
        .find(|&x| partners[x].len() >= 3 && rec.frame(from)[x].is_some())
    else {
        return;
    };
    let set: Vec<u16> = partners[x]
        .iter()
        .take(3)
        .map(|p| p.marker as u16)
        .collect();
    let v = direction(rng) * 15.0;
    for (f, s) in ch[x].iter_mut().enumerate().skip(from) {
        if let Some((p, _)) = s {
            let r = kabsch(&set, rec.frame(from), rec.frame(f))
                .map_or(nalgebra::Matrix3::identity(), |q| q.r);
            let y = vector(*p) + r * v;
            *p = [y.x as f32, y.y as f32, y.z as f32];
        }
    }
}

/// Up to five swaps where two markers come within 50 mm: the channels exchange from there on.
fn swap(ch: &mut [Channel], rng: &mut ChaCha8Rng) -> Vec<(usize, usize, usize)> {
    let (m, n) = (ch.len(), ch.first().map_or(0, Vec::len));
    let d = |a: &Channel, b: &Channel, f: usize| match (a[f], b[f]) {
        (Some((p, _)), Some((q, _))) => Some(crate::prepare::despike::dist(p, q)),
        _ => None,
    };
    let mut events = Vec::new();
    for a in 0..m {
        for b in a + 1..m {
            for f in 1..n {
                if let (Some(now), Some(before)) = (d(&ch[a], &ch[b], f), d(&ch[a], &ch[b], f - 1))
                {
                    if now < 50.0 && before >= 50.0 {
                        events.push((a, b, f));
                    }
                }
            }
        }
    }
    let mut done: Vec<(usize, usize, usize)> = Vec::new();
    while done.len() < 5 && !events.is_empty() {
        let (a, b, f) = events.swap_remove(rng.random_range(0..events.len()));
        if done
            .iter()
            .any(|&(x, y, _)| [x, y].contains(&a) || [x, y].contains(&b))
        {
            continue;
        }
        // The truth follows the samples.
        let (lo, hi) = ch.split_at_mut(b);
        lo[a][f..n].swap_with_slice(&mut hi[0][f..n]);
        done.push((a, b, f));
    }
    done
}

/// Up to 50 random cuts, each followed by an occlusion of 10–60 frames.
fn cut(ch: &mut [Channel], rng: &mut ChaCha8Rng) {
    let n = ch.first().map_or(0, Vec::len);
    if n < 2 {
        return;
    }
    for _ in 0..50 {
        let c = rng.random_range(0..ch.len());
        let t = rng.random_range(1..n);
        let occ = rng.random_range(10..=60);
        if ch[c][t].is_some() {
            ch[c][t..(t + occ).min(n)]
                .iter_mut()
                .for_each(|s| *s = None);
        }
    }
}

/// Three streams of ghost fragments (so 0–3 at a time), 10–100 frames each, each riding
/// 30–200 mm from a real marker.
fn ghosts(rec: &Recording, ch: &mut Vec<Channel>, rng: &mut ChaCha8Rng) {
    let (n, m) = (rec.frames(), rec.markers());
    for _ in 0..3 {
        let mut t = rng.random_range(0..200usize);
        while t < n {
            let len = rng.random_range(10..=100usize);
            let host = rng.random_range(0..m);
            let r = rng.random_range(30.0..200.0f32);
            let dir = direction(rng) * f64::from(r);
            let mut g: Channel = vec![None; n];
            for (f, s) in g.iter_mut().enumerate().take((t + len).min(n)).skip(t) {
                *s = rec.frame(f)[host].map(|p| {
                    let mut j = || rng.random_range(-0.5..0.5f32);
                    (
                        [
                            p[0] + dir[0] as f32 + j(),
                            p[1] + dir[1] as f32 + j(),
                            p[2] + dir[2] as f32 + j(),
                        ],
                        GHOST,
                    )
                });
            }
            ch.push(g);
            t += len + rng.random_range(20..300usize);
        }
    }
}

/// A random direction (unit vector; uniform in the cube, then normalised).
fn direction(rng: &mut ChaCha8Rng) -> nalgebra::Vector3<f64> {
    let v = nalgebra::Vector3::new(
        rng.random_range(-1.0..1.0f64),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    v / v.norm().max(1e-9)
}

/// A channel split at its gaps: one channel per unbroken piece.
fn split(c: Channel) -> Vec<Channel> {
    let n = c.len();
    let mut out = Vec::new();
    let mut cur: Option<Channel> = None;
    for (f, s) in c.into_iter().enumerate() {
        match (s, cur.as_mut()) {
            (Some(x), Some(v)) => v[f] = Some(x),
            (Some(x), None) => {
                let mut v = vec![None; n];
                v[f] = Some(x);
                cur = Some(v);
            }
            (None, _) => out.extend(cur.take()),
        }
    }
    out.extend(cur);
    out
}

/// The scores of one labelling of a faulted trial.
#[derive(Clone, Copy, Debug, Default)]
pub struct Score {
    /// Real-marker samples.
    pub samples: usize,
    /// Of them labelled right.
    pub right: usize,
    /// Labelled wrong.
    pub wrong: usize,
    /// Ghost samples.
    pub ghosts: usize,
    /// Of them left unlabelled.
    pub ghosts_rejected: usize,
    /// Trajectory pieces.
    pub pieces: usize,
    /// Of them with every sample right (a ghost's: unlabelled).
    pub pieces_right: usize,
    /// Frames.
    pub frames: usize,
    /// Of them with every sample right.
    pub frames_right: usize,
    /// Swaps injected.
    pub swaps: usize,
    /// Of them repaired (the two markers' samples over the next half second ≥ 95 % right).
    pub swaps_repaired: usize,
    /// Wrong samples given the marker of the other side (`L…` for `R…`).
    pub mirrored: usize,
}

impl Score {
    /// Adds `o`.
    pub fn add(&mut self, o: &Score) {
        self.samples += o.samples;
        self.right += o.right;
        self.wrong += o.wrong;
        self.ghosts += o.ghosts;
        self.ghosts_rejected += o.ghosts_rejected;
        self.pieces += o.pieces;
        self.pieces_right += o.pieces_right;
        self.frames += o.frames;
        self.frames_right += o.frames_right;
        self.swaps += o.swaps;
        self.swaps_repaired += o.swaps_repaired;
        self.mirrored += o.mirrored;
    }
}

/// Whether labels `a` and `b` name the two sides of one marker.
fn mirrored(a: &str, b: &str) -> bool {
    let (a, b) = (short_label(a), short_label(b));
    let side = |s: &str| s.chars().next().filter(|c| *c == 'L' || *c == 'R');
    match (side(a), side(b)) {
        (Some(x), Some(y)) => x != y && a[1..] == b[1..],
        _ => false,
    }
}

/// The score of `given` (per sample of `f.rec`: the true-trial column given, or [`NONE`]),
/// `names` the true trial's labels.
pub fn score(f: &Faulted, given: &[u32], names: &[String]) -> Score {
    let (n, w) = (f.rec.frames(), f.rec.markers());
    let mut s = Score {
        frames: n,
        swaps: f.swaps.len(),
        ..Score::default()
    };
    let ok = |k: usize| match f.truth[k] {
        NONE => true,
        GHOST => given[k] == NONE,
        t => given[k] == t,
    };
    for fr in 0..n {
        let mut all = true;
        for c in 0..w {
            let k = fr * w + c;
            match f.truth[k] {
                NONE => {}
                GHOST => {
                    s.ghosts += 1;
                    s.ghosts_rejected += usize::from(given[k] == NONE);
                }
                t => {
                    s.samples += 1;
                    if given[k] == t {
                        s.right += 1;
                    } else if given[k] != NONE {
                        s.wrong += 1;

                        s.mirrored +=
                            usize::from(mirrored(&names[t as usize], &names[given[k] as usize]));
                    }
                }
            }
            all &= ok(k);
        }
        s.frames_right += usize::from(all);
    }
    for c in 0..w {
        let mut start = None;
        for fr in 0..=n {
            let here = fr < n && f.truth[fr * w + c] != NONE;
            match (here, start) {
                (true, None) => start = Some(fr),
                (false, Some(a)) => {
                    s.pieces += 1;
                    s.pieces_right += usize::from((a..fr).all(|x| ok(x * w + c)));
                    start = None;
                }
                _ => {}
            }
        }
    }
    let half = (f.rec.rate / 2.0).round() as usize;
    for &(a, b, t) in &f.swaps {
        let (mut tot, mut good) = (0usize, 0usize);
        for fr in t..(t + half).min(n) {
            for c in 0..w {
                let k = fr * w + c;
                if f.truth[k] == a as u32 || f.truth[k] == b as u32 {
                    tot += 1;
                    good += usize::from(given[k] == f.truth[k]);
                }
            }
        }
        s.swaps_repaired += usize::from(tot > 0 && good * 20 >= tot * 19);
    }
    s
}

/// FBM's labelling of `f` with `subject`, per sample as the true trial's column (`names`).
pub fn fbm_given(f: &Faulted, subject: &Subject, names: &[String], scale: Scale) -> Vec<u32> {
    let got = label::label(&f.rec, subject, scale);
    let to_truth: Vec<u32> = subject
        .markers
        .iter()
        .map(|l| {
            names
                .iter()
                .position(|x| short_label(x) == short_label(l))
                .map_or(NONE, |i| i as u32)
        })
        .collect();
    let w = f.rec.markers();
    let mut given = vec![NONE; f.truth.len()];
    for (g, l) in got.fragments.iter().zip(&got.label) {
        if let Some(l) = l {
            for fr in g.frames() {
                given[fr * w + g.channel] = to_truth[*l];
            }
        }
    }
    given
}

/// What the nearest-neighbour tracker is told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Told {
    /// Every marker of the first frame (the baseline).
    FirstFrame,
    /// Every marker where it is first seen in the trial (a stronger baseline, for trials
    /// that start with markers out of view).
    FirstSeen,
}

/// The nearest-neighbour tracker: the markers it is `told` labelled right, then in each
/// frame every label takes the nearest free point within its gate (20 mm, 10 mm more per
/// frame unseen, at most 100 mm) from where its last velocity carries it, nearest pairs
/// first.
pub fn nearest_neighbour(f: &Faulted, told: Told) -> Vec<u32> {
    let (n, w) = (f.rec.frames(), f.rec.markers());
    let mut given = vec![NONE; f.truth.len()];
    // Per label: last position, its frame, velocity per frame.
    let mut state: std::collections::BTreeMap<u32, ([f32; 3], usize, [f32; 3])> =
        Default::default();
    for fr in 0..n {
        let row = f.rec.frame(fr);
        let mut taken = vec![false; w];
        let mut done = std::collections::BTreeSet::new();
        if fr == 0 || told == Told::FirstSeen {
            for (c, p) in row.iter().enumerate() {
                let t = f.truth[fr * w + c];
                if let (true, Some(p)) = (t != NONE && t != GHOST && !state.contains_key(&t), p) {
                    state.insert(t, (*p, fr, [0.0; 3]));
                    given[fr * w + c] = t;
                    taken[c] = true;
                    done.insert(t);
                }
            }
        }
        let mut pairs: Vec<(f32, u32, usize)> = Vec::new();
        for (&l, &(p, at, v)) in state.iter().filter(|(l, _)| !done.contains(*l)) {
            let dt = (fr - at) as f32;
            let guess = [p[0] + v[0] * dt, p[1] + v[1] * dt, p[2] + v[2] * dt];
            let gate = (20.0 + 10.0 * (dt - 1.0)).min(100.0);
            for (c, q) in row.iter().enumerate() {
                if let Some(q) = q.filter(|_| !taken[c]) {
                    let d = crate::prepare::despike::dist(guess, q);
                    if d <= gate {
                        pairs.push((d, l, c));
                    }
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        for (_, l, c) in pairs {
            if taken[c] || done.contains(&l) {
                continue;
            }
            let (Some(q), Some(e)) = (row[c], state.get_mut(&l)) else {
                continue;
            };
            taken[c] = true;
            done.insert(l);
            given[fr * w + c] = l;
            let v = if e.1 + 1 == fr {
                [q[0] - e.0[0], q[1] - e.0[1], q[2] - e.0[2]]
            } else {
                [0.0; 3]
            };
            *e = (q, fr, v);
        }
    }
    given
}

/// One benchmark case: the subject's trials, the trial labelled.
pub struct Case {
    /// Shown name.
    pub name: String,
    /// The labelled trials the subject is learnt from (pooled when several).
    pub learn: Vec<PathBuf>,
    /// The trial labelled.
    pub trial: PathBuf,
}

/// The cases found under `data` (those whose files are there).
pub fn cases(data: &Path) -> Vec<Case> {
    let a = data.join("aclouthier-auto-marker-label");
    let q = data.join("c3d.org-samples/sample_26");
    let c = data.join("cadop-pyCGM");
    let walk = |i: usize| q.join(format!("Walking_Hybrid_1_{i}.c3d"));
    let mut v = vec![
        (
            "aclouthier kneel→prone learns, prone→run labelled",
            vec![a.join("KneeltoProne01.c3d")],
            a.join("PronetoRun01.c3d"),
        ),
        (
            "aclouthier prone→run learns, kneel→prone labelled",
            vec![a.join("PronetoRun01.c3d")],
            a.join("KneeltoProne01.c3d"),
        ),
        (
            "cadop walk learns, its static trial labelled",
            vec![c.join("Movement_trial.c3d")],
            c.join("Static_trial.c3d"),
        ),
        (
            "cadop static learns, its walk labelled",
            vec![c.join("Static_trial.c3d")],
            c.join("Movement_trial.c3d"),
        ),
    ];
    for i in 2..=5 {
        v.push((
            "sample_26 walk 1 learns, walk {i} labelled",
            vec![walk(1)],
            walk(i),
        ));
    }
    for i in 3..=5 {
        v.push((
            "sample_26 walks 1+2 pooled learn, walk {i} labelled",
            vec![walk(1), walk(2)],
            walk(i),
        ));
    }
    v.into_iter()
        .filter(|(_, l, t)| t.exists() && l.iter().all(|p| p.exists()))
        .map(|(name, learn, trial)| Case {
            name: name.replace("{i}", &trial_number(&trial)),
            learn,
            trial,
        })
        .collect()
}

fn trial_number(p: &Path) -> String {
    p.file_stem()
        .and_then(|s| s.to_str())
        .and_then(|s| s.rsplit('_').next())
        .unwrap_or("")
        .to_string()
}

/// The subject learnt from `files` (pooled when several).
pub fn learn(files: &[PathBuf]) -> Result<Subject> {
    let settings = crate::infer::settings::Settings::default();
    let recs: Vec<(String, Recording)> = files
        .iter()
        .map(|p| Ok((p.display().to_string(), crate::formats::read_recording(p)?)))
        .collect::<Result<_>>()?;
    let rec = if recs.len() == 1 {
        recs.into_iter().next().map(|x| x.1).expect("one recording")
    } else {
        crate::prepare::pool::pool(recs, &settings)?
    };
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    learn_recording(&rec, &names)
}

/// The subject learnt from `rec` (read from `files`), with the default settings.
pub fn learn_recording(rec: &Recording, files: &[String]) -> Result<Subject> {
    let settings = crate::infer::settings::Settings::default();
    let got = crate::infer::run::infer(files, rec, &settings, crate::progress::QUIET)?;
    Subject::learn(rec, &got.model, files)
}

/// The case's trial restricted to the subject's markers (a label the subject lacks cannot be
/// given: such channels are left out of the score).
fn trial_of(case: &Case, subject: &Subject) -> Result<Recording> {
    let rec = crate::formats::read_recording(&case.trial)?;
    let keep: Vec<usize> = (0..rec.markers())
        .filter(|&i| {
            subject
                .markers
                .iter()
                .any(|l| short_label(l) == short_label(&rec.labels[i]))
        })
        .collect();
    let (n, m) = (rec.frames(), rec.markers());
    Ok(Recording {
        labels: keep.iter().map(|&i| rec.labels[i].clone()).collect(),
        samples: (0..n)
            .flat_map(|f| keep.iter().map(move |&i| f * m + i))
            .map(|k| rec.samples[k])
            .collect(),
        ..rec
    })
}

/// One case at one level: (FBM's score, the tracker's score, FBM's seconds).
pub fn run_case(
    case: &Case,
    subject: &Subject,
    level: Level,
    seed: u64,
) -> Result<(Score, Score, f64)> {
    Ok(run_on(&trial_of(case, subject)?, subject, level, seed))
}

/// `trial` (labelled with the subject's markers) faulted at `level` from `seed`, labelled by
/// FBM and by the tracker told the first frame: (FBM's score, the tracker's score, FBM's
/// seconds).
pub fn run_on(
    trial: &Recording,
    subject: &Subject,
    level: Level,
    seed: u64,
) -> (Score, Score, f64) {
    let (a, b, _, t) = run_all(trial, subject, level, seed);
    (a, b, t)
}

/// [`run_on`], and the score of the tracker told every marker where it is first seen.
pub fn run_all(
    trial: &Recording,
    subject: &Subject,
    level: Level,
    seed: u64,
) -> (Score, Score, Score, f64) {
    let f = faults(trial, level, seed);
    let t = std::time::Instant::now();
    let ours = fbm_given(&f, subject, &trial.labels, Scale::Same);
    let secs = t.elapsed().as_secs_f64();
    let nn = nearest_neighbour(&f, Told::FirstFrame);
    let seen = nearest_neighbour(&f, Told::FirstSeen);
    (
        score(&f, &ours, &trial.labels),
        score(&f, &nn, &trial.labels),
        score(&f, &seen, &trial.labels),
        secs,
    )
}

/// The fault seeds of every case (the scores are summed over them: one draw of faults
/// decides a few swaps and ghosts, and moves a case's figures by percents).
pub const SEEDS: [u64; 3] = [23, 24, 25];

/// The table rows of `trial` labelled by `subject` at every level.
fn rows(out: &mut String, name: &str, trial: &Recording, subject: &Subject) {
    use std::fmt::Write as _;
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    for level in [Level::Clean, Level::Default] {
        let (mut s, mut nn, mut seen, mut secs) =
            (Score::default(), Score::default(), Score::default(), 0.0);
        for seed in SEEDS {
            let (a, b, c, t) = run_all(trial, subject, level, seed);
            s.add(&a);
            nn.add(&b);
            seen.add(&c);
            secs += t / SEEDS.len() as f64;
        }
        let unl = s.samples - s.right - s.wrong;
        let ghosts = if s.ghosts == 0 {
            "—".to_string()
        } else {
            format!("{:.1} %", pct(s.ghosts_rejected, s.ghosts))
        };
        let _ = writeln!(
            out,
            "| {name} | {} | {:.2} % | {:.3} % | {:.2} % | {ghosts} | {:.1} % | {:.1} % | {}/{} | {} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {secs:.2} |",
            level.name(),
            pct(s.right, s.samples),
            pct(s.wrong, s.samples),
            pct(unl, s.samples),
            pct(s.pieces_right, s.pieces),
            pct(s.frames_right, s.frames),
            s.swaps_repaired,
            s.swaps,
            s.mirrored,
            pct(nn.right, nn.samples),
            pct(nn.wrong, nn.samples),
            pct(seen.right, seen.samples),
            pct(seen.wrong, seen.samples),
        );
    }
}

/// Writes `docs/label.md`: every case at every level, FBM beside the tracker.
pub fn label_bench(docs: &Path, data: &Path) -> Result<()> {
    use std::fmt::Write as _;
    let mut out = std::fs::read_to_string(docs.join("label.head.md")).unwrap_or_default();
    let _ = writeln!(out, "| case | faults | FBM right | FBM wrong | FBM unlabelled | ghosts rejected | pieces right | frames right | swaps repaired | L↔R | tracker right | tracker wrong | tracker (first seen) right | tracker (first seen) wrong | FBM s |");
    let _ = writeln!(
        out,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for case in cases(data) {
        let subject = match learn(&case.learn) {
            Ok(s) => s,
            Err(e) => {
                let why = format!("{e:#}").replace('|', "/");
                let _ = writeln!(out, "| {} | — | no subject: {why} |||||||||||||", case.name);
                continue;
            }
        };
        let trial = trial_of(&case, &subject)?;
        rows(&mut out, &case.name, &trial, &subject);
    }
    let generated = |seed| {
        let o = crate::study::synth::SynthOptions {
            frames: 2000,
            noise: 1.0,
            seed,
            ..Default::default()
        };
        crate::study::synth::generate(&o).0
    };
    let subject = learn_recording(&generated(0), &["generated seed 0".to_string()])?;
    rows(
        &mut out,
        "generated human (1 mm noise), seed 0 learns, seed 1 labelled",
        &generated(1),
        &subject,
    );
    crate::formats::write_atomic(&docs.join("label.md"), out.as_bytes())
}
