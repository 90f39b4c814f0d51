//! `fbm applications`: regenerates `docs/applications.md` (joint centres and smoothing on
//! generated rigs against their truth, and on every labelled recording) and the skeleton
//! picture of one real recording.

use crate::apply::joints;
use crate::apply::smooth::smooth;
use crate::error::Result;
use crate::formats::{read_recording, write_atomic};
use crate::infer::document::to_json;
use crate::infer::pipeline::{self, Mode};
use crate::infer::settings::Settings;
use crate::report::render::skeleton_svg;
use crate::study::joints::score;
use crate::study::synth::{generate, SynthOptions};
use crate::study::truth::labelled_recordings;
use fbm_nostd::filter::Cutoffs;
use fbm_nostd::skeleton::Method;
use std::fmt::Write as _;
use std::path::Path;

/// The recording drawn with its joint centres in `docs/`.
const PICTURED: &str = "kinematics_tennis_serve.c3d";

fn rig(noise: f64, soft: f64, amplitude: Option<f64>) -> SynthOptions {
    SynthOptions {
        noise,
        soft,
        amplitude,
        frames: 3000,
        ..Default::default()
    }
}

fn joints_table(out: &mut String) -> Result<()> {
    let _ = writeln!(
        out,
        "Human rig (15 segments, 14 joints), 3 000 frames at 100 Hz, seed 1. Error: per joint the \
         median over frames of |centre − true centre|, then the mean (and the worst) over joints.\n"
    );
    let _ = writeln!(out, "| noise (mm) | soft tissue (mm) | joint amplitude | range of motion measured | sphere: found, error (worst) | SCoRE: found, error (worst) | BVH gap (SCoRE) |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- |");
    let cases = [
        (0.0, 0.0, None),
        (0.5, 2.0, None),
        (1.0, 0.0, None),
        (1.0, 2.0, None),
        (2.0, 2.0, None),
        (3.0, 2.0, None),
        (1.0, 2.0, Some(5.0)),
        (1.0, 2.0, Some(15.0)),
        (1.0, 2.0, Some(25.0)),
        (1.0, 2.0, Some(45.0)),
    ];
    for (noise, soft, amp) in cases {
        eprintln!("joints: noise {noise} soft {soft} amplitude {amp:?}");
        let o = rig(noise, soft, amp);
        let s = score(&o, Method::Sphere)?;
        let c = score(&o, Method::Score)?;
        let amp = amp.map_or("the rig's".into(), |a| format!("±{a}°"));
        let _ = writeln!(
            out,
            "| {noise} | {soft} | {amp} | {:.0}° | {}/{}, {:.2} mm ({:.2}) | {}/{}, {:.2} mm ({:.2}) | {:.2} mm |",
            c.motion, s.found, s.joints, s.error, s.worst, c.found, c.joints, c.error, c.worst, c.fk
        );
    }
    Ok(())
}

fn real_joints(out: &mut String, docs: &Path, data: &Path) {
    let files = labelled_recordings(data);
    if files.is_empty() {
        let _ = writeln!(out, "No labelled recordings under `{}`.", data.display());
        return;
    }
    let _ = writeln!(
        out,
        "SCoRE (sphere fit where the child has no frame), default inference.\n"
    );
    let _ = writeln!(
        out,
        "| recording | joint | child markers | parent | method | residual | motion | frames | doubtful |"
    );
    let _ = writeln!(
        out,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for (name, path, _) in motion_trials(files) {
        eprintln!("joints: {name}");
        let row = (|| -> Result<()> {
            let rec = read_recording(&path)?;
            let p = Settings::default().params(&rec)?;
            let model = pipeline::infer(&rec, &p, Mode::Exact)?.model;
            let sk = joints::fit(&model, &rec, Method::Score)?;
            for (g, seg) in model.segments.iter().enumerate() {
                let Some(parent) = seg.parent else { continue };
                let labels: Vec<&str> = model
                    .members(g as u16)
                    .map(|i| crate::recording::short_label(&rec.labels[i as usize]))
                    .collect();
                let cells = match sk.joint(g as u16) {
                    Some(Ok(j)) => format!(
                        "{}{} | {:.1} mm | {:.0}° | {} | {}",
                        joints::method_name(j.method),
                        if j.hinge { " (hinge)" } else { "" },
                        j.residual,
                        j.motion,
                        j.frames,
                        joints::doubt(&model, &sk, g as u16).unwrap_or_default()
                    ),
                    Some(Err(u)) => format!("none: {} | | | |", joints::reason_text(&u)),
                    None => continue,
                };
                let _ = writeln!(
                    out,
                    "| {name} | J{g} | {} | {parent} | {cells} |",
                    labels.join(" ")
                );
            }
            if name == PICTURED {
                let doc = to_json(&model, &rec, &name, &p, Mode::Exact);
                write_atomic(
                    &docs.join("joints-tennis.svg"),
                    skeleton_svg(&doc, &rec).as_bytes(),
                )?;
            }
            Ok(())
        })();
        if let Err(e) = row {
            let _ = writeln!(
                out,
                "| {name} | not run: {} | | | | | | |",
                format!("{e:#}").replace('|', "/")
            );
        }
    }
}

/// Every labelled recording that carries Plug-in Gait's bone points: FBM's joint centres
/// against them ([`crate::study::bones`]).
fn bones_table(out: &mut String, data: &Path) {
    let _ = writeln!(out, "Plug-in Gait files carry the model's own bone points: the femur's origin (FEO) is the knee centre, the tibia's (TIO) the ankle centre, the humerus's (HUO) the elbow centre, the radius's (RAO) the wrist centre, the femur's proximal point (FEP) the hip centre. Each FBM joint between the segments that hold most of the two true segments is compared with that point in every frame (default inference, SCoRE); the median distance, in mm.\n");
    let _ = writeln!(
        out,
        "| recording | joint | point | median distance | doubtful |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    for (name, path, truth) in motion_trials(labelled_recordings(data)) {
        let rows = crate::study::truth::read_truth(&truth)
            .and_then(|t| crate::study::bones::bone_points(&path, &t));
        match rows {
            Ok(rows) => {
                for r in rows {
                    let d = match &r.median {
                        Ok(d) => format!("{d:.1} mm"),
                        Err(why) => why.replace('|', "/"),
                    };
                    let doubt = if r.doubtful { "yes" } else { "" };
                    let _ = writeln!(
                        out,
                        "| {name} | {} | {} | {d} | {doubt} |",
                        r.joint, r.point
                    );
                }
            }
            Err(e) => {
                let _ = writeln!(
                    out,
                    "| {name} | not run: {} | | | |",
                    format!("{e:#}").replace('|', "/")
                );
            }
        }
    }
}

/// Every labelled motion recording's BVH ([`crate::study::joints::bvh_on`]): its forward
/// kinematics against the joint trajectories, its root, and its left and right lengths.
fn bvh_table(out: &mut String, docs: &Path, data: &Path) {
    let _ = writeln!(out, "`fbm skeleton --bvh` of the default model (SCoRE). Forward kinematics: the median over frames and joints of the distance from the BVH's joints (parsed back from its text) to the joint TRC. Lengths: joint to joint (the median over the frames, the BVH's bones), per true segment (the one holding most of the FBM segment's markers), left / right.\n");
    let _ = writeln!(
        out,
        "| recording | root | forward kinematics | left / right lengths |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- |");
    let (mut fks, mut pairs, mut within) = (Vec::new(), 0, 0);
    for (name, path, truth) in labelled_motion_trials(docs, data) {
        let row = crate::study::truth::read_truth(&truth)
            .and_then(|t| crate::study::joints::bvh_on(&path, &t));
        match row {
            Ok(r) => {
                let lr: Vec<String> = r
                    .pairs
                    .iter()
                    .map(|(n, l, rt)| {
                        pairs += 1;
                        let d = (l - rt).abs() / l.max(*rt);
                        within += usize::from(d <= 0.05);
                        format!("{n} {l:.0} / {rt:.0} ({:.0} %)", 100.0 * d)
                    })
                    .collect();
                fks.push(r.fk);
                let kept = if r.root_kept {
                    ""
                } else {
                    " (not the model's)"
                };
                let _ = writeln!(
                    out,
                    "| {name} | {}{kept} | {:.1} mm | {} |",
                    r.root,
                    r.fk,
                    lr.join(", ")
                );
            }
            Err(e) => {
                let _ = writeln!(
                    out,
                    "| {name} | not run: {} | | |",
                    format!("{e:#}").replace('|', "/")
                );
            }
        }
    }
    fks.sort_by(f64::total_cmp);
    let within5 = fks.iter().filter(|&&f| f <= 5.0).count();
    let _ = writeln!(
        out,
        "\nForward kinematics within 5 mm on {within5} of {} recordings (median {:.1} mm, worst {:.1} mm); left and right lengths within 5 % on {within} of {pairs} pairs.",
        fks.len(),
        fks.get(fks.len() / 2).copied().unwrap_or(f64::NAN),
        fks.last().copied().unwrap_or(f64::NAN),
    );
}

/// The labelled motion recordings of `data` and those `docs/truth` labels (static trials
/// left out), each with its file name and label map.
pub(crate) fn labelled_motion_trials(
    docs: &Path,
    data: &Path,
) -> Vec<(String, std::path::PathBuf, std::path::PathBuf)> {
    let mut files = labelled_recordings(data);
    files.extend(crate::study::truth::kept_label_maps(
        &docs.join("truth"),
        data,
    ));
    motion_trials(files)
}

/// The labelled recordings but the static trials, each with its file name.
pub(crate) fn motion_trials(
    files: Vec<(std::path::PathBuf, std::path::PathBuf)>,
) -> Vec<(String, std::path::PathBuf, std::path::PathBuf)> {
    files
        .into_iter()
        .filter_map(|(path, truth)| {
            let name = path.file_name()?.to_str()?.to_string();
            (!name.contains("Static")).then_some((name, path, truth))
        })
        .collect()
}

fn rms(a: &[Option<[f32; 3]>], b: &[Option<[f32; 3]>]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (x, y) in a.iter().zip(b) {
        if let (Some(x), Some(y)) = (x, y) {
            s += (0..3).map(|i| ((x[i] - y[i]) as f64).powi(2)).sum::<f64>();
            n += 3;
        }
    }
    (s / n.max(1) as f64).sqrt()
}

fn smoothing_table(out: &mut String) -> Result<()> {
    let _ = writeln!(
        out,
        "Human rig, 2 000 frames at 100 Hz, 10 % gaps, soft tissue 2 mm, seed 5: RMS distance to \
         the same motion without noise (present samples; gaps are never touched).\n"
    );
    let _ = writeln!(out, "| noise (mm) | raw | zero-phase | causal | cut-offs |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- |");
    for noise in [0.5, 1.0, 2.0, 3.0] {
        let o = SynthOptions {
            noise,
            gaps: 0.1,
            frames: 2000,
            seed: 5,
            ..Default::default()
        };
        let (rec, _) = generate(&o);
        let (clean, _) = generate(&SynthOptions { noise: 0.0, ..o });
        let p = Settings::default().params(&rec)?;
        let model = pipeline::infer(&rec, &p, Mode::Exact)?.model;
        let raw = rms(&rec.samples, &clean.samples);
        let mut cells = Vec::new();
        let mut range = (f32::MAX, f32::MIN);
        for causal in [false, true] {
            let mut r = rec.clone();
            let report = smooth(&model, &mut r, Cutoffs::DEFAULT, causal)?;
            for c in report.markers.iter().filter_map(|m| m.cutoff) {
                range = (range.0.min(c), range.1.max(c));
            }
            let e = rms(&r.samples, &clean.samples);
            cells.push(format!("{e:.2} mm ({:+.0} %)", 100.0 * (e - raw) / raw));
        }
        let _ = writeln!(
            out,
            "| {noise} | {raw:.2} mm | {} | {} | {:.1}–{:.1} Hz |",
            cells[0], cells[1], range.0, range.1
        );
    }
    Ok(())
}

/// Writes `docs/applications.md` (and the picture) into `docs`.
pub fn applications(docs: &Path, data: &Path) -> Result<()> {
    let mut out = String::from(include_str!("../../../docs/applications.head.md"));
    out.push_str("\n## Joint centres on generated rigs\n\n");
    joints_table(&mut out)?;
    out.push_str("\n## Joint centres on the labelled recordings\n\n");
    real_joints(&mut out, docs, data);
    if docs.join("joints-tennis.svg").exists() {
        out.push_str(
            "\n![the tennis serve's skeleton with its joint centres over the steady pose](joints-tennis.svg)\n",
        );
    }
    out.push_str("\n## Joint centres against Plug-in Gait's bone points\n\n");
    bones_table(&mut out, data);
    out.push_str("\n## The BVH on the labelled recordings\n\n");
    bvh_table(&mut out, docs, data);
    out.push_str("\n## Smoothing on generated rigs\n\n");
    smoothing_table(&mut out)?;
    write_atomic(&docs.join("applications.md"), out.as_bytes())?;
    Ok(())
}
