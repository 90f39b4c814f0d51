//! The `fbm` command line: one file per subcommand, the arguments they share and how they
//! write their outputs (binary only; the work is in the `fbm` library).

mod args;
mod batch;
mod bench;
mod budget;
mod demo;
mod eval;
mod fill;
mod fill_speed;
mod infer;
mod info;
mod label;
mod label_speed;
mod output;
mod plot;
mod render;
mod skeleton;
mod smooth;
mod stream;
mod sweep;
mod synth;
mod view;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "fbm",
    version,
    about = "Functional Body Mesh: which markers ride on the same body part and how the parts connect, from raw marker trajectories"
)]
pub struct Cli {
    /// No progress bars (they are also off when stderr is not a terminal).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Infer the model of a recording.
    ///
    /// Example: fbm infer walk.trc -o walk.model.json
    Infer(infer::InferArgs),
    /// Describe a recording: frames, rate, units, markers and their visibility, excluded channels.
    ///
    /// Example: fbm info walk.c3d --format json
    Info(info::InfoArgs),
    /// Feed a recording to the streaming core frame by frame, as a device would; the model
    /// written is the reference a device's result must equal byte for byte.
    ///
    /// Example: fbm replay walk.trc -o walk.replay.json
    #[command(mut_arg("streaming", |a| a.hide(true)))]
    Replay(infer::InferArgs),
    /// Stream a recording to a device (the firmware under QEMU, or a serial port) and get
    /// its model back: the same fbm-model/1 JSON `fbm replay` writes, byte for byte.
    ///
    /// Example: fbm stream walk.trc --qemu -o walk.device.json
    #[command(mut_arg("streaming", |a| a.hide(true)))]
    Stream(stream::StreamArgs),
    /// Joint centres of the inferred tree (sphere fit or SCoRE), with joint trajectories as a
    /// TRC and a BVH skeleton that plays in Blender or any BVH viewer.
    ///
    /// Example: fbm skeleton walk.c3d -o walk.skeleton.json --trc walk.joints.trc --bvh walk.bvh
    Skeleton(skeleton::SkeletonArgs),
    /// Low-pass every marker at a cut-off set by how rigidly it rides its segment (paper
    /// §5.2): zero-phase Butterworth, gaps kept; the per-marker rigidity and cut-off printed.
    ///
    /// Example: fbm smooth walk.c3d -o walk.smooth.c3d --report walk.smooth.json
    Smooth(smooth::SmoothArgs),
    /// Fill every gap of a recording where it can be: each marker carried by its most rigid
    /// partners and the model's joint centres where it rode them rigidly, Gløersen &
    /// Federolf's PCA (R2) elsewhere; present samples are written as read, and the gaps left
    /// missing are listed with why.
    ///
    /// Example: fbm fill walk.c3d -o walk.filled.c3d --report walk.fill.json
    Fill(fill::FillArgs),
    /// Name a trial's trajectories (unlabelled `*12` channels, broken and swapped ones) with
    /// a subject's markers, from the subject's own mesh learnt from a labelled trial (`fbm
    /// infer LABELLED --subject subject.json`): no template, no trained network. Ghosts are
    /// left unlabelled; every piece has a confidence or a reason.
    ///
    /// Example: fbm label trial.c3d --model subject.json -o trial.labelled.c3d --report label.json
    Label(label::LabelArgs),
    /// Play a recording and its model in 3-D in a browser: one self-contained HTML file
    /// (orbit, zoom, play, scrub; markers coloured by segment, hulls, the tree, labels on
    /// hover).
    ///
    /// Example: fbm view walk.c3d -o walk.view.html
    View(view::ViewArgs),
    /// The paper's figures of a model: R^E and R^C as heat maps with the segments (Fig. 3),
    /// each measure's histogram with the fitted mixture, μ1, o(g1, g2) and the threshold
    /// (Fig. 4), as SVG.
    ///
    /// Example: fbm plot walk.c3d -o figures/
    Plot(plot::PlotArgs),
    /// The skeleton picture of a model over the steady pose (SVG): frontal and sagittal
    /// views, segments in distinct colours with hulls and a legend, joint centres, the root,
    /// labels placed without overlap, a scale bar.
    ///
    /// Example: fbm render walk.c3d --model walk.model.json -o walk.svg
    Render(render::RenderArgs),
    /// Infer and compare with an expected model; exits non-zero and lists the differences.
    ///
    /// Example: fbm check fixtures/human.trc --expected fixtures/human.trc.exact.json
    Check(infer::CheckArgs),
    /// Infer every recording in a folder (all cores) and write one summary row per file.
    ///
    /// Example: fbm batch ../shared/data -o summary.csv
    Batch(batch::BatchArgs),
    /// Time exact and streaming inference on a recording against the numpy + scikit-learn
    /// reference implementation (docs/bench/reference.py) run in the same process tree.
    ///
    /// Example: fbm bench walk.trc --repeat 3
    Bench(bench::BenchArgs),
    /// Print the core's memory budget for a marker count as JSON.
    ///
    /// Example: fbm budget --count 53
    Budget(budget::BudgetArgs),
    /// Generate a synthetic articulated-rig recording with its ground truth.
    ///
    /// Example: fbm synth --rig human --frames 5000 --seed 3 -o rec.trc --truth truth.json
    Synth(synth::SynthArgs),
    /// Score inference on a recording against ground truth (ARI, tree edges).
    ///
    /// Example: fbm eval rec.trc --truth truth.json
    Eval(eval::EvalArgs),
    /// Regenerate the measured tables in docs/ (accuracy of each method, streaming errors).
    ///
    /// Example: fbm sweep --docs docs --data ../shared/data
    Sweep(sweep::SweepArgs),
    /// Every method (fbm, fbm-threshold, paper, kirk, variance) on generated rigs, on every
    /// labelled recording and on those with label maps in docs/truth, and the default on pooled
    /// groups of one subject's recordings: docs/EVALUATION.md and docs/evaluation.svg.
    ///
    /// Example: fbm eval-suite --docs docs --data ../shared/data
    EvalSuite(sweep::SuiteArgs),
    /// Joint centres and smoothing measured on generated rigs (against their truth) and on
    /// every labelled recording: docs/applications.md and a skeleton picture.
    ///
    /// Example: fbm applications --docs docs --data ../shared/data
    Applications(sweep::ApplicationsArgs),
    /// The gap fillers (FBM's rigid partners, Gløersen & Federolf's R2, linear) side by side on
    /// gaps cut out of every labelled recording: docs/fill.md.
    ///
    /// Example: fbm fill-bench --docs docs --data ../shared/data
    FillBench(sweep::FillBenchArgs),
    /// Artefacts (spikes, outliers, label swaps, a re-stuck marker) injected into every
    /// labelled recording and generated humans, found, repaired and filled: precision,
    /// recall and the repair's error, docs/artefacts.md.
    ///
    /// Example: fbm artefact-bench --docs docs --data ../shared/data
    ArtefactBench(sweep::ArtefactBenchArgs),
    /// The subject learnt from one labelled trial labels another of the same subject after
    /// the published fault models (labels stripped, channels shuffled, cuts with occlusions,
    /// ghosts, swaps, a re-stuck marker), beside a nearest-neighbour tracker started from a
    /// correctly labelled first frame: docs/label.md.
    ///
    /// Example: fbm label-bench --docs docs --data ../shared/data
    LabelBench(sweep::LabelBenchArgs),
    /// The labeller timed on a generated trial of 2 000 frames with the default faults (about
    /// 75 trajectories at a time), beside the nearest-neighbour tracker.
    ///
    /// Example: fbm label-speed
    LabelSpeed(label_speed::LabelSpeedArgs),
    /// The filler timed stage by stage on a generated recording (10 000 frames, 60 markers,
    /// 10 % missing by default), beside R2 and linear interpolation.
    ///
    /// Example: fbm fill-speed --frames 10000 --markers 60
    FillSpeed(fill_speed::FillSpeedArgs),
    /// Inference on a generated human with one kind of damage at a time (gaps, noise,
    /// phantoms, a label swap, props, spikes, short recordings, little motion):
    /// docs/robustness.md.
    ///
    /// Example: fbm robustness --docs docs --seeds 3
    Robustness(sweep::RobustnessArgs),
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
        #[arg(
            short,
            long = "output",
            visible_alias = "out",
            default_value = "fbm-demo"
        )]
        out: PathBuf,
    },
}

/// Runs the command.
pub fn run(cli: Cli) -> Result<()> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Infer(a) => a.infer(quiet),
        Command::Info(a) => a.run(quiet),
        Command::Replay(a) => a.replay(quiet),
        Command::Stream(a) => a.run(quiet),
        Command::Skeleton(a) => a.run(quiet),
        Command::Smooth(a) => a.run(quiet),
        Command::Fill(a) => a.run(quiet),
        Command::Label(a) => a.run(quiet),
        Command::Check(a) => a.run(quiet),
        Command::View(a) => a.run(quiet),
        Command::Plot(a) => a.run(quiet),
        Command::Render(a) => a.run(quiet),
        Command::Batch(a) => a.run(),
        Command::Bench(a) => a.run(),
        Command::Budget(a) => a.run(),
        Command::Synth(a) => a.run(),
        Command::Eval(a) => a.run(quiet),
        Command::Sweep(a) => a.run(),
        Command::EvalSuite(a) => a.run(),
        Command::Applications(a) => a.run(),
        Command::FillBench(a) => a.run(),
        Command::ArtefactBench(a) => a.run(),
        Command::LabelBench(a) => a.run(),
        Command::LabelSpeed(a) => a.run(),
        Command::FillSpeed(a) => a.run(),
        Command::Robustness(a) => a.run(),
        Command::Demo { out } => demo::run(&out),
        Command::Completions { shell } => {
            let mut cmd = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut cmd, "fbm", &mut std::io::stdout());
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_command_line_is_consistent() {
        <super::Cli as clap::CommandFactory>::command().debug_assert();
    }
}
