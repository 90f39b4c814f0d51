//! The firmware under QEMU (`fbm stream --qemu`): finds or builds the image, starts
//! `qemu-system-arm` on the mps2-an386 board with UART0 on a Unix socket, and connects.

use crate::bail;
use crate::error::{Context, Result};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// QEMU's board for the firmware: the Cortex-M4F mps2-an386, no display or monitor, and
/// semihosting on (without it the first semihosting call locks the core up).
pub const BOARD_ARGS: [&str; 10] = [
    "-machine",
    "mps2-an386",
    "-cpu",
    "cortex-m4",
    "-display",
    "none",
    "-monitor",
    "none",
    "-semihosting-config",
    "enable=on,target=native",
];

/// The firmware crate of this repository.
fn firmware_crate() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware-example")
}

/// Where `cargo build --release` in firmware-example/ puts the image.
pub fn default_firmware() -> PathBuf {
    firmware_crate().join("target/thumbv7em-none-eabihf/release/firmware-example")
}

/// Builds the firmware image (cargo keeps it up to date) and returns its path. The target
/// folder is given explicitly: with `CARGO_TARGET_DIR` set (a shared build cache) cargo would
/// otherwise put the image there, not where [`default_firmware`] looks.
pub fn build_firmware() -> Result<PathBuf> {
    let manifest = firmware_crate().join("Cargo.toml");
    if !manifest.exists() {
        bail!(
            Device,
            "{}: the firmware crate is not there; pass --firmware ELF",
            manifest.display()
        );
    }
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args([
            "build",
            "--release",
            "--quiet",
            "--target",
            "thumbv7em-none-eabihf",
            "--manifest-path",
        ])
        .arg(&manifest)
        .arg("--target-dir")
        .arg(firmware_crate().join("target"))
        .stdout(Stdio::null())
        .output()
        .context("cannot run cargo to build the firmware; pass --firmware ELF")?;
    if !out.status.success() {
        bail!(Device,
            "building the firmware failed (is the target installed? `rustup target add thumbv7em-none-eabihf`):\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(default_firmware())
}

/// A running QEMU and the socket of its UART0.
pub struct Qemu {
    child: Child,
    socket: PathBuf,
}

impl Qemu {
    /// Starts QEMU on `elf`; `icount` makes guest time count instructions (1 ns each).
    pub fn start(elf: &Path, icount: bool) -> Result<(Self, UnixStream)> {
        if !elf.exists() {
            bail!(
                Device,
                "{}: no firmware image there; build it or leave out --firmware",
                elf.display()
            );
        }
        check_firmware(elf)?;
        let socket =
            std::env::temp_dir().join(format!("fbm-uart-{}-{}.sock", std::process::id(), nonce()));
        let _ = std::fs::remove_file(&socket);
        let mut cmd = Command::new("qemu-system-arm");
        cmd.args(BOARD_ARGS)
            .arg("-chardev")
            .arg(format!(
                "socket,id=u0,path={},server=on,wait=on",
                socket.display()
            ))
            .args(["-serial", "chardev:u0", "-kernel"])
            .arg(elf)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        if icount {
            cmd.args(["-icount", "shift=0"]);
        }
        let child = cmd.spawn().map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => crate::err!(Device,
                "qemu-system-arm not found; install it (Debian/Ubuntu: apt-get install qemu-system-arm)"
            ),
            _ => crate::err!(Device, "cannot start qemu-system-arm: {e}"),
        })?;
        let mut q = Qemu { child, socket };
        let stream = q.connect()?;
        Ok((q, stream))
    }

    fn connect(&mut self) -> Result<UnixStream> {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            if let Ok(s) = UnixStream::connect(&self.socket) {
                s.set_read_timeout(Some(Duration::from_millis(50)))?;
                return Ok(s);
            }
            if let Some(status) = self.child.try_wait()? {
                bail!(
                    Device,
                    "qemu-system-arm exited ({status}) before its UART socket opened: {}",
                    self.stderr()
                );
            }
            if Instant::now() > deadline {
                bail!(
                    Device,
                    "timeout: qemu-system-arm did not open its UART socket within 10 s"
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// When QEMU has stopped by itself (the guest locked up, the image would not load):
    /// its exit status and what it printed, for the error the broken session then gives.
    pub fn exited(&mut self) -> Option<String> {
        let status = self.child.try_wait().ok().flatten().or_else(|| {
            // A session that failed on a closed socket: QEMU may be a moment from its exit.
            std::thread::sleep(Duration::from_millis(300));
            self.child.try_wait().ok().flatten()
        })?;
        let err = self.stderr();
        // Its own notice that it waits for the UART is no reason; the guest's fault is.
        let first: Vec<&str> = err
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.contains("waiting for connection"))
            .take(2)
            .collect();
        Some(format!(
            "qemu-system-arm stopped ({status}){}",
            if first.is_empty() {
                String::new()
            } else {
                format!(": {}", first.join(" / "))
            }
        ))
    }

    fn stderr(&mut self) -> String {
        use std::io::Read;
        let mut s = String::new();
        if let Some(e) = self.child.stderr.as_mut() {
            let _ = e.read_to_string(&mut s);
        }
        s.trim().to_string()
    }

    /// Waits up to `wait` for the guest to exit by itself, then stops it; the guest's exit
    /// status (0 when the firmware ended its session well) if it exited.
    pub fn finish(mut self, wait: Duration) -> Option<i32> {
        let deadline = Instant::now() + wait;
        while Instant::now() < deadline {
            if let Ok(Some(status)) = self.child.try_wait() {
                return status.code();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        None
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.socket);
    }
}

/// ELF `e_machine` of Arm.
const EM_ARM: u16 = 40;

/// Refuses an image QEMU would run as garbage (it loads any file it cannot read as an ELF
/// as raw bytes, and the guest locks up at once, which the host sees only as a reset
/// connection): not an ELF, an ELF of another machine or word size, or one cut short of its
/// loadable segments. Each message names the file and what to give instead.
pub fn check_firmware(elf: &Path) -> Result<()> {
    let name = elf.display();
    let bytes =
        std::fs::read(elf).with_context(|| format!("{name}: cannot read the firmware image"))?;
    let what = "give the ELF that cargo build --release builds in firmware-example/ (target thumbv7em-none-eabihf), or leave out --firmware to build it";
    if bytes.len() < 4 || &bytes[..4] != b"\x7fELF" {
        let start: String = bytes
            .iter()
            .take(8)
            .map(|&b| if b.is_ascii_graphic() { b as char } else { '.' })
            .collect();
        bail!(
            Device,
            "{name}: not an ELF firmware image ({} bytes, starting `{start}`); {what}",
            bytes.len()
        );
    }
    let u16_at = |i: usize| {
        bytes
            .get(i..i + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
    };
    let u32_at = |i: usize| {
        bytes
            .get(i..i + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let machine = u16_at(18);
    if bytes.get(4) != Some(&1) || bytes.get(5) != Some(&1) || machine != Some(EM_ARM) {
        bail!(
            Device,
            "{name}: an ELF for another machine (e_machine {}, {}-bit); the firmware runs on an Arm Cortex-M4: {what}",
            machine.map_or("?".into(), |m| m.to_string()),
            if bytes.get(4) == Some(&2) { 64 } else { 32 }
        );
    }
    let cut = |need: usize| {
        crate::err!(
            Device,
            "{name}: truncated ELF image ({} bytes; its program needs {need}): copy or build it again; {what}",
            bytes.len()
        )
    };
    let (Some(phoff), Some(phentsize), Some(phnum)) = (u32_at(28), u16_at(42), u16_at(44)) else {
        return Err(cut(52));
    };
    let mut loads = 0;
    for i in 0..phnum as usize {
        let at = phoff + i * phentsize as usize;
        let (Some(kind), Some(offset), Some(size)) = (u32_at(at), u32_at(at + 4), u32_at(at + 16))
        else {
            return Err(cut(at + 32));
        };
        // PT_LOAD: what is copied into the board's memory must be in the file.
        if kind == 1 {
            loads += 1;
            if offset + size > bytes.len() {
                return Err(cut(offset + size));
            }
        }
    }
    if loads == 0 {
        bail!(
            Device,
            "{name}: an Arm ELF with nothing to load (no PT_LOAD segment); {what}"
        );
    }
    Ok(())
}

/// A number that differs between calls in one process (socket names of parallel tests).
fn nonce() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal Arm ELF32 header with one PT_LOAD of `load` bytes at offset 84.
    fn elf(machine: u16, load: u32) -> Vec<u8> {
        let mut b = vec![0u8; 84];
        b[..4].copy_from_slice(b"\x7fELF");
        b[4] = 1;
        b[5] = 1;
        b[18..20].copy_from_slice(&machine.to_le_bytes());
        b[28..32].copy_from_slice(&52u32.to_le_bytes());
        b[42..44].copy_from_slice(&32u16.to_le_bytes());
        b[44..46].copy_from_slice(&1u16.to_le_bytes());
        b[52..56].copy_from_slice(&1u32.to_le_bytes());
        b[56..60].copy_from_slice(&84u32.to_le_bytes());
        b[68..72].copy_from_slice(&load.to_le_bytes());
        b.extend(std::iter::repeat_n(0, 16));
        b
    }

    #[test]
    fn an_image_qemu_would_run_as_garbage_is_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("fbm-elf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let check = |name: &str, bytes: &[u8]| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            check_firmware(&p).map_err(|e| e.to_string())
        };
        assert_eq!(check("good.elf", &elf(EM_ARM, 16)), Ok(()));
        let e = check("hostname", b"builder\n").unwrap_err();
        assert!(
            e.contains("hostname: not an ELF firmware image") && e.contains("firmware-example"),
            "{e}"
        );
        let e = check("x86.elf", &elf(62, 16)).unwrap_err();
        assert!(
            e.contains("x86.elf: an ELF for another machine (e_machine 62"),
            "{e}"
        );
        let e = check("cut.elf", &elf(EM_ARM, 4000)).unwrap_err();
        assert!(
            e.contains("cut.elf: truncated ELF image (100 bytes; its program needs 4084)"),
            "{e}"
        );
        let e = check("short.elf", &elf(EM_ARM, 16)[..30]).unwrap_err();
        assert!(e.contains("short.elf: truncated"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
