use super::*;
use crate::model::Segment;

/// |H(e^{jω})| in dB of a biquad.
fn gain_db(c: &Coefficients<f64>, f: f64, rate: f64) -> f64 {
    let w = 2.0 * core::f64::consts::PI * f / rate;
    let (c1, s1, c2, s2) = (
        libm::cos(w),
        libm::sin(w),
        libm::cos(2.0 * w),
        libm::sin(2.0 * w),
    );
    let (nr, ni) = (c.b0 + c.b1 * c1 + c.b2 * c2, -(c.b1 * s1 + c.b2 * s2));
    let (dr, di) = (1.0 + c.a1 * c1 + c.a2 * c2, -(c.a1 * s1 + c.a2 * s2));
    10.0 * libm::log10((nr * nr + ni * ni) / (dr * dr + di * di))
}

/// The analytic 2nd-order Butterworth after the bilinear transform with pre-warping:
/// |H|² = 1 / (1 + (tan(ω/2) / tan(ω_c/2))⁴).
fn butterworth_db(fc: f64, f: f64, rate: f64) -> f64 {
    let r =
        libm::tan(core::f64::consts::PI * f / rate) / libm::tan(core::f64::consts::PI * fc / rate);
    -10.0 * libm::log10(1.0 + r * r * r * r)
}

#[test]
fn magnitude_matches_the_analytic_butterworth() {
    for (rate, fc) in [
        (100.0, 6.0),
        (120.0, 12.0),
        (250.0, 4.0),
        (50.0, 20.0),
        (1000.0, 12.0),
    ] {
        let c = lowpass_f64(rate, fc).unwrap();
        let c32 = lowpass(rate as f32, fc as f32).unwrap();
        let c32 = Coefficients {
            a1: c32.a1 as f64,
            a2: c32.a2 as f64,
            b0: c32.b0 as f64,
            b1: c32.b1 as f64,
            b2: c32.b2 as f64,
        };
        for k in 1..50 {
            let f = 0.49 * rate * k as f64 / 50.0;
            let want = butterworth_db(fc, f, rate);
            for got in [gain_db(&c, f, rate), gain_db(&c32, f, rate)] {
                if want > -60.0 {
                    assert!(
                        (got - want).abs() < 0.05,
                        "{rate} Hz, fc {fc}, f {f}: {got} vs {want}"
                    );
                }
            }
        }
        // −3.01 dB at the cut-off in one pass, −6.02 dB forward and backward (the square).
        let at = gain_db(&c, fc, rate);
        assert!((at + 3.0103).abs() < 0.01, "{at}");
        assert!((2.0 * at + 6.0206).abs() < 0.02);
    }
    assert!(lowpass(100.0, 60.0).is_err(), "above Nyquist");
    assert!(lowpass(100.0, -1.0).is_err());
}

#[test]
fn steady_start_passes_a_constant_unchanged_and_gaps_stay_gaps() {
    let mut f = Causal::new(lowpass(100.0, 6.0).unwrap());
    for _ in 0..50 {
        let y = f.run(Some([1000.0, -5.0, 20.0])).unwrap();
        assert!(
            (y[0] - 1000.0).abs() < 1e-2 && (y[1] + 5.0).abs() < 1e-4,
            "{y:?}"
        );
    }
    assert_eq!(f.run(None), None);
    assert_eq!(f.run(Some([f32::NAN, 0.0, 0.0])), None);
    // After the gap the filter restarts at the new value: no step from the old one.
    let y = f.run(Some([0.0, 0.0, 0.0])).unwrap();
    assert!(y.iter().all(|v| v.abs() < 1e-4), "{y:?}");
}

/// A 4-marker segment: marker 3 wobbles `wobble` mm along x, the rest are rigid.
fn wobbly(frames: usize, wobble: f32) -> (Model<5>, [[Option<[f32; 3]>; 5]; 64]) {
    let mut m = Model::<5>::blank(5, frames as u32);
    m.segment_of = [0, 0, 0, 0, 1];
    m.segments
        .push(Segment {
            seed: 0,
            parent: None,
            extended: heapless::Vec::new(),
            size: 4,
            confidence: None,
            merge_ratio: None,
        })
        .unwrap();
    let mut out = [[None; 5]; 64];
    for (t, f) in out.iter_mut().enumerate() {
        let w = if t % 2 == 0 { wobble } else { -wobble };
        *f = [
            Some([0.0, 0.0, 0.0]),
            Some([100.0, 0.0, 0.0]),
            Some([0.0, 100.0, 0.0]),
            Some([100.0 + w, 100.0, 0.0]),
            Some([500.0, 0.0, 0.0]),
        ];
    }
    (m, out)
}

#[test]
fn rigidity_is_the_mean_sibling_distance_variance() {
    let (model, frames) = wobbly(64, 2.0);
    let mut sums = [Welford::default(); 10];
    let mut r = Rigidity::new(&model, &mut sums).unwrap();
    for f in &frames {
        r.push_frame(f).unwrap();
    }
    // Marker 3's distances: to 2 (along x) swings ±2 mm, variance 4; to 1 (along y) it
    // changes by w²/200 only, and to 0 by about w/√2: variance 2. Mean of (≈2, ≈0, 4).
    let v3 = r.variance(3).unwrap();
    let d = |w: f32| libm::sqrtf((100.0 + w) * (100.0 + w) + 100.0 * 100.0);
    let half = (d(2.0) - d(-2.0)) / 2.0;
    let want = (half * half + 4.0) / 3.0;
    assert!((v3 - want).abs() < 0.01, "{v3} vs {want}");
    // Marker 0 sees marker 3 move by about w/√2 only: less variance than marker 3 itself.
    assert!(r.variance(0).unwrap() < v3);
    // Marker 4 has no sibling.
    assert_eq!(r.variance(4), None);
    assert_eq!(r.variance(9), None);
    assert!(r.push_frame(&frames[0][..4]).is_err());
}

#[test]
fn cutoffs_run_from_the_most_to_the_least_rigid() {
    let v = [Some(1.0), Some(3.0), Some(5.0), None];
    let mut out = [0.0; 4];
    cutoffs(&v, 100.0, Cutoffs::DEFAULT, &mut out).unwrap();
    assert_eq!(out, [12.0, 8.0, 4.0, 8.0]);
    // Clamped below 0.45 × rate: at 20 Hz no cut-off passes 9 Hz.
    cutoffs(&v, 20.0, Cutoffs::DEFAULT, &mut out).unwrap();
    assert_eq!(out, [9.0, 6.5, 4.0, 6.5]);
    let bad = Cutoffs {
        min: 12.0,
        max: 4.0,
    };
    assert!(cutoffs(&v, 100.0, bad, &mut out).is_err());
    assert!(cutoffs(&v, 0.0, Cutoffs::DEFAULT, &mut out).is_err());
}

#[test]
fn a_marker_filter_is_small() {
    // Three biquads (each with its coefficients, as the crate keeps them) and a flag:
    // 108 B a marker, 6.9 KB for 64 markers (docs/embedded.md).
    assert_eq!(core::mem::size_of::<Causal>(), 108);
}
