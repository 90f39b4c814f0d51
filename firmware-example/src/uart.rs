//! CMSDK APB UART0 of the mps2-an386 board (0x4000_4000), polled, every wait bounded.

use core::ptr::{read_volatile, write_volatile};

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const BAUDDIV: usize = BASE + 0x10;
const TX_FULL: u32 = 1 << 0;
const RX_FULL: u32 = 1 << 1;

/// Reads a UART register.
fn read(addr: usize) -> u32 {
    // SAFETY: `addr` is one of the register constants above: a 32-bit device register of
    // the board's UART0, mapped for the whole program; a volatile read has no side effect
    // on memory Rust owns.
    unsafe { read_volatile(addr as *const u32) }
}

/// Writes a UART register.
fn write(addr: usize, value: u32) {
    // SAFETY: as in `read`; the register block is not memory Rust owns, so no reference
    // is invalidated.
    unsafe { write_volatile(addr as *mut u32, value) }
}

/// Enables TX and RX. QEMU's model does nothing while BAUDDIV < 16; DATA is read once after
/// RX is enabled, or the first byte from the host arrives about a second late.
pub fn init() {
    write(BAUDDIV, 25_000_000 / 115_200);
    write(CTRL, 0b11);
    let _ = read(DATA);
}

/// The next byte, or `None` after `polls` empty polls.
pub fn read_byte(polls: u32) -> Option<u8> {
    for _ in 0..polls {
        if read(STATE) & RX_FULL != 0 {
            return Some(read(DATA) as u8);
        }
    }
    None
}

/// Sends `bytes`; false if the transmitter stayed full for `polls` polls (the host is gone).
pub fn write_all(bytes: &[u8], polls: u32) -> bool {
    for &b in bytes {
        let mut waited = 0;
        while read(STATE) & TX_FULL != 0 {
            waited += 1;
            if waited > polls {
                return false;
            }
        }
        write(DATA, b as u32);
    }
    true
}
