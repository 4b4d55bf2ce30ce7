//! Step cost: the instructions one sensor frame costs the firmware, counted on QEMU's
//! instruction clock (`cargo budget`).
//!
//! # Design
//! - **Clock.** The Cortex-M4 in QEMU has no DWT cycle counter, but with `-icount shift=0`
//!   QEMU's virtual clock advances exactly 1 ns per executed guest instruction, so a timer on
//!   the 25 MHz APB clock ticks once per [`INSTRUCTIONS_PER_TICK`] = 40 instructions. CMSDK APB
//!   timer 0 (TIMER0, at [`TIMER0_BASE`]; Arm CMSDK technical reference, "APB timer": CTRL at
//!   +0x00 bit 0 enable, VALUE at +0x04, RELOAD at +0x08) runs free as a 32-bit down-counter
//!   (one wrap per 171 s of board time; intervals use wrapping arithmetic). Without `-icount`
//!   the virtual clock is the host's clock and the figures are not instruction counts.
//! - **Calibration.** [`calibrate`] times a counted loop of known length at boot; the board
//!   prints both, and `cargo budget` refuses figures whose calibration is off by more than a
//!   tick, so a QEMU run without `-icount shift=0` cannot pass for a measurement.
//! - **What is counted** (main.rs): the `FirmwareLink::on_bytes` call that is handed a whole
//!   sensor frame, from its first byte to its delimiter: decoding (COBS, CRC, postcard), the
//!   autopilot step, and encoding and writing the actuator command and telemetry to the UART
//!   (one MMIO store plus a status poll per byte). Reception is not: the main loop gathers
//!   the frame's bytes from the UART first, as a DMA or character-match interrupt would. A
//!   SysTick interrupt landing inside the window (every 10^6 instructions) adds its ~30.
//!   Uploads and commands are not steps (`FirmwareLink::steps` tells them apart).
//! - **Resolution.** Each step is measured to +-1 tick (+-40 instructions); the mean over the
//!   case study's ~1500 steps to well under one instruction (the quantisation is unbiased, as
//!   the polling loop puts the start at a random phase).
//! - **Cost.** Two MMIO reads and a few adds per received frame, and the calibration loop's
//!   100,001 instructions at boot: measurement is always on, so the budget is measured on the
//!   flight image itself.

use core::ptr::{read_volatile, write_volatile};

/// Base address of CMSDK APB timer 0 on the MPS2+ AN385/AN386 (QEMU `mps2-an386`).
pub const TIMER0_BASE: usize = 0x4000_0000;
const CTRL: usize = 0x00;
const VALUE: usize = 0x04;
const RELOAD: usize = 0x08;
const CTRL_ENABLE: u32 = 1 << 0;

/// Guest instructions per timer tick with `-icount shift=0` (1 ns each) and the 25 MHz APB
/// clock (40 ns per tick).
pub const INSTRUCTIONS_PER_TICK: u32 = 40;
/// Iterations of the calibration loop (two instructions each).
const CALIBRATION_LOOPS: u32 = 50_000;
/// Instructions from the calibration's first timer read to its second: the read itself and
/// the loop's `subs`/`bne` pairs.
pub const CALIBRATION_INSTRUCTIONS: u32 = 2 * CALIBRATION_LOOPS + 1;

/// Prefix of the boot console line `step_cost_calibration: instructions=N ticks=N`.
pub const CALIBRATION_PREFIX: &str = "step_cost_calibration: instructions=";
/// Prefix of the Shutdown console line `step_instructions_mean=N step_instructions_max=N
/// steps=N` (sensor steps that ended in Tracking).
pub const MEAN_PREFIX: &str = "step_instructions_mean=";
/// Prefix of the Shutdown console line `upload_steps=N upload_step_instructions_max=N`
/// (tracking steps that began with an upload's gains pending).
pub const UPLOAD_PREFIX: &str = "upload_steps=";

/// TIMER0, running free (module docs).
pub struct StepClock {
    _private: (),
}

impl StepClock {
    /// Starts TIMER0 as a free-running down-counter from `u32::MAX`.
    ///
    /// # Safety
    /// Nothing else may use TIMER0.
    pub unsafe fn start() -> Self {
        let reg = |off: usize| (TIMER0_BASE + off) as *mut u32;
        // SAFETY: TIMER0's registers, 4-byte aligned; the caller owns the timer. Writing
        // RELOAD also loads VALUE.
        unsafe {
            write_volatile(reg(CTRL), 0);
            write_volatile(reg(RELOAD), u32::MAX);
            write_volatile(reg(VALUE), u32::MAX);
            write_volatile(reg(CTRL), CTRL_ENABLE);
        }
        Self { _private: () }
    }

    /// The counter (counts down).
    #[inline(always)]
    pub fn now(&self) -> u32 {
        // SAFETY: TIMER0's VALUE register, owned since `start`.
        unsafe { read_volatile((TIMER0_BASE + VALUE) as *const u32) }
    }

    /// Ticks from `earlier` (a [`StepClock::now`]) to now.
    #[inline(always)]
    pub fn since(&self, earlier: u32) -> u32 {
        earlier.wrapping_sub(self.now())
    }
}

/// Times [`CALIBRATION_INSTRUCTIONS`] instructions; returns the ticks they took (module docs).
#[inline(never)]
pub fn calibrate(_clock: &StepClock) -> u32 {
    let t0: u32;
    let t1: u32;
    // SAFETY: two reads of TIMER0's VALUE register (owned, `_clock`) around a register-only
    // loop; no memory or stack is touched otherwise.
    unsafe {
        core::arch::asm!(
            "ldr {t0}, [{base}, #4]",
            "2:",
            "subs {n}, {n}, #1",
            "bne 2b",
            "ldr {t1}, [{base}, #4]",
            base = in(reg) TIMER0_BASE,
            n = inout(reg) CALIBRATION_LOOPS => _,
            t0 = out(reg) t0,
            t1 = out(reg) t1,
            options(nostack, readonly),
        );
    }
    t0.wrapping_sub(t1)
}

/// Per-step tick statistics over a run.
///
/// All `u32` (a `u64` sum and division would add ~0.9 KiB of `compiler_builtins` to the
/// image); the sum saturates after 2^32 ticks, about 97 hours of 48,000-instruction steps at
/// 10 Hz.
#[derive(Default)]
pub struct StepStats {
    /// Steps recorded.
    pub steps: u32,
    /// Sum of their ticks (saturating).
    pub sum_ticks: u32,
    /// The largest.
    pub max_ticks: u32,
}

impl StepStats {
    /// Adds one step of `ticks`.
    pub fn record(&mut self, ticks: u32) {
        self.steps = self.steps.saturating_add(1);
        self.sum_ticks = self.sum_ticks.saturating_add(ticks);
        self.max_ticks = self.max_ticks.max(ticks);
    }

    /// Mean instructions per step, rounded to the nearest (0 without steps).
    pub fn mean_instructions(&self) -> u32 {
        let Some(q) = self.sum_ticks.checked_div(self.steps) else {
            return 0;
        };
        // The remainder's share in instructions, rounded; `r < steps`, so `r * 40` fits for
        // any `steps` below 10^8.
        let r = self.sum_ticks % self.steps.max(1);
        let frac = r
            .saturating_mul(INSTRUCTIONS_PER_TICK)
            .saturating_add(self.steps / 2)
            / self.steps.max(1);
        q.saturating_mul(INSTRUCTIONS_PER_TICK).saturating_add(frac)
    }

    /// Largest instructions of one step.
    pub fn max_instructions(&self) -> u32 {
        self.max_ticks.saturating_mul(INSTRUCTIONS_PER_TICK)
    }
}
