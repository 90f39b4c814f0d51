//! What the `fbm` commands do, beyond dispatch.

use super::args::*;
use anyhow::{bail, Context, Result};
use clap::Parser;
use fbm_host::eval;
use fbm_host::io::{read_recording, write_atomic};
use fbm_host::model_json::{to_json, tree_text, ModelJson};
use fbm_host::picture;
use fbm_host::pipeline::{self, Mode};
use fbm_host::recording::Recording;
use fbm_host::stream;
use fbm_host::synth::{self, RigKind, SynthOptions, Truth};
use fbm_host::trc;
use fbm_nostd::params::{Params, SignedAxis};
use fbm_nostd::ranges::PairRanges;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// A progress bar on stderr: drawn only on a terminal and without `--quiet`.
pub(crate) fn progress(quiet: bool, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    let style = ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3} % ({eta} left)")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(what.to_string());
    bar
}

/// A model document and the ranges it was built on.
pub(crate) struct Inferred {
    pub(crate) model: ModelJson,
    pub(crate) ranges: Vec<PairRanges>,
}

/// The fbm-model/1 document of `model`, inferred from `file` in `mode`.
fn document(
    file: &Path,
    model: &pipeline::HostModel,
    rec: &Recording,
    p: &Params,
    mode: Mode,
) -> ModelJson {
    let name = file
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("recording");
    let mode = match mode {
        Mode::Exact => "exact",
        Mode::Streaming => "streaming",
    };
    to_json(model, rec, name, p, mode)
}

/// Replays the recording through the engine and returns the model document.
pub(crate) fn run_replay(file: &Path, rec: &Recording, opts: &ParamArgs) -> Result<Inferred> {
    let p = opts.params(rec)?;
    let out = pipeline::replay(rec, &p)
        .with_context(|| format!("{}: inference failed", file.display()))?;
    Ok(Inferred {
        model: document(file, &out.model, rec, &p, Mode::Streaming),
        ranges: out.ranges,
    })
}

/// Runs inference and returns the model document.
pub(crate) fn run_infer(
    file: &Path,
    rec: &Recording,
    opts: &ParamArgs,
    quiet: bool,
) -> Result<Inferred> {
    let p = opts.params(rec)?;
    let mode = opts.mode();
    let bar = progress(quiet, "ranges");
    let out = pipeline::infer_with(rec, &p, mode, &bar)
        .with_context(|| format!("{}: inference failed", file.display()))?;
    Ok(Inferred {
        model: document(file, &out.model, rec, &p, mode),
        ranges: out.ranges,
    })
}

/// Writes a picture of the model: `.svg` the skeleton, `.html` the report with every picture.
pub(crate) fn write_picture(path: &Path, got: &Inferred, rec: &Recording) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let text = match ext.to_ascii_lowercase().as_str() {
        "svg" => picture::skeleton_svg(&got.model, rec),
        "html" | "htm" => picture::report_html(&got.model, rec, &got.ranges),
        _ => bail!(
            "{}: unknown picture format `.{ext}`; use .svg (the skeleton) or .html (the report)",
            path.display()
        ),
    };
    write_atomic(path, text.as_bytes())
}

pub(crate) fn json_bytes<T: serde::Serialize>(v: &T) -> Result<Vec<u8>> {
    let mut b = serde_json::to_vec_pretty(v)?;
    b.push(b'\n');
    Ok(b)
}

pub(crate) fn synth_options(a: &SynthArgs) -> Result<SynthOptions> {
    if a.rate <= 0.0 || a.frames == 0 {
        bail!("--rate must be > 0 and --frames > 0");
    }
    Ok(SynthOptions {
        rig: a.rig,
        frames: a.frames,
        rate: a.rate,
        noise: a.noise,
        gaps: a.gaps,
        soft: a.soft,
        seed: a.seed,
        up: parse_axis(&a.up)?,
    })
}

pub(crate) fn write_synth(
    o: &SynthOptions,
    trc_path: &Path,
    truth_path: Option<&Path>,
) -> Result<(Recording, Truth)> {
    let (rec, truth) = synth::generate(o);
    let name = trc_path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("synth.trc");
    let ext = trc_path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("trc")
        .to_ascii_lowercase();
    let bytes = match ext.as_str() {
        "c3d" => fbm_host::c3d_write::render(&rec, fbm_host::c3d_write::Encoding::DEFAULT),
        "csv" => fbm_host::csvfile::render(&rec).into_bytes(),
        "trc" => trc::render(&rec, name).into_bytes(),
        _ => bail!(
            "{}: unknown output format `.{ext}`; use .trc, .c3d or .csv",
            trc_path.display()
        ),
    };
    write_atomic(trc_path, &bytes)?;
    if let Some(t) = truth_path {
        // Compact: joint trajectories are thousands of numbers.
        write_atomic(t, &serde_json::to_vec(&truth)?)?;
    }
    Ok((rec, truth))
}

/// Writes to stdout; a closed pipe (`fbm … | head`) ends the output quietly.
pub(crate) fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

pub(crate) fn score_text(s: &eval::Score) -> String {
    let mut out = format!(
        "ARI {:.4}, tree edges {}/{} ({:.1} %), {} markers scored\n",
        s.ari,
        s.edges_found,
        s.edges_total,
        100.0 * s.edge_share(),
        s.scored
    );
    for (name, n, seg, share) in &s.per_segment {
        let seg = seg.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
        out += &format!(
            "  {name:<18} {n:>3} markers  -> segment {seg:>3} ({:.0} %)\n",
            100.0 * share
        );
    }
    out
}

pub(crate) fn demo(out: &Path) -> Result<()> {
    let opts = Defaults::parse_from(["fbm"]).opts;
    for (rig, name) in [(RigKind::Human, "human"), (RigKind::Quadruped, "quadruped")] {
        let o = SynthOptions {
            rig,
            frames: 6000,
            noise: 1.0,
            gaps: 0.05,
            soft: 2.0,
            seed: 7,
            up: SignedAxis::Y,
            ..SynthOptions::default()
        };
        let trc_path = out.join(format!("{name}.trc"));
        let truth_path = out.join(format!("{name}.truth.json"));
        let (rec, truth) = write_synth(&o, &trc_path, Some(&truth_path))?;
        let got = run_infer(&trc_path, &rec, &opts, true)?;
        let model_path = out.join(format!("{name}.model.json"));
        write_atomic(&model_path, &json_bytes(&got.model)?)?;
        let svg = out.join(format!("{name}.skeleton.svg"));
        let html = out.join(format!("{name}.report.html"));
        write_picture(&svg, &got, &rec)?;
        write_picture(&html, &got, &rec)?;
        emit(&tree_text(&got.model));
        emit(&score_text(&eval::score(&got.model, &truth)));
        emit(&format!(
            "  wrote {}, {}, {}, {} and {}\n\n",
            trc_path.display(),
            truth_path.display(),
            model_path.display(),
            svg.display(),
            html.display()
        ));
    }
    Ok(())
}

/// Fastest of `repeat` timed runs of `f`, in seconds.
pub(crate) fn fastest(repeat: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t = std::time::Instant::now();
        f()?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// Fastest time of each exact stage: the marker pass, the ranges, everything after them.
fn exact_stages(rec: &Recording, p: &Params, repeat: usize) -> Result<[f64; 3]> {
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
    let mut scratch = vec![0.0f32; ranges.len()];
    let t_rest = fastest(repeat, || {
        fbm_nostd::infer::infer_from_ranges_with(
            &summary,
            p,
            &ranges,
            &mut scratch,
            &pipeline::Threads,
        )?;
        Ok(())
    })?;
    Ok([t_pass, t_ranges, t_rest])
}

pub(crate) fn bench(file: &Path, repeat: usize, reference: &Path) -> Result<String> {
    let rec = read_recording(file)?;
    let p = Params {
        convention_up: rec.convention_up,
        ..Params::default()
    };
    let exact = fastest(repeat, || {
        pipeline::infer(&rec, &p, Mode::Exact).map(|_| ())
    })?;
    let streaming = fastest(repeat, || {
        pipeline::infer(&rec, &p, Mode::Streaming).map(|_| ())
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
    out += &format!(
        "  exact stages:  marker pass {:.1} ms, ranges {:.1} ms, classes and tree {:.1} ms\n",
        stages[0] * 1e3,
        stages[1] * 1e3,
        stages[2] * 1e3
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

/// `fbm stream`: the recording through a device (QEMU or a serial port), the model back.
pub(crate) fn stream(a: &StreamArgs, rec: &Recording, quiet: bool) -> Result<()> {
    let p = a.opts.params(rec)?;
    let wait = std::time::Duration::from_secs_f32(a.timeout.max(0.1));
    let bar = progress(quiet, "device");
    let fail = |e: anyhow::Error| {
        e.context(format!(
            "{}: streaming to the device failed",
            a.file.display()
        ))
    };
    let session = if a.qemu {
        let elf = match &a.firmware {
            Some(f) => f.clone(),
            None => fbm_host::qemu::build_firmware()?,
        };
        let (q, sock) = fbm_host::qemu::Qemu::start(&elf, a.icount)?;
        let mut link = stream::IoLink(sock);
        let s = stream::run(&mut link, rec, &p, wait, &bar).map_err(fail)?;
        drop(link);
        let _ = q.finish(std::time::Duration::from_secs(5));
        s
    } else {
        let port = a.port.as_deref().context("give --port or --qemu")?;
        let dev = serialport::new(port, a.baud)
            .timeout(std::time::Duration::from_millis(50))
            .open()
            .with_context(|| format!("{port}: cannot open the serial port"))?;
        stream::run(&mut stream::IoLink(dev), rec, &p, wait, &bar).map_err(fail)?
    };
    let model = document(&a.file, &session.model, rec, &p, Mode::Streaming);
    if let Some(o) = &a.output {
        write_atomic(o, &json_bytes(&model)?)?;
    }
    emit(&tree_text(&model));
    emit(&device_text(&session, a.icount));
    Ok(())
}

/// The device's statistics as text.
fn device_text(s: &stream::Session, icount: bool) -> String {
    let st = &s.stats;
    let mut out = format!(
        "device: {} frames, {} pairs, {} markers at most, static pair storage {} B (this image)\n  link: {} packets resent by the host, {} damaged from the device; the device saw {} corrupt, {} duplicate, sent {} nacks\n",
        st.frames, st.pairs, s.hello.max_markers, st.static_bytes, s.resent, s.damaged, st.corrupt, st.duplicates, st.nacks
    );
    if st.tick_hz > 0 && st.frames > 0 {
        let secs = st.push_ticks as f64 / st.tick_hz as f64;
        let _ = std::fmt::Write::write_fmt(
            &mut out,
            format_args!(
                "  guest time: push_frame {secs:.3} s ({:.0} frames/s), finish {:.3} s\n",
                st.frames as f64 / secs.max(1e-12),
                st.finish_ticks as f64 / st.tick_hz as f64
            ),
        );
        if icount {
            // -icount shift=0: one instruction per nanosecond of guest time.
            let instructions = secs * 1e9;
            let _ = std::fmt::Write::write_fmt(
                &mut out,
                format_args!(
                    "  instructions: {:.0} per pair-frame (push_frame), {:.2} M for finish\n",
                    instructions / (st.frames as f64 * st.pairs.max(1) as f64),
                    st.finish_ticks as f64 / st.tick_hz as f64 * 1e3
                ),
            );
        } else {
            out += "  (guest time follows the host's clock; --icount counts instructions)\n";
        }
    }
    out
}
