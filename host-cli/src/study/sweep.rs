//! `fbm sweep`: regenerates `docs/accuracy.md` and `docs/streaming.md` from measurements.

use crate::error::Result;
use crate::formats::{read_recording, write_atomic};
use crate::infer::pipeline::Mode;
use crate::study::accuracy::{grid, rig_name, streaming_errors, variants, Prepared};
use crate::study::synth::{self, RigKind, SynthOptions};
use crate::study::truth::{labelled_recordings, read_truth};
use std::fmt::Write as _;
use std::path::Path;

struct Agg {
    ari: Vec<f64>,
    edges: Vec<f64>,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn min(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::INFINITY, f64::min)
}

fn synthetic_table(out: &mut String, frames: usize, seeds: u64) -> Result<()> {
    let vs = variants();
    let rigs = [RigKind::Human, RigKind::Quadruped];
    let cases = grid(
        &rigs,
        &[0.5, 1.0, 2.0],
        &[0.0, 0.1, 0.2],
        1..seeds + 1,
        frames,
    );
    let mut agg: Vec<Vec<Agg>> = vs
        .iter()
        .map(|_| {
            rigs.iter()
                .map(|_| Agg {
                    ari: vec![],
                    edges: vec![],
                })
                .collect()
        })
        .collect();
    for (i, o) in cases.iter().enumerate() {
        eprintln!(
            "[{}/{}] {} noise {} gaps {} seed {}",
            i + 1,
            cases.len(),
            rig_name(o.rig),
            o.noise,
            o.gaps,
            o.seed
        );
        let (rec, truth) = synth::generate(o);
        let prep = Prepared::new(rec, Mode::Exact)?;
        let r = rigs.iter().position(|&x| x == o.rig).unwrap_or(0);
        for (v, var) in vs.iter().enumerate() {
            let (ari, edges) = match prep.score(&var.params, &truth) {
                Ok((s, _)) => (s.ari, s.edge_share()),
                Err(_) => (0.0, 0.0),
            };
            agg[v][r].ari.push(ari);
            agg[v][r].edges.push(edges);
        }
    }
    let _ = writeln!(out, "| method | human ARI mean | human ARI min | human edges min | quadruped ARI mean | quadruped ARI min | quadruped edges min |");
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- |");
    for (v, var) in vs.iter().enumerate() {
        let (h, q) = (&agg[v][0], &agg[v][1]);
        let _ = writeln!(
            out,
            "| {} | {:.3} | {:.3} | {:.1} % | {:.3} | {:.3} | {:.1} % |",
            var.name,
            mean(&h.ari),
            min(&h.ari),
            100.0 * min(&h.edges),
            mean(&q.ari),
            min(&q.ari),
            100.0 * min(&q.edges)
        );
    }
    let _ = writeln!(out, "\n{} cases per rig: noise 0.5, 1, 2 mm × gaps 0, 10, 20 % × seeds 1..={seeds}, {frames} frames at 100 Hz, soft tissue 2 mm.", cases.len() / 2);
    Ok(())
}

fn real_table(out: &mut String, data: &Path) {
    let vs = variants();
    let files = labelled_recordings(data);
    if files.is_empty() {
        let _ = writeln!(out, "No labelled recordings under `{}`.", data.display());
        return;
    }
    let _ = write!(out, "| recording |");
    for v in &vs {
        let _ = write!(out, " {} |", v.name);
    }
    let _ = write!(out, "\n| --- |");
    for _ in &vs {
        let _ = write!(out, " --- |");
    }
    out.push('\n');
    for (rec_path, truth_path) in files {
        let name = rec_path
            .strip_prefix(data)
            .unwrap_or(&rec_path)
            .display()
            .to_string();
        eprintln!("real: {name}");
        let row = (|| -> Result<Vec<String>> {
            let truth = read_truth(&truth_path)?;
            let prep = Prepared::new(read_recording(&rec_path)?, Mode::Exact)?;
            Ok(vs
                .iter()
                .map(|v| match prep.score(&v.params, &truth) {
                    Ok((s, n)) => format!("{:.3} ({n} seg.)", s.ari),
                    Err(e) => format!("error: {e}"),
                })
                .collect())
        })();
        match row {
            Ok(cells) => {
                let _ = writeln!(out, "| {name} | {} |", cells.join(" | "));
            }
            Err(e) => {
                let _ = writeln!(
                    out,
                    "| {name} | not run: {} |",
                    format!("{e:#}").replace('|', "/")
                );
            }
        }
    }
}

fn streaming_table(out: &mut String) -> Result<()> {
    let _ = writeln!(
        out,
        "| rig | frames | R^E median | R^E p95 | R^C median | R^C p95 | ARI exact vs streaming |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- | --- |");
    for rig in [RigKind::Human, RigKind::Quadruped] {
        for frames in [200, 500, 1000, 2000, 5000, 10_000, 20_000] {
            eprintln!("streaming: {} {frames}", rig_name(rig));
            let o = SynthOptions {
                rig,
                frames,
                noise: 1.0,
                gaps: 0.1,
                seed: 1,
                ..SynthOptions::default()
            };
            let e = streaming_errors(&o)?;
            let _ = writeln!(
                out,
                "| {} | {frames} | {:.3} % | {:.3} % | {:.3} % | {:.3} % | {:.4} |",
                rig_name(rig),
                100.0 * e.median_e,
                100.0 * e.p95_e,
                100.0 * e.median_c,
                100.0 * e.p95_c,
                e.ari
            );
        }
    }
    Ok(())
}

/// Writes both documents into `dir`; real recordings come from `data` when it exists.
pub fn sweep(dir: &Path, data: &Path, frames: usize, seeds: u64) -> Result<()> {
    let mut acc = String::from(include_str!("../../../docs/accuracy.head.md"));
    acc.push_str("\n## Synthetic rigs (exact mode)\n\n");
    synthetic_table(&mut acc, frames, seeds)?;
    acc.push_str("\n## Real recordings with label maps (ARI, exact mode)\n\n");
    real_table(&mut acc, data);
    write_atomic(&dir.join("accuracy.md"), acc.as_bytes())?;
    let mut st = String::from(include_str!("../../../docs/streaming.head.md"));
    st.push('\n');
    streaming_table(&mut st)?;
    write_atomic(&dir.join("streaming.md"), st.as_bytes())?;
    Ok(())
}
