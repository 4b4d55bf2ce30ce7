//! Shared test fixtures.
#![allow(dead_code)]
use firmware::model::VehicleParams;

/// The shipped HUGIN-1000 approximation (vehicles/hugin-1000.toml).
pub fn hugin() -> VehicleParams {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../vehicles/hugin-1000.toml");
    let text = std::fs::read_to_string(path).expect("vehicle file");
    let p: VehicleParams = toml::from_str(&text).expect("vehicle parses");
    p.validate().expect("vehicle valid");
    p
}

/// Byte sink for `FirmwareLink` output in tests: appends everything written.
pub struct Sink<'a>(pub &'a mut Vec<u8>);

impl embedded_io::ErrorType for Sink<'_> {
    type Error = core::convert::Infallible;
}

impl embedded_io::Write for Sink<'_> {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}
