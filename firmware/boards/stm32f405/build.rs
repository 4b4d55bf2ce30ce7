//! Linker setup, and the vehicle parameters generated from host-sim's vehicle file: both in
//! `../common/build_support.rs`, shared with mps2-an386 (its module docs say why and how).

#[path = "../common/build_support.rs"]
mod build_support;

fn main() {
    build_support::link_with_memory_x();
    build_support::generate_vehicle();
    build_support::generate_key();
}
