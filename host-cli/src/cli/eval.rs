//! `fbm eval`: a recording's model scored against its ground truth.

use super::args::{Parameters, SelectArgs};
use super::output::{emit, json_bytes, Format};
use anyhow::Result;
use clap::Args;
use fbm::report::tree::tree_text;
use fbm::study::eval;
use fbm::study::truth::read_truth;
use std::path::PathBuf;

/// The arguments of `eval`.
#[derive(Args, Debug)]
pub(crate) struct EvalArgs {
    /// Recording; several of one subject are pooled (as `fbm infer`).
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    #[command(flatten)]
    select: SelectArgs,
    /// Truth JSON (`segments`, `parents`, `ignore`).
    #[arg(long)]
    truth: PathBuf,
    /// Output format: the tree and the scores as text, or the scores as JSON on stdout.
    #[arg(long, value_enum, default_value = "text", help_heading = "Output")]
    format: Format,
    #[command(flatten)]
    params: Parameters,
}

impl EvalArgs {
    /// `fbm eval`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        let settings = self.params.settings()?;
        let truth = read_truth(&self.truth)?;
        let rec = self.select.load_all(&self.files, &settings, quiet)?;
        let listed = truth
            .segments
            .values()
            .flatten()
            .filter(|l| !truth.ignore.contains(l));
        if !listed.clone().any(|l| rec.labels.contains(l)) {
            let some: Vec<&String> = listed.take(4).collect();
            anyhow::bail!(
                "{}: none of the truth's labels ({}…) is a marker of the recording: the truth belongs to another recording, or the labels carry a prefix the truth lacks",
                self.truth.display(),
                some.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
        let model = super::infer::infer(&self.files, &rec, &settings, quiet)?.model;
        let s = eval::score(&model, &truth);
        match self.format {
            Format::Text => {
                emit(&tree_text(&model));
                emit(&score_text(&s));
            }
            Format::Json => emit(&String::from_utf8(json_bytes(&score_json(&s))?)?),
        }
        Ok(())
    }
}

/// A score as text: ARI, edges, and each true segment's share in its best inferred one.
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

/// A score as JSON: ARI, edges, and each true segment's share in its best inferred one.
fn score_json(s: &eval::Score) -> serde_json::Value {
    let segments: Vec<serde_json::Value> = s
        .per_segment
        .iter()
        .map(|(name, n, seg, share)| {
            serde_json::json!({"truth": name, "markers": n, "segment": seg, "share": share})
        })
        .collect();
    serde_json::json!({
        "ari": s.ari,
        "edges_found": s.edges_found,
        "edges_total": s.edges_total,
        "edge_share": s.edge_share(),
        "scored": s.scored,
        "segments": segments,
    })
}
