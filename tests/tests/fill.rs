//! The gap fillers on a generated human whose clean trajectories are known: the same rig,
//! seed and motion (rigid segments, no soft tissue) written once without noise (the truth)
//! and once with 1 mm of noise (what is filled). FBM's filler keeps the median error of the removed samples within the issue's
//! 2 mm, and every present sample is left exactly as recorded.

use fbm::apply::fill::{fill, Method};
use fbm::study::synth::{generate, SynthOptions};

#[test]
fn the_rigid_fill_of_a_generated_human_is_within_two_millimetres() {
    let o = SynthOptions {
        frames: 2000,
        noise: 1.0,
        soft: 0.0,
        ..SynthOptions::default()
    };
    let (noisy, _) = generate(&o);
    let (clean, _) = generate(&SynthOptions { noise: 0.0, ..o });
    let m = noisy.markers();
    // The two share their motion: the noise is all that differs.
    let d = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt();
    let shared = (0..m)
        .filter_map(|i| Some(d(noisy.frame(100)[i]?, clean.frame(100)[i]?)))
        .fold(0.0f32, f32::max);
    assert!(shared < 6.0, "the noisy copy moves otherwise: {shared} mm");
    // Gaps: markers 3, 20 and 40 for half a second each, marker 7 at the start.
    let cut: Vec<(usize, usize)> = [(3, 500), (20, 900), (40, 1400)]
        .iter()
        .flat_map(|&(i, s)| (s..s + 50).map(move |f| (f, i)))
        .chain((0..40).map(|f| (f, 7)))
        .collect();
    let mut gapped = noisy.clone();
    for &(f, i) in &cut {
        gapped.samples[f * m + i] = None;
    }
    let out = fill(&gapped, Method::Rigid).unwrap();
    let mut errors: Vec<f32> = cut
        .iter()
        .filter_map(|&(f, i)| Some(d(out.frame(f)[i]?, clean.frame(f)[i]?)))
        .collect();
    assert_eq!(errors.len(), cut.len(), "every removed sample is filled");
    for i in [3usize, 20, 40, 7] {
        let mut e: Vec<f32> = cut
            .iter()
            .filter(|c| c.1 == i)
            .filter_map(|&(f, i)| Some(d(out.frame(f)[i]?, clean.frame(f)[i]?)))
            .collect();
        e.sort_by(f32::total_cmp);
        println!(
            "marker {i} {}: median {:.2}",
            noisy.labels[i],
            e[e.len() / 2]
        );
    }
    errors.sort_by(f32::total_cmp);
    let median = errors[errors.len() / 2];
    println!(
        "median {median:.2} mm, worst {:.2} mm",
        errors[errors.len() - 1]
    );
    assert!(median <= 2.0, "median error {median:.2} mm");
    for (a, b) in out.samples.iter().zip(&gapped.samples) {
        if b.is_some() {
            assert_eq!(a, b, "a present sample changed");
        }
    }
}
