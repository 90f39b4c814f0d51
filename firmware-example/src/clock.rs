//! A 64-bit tick counter from SysTick (processor clock, 24-bit down-counter, an interrupt per
//! wrap). Under QEMU with `-icount shift=0` one instruction is one nanosecond of guest time,
//! so ticks at the board's 25 MHz are 40 instructions each; without icount they follow the
//! host's wall clock.

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::exception;
use fbm_nostd::wire::device::Clock;

/// The board's processor clock.
pub const HZ: u32 = 25_000_000;
const RELOAD: u32 = 0x00ff_ffff;

static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// SysTick, running.
pub struct SysTickClock;

impl SysTickClock {
    /// Starts SysTick with its wrap interrupt.
    pub fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        SysTickClock
    }
}

impl Clock for SysTickClock {
    fn now(&self) -> u64 {
        // Read the wrap count on both sides of the counter so that a wrap in between is seen.
        loop {
            let w = WRAPS.load(Ordering::Relaxed);
            let v = SYST::get_current();
            if WRAPS.load(Ordering::Relaxed) == w {
                return (w as u64) * (RELOAD as u64 + 1) + (RELOAD - v) as u64;
            }
        }
    }

    fn since(&self, start: u64) -> u64 {
        self.now().saturating_sub(start)
    }

    fn hz(&self) -> u32 {
        HZ
    }
}
