//! `--features bench`: times the streaming update on frames made on the device (no UART),
//! for quick measurements under `qemu-system-arm -icount shift=0` (1 instruction = 1 ns):
//!
//! ```sh
//! FBM_MARKERS=53 cargo build --release --features bench --target thumbv7em-none-eabihf
//! qemu-system-arm -machine mps2-an386 -nographic -icount shift=0 \
//!   -semihosting-config enable=on,target=native -kernel target/…/firmware-example
//! ```
//!
//! The recording is a generated rig of `MARKERS` markers on 15 segments, a still rest pose
//! for its first 300 frames, then motion; the figures of record come from `fbm stream
//! --qemu --icount` on the fixtures (docs/embedded.md).

use crate::MARKERS;
use cortex_m_semihosting::hprintln;
use fbm_nostd::engine::{Engine, Storage};
use fbm_nostd::params::Params;
use fbm_nostd::ranges::{QuantileConfig, Tails};
use fbm_nostd::wire::device::Clock;

/// Frames timed.
const FRAMES: u32 = 5_000;

/// A deterministic uniform number in [-1, 1) from a counter.
fn noise(i: u32) -> f32 {
    let h = i.wrapping_mul(2_654_435_761) ^ (i >> 13);
    let h = h.wrapping_mul(2_246_822_519);
    (h >> 8) as f32 / (1u32 << 23) as f32 - 1.0
}

/// Marker `k`'s position in frame `f` (mm): 15 rigid segments moving and turning.
fn position(k: usize, f: u32) -> [f32; 3] {
    let s = (k % 15) as f32;
    let t = if f < 300 {
        0.0
    } else {
        (f - 300) as f32 * 0.01
    };
    let turn = 0.6 * libm::sinf(t * (0.7 + 0.05 * s));
    let (sin, cos) = (libm::sinf(turn), libm::cosf(turn));
    let (ox, oy, oz) = (
        40.0 + 7.0 * (k / 15) as f32,
        15.0 * (k / 15) as f32,
        5.0 * s,
    );
    let c = [
        300.0 * s + 80.0 * libm::sinf(t * 0.3 + s),
        200.0 * libm::cosf(t * 0.2 + 0.5 * s),
        900.0 + 40.0 * libm::sinf(t * 0.5),
    ];
    let n = |a: u32| noise(f * 311 + k as u32 * 7 + a);
    [
        c[0] + cos * ox - sin * oy + n(0),
        c[1] + sin * ox + cos * oy + n(1),
        c[2] + oz + n(2),
    ]
}

/// Instructions per push of one estimator fed `x(i)` for `n` samples after a uniform warm-up.
fn per_push<C: Clock>(clock: &C, n: u32, x: impl Fn(u32) -> f32) -> u64 {
    let cfg = QuantileConfig::new(Params::default().levels_e);
    let mut q = Tails::new();
    for i in 0..6_000 {
        q.push(&cfg, 50.0 + 50.0 * noise(i));
    }
    let t0 = clock.now();
    for i in 0..n {
        q.push(&cfg, core::hint::black_box(x(i)));
    }
    let t = clock.since(t0);
    core::hint::black_box(q);
    t * 40 * 100 / n as u64
}

/// Cost of each path of the estimator's push, in hundredths of an instruction.
fn paths<C: Clock>(clock: &C) {
    let inside = per_push(clock, 32_000, |_| 50.0);
    let tails = per_push(clock, 32_000, |i| if i % 2 == 0 { 0.4 } else { 99.6 });
    let show = |what: &str, v: u64| {
        hprintln!(
            "bench: {}: {}.{:02} instructions per push",
            what,
            v / 100,
            v % 100
        )
    };
    show("inside the hot interval (1 in 32 a tick)", inside);
    show("every sample in a tail (1 in 32 a tick)", tails);
}

/// Runs the timing and prints instructions per pair-frame, with 10 % of the samples missing
/// and with none (every pair's count then ticks on the same frames: the slowest frame).
pub fn run<C: Clock>(storage: Storage<'_>, clock: &C) {
    paths(clock);
    let Storage { pairs, ranges } = storage;
    for missing in [0.1f32, 0.0] {
        let storage = Storage {
            pairs: &mut *pairs,
            ranges: &mut *ranges,
        };
        if !frames(storage, clock, missing) {
            return;
        }
    }
}

/// One timed recording with the share `missing` of samples missing; false on a failure.
fn frames<C: Clock>(storage: Storage<'_>, clock: &C, missing: f32) -> bool {
    let m = MARKERS;
    let Ok(mut engine) = Engine::<MARKERS>::new(Params::default(), m, storage) else {
        hprintln!("bench: the engine refused the storage");
        return false;
    };
    let Ok(mut tracker) =
        fbm_nostd::steady::Tracker::<MARKERS>::new(m, Params::default().min_visibility)
    else {
        return false;
    };
    let mut frame = [None; MARKERS];
    let (mut ticks, mut pass_ticks) = (0u64, 0u64);
    // The slowest frame once the estimators are in their late phase.
    let mut slowest = 0u64;
    let cut = 2.0 * missing - 1.0;
    for f in 0..FRAMES {
        for (k, slot) in frame.iter_mut().enumerate().take(m) {
            *slot = (noise(f * 977 + k as u32 * 131) >= cut).then(|| position(k, f));
        }
        let t0 = clock.now();
        let _ = core::hint::black_box(tracker.push(&frame[..m]));
        pass_ticks += clock.since(t0);
        let t0 = clock.now();
        if engine.push_frame(&frame[..m]).is_err() {
            hprintln!("bench: push_frame failed at frame {}", f);
            return false;
        }
        let t = clock.since(t0);
        ticks += t;
        if f >= 2_000 {
            slowest = slowest.max(t);
        }
    }
    let pair_frames = FRAMES as u64 * fbm_nostd::pairs(m) as u64;
    // SysTick counts the board's 25 MHz: 40 ns, 40 instructions under -icount shift=0.
    let per = ticks * 40 * 100 / pair_frames;
    let pass = pass_ticks * 40 * 100 / pair_frames;
    let pct = (missing * 100.0) as u32;
    hprintln!(
        "bench: {} markers, {} frames, {} % missing: {}.{:02} instructions per pair-frame (push_frame), of which the marker pass {}.{:02}",
        m,
        FRAMES,
        pct,
        per / 100,
        per % 100,
        pass / 100,
        pass % 100
    );
    hprintln!(
        "bench: the slowest frame after frame 2 000: {} instructions (the mean frame: {})",
        slowest * 40,
        ticks * 40 / FRAMES as u64
    );
    true
}
