//! Board images for the emulator tests: where they are and whether they are stale.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The repository root (the parent of `tests/`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Newest modification time of the files under `dir`.
pub fn newest(dir: &Path) -> SystemTime {
    let mut t = SystemTime::UNIX_EPOCH;
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = entry.path();
        let m = if p.is_dir() {
            newest(&p)
        } else {
            entry
                .metadata()
                .and_then(|m| m.modified())
                .unwrap_or(SystemTime::UNIX_EPOCH)
        };
        t = t.max(m);
    }
    t
}

/// Panics, naming `build` (the cargo command), unless `elf` exists and is newer than every
/// file under the repository-relative `sources`.
pub fn assert_fresh(elf: &Path, sources: &[&str], build: &str) {
    let built = std::fs::metadata(elf)
        .and_then(|m| m.modified())
        .unwrap_or_else(|e| {
            panic!(
                "board image {} is missing ({e}): build it with `{build}`",
                elf.display()
            )
        });
    let root = repo_root();
    for src in sources {
        assert!(
            newest(&root.join(src)) <= built,
            "board image {} is older than {src}: rebuild it with `{build}`",
            elf.display()
        );
    }
}
