//! The one place where wire types (`protocol`) become domain types and back: the mission
//! upload and its pages to guidance's way-points, the uploaded tuning to the controller's
//! [`Tuning`], the controller's demands to an actuator command, and every refusal to
//! its wire reason.

use crate::control::Demands;
use crate::gains::{SynthesisError, Tuning, TuningError};
use crate::guidance::altitude::VerticalMode;
use crate::guidance::{
    MissionError, MissionStart, Vertical, Waypoint, WaypointPage, MISSION_WINDOW_WAYPOINTS,
    PAGE_WAYPOINTS,
};
use heapless::Vec;
use protocol::{
    status, ActuatorCommand, ControllerTuning, MissionPage, MissionUpload, Mode, NackReason,
    MAX_PAGE_WAYPOINTS,
};

// Guidance's capacities are the wire's: a page always fits, the window is the announced one.
const _: () = assert!(PAGE_WAYPOINTS == MAX_PAGE_WAYPOINTS);
const _: () = assert!(MISSION_WINDOW_WAYPOINTS == protocol::MISSION_WINDOW_WAYPOINTS);

/// One way-point.
pub fn waypoint(w: &protocol::Waypoint) -> Waypoint {
    Waypoint {
        position_ned_m: w.position_ned_m,
        speed_mps: w.speed_mps,
        vertical: match w.vertical {
            protocol::VerticalReference::Depth => Vertical::Depth,
            protocol::VerticalReference::Altitude(a) => Vertical::Altitude(a),
        },
    }
}

/// The wire's name of what the vertical guidance tracked (`surfacing`: the failsafe's
/// controlled ascent).
pub fn vertical_mode(m: VerticalMode, surfacing: bool) -> protocol::VerticalMode {
    match m {
        _ if surfacing => protocol::VerticalMode::Surfacing,
        VerticalMode::Depth => protocol::VerticalMode::Depth,
        VerticalMode::Altitude => protocol::VerticalMode::Altitude,
        VerticalMode::BottomLockLost => protocol::VerticalMode::BottomLockLost,
    }
}

/// The way-points of one page (the capacities are equal, so every one is kept).
pub fn waypoints(
    ws: &Vec<protocol::Waypoint, MAX_PAGE_WAYPOINTS>,
) -> Vec<Waypoint, PAGE_WAYPOINTS> {
    let mut out = Vec::new();
    for w in ws.iter() {
        // Same capacity (asserted above): cannot fail.
        let _ = out.push(waypoint(w));
    }
    out
}

/// The start of a mission of an upload.
pub fn mission_start(m: &MissionUpload) -> MissionStart {
    MissionStart {
        lookahead_horizontal_m: m.lookahead_horizontal_m,
        lookahead_vertical_m: m.lookahead_vertical_m,
        acceptance_radius_m: m.acceptance_radius_m,
        total_waypoints: m.total_waypoints,
        waypoints: waypoints(&m.waypoints),
    }
}

/// The way-points of a mission page.
pub fn waypoint_page(p: &MissionPage) -> WaypointPage {
    WaypointPage {
        first_index: p.first_index,
        waypoints: waypoints(&p.waypoints),
    }
}

/// The domain form of an uploaded tuning (the one conversion from the wire type).
pub fn tuning(t: &ControllerTuning) -> Tuning {
    Tuning {
        surge_pitch_poles: t.surge_pitch_poles,
        yaw_poles: t.yaw_poles,
        k_sigma_pitch: t.k_sigma_pitch,
        k_sigma_yaw: t.k_sigma_yaw,
        reference_bandwidth_radps: t.reference_bandwidth_radps,
        speed_bandwidth_radps: t.speed_bandwidth_radps,
        pitch_reference_limit_rad: t.pitch_reference_limit_rad,
        integral_los_gain: t.integral_los_gain,
    }
}

/// The actuator command of the controller's demands: `mode`, and the status bits of what
/// saturated, of low authority and of a starved mission.
pub fn actuator_command(seq: u32, d: &Demands, mode: Mode, starved: bool) -> ActuatorCommand {
    let flags = [
        (d.saturated.rpm, status::RPM_SATURATED),
        (d.saturated.dive_rudder, status::DIVE_RUDDER_SATURATED),
        (
            d.saturated.steering_rudder,
            status::STEERING_RUDDER_SATURATED,
        ),
        (d.low_authority, status::LOW_AUTHORITY),
        (starved, status::MISSION_STARVED),
    ];
    let status = flags.iter().filter(|f| f.0).fold(0u8, |acc, f| acc | f.1);
    ActuatorCommand {
        seq,
        rpm: d.rpm,
        dive_rudder_rad: d.dive_rudder_rad,
        steering_rudder_rad: d.steering_rudder_rad,
        mode,
        status,
    }
}

impl From<MissionError> for NackReason {
    fn from(e: MissionError) -> Self {
        match e {
            MissionError::NonFinite { .. } => NackReason::NonFinite,
            MissionError::WaypointCount { .. } => NackReason::WaypointCount,
            MissionError::ZeroLengthLeg { .. } => NackReason::ZeroLengthLeg,
            MissionError::BadGeometry { .. } => NackReason::BadGeometry,
            MissionError::BadSpeed { .. } => NackReason::BadSpeed,
            MissionError::BadAltitude { .. } | MissionError::SlopedAltitudeLeg { .. } => {
                NackReason::BadGeometry
            }
            MissionError::MoreThanAnnounced { .. } => NackReason::WaypointCount,
            MissionError::PageOutOfOrder { .. } => NackReason::PageOutOfOrder,
            MissionError::WindowFull { .. } => NackReason::WindowFull,
        }
    }
}

impl From<TuningError> for NackReason {
    fn from(e: TuningError) -> Self {
        match e {
            TuningError::NonFinite { .. } => NackReason::NonFinite,
            TuningError::UnstablePole { .. } => NackReason::UnstablePoles,
            TuningError::OutOfRange { .. } => NackReason::BadGain,
        }
    }
}

impl From<SynthesisError> for NackReason {
    fn from(e: SynthesisError) -> Self {
        match e {
            SynthesisError::UnstablePole(_) | SynthesisError::RepeatedPole(_) => {
                NackReason::UnstablePoles
            }
            _ => NackReason::SynthesisFailed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Saturation;

    #[test]
    fn every_flag_has_its_own_status_bit() {
        let d = |saturated, low_authority| Demands {
            rpm: 100.0,
            dive_rudder_rad: 0.1,
            steering_rudder_rad: -0.1,
            saturated,
            low_authority,
            pitch_limit_rad: 0.7,
            reference: [0.0; 3],
            sliding: [0.0; 2],
        };
        let none = actuator_command(4, &d(Saturation::default(), false), Mode::Tracking, false);
        assert_eq!((none.seq, none.status, none.rpm), (4, 0, 100.0));
        let sat = |rpm, dive_rudder, steering_rudder| Saturation {
            rpm,
            dive_rudder,
            steering_rudder,
        };
        let cases = [
            (sat(true, false, false), false, false, status::RPM_SATURATED),
            (
                sat(false, true, false),
                false,
                false,
                status::DIVE_RUDDER_SATURATED,
            ),
            (
                sat(false, false, true),
                false,
                false,
                status::STEERING_RUDDER_SATURATED,
            ),
            (sat(false, false, false), true, false, status::LOW_AUTHORITY),
            (
                sat(false, false, false),
                false,
                true,
                status::MISSION_STARVED,
            ),
        ];
        let mut all = 0;
        for (s, low, starved, bit) in cases {
            let c = actuator_command(4, &d(s, low), Mode::Tracking, starved);
            assert_eq!(c.status, bit);
            all |= bit;
        }
        let c = actuator_command(4, &d(sat(true, true, true), true), Mode::Tracking, true);
        assert_eq!(c.status, all);
        assert_eq!(all.count_ones(), 5);
    }

    #[test]
    fn an_upload_keeps_every_value() {
        let w = protocol::Waypoint {
            vertical: protocol::VerticalReference::Altitude(12.5),
            position_ned_m: [1.0, -2.0, 3.5],
            speed_mps: 1.25,
        };
        let mut ws = Vec::new();
        for _ in 0..MAX_PAGE_WAYPOINTS {
            ws.push(w).unwrap();
        }
        let up = MissionUpload {
            seq: 9,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 15.0,
            acceptance_radius_m: 5.0,
            total_waypoints: 40,
            waypoints: ws.clone(),
        };
        let m = mission_start(&up);
        assert_eq!(m.waypoints.len(), MAX_PAGE_WAYPOINTS);
        assert!(m
            .waypoints
            .iter()
            .all(|v| v.position_ned_m == w.position_ned_m
                && v.vertical == crate::guidance::Vertical::Altitude(12.5)));
        assert_eq!((m.lookahead_vertical_m, m.total_waypoints), (15.0, 40));
        let p = waypoint_page(&MissionPage {
            seq: 3,
            first_index: 16,
            waypoints: ws,
        });
        assert_eq!((p.first_index, p.waypoints.len()), (16, MAX_PAGE_WAYPOINTS));
        assert_eq!(p.waypoints[3].speed_mps, 1.25);
    }
}
