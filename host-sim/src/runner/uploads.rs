//! The run's start: handshake, tuning, limits and mission uploads, Arm and Start, and the mission
//! pages sent while the run goes (protocol SPEC.md section 5.3). A refusal is explained by
//! running the firmware's own validator on the refused request.

use crate::link::session::{Session, SessionError};
use crate::link::Link;
use crate::mission_stream::MissionStream;
use crate::scenario::Scenario;
use crate::scenario_check::{check_page, mission_message, tuning_refusal};
use anyhow::{anyhow, bail, Result};
use firmware::guidance::Mission;
use firmware::model::VehicleParams;
use firmware::Autopilot;
use protocol::{
    Command, LimitsUpload, MissionPage, MissionUpload, NackReason, ParamUpload, Request,
};

/// Heartbeat, tuning, the mission's upload and as many pages as the window takes at leg 0,
/// Arm and Start; each must be acked. Returns the mission stream for the pages still due.
pub(super) fn start<L: Link>(
    session: &mut Session<L>,
    s: &Scenario,
    nominal: VehicleParams,
) -> Result<MissionStream> {
    let hb = session.heartbeat(protocol::HEARTBEAT)?;
    if !protocol::schema_compatible(&hb.schema) {
        bail!(
            "vehicle schema {:?} differs from the host's {:?}",
            hb.schema,
            protocol::HEARTBEAT
        );
    }
    let tuning = s.tuning();
    let cfg = s.autopilot_config();
    session
        .require(|seq| Request::Params(ParamUpload { seq, tuning }))
        .map_err(|e| {
            refused(e, "tuning upload", || {
                let why = Autopilot::new(nominal, cfg, tuning).err()?;
                Some(tuning_refusal(&why, s, &s.vehicle_path()))
            })
        })?;
    if let Some(l) = &s.limits {
        let limits = l.to_wire();
        session
            .require(|seq| Request::Limits(LimitsUpload { seq, limits }))
            .map_err(|e| {
                refused(e, "limits upload", || {
                    let rpm_max = nominal.actuation.rpm_max;
                    let why = firmware::limits::validate_limits(&limits, rpm_max).err()?;
                    Some(format!("limits.{why}"))
                })
            })?;
    }
    let mut mission = s.mission_stream();
    let Some(upload) = mission.upload(0) else {
        bail!(
            "scenario {}: mission.waypoints has {} way-points; at most {} fit the wire",
            s.name,
            mission.total(),
            u32::MAX
        );
    };
    session
        .require(|seq| Request::Mission(with_seq(upload.clone(), seq)))
        .map_err(|e| {
            refused(e, "mission upload", || {
                let why = Mission::new(&firmware::wire::mission_start(&upload), cfg.max_speed_mps)
                    .err()?;
                Some(mission_message(s, &why))
            })
        })?;
    mission.upload_acked();
    // Fill the window before the start (leg 0), so a long mission starts with 32 way-points.
    while send_page(session, &mut mission, 0, false, s)? {}
    session
        .command(Command::Arm)?
        .map_err(|r| anyhow::anyhow!("arm refused: {r:?}"))?;
    session
        .command(Command::Start)?
        .map_err(|r| anyhow::anyhow!("start refused: {r:?}"))?;

    Ok(mission)
}

/// A refused request, explained by the firmware's validator run on the same request on the
/// host (`detail`); the wire reason alone when the host's copy accepts it (the vehicle's mode
/// or configuration differs).
fn refused(e: SessionError, what: &str, detail: impl FnOnce() -> Option<String>) -> anyhow::Error {
    match e {
        SessionError::Nack { seq, reason } => match detail() {
            Some(d) => anyhow!("vehicle refused the {what} (request {seq}, {reason:?}): {d}"),
            None => anyhow!("vehicle refused the {what} (request {seq}): {reason:?}"),
        },
        other => other.into(),
    }
}

/// `upload` with request number `seq`.
fn with_seq(mut upload: MissionUpload, seq: u32) -> MissionUpload {
    upload.seq = seq;
    upload
}

/// Sends the mission's next page if one is due and fits the vehicle's window while leg
/// `active_leg` is active; returns whether a page was acked. A page the vehicle had no room
/// for (by its own count) or, with `tolerate`, whose ack was lost is sent again later.
pub(super) fn send_page<L: Link>(
    session: &mut Session<L>,
    mission: &mut MissionStream,
    active_leg: usize,
    tolerate: bool,
    s: &Scenario,
) -> Result<bool> {
    let Some(page) = mission.next_page(active_leg, 0) else {
        return Ok(false);
    };
    let r = session.request(|seq| {
        Request::MissionPage(MissionPage {
            seq,
            first_index: page.first_index,
            waypoints: page.waypoints.clone(),
        })
    });
    match r {
        Ok(Ok(())) => {
            mission.page_acked(&page);
            Ok(true)
        }
        Ok(Err(NackReason::WindowFull)) => Ok(false),
        Ok(Err(reason)) => {
            // Explained by the firmware's own page check, where it finds the fault.
            let first = page.first_index as usize;
            let what = format!(
                "mission page (way-points {first}..{})",
                first + page.waypoints.len()
            );
            Err(match check_page(s, &page) {
                Err(why) => anyhow!("vehicle refused the {what} ({reason:?}): {why}"),
                Ok(()) => anyhow!("vehicle refused the {what}: {reason:?}"),
            })
        }
        Err(SessionError::Timeout { .. }) if tolerate => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// The scenario's tuning uploaded again while the run goes; it must be acked.
pub(super) fn tuning_again<L: Link>(session: &mut Session<L>, s: &Scenario) -> Result<()> {
    let tuning = s.tuning();
    session
        .require(|seq| Request::Params(ParamUpload { seq, tuning }))
        .map_err(|e| anyhow!("tuning upload during the run refused: {e}"))
}
