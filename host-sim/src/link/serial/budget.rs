//! The link budget of a serial port: whether a baud rate carries the control loop, from the
//! protocol's worst-case frame sizes at 8N1 (the parent module's doc, "Budget").

use super::{supported_bauds, SerialError};

/// Bits on the wire per byte at 8N1: start bit, 8 data bits, stop bit.
pub const BITS_PER_BYTE_8N1: u32 = 10;
/// Largest number of bytes one control step sends to the vehicle: a sensor frame.
pub const STEP_BYTES_UP: usize = protocol::MAX_SENSOR_FRAME;
/// Largest number of bytes one control step receives: the actuator command and telemetry.
pub const STEP_BYTES_DOWN: usize = protocol::MAX_ACTUATOR_FRAME + protocol::MAX_TELEMETRY_FRAME;
/// How the link uses the port's capacity at a loop rate (from [`link_budget`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkBudget {
    /// Baud rate.
    pub baud: u32,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Share of the baud rate the busier direction (vehicle to host) uses, 0..=1.
    pub busier_share: f64,
    /// Lock-step round trip (sensor frame up, then the reply down) as a share of the control
    /// period; above 1 the run is slower than real time on this link.
    pub round_trip_share: f64,
}

impl LinkBudget {
    /// A warning for the operator, when the lock-step round trip does not fit one period.
    pub fn warning(&self) -> Option<String> {
        (self.round_trip_share > 1.0).then(|| {
            format!(
                "warning: at {} baud a lock-step round trip ({} B) takes {:.0} % of the {} Hz \
                 period: the run will be slower than real time",
                self.baud,
                STEP_BYTES_UP + STEP_BYTES_DOWN,
                100.0 * self.round_trip_share,
                self.rate_hz
            )
        })
    }
}

fn line_bits_per_s(bytes: usize, rate_hz: f64) -> f64 {
    bytes as f64 * f64::from(BITS_PER_BYTE_8N1) * rate_hz
}

/// Checks that `baud` carries a control loop at `rate_hz` with the protocol's worst-case
/// frames ([`STEP_BYTES_UP`], [`STEP_BYTES_DOWN`]): [`SerialError::LinkTooSlow`] if the busier
/// direction does not fit, else the shares (module docs).
pub fn link_budget(baud: u32, rate_hz: f64) -> Result<LinkBudget, SerialError> {
    let busier = line_bits_per_s(STEP_BYTES_UP.max(STEP_BYTES_DOWN), rate_hz);
    let round_trip = line_bits_per_s(STEP_BYTES_UP + STEP_BYTES_DOWN, rate_hz);
    let budget = LinkBudget {
        baud,
        rate_hz,
        busier_share: busier / f64::from(baud),
        round_trip_share: round_trip / f64::from(baud),
    };
    if budget.busier_share > 1.0 {
        let suggested = supported_bauds()
            .find(|&b| f64::from(b) >= round_trip)
            .map_or_else(|| "(none supported)".to_string(), |b| b.to_string());
        return Err(SerialError::LinkTooSlow {
            baud,
            rate_hz,
            needed_baud: busier.ceil() as u64,
            suggested,
        });
    }
    Ok(budget)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_case_study_rate_fits_115200_but_not_9600() {
        let b = link_budget(115_200, 10.0).expect("fits");
        // 137 B down per step at 10 bits per byte and 10 Hz: 13,700 bit/s.
        let down = (protocol::MAX_ACTUATOR_FRAME + protocol::MAX_TELEMETRY_FRAME) as f64;
        assert!((b.busier_share - down * 100.0 / 115_200.0).abs() < 1e-12);
        assert!(b.warning().is_none());
        let e = link_budget(9600, 10.0).expect_err("too slow").to_string();
        assert!(e.contains("9600 baud cannot carry a 10 Hz loop"), "{e}");
        // 137 + 84 B a round trip need 22,100 bit/s: 19,200 is too slow for lock-step.
        assert!(e.contains("--baud 38400"), "{e}");
    }

    #[test]
    fn a_round_trip_longer_than_the_period_warns() {
        // 19,200 baud at 12 Hz: the busier direction fits (86 %), the round trip (138 %) does not.
        let b = link_budget(19_200, 12.0).expect("busier direction fits");
        assert!(b.busier_share <= 1.0 && b.round_trip_share > 1.0, "{b:?}");
        assert!(b
            .warning()
            .is_some_and(|w| w.contains("slower than real time")));
    }
}
