//! The vehicle's request authentication: key id, session, tag and counter checks, in that
//! order, before a request reaches the autopilot (protocol SPEC.md section 9).
//!
//! # Design
//! A request is accepted only if its key id is the vehicle's, its session is this boot's, its
//! tag verifies and its counter is above the last accepted one; the first failed check is
//! its nack reason and its counter in [`AuthCounters`], and nothing else changes (the last
//! counter moves only on acceptance). The session is drawn by the board at boot (a hardware
//! RNG on a real board; what the emulated boards use is in SPEC.md section 9.3), so frames
//! recorded before a reboot carry a dead session and need no persisted counter. A vehicle
//! built without a key ([`Verifier::locked`]) refuses every request with `UnknownKey`.

use protocol::auth::LinkKey;
use protocol::{AuthCounters, NackReason, SignedRequest};

/// Key id a vehicle without a key announces (no host key may use it).
pub const NO_KEY_ID: u8 = u8::MAX;

/// Verifies the requests of one boot.
#[derive(Debug, Clone)]
pub struct Verifier {
    key: Option<LinkKey>,
    session: u32,
    last_counter: Option<u32>,
    counters: AuthCounters,
}

impl Verifier {
    /// Verifies with `key` in `session` (this boot's nonce).
    pub fn new(key: LinkKey, session: u32) -> Self {
        Self {
            key: Some(key),
            session,
            last_counter: None,
            counters: AuthCounters::default(),
        }
    }

    /// No key: every request is refused (`UnknownKey`).
    pub fn locked() -> Self {
        Self {
            key: None,
            session: 0,
            last_counter: None,
            counters: AuthCounters::default(),
        }
    }

    /// The key id requests must carry ([`NO_KEY_ID`] without a key).
    pub fn key_id(&self) -> u8 {
        self.key.as_ref().map_or(NO_KEY_ID, LinkKey::id)
    }

    /// This boot's session.
    pub fn session(&self) -> u32 {
        self.session
    }

    /// Refusals since boot, by cause.
    pub fn counters(&self) -> AuthCounters {
        self.counters
    }

    /// Checks `s`; on success its counter becomes the last accepted one. On failure nothing
    /// but the refusal's counter changes.
    // Outlined: the HMAC state stays off the sensor step's stack frame.
    #[inline(never)]
    pub fn check(&mut self, s: &SignedRequest) -> Result<(), NackReason> {
        let r = self.verdict(s);
        let c = &mut self.counters;
        let counter = match r {
            Ok(()) => {
                self.last_counter = Some(s.auth.counter);
                return Ok(());
            }
            Err(NackReason::StaleSession) => &mut c.stale_session,
            Err(NackReason::BadTag) => &mut c.bad_tag,
            Err(NackReason::Replayed) => &mut c.replayed,
            Err(_) => &mut c.unknown_key,
        };
        *counter = counter.saturating_add(1);
        r
    }

    fn verdict(&self, s: &SignedRequest) -> Result<(), NackReason> {
        let a = &s.auth;
        let key = match &self.key {
            Some(k) if k.id() == a.key_id => k,
            _ => return Err(NackReason::UnknownKey),
        };
        if a.session != self.session {
            return Err(NackReason::StaleSession);
        }
        if !key.verify(&s.request, a) {
            return Err(NackReason::BadTag);
        }
        if self.last_counter.is_some_and(|last| a.counter <= last) {
            return Err(NackReason::Replayed);
        }
        Ok(())
    }
}
