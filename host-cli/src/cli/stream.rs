//! `fbm stream`: the recording through a device (the firmware under QEMU, or a board on a
//! serial port) and its model back, byte for byte what `fbm replay` writes.

use super::args::{Parameters, SelectArgs};
use super::output::{check_output, emit_beside, is_stdout, json_bytes, progress, write_output};
use anyhow::{Context, Result};
use clap::Args;
use fbm::device::qemu::{build_firmware, Qemu};
use fbm::device::session::{self, IoLink, Session};
use fbm::infer::document::document;
use fbm::infer::settings::Mode;
use fbm::report::tree::tree_text;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

/// The arguments of `stream`.
#[derive(Args, Debug)]
pub(crate) struct StreamArgs {
    /// Recording (.c3d, .trc, .csv/.tsv).
    pub(crate) file: PathBuf,
    #[command(flatten)]
    pub(crate) select: SelectArgs,
    /// Write the device's fbm-model/1 JSON here (byte for byte what `fbm replay` writes).
    #[arg(short, long, help_heading = "Output")]
    pub(crate) output: Option<PathBuf>,
    /// Run the firmware under QEMU (mps2-an386) and talk to it over its UART socket.
    #[arg(long, conflicts_with = "port", help_heading = "Device")]
    pub(crate) qemu: bool,
    /// Firmware image for --qemu (default: build firmware-example/ and use it).
    #[arg(long, requires = "qemu", help_heading = "Device")]
    pub(crate) firmware: Option<PathBuf>,
    /// Count instructions under QEMU (-icount shift=0: guest time = instructions; slower).
    #[arg(long, requires = "qemu", help_heading = "Device")]
    pub(crate) icount: bool,
    /// Serial port of a device, e.g. /dev/ttyACM0 (one of --port and --qemu is needed).
    #[arg(long, help_heading = "Device")]
    pub(crate) port: Option<String>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = 115_200, help_heading = "Device")]
    pub(crate) baud: u32,
    /// Seconds of silence from the device before a retry (four retries, then an error).
    #[arg(long, default_value_t = 10.0, value_parser = parse_timeout, help_heading = "Device")]
    pub(crate) timeout: f32,
    #[command(flatten)]
    pub(crate) params: Parameters,
}

fn parse_timeout(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(t) if t.is_finite() && (0.1..=3600.0).contains(&t) => Ok(t),
        _ => Err(format!("`{s}`: give seconds in [0.1, 3600]")),
    }
}

impl StreamArgs {
    /// `fbm stream`.
    pub(crate) fn run(&self, quiet: bool) -> Result<()> {
        if let Some(o) = &self.output {
            check_output(o, &[&self.file])?;
        }
        if !self.qemu && self.port.is_none() {
            anyhow::bail!(
                "{}: no device given: --qemu runs the firmware under QEMU on this machine (no board needed), --port /dev/ttyACM0 talks to a board on a serial port",
                self.file.display()
            );
        }
        if self.params.flags.streaming {
            anyhow::bail!("--streaming is what a device always does; it is a choice of fbm infer");
        }
        let settings = self.params.settings()?;
        let rec = self.select.load(&self.file, quiet)?;
        let p = settings.params(&rec)?;
        let wait = Duration::from_secs_f32(self.timeout);
        let bar = progress(quiet, "device");
        let fail = |e: fbm::error::Error| {
            anyhow::Error::from(e).context(format!(
                "{}: streaming to the device failed",
                self.file.display()
            ))
        };
        let s = if self.qemu {
            let elf = match &self.firmware {
                Some(f) => f.clone(),
                None => build_firmware()?,
            };
            let (mut q, sock) = Qemu::start(&elf, self.icount)?;
            let mut link = IoLink(sock);
            let s = match session::run(&mut link, &rec, &p, wait, &bar) {
                Ok(s) => s,
                // The guest stopped (a locked-up image): QEMU's own words, not the socket's.
                Err(e) => match q.exited() {
                    Some(why) => anyhow::bail!(
                        "{}: streaming to the device failed: {why}; check that {} is the firmware-example image (leave out --firmware to build it)",
                        self.file.display(),
                        elf.display()
                    ),
                    None => return Err(fail(e)),
                },
            };
            drop(link);
            let _ = q.finish(Duration::from_secs(5));
            s
        } else {
            let port = self.port.as_deref().context("give --port or --qemu")?;
            let dev = serialport::new(port, self.baud)
                .timeout(Duration::from_millis(50))
                .open()
                .with_context(|| format!("{port}: cannot open the serial port"))?;
            session::run(&mut IoLink(dev), &rec, &p, wait, &bar).map_err(fail)?
        };
        // The tree by function is a second pass over the frames, which the device does not
        // keep: the host completes it, on the ranges the device computed (the host's
        // streaming table, bit for bit).
        let mut device_model = s.model.clone();
        let ranges = fbm::infer::pipeline::streaming_ranges(
            &fbm::infer::pipeline::marker_pass(&rec, &p)?.1,
            rec.markers(),
            &p,
        );
        fbm::infer::linkage::retree(&mut device_model, &ranges, &p, &rec)?;
        let model = document(&[&self.file], &device_model, &rec, &p, Mode::Streaming);
        if let Some(o) = &self.output {
            write_output(o, &json_bytes(&model)?)?;
        }
        let piped = self.output.as_deref().is_some_and(is_stdout);
        emit_beside(&tree_text(&model), piped);
        emit_beside(&device_text(&s, self.icount), piped);
        Ok(())
    }
}

/// The device's statistics as text.
fn device_text(s: &Session, icount: bool) -> String {
    let st = &s.stats;
    let mut out = format!(
        "device: {} frames, {} pairs, {} markers at most, static storage {} B (this image)\n  link: {} packets resent by the host, {} damaged from the device; the device saw {} corrupt, {} duplicate, sent {} nacks\n",
        st.frames, st.pairs, s.hello.max_markers, st.static_bytes, s.resent, s.damaged, st.corrupt, st.duplicates, st.nacks
    );
    if st.tick_hz == 0 || st.frames == 0 {
        return out;
    }
    let secs = st.push_ticks as f64 / st.tick_hz as f64;
    let _ = writeln!(
        out,
        "  guest time: push_frame {secs:.3} s ({:.0} frames/s), finish {:.3} s",
        st.frames as f64 / secs.max(1e-12),
        st.finish_ticks as f64 / st.tick_hz as f64
    );
    if icount {
        // -icount shift=0: one instruction per nanosecond of guest time.
        let per_frame = secs * 1e9 / st.frames as f64;
        let _ = writeln!(
            out,
            "  instructions: {:.0} per pair-frame (push_frame), {:.2} M for finish\n  on a 168 MHz Cortex-M4F at about one instruction a cycle: ≈ {:.0} frames/s (docs/embedded.md)",
            per_frame / st.pairs.max(1) as f64,
            st.finish_ticks as f64 / st.tick_hz as f64 * 1e3,
            168e6 / per_frame.max(1.0)
        );
    } else {
        out += "  (guest time follows the host's clock; --icount counts instructions)\n";
    }
    out
}
