//! Stack high-water mark: the stack is painted with a pattern at boot and scanned on Shutdown.
//!
//! # Design
//! cortex-m-rt puts the stack at the top of RAM (`_stack_start`, the initial SP) growing down
//! to `_stack_end` (the end of `.bss`/`.uninit`). On this board that is ~4 MiB, so only a
//! window of [`PAINT_BYTES`] below the top is painted (bounded by `_stack_end`): painting and
//! scanning all of it would cost boot time for nothing; the measured peak is ~16 KiB.
//!
//! [`paint`] runs first thing in `main`, from the current SP downwards: only the reset
//! handler's and main's frames are live, and they are above it. The store loop is inline
//! assembly that reads SP itself (see [`paint`]). [`peak_bytes`] finds the lowest word that
//! no longer holds the pattern; the peak is the distance from `_stack_start` to it. Exception
//! frames (SysTick, with lazy FP stacking) land on the same stack and are included, which is
//! why the figure varies by a few dozen bytes from run to run.
//!
//! A deepest word that happened to be written with the pattern's own value under-reports the
//! peak by a word or so: the usual caveat of stack painting.

use core::ptr::{addr_of, read_volatile};

/// The paint pattern.
const PATTERN: u32 = 0xDEAD_C0DE;
/// Bytes below the top of the stack that are painted and scanned (module docs).
pub const PAINT_BYTES: usize = 64 * 1024;
/// Prefix of the console line with the peak; host tests parse `stack_peak_bytes=N`.
pub const PEAK_PREFIX: &str = "stack_peak_bytes=";

extern "C" {
    /// Top of the stack (initial SP), from cortex-m-rt's link.x.
    static _stack_start: u32;
    /// Lowest address the stack may use, from cortex-m-rt's link.x.
    static _stack_end: u32;
}

/// `(top, bottom)` of the painted window, word-aligned addresses.
fn window() -> (usize, usize) {
    let top = addr_of!(_stack_start) as usize;
    let end = addr_of!(_stack_end) as usize;
    let bottom = top.saturating_sub(PAINT_BYTES).max(end);
    (top, (bottom + 3) & !3)
}

/// Paints the window from the current SP down to its bottom (module docs).
///
/// The loop is assembly: in Rust, the SP read can be scheduled before the function's own
/// prologue pushes (shrink-wrapping), and the paint then overwrites the saved return address.
/// Here the SP is read inside the loop's own block, after any prologue, and the block uses
/// registers only.
#[inline(never)]
pub fn paint() {
    let (_, bottom) = window();
    // SAFETY: stores only to [bottom, SP), RAM reserved for the stack and below the current
    // SP, so no live data is there; touches no stack itself (`nostack`).
    unsafe {
        core::arch::asm!(
            "mov {sp}, sp",
            "bic {sp}, {sp}, #3",
            "2:",
            "cmp {p}, {sp}",
            "bhs 3f",
            "str {pat}, [{p}], #4",
            "b 2b",
            "3:",
            p = inout(reg) bottom => _,
            sp = out(reg) _,
            pat = in(reg) PATTERN,
            options(nostack),
        );
    }
}

/// The stack's high-water mark in bytes below `_stack_start`, or `None` when even the
/// lowest painted word was overwritten (the peak is at least [`PAINT_BYTES`]).
#[inline(never)]
pub fn peak_bytes() -> Option<usize> {
    let (top, bottom) = window();
    let mut p = bottom;
    while p < top {
        // SAFETY: [bottom, top) is the stack's RAM, always readable; a plain word read.
        if unsafe { read_volatile(p as *const u32) } != PATTERN {
            break;
        }
        p += 4;
    }
    if p == bottom {
        None
    } else {
        Some(top - p)
    }
}
