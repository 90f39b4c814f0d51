//! `fbm`: infer a subject's kinematic structure from motion-capture marker trajectories.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use fbm_host::budget;
use fbm_host::eval;
use fbm_host::io::write_atomic;
use fbm_host::model_json::tree_text;
use fbm_host::recording::Recording;
use fbm_nostd::params::SignedAxis;
use std::path::PathBuf;
use std::process::ExitCode;

mod cli;
use cli::actions::*;
use cli::args::*;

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
    /// Stream a recording to a device (the firmware under QEMU, or a serial port) and get
    /// its model back: the same fbm-model/1 JSON `fbm replay` writes, byte for byte.
    ///
    /// Example: fbm stream walk.trc --qemu -o walk.device.json
    Stream(StreamArgs),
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

fn run(cli: Cli) -> Result<()> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Info {
            file,
            select,
            format,
        } => {
            let rec = select.load(&file, quiet)?;
            let i = fbm_host::info::info(&rec, &file.display().to_string());
            emit(&match format {
                Format::Text => fbm_host::info::text(&i),
                Format::Json => format!("{}\n", serde_json::to_string_pretty(&i)?),
            });
        }
        Command::Infer(a) => {
            let rec = a.select.load(&a.file, quiet)?;
            let got = run_infer(&a.file, &rec, &a.opts, quiet)?;
            a.write(&got, &rec)?;
        }
        Command::Stream(a) => {
            let rec = a.select.load(&a.file, quiet)?;
            stream(&a, &rec, quiet)?;
        }
        Command::Replay(a) => {
            let rec = a.select.load(&a.file, quiet)?;
            let got = run_replay(&a.file, &rec, &a.opts)?;
            a.write(&got, &rec)?;
        }
        Command::Check {
            args,
            expected,
            replay,
        } => {
            let rec = args.select.load(&args.file, quiet)?;
            let model = if replay {
                run_replay(&args.file, &rec, &args.opts)?.model
            } else {
                run_infer(&args.file, &rec, &args.opts, quiet)?.model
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
                renamed: Vec::new(),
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
            let rec = select.load(&file, quiet)?;
            let t = fbm_host::docs::read_truth(&truth)?;
            let model = run_infer(&file, &rec, &opts, quiet)?.model;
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
