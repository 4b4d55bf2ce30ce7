//! The two sliding-mode laws on their own (`control::surge_pitch`, `control::yaw`), against
//! closed forms on the shipped vehicle's control model:
//! - on the linear-plus-`f` control model the law is derived for, the sliding surface obeys
//!   `sigma_dot = -k_sigma sigma`, so `sigma(t) = sigma(0) exp(-k_sigma t)` (both laws, two
//!   speeds, gains synthesised at exactly that speed); with the loop's interpolated schedule
//!   between nodes it still decays, within a measured bound of the exponential;
//! - the yaw law treats a heading error across the +-pi wrap as the short way round;
//! - the surge law's speed integral does not wind up while thrust is saturated the way the
//!   error pushes, and integrates again once it is not (conditional integration in the loop).
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::control::{surge_pitch, yaw, SurgePitchInput, SurgePitchState, YawInput};
use firmware::gains::synthesis::{synthesize, SubsystemGains, SynthesisTuning};
use firmware::gains::{GainSchedule, ScheduledGains};
use firmware::model::ControlModel;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use nalgebra::SVector;
use protocol::{
    valid, ActuatorCommand, Command, CommandRequest, HostBound, MissionUpload, Mode, Request,
    SensorFrame, VehicleBound, Waypoint, HEARTBEAT,
};

// ---------------------------------------------------------------- fixtures

/// Which gains a law runs with.
#[derive(Clone, Copy, PartialEq)]
enum Gains {
    /// Synthesised (f64) at exactly the test speed, rounded to f32: the law's exact setting.
    Exact,
    /// What the loop uses: the shipped schedule, interpolated between its nodes.
    Scheduled,
}

/// Gains of both laws at `u_s` with the loop's pole scaling (`min(u / pole_reference_speed, 1)`,
/// as `Autopilot` does), and the sliding-surface vectors `(h1, h2)` in f64 for evaluating
/// `sigma` on the plant side (the f64 synthesis for `Exact`, the law's own f32 ones widened
/// for `Scheduled`).
fn gains_at(
    model: &ControlModel<f64>,
    u_s: f64,
    which: Gains,
) -> (ScheduledGains, SVector<f64, 5>, SVector<f64, 3>) {
    let (base, u_ref) = common::default_synthesis_tuning();
    if which == Gains::Scheduled {
        let schedule = GainSchedule::synthesize(model, &base, |u| (u / u_ref).min(1.0))
            .expect("schedule synthesis");
        let g = schedule.at(u_s as f32);
        return (g, g.h1.map(f64::from), g.h2.map(f64::from));
    }
    let scale = (u_s / u_ref).min(1.0);
    let tuning = SynthesisTuning {
        surge_pitch_poles: base.surge_pitch_poles.map(|p| p * scale),
        yaw_poles: base.yaw_poles.map(|p| p * scale),
        ..base
    };
    let g = synthesize(model, u_s, &tuning).expect("synthesis at the test speed");
    let c = |x: f64| x as f32;
    let g32 = SubsystemGains {
        k1: g.k1.map(c),
        h1: g.h1.map(c),
        h1_a1c: g.h1_a1c.map(c),
        g1: g.g1.map(c),
        k2: g.k2.map(c),
        h2: g.h2.map(c),
        g2: c(g.g2),
    };
    (g32, g.h1, g.h2)
}

fn models() -> (ControlModel<f32>, ControlModel<f64>) {
    let p = common::hugin();
    (
        ControlModel::<f32>::new(&p).expect("model f32"),
        ControlModel::<f64>::new(&p).expect("model f64"),
    )
}

/// One classical RK4 step of `x_dot = f(t, x)`.
fn rk4<const N: usize>(
    f: &impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// Worst deviation of a sampled `sigma(t)` from `sigma0 exp(-k t)`: (absolute / |sigma0|,
/// relative to the closed form where it is still above 1 % of `sigma0`).
fn deviation(samples: &[(f64, f64)], k: f64) -> (f64, f64) {
    let s0 = samples[0].1;
    let mut worst_abs = 0.0f64;
    let mut worst_rel = 0.0f64;
    for &(t, s) in samples {
        let cf = s0 * (-k * t).exp();
        worst_abs = worst_abs.max((s - cf).abs() / s0.abs());
        if cf.abs() > 0.01 * s0.abs() {
            worst_rel = worst_rel.max((s - cf).abs() / cf.abs());
        }
    }
    (worst_abs, worst_rel)
}

/// Test speeds, m/s: a schedule node and the case study's cruise speed (between nodes).
const SPEEDS: [f64; 2] = [1.0, 2.058];
/// Integration step, s (the law is evaluated at every RK4 stage: continuous-time control).
const H: f64 = 0.005;

// ---------------------------------------------------------------- sigma decay, surge/pitch

/// `sigma1(t)` of the surge/pitch law closed around the control model
/// `(u, w, q)_dot = A1(u_s) (u, w, q) + B1(u_s) tau + f1`, `theta_dot = q`,
/// `(int u~)_dot = u - u_d`, from a state off the surface, with constant references
/// (`u_d = u_s`, `theta_d = 0.05`, the trim heave speed `w_d`).
fn surge_pitch_sigma(u_s: f64, k_sigma: f64, t_end: f64, which: Gains) -> Vec<(f64, f64)> {
    let (m32, m64) = models();
    let (g32, h1, _) = gains_at(&m64, u_s, which);
    let (a64, b64) = m64.surge_pitch_block(u_s);
    let (a32, b32) = m32.surge_pitch_block(u_s as f32);
    let theta_d = 0.05f64;
    let (w_per_sin, _) = m64.pitch_trim(u_s);
    let w_d = w_per_sin * theta_d.sin();
    let u_d = u_s;
    let x1d = SVector::<f64, 5>::new(0.0, u_d, w_d, 0.0, theta_d);
    let input = |x: &SVector<f64, 5>| -> (SurgePitchState, SurgePitchInput) {
        let nu = SVector::<f32, 5>::new(x[1] as f32, 0.0, x[2] as f32, x[3] as f32, 0.0);
        let th = x[4] as f32;
        let f = m32.nonlinear_term_sc(&nu, th.sin(), th.cos(), u_s as f32);
        let (f1, _) = ControlModel::split(&f);
        let state = SurgePitchState {
            speed_error_integral_m: x[0] as f32,
        };
        let i = SurgePitchInput {
            u: x[1] as f32,
            w: x[2] as f32,
            q: x[3] as f32,
            theta: th,
            u_d: u_d as f32,
            u_d_dot: 0.0,
            theta_d: theta_d as f32,
            q_d: 0.0,
            q_d_dot: 0.0,
            w_d: w_d as f32,
            w_d_dot: 0.0,
            a1: a32,
            f1,
            b1_thrust: b32.column(0).into_owned(),
            b_u_thrust: b32.m11,
        };
        (state, i)
    };
    let plant = |_t: f64, x: &SVector<f64, 5>| -> SVector<f64, 5> {
        let (state, i) = input(x);
        let out = surge_pitch::step(&g32, k_sigma as f32, &state, &i);
        let tau = SVector::<f64, 2>::new(f64::from(out.tau[0]), f64::from(out.tau[1]));
        let nu = SVector::<f64, 5>::new(x[1], 0.0, x[2], x[3], 0.0);
        let f = m64.nonlinear_term_sc(&nu, x[4].sin(), x[4].cos(), u_s);
        let (f1, _) = ControlModel::split(&f);
        let uwq = SVector::<f64, 3>::new(x[1], x[2], x[3]);
        let d = a64 * uwq + b64 * tau + f1;
        SVector::<f64, 5>::new(x[1] - u_d, d.x, d.y, d.z, x[3])
    };
    // Off the surface: 0.1 m/s slow, heaving down, pitching down and 0.05 rad nose-up of the
    // reference, with some accumulated speed error (sigma1(0) = 0.054 at 1 m/s).
    let mut x = SVector::<f64, 5>::new(0.5, u_d - 0.1, w_d + 0.03, -0.02, theta_d + 0.05);
    let sigma_of = |x: &SVector<f64, 5>| h1.dot(&(x - x1d));
    // The law's own sigma is the same surface (f32).
    let (s0, i0) = input(&x);
    let law_sigma = surge_pitch::step(&g32, k_sigma as f32, &s0, &i0).sigma;
    assert!((f64::from(law_sigma) - sigma_of(&x)).abs() < 1e-6);
    let mut out = vec![(0.0, sigma_of(&x))];
    let n = (t_end / H).round() as usize;
    for k in 0..n {
        let t = k as f64 * H;
        x = rk4(&plant, t, &x, H);
        out.push((t + H, sigma_of(&x)));
        // The integral stays a real integral and nothing runs away.
        assert!(x.iter().all(|v| v.is_finite()));
    }
    out
}

#[test]
fn surge_pitch_sigma_decays_as_exp_of_minus_k_sigma_t() {
    let k = f64::from(DEFAULT_TUNING.k_sigma_pitch);
    for u_s in SPEEDS {
        // Three time constants: sigma falls to 5 %.
        let s = surge_pitch_sigma(u_s, k, 3.0 / k, Gains::Exact);
        let (abs, rel) = deviation(&s, k);
        eprintln!(
            "surge/pitch u_s = {u_s}: sigma0 = {:.4e}, worst |sigma - cf| / |sigma0| = {abs:.2e}, \
             worst relative to cf = {rel:.2e}",
            s[0].1
        );
        assert!(s[0].1.abs() > 1e-2, "start off the surface: {}", s[0].1);
        assert!(abs < 1e-5 && rel < 1e-4, "u_s = {u_s}: {abs:e} {rel:e}");
        // And a different k_sigma gives its own exponential (k_sigma is really used).
        let s2 = surge_pitch_sigma(u_s, 2.0 * k, 1.5 / k, Gains::Exact);
        let (abs2, _) = deviation(&s2, 2.0 * k);
        assert!(abs2 < 1e-5, "u_s = {u_s}, 2 k_sigma: {abs2:e}");
    }
}

// ---------------------------------------------------------------- sigma decay, yaw

/// Pitch held in the yaw test, rad (exercises the `r / cos(theta)` term of `f2bar`).
const YAW_THETA: f64 = 0.1;
/// Heading-reference rate of the yaw test, rad/s (a turning reference: `r_d`, `psi_d_dot` != 0).
const YAW_TURN: f64 = 0.02;

/// `sigma2(t)` of the yaw law closed around `(v, r)_dot = A2(u_s) (v, r) + b2(u_s) delta_S + f2`,
/// `psi_dot = r / cos(theta)`, with a reference turning at `YAW_TURN`.
fn yaw_sigma(u_s: f64, k_sigma: f64, t_end: f64, which: Gains) -> Vec<(f64, f64)> {
    let (m32, m64) = models();
    let (g32, _, h2) = gains_at(&m64, u_s, which);
    let (a64, b64) = m64.yaw_block(u_s);
    let (a32, _) = m32.yaw_block(u_s as f32);
    let psi_d0 = 0.3f64;
    let cos_t = YAW_THETA.cos();
    let r_d = cos_t * YAW_TURN;
    let psi_d = |t: f64| psi_d0 + YAW_TURN * t;
    let input = |t: f64, x: &SVector<f64, 3>| -> YawInput {
        let nu = SVector::<f32, 5>::new(u_s as f32, x[0] as f32, 0.0, 0.0, x[1] as f32);
        let th = YAW_THETA as f32;
        let f = m32.nonlinear_term_sc(&nu, th.sin(), th.cos(), u_s as f32);
        let (_, f2) = ControlModel::split(&f);
        YawInput {
            v: x[0] as f32,
            r: x[1] as f32,
            psi: x[2] as f32,
            theta: th,
            psi_d: psi_d(t) as f32,
            psi_d_dot: YAW_TURN as f32,
            r_d: r_d as f32,
            r_d_dot: 0.0,
            a2: a32,
            f2,
        }
    };
    let plant = |t: f64, x: &SVector<f64, 3>| -> SVector<f64, 3> {
        let out = yaw::step(&g32, k_sigma as f32, &input(t, x));
        let nu = SVector::<f64, 5>::new(u_s, x[0], 0.0, 0.0, x[1]);
        let f = m64.nonlinear_term_sc(&nu, YAW_THETA.sin(), YAW_THETA.cos(), u_s);
        let (_, f2) = ControlModel::split(&f);
        let vr = SVector::<f64, 2>::new(x[0], x[1]);
        let d = a64 * vr + b64 * f64::from(out.tau) + f2;
        SVector::<f64, 3>::new(d.x, d.y, x[1] / cos_t)
    };
    let sigma_of = |t: f64, x: &SVector<f64, 3>| {
        h2.dot(&SVector::<f64, 3>::new(x[0], x[1] - r_d, x[2] - psi_d(t)))
    };
    // Off the surface: sideslipping, turning too fast and 0.08 rad off the heading
    // (sigma2(0) = 0.032 at 1 m/s).
    let mut x = SVector::<f64, 3>::new(-0.03, r_d + 0.01, psi_d0 + 0.08);
    let law_sigma = yaw::step(&g32, k_sigma as f32, &input(0.0, &x)).sigma;
    assert!((f64::from(law_sigma) - sigma_of(0.0, &x)).abs() < 1e-6);
    let mut out = vec![(0.0, sigma_of(0.0, &x))];
    let n = (t_end / H).round() as usize;
    for k in 0..n {
        let t = k as f64 * H;
        x = rk4(&plant, t, &x, H);
        out.push((t + H, sigma_of(t + H, &x)));
    }
    out
}

#[test]
fn yaw_sigma_decays_as_exp_of_minus_k_sigma_t() {
    let k = f64::from(DEFAULT_TUNING.k_sigma_yaw);
    for u_s in SPEEDS {
        let s = yaw_sigma(u_s, k, 3.0 / k, Gains::Exact);
        let (abs, rel) = deviation(&s, k);
        eprintln!(
            "yaw u_s = {u_s}: sigma0 = {:.4e}, worst |sigma - cf| / |sigma0| = {abs:.2e}, \
             worst relative to cf = {rel:.2e}",
            s[0].1
        );
        assert!(s[0].1.abs() > 1e-2, "start off the surface: {}", s[0].1);
        assert!(abs < 1e-5 && rel < 1e-4, "u_s = {u_s}: {abs:e} {rel:e}");
        let s2 = yaw_sigma(u_s, 2.0 * k, 1.5 / k, Gains::Exact);
        let (abs2, _) = deviation(&s2, 2.0 * k);
        assert!(abs2 < 1e-5, "u_s = {u_s}, 2 k_sigma: {abs2:e}");
    }
}

/// With the loop's interpolated gains between schedule nodes, `A_c^T h = 0` and
/// `h^T B g = 1` hold only approximately (`gains::schedule`, "Design"), so `sigma` leaves the
/// exponential a little; it must still decay. At a node the schedule is the exact synthesis.
#[test]
fn sigma_with_the_scheduled_gains_between_nodes_still_decays() {
    let (kp, ky) = (
        f64::from(DEFAULT_TUNING.k_sigma_pitch),
        f64::from(DEFAULT_TUNING.k_sigma_yaw),
    );
    for u_s in SPEEDS {
        let sp = surge_pitch_sigma(u_s, kp, 3.0 / kp, Gains::Scheduled);
        let yw = yaw_sigma(u_s, ky, 3.0 / ky, Gains::Scheduled);
        let (sp_abs, sp_rel) = deviation(&sp, kp);
        let (yw_abs, yw_rel) = deviation(&yw, ky);
        eprintln!(
            "scheduled gains, u_s = {u_s}: surge/pitch {sp_abs:.2e} of sigma0 ({sp_rel:.2e} \
             relative), yaw {yw_abs:.2e} ({yw_rel:.2e} relative)"
        );
        let node = (u_s - 1.0).abs() < 1e-12;
        let (sp_tol, yw_tol) = if node { (1e-5, 1e-5) } else { (1e-2, 5e-2) };
        assert!(sp_abs < sp_tol && yw_abs < yw_tol, "u_s = {u_s}");
        // Decayed below 10 % of the start after three time constants (closed form: 5 %).
        let end = |s: &[(f64, f64)]| (s[s.len() - 1].1 / s[0].1).abs();
        assert!(
            end(&sp) < 0.1 && end(&yw) < 0.1,
            "{} {}",
            end(&sp),
            end(&yw)
        );
    }
}

// ---------------------------------------------------------------- yaw across +-pi

#[test]
fn yaw_error_across_the_wrap_is_the_short_way() {
    use core::f32::consts::PI;
    let (m32, m64) = models();
    let k = DEFAULT_TUNING.k_sigma_yaw;
    for u_s in SPEEDS {
        let (g, _, _) = gains_at(&m64, u_s, Gains::Scheduled);
        let (a2, _) = m32.yaw_block(u_s as f32);
        let nu = SVector::<f32, 5>::new(u_s as f32, 0.02, 0.0, 0.0, -0.01);
        let (_, f2) = ControlModel::split(&m32.nonlinear_term_sc(&nu, 0.0, 1.0, u_s as f32));
        let at = |psi: f32, psi_d: f32| {
            yaw::step(
                &g,
                k,
                &YawInput {
                    v: 0.02,
                    r: -0.01,
                    psi,
                    theta: 0.0,
                    psi_d,
                    psi_d_dot: 0.0,
                    r_d: 0.0,
                    r_d_dot: 0.0,
                    a2,
                    f2,
                },
            )
        };
        // psi_d is 0.1 rad ahead of psi across +pi, then 0.1 rad behind across -pi.
        for (psi, psi_d, psi_ref, psi_d_ref) in [
            (PI - 0.05, -PI + 0.05, -0.05, 0.05),
            (-PI + 0.05, PI - 0.05, 0.05, -0.05),
        ] {
            let wrapped = at(psi, psi_d);
            let plain = at(psi_ref, psi_d_ref);
            // The same error the other way round (what a sign slip in the wrap would give).
            let other_way = at(psi_d_ref, psi_ref);
            eprintln!(
                "u_s = {u_s}, psi = {psi}, psi_d = {psi_d}: tau {} vs {} (other way: {})",
                wrapped.tau, plain.tau, other_way.tau
            );
            let tol = 1e-4 * plain.tau.abs().max(1e-3);
            assert!(
                (wrapped.tau - plain.tau).abs() <= tol,
                "{} vs {}",
                wrapped.tau,
                plain.tau
            );
            assert!((wrapped.sigma - plain.sigma).abs() <= 1e-5 * plain.sigma.abs().max(1e-3));
            // The comparison can tell the two ways apart.
            assert!((other_way.tau - plain.tau).abs() > 100.0 * tol);
        }
    }
}

// ---------------------------------------------------------------- anti-windup in the loop

const LEG_SPEED: f32 = 1.5;

/// Tracking the first leg of a straight 2 km north line at 100 m depth, leg speed 1.5 m/s.
fn tracking() -> Autopilot {
    let mut ap = Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .map(common::keyed)
        .expect("autopilot builds");
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    let m = MissionUpload {
        seq: 3,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: 2,
        waypoints: [[0.0, 0.0, 100.0], [2000.0, 0.0, 100.0]]
            .iter()
            .map(|p| Waypoint {
                vertical: protocol::VerticalReference::Depth,
                position_ned_m: *p,
                speed_mps: LEG_SPEED,
            })
            .collect(),
    };
    assert_eq!(
        ap.handle(&common::signed(Request::Mission(m))).last(),
        Some(&HostBound::Ack(3))
    );
    for (seq, command) in [(4, Command::Arm), (5, Command::Start)] {
        let r = ap.handle(&common::signed(Request::Command(CommandRequest {
            seq,
            command,
        })));
        assert_eq!(r.last(), Some(&HostBound::Ack(seq)));
    }
    assert_eq!(ap.mode(), Mode::Tracking);
    ap
}

/// Frame k: on the path (500 m along, level, heading north, no rates), surge speed `u`.
fn frame(k: u32, u: f32) -> SensorFrame {
    SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms: k * 100,
        position_ned_m: [500.0, 0.0, 100.0],
        attitude_rad: [0.0; 3],
        velocity_body_mps: [u, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0; 3],
        valid: valid::ALL,
    }
}

fn step(ap: &mut Autopilot, k: u32, u: f32) -> ActuatorCommand {
    match ap.handle(&VehicleBound::Sensor(frame(k, u))).as_slice() {
        [HostBound::Actuator(c), HostBound::Telemetry(_)] => *c,
        other => panic!("a sensor frame gets actuator + telemetry, got {other:?}"),
    }
}

/// Frames 0..n at speed `u`: the commands.
fn hold(ap: &mut Autopilot, from: u32, n: u32, u: f32) -> Vec<ActuatorCommand> {
    (from..from + n).map(|k| step(ap, k, u)).collect()
}

const SATURATED_FRAMES: u32 = 300;

#[test]
fn speed_integral_does_not_wind_up_while_thrust_is_saturated() {
    let rpm_max = common::hugin().actuation.rpm_max;
    // The reference: 30 s exactly at the leg speed (the integral stays ~0).
    let mut clean = tracking();
    hold(&mut clean, 0, SATURATED_FRAMES, LEG_SPEED);
    let clean_rpm = step(&mut clean, SATURATED_FRAMES, LEG_SPEED).rpm;
    assert!(
        clean_rpm > 10.0 && clean_rpm < rpm_max - 10.0,
        "{clean_rpm}"
    );

    // Far too slow (a fouled propeller, say): full thrust, the error says "more".
    let mut slow = tracking();
    let cmds = hold(&mut slow, 0, SATURATED_FRAMES, 0.5);
    let at_max = cmds.iter().filter(|c| c.rpm >= rpm_max - 1e-3).count();
    assert!(
        at_max > 250,
        "saturated high in {at_max} of {SATURATED_FRAMES} frames"
    );
    let slow_rpm = step(&mut slow, SATURATED_FRAMES, LEG_SPEED).rpm;

    // Far too fast (a dive, say): propeller at 0 (never reversed), the error says "less".
    let mut fast = tracking();
    let cmds = hold(&mut fast, 0, SATURATED_FRAMES, 2.5);
    assert!(cmds.iter().all(|c| c.rpm >= 0.0), "reversed while tracking");
    let at_zero = cmds.iter().filter(|c| c.rpm <= 1e-3).count();
    assert!(
        at_zero > 250,
        "saturated low in {at_zero} of {SATURATED_FRAMES} frames"
    );
    let fast_rpm = step(&mut fast, SATURATED_FRAMES, LEG_SPEED).rpm;

    eprintln!(
        "back at u_d after 30 s saturated: rpm {slow_rpm} (slow), {fast_rpm} (fast), \
         {clean_rpm} without saturation"
    );
    // Back at the reference speed, the command is the unsaturated one: no stored push. (The
    // slow run integrates during its first 7 frames, before thrust saturates, and its speed
    // reference started lower: 3 rpm measured. Wound up, 30 s at -1 m/s would be tens of
    // metres of integral, i.e. full or zero RPM.)
    assert!(
        (slow_rpm - clean_rpm).abs() < 5.0,
        "{slow_rpm} vs {clean_rpm}"
    );
    assert!(
        (fast_rpm - clean_rpm).abs() < 5.0,
        "{fast_rpm} vs {clean_rpm}"
    );
}

#[test]
fn speed_integral_resumes_when_thrust_is_not_saturated() {
    let rpm_max = common::hugin().actuation.rpm_max;
    let mut ap = tracking();
    hold(&mut ap, 0, SATURATED_FRAMES, LEG_SPEED);
    // 5 mm/s fast for 30 s: thrust drops but stays inside the limits, so the integral of the
    // error (0.005 m/s x 30 s = 0.15 m) must keep lowering it, every frame.
    let cmds = hold(
        &mut ap,
        SATURATED_FRAMES,
        SATURATED_FRAMES,
        LEG_SPEED + 0.005,
    );
    assert!(cmds.iter().all(|c| c.rpm > 1.0 && c.rpm < rpm_max - 1.0));
    let first = cmds[0].rpm;
    let last = cmds[cmds.len() - 1].rpm;
    eprintln!("5 mm/s fast: rpm {first} -> {last} in 30 s");
    assert!(
        cmds.windows(2).all(|w| w[1].rpm <= w[0].rpm + 1e-3),
        "integral action lowers thrust monotonically"
    );
    assert!(last < first - 1.0, "{first} -> {last}");
}
