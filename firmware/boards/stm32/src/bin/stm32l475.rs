//! The autopilot firmware on an STM32L475VG board (ST's B-L475E-IOT01A, QEMU's
//! `b-l475e-iot01a`): the shared loop (`app`, `session`, `usart`) on the chip module `l475` (clocks, pins,
//! PWM timer, link USART, watchdog).
#![no_std]
#![no_main]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

#[path = "../app.rs"]
mod app;
#[path = "../l475.rs"]
mod chip;
#[path = "../session.rs"]
mod session;
#[path = "../usart.rs"]
mod usart;

use core::panic::PanicInfo;

use cortex_m_rt::entry;

#[entry]
fn main() -> ! {
    app::run::<chip::L475>()
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // No message: there is no console on this board, and formatting `PanicInfo` pulls
    // core::fmt into the image. A debugger shows where.
    app::halt::<chip::L475>()
}
