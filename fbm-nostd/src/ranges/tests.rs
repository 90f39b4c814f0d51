use super::*;
use crate::params::Levels;

extern crate std;
use std::vec::Vec;

/// Deterministic test stream: a sum of incommensurate sines plus a hashed jitter.
fn stream(n: usize, seed: u32) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let t = i as f32;
            let h = (i as u32 ^ seed).wrapping_mul(2_654_435_761) >> 8;
            let u = h as f32 / (1u32 << 24) as f32;
            100.0 + 7.0 * libm::sinf(t * 0.013) + 3.0 * libm::sinf(t * 0.17 + seed as f32) + 2.0 * u
        })
        .collect()
}

fn sorted_percentile(v: &[f32], p: f32) -> f32 {
    let mut s = v.to_vec();
    s.sort_by(f32::total_cmp);
    percentile_type7(s.len() as u32, p, |i| s[i as usize])
}

/// Independent type-7 percentile in f64, straight from the definition.
fn numpy_percentile(v: &[f32], p: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().map(|&x| x as f64).collect();
    s.sort_by(f64::total_cmp);
    let h = (s.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    if i + 1 >= s.len() {
        return s[i];
    }
    s[i] + (h - i as f64) * (s[i + 1] - s[i])
}

#[test]
fn type7_matches_definition() {
    let v = stream(777, 3);
    for p in [0.0, 0.005, 0.01, 0.25, 0.5, 0.99, 0.995, 1.0] {
        let a = sorted_percentile(&v, p) as f64;
        let b = numpy_percentile(&v, p as f64);
        assert!((a - b).abs() < 1e-4, "p={p}: {a} vs {b}");
    }
}

#[test]
fn exact_while_tails_fit() {
    let levels = Levels {
        lo: 0.005,
        hi: 0.995,
    };
    let cfg = QuantileConfig::new(levels);
    assert_eq!(cfg.exact_max(), 1152);
    let v = stream(1151, 9);
    let mut q = Tails::new();
    for (i, &x) in v.iter().enumerate() {
        q.push(&cfg, x);
        let n = i + 1;
        if n % 37 == 0 || n == 1151 || n < 30 || (380..390).contains(&n) {
            let (lo, hi) = q.estimate(&cfg).unwrap();
            let w = &v[..n];
            let span = w.iter().cloned().fold(f32::MIN, f32::max)
                - w.iter().cloned().fold(f32::MAX, f32::min);
            // Held values are 16-bit fractions of [min, max], re-quantised when the span
            // grows: a few quanta of span / 65 535 at most.
            let tol = span / 8192.0 + 1e-5;
            assert!(
                (lo - sorted_percentile(w, 0.005)).abs() <= tol,
                "lo at n={n}"
            );
            assert!(
                (hi - sorted_percentile(w, 0.995)).abs() <= tol,
                "hi at n={n}"
            );
        }
    }
}

#[test]
fn cosine_levels_exact_below_576() {
    let cfg = QuantileConfig::new(Levels { lo: 0.01, hi: 0.99 });
    assert_eq!(cfg.exact_max(), 576);
}

#[test]
fn tails_track_sorted_percentiles_on_long_streams() {
    let levels = Levels {
        lo: 0.005,
        hi: 0.995,
    };
    let cfg = QuantileConfig::new(levels);
    let base = p2::QuantileConfig::new(levels);
    for seed in 0..8 {
        let v = stream(20_000, seed);
        let mut q = Tails::new();
        let mut b = p2::DualQuantile::new();
        for &x in &v {
            q.push(&cfg, x);
            b.push(&base, x);
        }
        let (lo, hi) = q.estimate(&cfg).unwrap();
        let (blo, bhi) = b.estimate(&base).unwrap();
        let base_err = ((bhi - blo) - (hi - lo)).abs() / (bhi - blo);
        assert!(base_err < 0.03, "seed {seed}: {base_err} from the baseline");
        let (elo, ehi) = (
            numpy_percentile(&v, 0.005) as f32,
            numpy_percentile(&v, 0.995) as f32,
        );
        let range_err = ((hi - lo) - (ehi - elo)).abs() / (ehi - elo);
        assert!(range_err < 0.03, "seed {seed}: range error {range_err}");
        assert!(lo >= v.iter().cloned().fold(f32::MAX, f32::min));
    }
}

/// A still rest pose, then motion: the upper tail of a rigid pair's coherence is set by
/// the first tenth of the stream (the case that decides the estimator's layout).
fn rest_then_motion(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let h = (i as u32).wrapping_mul(2_654_435_761) >> 8;
            let u = h as f32 / (1u32 << 24) as f32;
            if i < n / 10 {
                2.0 + 4.0 * u
            } else {
                0.6 * u * u + 0.2 * libm::sinf(i as f32 * 0.01).abs()
            }
        })
        .collect()
}

#[test]
fn tails_follow_a_drifting_stream() {
    let levels = Levels { lo: 0.01, hi: 0.99 };
    let cfg = QuantileConfig::new(levels);
    for n in [600, 2_000, 10_000, 40_000] {
        let v = rest_then_motion(n);
        let mut q = Tails::new();
        v.iter().for_each(|&x| q.push(&cfg, x));
        let (lo, hi) = q.estimate(&cfg).unwrap();
        let (elo, ehi) = (numpy_percentile(&v, 0.01), numpy_percentile(&v, 0.99));
        let err = ((hi - lo) as f64 - (ehi - elo)).abs() / (ehi - elo);
        assert!(
            err < 0.03,
            "n {n}: range {} vs exact {}",
            hi - lo,
            ehi - elo
        );
    }
}

#[test]
fn tails_handle_constant_negative_and_tied_streams() {
    let cfg = QuantileConfig::new(Levels {
        lo: 0.005,
        hi: 0.995,
    });
    let mut c = Tails::new();
    let mut neg = Tails::new();
    let mut tied = Tails::new();
    for i in 0..5_000u32 {
        c.push(&cfg, 3.5);
        neg.push(&cfg, -1000.0 + (i % 97) as f32);
        tied.push(&cfg, (i % 3) as f32);
    }
    assert_eq!(c.estimate(&cfg), Some((3.5, 3.5)));
    let (lo, hi) = neg.estimate(&cfg).unwrap();
    assert!(
        (lo + 1000.0).abs() < 1.0 && (hi + 904.0).abs() < 1.0,
        "{lo} {hi}"
    );
    let (lo, hi) = tied.estimate(&cfg).unwrap();
    assert!(lo.abs() < 0.05 && (hi - 2.0).abs() < 0.05, "{lo} {hi}");
    assert_eq!(c.count(), 5_000);
}

#[test]
fn samples_skip_missing_and_zero_gradients() {
    let a0 = MarkerSample::next(&MarkerSample::MISSING, Some([0.0, 0.0, 0.0]));
    assert!(a0.present && !a0.moving);
    let a1 = MarkerSample::next(&a0, Some([3.0, 4.0, 0.0]));
    assert!(a1.moving);
    assert_eq!(a1.len, 5.0);
    let still = MarkerSample::next(&a1, Some([3.0, 4.0, 0.0]));
    assert!(
        still.present && !still.moving,
        "zero displacement has no direction"
    );
    let nan = MarkerSample::next(&a1, Some([f32::NAN, 0.0, 0.0]));
    assert!(!nan.present);
    let b1 = MarkerSample::next(&MarkerSample::MISSING, Some([3.0, 4.0, 12.0]));
    assert_eq!(distance(&a1, &b1), Some(12.0));
    assert_eq!(cosine(&a1, &b1), None, "b has no gradient");
    // Opposite gradients of lengths 2 and 4: w = 3, 1 - cos = 2.
    let p = MarkerSample {
        grad: [2.0, 0.0, 0.0],
        len: 2.0,
        present: true,
        tracked: true,
        moving: true,
        pos: [0.0; 3],
    };
    let q = MarkerSample {
        grad: [-4.0, 0.0, 0.0],
        len: 4.0,
        ..p
    };
    assert_eq!(cosine(&p, &q), Some(6.0));
}

#[test]
fn chunked_updates_are_bit_identical() {
    for stride in [1u8, 3] {
        chunked_run(stride);
    }
}

/// Every chunking gives the whole table's bits; with `stride`, pair k takes exactly the
/// frames f with (k + f) % stride == 0.
fn chunked_run(stride: u8) {
    let m = 7;
    let cfg = RangeConfig::new(&Params {
        stride,
        ..Params::default()
    });
    let mut taken = [0u32; 21];
    let mut whole = [PairState::EMPTY; 21];
    let mut split = [PairState::EMPTY; 21];
    let mut prev = [MarkerSample::MISSING; 7];
    for f in 0..1500 {
        let mut cur = [MarkerSample::MISSING; 7];
        for k in 0..m {
            let t = f as f32 * 0.05 + k as f32;
            let pos = (f + k) % 11 != 0;
            let p = [
                libm::sinf(t) * 10.0 * k as f32,
                libm::cosf(t * 1.3),
                k as f32 * 3.0,
            ];
            cur[k] = MarkerSample::next(&prev[k], pos.then_some(p));
        }
        for (k, t) in taken.iter_mut().enumerate() {
            let (a, b) = crate::pair_at(m, k);
            let both = cur[a].present && cur[b].present;
            *t += (both && (k + f).is_multiple_of(stride as usize)) as u32;
        }
        update_pairs(&cfg, &cur, &mut whole, 0, f as u32);
        let (x, y) = split.split_at_mut(8);
        update_pairs(&cfg, &cur, x, 0, f as u32);
        let (y1, y2) = y.split_at_mut(5);
        update_pairs(&cfg, &cur, y1, 8, f as u32);
        update_pairs(&cfg, &cur, y2, 13, f as u32);
        prev = cur;
    }
    assert_eq!(whole, split);
    let counts: Vec<u32> = whole.iter().map(|s| s.e.count()).collect();
    assert_eq!(counts, taken);
}

#[test]
fn pair_state_fits_budget() {
    assert_eq!(core::mem::size_of::<PairState>(), 112);
}
