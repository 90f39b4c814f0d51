//! The README keeps to the measurements and the tree: its quoted figures are those of
//! `docs/EVALUATION.md` (which `fbm eval-suite --docs docs` writes), the model's `params` it
//! lists are those a model carries, and every repository path it or `docs/README.md` names in
//! backticks exists.

use fbm_e2e::repo;
use std::path::{Path, PathBuf};

fn read(rel: &str) -> String {
    std::fs::read_to_string(repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The text between `start` (after it) and the next `end`.
fn between<'a>(text: &'a str, start: &str, end: &str) -> &'a str {
    let from = text
        .find(start)
        .unwrap_or_else(|| panic!("`{start}` not found"))
        + start.len();
    let to = text[from..]
        .find(end)
        .unwrap_or_else(|| panic!("no `{end}` after `{start}`"));
    &text[from..from + to]
}

/// The cells of a markdown table row.
fn cells(row: &str) -> Vec<&str> {
    let row = row.trim().trim_start_matches('|').trim_end_matches('|');
    row.split('|').map(str::trim).collect()
}

/// The first number of a cell (`**0.716** (min 0.544, …)` → `0.716`).
fn number(cell: &str) -> &str {
    let cell = cell.trim_start_matches('*');
    let end = cell
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(cell.len());
    &cell[..end]
}

/// Column `column` of the row starting with `first` in the table that follows `heading` in
/// docs/EVALUATION.md.
fn evaluation_cell(evaluation: &str, heading: &str, first: &str, column: &str) -> String {
    let section = between(evaluation, heading, "\n## ");
    let mut rows = section.lines().filter(|l| l.starts_with('|'));
    let header = cells(rows.next().expect("a table"));
    let k = header
        .iter()
        .position(|h| *h == column)
        .unwrap_or_else(|| panic!("no column {column} under {heading}"));
    let row = rows
        .map(cells)
        .find(|c| c[0] == first)
        .unwrap_or_else(|| panic!("no row {first} under {heading}"));
    number(row[k]).to_string()
}

/// README's figure equals EVALUATION's at the README's precision.
fn assert_same(what: &str, readme: &str, evaluation: &str) {
    let decimals = readme.split_once('.').map_or(0, |(_, d)| d.len());
    let evaluation: f64 = evaluation.parse().unwrap();
    assert_eq!(
        readme,
        format!("{evaluation:.decimals$}"),
        "{what}: README.md says {readme}, docs/EVALUATION.md {evaluation}; update the README \
         (or, if the code changed, regenerate EVALUATION with `cargo run --release -p fbm -- \
         eval-suite --docs docs`)"
    );
}

#[test]
fn readme_figures_are_evaluations() {
    let (readme, evaluation) = (read("README.md"), read("docs/EVALUATION.md"));
    // "On the shared labelled trials that is a mean ARI of F against P for the paper and K for
    // Kirk et al. 2005, and G on every generated rig".
    let sentence = between(&readme, "a mean ARI of ", " on every generated rig");
    let words: Vec<&str> = sentence.split_whitespace().collect();
    let at = |word: &str| {
        words
            .iter()
            .position(|w| *w == word)
            .unwrap_or_else(|| panic!("README.md's headline sentence has no `{word}`: {sentence}"))
    };
    let labelled = "## Labelled recordings";
    let mean = "**mean ARI**";
    assert_same(
        "fbm's mean ARI on the labelled trials",
        words[0],
        &evaluation_cell(&evaluation, labelled, mean, "fbm"),
    );
    assert_same(
        "the paper's mean ARI on the labelled trials",
        words[at("against") + 1],
        &evaluation_cell(&evaluation, labelled, mean, "paper"),
    );
    assert_same(
        "Kirk's mean ARI on the labelled trials",
        words[at("Kirk") - 2],
        &evaluation_cell(&evaluation, labelled, mean, "kirk"),
    );
    assert_same(
        "fbm's lowest ARI on the generated rigs",
        words.last().unwrap(),
        &evaluation_cell(&evaluation, "## Generated rigs", "fbm", "ARI min"),
    );
    // Every other figure the README gives to three decimals (the pooled recordings) is one of
    // EVALUATION's.
    let three_decimals = |w: &&str| {
        let b = w.as_bytes();
        b.len() == 5 && b[1] == b'.' && w.chars().filter(char::is_ascii_digit).count() == 4
    };
    for figure in readme
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map(|w| w.trim_matches('.'))
        .filter(three_decimals)
    {
        assert!(
            evaluation.contains(figure),
            "README.md quotes {figure}, which docs/EVALUATION.md does not have: update the \
             README (or regenerate EVALUATION: `cargo run --release -p fbm -- eval-suite \
             --docs docs`)"
        );
    }
}

#[test]
fn readme_lists_the_models_params() {
    let readme = read("README.md");
    // "`params` {`mode` (`exact` or `streaming`), `levels_e`, …}": the names outside parentheses.
    let list = between(&readme, "`params` {", "}");
    let mut depth = 0;
    let outside: String = list
        .chars()
        .filter(|&c| {
            depth += (c == '(') as i32 - (c == ')') as i32;
            depth == 0 && c != ')'
        })
        .collect();
    let mut listed: Vec<&str> = outside.split('`').skip(1).step_by(2).collect();
    let model: serde_json::Value =
        serde_json::from_str(&read("fixtures/arm.trc.exact.json")).unwrap();
    let mut carried: Vec<&str> = model["params"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    listed.sort_unstable();
    carried.sort_unstable();
    assert_eq!(
        listed, carried,
        "README.md's `params` list (left) against a model's (fixtures/arm.trc.exact.json, right)"
    );
}

/// Names in backticks that look like paths but are not files of the repository.
const NOT_FILES: [&str; 2] = [
    "fbm-model/1",              // the model format's name
    "fbm-demo/human.view.html", // written by `fbm demo`
];

/// Every repository path in backticks outside code blocks: a span without spaces that has a
/// `/` or a file extension, or, in a command, each word that starts with a top-level folder of
/// the repository. A path is found from the document's folder, the repository's root, or a
/// folder named earlier on the same line (a table row's `host-cli/src/cli/` for its `args.rs`).
fn missing_paths(doc: &str) -> Vec<String> {
    const EXT: [&str; 10] = [
        ".rs", ".md", ".py", ".sh", ".toml", ".json", ".svg", ".mjs", ".tsv", ".html",
    ];
    let root = repo();
    let top: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name != "target")
        .collect();
    let here = root.join(doc).parent().unwrap().to_path_buf();
    let mut missing = Vec::new();
    let mut fence = false;
    for (n, line) in read(doc).lines().enumerate() {
        if line.starts_with("```") {
            fence = !fence;
        }
        if fence || line.starts_with("```") {
            continue;
        }
        let mut bases: Vec<PathBuf> = vec![here.clone(), root.clone()];
        for span in line.split('`').skip(1).step_by(2) {
            let words: Vec<&str> = span.split_whitespace().collect();
            let paths: Vec<&str> = if words.len() > 1 {
                words
                    .into_iter()
                    .filter(|w| {
                        w.split_once('/')
                            .is_some_and(|(t, _)| top.iter().any(|x| x == t))
                    })
                    .collect()
            } else if span.contains(['<', '>', '*'])
                || span.contains("://")
                || span.starts_with("..")
                || NOT_FILES.contains(&span)
                || !(span.contains('/') || EXT.iter().any(|e| span.ends_with(e)))
            {
                continue;
            } else {
                vec![span]
            };
            for p in paths {
                let found: Vec<PathBuf> = bases
                    .iter()
                    .map(|b| b.join(p))
                    .filter(|f| f.exists())
                    .collect();
                if found.is_empty() {
                    missing.push(format!("{doc}:{}: `{p}`", n + 1));
                } else if p.ends_with('/') {
                    bases.extend(found.into_iter().filter(|f| Path::is_dir(f)));
                }
            }
        }
    }
    missing
}

#[test]
fn paths_in_the_readmes_exist() {
    let missing: Vec<String> = ["README.md", "docs/README.md"]
        .into_iter()
        .flat_map(missing_paths)
        .collect();
    assert!(
        missing.is_empty(),
        "these paths do not exist (fix the pointer, or add a name that is not a file to \
         NOT_FILES):\n{}",
        missing.join("\n")
    );
}
