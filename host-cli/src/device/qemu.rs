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

/// A number that differs between calls in one process (socket names of parallel tests).
fn nonce() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}
