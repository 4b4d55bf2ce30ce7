//! Scenario checks, run by the loader before anything is simulated.
//!
//! In order (the first failure is reported):
//! 1. `duration_s` in (0, 1e6], `control_rate_hz` in [2, 100];
//! 2. the mission: exactly one of `waypoints` and `[mission.survey]` (which is checked and
//!    expanded here, `crate::survey`); then the firmware's own validators on what the run
//!    will send: `Mission::new` on the upload, `check_waypoints` on every page after
//!    it (any length: the mission is streamed, protocol SPEC.md section 5.3);
//! 3. `speed_profile`: times in [0, duration_s) and strictly increasing, speeds in (0, max];
//! 4. `initial`: every value finite, pitch in (-pi/2, pi/2) (Euler kinematics);
//! 5. `tuning`: the firmware's `validate_tuning` at the scenario's loop period;
//! 6. `integrator`, `current`, `sensors`, `faults` and `mismatch` (their own validators;
//!    `faults.outages_s` here, to name the index);
//! 7. `dvl`, `seabed` and the altitude legs (`crate::seabed::check`);
//! 8. the vehicle file (`crate::vehicle`), and gain synthesis of the tuning for it;
//! 9. `limits`, with the firmware's `validate_limits` for the vehicle's propeller.
//!
//! Every message names the field with its index, the value and the allowed range; the loader
//! prefixes the file.

use crate::environment::{index_suffix, CurrentError, OceanCurrent};
use crate::faults::FaultError;
use crate::scenario::Scenario;
use crate::sensors::{SensorError, SensorModel};
use crate::survey::SurveyLimits;
use firmware::gains::{validate_tuning, SynthesisError};
use firmware::guidance::mission_check::check_waypoints;
use firmware::guidance::{Mission, MissionError};
use firmware::wire;
use firmware::{Autopilot, AutopilotError};

/// Expands a survey into way-points and checks everything (module doc).
pub fn prepare(s: &mut Scenario) -> Result<(), String> {
    range(
        "duration_s",
        s.duration_s,
        s.duration_s > 0.0 && s.duration_s <= 1e6,
        "(0, 1e6]",
    )?;
    let rate = s.control_rate_hz;
    range(
        "control_rate_hz",
        rate,
        (2.0..=100.0).contains(&rate),
        "[2, 100]",
    )?;
    let cfg = s.autopilot_config();
    if let Some(survey) = s.mission.survey {
        if !s.mission.waypoints.is_empty() {
            return Err("mission has both `waypoints` and [mission.survey]; give one".into());
        }
        let limits = SurveyLimits {
            max_speed_mps: f64::from(cfg.max_speed_mps),
            max_depth_m: f64::from(cfg.max_depth_m),
        };
        s.mission.waypoints = survey
            .expand(&limits)
            .map_err(|e| format!("mission.survey.{e}"))?;
    } else if s.mission.waypoints.is_empty() {
        return Err("mission has neither `waypoints` nor [mission.survey]; give one".into());
    }
    check_mission(s)?;
    check_speed_profile(s)?;
    check_initial(s)?;
    let tuning = s.tuning();
    validate_tuning(&firmware::wire::tuning(&tuning), cfg.loop_period_s)
        .map_err(|e| format!("tuning.{e}"))?;
    check_environment(s)?;
    crate::seabed::check::prepare(s)?;
    check_vehicle(s)?;
    if let Some(l) = &s.limits {
        let rpm_max = s
            .nominal_vehicle()
            .map_err(|e| e.to_string())?
            .actuation
            .rpm_max;
        l.check(rpm_max)?;
    }
    Ok(())
}

/// `field = value is out of range why` unless `ok` and `value` is finite.
fn range(field: &str, value: f64, ok: bool, why: &str) -> Result<(), String> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(format!("{field} = {value} is out of range {why}"))
    }
}

/// `expected` in parentheses unless it is an interval already (`[0, 1]`).
fn bracketed(expected: &str) -> String {
    if expected.starts_with(['[', '(']) {
        expected.to_string()
    } else {
        format!("({expected})")
    }
}

/// A mission refusal in the scenario's terms (a survey's way-points are not in the file).
pub fn mission_message(s: &Scenario, e: &MissionError) -> String {
    let about_waypoints = !matches!(
        e,
        MissionError::BadGeometry { .. }
            | MissionError::NonFinite {
                field: firmware::guidance::MissionField::LookaheadHorizontal
                    | firmware::guidance::MissionField::LookaheadVertical
                    | firmware::guidance::MissionField::AcceptanceRadius,
                ..
            }
    );
    if s.mission.survey.is_some() && about_waypoints {
        format!("mission.survey expands to an invalid mission: {e}")
    } else {
        format!("mission.{e}")
    }
}

fn check_mission(s: &Scenario) -> Result<(), String> {
    let mut stream = s.mission_stream();
    let Some(upload) = stream.upload(0) else {
        return Err(format!(
            "mission.waypoints has {} way-points; at most {} fit the wire's u32 count",
            stream.total(),
            u32::MAX
        ));
    };
    let max_speed = s.autopilot_config().max_speed_mps;
    Mission::new(&wire::mission_start(&upload), max_speed).map_err(|e| mission_message(s, &e))?;
    stream.upload_acked();
    // Each page after the upload, as the vehicle checks it on arrival (its window aside).
    // (At a leg past every way-point the window is empty: every page fits.)
    while let Some(page) = stream.next_page(usize::MAX, 0) {
        check_page(s, &page)?;
        stream.page_acked(&page);
    }
    Ok(())
}

/// The firmware's page check (`check_waypoints`) on `page` of `s`'s mission, with the
/// way-point before the page as the vehicle holds it; the message names the field.
pub fn check_page(s: &Scenario, page: &protocol::MissionPage) -> Result<(), String> {
    let first = page.first_index as usize;
    let all = s.mission_waypoints();
    let previous = first
        .checked_sub(1)
        .and_then(|i| all.get(i))
        .map(wire::waypoint);
    let max_speed = s.autopilot_config().max_speed_mps;
    let page = wire::waypoint_page(page);
    check_waypoints(previous.as_ref(), first, &page.waypoints, max_speed)
        .map_err(|e| mission_message(s, &e))
}

fn check_speed_profile(s: &Scenario) -> Result<(), String> {
    let max = f64::from(s.autopilot_config().max_speed_mps);
    let end = s.duration_s;
    let mut previous: Option<f64> = None;
    for (i, st) in s.speed_profile.iter().enumerate() {
        let field = format!("speed_profile[{i}].t_s");
        match previous {
            None => range(
                &field,
                st.t_s,
                st.t_s >= 0.0 && st.t_s < end,
                &format!("[0, {end})"),
            )?,
            Some(p) => range(
                &field,
                st.t_s,
                st.t_s > p && st.t_s < end,
                &format!("({p}, {end}): times must increase"),
            )?,
        }
        previous = Some(st.t_s);
        let v = st.speed_mps;
        range(
            &format!("speed_profile[{i}].speed_mps"),
            v,
            v > 0.0 && v <= max,
            &format!("(0, {max}]"),
        )?;
    }
    Ok(())
}

fn check_initial(s: &Scenario) -> Result<(), String> {
    let i = &s.initial;
    for (name, values) in [
        ("position_ned_m", i.position_ned_m),
        ("attitude_rad", i.attitude_rad),
        ("velocity_body_mps", i.velocity_body_mps),
    ] {
        for (k, v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!("initial.{name}[{k}] = {v} is not finite"));
            }
        }
    }
    let pitch = i.attitude_rad[1];
    let half_pi = std::f64::consts::FRAC_PI_2;
    range(
        "initial.attitude_rad[1]",
        pitch,
        pitch.abs() < half_pi,
        "(-pi/2, pi/2) (Euler kinematics are singular at +-90 deg)",
    )
}

fn check_environment(s: &Scenario) -> Result<(), String> {
    let n = s.integrator.substeps;
    let max = crate::plant::MAX_SUBSTEPS;
    if !(1..=max).contains(&n) {
        return Err(format!(
            "integrator.substeps = {n} is out of range [1, {max}]"
        ));
    }
    OceanCurrent::new(&s.current).map_err(|e| match e {
        CurrentError::OutOfRange {
            field,
            index,
            value,
            expected,
        } => format!(
            "current.{field}{} = {value} is out of range {}",
            index_suffix(index),
            bracketed(expected)
        ),
    })?;
    SensorModel::new(&s.sensors).map_err(|e| match e {
        SensorError::OutOfRange {
            field,
            index,
            value,
            expected,
        } => format!(
            "sensors.{field}{} = {value} is out of range {}",
            index_suffix(index),
            bracketed(expected)
        ),
    })?;
    for (k, [t0, t1]) in s.faults.outages_s.iter().copied().enumerate() {
        if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t1 > t0) {
            return Err(format!(
                "faults.outages_s[{k}] = [{t0}, {t1}] is out of range (0 <= t0 < t1, finite)"
            ));
        }
    }
    s.faults.validate().map_err(|e| match e {
        FaultError::OutOfRange {
            field,
            value,
            expected,
        } => format!(
            "faults.{field} = {value} is out of range {}",
            bracketed(expected)
        ),
    })?;
    for (name, v) in [("damping", s.mismatch.damping), ("fin", s.mismatch.fin)] {
        range(&format!("mismatch.{name}"), v, v > 0.0, "(0, inf)")?;
    }
    Ok(())
}

fn check_vehicle(s: &Scenario) -> Result<(), String> {
    let path = s.vehicle_path();
    let nominal = s.nominal_vehicle().map_err(|e| e.to_string())?;
    s.mismatch
        .apply(&nominal, &path)
        .map_err(|e| format!("mismatch: {e}"))?;
    Autopilot::new(nominal, s.autopilot_config(), s.tuning())
        .map(|_| ())
        .map_err(|e| tuning_refusal(&e, s, &path))
}

/// An `Autopilot::new` failure in the scenario's terms.
pub fn tuning_refusal(e: &AutopilotError, s: &Scenario, vehicle: &std::path::Path) -> String {
    match e {
        AutopilotError::Tuning(t) => format!("tuning.{t}"),
        AutopilotError::Synthesis(x) => {
            let t = s.tuning();
            let v = vehicle.display();
            let poles = match x {
                SynthesisError::UnstablePole(n) | SynthesisError::RepeatedPole(n) => Some(*n),
                _ => None,
            };
            match poles {
                Some(n @ "yaw_poles") => {
                    format!(
                        "tuning.{n} = {:?}: gain synthesis failed for vehicle file {v}: {x}",
                        t.yaw_poles
                    )
                }
                Some(n) => format!(
                    "tuning.{n} = {:?}: gain synthesis failed for vehicle file {v}: {x}",
                    t.surge_pitch_poles
                ),
                None => format!(
                    "tuning: gain synthesis failed for vehicle file {v}: {x} (surge_pitch_poles = \
                     {:?}, yaw_poles = {:?})",
                    t.surge_pitch_poles, t.yaw_poles
                ),
            }
        }
        AutopilotError::Vehicle(v) => format!("vehicle file {}: {v:?}", vehicle.display()),
    }
}
