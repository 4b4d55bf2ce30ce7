//! One [`Sample`] of a step: the truth state, the command, the telemetry and the link counters.

use crate::faults::FaultLink;
use crate::link::session::Session;
use crate::link::Link;
use crate::plant::{kinematics::wrap_angle, Plant, State};
use crate::report::{mode_code, vertical_mode_code, LinkStep, Sample};
use crate::truth_path::TruthLeg;
use protocol::Telemetry;

/// The link's counters after a step (`last_tel` is the latest telemetry received).
pub(super) fn link_step<L: Link>(
    session: &mut Session<FaultLink<L>>,
    last_tel: &Option<Telemetry>,
    telemetry_received: bool,
    reply_lost: bool,
) -> LinkStep {
    let (bytes_up, bytes_down) = session.byte_counts();
    let host = session.counters();
    let (up, down) = session.link_mut().stats();
    LinkStep {
        bytes_up,
        bytes_down,
        host,
        vehicle: last_tel.as_ref().map(|t| t.link).unwrap_or_default(),
        telemetry_received,
        reply_lost,
        injected_lost_up: up.dropped + up.outage_lost,
        injected_lost_down: down.dropped + down.outage_lost,
        injected_corrupted_up: up.corrupted,
        injected_corrupted_down: down.corrupted,
    }
}

pub(super) fn sample(
    t: f64,
    x: &State,
    plant: &Plant,
    cmd: &protocol::ActuatorCommand,
    tel: Option<&Telemetry>,
    leg_index: usize,
    legs: &[Option<TruthLeg>],
) -> Sample {
    // Truth path errors on the vehicle's active leg (the firmware's own view is in telemetry).
    let pos = [x.eta[0], x.eta[1], x.eta[2]];
    let e = legs
        .get(leg_index)
        .copied()
        .flatten()
        .map(|l| l.errors(&pos))
        .unwrap_or_default();
    let act = plant.actuator_position();
    let tv = |f: fn(&Telemetry) -> f32| tel.map_or(f64::NAN, |t| f64::from(f(t)));
    Sample {
        t_s: t,
        north_m: x.eta[0],
        east_m: x.eta[1],
        down_m: x.eta[2],
        roll_rad: wrap_angle(x.eta[3]),
        pitch_rad: x.eta[4],
        yaw_rad: wrap_angle(x.eta[5]),
        u_mps: x.nu[0],
        v_mps: x.nu[1],
        w_mps: x.nu[2],
        p_radps: x.nu[3],
        q_radps: x.nu[4],
        r_radps: x.nu[5],
        rpm: act.rpm,
        thrust_n: plant.thrust_n(),
        delta_d_rad: act.dive_rudder_rad,
        delta_s_rad: act.steering_rudder_rad,
        cross_track_m: e.cross_m,
        vertical_track_m: e.vertical_m,
        along_track_m: e.along_m,
        theta_los_rad: tv(|t| t.los_rad[0]),
        psi_los_rad: tv(|t| t.los_rad[1]),
        theta_d_rad: tv(|t| t.reference[0]),
        psi_d_rad: tv(|t| t.reference[1]),
        u_d_mps: tv(|t| t.reference[2]),
        sigma1: tv(|t| t.sliding[0]),
        sigma2: tv(|t| t.sliding[1]),
        mode: mode_code(cmd.mode),
        status: cmd.status,
        active_leg: u32::try_from(leg_index).unwrap_or(u32::MAX),
        link: LinkStep::default(),
        altitude_m: f64::NAN,
        altitude_measured_m: f64::NAN,
        seabed_down_m: f64::NAN,
        vertical_mode: vertical_mode_code(tel.map(|t| t.vertical_mode)),
    }
}
