//! Request authentication (protocol SPEC.md section 9): every modified, foreign, replayed,
//! pre-reboot or truncated request is refused with its own reason, and the vehicle's state
//! (mission, tuning, limits, mode, last counter, everything but the refusal counters) is
//! provably unchanged: its whole `Debug` form is compared before and after, and a sensor step
//! afterwards gives bit-identical output to an untouched copy's.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::link::FirmwareLink;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use proptest::prelude::*;
use protocol::auth::LinkKey;
use protocol::{
    valid, Auth, AuthCounters, Command, CommandRequest, HostBound, Mode, NackReason, ParamUpload,
    Request, SensorFrame, SignedRequest, VehicleBound, HEARTBEAT,
};

const SESSION: u32 = 0xcafe_0bad;

fn key() -> LinkKey {
    common::test_key()
}

fn sign(key: &LinkKey, session: u32, counter: u32, request: Request) -> SignedRequest {
    SignedRequest {
        auth: Auth {
            key_id: key.id(),
            session,
            counter,
            tag: key.tag(session, counter, &request),
        },
        request,
    }
}

fn reply(ap: &mut Autopilot, s: &SignedRequest) -> Result<(), NackReason> {
    let seq = s.request.seq();
    match ap.handle(&VehicleBound::Request(s.clone())).last() {
        Some(HostBound::Ack(a)) if *a == seq => Ok(()),
        Some(HostBound::Nack { seq: n, reason }) if *n == seq => Err(*reason),
        other => panic!("unexpected reply {other:?}"),
    }
}

fn command(seq: u32, command: Command) -> Request {
    Request::Command(CommandRequest { seq, command })
}

/// A tuning other than the default that the vehicle accepts.
fn other_tuning(seq: u32) -> Request {
    let mut tuning = DEFAULT_TUNING;
    tuning.k_sigma_pitch *= 1.5;
    Request::Params(ParamUpload { seq, tuning })
}

fn mission(seq: u32) -> Request {
    let wp = |n: f32| protocol::Waypoint {
        position_ned_m: [n, 0.0, 50.0],
        speed_mps: 1.5,
        vertical: protocol::VerticalReference::Depth,
    };
    Request::Mission(protocol::MissionUpload {
        seq,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: 2,
        waypoints: [wp(0.0), wp(500.0)].into_iter().collect(),
    })
}

/// Heartbeat, a mission and Arm (counters 1 and 2): the vehicle is armed, so Start, Abort, a
/// tuning or a new mission would each change it.
fn armed() -> Autopilot {
    let mut ap = Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .expect("builds")
        .with_link_key(key(), SESSION);
    ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    reply(&mut ap, &sign(&key(), SESSION, 1, mission(1))).expect("mission");
    reply(&mut ap, &sign(&key(), SESSION, 2, command(2, Command::Arm))).expect("arm");
    assert_eq!(ap.mode(), Mode::Armed);
    ap
}

/// The requests a forger would want through, signed with the next counter (3).
fn wanted() -> Vec<SignedRequest> {
    [
        command(3, Command::Start),
        command(3, Command::Abort),
        command(3, Command::Shutdown),
        command(3, Command::SetSpeed(2.0)),
        other_tuning(3),
        mission(3),
    ]
    .into_iter()
    .map(|r| sign(&key(), SESSION, 3, r))
    .collect()
}

/// `text` without the bodies of `name { .. }` (flat structs only).
fn without(text: &str, name: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(name) {
        out.push_str(&rest[..i]);
        let end = rest[i..].find('}').map_or(rest.len(), |j| i + j + 1);
        out.push_str(name);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// `text` without refusal and link counters (telemetry's `None` before the first refusal
/// included).
fn without_counters(text: &str) -> String {
    without(&without(text, "AuthCounters"), "LinkCounters")
        .replace("Some(AuthCounters)", "AuthCounters")
        .replace("auth: None", "auth: AuthCounters")
}

/// Everything of the autopilot but its refusal and link counters.
fn state(ap: &Autopilot) -> String {
    without_counters(&format!("{ap:?}"))
}

fn frame(k: u32) -> SensorFrame {
    SensorFrame {
        seq: k,
        time_ms: 100 * k,
        position_ned_m: [1.0, 3.0, 50.0],
        attitude_rad: [0.0, 0.0, 0.1],
        velocity_body_mps: [1.5, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0; 3],
        valid: valid::ALL,
        altitude_m: None,
    }
}

/// `ap` is `before` in every respect but its refusal counters: same state, same next step.
fn assert_unchanged(ap: &Autopilot, before: &Autopilot) {
    assert_eq!(
        state(ap),
        state(before),
        "a refused request changed the vehicle"
    );
    assert_eq!(ap.mode(), Mode::Armed);
    assert_eq!(ap.tuning(), &DEFAULT_TUNING);
    let (mut a, mut b) = (ap.clone(), before.clone());
    let step = |x: &mut Autopilot| {
        let replies = x.handle(&VehicleBound::Sensor(frame(1)));
        without_counters(&format!("{replies:?}"))
    };
    assert_eq!(step(&mut a), step(&mut b));
}

fn refused(ap: &mut Autopilot, s: &SignedRequest, want: NackReason) {
    let before = ap.clone();
    assert_eq!(reply(ap, s), Err(want), "{s:?}");
    assert_unchanged(ap, &before);
}

#[test]
fn every_wanted_request_is_accepted_when_signed_correctly() {
    // The control: the refusals below are of requests that would otherwise change the vehicle.
    for s in wanted() {
        let mut ap = armed();
        let before = state(&ap);
        assert_eq!(reply(&mut ap, &s), Ok(()), "{:?}", s.request);
        assert_ne!(state(&ap), before, "{:?} changes the vehicle", s.request);
    }
}

#[test]
fn a_tag_from_another_key_is_bad_tag_and_an_unknown_key_id_is_unknown_key() {
    let other = LinkKey::new(common::TEST_KEY_ID, &[0xa5; protocol::auth::KEY_LEN]);
    let foreign = LinkKey::new(common::TEST_KEY_ID + 1, &common::TEST_KEY);
    let mut ap = armed();
    for s in wanted() {
        refused(
            &mut ap,
            &sign(&other, SESSION, 3, s.request.clone()),
            NackReason::BadTag,
        );
        refused(
            &mut ap,
            &sign(&foreign, SESSION, 3, s.request),
            NackReason::UnknownKey,
        );
    }
    let n = wanted().len() as u32;
    let c = ap.auth_counters();
    assert_eq!((c.bad_tag, c.unknown_key, c.replayed), (n, n, 0));
    // The counters reach the host in telemetry.
    let replies = ap.handle(&VehicleBound::Sensor(frame(1)));
    let Some(HostBound::Telemetry(t)) = replies.last() else {
        panic!("{replies:?}")
    };
    assert_eq!(t.auth, Some(c));
}

#[test]
fn a_replayed_frame_or_an_older_counter_is_replayed() {
    let mut ap = armed();
    // The mission (counter 1) and Arm (counter 2) again, byte for byte: replays.
    refused(
        &mut ap,
        &sign(&key(), SESSION, 2, command(2, Command::Arm)),
        NackReason::Replayed,
    );
    for s in wanted() {
        for counter in [0, 1, 2] {
            refused(
                &mut ap,
                &sign(&key(), SESSION, counter, s.request.clone()),
                NackReason::Replayed,
            );
        }
    }
    // An accepted request cannot be replayed either, even when it would be valid again.
    let speed = sign(&key(), SESSION, 7, command(9, Command::SetSpeed(1.0)));
    assert_eq!(reply(&mut ap, &speed), Ok(()));
    let before = ap.clone();
    assert_eq!(reply(&mut ap, &speed), Err(NackReason::Replayed));
    assert_eq!(state(&ap), state(&before));
    assert_eq!(
        ap.auth_counters().replayed,
        1 + 3 * wanted().len() as u32 + 1
    );
}

#[test]
fn a_request_from_before_a_reboot_is_stale_session() {
    // Recorded in the first boot's session, after the vehicle accepted them there.
    let recorded = wanted();
    let mut first = armed();
    assert_eq!(
        reply(&mut first, &recorded[0]),
        Ok(()),
        "accepted before the reboot"
    );
    // The reboot: same key, a new session; the host has set it up again.
    let rebooted_session = SESSION ^ 0x5a5a_0001;
    let mut ap = Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .expect("builds")
        .with_link_key(key(), rebooted_session);
    ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    reply(&mut ap, &sign(&key(), rebooted_session, 1, mission(1))).expect("mission");
    reply(
        &mut ap,
        &sign(&key(), rebooted_session, 2, command(2, Command::Arm)),
    )
    .expect("arm");
    for s in &recorded {
        refused(&mut ap, s, NackReason::StaleSession);
        // Editing the session field to the new one breaks the tag.
        let mut edited = s.clone();
        edited.auth.session = rebooted_session;
        refused(&mut ap, &edited, NackReason::BadTag);
    }
}

/// The payload of `s` as a vehicle-bound message.
fn payload(s: &SignedRequest) -> Vec<u8> {
    let mut buf = [0u8; protocol::MAX_VEHICLE_BOUND_PAYLOAD];
    postcard::to_slice(&VehicleBound::Request(s.clone()), &mut buf)
        .expect("encodes")
        .to_vec()
}

/// `bytes` as exactly one vehicle-bound message, as the vehicle's decoder reads a payload.
fn decode_exact(bytes: &[u8]) -> Option<VehicleBound> {
    match postcard::take_from_bytes::<VehicleBound>(bytes) {
        Ok((msg, [])) => Some(msg),
        _ => None,
    }
}

/// COBS (SPEC.md section 2.2) of `body`, and the delimiter.
fn cobs_frame(body: &[u8]) -> Vec<u8> {
    let mut out = vec![0];
    let mut code_at = 0;
    for &b in body {
        if b == 0 || out.len() - code_at == 255 {
            out[code_at] = (out.len() - code_at) as u8;
            code_at = out.len();
            out.push(0);
            if b == 0 {
                continue;
            }
        }
        out.push(b);
    }
    out[code_at] = (out.len() - code_at) as u8;
    out.push(0);
    out
}

/// Feeds `payload`, framed with a correct CRC (an attacker can compute one), through the
/// vehicle's link; returns the replies.
fn feed(link: &mut FirmwareLink, payload: &[u8]) -> Vec<HostBound> {
    let mut body = payload.to_vec();
    body.extend_from_slice(&protocol::framing::CRC32C.checksum(payload).to_le_bytes());
    let wire = cobs_frame(&body);
    let mut out = Vec::new();
    link.on_bytes(&wire, &mut common::Sink(&mut out))
        .expect("sink");
    protocol::HostDecoder::new().feed(&out).flatten().collect()
}

#[test]
fn a_truncated_tag_never_reaches_the_autopilot() {
    let mut link = FirmwareLink::new(armed());
    let before = link.autopilot.clone();
    for s in wanted() {
        let p = payload(&s);
        for cut in 1..=protocol::auth::TAG_LEN {
            let decode_errors = link.counters().decode_errors;
            let replies = feed(&mut link, &p[..p.len() - cut]);
            assert!(replies.is_empty(), "cut {cut}: {replies:?}");
            assert_eq!(link.counters().decode_errors, decode_errors + 1, "counted");
        }
    }
    assert_unchanged(&link.autopilot, &before);
    // The control: the whole frame is accepted.
    let replies = feed(&mut link, &payload(&wanted()[0]));
    assert_eq!(replies, [HostBound::Ack(3)]);
}

#[test]
fn a_flipped_bit_anywhere_is_refused_with_the_reason_of_its_field() {
    let mut link = FirmwareLink::new(armed());
    let before = link.autopilot.clone();
    for s in wanted() {
        let p = payload(&s);
        // The session is a 5-byte varint, the counter 1 byte: flips hit every field's bytes.
        assert!(s.auth.session >= 1 << 28 && s.auth.counter < 128);
        for bit in 0..8 * p.len() {
            let mut m = p.clone();
            m[bit / 8] ^= 1 << (bit % 8);
            let (at, b) = (bit / 8, bit % 8);
            let decode_errors = link.counters().decode_errors;
            let replies = feed(&mut link, &m);
            // The reason follows from what the flipped bytes decode to (a flip in a varint can
            // shift the fields after it), in the vehicle's order of checks.
            match (decode_exact(&m), replies.as_slice()) {
                (None, []) => assert_eq!(
                    link.counters().decode_errors,
                    decode_errors + 1,
                    "byte {at} bit {b}: dropped without a count"
                ),
                (Some(VehicleBound::Request(d)), [HostBound::Nack { reason, .. }]) => {
                    // What the tag covers (the value's canonical encoding) changed.
                    assert_ne!(payload(&d), p, "byte {at} bit {b}");
                    let want = if d.auth.key_id != s.auth.key_id {
                        NackReason::UnknownKey
                    } else if d.auth.session != s.auth.session {
                        NackReason::StaleSession
                    } else {
                        NackReason::BadTag
                    };
                    assert_eq!(*reason, want, "byte {at} bit {b}: {d:?}");
                }
                (decoded, replies) => panic!("byte {at} bit {b}: {decoded:?} -> {replies:?}"),
            }
        }
    }
    assert_unchanged(&link.autopilot, &before);
    let c = link.autopilot.auth_counters();
    assert!(
        c.bad_tag > 0 && c.unknown_key > 0 && c.stale_session > 0,
        "{c:?}"
    );
}

/// A random edit of a payload: flip, overwrite, insert, delete or truncate.
#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Set(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Truncate(usize),
}

fn apply(p: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut m = p.to_vec();
    for e in edits {
        let n = m.len().max(1);
        match *e {
            Edit::Flip(i, mask) => {
                if let Some(b) = m.get_mut(i % n) {
                    *b ^= mask.max(1);
                }
            }
            Edit::Set(i, v) => {
                if let Some(b) = m.get_mut(i % n) {
                    *b = v;
                }
            }
            Edit::Insert(i, v) => m.insert(i % (m.len() + 1), v),
            Edit::Delete(i) => {
                if !m.is_empty() {
                    m.remove(i % n);
                }
            }
            Edit::Truncate(k) => m.truncate(m.len().saturating_sub(1 + k % 16)),
        }
    }
    m
}

fn any_edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, v)| Edit::Flip(i, v)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, v)| Edit::Set(i, v)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, v)| Edit::Insert(i, v)),
        any::<usize>().prop_map(Edit::Delete),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// No random modification of a signed request is accepted: it is dropped by the decoder
    /// or refused, and the vehicle is unchanged.
    #[test]
    fn no_modified_signed_request_is_accepted(
        which in 0usize..6,
        edits in proptest::collection::vec(any_edit(), 1..4),
    ) {
        let s = &wanted()[which];
        let p = payload(s);
        let m = apply(&p, &edits);
        prop_assume!(m != p);
        // An edit that leaves an unsigned message (a heartbeat or a sensor frame cut out of
        // the request's bytes) is that message, which is not signed by design (SPEC.md
        // section 9.4); every other outcome must be a drop or a refusal.
        let unsigned = matches!(
            decode_exact(&m),
            Some(VehicleBound::Heartbeat(_) | VehicleBound::Sensor(_))
        );
        prop_assume!(!unsigned);
        // An overlong varint (which postcard's decoder accepts) can spell the same value in
        // other bytes: that is the signed request itself, not a modification of it (SPEC.md
        // section 9.1), and it is accepted once, as the original would be.
        let same = matches!(decode_exact(&m), Some(VehicleBound::Request(d)) if payload(&d) == p);
        prop_assume!(!same);
        let mut link = FirmwareLink::new(armed());
        let before = link.autopilot.clone();
        let replies = feed(&mut link, &m);
        prop_assert!(
            replies.iter().all(|r| matches!(r, HostBound::Nack { .. })),
            "{edits:?}: {replies:?}"
        );
        prop_assert_eq!(state(&link.autopilot), state(&before));
        let c: AuthCounters = link.autopilot.auth_counters();
        let refusals = c.bad_tag + c.unknown_key + c.stale_session + c.replayed;
        prop_assert_eq!(refusals as usize, replies.len());
    }
}
