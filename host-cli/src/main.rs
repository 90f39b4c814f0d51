//! `fbm`: infer a subject's kinematic structure from motion-capture marker trajectories.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use fbm_host::eval;
use fbm_host::io::{read_recording, write_atomic};
use fbm_host::model_json::{to_json, tree_text, ModelJson};
use fbm_host::pipeline::{self, Mode};
use fbm_host::recording::{parse_frames, Recording, Selection};
use fbm_host::synth::{self, RigKind, SynthOptions, Truth};
use fbm_host::{budget, trc};
use fbm_nostd::params::{CoherenceRule, Crossing, Domain, Params, SignedAxis, Up};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fbm",
    version,
    about = "Functional Body Mesh: which markers ride on the same body part and how the parts connect, from raw marker trajectories"
)]
struct Cli {
    /// No progress bars (they are also off when stderr is not a terminal).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Infer the model of a recording.
    ///
    /// Example: fbm infer walk.trc -o walk.model.json
    Infer(InferArgs),
    /// Describe a recording: frames, rate, units, markers and their visibility, excluded channels.
    ///
    /// Example: fbm info walk.c3d --format json
    Info {
        /// Recording.
        file: PathBuf,
        #[command(flatten)]
        select: SelectArgs,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
    },
    /// Feed a recording to the streaming core frame by frame, as a device would; the model
    /// written is the reference a device's result must equal byte for byte.
    ///
    /// Example: fbm replay walk.trc -o walk.replay.json
    Replay(InferArgs),
    /// Infer and compare with an expected model; exits non-zero and lists the differences.
    ///
    /// Example: fbm check fixtures/human.trc --expected fixtures/human.exact.json
    Check {
        #[command(flatten)]
        args: InferArgs,
        /// Expected fbm-model/1 JSON.
        #[arg(long)]
        expected: PathBuf,
        /// Compare against the frame-by-frame replay (as `fbm replay`).
        #[arg(long)]
        replay: bool,
    },
    /// Infer every recording in a folder (all cores) and write one summary row per file.
    ///
    /// Example: fbm batch ../shared/data -o summary.csv
    Batch {
        /// Folder (searched recursively for .c3d, .trc, .csv, .tsv).
        dir: PathBuf,
        /// Summary CSV.
        #[arg(short, long)]
        output: PathBuf,
        #[command(flatten)]
        opts: ParamArgs,
    },
    /// Time exact and streaming inference on a recording against the numpy + scikit-learn
    /// reference implementation (docs/bench/reference.py) run in the same process tree.
    ///
    /// Example: fbm bench walk.trc --repeat 3
    Bench {
        /// Recording (the reference reads TRC only).
        file: PathBuf,
        /// Timed runs of each; the fastest counts.
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// The reference script.
        #[arg(long, default_value = "docs/bench/reference.py")]
        reference: PathBuf,
    },
    /// Print the core's memory budget for a marker count as JSON.
    ///
    /// Example: fbm budget --markers 53
    Budget {
        /// Number of markers.
        #[arg(long)]
        markers: usize,
    },
    /// Generate a synthetic articulated-rig recording with its ground truth.
    ///
    /// Example: fbm synth --rig human --frames 5000 --seed 3 -o rec.trc --truth truth.json
    Synth(SynthArgs),
    /// Score inference on a recording against ground truth (ARI, tree edges).
    ///
    /// Example: fbm eval rec.trc --truth truth.json
    Eval {
        /// Recording.
        file: PathBuf,
        #[command(flatten)]
        select: SelectArgs,
        /// Truth JSON (`segments`, `parents`, `ignore`).
        #[arg(long)]
        truth: PathBuf,
        #[command(flatten)]
        opts: ParamArgs,
    },
    /// Regenerate the measured tables in docs/ (accuracy of each method, streaming errors).
    ///
    /// Example: fbm sweep --docs docs --data ../shared/data
    Sweep {
        /// Folder of the documents.
        #[arg(long, default_value = "docs")]
        docs: PathBuf,
        /// Folder of real recordings with `<file>.truth.json` label maps.
        #[arg(long, default_value = "../shared/data")]
        data: PathBuf,
        /// Frames per generated case.
        #[arg(long, default_value_t = 5000)]
        frames: usize,
        /// Seeds per noise × gap cell.
        #[arg(long, default_value_t = 3)]
        seeds: u64,
    },
    /// Print a shell completion script.
    ///
    /// Example: fbm completions bash > /etc/bash_completion.d/fbm
    Completions {
        /// Shell.
        shell: clap_complete::Shell,
    },
    /// Generate human and quadruped demo recordings, infer them and write everything to ./fbm-demo/.
    ///
    /// Example: fbm demo
    Demo {
        /// Output folder.
        #[arg(long, default_value = "fbm-demo")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum DomainArg {
    Linear,
    Log,
}

#[derive(Clone, Copy, ValueEnum)]
enum CrossingArg {
    Weighted,
    Balanced,
}

#[derive(Clone, Copy, ValueEnum)]
enum CoherenceArg {
    Eq9,
    Calibrated,
}

#[derive(Args, Clone)]
struct ParamArgs {
    /// Use the core's streaming estimators instead of exact percentiles.
    #[arg(long)]
    streaming: bool,
    /// Threshold tuning of R^E (paper eq. 9; 1 = pure GMM).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    s_r: f32,
    /// Threshold tuning of R^C.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    s_g: f32,
    /// Parent candidates proposed per marker.
    #[arg(long, default_value_t = 2)]
    candidates: u8,
    /// Domain of the GMM fit.
    #[arg(long, value_enum, default_value = "log")]
    gmm_domain: DomainArg,
    /// o(g1, g2) of eq. 9: crossing of the weighted components (paper) or of equal-weight ones.
    #[arg(long, value_enum, default_value = "balanced")]
    crossing: CrossingArg,
    /// Do not move the boundary into a clear empty gap above the first class.
    #[arg(long)]
    no_natural_break: bool,
    /// T_C by eq. 9 alone (paper) or raised to cover the R^C of pairs R^E calls same-segment.
    #[arg(long, value_enum, default_value = "calibrated")]
    coherence_rule: CoherenceArg,
    /// The paper's method as written: linear GMM, weighted crossing, no gap, T_C by eq. 9.
    #[arg(long)]
    paper: bool,
    /// Fixed T_R in mm instead of the mixture rule (an operator's choice).
    #[arg(long)]
    t_r: Option<f32>,
    /// Fixed T_C in mm instead of the mixture rule.
    #[arg(long)]
    t_c: Option<f32>,
    /// Up axis: auto (the file's convention unless the data clearly say otherwise), x, y, z, -x, -y, -z.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    up: String,
    /// Label of the marker at the top of the body.
    #[arg(long)]
    root_marker: Option<String>,
    /// Share of frames (0–1) a marker must be present in.
    #[arg(long, default_value_t = 0.5)]
    min_visibility: f32,
}

#[derive(Args, Clone, Default)]
struct SelectArgs {
    /// Use only markers whose labels match these glob patterns (comma-separated), e.g. "L*,RASI".
    #[arg(long, value_delimiter = ',')]
    markers: Vec<String>,
    /// Leave out markers whose labels match these glob patterns (comma-separated).
    #[arg(long, value_delimiter = ',')]
    exclude: Vec<String>,
    /// Use frames A..B only (1-based, inclusive; either side may be left out).
    #[arg(long)]
    frames: Option<String>,
}

impl SelectArgs {
    /// Reads `file` and applies the selection.
    fn load(&self, file: &Path) -> Result<Recording> {
        let rec = read_recording(file)?;
        let sel = Selection {
            markers: self.markers.clone(),
            exclude: self.exclude.clone(),
            frames: self.frames.as_deref().map(parse_frames).transpose()?,
        };
        rec.select(&sel)
            .with_context(|| format!("{}", file.display()))
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

#[derive(Args)]
struct InferArgs {
    /// Recording (.c3d, .trc, .csv/.tsv).
    file: PathBuf,
    #[command(flatten)]
    select: SelectArgs,
    /// Write the fbm-model/1 JSON here.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    opts: ParamArgs,
}

#[derive(Args)]
struct SynthArgs {
    /// Rig.
    #[arg(long, value_enum, default_value = "human")]
    rig: RigKind,
    /// Frames.
    #[arg(long, default_value_t = 5000)]
    frames: usize,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 100.0)]
    rate: f64,
    /// Noise (mm, standard deviation per coordinate).
    #[arg(long, default_value_t = 1.0)]
    noise: f64,
    /// Share of samples missing, 0–0.95.
    #[arg(long, default_value_t = 0.0)]
    gaps: f64,
    /// Soft-tissue wobble amplitude, mm.
    #[arg(long, default_value_t = 2.0)]
    soft: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Up axis of the written coordinates: z or y.
    #[arg(long, default_value = "y")]
    up: String,
    /// Output recording (.trc, .c3d or .csv, by extension).
    #[arg(short, long)]
    output: PathBuf,
    /// Output truth JSON.
    #[arg(long)]
    truth: Option<PathBuf>,
}

fn parse_axis(s: &str) -> Result<SignedAxis> {
    let (neg, a) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let axis = match a.to_ascii_lowercase().as_str() {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => bail!("--up `{s}`: expected auto, x, y, z, -x, -y or -z"),
    };
    Ok(SignedAxis {
        axis,
        negative: neg,
    })
}

impl ParamArgs {
    fn params(&self, rec: &Recording) -> Result<Params> {
        let mut p = Params {
            s_r: self.s_r,
            s_g: self.s_g,
            candidates: self.candidates,
            domain: match self.gmm_domain {
                DomainArg::Linear => Domain::Linear,
                DomainArg::Log => Domain::Log,
            },
            crossing: match self.crossing {
                CrossingArg::Weighted => Crossing::Weighted,
                CrossingArg::Balanced => Crossing::Balanced,
            },
            natural_break: !self.no_natural_break,
            t_r: self.t_r,
            t_c: self.t_c,
            coherence_rule: match self.coherence_rule {
                CoherenceArg::Eq9 => CoherenceRule::Eq9,
                CoherenceArg::Calibrated => CoherenceRule::Calibrated,
            },
            convention_up: rec.convention_up,
            min_visibility: self.min_visibility,
            ..Params::default()
        };
        if self.paper {
            p = p.paper();
        }
        if self.up != "auto" {
            p.up = Up::Fixed(parse_axis(&self.up)?);
        }
        if let Some(r) = &self.root_marker {
            let i = rec.labels.iter().position(|l| l == r).with_context(|| {
                format!(
                    "--root-marker `{r}` is not a marker of the recording (labels: {})",
                    rec.labels.join(", ")
                )
            })?;
            p.root_marker = Some(i as u16);
        }
        p.validate()
            .map_err(|e| anyhow::anyhow!("invalid parameters: {e}"))?;
        Ok(p)
    }

    fn mode(&self) -> Mode {
        if self.streaming {
            Mode::Streaming
        } else {
            Mode::Exact
        }
    }
}

/// A progress bar on stderr: drawn only on a terminal and without `--quiet`.
fn progress(quiet: bool, what: &str) -> ProgressBar {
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

/// Replays the recording through the engine and returns the model document.
fn run_replay(file: &Path, rec: &Recording, opts: &ParamArgs) -> Result<ModelJson> {
    let p = opts.params(rec)?;
    let out = pipeline::replay(rec, &p)
        .with_context(|| format!("{}: inference failed", file.display()))?;
    let name = file
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("recording");
    Ok(to_json(&out.model, rec, name, &p, "streaming"))
}

/// Runs inference and returns the model document.
fn run_infer(file: &Path, rec: &Recording, opts: &ParamArgs, quiet: bool) -> Result<ModelJson> {
    let p = opts.params(rec)?;
    let mode = opts.mode();
    let bar = progress(quiet, "ranges");
    let out = pipeline::infer_with(rec, &p, mode, &bar)
        .with_context(|| format!("{}: inference failed", file.display()))?;
    let name = file
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("recording");
    Ok(to_json(
        &out.model,
        rec,
        name,
        &p,
        if mode == Mode::Exact {
            "exact"
        } else {
            "streaming"
        },
    ))
}

fn json_bytes<T: serde::Serialize>(v: &T) -> Result<Vec<u8>> {
    let mut b = serde_json::to_vec_pretty(v)?;
    b.push(b'\n');
    Ok(b)
}

fn synth_options(a: &SynthArgs) -> Result<SynthOptions> {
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

fn write_synth(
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
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn score_text(s: &eval::Score) -> String {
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

/// The defaults of every parameter flag, as clap declares them.
#[derive(Parser)]
struct Defaults {
    #[command(flatten)]
    opts: ParamArgs,
}

fn demo(out: &Path) -> Result<()> {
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
        let model = run_infer(&trc_path, &rec, &opts, true)?;
        let model_path = out.join(format!("{name}.model.json"));
        write_atomic(&model_path, &json_bytes(&model)?)?;
        emit(&tree_text(&model));
        emit(&score_text(&eval::score(&model, &truth)));
        emit(&format!(
            "  wrote {}, {} and {}\n\n",
            trc_path.display(),
            truth_path.display(),
            model_path.display()
        ));
    }
    Ok(())
}

/// Fastest of `repeat` timed runs of `f`, in seconds.
fn fastest(repeat: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t = std::time::Instant::now();
        f()?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok(best)
}

fn bench(file: &Path, repeat: usize, reference: &Path) -> Result<String> {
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
    let py = std::process::Command::new("python3")
        .arg(reference)
        .arg(file)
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

fn run(cli: Cli) -> Result<()> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Info {
            file,
            select,
            format,
        } => {
            let rec = select.load(&file)?;
            let i = fbm_host::info::info(&rec, &file.display().to_string());
            emit(&match format {
                Format::Text => fbm_host::info::text(&i),
                Format::Json => format!("{}\n", serde_json::to_string_pretty(&i)?),
            });
        }
        Command::Infer(a) => {
            let rec = a.select.load(&a.file)?;
            let model = run_infer(&a.file, &rec, &a.opts, quiet)?;
            if let Some(o) = &a.output {
                write_atomic(o, &json_bytes(&model)?)?;
            }
            emit(&tree_text(&model));
        }
        Command::Replay(a) => {
            let rec = a.select.load(&a.file)?;
            let model = run_replay(&a.file, &rec, &a.opts)?;
            if let Some(o) = &a.output {
                write_atomic(o, &json_bytes(&model)?)?;
            }
            emit(&tree_text(&model));
        }
        Command::Check {
            args,
            expected,
            replay,
        } => {
            let rec = args.select.load(&args.file)?;
            let model = if replay {
                run_replay(&args.file, &rec, &args.opts)?
            } else {
                run_infer(&args.file, &rec, &args.opts, quiet)?
            };
            let text = std::fs::read_to_string(&expected).with_context(|| {
                format!("{}: cannot read the expected model", expected.display())
            })?;
            let want: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("{}: not JSON", expected.display()))?;
            // Through text, as the golden file was: f32 values compare by their printed form.
            let got: serde_json::Value = serde_json::from_slice(&json_bytes(&model)?)?;
            let diff = fbm_host::check::differences(&want, &got, 40);
            if !diff.is_empty() {
                bail!(
                    "{}: the model differs from {} in {}{} places:\n  {}\nIf the change is intended, regenerate the golden files (bash fixtures/regenerate.sh) and review the diff.",
                    args.file.display(),
                    expected.display(),
                    diff.len(),
                    if diff.len() == 40 { "+" } else { "" },
                    diff.join("\n  ")
                );
            }
            emit(&format!(
                "{}: matches {}\n",
                args.file.display(),
                expected.display()
            ));
        }
        Command::Batch { dir, output, opts } => {
            if !dir.is_dir() {
                bail!(
                    "{}: not a folder; give the folder holding the recordings",
                    dir.display()
                );
            }
            let probe = Recording {
                labels: vec![],
                rate: 1.0,
                samples: vec![],
                convention_up: SignedAxis::Z,
                dropped: vec![],
                units: String::new(),
            };
            let rows = fbm_host::batch::batch(&dir, &opts.params(&probe)?, opts.mode());
            write_atomic(&output, fbm_host::batch::csv_text(&rows)?.as_bytes())?;
            let failed = rows.iter().filter(|r| !r.error.is_empty()).count();
            emit(&format!(
                "{} recordings, {} failed; summary in {}\n",
                rows.len(),
                failed,
                output.display()
            ));
        }
        Command::Bench {
            file,
            repeat,
            reference,
        } => emit(&bench(&file, repeat.max(1), &reference)?),
        Command::Budget { markers } => {
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&budget::budget(markers))?
            ));
        }
        Command::Synth(a) => {
            let o = synth_options(&a)?;
            let (rec, _) = write_synth(&o, &a.output, a.truth.as_deref())?;
            eprintln!(
                "wrote {} ({} markers, {} frames)",
                a.output.display(),
                rec.markers(),
                rec.frames()
            );
        }
        Command::Eval {
            file,
            select,
            truth,
            opts,
        } => {
            let rec = select.load(&file)?;
            let text = std::fs::read_to_string(&truth)
                .with_context(|| format!("{}: cannot read the truth file", truth.display()))?;
            let t: Truth = serde_json::from_str(&text).with_context(|| {
                format!(
                    "{}: not a truth JSON (segments, parents, ignore)",
                    truth.display()
                )
            })?;
            let model = run_infer(&file, &rec, &opts, quiet)?;
            emit(&tree_text(&model));
            emit(&score_text(&eval::score(&model, &t)));
        }
        Command::Demo { out } => demo(&out)?,
        Command::Completions { shell } => {
            let mut cmd = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut cmd, "fbm", &mut std::io::stdout());
        }
        Command::Sweep {
            docs,
            data,
            frames,
            seeds,
        } => {
            fbm_host::docs::sweep(&docs, &data, frames, seeds)?;
            eprintln!(
                "wrote {} and {}",
                docs.join("accuracy.md").display(),
                docs.join("streaming.md").display()
            );
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
