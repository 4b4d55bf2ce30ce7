//! Puts `memory.x` on the linker search path and links with cortex-m-rt's `link.x`.
//!
//! The linker arguments live here rather than in `.cargo/config.toml` so that they also apply
//! when the crate is built from the repository root (`cargo nopanic`), where cargo reads the
//! root's configuration, not this crate's.

use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("memory.x copies to OUT_DIR");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
