//! Linker setup for the chip the feature selects (`memory-f405.x` or `memory-l475.x`), the
//! vehicle parameters generated from host-sim's vehicle file, and the link key (`AUV_KEY_FILE`
//! or the `dev-key` feature; the build fails without either): all in
//! `../common/build_support.rs`, shared with mps2-an386 (its module docs say why and how).

#[path = "../common/build_support.rs"]
mod build_support;

fn main() {
    let f405 = std::env::var_os("CARGO_FEATURE_STM32F405").is_some();
    let l475 = std::env::var_os("CARGO_FEATURE_STM32L475").is_some();
    let memory = match (f405, l475) {
        (true, false) => "memory-f405.x",
        (false, true) => "memory-l475.x",
        (f405, l475) => panic!(
            "features stm32f405 = {f405}, stm32l475 = {l475}: enable exactly one \
             (`cargo board-stm32` or `cargo board-l475` from the repository root)"
        ),
    };
    build_support::link_with_memory(memory);
    build_support::generate_vehicle();
    build_support::generate_key();
}
