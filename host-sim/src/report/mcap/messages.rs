//! The per-step messages of `run.mcap` (one JSON object per channel and sample).

use anyhow::Result;
use serde::Serialize;

use super::{frame_transform, quaternion_from_zyx_rad, status_flag_names, time_ns};
use super::{NED_FRAME, VEHICLE_FRAME};
use crate::report::sample::{mode_name, Sample};
use protocol::LinkCounters;

/// `auv.VehicleState`: pose and body velocities (the CSV's state columns).
#[derive(Serialize)]
struct VehicleState {
    north_m: f64,
    east_m: f64,
    down_m: f64,
    roll_rad: f64,
    pitch_rad: f64,
    yaw_rad: f64,
    u_mps: f64,
    v_mps: f64,
    w_mps: f64,
    p_radps: f64,
    q_radps: f64,
    r_radps: f64,
}

/// `auv.PathErrors`: errors in the active leg's frame.
#[derive(Serialize)]
struct PathErrors {
    cross_track_m: f64,
    vertical_track_m: f64,
    along_track_m: f64,
    active_leg: u32,
}

/// `auv.References`: LOS angles and filtered references.
#[derive(Serialize)]
struct References {
    theta_los_rad: f64,
    psi_los_rad: f64,
    theta_d_rad: f64,
    psi_d_rad: f64,
    u_d_mps: f64,
}

/// `auv.SlidingSurfaces`.
#[derive(Serialize)]
struct SlidingSurfaces {
    sigma1: f64,
    sigma2: f64,
}

/// `auv.Actuators`: what the plant applied.
#[derive(Serialize)]
struct Actuators {
    rpm: f64,
    thrust_n: f64,
    delta_d_rad: f64,
    delta_s_rad: f64,
}

/// `auv.Mode`: mode name and code, status bits and the names of the bits set.
#[derive(Serialize)]
struct ModeMsg {
    mode: &'static str,
    mode_code: u8,
    status_bits: u8,
    status_flags: Vec<&'static str>,
}

/// The receiver counters inside `auv.Link`.
#[derive(Serialize)]
struct Counters {
    frames_ok: u32,
    crc_errors: u32,
    cobs_errors: u32,
    decode_errors: u32,
    overflow_errors: u32,
}

impl From<LinkCounters> for Counters {
    fn from(c: LinkCounters) -> Self {
        Self {
            frames_ok: c.frames_ok,
            crc_errors: c.crc_errors,
            cobs_errors: c.cobs_errors,
            decode_errors: c.decode_errors,
            overflow_errors: c.overflow_errors,
        }
    }
}

/// `auv.Link`: the link counters after the step ([`crate::report::LinkStep`]).
#[derive(Serialize)]
struct Link {
    bytes_up: u64,
    bytes_down: u64,
    host: Counters,
    vehicle: Counters,
    telemetry_received: bool,
    reply_lost: bool,
    injected_lost_up: u64,
    injected_lost_down: u64,
    injected_corrupted_up: u64,
    injected_corrupted_down: u64,
}

/// The per-step messages of one sample, in [`super::PER_STEP_TOPICS`] order, as JSON.
pub fn step_messages(s: &Sample) -> Result<[Vec<u8>; super::PER_STEP_TOPICS.len()]> {
    let ns = time_ns(s.t_s);
    let q = quaternion_from_zyx_rad(s.roll_rad, s.pitch_rad, s.yaw_rad);
    let position = [s.north_m, s.east_m, s.down_m];
    Ok([
        serde_json::to_vec(&frame_transform(ns, NED_FRAME, VEHICLE_FRAME, position, q))?,
        serde_json::to_vec(&VehicleState {
            north_m: s.north_m,
            east_m: s.east_m,
            down_m: s.down_m,
            roll_rad: s.roll_rad,
            pitch_rad: s.pitch_rad,
            yaw_rad: s.yaw_rad,
            u_mps: s.u_mps,
            v_mps: s.v_mps,
            w_mps: s.w_mps,
            p_radps: s.p_radps,
            q_radps: s.q_radps,
            r_radps: s.r_radps,
        })?,
        serde_json::to_vec(&PathErrors {
            cross_track_m: s.cross_track_m,
            vertical_track_m: s.vertical_track_m,
            along_track_m: s.along_track_m,
            active_leg: s.active_leg,
        })?,
        serde_json::to_vec(&References {
            theta_los_rad: s.theta_los_rad,
            psi_los_rad: s.psi_los_rad,
            theta_d_rad: s.theta_d_rad,
            psi_d_rad: s.psi_d_rad,
            u_d_mps: s.u_d_mps,
        })?,
        serde_json::to_vec(&SlidingSurfaces {
            sigma1: s.sigma1,
            sigma2: s.sigma2,
        })?,
        serde_json::to_vec(&Actuators {
            rpm: s.rpm,
            thrust_n: s.thrust_n,
            delta_d_rad: s.delta_d_rad,
            delta_s_rad: s.delta_s_rad,
        })?,
        serde_json::to_vec(&ModeMsg {
            mode: mode_name(s.mode),
            mode_code: s.mode,
            status_bits: s.status,
            status_flags: status_flag_names(s.status),
        })?,
        serde_json::to_vec(&Link {
            bytes_up: s.link.bytes_up,
            bytes_down: s.link.bytes_down,
            host: s.link.host.into(),
            vehicle: s.link.vehicle.into(),
            telemetry_received: s.link.telemetry_received,
            reply_lost: s.link.reply_lost,
            injected_lost_up: s.link.injected_lost_up,
            injected_lost_down: s.link.injected_lost_down,
            injected_corrupted_up: s.link.injected_corrupted_up,
            injected_corrupted_down: s.link.injected_corrupted_down,
        })?,
    ])
}
