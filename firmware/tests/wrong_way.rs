//! Where the wrong-way start comes from: the two sliding-mode laws' answer to a reference
//! angular acceleration alone (all tracking errors zero), on the shipped vehicle's control
//! model and the shipped gain schedule, at every scheduling node.
//!
//! The reference model starts a turn or a climb with its acceleration limit (0.05 rad/s^2) and
//! zero rate. The rudder each law commands for that acceleration is compared with the
//! independent model inverse: the rudder that gives the acceleration on the model's own yaw
//! (pitch) row, `r_dot = B[r, delta_S] delta_S` (`q_dot = B[q, delta_D] delta_D`). Measured:
//! both laws command the opposite way at every node up to 2 m/s (the pitch law at all six).
//! The feed-forward term is
//! `g h^T x_d_dot` with `g = 1 / (h^T b)`, and the sliding surfaces weight the sway (heave)
//! speed far above the angle (h2 = (-0.90, -0.43, 0.06) over (v, r - r_d, psi - psi_d) at
//! 0.5 m/s; h1 = (0, -0.14, 0.87, -0.48, 0.04) over (int u, u, w, q, theta)), so `h^T b` is
//! dominated by the rudder's sway (heave) force, which a stern rudder applies against the
//! turn it starts. Reaching the surface through sway first is the wrong-way swing; the low
//! authority at engagement only makes it saturate (both rudders at 20 deg the wrong way for
//! 2 s in the realistic case study).
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::control::{surge_pitch, yaw, SurgePitchInput, SurgePitchState, YawInput};
use firmware::gains::{GainSchedule, SCHEDULE_SPEEDS_MPS};
use firmware::model::ControlModel;
use firmware::DEFAULT_TUNING;
use nalgebra::SVector;

const ACCEL: f32 = 0.05;

fn schedule(model: &ControlModel<f64>) -> GainSchedule {
    let (base, u_ref) = common::default_synthesis_tuning();
    GainSchedule::synthesize(model, &base, |u| (u / u_ref).min(1.0)).expect("schedule")
}

/// Per node: (speed, yaw acceleration the yaw law's rudder gives per unit of the reference's,
/// pitch acceleration the surge-pitch law's dive rudder gives per unit of the reference's),
/// both on the model's own rows. +1 would be the model inverse; negative is the wrong way.
fn response_ratios() -> Vec<(f32, f32, f32)> {
    let p = common::hugin();
    let m32 = ControlModel::<f32>::new(&p).expect("model");
    let m64 = ControlModel::<f64>::new(&p).expect("model");
    let s = schedule(&m64);
    let t = DEFAULT_TUNING;
    SCHEDULE_SPEEDS_MPS
        .iter()
        .map(|&u| {
            let g = s.at(u);
            let (a2, b2) = m32.yaw_block(u);
            let yaw_at = |r_d_dot: f32| {
                let i = YawInput {
                    v: 0.0,
                    r: 0.0,
                    psi: 0.0,
                    theta: 0.0,
                    psi_d: 0.0,
                    psi_d_dot: 0.0,
                    r_d: 0.0,
                    r_d_dot,
                    a2,
                    f2: SVector::zeros(),
                };
                yaw::step(&g, t.k_sigma_yaw, &i).tau
            };
            let d_rudder = yaw_at(-ACCEL) - yaw_at(0.0);
            let yaw_ratio = b2.y * d_rudder / -ACCEL;
            let (a1, b1) = m32.surge_pitch_block(u);
            let pitch_at = |q_d_dot: f32| {
                let i = SurgePitchInput {
                    u,
                    w: 0.0,
                    q: 0.0,
                    theta: 0.0,
                    u_d: u,
                    u_d_dot: 0.0,
                    theta_d: 0.0,
                    q_d: 0.0,
                    q_d_dot,
                    w_d: 0.0,
                    w_d_dot: 0.0,
                    a1,
                    f1: SVector::zeros(),
                    b1_thrust: b1.column(0).into_owned(),
                    b_u_thrust: b1.m11,
                };
                surge_pitch::step(&g, t.k_sigma_pitch, &SurgePitchState::default(), &i).tau
            };
            let (hi, lo) = (pitch_at(ACCEL), pitch_at(0.0));
            // Pitch acceleration on the model's q row from both inputs' change.
            let q_dot = b1.m31 * (hi[0] - lo[0]) + b1.m32 * (hi[1] - lo[1]);
            (u, yaw_ratio, q_dot / ACCEL)
        })
        .collect()
}

/// The mechanism, measured (it fails once the laws stop commanding the wrong way; then the
/// ignored test below passes and replaces it).
#[test]
fn both_laws_answer_a_reference_acceleration_with_the_wrong_way_rudder() {
    let all = response_ratios();
    for (u, yaw, pitch) in &all {
        println!("{u:.1} m/s: yaw {yaw:+.2}, pitch {pitch:+.2} of the reference acceleration");
    }
    // Measured -3.75 (yaw) and -9.70 (pitch) from 0.5 to 1.5 m/s, where the poles scale with
    // the speed; -0.88 and -3.75 at 2.0 m/s; above, the yaw turns the right way (+0.22 at
    // 2.5 m/s) and the pitch stays wrong (-1.37).
    for (u, yaw, pitch) in all {
        if u <= 2.0 {
            assert!(yaw < -0.5 && pitch < -0.5, "{u} m/s: {yaw}, {pitch}");
        } else {
            assert!(pitch < 0.0, "{u} m/s: {pitch}");
        }
    }
}

#[test]
#[ignore = "measured up to 2 m/s: the yaw law's rudder gives -3.75 times the reference yaw \
            acceleration, the pitch law's -9.70 (target > 0): the sliding surfaces weight sway \
            and heave above the angles, so h^T b is the rudders' sway (heave) force"]
fn both_laws_answer_a_reference_acceleration_the_right_way() {
    for (u, yaw, pitch) in response_ratios() {
        assert!(yaw > 0.0 && pitch > 0.0, "{u} m/s: {yaw}, {pitch}");
    }
}
