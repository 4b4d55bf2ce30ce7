//! Tests of servo-PWM mapping.
use super::*;
use proptest::prelude::*;

const DEG: f32 = core::f32::consts::PI / 180.0;

fn hugin() -> PwmCalibration {
    // HUGIN's limits (vehicles/hugin-1000.toml): 20 deg, 230 RPM.
    PwmCalibration {
        period_us: 20_000,
        dive_rudder: ChannelCalibration::standard(20.0 * DEG),
        steering_rudder: ChannelCalibration::standard(20.0 * DEG),
        thruster: ChannelCalibration::standard(230.0),
    }
}

fn tracking(rpm: f32, dive: f32, steer: f32) -> ActuatorCommand {
    ActuatorCommand {
        seq: 7,
        rpm,
        dive_rudder_rad: dive,
        steering_rudder_rad: steer,
        mode: Mode::Tracking,
        status: 0,
    }
}

#[test]
fn endpoints_neutral_and_hand_computed_points() {
    let c = hugin();
    let r = c.dive_rudder;
    assert_eq!(r.pulse_us(0.0), 1500);
    assert_eq!(r.pulse_us(-0.0), 1500);
    assert_eq!(r.pulse_us(20.0 * DEG), 2000);
    assert_eq!(r.pulse_us(-20.0 * DEG), 1000);
    // 10/20 of the 500 µs half range: 1500 + 250.
    assert_eq!(r.pulse_us(10.0 * DEG), 1750);
    // -5/20 × 500 = -125.
    assert_eq!(r.pulse_us(-5.0 * DEG), 1375);
    // 1 deg: 500/20 = 25 µs per degree.
    assert_eq!(r.pulse_us(1.0 * DEG), 1525);
    let t = c.thruster;
    assert_eq!(t.pulse_us(230.0), 2000);
    assert_eq!(t.pulse_us(-230.0), 1000);
    // 115/230 × 500 = 250; 46/230 × 500 = 100; -23/230 × 500 = -50.
    assert_eq!(t.pulse_us(115.0), 1750);
    assert_eq!(t.pulse_us(46.0), 1600);
    assert_eq!(t.pulse_us(-23.0), 1450);
    // 1/230 × 500 = 2.17 µs rounds to 2; 0.5 RPM is 1.087 µs, rounds to 1.
    assert_eq!(t.pulse_us(1.0), 1502);
    assert_eq!(t.pulse_us(0.5), 1501);
}

#[test]
fn asymmetric_range_keeps_zero_at_neutral() {
    // A reversible thruster ESC with 1100-1900 µs and a 1520 µs stop point.
    let t = ChannelCalibration {
        full_scale: 200.0,
        min_us: 1100,
        neutral_us: 1520,
        max_us: 1900,
        reversed: false,
    };
    assert_eq!(t.pulse_us(0.0), 1520);
    assert_eq!(t.pulse_us(200.0), 1900);
    assert_eq!(t.pulse_us(-200.0), 1100);
    // +50/200 of 380 = 95; -50/200 of 420 = -105.
    assert_eq!(t.pulse_us(50.0), 1615);
    assert_eq!(t.pulse_us(-50.0), 1415);
}

#[test]
fn reversed_channel_mirrors_about_neutral() {
    let mut r = ChannelCalibration::standard(20.0 * DEG);
    r.reversed = true;
    assert_eq!(r.pulse_us(20.0 * DEG), 1000);
    assert_eq!(r.pulse_us(-20.0 * DEG), 2000);
    assert_eq!(r.pulse_us(10.0 * DEG), 1250);
    assert_eq!(r.pulse_us(0.0), 1500);
}

#[test]
fn saturation_and_non_finite() {
    let t = hugin().thruster;
    assert_eq!(t.pulse_us(231.0), 2000);
    assert_eq!(t.pulse_us(1e9), 2000);
    assert_eq!(t.pulse_us(f32::MAX), 2000);
    assert_eq!(t.pulse_us(f32::MIN), 1000);
    assert_eq!(t.pulse_us(-500.0), 1000);
    assert_eq!(t.pulse_us(f32::NAN), 1500);
    assert_eq!(t.pulse_us(-f32::NAN), 1500);
    assert_eq!(t.pulse_us(f32::INFINITY), 1500);
    assert_eq!(t.pulse_us(f32::NEG_INFINITY), 1500);
    // A tiny full scale: value / full_scale overflows to inf, which must saturate.
    let tiny = ChannelCalibration::standard(1e-38);
    assert_eq!(tiny.pulse_us(1e38), 2000);
    assert_eq!(tiny.pulse_us(-1e38), 1000);
}

#[test]
fn invalid_calibration_gives_neutral_and_is_rejected() {
    for fs in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let c = ChannelCalibration::standard(fs);
        assert_eq!(c.pulse_us(1.0), 1500, "full scale {fs}");
        assert_eq!(c.pulse_us(-1e6), 1500, "full scale {fs}");
    }
    let mut bad = ChannelCalibration::standard(1.0);
    bad.neutral_us = 2100;
    assert_eq!(bad.pulse_us(1.0), 2100);
    let mut cal = hugin();
    cal.steering_rudder = bad;
    assert_eq!(
        cal.validate(),
        Err(CalibrationError::PulseOrder {
            channel: Channel::SteeringRudder
        })
    );
    let mut cal = hugin();
    cal.thruster.full_scale = -3.0;
    assert_eq!(
        cal.validate(),
        Err(CalibrationError::FullScale {
            channel: Channel::Thruster,
            value: -3.0
        })
    );
    let mut cal = hugin();
    cal.period_us = 2000;
    assert_eq!(
        cal.validate(),
        Err(CalibrationError::PulseBeyondPeriod {
            channel: Channel::DiveRudder,
            max_us: 2000
        })
    );
    cal.period_us = 0;
    assert_eq!(cal.validate(), Err(CalibrationError::Period));
    assert_eq!(hugin().validate(), Ok(()));
}

#[test]
fn standard_calibration_from_vehicle_limits() {
    let a = ActuationParams {
        fin_lift_per_u2: 1.0,
        x_fin_m: -1.0,
        fin_scale: 1.0,
        thrust_per_rpm2: 1e-3,
        propeller_time_constant_s: 1.0,
        rpm_max: 230.0,
        rudder_max_rad: 20.0 * DEG,
        rudder_rate_max_radps: 0.17,
    };
    assert_eq!(PwmCalibration::standard(&a), hugin());
}

#[test]
fn only_tracking_moves_the_outputs() {
    let c = hugin();
    let cmd = tracking(115.0, -10.0 * DEG, 5.0 * DEG);
    assert_eq!(
        c.pulses(&cmd),
        Pulses {
            dive_rudder_us: 1250,
            steering_rudder_us: 1625,
            thruster_us: 1750
        }
    );
    for mode in [Mode::Idle, Mode::Armed, Mode::Complete, Mode::Failsafe] {
        let p = c.pulses(&ActuatorCommand { mode, ..cmd });
        assert_eq!(p, c.neutral(), "{mode:?}");
    }
}

#[test]
fn duty_hand_computed() {
    // 1 MHz tick, 20 000-count period: duty = pulse in µs.
    assert_eq!(duty(1500, 20_000, 20_000), 1500);
    assert_eq!(duty(1000, 20_000, 20_000), 1000);
    // 16-bit full scale: 1500 × 65535 / 20000 = 4915.125; 2000 × ... = 6553.5 rounds up.
    assert_eq!(duty(1500, 20_000, 65_535), 4915);
    assert_eq!(duty(2000, 20_000, 65_535), 6554);
    // 1000 counts: 1.5 ms / 20 ms = 7.5 % → 75.
    assert_eq!(duty(1500, 20_000, 1000), 75);
    // Pulse longer than the period: full duty; zero period: off.
    assert_eq!(duty(30_000, 20_000, 1000), 1000);
    assert_eq!(duty(1500, 0, 1000), 0);
    assert_eq!(duty(u16::MAX, 1, u16::MAX), u16::MAX);
}

/// A [`SetDutyCycle`] test double: records the last duty, optionally fails.
#[derive(Debug)]
struct FakePwm {
    max: u16,
    duty: Option<u16>,
    writes: u32,
    fail: bool,
}

impl FakePwm {
    fn new(max: u16) -> Self {
        Self {
            max,
            duty: None,
            writes: 0,
            fail: false,
        }
    }
}

#[derive(Debug)]
struct FakeError;

impl embedded_hal::pwm::Error for FakeError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Other
    }
}

impl embedded_hal::pwm::ErrorType for FakePwm {
    type Error = FakeError;
}

impl SetDutyCycle for FakePwm {
    fn max_duty_cycle(&self) -> u16 {
        self.max
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), FakeError> {
        self.writes += 1;
        if self.fail {
            return Err(FakeError);
        }
        assert!(duty <= self.max);
        self.duty = Some(duty);
        Ok(())
    }
}

#[test]
fn driver_is_neutral_at_construction_and_follows_commands() {
    // Three resolutions: 1 MHz tick (duty = µs), 16-bit, and a coarse 1000-count timer.
    let (mut out, written) = ServoOutputs::new(
        FakePwm::new(20_000),
        FakePwm::new(65_535),
        FakePwm::new(1000),
        hugin(),
    )
    .expect("valid calibration");
    assert_eq!(written, Ok(()));
    assert_eq!(out.dive_rudder.duty, Some(1500));
    assert_eq!(out.steering_rudder.duty, Some(4915));
    assert_eq!(out.thruster.duty, Some(75));

    let p = out
        .apply(&tracking(230.0, 20.0 * DEG, -20.0 * DEG))
        .expect("writes");
    assert_eq!(p, out.pulses());
    assert_eq!(out.dive_rudder.duty, Some(2000));
    // 1000 × 65535 / 20000 = 3276.75.
    assert_eq!(out.steering_rudder.duty, Some(3277));
    // 2000 / 20000 × 1000.
    assert_eq!(out.thruster.duty, Some(100));

    out.apply(&ActuatorCommand {
        mode: Mode::Failsafe,
        ..tracking(230.0, 0.2, 0.2)
    })
    .expect("writes");
    assert_eq!(out.dive_rudder.duty, Some(1500));
    assert_eq!(out.thruster.duty, Some(75));
}

#[test]
fn driver_rejects_bad_calibration_without_writing() {
    let mut cal = hugin();
    cal.dive_rudder.full_scale = 0.0;
    let r = ServoOutputs::new(FakePwm::new(100), FakePwm::new(100), FakePwm::new(100), cal);
    assert!(matches!(
        r,
        Err(CalibrationError::FullScale {
            channel: Channel::DiveRudder,
            ..
        })
    ));
}

#[test]
fn a_failing_channel_is_named_and_the_others_still_written() {
    let (mut out, _) = ServoOutputs::new(
        FakePwm::new(20_000),
        FakePwm::new(20_000),
        FakePwm::new(20_000),
        hugin(),
    )
    .expect("valid calibration");
    out.steering_rudder.fail = true;
    let r = out.apply(&tracking(46.0, 1.0 * DEG, 0.0));
    assert_eq!(
        r,
        Err(OutputError {
            channel: Channel::SteeringRudder,
            kind: ErrorKind::Other
        })
    );
    assert_eq!(out.dive_rudder.duty, Some(1525));
    assert_eq!(out.thruster.duty, Some(1600));
    assert_eq!(out.thruster.writes, 2);
    out.dive_rudder.fail = true;
    let r = out.set_neutral();
    assert_eq!(r.map_err(|e| e.channel), Err(Channel::DiveRudder));
    assert_eq!(out.thruster.duty, Some(1500));
}

/// Independent f64 recomputation of the mapping, for the property test.
fn reference_us(c: &ChannelCalibration, v: f32) -> f64 {
    let x = (f64::from(v) / f64::from(c.full_scale)).clamp(-1.0, 1.0);
    let n = f64::from(c.neutral_us);
    if x >= 0.0 {
        n + x * (f64::from(c.max_us) - n)
    } else {
        n + x * (n - f64::from(c.min_us))
    }
}

proptest! {
    #[test]
    fn monotone_bounded_and_within_half_a_microsecond(
        a in -1e4f32..1e4,
        b in -1e4f32..1e4,
        fs in 1e-3f32..1e3,
        min in 500u16..1500,
        up in 0u16..600,
        down in 0u16..600,
    ) {
        let c = ChannelCalibration {
            full_scale: fs,
            min_us: min,
            neutral_us: min + down,
            max_us: min + down + up,
            reversed: false,
        };
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        prop_assert!(c.pulse_us(lo) <= c.pulse_us(hi));
        let p = c.pulse_us(a);
        prop_assert!(c.min_us <= p && p <= c.max_us);
        // f32 arithmetic then rounding: within 0.5 µs plus f32 rounding of a ~2000 value.
        prop_assert!((f64::from(p) - reference_us(&c, a)).abs() <= 0.5 + 1e-3);
        let r = ChannelCalibration { reversed: true, ..c };
        prop_assert!(r.pulse_us(lo) >= r.pulse_us(hi));
    }
}
