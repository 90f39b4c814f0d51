//! The firmware under QEMU, end to end: every fixture streamed to the device over its UART
//! gives the model `fbm replay` writes, byte for byte, and the device's static storage is
//! what `fbm budget` says. Needs `qemu-system-arm` and the thumbv7em-none-eabihf target
//! (CI installs both); elsewhere it skips with a notice, but never under CI.

use std::path::PathBuf;
use std::process::Command;

mod common;
use common::{fbm, fixture, tmp};

/// The firmware image, or `None` (with a notice) where QEMU or the target is missing.
fn firmware() -> Option<PathBuf> {
    let ci = common::under_ci();
    let qemu = Command::new("qemu-system-arm").arg("--version").output();
    if qemu.is_err() && !ci {
        eprintln!("NOTICE: qemu-system-arm not installed; device tests skipped (apt-get install qemu-system-arm)");
        return None;
    }
    match fbm::device::qemu::build_firmware() {
        Ok(elf) => Some(elf),
        Err(e) if !ci => {
            eprintln!("NOTICE: firmware not built ({e:#}); device tests skipped");
            None
        }
        Err(e) => panic!("building the firmware failed under CI: {e:#}"),
    }
}

#[test]
fn every_fixture_through_the_firmware_equals_the_replay_byte_for_byte() {
    let Some(elf) = firmware() else { return };
    let budget: serde_json::Value =
        serde_json::from_slice(&fbm(&["budget", "--markers", "64"]).stdout).unwrap();
    let want_static = ["pair_table_bytes", "ranges_bytes", "scratch_bytes"]
        .map(|k| budget[k].as_u64().unwrap())
        .iter()
        .sum::<u64>();
    let names: [&'static str; 3] = ["human.trc", "quadruped.trc", "arm.trc"];
    let runs: Vec<_> = names
        .into_iter()
        .map(|name| {
            let elf = elf.clone();
            std::thread::spawn(move || {
                let file = fixture(name);
                let (dev, rep) = (
                    tmp(&format!("{name}.device.json")),
                    tmp(&format!("{name}.replay.json")),
                );
                let s = fbm(&[
                    "stream",
                    file.to_str().unwrap(),
                    "--qemu",
                    "--firmware",
                    elf.to_str().unwrap(),
                    "-o",
                    dev.to_str().unwrap(),
                ]);
                let r = fbm(&[
                    "replay",
                    file.to_str().unwrap(),
                    "-o",
                    rep.to_str().unwrap(),
                ]);
                (name, s, r, dev, rep)
            })
        })
        .collect();
    for run in runs {
        let (name, s, r, dev, rep) = run.join().unwrap();
        assert!(
            s.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&s.stderr)
        );
        assert!(
            r.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let (d, p) = (std::fs::read(&dev).unwrap(), std::fs::read(&rep).unwrap());
        assert!(
            d == p,
            "{name}: the device's model differs from the replay's"
        );
        // And both equal the reviewed golden streaming model.
        let golden = std::fs::read(fixture(&format!("{name}.streaming.json"))).unwrap();
        assert!(
            d == golden,
            "{name}: the device's model differs from the golden file"
        );
        let out = String::from_utf8_lossy(&s.stdout);
        let frames = fbm::formats::read_recording(&fixture(name))
            .unwrap()
            .frames();
        assert!(out.contains(&format!("device: {frames} frames")), "{out}");
        assert!(
            out.contains(&format!("static storage {want_static} B")),
            "{out}"
        );
        assert!(out.contains("the device saw 0 corrupt"), "{out}");
        eprintln!(
            "{name}: device model identical to the replay ({} bytes)",
            d.len()
        );
    }
}

/// The pair storage as the linker laid it out in the image (the sizes of the three static
/// tables in its symbol table), against the budget `fbm budget` computes from the core's types:
/// two independent figures of the same bytes.
#[test]
fn the_linked_pair_storage_is_the_budget() {
    use object::{Object, ObjectSymbol};
    let Some(elf) = firmware() else { return };
    let bytes = std::fs::read(&elf).unwrap();
    let file = object::File::parse(&*bytes).unwrap();
    let size_of = |name: &str| -> u64 {
        let found: Vec<u64> = file
            .symbols()
            .filter(|s| s.name().is_ok_and(|n| n.contains(name)))
            .map(|s| s.size())
            .collect();
        assert_eq!(found.len(), 1, "{name}: {found:?}");
        found[0]
    };
    let linked = ["PAIR_TABLE", "RANGES"].map(size_of);
    let budget: serde_json::Value =
        serde_json::from_slice(&fbm(&["budget", "--markers", "64"]).stdout).unwrap();
    let pairs = budget["pairs"].as_u64().unwrap();
    assert_eq!(pairs, 64 * 63 / 2);
    assert_eq!(linked[0], budget["pair_table_bytes"].as_u64().unwrap());
    assert_eq!(linked[1], budget["ranges_bytes"].as_u64().unwrap());
    assert_eq!(budget["scratch_bytes"], 0);
    eprintln!("linked pair storage {linked:?} B for {pairs} pairs, as the budget says");
}

#[test]
fn a_missing_firmware_image_is_a_clear_error() {
    let out = tmp("never.json");
    let r = fbm(&[
        "stream",
        fixture("arm.trc").to_str().unwrap(),
        "--qemu",
        "--firmware",
        "/nonexistent/firmware.elf",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("/nonexistent/firmware.elf") && e.contains("no firmware image"),
        "{e}"
    );
    assert!(!out.exists());
}

/// QEMU with UART0 on a pseudo-terminal, paused until `cont` on its QMP socket (bytes the
/// guest sends before the terminal is opened are lost): the path of a real serial device.
#[test]
fn a_serial_port_session_equals_the_replay() {
    use std::io::{BufRead, BufReader, Read, Write};
    let Some(elf) = firmware() else { return };
    let qmp = tmp("qmp.sock");
    let _ = std::fs::remove_file(&qmp);
    let mut qemu = Command::new("qemu-system-arm")
        .args(fbm::device::qemu::BOARD_ARGS)
        .args(["-serial", "pty", "-S"])
        .arg("-qmp")
        .arg(format!("unix:{},server=on,wait=off", qmp.display()))
        .arg("-kernel")
        .arg(&elf)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("qemu starts");
    // "char device redirected to /dev/pts/N (label serial0)" on stdout.
    let mut lines = BufReader::new(qemu.stdout.take().unwrap()).lines();
    let pty = lines
        .by_ref()
        .map_while(Result::ok)
        .find_map(|l| {
            l.split("redirected to ")
                .nth(1)
                .and_then(|r| r.split(' ').next())
                .map(str::to_string)
        })
        .expect("QEMU names its pty");
    let file = fixture("arm.trc");
    let dev = tmp("arm.serial.json");
    let host = {
        let (pty, file, dev) = (pty.clone(), file.clone(), dev.clone());
        std::thread::spawn(move || {
            fbm(&[
                "stream",
                file.to_str().unwrap(),
                "--port",
                &pty,
                "-o",
                dev.to_str().unwrap(),
            ])
        })
    };
    // Let fbm open the terminal, then start the guest.
    std::thread::sleep(std::time::Duration::from_millis(700));
    let mut q = std::os::unix::net::UnixStream::connect(&qmp).expect("QMP socket");
    let mut greeting = [0u8; 4096];
    let _ = q.read(&mut greeting);
    q.write_all(b"{\"execute\":\"qmp_capabilities\"}\n")
        .unwrap();
    let _ = q.read(&mut greeting);
    q.write_all(b"{\"execute\":\"cont\"}\n").unwrap();
    let s = host.join().unwrap();
    let _ = qemu.kill();
    let _ = qemu.wait();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    assert!(
        std::fs::read(&dev).unwrap() == replay_bytes(&file),
        "serial model differs from the replay"
    );
}

/// The model `fbm replay` writes for `file`: what a device's must equal byte for byte.
fn replay_bytes(file: &std::path::Path) -> Vec<u8> {
    let name = file.file_name().unwrap().to_string_lossy();
    let rep = tmp(&format!("{name}.replay-reference.json"));
    let r = fbm(&[
        "replay",
        file.to_str().unwrap(),
        "-o",
        rep.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    std::fs::read(&rep).unwrap()
}

#[test]
fn a_missing_serial_port_is_a_clear_error() {
    let out = tmp("never-serial.json");
    let r = fbm(&[
        "stream",
        fixture("arm.trc").to_str().unwrap(),
        "--port",
        "/dev/nonexistent-tty",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("/dev/nonexistent-tty") && e.contains("cannot open the serial port"),
        "{e}"
    );
    assert!(!out.exists());
}

#[test]
fn a_shared_cargo_target_dir_does_not_lose_the_firmware() {
    // Lab machines and CI runners often set CARGO_TARGET_DIR; `--qemu` must still find the
    // image it builds.
    let Some(_) = firmware() else { return };
    let dev = tmp("arm.shared.device.json");
    let file = fixture("arm.trc");
    let shared = tmp("shared-target");
    let s = Command::new(env!("CARGO_BIN_EXE_fbm"))
        .args([
            "stream",
            file.to_str().unwrap(),
            "--qemu",
            "-o",
            dev.to_str().unwrap(),
        ])
        .env("CARGO_TARGET_DIR", &shared)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    assert_eq!(std::fs::read(&dev).unwrap(), replay_bytes(&file));
    // The image was built where fbm looks for it, not into the shared folder (where an old
    // image in the default place would have been run instead of the current one).
    assert!(!shared.join("thumbv7em-none-eabihf").exists());
}

/// An Arm ELF that loads 16 zero bytes at address 0: a vector table with no reset handler,
/// on which the guest locks up at once.
fn lockup_elf() -> Vec<u8> {
    let mut b = vec![0u8; 84];
    b[..4].copy_from_slice(b"\x7fELF");
    b[4] = 1;
    b[5] = 1;
    b[6] = 1;
    b[16..18].copy_from_slice(&2u16.to_le_bytes());
    b[18..20].copy_from_slice(&40u16.to_le_bytes());
    b[20..24].copy_from_slice(&1u32.to_le_bytes());
    b[28..32].copy_from_slice(&52u32.to_le_bytes());
    b[40..42].copy_from_slice(&52u16.to_le_bytes());
    b[42..44].copy_from_slice(&32u16.to_le_bytes());
    b[44..46].copy_from_slice(&1u16.to_le_bytes());
    b[52..56].copy_from_slice(&1u32.to_le_bytes());
    b[56..60].copy_from_slice(&84u32.to_le_bytes());
    b[68..72].copy_from_slice(&16u32.to_le_bytes());
    b[72..76].copy_from_slice(&16u32.to_le_bytes());
    b[76..80].copy_from_slice(&5u32.to_le_bytes());
    b.extend([0u8; 16]);
    b
}

/// Issue 26: a bad image said "Connection reset by peer". A truncated image is refused
/// before QEMU starts; one that loads but locks the guest up is reported with QEMU's words.
#[test]
fn a_bad_firmware_image_is_named_not_a_reset_connection() {
    let Some(elf) = firmware() else { return };
    let f = fixture("arm.trc");
    let whole = std::fs::read(&elf).unwrap();
    let cut = tmp("truncated-firmware.elf");
    // Cut within its code (what a copy that stopped early leaves; the tail is debug info).
    std::fs::write(&cut, &whole[..2000]).unwrap();
    let r = fbm(&[
        "stream",
        f.to_str().unwrap(),
        "--qemu",
        "--firmware",
        cut.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && e.contains("truncated-firmware.elf: truncated ELF image"),
        "{e}"
    );
    let lock = tmp("lockup.elf");
    std::fs::write(&lock, lockup_elf()).unwrap();
    let r = fbm(&[
        "stream",
        f.to_str().unwrap(),
        "--qemu",
        "--firmware",
        lock.to_str().unwrap(),
        "-q",
    ]);
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success(), "{e}");
    assert!(
        e.contains("qemu-system-arm stopped") && e.contains("lockup.elf"),
        "{e}"
    );
    assert!(!e.contains("Connection reset"), "{e}");
}
