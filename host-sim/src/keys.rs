//! Link keys on the host: `host-sim keygen`, key files (`--key FILE`), the fresh key of an
//! in-process run, and the session nonce an in-process vehicle draws (protocol SPEC.md
//! section 9).
//!
//! # Design
//! A key file is text, one line `auv-key-v1 <key id> <64 hex digits>` ([`protocol::auth`]
//! parses it; the board build scripts read the same format). `keygen` takes the key from the
//! operating system's generator (`getrandom`) and creates the file with mode 0600, refusing to
//! overwrite one. An in-process run draws a fresh key and session the same way, so no run
//! needs setup and no two runs share a key.

use std::fmt;
use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};
use protocol::auth::{self, LinkKey, KEY_FILE_MAGIC, KEY_LEN};

/// Key id of the key an in-process run draws (and `keygen`'s default).
pub const DEFAULT_KEY_ID: u8 = 1;

/// A link key: id and the 256 key bits.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct KeyMaterial {
    /// Key id, 0..=254 (255 is what a vehicle without a key announces).
    pub id: u8,
    /// The key.
    pub bytes: [u8; KEY_LEN],
}

impl fmt::Debug for KeyMaterial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Never the key bits.
        f.debug_struct("KeyMaterial").field("id", &self.id).finish()
    }
}

impl KeyMaterial {
    /// A fresh key with id `id` from the operating system's random generator.
    pub fn random(id: u8) -> Result<Self> {
        let mut bytes = [0u8; KEY_LEN];
        getrandom::fill(&mut bytes)
            .map_err(|e| anyhow::anyhow!("the operating system's random generator failed: {e}"))?;
        Ok(Self { id, bytes })
    }

    /// The public development key of `dev-key` images (it authenticates nothing).
    pub fn development() -> Self {
        Self {
            id: auth::DEV_KEY_ID,
            bytes: auth::DEV_KEY,
        }
    }

    /// The keyed HMAC state.
    pub fn link_key(&self) -> LinkKey {
        LinkKey::new(self.id, &self.bytes)
    }

    /// Reads a key file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read key file {}", path.display()))?;
        let (id, bytes) = auth::parse_key_file(&text)
            .map_err(|e| anyhow::anyhow!("key file {}: {e}", path.display()))?;
        check_id(id, path)?;
        Ok(Self { id, bytes })
    }

    /// The key file's text.
    pub fn to_file_text(&self) -> String {
        let hex: String = self.bytes.iter().map(|b| format!("{b:02x}")).collect();
        format!(
            "# AUV link key (HMAC-SHA-256), written by `host-sim keygen`. Secret: never commit it.\n\
             {KEY_FILE_MAGIC} {} {hex}\n",
            self.id
        )
    }
}

fn check_id(id: u8, path: &Path) -> Result<()> {
    if id == firmware::autopilot::auth::NO_KEY_ID {
        bail!(
            "key file {}: key id {id} is out of range 0..={} ({id} means \"no key\")",
            path.display(),
            id - 1
        );
    }
    Ok(())
}

/// `host-sim keygen`: a fresh key with id `id` written to `path` (mode 0600; an existing file
/// is not overwritten).
pub fn keygen(path: &Path, id: u8) -> Result<KeyMaterial> {
    check_id(id, Path::new("(--key-id)"))?;
    let key = KeyMaterial::random(id)?;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(0o600);
    }
    let mut file = options.open(path).with_context(|| {
        format!(
            "cannot create key file {} (an existing key file is never overwritten)",
            path.display()
        )
    })?;
    file.write_all(key.to_file_text().as_bytes())
        .with_context(|| format!("cannot write key file {}", path.display()))?;
    Ok(key)
}

/// A session nonce for a vehicle this process runs (in-process), from the operating system's
/// random generator, as a board's hardware generator would draw it at boot (at least
/// `protocol::auth::MIN_SESSION`).
pub fn random_session() -> Result<u32> {
    let mut b = [0u8; 4];
    getrandom::fill(&mut b)
        .map_err(|e| anyhow::anyhow!("the operating system's random generator failed: {e}"))?;
    Ok(auth::session_from_random(u32::from_le_bytes(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keygen_writes_a_private_file_that_reads_back_and_never_overwrites() {
        let dir = std::env::temp_dir().join(format!("host-sim-keygen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("k.auv");
        let _ = std::fs::remove_file(&path);
        let written = keygen(&path, 9).unwrap();
        assert_eq!(KeyMaterial::read(&path).unwrap(), written);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o600);
        }
        let again = keygen(&path, 9).unwrap_err().to_string();
        assert!(again.contains("never overwritten"), "{again}");
        assert_eq!(KeyMaterial::read(&path).unwrap(), written);
        // Two keys from the generator differ (a stuck generator would not).
        assert_ne!(
            KeyMaterial::random(1).unwrap(),
            KeyMaterial::random(1).unwrap()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn key_id_255_is_refused_with_its_range() {
        let e = keygen(Path::new("/nonexistent/k"), 255)
            .unwrap_err()
            .to_string();
        assert!(e.contains("key id 255 is out of range 0..=254"), "{e}");
    }

    #[test]
    fn debug_never_shows_the_key() {
        let k = KeyMaterial {
            id: 3,
            bytes: [0xab; KEY_LEN],
        };
        assert!(!format!("{k:?}").contains("ab"));
    }
}
