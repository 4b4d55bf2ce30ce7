//! The host's side of the protocol: framing, request signing, request/ack matching, lock-step
//! exchanges and byte capture.
//!
//! Every request is signed (protocol SPEC.md section 9). The vehicle's heartbeat names its key
//! id and session; [`Session::heartbeat`] picks the key (the session's own from `--key`, else
//! the link's for an in-process vehicle, else the public development key if that is what the
//! vehicle announces) and signs every later request for that session with a rising counter.

use crate::keys::KeyMaterial;
use crate::link::{Link, LinkError};
use firmware::autopilot::auth::NO_KEY_ID;
use protocol::auth::{Signer, DEV_KEY_ID};
use protocol::{
    encode_vehicle_bound, ActuatorCommand, CommandRequest, HostBound, HostDecoder, LinkCounters,
    NackReason, Request, SensorFrame, SignedRequest, Telemetry, VehicleBound, VehicleHeartbeat,
    MAX_VEHICLE_BOUND_FRAME,
};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// A session failure.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// Transport failure.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// No answer within the timeout.
    #[error("no {what} from the vehicle within {timeout:?} (request seq {seq})")]
    Timeout {
        /// What was awaited.
        what: &'static str,
        /// Sequence number awaited.
        seq: u32,
        /// Timeout.
        timeout: Duration,
    },
    /// A message could not be framed.
    #[error("cannot frame message: {0}")]
    Encode(protocol::FrameError),
    /// No heartbeat exchange yet: requests cannot be signed without the vehicle's session.
    #[error("request {seq} before the heartbeat exchange: no vehicle session to sign it for")]
    NoSession {
        /// Request sequence number.
        seq: u32,
    },
    /// The vehicle announces a key id the host has no key for.
    #[error(
        "the vehicle verifies with key id {vehicle}, {host}; pass --key FILE with that key \
         (`host-sim keygen` writes one; the board image embeds it at build time)"
    )]
    NoKey {
        /// Key id the vehicle announced.
        vehicle: u8,
        /// What the host has, for the message.
        host: String,
    },
    /// The vehicle refused a request.
    #[error("vehicle refused request {seq}: {reason:?}")]
    Nack {
        /// Request sequence number.
        seq: u32,
        /// Reason.
        reason: NackReason,
    },
}

/// Bytes seen on the link, per direction (for `--capture`).
#[derive(Debug, Default, Clone)]
pub struct Capture {
    /// Host to vehicle.
    pub up: Vec<u8>,
    /// Vehicle to host.
    pub down: Vec<u8>,
}

/// The host's protocol session over a link.
pub struct Session<L: Link> {
    link: L,
    decoder: HostDecoder,
    inbox: VecDeque<HostBound>,
    next_request: u32,
    timeout: Duration,
    capture: Option<Capture>,
    rx: Vec<u8>,
    bytes_up: u64,
    bytes_down: u64,
    key: Option<KeyMaterial>,
    signer: Option<Signer>,
}

impl<L: Link> Session<L> {
    /// A session with reply timeout `timeout`; `capture` records all bytes.
    pub fn new(link: L, timeout: Duration, capture: bool) -> Self {
        Self {
            link,
            decoder: HostDecoder::new(),
            inbox: VecDeque::new(),
            next_request: 1,
            timeout,
            capture: capture.then(Capture::default),
            rx: Vec::new(),
            bytes_up: 0,
            bytes_down: 0,
            key: None,
            signer: None,
        }
    }

    /// The session signing with `key` (`--key FILE`); `None` keeps the default choice
    /// (module docs).
    pub fn with_key(mut self, key: Option<KeyMaterial>) -> Self {
        self.key = key;
        self
    }

    /// The signer of the current vehicle session (after a heartbeat exchange).
    pub fn signer(&self) -> Option<&Signer> {
        self.signer.as_ref()
    }

    /// The link.
    pub fn link_mut(&mut self) -> &mut L {
        &mut self.link
    }

    /// The host receiver's counters.
    pub fn counters(&self) -> LinkCounters {
        self.decoder.counters()
    }

    /// Bytes sent and received so far.
    pub fn byte_counts(&self) -> (u64, u64) {
        (self.bytes_up, self.bytes_down)
    }

    /// Takes the capture (if enabled).
    pub fn take_capture(&mut self) -> Option<Capture> {
        self.capture.take()
    }

    /// Frames and sends one message.
    pub fn send(&mut self, msg: &VehicleBound) -> Result<(), SessionError> {
        let mut buf = [0u8; MAX_VEHICLE_BOUND_FRAME];
        let frame = encode_vehicle_bound(msg, &mut buf).map_err(SessionError::Encode)?;
        if let Some(c) = self.capture.as_mut() {
            c.up.extend_from_slice(frame);
        }
        self.bytes_up += frame.len() as u64;
        self.link.send(frame)?;
        Ok(())
    }

    fn pump(&mut self, timeout: Duration) -> Result<usize, SessionError> {
        self.rx.clear();
        let n = self.link.recv(&mut self.rx, timeout)?;
        if let Some(c) = self.capture.as_mut() {
            c.down.extend_from_slice(&self.rx);
        }
        self.bytes_down += n as u64;
        for m in self.decoder.feed(&self.rx).flatten() {
            self.inbox.push_back(m);
        }
        Ok(n)
    }

    /// Waits until `pick` takes a message from the inbox (other messages stay queued unless
    /// `pick` consumes them), or the timeout passes.
    fn wait_for<T>(
        &mut self,
        what: &'static str,
        seq: u32,
        mut pick: impl FnMut(&HostBound) -> Option<T>,
    ) -> Result<T, SessionError> {
        let deadline = Instant::now() + self.timeout;
        // The link is polled at least once, so a zero timeout means "what has arrived" (the
        // in-process link answers synchronously) and a descheduled thread cannot time out
        // without having looked.
        let mut polled = false;
        loop {
            if let Some(pos) = self.inbox.iter().position(|m| pick(m).is_some()) {
                let msg = self.inbox.remove(pos);
                if let Some(v) = msg.as_ref().and_then(&mut pick) {
                    return Ok(v);
                }
            }
            let now = Instant::now();
            if polled && now >= deadline {
                return Err(SessionError::Timeout {
                    what,
                    seq,
                    timeout: self.timeout,
                });
            }
            self.pump(deadline.saturating_duration_since(now))?;
            polled = true;
        }
    }

    /// Sends a request built with a fresh sequence number, signed for the vehicle's session,
    /// and waits for its ack or nack.
    pub fn request(
        &mut self,
        build: impl FnOnce(u32) -> Request,
    ) -> Result<Result<(), NackReason>, SessionError> {
        let seq = self.next_request;
        let Some(signer) = self.signer.as_mut() else {
            return Err(SessionError::NoSession { seq });
        };
        self.next_request = self.next_request.wrapping_add(1);
        let signed = signer.sign_request(build(seq));
        self.send_signed(&signed)
    }

    /// Sends a request exactly as signed (a recorded or edited one, to test the vehicle's
    /// checks; [`Self::request`] signs fresh ones) and waits for the ack or nack of its `seq`.
    pub fn send_signed(
        &mut self,
        signed: &SignedRequest,
    ) -> Result<Result<(), NackReason>, SessionError> {
        let seq = signed.request.seq();
        self.send(&VehicleBound::Request(signed.clone()))?;
        self.wait_for("ack", seq, |m| match m {
            HostBound::Ack(s) if *s == seq => Some(Ok(())),
            HostBound::Nack { seq: s, reason } if *s == seq => Some(Err(*reason)),
            _ => None,
        })
    }

    /// A request that must be acked.
    pub fn require(&mut self, build: impl FnOnce(u32) -> Request) -> Result<(), SessionError> {
        let seq = self.next_request;
        self.request(build)?
            .map_err(|reason| SessionError::Nack { seq, reason })
    }

    /// Sends an operator command and waits for the answer.
    pub fn command(
        &mut self,
        command: protocol::Command,
    ) -> Result<Result<(), NackReason>, SessionError> {
        self.request(|seq| Request::Command(CommandRequest { seq, command }))
    }

    /// Exchanges heartbeats; returns the vehicle's. Picks the signing key for the vehicle's
    /// key id (module docs) and signs later requests for the session it announces.
    pub fn heartbeat(&mut self, hb: protocol::Heartbeat) -> Result<VehicleHeartbeat, SessionError> {
        self.send(&VehicleBound::Heartbeat(hb))?;
        let vehicle = self.wait_for("heartbeat", 0, |m| match m {
            HostBound::Heartbeat(h) => Some(*h),
            _ => None,
        })?;
        if let Some(signer) = self.signer.as_mut() {
            if signer.key_id() == vehicle.key_id {
                signer.set_session(vehicle.session);
                return Ok(vehicle);
            }
        }
        let key = match self.key.or_else(|| self.link.vehicle_key()) {
            Some(k) if k.id == vehicle.key_id => k,
            Some(k) => {
                return Err(SessionError::NoKey {
                    vehicle: vehicle.key_id,
                    host: format!("the host's key has id {}", k.id),
                })
            }
            None if vehicle.key_id == DEV_KEY_ID => KeyMaterial::development(),
            None if vehicle.key_id == NO_KEY_ID => {
                return Err(SessionError::NoKey {
                    vehicle: vehicle.key_id,
                    host: "which means it holds no key: its image embeds none, or its random \
                           generator failed at boot (no session; docs/hil.md)"
                        .to_string(),
                })
            }
            None => {
                return Err(SessionError::NoKey {
                    vehicle: vehicle.key_id,
                    host: "and the host has no key (no --key)".to_string(),
                })
            }
        };
        self.signer = Some(Signer::new(key.link_key(), vehicle.session));
        Ok(vehicle)
    }

    /// Lock-step exchange: sends a sensor frame, waits for the actuator command answering it
    /// (matched by sequence number) and takes the telemetry of the same step if it arrived.
    pub fn exchange(
        &mut self,
        frame: &SensorFrame,
    ) -> Result<(ActuatorCommand, Option<Telemetry>), SessionError> {
        self.send(&VehicleBound::Sensor(*frame))?;
        let seq = frame.seq;
        let cmd = self.wait_for("actuator command", seq, |m| match m {
            HostBound::Actuator(c) if c.seq == seq => Some(*c),
            _ => None,
        })?;
        // Telemetry follows the command in the same reply; take it if it is already here.
        if !self
            .inbox
            .iter()
            .any(|m| matches!(m, HostBound::Telemetry(t) if t.seq == seq))
        {
            self.pump(Duration::ZERO)?;
        }
        let tel = self
            .inbox
            .iter()
            .position(|m| matches!(m, HostBound::Telemetry(t) if t.seq == seq))
            .and_then(|p| self.inbox.remove(p))
            .and_then(|m| match m {
                HostBound::Telemetry(t) => Some(t),
                _ => None,
            });
        // Stale messages of older steps are of no further use.
        self.inbox
            .retain(|m| !matches!(m, HostBound::Actuator(_) | HostBound::Telemetry(_)));
        Ok((cmd, tel))
    }
}
