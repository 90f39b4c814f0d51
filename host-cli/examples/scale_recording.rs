//! Writes a large recording for the scale measurement (`docs/scale.md`): `SUBJECTS` generated
//! humans (54 markers each, seeds 1…, 2 m apart, labels `S<k>:<label>`) for `FRAMES` frames.
//! Usage: cargo run --release -p fbm --example scale_recording -- SUBJECTS FRAMES out.c3d
use fbm::recording::Recording;
use fbm::study::synth::{generate, RigKind, SynthOptions};

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().collect();
    let (subjects, frames): (usize, usize) = (a[1].parse()?, a[2].parse()?);
    let parts: Vec<Recording> = (0..subjects)
        .map(|k| {
            generate(&SynthOptions {
                rig: RigKind::Human,
                frames,
                seed: k as u64 + 1,
                ..SynthOptions::default()
            })
            .0
        })
        .collect();
    let m: usize = parts.iter().map(|p| p.markers()).sum();
    let mut samples = Vec::with_capacity(m * frames);
    for f in 0..frames {
        for (k, p) in parts.iter().enumerate() {
            samples.extend(
                p.frame(f)
                    .iter()
                    .map(|s| s.map(|[x, y, z]| [x + 2000.0 * k as f32, y, z])),
            );
        }
    }
    let labels = parts
        .iter()
        .enumerate()
        .flat_map(|(k, p)| p.labels.iter().map(move |l| format!("S{}:{l}", k + 1)))
        .collect();
    let rec = Recording::new(labels, parts[0].rate, samples, parts[0].convention_up);
    let path = std::path::Path::new(&a[3]);
    fbm::formats::write_atomic(path, &fbm::formats::render_recording(&rec, path)?)?;
    println!("wrote {} ({m} markers, {frames} frames)", path.display());
    Ok(())
}
