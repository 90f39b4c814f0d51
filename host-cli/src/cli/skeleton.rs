//! `fbm skeleton`: joint centres of a recording's model, as JSON, joint trajectories (TRC)
//! and a playable skeleton (BVH).

use super::args::ModelInput;
use super::output::{check_output, emit_beside, is_stdout, json_bytes, write_output, Format};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use fbm::apply::export;
use fbm::formats::trc;
use fbm_nostd::skeleton::Method;
use std::path::PathBuf;

/// How joint centres are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum JointMethod {
    /// Child markers in the parent frame move on spheres about the centre.
    Sphere,
    /// SCoRE (Ehrig 2006): the centre is fixed in both frames; the sphere fit where the child
    /// has fewer than 3 non-collinear markers.
    Score,
}

/// The arguments of `skeleton`.
#[derive(Args, Debug)]
pub(crate) struct SkeletonArgs {
    #[command(flatten)]
    pub(crate) input: ModelInput,
    /// How joint centres are found.
    #[arg(long, value_enum, default_value = "score")]
    pub(crate) method: JointMethod,
    /// Write the joint list (fbm-skeleton/1 JSON) here (`-`: to stdout, the table then goes
    /// to stderr).
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: Option<PathBuf>,
    /// `json`: the joint list on stdout (as `-o -`; the table goes to stderr), besides any
    /// `-o` file.
    #[arg(long, value_enum, default_value = "text", help_heading = "Output")]
    pub(crate) format: Format,
    /// Write the joint trajectories here as a TRC: one marker `J<child segment id>` per joint
    /// (`-`: to stdout).
    #[arg(long, help_heading = "Output")]
    pub(crate) trc: Option<PathBuf>,
    /// Follow the joints in the TRC with the recording's own markers.
    #[arg(long, requires = "trc", help_heading = "Output")]
    pub(crate) with_markers: bool,
    /// Write a BVH of the inferred tree (rest pose = the steady frame) here (`-`: to stdout).
    #[arg(long, help_heading = "Output")]
    pub(crate) bvh: Option<PathBuf>,
    /// The BVH's up axis comes from this lab axis (default: the model's up axis).
    #[arg(
        long,
        allow_hyphen_values = true,
        requires = "bvh",
        help_heading = "Output"
    )]
    pub(crate) bvh_up: Option<fbm_nostd::params::SignedAxis>,
}

impl SkeletonArgs {
    /// `fbm skeleton`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        for p in [&self.output, &self.trc, &self.bvh].into_iter().flatten() {
            check_output(p, &self.input.inputs())?;
        }
        let json = self.format == Format::Json;
        let on_stdout = [&self.output, &self.trc, &self.bvh]
            .into_iter()
            .flatten()
            .filter(|p| is_stdout(p))
            .count()
            + usize::from(json && !self.output.as_deref().is_some_and(is_stdout));
        if on_stdout > 1 {
            bail!("only one of -o, --trc, --bvh and --format json can write to stdout (`-`); give the others file names");
        }
        let (rec, doc, model) = self.input.load(quiet)?;
        let name = self.input.file.display().to_string();
        let method = match self.method {
            JointMethod::Sphere => Method::Sphere,
            JointMethod::Score => Method::Score,
        };
        let file_name = self
            .input
            .file
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("recording");
        let (out, motion) = export::skeleton(&model, &rec, method, file_name)?;
        let document = json_bytes(&out)?;
        if let Some(o) = &self.output {
            write_output(o, &document)?;
        }
        if json && !self.output.as_deref().is_some_and(is_stdout) {
            write_output(std::path::Path::new("-"), &document)?;
        }
        if self.trc.is_some() || self.bvh.is_some() {
            if let Some(t) = &self.trc {
                let joints = export::joint_recording(&model, &rec, &motion, self.with_markers);
                let name = t
                    .file_name()
                    .filter(|_| !is_stdout(t))
                    .and_then(|n| n.to_str())
                    .unwrap_or("joints.trc");
                write_output(t, trc::render(&joints, name).as_bytes())?;
            }
            if let Some(b) = &self.bvh {
                let up = match self.bvh_up {
                    Some(a) => a,
                    None => doc.axis.up.parse().map_err(|e| {
                        anyhow::anyhow!("the model's up axis `{}`: {e}", doc.axis.up)
                    })?,
                };
                let skeleton = export::bvh(&model, &rec, &motion, up)?;
                write_output(b, skeleton.render().as_bytes())?;
            }
        }
        if out.joints.is_empty() {
            bail!("{name}: the model has a single segment: there is no joint to find");
        }
        emit_beside(&summary(&out), on_stdout > 0);
        Ok(())
    }
}

/// The joints as a table, then the warnings.
fn summary(s: &export::SkeletonJson) -> String {
    let mut t = format!(
        "{} joints ({}):\n  joint  parent  centre (mm, steady frame)        residual  motion  frames\n",
        s.joints.len(),
        s.method
    );
    for j in &s.joints {
        match &j.joint {
            Some(c) => {
                t += &format!(
                    "  J{:<5} {:>6}  {:>8.1} {:>8.1} {:>8.1}{}  {:>6.2} mm {:>5.0}°  {:>6}\n",
                    j.child,
                    j.parent,
                    c.centre[0],
                    c.centre[1],
                    c.centre[2],
                    if c.hinge { " hinge" } else { "      " },
                    c.residual,
                    c.motion,
                    c.frames
                )
            }
            None => t += &format!("  J{:<5} {:>6}  none (why: below)\n", j.child, j.parent),
        }
    }
    for w in &s.warnings {
        t += &format!("  warning: {w}\n");
    }
    t
}
