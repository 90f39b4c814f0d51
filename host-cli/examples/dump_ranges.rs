//! Prints every pair's R^E and R^C with its truth class, for studying thresholds.
//! Usage: cargo run --release -p fbm --example dump_ranges -- rec.trc truth.json [streaming]
use fbm::infer::pipeline::{self, Mode};
use fbm::infer::settings::Settings;
use fbm::study::synth::Truth;

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().collect();
    let rec = fbm::formats::read_recording(a[1].as_ref())?;
    let t: Truth = serde_json::from_str(&std::fs::read_to_string(&a[2])?)?;
    let mode = if a.get(3).is_some() {
        Mode::Streaming
    } else {
        Mode::Exact
    };
    let p = Settings::default().params(&rec)?;
    let (_, r) = pipeline::prepare(&rec, &p, mode)?;
    let m = rec.markers();
    let seg_of = |l: &str| {
        t.segments
            .iter()
            .find(|(_, v)| v.iter().any(|x| x == l))
            .map(|(k, _)| k.clone())
    };
    println!("a,b,re,rc,class");
    for i in 0..m {
        for j in i + 1..m {
            let (sa, sb) = (seg_of(&rec.labels[i]), seg_of(&rec.labels[j]));
            let class = match (&sa, &sb) {
                (Some(x), Some(y)) if x == y => "same",
                (Some(x), Some(y))
                    if t.parents.get(x) == Some(y) || t.parents.get(y) == Some(x) =>
                {
                    "adjacent"
                }
                (Some(_), Some(_)) => "far",
                _ => "ignored",
            };
            let pr = r[fbm_nostd::pair_index(m, i, j)];
            println!(
                "{},{},{},{},{}",
                rec.labels[i], rec.labels[j], pr.e, pr.c, class
            );
        }
    }
    Ok(())
}
