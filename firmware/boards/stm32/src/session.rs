//! The link key embedded at build time and this boot's session (protocol SPEC.md section 9.3),
//! from the chip's hardware random generator.
//!
//! # Design
//! - **Key.** [`LINK_KEY`] and [`LINK_KEY_ID`] come from build.rs: the key file named by
//!   `AUV_KEY_FILE`, or the public development key with the `dev-key` feature
//!   (`../common/build_support.rs`); the build fails without either.
//! - **Session.** Both chips have the same RNG block (CR's RNGEN, SR's DRDY / CECS / SECS, DR),
//!   clocked at 48 MHz (F405: the PLL's 48 MHz output; L475: MSI at 48 MHz). [`draw`] takes
//!   two words, discards the first and requires the second to differ from it (the
//!   reference manuals' continuous test); each word is polled at most [`RNG_POLLS`] times.
//! - **On a failure** (a clock or seed error, no word in time, two equal words) the board
//!   keeps no key: the autopilot then refuses every request (`UnknownKey`), announces key id
//!   255 in its heartbeat, is never armed and its outputs stay neutral. The board still
//!   answers heartbeats, so the host can say what is wrong.
//! - **No generator** ([`Draw::Missing`]: RNGEN does not read back after it was written) is
//!   QEMU's `b-l475e-iot01a`, which maps the RNG as an unimplemented device (reads 0, writes
//!   ignored; QEMU 10.0). Only a `dev-key` image (the emulator's) then takes
//!   [`emulated_session`] (timing jitter, [`JITTER_MS`] at boot); an image with a real key
//!   keeps no key, as on a failure.

use cortex_m::peripheral::SYST;

include!(concat!(env!("OUT_DIR"), "/link_key.rs"));

/// Polls of the RNG's status register per word: at 48 MHz a word is ready after about 40 RNG
/// clocks (under 2 µs), so this bound (a few ms at 168 MHz) is reached only by a dead
/// generator.
pub const RNG_POLLS: u32 = 100_000;

/// One read of the RNG's status (and, when ready, data) register.
pub enum RngRead {
    /// DRDY: the data register's word.
    Word(u32),
    /// No word yet.
    Pending,
    /// CECS or SECS: a clock or seed error.
    Fault,
}

/// What a chip's RNG gave at boot.
pub enum Draw {
    /// A word that passed the continuous test.
    Random(u32),
    /// No generator at the RNG's address (module docs).
    Missing,
    /// A clock or seed error, no word in time, or two equal words.
    Failed,
}

/// Two words through `read`, the first discarded and the second required to differ from it
/// (module docs); [`Draw::Failed`] on a fault, a timeout or equal words.
pub fn draw(mut read: impl FnMut() -> RngRead) -> Draw {
    let mut word = || {
        for _ in 0..RNG_POLLS {
            match read() {
                RngRead::Word(w) => return Some(w),
                RngRead::Pending => {}
                RngRead::Fault => return None,
            }
        }
        None
    };
    match (word(), word()) {
        (Some(first), Some(second)) if second != first => Draw::Random(second),
        _ => Draw::Failed,
    }
}

/// Milliseconds of [`emulated_session`]'s timing jitter.
pub const JITTER_MS: u32 = 8;
/// Bound of one millisecond's spin in [`emulated_session`] (about 12 ms at 80 MHz), in case
/// SysTick does not count.
pub const SPIN_MAX: u32 = 1_000_000;

/// MurmurHash3's 32-bit finaliser: every input bit reaches every output bit.
fn fmix32(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// The session of an emulated board without an RNG, from timing: the emulated time since
/// SysTick started, in core clock cycles (`now_ms()` whole milliseconds and the current
/// SysTick count), then, for each of [`JITTER_MS`] milliseconds, how many times the core
/// polls the millisecond counter before it changes, each mixed in with [`fmix32`]. Without
/// `-icount` QEMU's SysTick follows the host's wall clock while the guest runs at the host's
/// speed of the moment, so both vary per boot. Not random: a predictable function of the
/// host's timing (protocol SPEC.md section 9.3).
pub fn emulated_session(now_ms: impl Fn() -> u32, hclk_hz: u32) -> u32 {
    let cycles_now = || {
        now_ms()
            .wrapping_mul(hclk_hz / 1000)
            .wrapping_add(SYST::get_reload().saturating_sub(SYST::get_current()))
    };
    let mut h = fmix32(cycles_now());
    for _ in 0..JITTER_MS {
        let start = now_ms();
        let mut polls: u32 = 0;
        while now_ms() == start && polls < SPIN_MAX {
            polls += 1;
        }
        h = fmix32(h.rotate_left(5) ^ polls ^ cycles_now());
    }
    protocol::auth::session_from_random(h)
}

/// This boot's key and session: the chip's draw (module docs), `None` if the board keeps no
/// key.
pub fn boot_key(
    drawn: Draw,
    now_ms: impl Fn() -> u32,
    hclk_hz: u32,
) -> Option<(protocol::auth::LinkKey, u32)> {
    let session = match drawn {
        Draw::Random(x) => protocol::auth::session_from_random(x),
        Draw::Missing if cfg!(feature = "dev-key") => emulated_session(now_ms, hclk_hz),
        Draw::Missing | Draw::Failed => return None,
    };
    Some((
        protocol::auth::LinkKey::new(LINK_KEY_ID, &LINK_KEY),
        session,
    ))
}
