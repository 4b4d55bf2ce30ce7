//! Shared test fixtures.
#![allow(dead_code)]
use firmware::model::VehicleParams;

/// The shipped HUGIN-1000 approximation (host-sim/vehicles/hugin-1000.toml).
pub fn hugin() -> VehicleParams {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../host-sim/vehicles/hugin-1000.toml"
    );
    let text = std::fs::read_to_string(path).expect("vehicle file");
    let p: VehicleParams = toml::from_str(&text).expect("vehicle parses");
    p.validate().expect("vehicle valid");
    p
}
