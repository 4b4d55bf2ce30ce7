//! Linker setup, and the vehicle parameters generated from host-sim's vehicle file: both in
//! `../common/build_support.rs`, shared with the other board crates (its module docs say why
//! and how).

#[path = "../common/build_support.rs"]
mod build_support;

fn main() {
    build_support::link_with_memory_x();
    build_support::generate_vehicle();
    build_support::generate_key();
    // defmt's linker script (its log-string table) only with the `defmt` feature, so the
    // default image links exactly as before (cargo sets CARGO_FEATURE_DEFMT for build scripts).
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    }
}
