//! Servo-PWM outputs: an [`ActuatorCommand`] as three 50 Hz servo pulses (dive-rudder servo
//! δ_D, steering-rudder servo δ_S, thruster ESC), written through embedded-hal's
//! [`SetDutyCycle`], so a board crate only wires timer channels to pins.
//!
//! # Design
//! Calibration (standard RC servo PWM, [`ChannelCalibration::standard`]): period
//! [`SERVO_PERIOD_US`] = 20 000 µs (50 Hz), pulse 1000-2000 µs, 1500 µs neutral.
//! - **Rudders.** Deflection δ (rad, the command's sign convention) maps linearly from
//!   `0 → neutral_us` to `+full_scale → max_us` and `-full_scale → min_us`, each side on its
//!   own slope, so an asymmetric pulse range still puts zero deflection at neutral. The full
//!   scale is the vehicle's deflection limit `rudder_max_rad` (20°): the autopilot's whole
//!   travel uses the servo's whole pulse range, and the servo linkage must be set so that the
//!   range's ends are ±20° at the fin. Beyond ±full scale the pulse saturates at the end.
//! - **Thruster.** Propeller speed (RPM) maps the same way with full scale `rpm_max`
//!   (230 RPM): `-rpm_max → min_us`, `0 → neutral_us` (stopped), `+rpm_max → max_us`. The
//!   allocation may reverse the propeller (`control::allocation`), so the ESC must be a
//!   reversible one (e.g. 1100-1900 µs with 1500 µs stop: set the range accordingly). A linear
//!   pulse-to-RPM law is an open-loop approximation: an ESC without speed governing needs its
//!   throttle curve calibrated against measured RPM.
//! - **Safe by construction.** A NaN or infinite command, a mode other than
//!   [`Mode::Tracking`] (except a failsafe's controlled ascent, status bit `SURFACING`), or a
//!   calibration that [`PwmCalibration::validate`] would reject all give the neutral pulse:
//!   the autopilot's Idle, Armed, Complete and `Stop` Failsafe outputs are neutral by contract
//!   (propeller stopped, rudders neutral), and the output stage enforces that contract rather
//!   than trusting it. Every `f32` has a defined pulse; finite inputs map
//!   monotonically (non-decreasing, or non-increasing for a [`reversed`] channel).
//! - **Duty.** [`duty`] = round(pulse × max_duty / period): the timer's resolution is the
//!   HAL's business; a 1 MHz timer tick with a 20 000-count period makes the duty the pulse in
//!   µs.
//!
//! [`reversed`]: ChannelCalibration::reversed

use embedded_hal::pwm::{Error as _, ErrorKind, SetDutyCycle};
use protocol::{ActuatorCommand, Mode};

use crate::model::ActuationParams;

/// Servo PWM frame period, µs (50 Hz).
pub const SERVO_PERIOD_US: u16 = 20_000;
/// Servo PWM frame rate, Hz (1 / [`SERVO_PERIOD_US`]).
pub const SERVO_RATE_HZ: u32 = 50;
/// Standard servo pulse at one end of the travel, µs.
pub const STANDARD_MIN_US: u16 = 1000;
/// Standard servo neutral pulse, µs.
pub const STANDARD_NEUTRAL_US: u16 = 1500;
/// Standard servo pulse at the other end of the travel, µs.
pub const STANDARD_MAX_US: u16 = 2000;

/// One of the three outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Dive rudder (stern plane) servo, δ_D.
    DiveRudder,
    /// Steering rudder servo, δ_S.
    SteeringRudder,
    /// Thruster ESC.
    Thruster,
}

/// Calibration of one servo-PWM output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelCalibration {
    /// Command at the ends of the pulse range (rad for a rudder, RPM for the thruster); > 0
    /// and finite. Commands beyond ± this saturate.
    pub full_scale: f32,
    /// Pulse for `-full_scale` (or `+full_scale` when reversed), µs; default 1000.
    pub min_us: u16,
    /// Pulse for a zero command, µs; `min_us <= neutral_us <= max_us`; default 1500.
    pub neutral_us: u16,
    /// Pulse for `+full_scale` (or `-full_scale` when reversed), µs; `< period`; default 2000.
    pub max_us: u16,
    /// Positive commands shorten the pulse (a servo mounted mirrored); default false.
    pub reversed: bool,
}

impl ChannelCalibration {
    /// 1000-2000 µs, 1500 µs neutral, not reversed, `full_scale` at the ends.
    pub const fn standard(full_scale: f32) -> Self {
        Self {
            full_scale,
            min_us: STANDARD_MIN_US,
            neutral_us: STANDARD_NEUTRAL_US,
            max_us: STANDARD_MAX_US,
            reversed: false,
        }
    }

    fn check(&self, channel: Channel, period_us: u16) -> Result<(), CalibrationError> {
        if !(self.full_scale.is_finite() && self.full_scale > 0.0) {
            return Err(CalibrationError::FullScale {
                channel,
                value: self.full_scale,
            });
        }
        if !(self.min_us <= self.neutral_us && self.neutral_us <= self.max_us) {
            return Err(CalibrationError::PulseOrder { channel });
        }
        if self.max_us >= period_us {
            return Err(CalibrationError::PulseBeyondPeriod {
                channel,
                max_us: self.max_us,
            });
        }
        Ok(())
    }

    fn is_valid(&self) -> bool {
        // The period bound is the whole calibration's; only the channel's own checks here.
        self.check(Channel::Thruster, u16::MAX).is_ok()
    }

    /// Pulse width for `value`, µs (module docs): linear on each side of neutral, saturated at
    /// the range's ends, neutral for NaN, ±inf or an invalid calibration.
    pub fn pulse_us(&self, value: f32) -> u16 {
        if !value.is_finite() || !self.is_valid() {
            return self.neutral_us;
        }
        // value and full_scale are finite, full_scale > 0: the ratio is not NaN (it may
        // overflow to ±inf for a tiny full scale, which the clamp saturates).
        let x = (value / self.full_scale).clamp(-1.0, 1.0);
        let x = if self.reversed { -x } else { x };
        let neutral = f32::from(self.neutral_us);
        let us = if x >= 0.0 {
            neutral + x * (f32::from(self.max_us) - neutral)
        } else {
            neutral + x * (neutral - f32::from(self.min_us))
        };
        round_to_u16(us).clamp(self.min_us, self.max_us)
    }
}

/// Calibration of the three outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PwmCalibration {
    /// PWM frame period, µs (> every channel's `max_us`); default [`SERVO_PERIOD_US`].
    pub period_us: u16,
    /// Dive rudder servo; full scale in rad.
    pub dive_rudder: ChannelCalibration,
    /// Steering rudder servo; full scale in rad.
    pub steering_rudder: ChannelCalibration,
    /// Thruster ESC; full scale in RPM.
    pub thruster: ChannelCalibration,
}

/// A calibration value that failed [`PwmCalibration::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CalibrationError {
    /// The period is zero.
    Period,
    /// A channel's full scale is not finite and positive.
    FullScale {
        /// The channel.
        channel: Channel,
        /// Its full scale.
        value: f32,
    },
    /// A channel's pulses are not ordered `min_us <= neutral_us <= max_us`.
    PulseOrder {
        /// The channel.
        channel: Channel,
    },
    /// A channel's longest pulse does not fit in the period.
    PulseBeyondPeriod {
        /// The channel.
        channel: Channel,
        /// Its longest pulse, µs.
        max_us: u16,
    },
}

/// Pulse widths of the three outputs, µs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pulses {
    /// Dive rudder servo pulse, µs.
    pub dive_rudder_us: u16,
    /// Steering rudder servo pulse, µs.
    pub steering_rudder_us: u16,
    /// Thruster ESC pulse, µs.
    pub thruster_us: u16,
}

impl PwmCalibration {
    /// Standard 1000-2000 µs servos and ESC at 50 Hz, full scale at the vehicle's limits:
    /// `rudder_max_rad` for both rudders, `rpm_max` for the thruster (the limits the
    /// autopilot saturates its commands to).
    pub const fn standard(actuation: &ActuationParams) -> Self {
        Self {
            period_us: SERVO_PERIOD_US,
            dive_rudder: ChannelCalibration::standard(actuation.rudder_max_rad),
            steering_rudder: ChannelCalibration::standard(actuation.rudder_max_rad),
            thruster: ChannelCalibration::standard(actuation.rpm_max),
        }
    }

    /// Checks the period and every channel; the first failure is reported.
    pub fn validate(&self) -> Result<(), CalibrationError> {
        if self.period_us == 0 {
            return Err(CalibrationError::Period);
        }
        self.dive_rudder
            .check(Channel::DiveRudder, self.period_us)?;
        self.steering_rudder
            .check(Channel::SteeringRudder, self.period_us)?;
        self.thruster.check(Channel::Thruster, self.period_us)
    }

    /// Every output at its neutral pulse.
    pub const fn neutral(&self) -> Pulses {
        Pulses {
            dive_rudder_us: self.dive_rudder.neutral_us,
            steering_rudder_us: self.steering_rudder.neutral_us,
            thruster_us: self.thruster.neutral_us,
        }
    }

    /// The pulses for `cmd` (module docs): mapped in [`Mode::Tracking`] and in a failsafe's
    /// controlled ascent (status bit `SURFACING`), neutral in every other case.
    pub fn pulses(&self, cmd: &ActuatorCommand) -> Pulses {
        let ascent = cmd.mode == Mode::Failsafe && cmd.status & protocol::status::SURFACING != 0;
        match cmd.mode {
            _ if ascent => Pulses {
                dive_rudder_us: self.dive_rudder.pulse_us(cmd.dive_rudder_rad),
                steering_rudder_us: self.steering_rudder.pulse_us(cmd.steering_rudder_rad),
                thruster_us: self.thruster.pulse_us(cmd.rpm),
            },
            Mode::Tracking => Pulses {
                dive_rudder_us: self.dive_rudder.pulse_us(cmd.dive_rudder_rad),
                steering_rudder_us: self.steering_rudder.pulse_us(cmd.steering_rudder_rad),
                thruster_us: self.thruster.pulse_us(cmd.rpm),
            },
            Mode::Idle | Mode::Armed | Mode::Complete | Mode::Failsafe => self.neutral(),
        }
    }
}

/// Duty cycle for a `pulse_us` pulse in a `period_us` frame on a channel whose full duty is
/// `max_duty`: round(pulse × max_duty / period), at most `max_duty`; 0 for a zero period.
pub fn duty(pulse_us: u16, period_us: u16, max_duty: u16) -> u16 {
    let num = u32::from(pulse_us) * u32::from(max_duty) + u32::from(period_us / 2);
    let d = num.checked_div(u32::from(period_us)).unwrap_or(0);
    u16::try_from(d).unwrap_or(max_duty).min(max_duty)
}

/// Rounds to the nearest integer (halves away from zero) and saturates into `u16`; NaN gives 0.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
fn round_to_u16(x: f32) -> u16 {
    // `as` from a float saturates at the integer type's bounds and maps NaN to 0 (Rust
    // reference, "numeric cast"): it cannot wrap, which is what the lints guard against.
    libm::roundf(x) as u16
}

/// A channel write that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputError {
    /// The first channel that failed.
    pub channel: Channel,
    /// The HAL's error kind.
    pub kind: ErrorKind,
}

/// The three servo-PWM outputs, each any embedded-hal [`SetDutyCycle`] channel.
#[derive(Debug)]
pub struct ServoOutputs<D, S, T> {
    dive_rudder: D,
    steering_rudder: S,
    thruster: T,
    calibration: PwmCalibration,
    pulses: Pulses,
}

impl<D: SetDutyCycle, S: SetDutyCycle, T: SetDutyCycle> ServoOutputs<D, S, T> {
    /// Validates the calibration, then sets every output neutral. On a calibration error
    /// nothing is written. The channels must already be running at the calibration's period.
    pub fn new(
        dive_rudder: D,
        steering_rudder: S,
        thruster: T,
        calibration: PwmCalibration,
    ) -> Result<(Self, Result<(), OutputError>), CalibrationError> {
        calibration.validate()?;
        let mut out = Self {
            dive_rudder,
            steering_rudder,
            thruster,
            calibration,
            pulses: calibration.neutral(),
        };
        let written = out.write(calibration.neutral());
        Ok((out, written))
    }

    /// The calibration.
    pub fn calibration(&self) -> &PwmCalibration {
        &self.calibration
    }

    /// The pulses last commanded (written, unless [`write`](Self::write) reported a failure).
    pub fn pulses(&self) -> Pulses {
        self.pulses
    }

    /// Drives the outputs for `cmd` ([`PwmCalibration::pulses`]); returns the pulses.
    pub fn apply(&mut self, cmd: &ActuatorCommand) -> Result<Pulses, OutputError> {
        let p = self.calibration.pulses(cmd);
        self.write(p).map(|()| p)
    }

    /// Every output neutral.
    pub fn set_neutral(&mut self) -> Result<(), OutputError> {
        self.write(self.calibration.neutral())
    }

    /// Writes all three channels, even after one fails; reports the first failure.
    pub fn write(&mut self, p: Pulses) -> Result<(), OutputError> {
        let period = self.calibration.period_us;
        let d = set(&mut self.dive_rudder, p.dive_rudder_us, period)
            .map_err(|kind| (Channel::DiveRudder, kind));
        let s = set(&mut self.steering_rudder, p.steering_rudder_us, period)
            .map_err(|kind| (Channel::SteeringRudder, kind));
        let t = set(&mut self.thruster, p.thruster_us, period)
            .map_err(|kind| (Channel::Thruster, kind));
        self.pulses = p;
        d.and(s)
            .and(t)
            .map_err(|(channel, kind)| OutputError { channel, kind })
    }
}

fn set<C: SetDutyCycle>(ch: &mut C, pulse_us: u16, period_us: u16) -> Result<(), ErrorKind> {
    let d = duty(pulse_us, period_us, ch.max_duty_cycle());
    ch.set_duty_cycle(d).map_err(|e| e.kind())
}

#[cfg(test)]
#[path = "pwm_tests.rs"]
mod tests;
