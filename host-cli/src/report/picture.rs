//! The HTML report of a model (`--picture FILE.html`): the tree and the warnings, the
//! skeleton picture (`render`) and the paper's figures (`plot`), in one page.

use crate::infer::document::ModelJson;
use crate::recording::Recording;
use crate::report::plot::{classes_svg, matrices_svg};
use crate::report::render::{esc, skeleton_svg, steady_number};
use crate::report::tree::tree_text;
use fbm_nostd::ranges::PairRanges;
use std::fmt::Write as _;

/// One HTML page: the tree, the skeleton, the relationship matrices and classes.
pub fn report_html(model: &ModelJson, rec: &Recording, ranges: &[PairRanges]) -> String {
    let mut s = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>fbm: {f}</title>\n<style>body{{font-family:sans-serif;margin:2em}}pre{{background:#f6f6f6;padding:1em}}svg{{max-width:100%;height:auto}}</style></head><body>\n<h1>{f}</h1>\n<h2>Segments</h2>\n<pre>{tree}</pre>\n",
        f = esc(&model.source.file),
        tree = esc(&tree_text(model))
    );
    let _ = writeln!(
        s,
        "<h2>Skeleton over the steady pose (frame {})</h2>\n{}",
        steady_number(model, rec),
        skeleton_svg(model, rec)
    );
    let _ = writeln!(
        s,
        "<h2>Relationship matrices</h2>\n{}\n<h2>Relationship classes</h2>\n{}",
        matrices_svg(model, ranges),
        classes_svg(model, ranges)
    );
    s.push_str("</body></html>\n");
    s
}
