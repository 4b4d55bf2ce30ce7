//! Pitch-reference conditioning (`control::conditioning`), on the shipped vehicle's control
//! model:
//! - `reachable` is the slew interval cut by the deflection limit (closed form);
//! - a conditioned step asks for exactly the reachable deflection, and nothing is changed
//!   when the law's command is reachable or beyond the deflection limit;
//! - closed loop on the control model (RK4 plant, 10 Hz law, rate-limited rudder that ramps
//!   through the step as the simulator's does): a pitch-reference step of 12 deg and back at
//!   1.25, 1.5, 1.75 and 2.058 m/s, with k_sigma1 at 0.45, 0.5 and 0.55 (the default +-10 %)
//!   and a 1e-6 rad different start: at most 3 rudder rate reversals in any 10 s, while the
//!   same loop without conditioning chatters (the check can fail).
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::control::conditioning::{condition_pitch, reachable, Bounds};
use firmware::control::{surge_pitch, AngleReference, AngleReferenceConfig};
use firmware::control::{SurgePitchInput, SurgePitchState};
use firmware::gains::synthesis::SynthesisTuning;
use firmware::gains::{GainSchedule, ScheduledGains};
use firmware::model::{ControlModel, Vec5};
use firmware::{AutopilotConfig, DEFAULT_TUNING};
use nalgebra::SVector;

const DT: f64 = 0.1;
const MAX: f64 = 0.349_065_850_4;
const RATE: f64 = 0.174_532_925_2;

/// Plant and law state: (u, w, q, theta), the rudder position, the speed-error integral.
#[derive(Clone, Copy)]
struct Plant {
    x: SVector<f64, 4>,
    rudder: f64,
    integral: f64,
}

struct Loop {
    m32: ControlModel<f32>,
    m64: ControlModel<f64>,
    schedule: GainSchedule,
    k_sigma: f32,
    u_d: f64,
}

impl Loop {
    fn new(k_sigma: f32, u_d: f64) -> Self {
        let p = common::hugin();
        let m64 = ControlModel::<f64>::new(&p).expect("model");
        let cfg = AutopilotConfig::default();
        let t = DEFAULT_TUNING;
        let tuning = SynthesisTuning {
            surge_pitch_poles: t.surge_pitch_poles.map(f64::from),
            yaw_poles: t.yaw_poles.map(f64::from),
            thrust_weight: f64::from(cfg.thrust_weight),
            k_sigma_pitch: f64::from(k_sigma),
        };
        let u_ref = f64::from(cfg.pole_reference_speed_mps);
        let schedule =
            GainSchedule::synthesize(&m64, &tuning, |u| (u / u_ref).min(1.0)).expect("schedule");
        Self {
            m32: ControlModel::<f32>::new(&p).expect("model"),
            m64,
            schedule,
            k_sigma,
            u_d,
        }
    }

    /// The law's input as the controller builds it (references held: q_d = 0).
    fn input(&self, s: &Plant, theta_d: f32) -> (SurgePitchInput, ScheduledGains, f32) {
        let u = s.x[0] as f32;
        let u_s = u.clamp(0.5, 2.5);
        let (w_per_sin, _) = self.m32.pitch_trim(u_s);
        let (a1, b1) = self.m32.surge_pitch_block(u_s);
        let th = s.x[3] as f32;
        let nu = Vec5::<f32>::new(u, 0.0, s.x[1] as f32, s.x[2] as f32, 0.0);
        let (f1, _) =
            ControlModel::split(&self.m32.nonlinear_term_sc(&nu, th.sin(), th.cos(), u_s));
        let i = SurgePitchInput {
            u,
            w: s.x[1] as f32,
            q: s.x[2] as f32,
            theta: th,
            u_d: self.u_d as f32,
            u_d_dot: 0.0,
            theta_d,
            q_d: 0.0,
            q_d_dot: 0.0,
            w_d: w_per_sin * theta_d.sin(),
            w_d_dot: 0.0,
            a1,
            f1,
            b1_thrust: b1.column(0).into_owned(),
            b_u_thrust: b1.m11,
        };
        (i, self.schedule.at(u_s), w_per_sin)
    }

    /// The plant over one step with thrust `t` and the rudder ramping to `rudder`.
    fn advance(&self, s: &Plant, t: f64, rudder: f64) -> Plant {
        let f = |tt: f64, x: &SVector<f64, 4>| {
            let dd = s.rudder + (rudder - s.rudder) * (tt / DT);
            let nu = Vec5::<f64>::new(x[0], 0.0, x[1], x[2], 0.0);
            let a = self
                .m64
                .acceleration(&nu, x[3], &SVector::<f64, 3>::new(t, dd, 0.0));
            SVector::<f64, 4>::new(a.x, a.z, a.w, x[2])
        };
        let (n, mut x) = (10, s.x);
        let h = DT / f64::from(n);
        for k in 0..n {
            let tt = f64::from(k) * h;
            let k1 = f(tt, &x);
            let k2 = f(tt + h / 2.0, &(x + k1 * (h / 2.0)));
            let k3 = f(tt + h / 2.0, &(x + k2 * (h / 2.0)));
            let k4 = f(tt + h, &(x + k3 * h));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        Plant {
            x,
            rudder,
            integral: s.integral + (s.x[0] - self.u_d) * DT,
        }
    }

    /// Flies the pitch reference to 12 deg and back (40 s each); returns the rudder history.
    fn fly(&self, start: Plant, condition: bool) -> Vec<f64> {
        let cfg = AngleReferenceConfig {
            omega_radps: 0.3,
            rate_max_radps: 0.1,
            accel_max_radps2: 0.05,
            wrap: false,
        };
        let mut r = AngleReference::default();
        let (mut s, mut out) = (start, Vec::new());
        for k in 0..800 {
            let target = if k < 400 { 12f32.to_radians() } else { 0.0 };
            r.step(target, 0.0, &cfg, DT as f32);
            let state = SurgePitchState {
                speed_error_integral_m: s.integral as f32,
            };
            let (i, g, w_per_sin) = self.input(&s, r.angle);
            let mut o = surge_pitch::step(&g, self.k_sigma, &state, &i);
            if condition {
                let b = Bounds {
                    reach: reachable(s.rudder as f32, MAX as f32, RATE as f32, DT as f32),
                    limit: 0.7,
                    max_rad: MAX as f32,
                    max_shift: 0.01,
                    w_slope: w_per_sin,
                };
                if let Some(c) = condition_pitch(&g, self.k_sigma, &state, &i, &o, &b) {
                    r.angle = c.theta_d;
                    o = c.output;
                }
            }
            let step = RATE * DT;
            let rudder = f64::from(o.tau[1])
                .clamp(-MAX, MAX)
                .clamp(s.rudder - step, s.rudder + step);
            s = self.advance(&s, f64::from(o.tau[0]).max(0.0), rudder);
            out.push(rudder);
        }
        out
    }

    /// The steady state at the speed, pitch reference 0 (no conditioning needed).
    fn trimmed(&self) -> Plant {
        let mut s = Plant {
            x: SVector::<f64, 4>::new(self.u_d, 0.0, 0.0, 0.0),
            rudder: 0.0,
            integral: 0.0,
        };
        for _ in 0..600 {
            let state = SurgePitchState {
                speed_error_integral_m: s.integral as f32,
            };
            let (i, g, _) = self.input(&s, 0.0);
            let o = surge_pitch::step(&g, self.k_sigma, &state, &i);
            s = self.advance(&s, f64::from(o.tau[0]).max(0.0), f64::from(o.tau[1]));
        }
        s
    }
}

/// Most rate reversals (sign change of the per-step move, both moves > 0.1 deg) in any 10 s.
fn max_reversals_in_10_s(rudder: &[f64]) -> usize {
    let th = 0.1f64.to_radians();
    let times: Vec<usize> = rudder
        .windows(3)
        .enumerate()
        .filter(|(_, w)| {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            a.abs() > th && b.abs() > th && a * b < 0.0
        })
        .map(|(k, _)| k + 1)
        .collect();
    let mut best = 0;
    for (j, &t) in times.iter().enumerate() {
        best = best.max(times[j..].iter().take_while(|&&x| x < t + 100).count());
    }
    best
}

#[test]
fn reachable_is_the_slew_interval_cut_by_the_deflection_limit() {
    let (max, rate, dt) = (0.35f32, 0.2f32, 0.1f32);
    let (lo, hi) = reachable(0.0, max, rate, dt);
    assert!((lo + 0.02).abs() < 1e-7 && (hi - 0.02).abs() < 1e-7);
    let (lo, hi) = reachable(0.34, max, rate, dt);
    assert!((lo - 0.32).abs() < 1e-6 && hi == 0.35);
    let (lo, hi) = reachable(-0.345, max, rate, dt);
    assert!(lo == -0.35 && (hi + 0.325).abs() < 1e-6);
}

#[test]
fn a_conditioned_step_asks_for_exactly_the_reachable_deflection() {
    let l = Loop::new(0.5, 1.75);
    let s = l.trimmed();
    let state = SurgePitchState {
        speed_error_integral_m: s.integral as f32,
    };
    let b = |rudder: f32, w_per_sin| Bounds {
        reach: reachable(rudder, MAX as f32, RATE as f32, DT as f32),
        limit: 0.7,
        max_rad: MAX as f32,
        max_shift: 1.0,
        w_slope: w_per_sin,
    };
    // A 3 deg reference step asks for far more than 1 deg of rudder in one step. The
    // conditioned command is the reachable one up to the curvature of sin in w_d (within 1 %
    // of the correction).
    let (i, g, wps) = l.input(&s, 3f32.to_radians());
    let o = surge_pitch::step(&g, l.k_sigma, &state, &i);
    let rudder = s.rudder as f32;
    assert!((o.tau[1] - rudder).abs() > 0.05, "{}", o.tau[1]);
    let c = condition_pitch(&g, l.k_sigma, &state, &i, &o, &b(rudder, wps)).expect("conditioned");
    let (lo, hi) = b(rudder, wps).reach;
    let want = o.tau[1].clamp(lo, hi);
    assert!(
        (c.output.tau[1] - want).abs() < 1e-2 * (o.tau[1] - want).abs(),
        "{} vs {want}",
        c.output.tau[1]
    );
    // The reference moves back towards the vehicle's pitch.
    assert!(c.theta_d < i.theta_d, "{}", c.theta_d);
    // The same law at the conditioned reference, evaluated afresh, gives the same command.
    let (i2, _, _) = l.input(&s, c.theta_d);
    let o2 = surge_pitch::step(&g, l.k_sigma, &state, &i2);
    assert!((o2.tau[1] - c.output.tau[1]).abs() < 1e-5);
    // A reachable command is left alone; so is one that only the deflection limit binds.
    assert_eq!(
        condition_pitch(&g, l.k_sigma, &state, &i2, &o2, &b(want, wps)),
        None
    );
    let at_limit = Bounds {
        reach: (-(MAX as f32), -(MAX as f32) + 0.0175),
        ..b(rudder, wps)
    };
    let mut big = o;
    big.tau[1] = -1.0;
    assert_eq!(
        condition_pitch(&g, l.k_sigma, &state, &i, &big, &at_limit),
        None
    );
    big.tau[1] = f32::NAN;
    assert_eq!(
        condition_pitch(&g, l.k_sigma, &state, &i, &big, &b(rudder, wps)),
        None
    );
}

#[test]
fn conditioning_removes_the_rate_limit_cycle_at_neighbouring_settings() {
    let mut unconditioned_worst = 0;
    for u_d in [0.7, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.058] {
        for k_sigma in [0.45f32, 0.5, 0.55] {
            let l = Loop::new(k_sigma, u_d);
            for nudge in [0.0, 1e-6] {
                let mut start = l.trimmed();
                start.x[3] += nudge;
                let with = max_reversals_in_10_s(&l.fly(start, true));
                let without = max_reversals_in_10_s(&l.fly(start, false));
                println!("u_d {u_d}, k_sigma {k_sigma}, nudge {nudge}: {with} / {without}");
                assert!(
                    with <= 3,
                    "u_d {u_d}, k_sigma {k_sigma}, nudge {nudge}: {with}"
                );
                unconditioned_worst = unconditioned_worst.max(without);
            }
        }
    }
    assert!(unconditioned_worst > 3, "{unconditioned_worst}");
}
