//! Counts the single-frame spikes `fbm` reads as missing in each recording given (a study tool for `formats::despike`).
fn main() {
    for f in std::env::args().skip(1) {
        let mut rec = fbm::formats::read_recording(std::path::Path::new(&f)).unwrap();
        let n = fbm::prepare::despike::despike(&mut rec);
        let total: usize = n.iter().sum();
        let present = rec.samples.iter().filter(|s| s.is_some()).count();
        let mut w: Vec<_> = n.iter().zip(&rec.labels).filter(|(n, _)| **n > 0).collect();
        w.sort_by(|a, b| b.0.cmp(a.0));
        println!(
            "{f}: {total} spikes of {present} samples at {} Hz; {:?}",
            rec.rate,
            &w[..w.len().min(6)]
        );
    }
}
