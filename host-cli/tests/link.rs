//! Link robustness: a session between the host and the core's device session (in this
//! process), with bytes flipped, dropped or duplicated on the wire in either direction.
//! Whatever happens, the host returns the replay's model or a clear error, never another
//! model.

use fbm::device::loopback::Loopback;
use fbm::device::session::{self, Link};
use fbm::formats::read_recording;
use fbm::infer::pipeline;
use fbm::infer::settings::Settings;
use fbm_nostd::Params;
use std::path::Path;
use std::time::Duration;

/// What to do to the byte at a position of one direction's stream.
#[derive(Clone, Copy, Debug)]
enum Harm {
    Flip(u8),
    Drop,
    Twice,
}

/// A link that harms chosen bytes: positions count the bytes of each direction from 0.
struct Faulty {
    inner: Loopback,
    to_device: Vec<(usize, Harm)>,
    from_device: Vec<(usize, Harm)>,
    sent: usize,
    received: usize,
}

fn harm(bytes: &[u8], start: usize, plan: &[(usize, Harm)]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len() + 4);
    for (i, &b) in bytes.iter().enumerate() {
        match plan.iter().find(|(at, _)| *at == start + i).map(|p| p.1) {
            Some(Harm::Flip(x)) => out.push(b ^ x),
            Some(Harm::Drop) => {}
            Some(Harm::Twice) => out.extend([b, b]),
            None => out.push(b),
        }
    }
    out
}

impl Link for Faulty {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        let b = harm(bytes, self.sent, &self.to_device);
        self.sent += bytes.len();
        self.inner.send(&b)
    }

    fn recv(&mut self, buf: &mut [u8], wait: Duration) -> std::io::Result<usize> {
        let mut raw = vec![0u8; buf.len() / 2];
        let n = self.inner.recv(&mut raw, wait)?;
        let b = harm(&raw[..n], self.received, &self.from_device);
        self.received += n;
        buf[..b.len()].copy_from_slice(&b);
        Ok(b.len())
    }
}

fn fixture(name: &str) -> fbm::recording::Recording {
    read_recording(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fixtures")
            .join(name),
    )
    .unwrap()
}

fn params(rec: &fbm::recording::Recording) -> Params {
    Settings::default().params(rec).unwrap()
}

fn session(
    name: &str,
    to_device: Vec<(usize, Harm)>,
    from_device: Vec<(usize, Harm)>,
) -> fbm::error::Result<session::Session> {
    let rec = fixture(name);
    let mut link = Faulty {
        inner: Loopback::new(),
        to_device,
        from_device,
        sent: 0,
        received: 0,
    };
    session::run(
        &mut link,
        &rec,
        &params(&rec),
        Duration::from_millis(30),
        fbm::progress::QUIET,
    )
}

fn replay_model(name: &str) -> Box<pipeline::HostModel> {
    let rec = fixture(name);
    pipeline::replay(&rec, &params(&rec)).unwrap().model
}

#[test]
fn a_clean_session_returns_the_replay_model() {
    for name in ["arm.trc", "human.trc"] {
        let s = session(name, vec![], vec![]).unwrap();
        assert_eq!(s.model, replay_model(name), "{name}");
        assert_eq!(
            (s.resent, s.damaged, s.stats.corrupt, s.stats.nacks),
            (0, 0, 0, 0)
        );
        assert_eq!(s.stats.frames as usize, fixture(name).frames());
    }
}

#[test]
fn the_stride_travels_in_the_config_and_the_device_follows_it() {
    let rec = fixture("human.trc");
    let p = Params {
        stride: 4,
        ..params(&rec)
    };
    let want = pipeline::replay(&rec, &p).unwrap().model;
    let s = session::run(
        &mut Loopback::new(),
        &rec,
        &p,
        Duration::from_millis(30),
        fbm::progress::QUIET,
    )
    .unwrap();
    assert_eq!(s.model, want);
    assert_ne!(
        want,
        replay_model("human.trc"),
        "stride 4 takes other samples"
    );
}

#[test]
fn harmed_bytes_toward_the_device_are_detected_and_repaired() {
    let want = replay_model("arm.trc");
    // Positions inside the handshake, early frames, the middle and near End; every harm.
    let spots = [5usize, 60, 1_000, 20_011, 60_000, 95_000];
    for harm in [Harm::Flip(0x01), Harm::Flip(0xff), Harm::Drop, Harm::Twice] {
        let plan: Vec<(usize, Harm)> = spots.iter().map(|&p| (p, harm)).collect();
        let s = session("arm.trc", plan, vec![]).unwrap();
        assert_eq!(s.model, want, "{harm:?}");
        assert!(
            s.stats.corrupt + s.stats.nacks > 0,
            "{harm:?}: the harm went unnoticed"
        );
        assert!(s.resent > 0, "{harm:?}: nothing was sent again");
    }
}

#[test]
fn harmed_bytes_from_the_device_are_detected_and_the_model_asked_again() {
    let want = replay_model("arm.trc");
    for at in [3usize, 40, 200, 400, 700, 1_200] {
        for harm in [Harm::Flip(0x10), Harm::Drop, Harm::Twice] {
            let s = session("arm.trc", vec![], vec![(at, harm)]).unwrap();
            assert_eq!(s.model, want, "byte {at} {harm:?}");
        }
    }
}

#[test]
fn a_hopeless_link_fails_with_a_clear_error_and_no_model() {
    // Every 7th byte toward the device flipped: most packets die; the session must end in an
    // error that says so, or (if it gets through) with the right model, never another one.
    let plan: Vec<(usize, Harm)> = (0..400_000)
        .step_by(7)
        .map(|p| (p, Harm::Flip(0x20)))
        .collect();
    match session("arm.trc", plan, vec![]) {
        Ok(s) => assert_eq!(s.model, replay_model("arm.trc")),
        Err(e) => {
            let text = format!("{e:#}");
            assert!(
                text.contains("timeout") || text.contains("damaged"),
                "{text}"
            );
        }
    }
    // A silent device: a timeout, quickly.
    struct Silent;
    impl Link for Silent {
        fn send(&mut self, _: &[u8]) -> std::io::Result<()> {
            Ok(())
        }
        fn recv(&mut self, _: &mut [u8], _: Duration) -> std::io::Result<usize> {
            Ok(0)
        }
    }
    let rec = fixture("arm.trc");
    let e = session::run(
        &mut Silent,
        &rec,
        &params(&rec),
        Duration::from_millis(10),
        fbm::progress::QUIET,
    )
    .unwrap_err();
    assert!(e.to_string().contains("timeout"), "{e}");
}

#[test]
fn device_errors_reach_the_user_as_the_core_would_say_them() {
    // A recording that does not move: the device's NoMotion reads like a local run's error.
    let mut rec = fixture("arm.trc");
    let first: Vec<_> = rec.frame(0).to_vec();
    let m = rec.markers();
    for f in 0..rec.frames() {
        rec.samples[f * m..(f + 1) * m].copy_from_slice(&first);
    }
    let local = pipeline::replay(&rec, &params(&rec))
        .unwrap_err()
        .to_string();
    let e = session::run(
        &mut Loopback::new(),
        &rec,
        &params(&rec),
        Duration::from_millis(30),
        fbm::progress::QUIET,
    )
    .unwrap_err();
    assert!(
        local.contains(&e.to_string()) || e.to_string().contains("no motion"),
        "{e} vs {local}"
    );
}

/// The same core error reads the same whether it arose here or on the device: the device
/// sends the error whole and the host prints it with the core's own message.
#[test]
fn a_device_error_reads_as_the_local_error() {
    let still: Vec<Option<[f32; 3]>> = (0..200)
        .flat_map(|_| (0..6).map(|k| Some([100.0 * k as f32, 50.0 * (k % 2) as f32, 900.0])))
        .collect();
    let rec = fbm::recording::Recording::new(
        (0..6).map(|k| format!("M{k}")).collect(),
        100.0,
        still,
        fbm_nostd::params::SignedAxis::Z,
    );
    let p = params(&rec);
    let local = format!("{:#}", pipeline::replay(&rec, &p).unwrap_err());
    let device = format!(
        "{:#}",
        session::run(
            &mut Loopback::new(),
            &rec,
            &p,
            Duration::from_millis(30),
            fbm::progress::QUIET,
        )
        .unwrap_err()
    );
    println!("local: {local}\ndevice: {device}");
    assert!(
        local.starts_with("no motion") || local.contains("no pair"),
        "{local}"
    );
    assert_eq!(device, local);
}
