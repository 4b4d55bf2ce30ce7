//! `f32` square root: the FPU's `vsqrt.f32` on hard-float Arm, libm's `sqrtf` elsewhere.
//!
//! # Design
//! libm's `sqrtf` is a bit-by-bit integer algorithm (about 80 instructions on the Cortex-M4F,
//! measured on the emulated board); the FPv4-SP unit computes the same correctly rounded result in
//! 14 cycles. Both paths are IEEE 754 `squareRoot` in round-to-nearest, so the host tests of the
//! portable path pin the target's results bit for bit, with one hardware caveat: with the FPSCR's
//! flush-to-zero bit set (it is clear after reset, and nothing here sets it) a subnormal input
//! reads as 0.
//!
//! Gate: `target_abi = "eabihf"` (the hard-float ABI passes `f32` in FPU registers, so every
//! such target has an FPU, and every Arm FPU, VFPv2 to FPv5, has `vsqrt.f32`). Rust 1.95 does
//! not expose the FPU features of `thumbv7em-none-eabihf` to `cfg(target_feature)`, and its
//! `sreg` operand classes require `vfp2`, which that target lacks (it has the
//! single-precision `vfp2sp`: rust-lang/rust#161826, #159976). So the operand passes through a
//! core register and `s0` is declared clobbered.

/// Square root of `x`, correctly rounded (error at most 0.5 ulp). `sqrt(±0) = ±0`,
/// `sqrt(+inf) = +inf`; `x < 0` (including -inf) and NaN give NaN.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[allow(unsafe_code)] // the crate denies unsafe code; this is its one exception
#[inline]
pub fn sqrt(x: f32) -> f32 {
    let out: u32;
    // SAFETY: `vmov`/`vsqrt.f32` only read and write the named core registers and `s0`,
    // which is declared clobbered; no memory, stack or flags are touched (`vsqrt` updates only
    // the FPSCR's cumulative exception bits, which nothing reads). The FPU exists on every
    // `eabihf` target (see the module docs) and is enabled before `main` by the runtime.
    unsafe {
        core::arch::asm!(
            "vmov s0, {x}",
            "vsqrt.f32 s0, s0",
            "vmov {out}, s0",
            x = in(reg) x.to_bits(),
            out = lateout(reg) out,
            out("s0") _,
            options(pure, nomem, nostack, preserves_flags),
        );
    }
    f32::from_bits(out)
}

/// Square root of `x`, correctly rounded (error at most 0.5 ulp). `sqrt(±0) = ±0`,
/// `sqrt(+inf) = +inf`; `x < 0` (including -inf) and NaN give NaN.
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}
