//! The controller step on its own (no supervisor, no guidance), each check against an
//! independent computation: the pitch limit against its defining trim balance in f64, the
//! low-authority branch against the measured state, and the lateral mirror symmetry of the
//! vehicle.
extern crate std;

use super::*;
use crate::config::{AutopilotConfig, DEFAULT_TUNING};
use crate::gains::ScheduleBuilder;
use crate::model::VehicleParams;
use crate::wire;

fn params() -> VehicleParams {
    let text = include_str!("../../../vehicles/hugin-1000.toml");
    toml::from_str(text).expect("vehicle parses")
}

fn config() -> Config {
    let p = params();
    let cfg = AutopilotConfig::default();
    let t = wire::tuning(&DEFAULT_TUNING);
    let model64 = ControlModel::<f64>::new(&p).expect("model");
    let schedule = ScheduleBuilder::new(
        t.synthesis(cfg.thrust_weight),
        f64::from(cfg.pole_reference_speed_mps),
    )
    .finish(&model64)
    .expect("synthesis");
    Config {
        model: ControlModel::<f32>::new(&p).expect("model"),
        schedule,
        limits: ActuatorLimits::of_vehicle(&p.actuation),
        gains: t.loop_gains(),
        references: ReferenceLimits::from_config(&cfg),
    }
}

/// A state off the references in every axis, at surge speed `u`.
fn nav(u: f32) -> NavState {
    NavState {
        velocity_water_mps: [u, 0.05, -0.03],
        rates_radps: [0.01, -0.02],
        pitch_rad: 0.04,
        yaw_rad: 0.3,
    }
}

fn refs() -> References {
    References {
        pitch_rad: -0.1,
        pitch_rate_radps: 0.0,
        yaw_rad: 0.1,
        yaw_rate_radps: 0.0,
        speed_mps: 1.8,
    }
}

/// The pitch limit is the tuning's or the angle whose trim deflection is 3/4 of the rudder
/// travel: at the fin limit, `|delta_per_sin| sin(lim) = 0.75 delta_max` with the trim
/// recomputed in f64 from the vehicle; with a tighter tuning limit, that limit.
#[test]
fn pitch_limit_is_the_fin_trim_limit_or_the_tuning_limit() {
    let mut c = config();
    c.gains.pitch_reference_limit_rad = 1.2;
    let model64 = ControlModel::<f64>::new(&params()).expect("model");
    let mut binds = 0;
    for u in [0.8f32, 1.5, 2.5] {
        let mut st = State::default();
        let d = step(&c, &mut st, &nav(u), &refs(), 0.1, 0.1);
        // The limit is taken before the speed reference starts (at 0 in a fresh state), so at
        // the scheduling speed of the measured u.
        let u_lim = f64::from(u.clamp(SCHEDULE_MIN_MPS, SCHEDULE_MAX_MPS));
        let (_, delta_per_sin) = model64.pitch_trim(u_lim);
        let delta_max = f64::from(c.limits.rudder_max_rad);
        let lim = f64::from(d.pitch_limit_rad);
        let tuning_limit = f64::from(c.gains.pitch_reference_limit_rad);
        // Where sin would exceed 1 the fins hold any angle: no fin limit.
        let fin_binds = 0.75 * delta_max < delta_per_sin.abs()
            && (0.75 * delta_max / delta_per_sin.abs()).asin() < tuning_limit;
        binds += usize::from(fin_binds);
        if fin_binds {
            let trim = delta_per_sin.abs() * lim.sin();
            assert!(
                (trim - 0.75 * delta_max).abs() < 1e-4 * delta_max,
                "u {u}: trim deflection at the limit {trim} != 0.75 * {delta_max}"
            );
        } else {
            assert_eq!(lim, tuning_limit, "u {u}");
        }
        let mut tight = c.clone();
        tight.gains.pitch_reference_limit_rad = (d.pitch_limit_rad * 0.5).max(0.01);
        let mut st = State::default();
        let d2 = step(&tight, &mut st, &nav(u), &refs(), 0.1, 0.1);
        assert_eq!(d2.pitch_limit_rad, tight.gains.pitch_reference_limit_rad);
    }
    assert!(binds > 0, "the fin limit binds at some speed");
}

/// Below the fins' authority speed the rudders stay neutral and the angle references sit on
/// the measured attitude; the propeller still answers the speed reference.
#[test]
fn below_authority_speed_rudders_are_neutral_and_references_follow_the_vehicle() {
    let c = config();
    let n = nav(0.5 * c.references.min_authority_speed_mps);
    let mut st = State::default();
    for _ in 0..5 {
        let d = step(&c, &mut st, &n, &refs(), 0.1, 0.1);
        assert!(d.low_authority);
        assert_eq!((d.dive_rudder_rad, d.steering_rudder_rad), (0.0, 0.0));
        assert_eq!(d.reference[0], n.pitch_rad);
        assert_eq!(d.reference[1], n.yaw_rad);
        assert!(d.rpm > 0.0, "the propeller drives towards 1.8 m/s: {d:?}");
    }
}

/// HUGIN is port-starboard symmetric: mirroring the lateral state and references (v, r, psi
/// and the yaw references negated) leaves thrust, dive rudder and sigma1 unchanged and
/// negates the steering rudder and sigma2, over a run of steps.
#[test]
fn the_step_is_symmetric_under_a_lateral_mirror() {
    let c = config();
    let (mut a, mut b) = (State::default(), State::default());
    for k in 0..30 {
        let t = k as f32 * 0.1;
        let n = NavState {
            velocity_water_mps: [1.4, 0.05 + 0.02 * t.sin(), -0.03],
            rates_radps: [0.01, -0.02 + 0.01 * t.cos()],
            pitch_rad: 0.04,
            yaw_rad: 0.3 - 0.01 * t,
        };
        let m = NavState {
            velocity_water_mps: [
                n.velocity_water_mps[0],
                -n.velocity_water_mps[1],
                n.velocity_water_mps[2],
            ],
            rates_radps: [n.rates_radps[0], -n.rates_radps[1]],
            yaw_rad: -n.yaw_rad,
            ..n
        };
        let r = refs();
        let rm = References {
            yaw_rad: -r.yaw_rad,
            yaw_rate_radps: -r.yaw_rate_radps,
            ..r
        };
        let da = step(&c, &mut a, &n, &r, 0.1, 0.1);
        let db = step(&c, &mut b, &m, &rm, 0.1, 0.1);
        let close = |x: f32, y: f32, what: &str| {
            assert!(
                (x - y).abs() <= 1e-4 * (1.0 + x.abs()),
                "step {k}: {what} {x} vs {y}"
            );
        };
        close(da.rpm, db.rpm, "rpm");
        close(da.dive_rudder_rad, db.dive_rudder_rad, "dive rudder");
        close(
            da.steering_rudder_rad,
            -db.steering_rudder_rad,
            "steering rudder",
        );
        close(da.sliding[0], db.sliding[0], "sigma1");
        close(da.sliding[1], -db.sliding[1], "sigma2");
        assert!(
            da.steering_rudder_rad.abs() > 1e-4,
            "the yaw law acts: {da:?}"
        );
    }
}
