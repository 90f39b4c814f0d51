//! Best fixed (T_R, T_C) per labelled recording against the default rule (study tool).
//! Usage: cargo run --release -p fbm --example threshold_scan -- FILE...
use fbm::infer::pipeline::Mode;
use fbm::infer::settings::Settings;
use fbm::study::accuracy::Prepared;

fn main() -> anyhow::Result<()> {
    for f in std::env::args().skip(1) {
        let truth = fbm::study::truth::read_truth(format!("{f}.truth.json").as_ref())?;
        let prep = Prepared::new(fbm::formats::read_recording(f.as_ref())?, Mode::Exact)?;
        let (d, _) = prep.score(&Settings::default(), &truth)?;
        let mut best = (0.0, 0.0, 0.0);
        let grid: Vec<f32> = (0..40).map(|i| 1.0 * 1.15f32.powi(i)).collect();
        for &tr in &grid {
            for &tc in &grid {
                let p = Settings {
                    t_r: Some(tr),
                    t_c: Some(tc),
                    ..Settings::default()
                };
                if let Ok((s, _)) = prep.score(&p, &truth) {
                    if s.ari > best.0 {
                        best = (s.ari, tr, tc);
                    }
                }
            }
        }
        let mut best_r = (0.0, 0.0);
        for &tr in &grid {
            let p = Settings {
                t_r: Some(tr),
                t_c: Some(1e9),
                ..Settings::default()
            };
            if let Ok((s, _)) = prep.score(&p, &truth) {
                if s.ari > best_r.0 {
                    best_r = (s.ari, tr);
                }
            }
        }
        println!("{f}: default ARI {:.3}; best ARI {:.3} at T_R {:.1} T_C {:.1}; R^E alone {:.3} at {:.1}", d.ari, best.0, best.1, best.2, best_r.0, best_r.1);
    }
    Ok(())
}
