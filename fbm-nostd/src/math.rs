//! The square root of the hot loop: the Cortex-M4F's `vsqrt.f32` on the device, `libm`
//! elsewhere. IEEE 754 requires a correctly rounded square root, so both give the same bits
//! for every input the core produces (non-negative, or +∞); the device tests check it on
//! every fixture (`host-cli/tests/device.rs`).

/// √x, correctly rounded.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn sqrt(x: f32) -> f32 {
    let bits: u32;
    // SAFETY: the three instructions read the core register `x`, write the core register
    // `bits` and s15 (declared clobbered), and touch no memory, stack or flags (`pure`,
    // `nomem`, `nostack`; `vsqrt` sets only FPSCR's cumulative exception bits, which the
    // core never reads). Every `eabihf` Arm target has a single-precision FPU, so the
    // instructions exist. Operands go through a core register because this target's
    // `asm!` refuses `sreg` operands without an enabled `vfp2` feature.
    unsafe {
        core::arch::asm!(
            "vmov s15, {x}",
            "vsqrt.f32 s15, s15",
            "vmov {bits}, s15",
            x = in(reg) x.to_bits(),
            bits = lateout(reg) bits,
            out("s15") _,
            options(pure, nomem, nostack),
        );
    }
    f32::from_bits(bits)
}

/// √x, correctly rounded.
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
#[inline(always)]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}

#[cfg(test)]
mod tests {
    #[test]
    fn matches_libm_bit_for_bit() {
        for bits in (0u32..0x7f80_0001).step_by(40_009) {
            let x = f32::from_bits(bits);
            assert_eq!(super::sqrt(x).to_bits(), libm::sqrtf(x).to_bits(), "{x}");
        }
    }
}
