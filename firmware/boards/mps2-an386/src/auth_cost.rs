//! The link key, the boot session, and the cost of verifying one request on this board.
//!
//! - **Key.** `LINK_KEY` and `LINK_KEY_ID` come from build.rs (`AUV_KEY_FILE`, or the public
//!   development key with the `dev-key` feature; `../common/build_support.rs`).
//! - **Session.** The emulated MPS2+ has no hardware random generator. The session is the
//!   host's wall clock in seconds since 1970 (semihosting `SYS_TIME`), which differs per boot
//!   as long as two boots are a second or more apart and the host's clock does not go back;
//!   it is predictable, which costs nothing here (a session must not repeat; it need not be
//!   secret, the key is), but two boots in the same second share it, so a frame recorded in
//!   one is accepted in the other once. A real board draws it from its RNG (protocol SPEC.md
//!   section 9.3).
//! - **Cost.** At boot, before the ready line, a signed `SetSpeed` command and a signed
//!   16-way-point mission upload (the largest request) are verified once each under TIMER0
//!   ([`crate::step_cost`]); the console gets `auth_verify_instructions_command=N
//!   auth_verify_instructions_mission=N`, which `cargo budget` reports (-icount runs only).

use core::hint::black_box;

use protocol::auth::LinkKey;
use protocol::{
    Auth, Command, CommandRequest, MissionUpload, Request, VerticalReference, Waypoint,
};

use crate::log::Line;
use crate::step_cost::{StepClock, INSTRUCTIONS_PER_TICK};

include!(concat!(env!("OUT_DIR"), "/link_key.rs"));

/// Prefix of the console line with the verification cost.
pub const VERIFY_PREFIX: &str = "auth_verify_instructions_command=";

/// The embedded key.
pub fn link_key() -> LinkKey {
    LinkKey::new(LINK_KEY_ID, &LINK_KEY)
}

/// This boot's session (module docs).
pub fn boot_session() -> u32 {
    // SAFETY: SYS_TIME takes no parameter block; QEMU answers with the host's time in
    // seconds (or -1, which is then the session: documented above).
    let seconds = unsafe { cortex_m_semihosting::syscall!(TIME) };
    // Above 2^28 (1978) already; the mapping only matters for a host clock before that.
    protocol::auth::session_from_random(seconds as u32)
}

/// Instructions to verify `request` once with `key` (its tag computed first, untimed).
fn verify_instructions(clock: &StepClock, key: &LinkKey, session: u32, request: &Request) -> u32 {
    let auth = Auth {
        key_id: key.id(),
        session,
        counter: 1,
        tag: key.tag(session, 1, request),
    };
    let t0 = clock.now();
    let ok = black_box(key).verify(black_box(request), black_box(&auth));
    let ticks = clock.since(t0);
    if !ok {
        Line::new().str("auth_cost: a tag did not verify").print();
    }
    ticks.saturating_mul(INSTRUCTIONS_PER_TICK)
}

/// Measures and prints the verification cost (module docs). Not inlined: its requests (a
/// 16-way-point mission) live in its own frame while it runs, not in `main`'s for the whole run.
#[inline(never)]
pub fn report(clock: &StepClock, key: &LinkKey, session: u32) {
    let command = Request::Command(CommandRequest {
        seq: 1,
        command: Command::SetSpeed(1.5),
    });
    let wp = Waypoint {
        position_ned_m: [100.0, -50.0, 20.0],
        speed_mps: 1.5,
        vertical: VerticalReference::Altitude(10.0),
    };
    let mut upload = MissionUpload {
        seq: 2,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: 1000,
        waypoints: Default::default(),
    };
    while upload.waypoints.push(wp).is_ok() {}
    let mission = Request::Mission(upload);
    let c = verify_instructions(clock, key, session, &command);
    let m = verify_instructions(clock, key, session, &mission);
    Line::new()
        .str(VERIFY_PREFIX)
        .num(c)
        .str(" auth_verify_instructions_mission=")
        .num(m)
        .print();
}
