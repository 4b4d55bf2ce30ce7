//! Validation of a sensor frame before the supervisor lets it reach the loop.

use protocol::{valid, SensorFrame};

/// Why a frame was rejected (telemetry carries one counter of rejected frames).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// A value is NaN or infinite.
    NonFinite,
    /// A value is outside the physically possible range.
    OutOfRange,
    /// A sensor group is flagged invalid.
    NotValid,
    /// Sequence number or time did not increase.
    OutOfOrder,
}

/// Checks one frame: every value finite, every sensor group valid, every value physically
/// possible, and `seq` and `time_ms` increasing past the last accepted frame's.
pub fn check_frame(
    f: &SensorFrame,
    last_seq: Option<u32>,
    last_time_ms: Option<u32>,
) -> Result<(), Rejection> {
    let groups = [
        &f.position_ned_m,
        &f.attitude_rad,
        &f.velocity_body_mps,
        &f.rates_body_radps,
    ];
    if !groups.iter().all(|g| g.iter().all(|x| x.is_finite())) {
        return Err(Rejection::NonFinite);
    }
    if f.valid & valid::ALL != valid::ALL {
        return Err(Rejection::NotValid);
    }
    let half_pi = core::f32::consts::FRAC_PI_2;
    let in_range = f.position_ned_m.iter().all(|x| x.abs() < 1.0e6)
        && f.attitude_rad[0].abs() <= core::f32::consts::PI
        && f.attitude_rad[1].abs() < half_pi
        && f.attitude_rad[2].abs() <= 4.0 * core::f32::consts::PI
        && f.velocity_body_mps.iter().all(|x| x.abs() <= 10.0)
        && f.rates_body_radps.iter().all(|x| x.abs() <= 5.0);
    if !in_range {
        return Err(Rejection::OutOfRange);
    }
    let seq_ok = last_seq.is_none_or(|s| f.seq > s);
    let time_ok = last_time_ms.is_none_or(|t| f.time_ms > t);
    if !(seq_ok && time_ok) {
        return Err(Rejection::OutOfOrder);
    }
    Ok(())
}
