//! FBM on a Cortex-M4F: frames arrive over UART0 in the core's wire protocol, go into the
//! streaming engine one by one, and the model goes back the same way.
//!
//! Storage for up to `MARKERS` markers (64; `FBM_MARKERS=53 cargo build …` for another
//! count) is static (the pair table, the ranges and the
//! scratch the later stages use); nothing is allocated. Every wait is bounded: a host that
//! vanishes ends the session with a timeout, reported on the link and by a non-zero exit.

#![no_std]
#![no_main]
// A `bench` image times the pair update and never serves the UART.
#![cfg_attr(feature = "bench", allow(dead_code))]

#[cfg(feature = "bench")]
mod bench;
mod clock;
mod uart;

use cortex_m_rt::{entry, exception, ExceptionFrame};
use cortex_m_semihosting::{debug, hprintln};
use fbm_nostd::engine::Storage;
use fbm_nostd::ranges::{PairRanges, PairState};
use fbm_nostd::wire::device::{Device, Phase};
use fbm_nostd::wire::link::{encode, Decoder};
use fbm_nostd::wire::{Fault, Packet, MAX_ENCODED};

// `MARKERS`: most markers per frame, 64 unless the build had FBM_MARKERS set.
include!(concat!(env!("OUT_DIR"), "/markers.rs"));
const PAIRS: usize = fbm_nostd::pairs(MARKERS);
/// Bytes of static storage (the two tables below).
const STATIC_BYTES: usize = Storage::bytes(MARKERS);

/// Empty polls of the receiver before the host counts as gone, while a session runs (several
/// seconds under QEMU), and once the model was sent (the host may still ask for it again).
const IDLE_POLLS: u32 = 100_000_000;
const DONE_POLLS: u32 = 10_000_000;
/// Polls of a full transmitter before the host counts as gone.
const TX_POLLS: u32 = 50_000_000;

#[entry]
fn main() -> ! {
    // cortex-m-rt turns these into `&'static mut` borrows, safely: the entry runs once.
    static mut PAIR_TABLE: [PairState; PAIRS] = [PairState::EMPTY; PAIRS];
    static mut RANGES: [PairRanges; PAIRS] = [PairRanges::UNKNOWN; PAIRS];
    let storage = Storage {
        pairs: PAIR_TABLE,
        ranges: RANGES,
    };
    let Some(core) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let clock = clock::SysTickClock::start(core.SYST);
    #[cfg(feature = "bench")]
    bench::run(storage, &clock);
    #[cfg(not(feature = "bench"))]
    serve(storage, clock);
    exit(true)
}

/// The device session over UART0; exits with its outcome.
fn serve(storage: Storage<'static>, clock: clock::SysTickClock) {
    uart::init();
    let mut device = Device::<MARKERS, _>::new(storage, clock, STATIC_BYTES as u32);
    log_start();
    let ok = run(&mut device);
    exit(ok)
}

/// The protocol loop; true when the model was delivered.
fn run<C: fbm_nostd::wire::device::Clock>(device: &mut Device<'_, MARKERS, C>) -> bool {
    let mut decoder = Decoder::new();
    let mut buf = [0u8; MAX_ENCODED];
    let gone = core::cell::Cell::new(false);
    let mut send = |p: &Packet| {
        if let Ok(n) = encode(p, &mut buf) {
            gone.set(gone.get() | !uart::write_all(&buf[..n], TX_POLLS));
        }
    };
    device.hello(&mut send);
    loop {
        let polls = match device.phase() {
            Phase::Finished => DONE_POLLS,
            _ => IDLE_POLLS,
        };
        let byte = uart::read_byte(polls);
        match byte {
            Some(b) => {
                if let Some(r) = decoder.push(b) {
                    device.receive(r, &mut send);
                }
            }
            None if device.phase() == Phase::Finished => return true,
            None => {
                device.fail(Fault::Timeout, &mut send);
                return false;
            }
        }
        if device.phase() == Phase::Closed {
            log_end(device);
            return true;
        }
        if device.phase() == Phase::Failed || gone.get() {
            log_end(device);
            return false;
        }
    }
}

#[cfg(feature = "defmt")]
fn log_start() {
    defmt::info!(
        "fbm firmware: {} markers, {} B static pair storage",
        MARKERS,
        STATIC_BYTES
    );
}

#[cfg(not(feature = "defmt"))]
fn log_start() {}

#[cfg(feature = "defmt")]
fn log_end<C: fbm_nostd::wire::device::Clock>(d: &Device<'_, MARKERS, C>) {
    let s = d.stats();
    defmt::info!(
        "session ended: {} frames, {} corrupt packets",
        s.frames,
        s.corrupt
    );
}

#[cfg(not(feature = "defmt"))]
fn log_end<C: fbm_nostd::wire::device::Clock>(_: &Device<'_, MARKERS, C>) {}

/// Ends QEMU (semihosting): status 0 on success, 1 otherwise.
fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("firmware panic: {}", info);
    exit(false)
}

// cortex-m-rt requires the handler to be declared `unsafe`; its body only reports and exits.
#[exception]
unsafe fn HardFault(ef: &ExceptionFrame) -> ! {
    hprintln!("firmware hard fault at pc {:#010x}", ef.pc());
    exit(false)
}
