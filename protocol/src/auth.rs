//! Request authentication: the wire types of a signed request, the tag, the host's signer and
//! the key file (SPEC.md section 9).
//!
//! # Design
//!
//! Every [`Request`] crosses the link inside a [`SignedRequest`]: the request and an [`Auth`]
//! block with the key id, the vehicle's session (its per-boot nonce, announced in its
//! [`VehicleHeartbeat`]), a counter the host increments per request, and a tag:
//!
//! ```text
//! tag = HMAC-SHA-256(key, "auv-auth-1" ++ key_id ++ session (u32 le) ++ counter (u32 le)
//!                         ++ postcard(request))[..8]
//! ```
//!
//! `postcard(request)` is the request's own encoding, variant index included, exactly the
//! bytes it has in the frame. Both ends compute it by serialising the request value into the
//! MAC (the `MacWriter` flavor), so the vehicle needs no copy of the received bytes, and the
//! MAC covers the value the vehicle acts on (SPEC.md section 9.1 on overlong varints). The
//! keyed HMAC state (key xor ipad / opad, two SHA-256 blocks) is computed per tag
//! ([`LinkKey`] says why).

use hmac::{Hmac, Mac};
use postcard::ser_flavors::Flavor;
use postcard_schema::Schema;
use serde::{Deserialize, Serialize};
use sha2::Sha256;

use crate::messages::{Heartbeat, Request, VehicleBound};

/// Length of a link key, bytes (256 bits).
pub const KEY_LEN: usize = 32;

/// Length of the tag on the wire, bytes: HMAC-SHA-256 truncated to its first 64 bits.
pub const TAG_LEN: usize = 8;

/// Domain-separation prefix of every MAC input (names this tag's construction).
pub const MAC_CONTEXT: &[u8] = b"auv-auth-1";

/// Key id of the development key ([`DEV_KEY`]): images built with the `dev-key` feature.
pub const DEV_KEY_ID: u8 = 0;

/// The development key: public, in this source file, so it authenticates nothing. Emulated
/// boards and CI images are built with it (feature `dev-key`); a vehicle in the water needs
/// a key from `host-sim keygen`.
pub const DEV_KEY: [u8; KEY_LEN] = *b"auv development key: not secret!";

/// Smallest session a vehicle draws: every session is then a 5-byte varint, so the length of
/// a signed request does not depend on the boot.
pub const MIN_SESSION: u32 = 1 << 28;

/// The session for 32 random bits `x`: `x` if at least [`MIN_SESSION`], else `x +
/// MIN_SESSION` (values in `[2^28, 2^29)` are then twice as likely; 31.9 bits of entropy).
pub const fn session_from_random(x: u32) -> u32 {
    if x < MIN_SESSION {
        x + MIN_SESSION
    } else {
        x
    }
}

/// The authentication block of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Schema)]
pub struct Auth {
    /// Which key signed the request (the vehicle announces its own in its heartbeat).
    pub key_id: u8,
    /// The vehicle's session: the per-boot nonce of its heartbeat.
    pub session: u32,
    /// Strictly increasing per session: the vehicle refuses a counter at or below the last one
    /// it accepted.
    pub counter: u32,
    /// The first [`TAG_LEN`] bytes of the HMAC-SHA-256 (module docs).
    pub tag: [u8; TAG_LEN],
}

/// A request and its authentication block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub struct SignedRequest {
    /// The request.
    pub request: Request,
    /// Its authentication block.
    pub auth: Auth,
}

/// The vehicle's heartbeat: its schema identity and what a host needs to sign requests.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct VehicleHeartbeat {
    /// Protocol version and schema fingerprint, as in the host's heartbeat.
    pub schema: Heartbeat,
    /// The key id the vehicle verifies with.
    pub key_id: u8,
    /// The vehicle's session, drawn at boot; requests must carry it.
    pub session: u32,
}

/// Requests refused by authentication since boot, by cause (saturating).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, Schema)]
pub struct AuthCounters {
    /// Key id not the vehicle's.
    pub unknown_key: u32,
    /// Session not the vehicle's current one.
    pub stale_session: u32,
    /// Tag mismatch.
    pub bad_tag: u32,
    /// Counter at or below the last accepted one.
    pub replayed: u32,
}

/// A link key with its id.
///
/// It holds the 32 key bytes, not the keyed HMAC state (two SHA-256 states and a block
/// buffer, ~200 bytes): the vehicle keeps it inside its autopilot, whose hot fields the
/// sensor step reaches by immediate offsets, and the key schedule (two SHA-256 blocks) per
/// verified request is cheap next to a step per frame.
#[derive(Clone)]
pub struct LinkKey {
    id: u8,
    bytes: [u8; KEY_LEN],
}

impl core::fmt::Debug for LinkKey {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        // Never the key material.
        f.debug_struct("LinkKey").field("id", &self.id).finish()
    }
}

impl LinkKey {
    /// The key `bytes` with id `id`.
    pub fn new(id: u8, bytes: &[u8; KEY_LEN]) -> Self {
        Self { id, bytes: *bytes }
    }

    /// The keyed HMAC state.
    fn keyed(&self) -> Hmac<Sha256> {
        // HMAC zero-pads a key shorter than the 64-byte SHA-256 block; doing it here gives
        // the fixed-size constructor, which has no error path.
        let mut block = [0u8; 64];
        for (b, k) in block.iter_mut().zip(&self.bytes) {
            *b = *k;
        }
        <Hmac<Sha256> as hmac::digest::KeyInit>::new(&block.into())
    }

    /// The development key ([`DEV_KEY`], id [`DEV_KEY_ID`]).
    pub fn development() -> Self {
        Self::new(DEV_KEY_ID, &DEV_KEY)
    }

    /// The key id.
    pub fn id(&self) -> u8 {
        self.id
    }

    /// The MAC after the whole input (module docs), before finalisation.
    fn mac(&self, session: u32, counter: u32, request: &Request) -> Hmac<Sha256> {
        let mut mac = self.keyed();
        mac.update(MAC_CONTEXT);
        mac.update(&[self.id]);
        mac.update(&session.to_le_bytes());
        mac.update(&counter.to_le_bytes());
        // The flavor cannot fail and these types have no fallible `Serialize`; were it to
        // fail, the partial MAC is returned, which matches no honest tag (fail closed).
        let mut writer = MacWriter(Some(mac));
        match postcard::serialize_with_flavor(request, &mut writer) {
            Ok(()) | Err(_) => {}
        }
        writer.0.take().unwrap_or_else(|| self.keyed())
    }

    /// The tag of `request` in `session` with `counter`.
    pub fn tag(&self, session: u32, counter: u32, request: &Request) -> [u8; TAG_LEN] {
        let full = self.mac(session, counter, request).finalize().into_bytes();
        let mut tag = [0u8; TAG_LEN];
        for (t, f) in tag.iter_mut().zip(full.iter()) {
            *t = *f;
        }
        tag
    }

    /// True if `auth.tag` is the tag of `request` under this key, `auth.session` and
    /// `auth.counter` (compared in constant time). The key id is not compared here.
    pub fn verify(&self, request: &Request, auth: &Auth) -> bool {
        self.mac(auth.session, auth.counter, request)
            .verify_truncated_left(&auth.tag)
            .is_ok()
    }
}

/// A postcard flavor that feeds every serialised byte into a MAC.
struct MacWriter(Option<Hmac<Sha256>>);

impl Flavor for &mut MacWriter {
    type Output = ();

    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        if let Some(mac) = self.0.as_mut() {
            mac.update(&[byte]);
        }
        Ok(())
    }

    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        if let Some(mac) = self.0.as_mut() {
            mac.update(bytes);
        }
        Ok(())
    }

    fn finalize(self) -> postcard::Result<()> {
        Ok(())
    }
}

/// The host's side: signs requests for one vehicle session with a counter of its own.
#[derive(Debug, Clone)]
pub struct Signer {
    key: LinkKey,
    session: u32,
    counter: u32,
}

impl Signer {
    /// A signer for `session` (from the vehicle's heartbeat); the first request gets counter 1.
    pub fn new(key: LinkKey, session: u32) -> Self {
        Self {
            key,
            session,
            counter: 0,
        }
    }

    /// The key's id.
    pub fn key_id(&self) -> u8 {
        self.key.id()
    }

    /// The session requests are signed for.
    pub fn session(&self) -> u32 {
        self.session
    }

    /// The counter of the last signed request.
    pub fn counter(&self) -> u32 {
        self.counter
    }

    /// A new vehicle session (the vehicle rebooted). The counter keeps rising: it only has to
    /// increase within a session, and a host that never reuses one cannot get it wrong.
    pub fn set_session(&mut self, session: u32) {
        self.session = session;
    }

    /// Signs `request` with the next counter. At `u32::MAX` the counter stays there, so every
    /// further request is refused as a replay until the vehicle starts a new session.
    pub fn sign_request(&mut self, request: Request) -> SignedRequest {
        self.counter = self.counter.saturating_add(1);
        let tag = self.key.tag(self.session, self.counter, &request);
        SignedRequest {
            auth: Auth {
                key_id: self.key.id(),
                session: self.session,
                counter: self.counter,
                tag,
            },
            request,
        }
    }

    /// [`Self::sign_request`] as a vehicle-bound message.
    pub fn sign(&mut self, request: Request) -> VehicleBound {
        VehicleBound::Request(self.sign_request(request))
    }
}

/// First word of a key file.
pub const KEY_FILE_MAGIC: &str = "auv-key-v1";

/// Why a key file was refused (the caller adds the file's name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyFileError {
    /// No line of the form `auv-key-v1 <key id> <64 hex digits>`.
    Format,
    /// The key id (line `line`) is not a decimal number in 0..=255.
    KeyId {
        /// Line number, from 1.
        line: usize,
    },
    /// The key (line `line`) is not 64 hex digits (`len` characters given).
    KeyHex {
        /// Line number, from 1.
        line: usize,
        /// Characters in the key field.
        len: usize,
    },
}

impl core::fmt::Display for KeyFileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::Format => write!(
                f,
                "no line `{KEY_FILE_MAGIC} <key id 0..=255> <64 hex digits>` (write one with `host-sim keygen`)"
            ),
            Self::KeyId { line } => {
                write!(f, "line {line}: key id is not a decimal number in 0..=255")
            }
            Self::KeyHex { line, len } => write!(
                f,
                "line {line}: key has {len} characters; it must be 64 hex digits (256 bits)"
            ),
        }
    }
}

/// Parses a key file: `#` comment lines, blank lines and one line
/// `auv-key-v1 <key id> <64 hex digits>`. Returns the key id and the key.
pub fn parse_key_file(text: &str) -> Result<(u8, [u8; KEY_LEN]), KeyFileError> {
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some(KEY_FILE_MAGIC) {
            continue;
        }
        let line = i + 1;
        let (Some(id), Some(hex), None) = (words.next(), words.next(), words.next()) else {
            return Err(KeyFileError::Format);
        };
        let id: u8 = id.parse().map_err(|_| KeyFileError::KeyId { line })?;
        let bad = KeyFileError::KeyHex {
            line,
            len: hex.chars().count(),
        };
        if hex.len() != 2 * KEY_LEN {
            return Err(bad);
        }
        let mut key = [0u8; KEY_LEN];
        for (k, pair) in key.iter_mut().zip(hex.as_bytes().chunks(2)) {
            let s = core::str::from_utf8(pair).map_err(|_| bad)?;
            *k = u8::from_str_radix(s, 16).map_err(|_| bad)?;
        }
        return Ok((id, key));
    }
    Err(KeyFileError::Format)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{Command, CommandRequest};

    #[test]
    fn sessions_are_five_byte_varints_and_keep_large_values() {
        for x in [0, 1, MIN_SESSION - 1, MIN_SESSION, u32::MAX] {
            let s = session_from_random(x);
            assert_eq!(crate::size::varint_len(s as usize), 5, "{x}");
            if x >= MIN_SESSION {
                assert_eq!(s, x);
            }
        }
    }

    #[test]
    fn dev_key_is_256_bits() {
        assert_eq!(DEV_KEY.len() * 8, 256);
    }

    /// RFC 4231 test case 2 ("Jefe"), recomputed with this crate's zero-padding constructor
    /// against the `hmac` crate's own: the padding is HMAC's.
    #[test]
    fn padded_key_is_hmac_of_the_key() {
        let key = [7u8; KEY_LEN];
        let ours = LinkKey::new(1, &key)
            .keyed()
            .chain_update(b"abc")
            .finalize();
        let theirs = <Hmac<Sha256> as Mac>::new_from_slice(&key)
            .unwrap()
            .chain_update(b"abc")
            .finalize();
        assert_eq!(ours.into_bytes(), theirs.into_bytes());
        // RFC 4231, test case 2: key "Jefe", data "what do ya want for nothing?".
        let mut jefe = [0u8; KEY_LEN];
        jefe[..4].copy_from_slice(b"Jefe");
        let t = LinkKey::new(1, &jefe)
            .keyed()
            .chain_update(b"what do ya want for nothing?")
            .finalize()
            .into_bytes();
        assert_eq!(
            t[..8],
            [0x5b, 0xdc, 0xc1, 0x46, 0xbf, 0x60, 0x75, 0x4e],
            "RFC 4231 test case 2"
        );
    }

    #[test]
    fn tag_covers_session_counter_key_and_request() {
        let key = LinkKey::new(3, &[9u8; KEY_LEN]);
        let r = Request::Command(CommandRequest {
            seq: 1,
            command: Command::Arm,
        });
        let t = key.tag(10, 1, &r);
        let auth = Auth {
            key_id: 3,
            session: 10,
            counter: 1,
            tag: t,
        };
        assert!(key.verify(&r, &auth));
        assert!(!key.verify(
            &r,
            &Auth {
                session: 11,
                ..auth
            }
        ));
        assert!(!key.verify(&r, &Auth { counter: 2, ..auth }));
        let other_id = LinkKey::new(4, &[9u8; KEY_LEN]);
        assert!(!other_id.verify(&r, &auth));
        let start = Request::Command(CommandRequest {
            seq: 1,
            command: Command::Start,
        });
        assert!(!key.verify(&start, &auth));
    }

    #[test]
    fn key_file_round_trip_and_errors() {
        let hex = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";
        let text = std::format!("# comment\n\n{KEY_FILE_MAGIC} 7 {hex}\n");
        let (id, key) = parse_key_file(&text).unwrap();
        assert_eq!((id, key[1], key[31]), (7, 0x11, 0xff));
        assert_eq!(parse_key_file("nothing"), Err(KeyFileError::Format));
        let bad_id = std::format!("{KEY_FILE_MAGIC} 256 {hex}");
        assert_eq!(
            parse_key_file(&bad_id),
            Err(KeyFileError::KeyId { line: 1 })
        );
        let short = std::format!("{KEY_FILE_MAGIC} 1 {}", &hex[..62]);
        assert_eq!(
            parse_key_file(&short),
            Err(KeyFileError::KeyHex { line: 1, len: 62 })
        );
        let not_hex = std::format!("{KEY_FILE_MAGIC} 1 {}zz", &hex[..62]);
        assert_eq!(
            parse_key_file(&not_hex),
            Err(KeyFileError::KeyHex { line: 1, len: 64 })
        );
    }
}
