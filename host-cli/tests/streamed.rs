//! `fbm replay` on one C3D file reads it frame by frame (`prepare::stream`), never whole; the
//! model must be the one the in-memory reading gives (taken when a picture is asked for),
//! byte for byte, through a selection, spikes and a frame range.

mod common;
use common::{fbm, fixture, tmp};
use fbm::recording::Recording;
use fbm::study::synth::{generate, RigKind, SynthOptions};

fn replay_both(file: &str, extra: &[&str]) -> (Vec<u8>, Vec<u8>) {
    // Files of their own per call: the tests run in parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let (a, b) = (
        tmp(&format!("streamed{n}.json")),
        tmp(&format!("whole{n}.json")),
    );
    let run = |out: &std::path::Path, more: &[&str]| {
        let mut args = vec!["replay", file, "-o", out.to_str().unwrap()];
        args.extend(extra);
        args.extend(more);
        let r = fbm(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    };
    run(&a, &[]);
    let svg = tmp(&format!("whole{n}.svg"));
    run(&b, &["--picture", svg.to_str().unwrap()]);
    (std::fs::read(a).unwrap(), std::fs::read(b).unwrap())
}

#[test]
fn a_streamed_replay_equals_the_whole_reading() {
    let f = fixture("quadruped.c3d");
    let (s, w) = replay_both(f.to_str().unwrap(), &[]);
    assert_eq!(s, w);
    assert_eq!(
        s,
        std::fs::read(fixture("quadruped.c3d.streaming.json")).unwrap()
    );
    let (s, w) = replay_both(
        f.to_str().unwrap(),
        &["--frames", "101..700", "--exclude", "TAI*"],
    );
    assert_eq!(s, w);
}

#[test]
fn spikes_and_swaps_are_found_alike_when_streamed() {
    let (mut rec, _) = generate(&SynthOptions {
        rig: RigKind::Arm,
        frames: 1500,
        ..SynthOptions::default()
    });
    // Every 97th sample thrown 150 mm off for one frame.
    for (i, s) in rec.samples.iter_mut().enumerate() {
        if let (0, Some(p)) = (i % 97, s.as_mut()) {
            p[0] += 150.0;
        }
    }
    // And the first and last markers' labels swapped from frame 751 on.
    let m = rec.markers();
    for f in 750..rec.frames() {
        rec.samples.swap(f * m, f * m + m - 1);
    }
    let path = tmp("spiked.c3d");
    let rec: Recording = rec;
    std::fs::write(&path, fbm::formats::render_recording(&rec, &path).unwrap()).unwrap();
    let (s, w) = replay_both(path.to_str().unwrap(), &[]);
    assert_eq!(s, w);
    let text = String::from_utf8(s).unwrap();
    assert!(
        text.contains("single-frame spikes"),
        "the warning is in the model"
    );
    assert!(text.contains("exchange places at frame 751"), "{text}");
    let (s, w) = replay_both(path.to_str().unwrap(), &["--keep-spikes"]);
    assert_eq!(s, w);
    assert!(!String::from_utf8(s)
        .unwrap()
        .contains("single-frame spikes"));
}
