//! `fbm bench`: exact and streaming inference timed against the numpy + scikit-learn
//! reference implementation run in the same process tree (figures, not a test).

use anyhow::{Context, Result};
use clap::Args;
use fbm::formats::read_recording;
use fbm::infer::pipeline::{self, Mode};
use fbm::infer::settings::Settings;
use fbm::recording::Recording;
use fbm_nostd::params::Params;
use std::path::{Path, PathBuf};

/// The arguments of `bench`.
#[derive(Args, Debug)]
pub(crate) struct BenchArgs {
    /// Recording (the reference reads TRC only).
    file: PathBuf,
    /// Timed runs of each; the fastest counts.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeat: u32,
    /// The reference script.
    #[arg(long, default_value = "docs/bench/reference.py")]
    reference: PathBuf,
}

impl BenchArgs {
    /// `fbm bench`.
    pub(crate) fn run(&self) -> Result<()> {
        let text = bench(&self.file, self.repeat as usize, &self.reference)?;
        super::output::emit(&text);
        Ok(())
    }
}

/// Fastest of `repeat` timed runs of `f`, in seconds.
fn fastest(repeat: usize, f: impl FnMut() -> Result<()>) -> Result<f64> {
    Ok(fastest_of(repeat, f)?.0)
}

/// Fastest of `repeat` (at least one) timed runs of `f`, in seconds, and the last run's
/// result.
pub(super) fn fastest_of<T>(repeat: usize, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let mut best = (f64::INFINITY, None);
    for _ in 0..repeat {
        let t = std::time::Instant::now();
        let out = f()?;
        best = (best.0.min(t.elapsed().as_secs_f64()), Some(out));
    }
    Ok((best.0, best.1.context("no timed run")?))
}

/// Fastest time of each exact stage: the marker pass, the ranges, the core's stages after
/// them, the tree by function.
fn exact_stages(rec: &Recording, p: &Params, repeat: usize) -> Result<[f64; 4]> {
    let mut pass = None;
    let t_pass = fastest(repeat, || {
        pass = Some(pipeline::marker_pass(rec, p)?);
        Ok(())
    })?;
    let (summary, samples) = pass.context("no marker pass ran")?;
    let m = rec.markers();
    let mut ranges = Vec::new();
    let t_ranges = fastest(repeat, || {
        ranges = pipeline::exact_ranges(&samples, m, p);
        Ok(())
    })?;
    let mut scratch = vec![0.0f32; fbm_nostd::scratch_len(m)];
    let mut model = None;
    let t_rest = fastest(repeat, || {
        model = Some(fbm_nostd::infer::infer_from_ranges_with(
            &summary,
            p,
            &ranges,
            &mut scratch,
            &pipeline::Threads,
        )?);
        Ok(())
    })?;
    let model = model.context("no inference ran")?;
    let t_tree = fastest(repeat, || {
        let mut m = Box::new(model.clone());
        Ok(fbm::infer::linkage::retree(&mut m, &ranges, p, rec)?)
    })?;
    Ok([t_pass, t_ranges, t_rest, t_tree])
}

/// Pair-frames per second of the streaming range stage with the previous estimator (the
/// baseline) and with today's, on the same marker samples, and of the whole `fbm replay`.
fn ranges_speed(rec: &Recording, p: &Params, repeat: usize) -> Result<String> {
    let (_, samples) = pipeline::marker_pass(rec, p)?;
    let m = rec.markers();
    let pair_frames = (fbm_nostd::pairs(m) * rec.frames()) as f64;
    let rate = |secs: f64| pair_frames / secs / 1e6;
    let base = fastest(repeat, || {
        std::hint::black_box(pipeline::baseline_ranges(&samples, m, p));
        Ok(())
    })?;
    let new = fastest(repeat, || {
        std::hint::black_box(pipeline::streaming_ranges(&samples, m, p));
        Ok(())
    })?;
    let replay = fastest(repeat, || Ok(pipeline::replay(rec, p).map(|_| ())?))?;
    Ok(format!(
        "  streaming ranges, previous estimator (baseline): {:.1} M pair-frames/s\n  streaming ranges, this estimator:                 {:.1} M pair-frames/s ({:.1}x the baseline)\n  fbm replay (marker pass, ranges by blocks over the threads, later stages): {:.3} s, {:.1} M pair-frames/s\n",
        rate(base),
        rate(new),
        base / new,
        replay,
        rate(replay)
    ))
}

fn bench(file: &Path, repeat: usize, reference: &Path) -> Result<String> {
    let rec = read_recording(file)?;
    let p = Settings::default().params(&rec)?;
    let exact = fastest(repeat, || {
        Ok(pipeline::infer(&rec, &p, Mode::Exact).map(|_| ())?)
    })?;
    let streaming = fastest(repeat, || {
        Ok(pipeline::infer(&rec, &p, Mode::Streaming).map(|_| ())?)
    })?;
    let pair_frames = (fbm_nostd::pairs(rec.markers()) * rec.frames()) as f64;
    let stages = exact_stages(&rec, &p, repeat)?;
    let mut out = format!(
        "{}: {} markers, {} frames ({} pair-frames), {} threads\n  fbm exact:     {:.3} s\n  fbm streaming: {:.3} s ({:.1} M pair-frames/s)\n",
        file.display(),
        rec.markers(),
        rec.frames(),
        pair_frames,
        rayon::current_num_threads(),
        exact,
        streaming,
        pair_frames / streaming / 1e6
    );
    out += &ranges_speed(&rec, &p, repeat)?;
    out += &format!(
        "  exact stages:  marker pass {:.1} ms, ranges {:.1} ms, classes and tree {:.1} ms, tree by function {:.1} ms\n",
        stages[0] * 1e3,
        stages[1] * 1e3,
        stages[2] * 1e3,
        stages[3] * 1e3
    );
    let py = std::process::Command::new("python3")
        .arg(reference)
        .arg(file)
        .arg(repeat.to_string())
        .output();
    match py {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let secs = text
                .split(" in ")
                .nth(1)
                .and_then(|t| t.split(' ').next())
                .and_then(|t| t.parse::<f64>().ok());
            match secs {
                Some(s) => {
                    out += &format!(
                        "  numpy + scikit-learn reference: {s:.3} s  ->  exact fbm {:.1}x faster\n",
                        s / exact
                    )
                }
                None => out += &format!("  reference printed no timing: {text}"),
            }
        }
        Ok(o) => {
            out += &format!(
                "  reference failed: {}\n",
                String::from_utf8_lossy(&o.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )
        }
        Err(e) => out += &format!("  reference not run (python3: {e})\n"),
    }
    Ok(out)
}
