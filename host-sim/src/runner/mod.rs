//! The lock-step runner: the simulator owns time; it sends sensor frame k, waits for the
//! command answering frame k (matched by sequence number), then integrates one control
//! period (docs/design.md, Lock-step, as PX4's lock-step does).

mod observer;
mod sample;
mod seabed;
mod uploads;

pub use observer::StepObserver;

use crate::faults::{FaultLink, FaultStats, SensorFaults};
use crate::keys::KeyMaterial;
use crate::link::session::{Capture, Session, SessionError};
use crate::link::{InProcessLink, Link};
use crate::plant::{Plant, State};
use crate::report::{summarize, ActuatorLimits, RunContext, Sample, Summary};
use crate::scenario::Scenario;
use crate::scenario_check::tuning_refusal;
use crate::sensors::{time_ms, SensorModel};
use crate::truth_path::TruthLeg;
use anyhow::{anyhow, Context, Result};
use firmware::link::FirmwareLink;
use firmware::model::VehicleParams;
use firmware::{Autopilot, DEFAULT_TUNING};
use protocol::{Command, LinkCounters, Mode, Telemetry};
use sample::{link_step, sample};
use std::time::Duration;

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// One sample per control step.
    pub samples: Vec<Sample>,
    /// Metrics.
    pub summary: Summary,
    /// What the summary was computed against (scenario, speed profile, planned path,
    /// actuator limits); its path is what the plots draw.
    pub context: RunContext,
    /// Raw link bytes, if captured.
    pub capture: Option<Capture>,
    /// Host receiver counters.
    pub host_counters: LinkCounters,
    /// The vehicle's last telemetry.
    pub last_telemetry: Option<Telemetry>,
    /// Bytes sent to / received from the vehicle.
    pub bytes_up_down: (u64, u64),
    /// What the scenario's `[faults]` injected (all zero without faults).
    pub fault_stats: FaultStats,
    /// Times (s) of the steps whose reply never came (lost to an injected link fault): the
    /// plant kept the previous command for that step.
    pub held_command_times_s: Vec<f64>,
}

/// Options that do not belong in a scenario file.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Record the link bytes.
    pub capture: bool,
    /// Reply timeout for a lock-step exchange.
    pub timeout: Duration,
    /// The key to sign requests with (`--key FILE`); `None`: the link's own (in-process), or
    /// the development key when the vehicle announces it ([`Session::heartbeat`]).
    pub key: Option<KeyMaterial>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            capture: false,
            timeout: Duration::from_secs(2),
            key: None,
        }
    }
}

/// The nominal (firmware) and truth (plant) vehicles of a scenario.
pub fn vehicles(s: &Scenario) -> Result<(VehicleParams, VehicleParams)> {
    let path = s.vehicle_path();
    let nominal = s
        .nominal_vehicle()
        .with_context(|| format!("vehicle of scenario {}", s.name))?;
    let truth = s.mismatch.apply(&nominal, &path)?;
    Ok((nominal, truth))
}

/// The firmware's link end as it would boot on a board, with the scenario's nominal vehicle,
/// verifying requests with `key` in `session` (its boot nonce).
pub fn firmware_link(s: &Scenario, key: &KeyMaterial, session: u32) -> Result<FirmwareLink> {
    let (nominal, _) = vehicles(s)?;
    let ap = Autopilot::new(nominal, s.autopilot_config(), DEFAULT_TUNING).map_err(|e| {
        let why = tuning_refusal(&e, s, &s.vehicle_path());
        anyhow!("firmware rejected the vehicle or the default tuning: {why}")
    })?;
    Ok(FirmwareLink::new(ap.with_link_key(key.link_key(), session)))
}

/// [`firmware_link`] behind the in-process byte pipes, with a fresh random key and session
/// from the operating system (no two runs share them; the session signs with the same key).
pub fn in_process_link(s: &Scenario) -> Result<InProcessLink> {
    let key = KeyMaterial::random(crate::keys::DEFAULT_KEY_ID)?;
    let session = crate::keys::random_session()?;
    Ok(InProcessLink::new(firmware_link(s, &key, session)?, key))
}

/// Runs a scenario against the firmware in this process. The in-process firmware answers
/// synchronously (a reply is in the pipe when `send` returns), so the reply timeout is zero:
/// a reply lost to an injected fault costs no wall time.
pub fn run_in_process(
    s: &Scenario,
    opts: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutput> {
    run_in_process_observed(s, opts, progress, &mut ())
}

/// [`run_in_process`] with an observer of every step.
pub fn run_in_process_observed(
    s: &Scenario,
    opts: &RunOptions,
    progress: &mut dyn FnMut(f64),
    observer: &mut dyn StepObserver,
) -> Result<RunOutput> {
    let opts = RunOptions {
        timeout: Duration::ZERO,
        ..*opts
    };
    run_observed(s, in_process_link(s)?, &opts, progress, observer)
}

/// Runs a scenario over any link, with the scenario's `[faults]` injected between the
/// session and the link once the run has started. With link faults configured, a missing
/// reply is tolerated (the previous command is held for that step and its time recorded)
/// and a speed command is retried on the next step; without them, it aborts the run.
pub fn run<L: Link>(
    s: &Scenario,
    link: L,
    opts: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutput> {
    run_observed(s, link, opts, progress, &mut ())
}

/// [`run`] with an observer of every step.
pub fn run_observed<L: Link>(
    s: &Scenario,
    link: L,
    opts: &RunOptions,
    progress: &mut dyn FnMut(f64),
    observer: &mut dyn StepObserver,
) -> Result<RunOutput> {
    run_inner(s, link, opts, progress, observer, None)
}

/// [`run`], uploading the scenario's tuning again before every `every`-th sensor frame while
/// the run goes (each must be acked): the same gains, so the run is the plain run's, but the
/// vehicle synthesises them during the run (`cargo budget`'s upload figure).
pub fn run_reuploading_tuning<L: Link>(
    s: &Scenario,
    link: L,
    opts: &RunOptions,
    every: u64,
    progress: &mut dyn FnMut(f64),
) -> Result<RunOutput> {
    run_inner(s, link, opts, progress, &mut (), Some(every.max(1)))
}

fn run_inner<L: Link>(
    s: &Scenario,
    link: L,
    opts: &RunOptions,
    progress: &mut dyn FnMut(f64),
    observer: &mut dyn StepObserver,
    reupload_every: Option<u64>,
) -> Result<RunOutput> {
    let (nominal, truth) = vehicles(s)?;
    let i = &s.initial;
    let initial = State::from_arrays(
        [
            i.position_ned_m[0],
            i.position_ned_m[1],
            i.position_ned_m[2],
            i.attitude_rad[0],
            i.attitude_rad[1],
            i.attitude_rad[2],
        ],
        [
            i.velocity_body_mps[0],
            i.velocity_body_mps[1],
            i.velocity_body_mps[2],
            0.0,
            0.0,
            0.0,
        ],
    );
    let mut plant = Plant::new(&truth, s.plant_form, &s.integrator, &s.current, initial)?;
    let mut sensors = SensorModel::new(&s.sensors)?;
    let mut dvl = crate::dvl::Dvl::new(&s.dvl);
    let seabed = s.seabed_grid.as_deref();
    let link = FaultLink::new(link, &s.faults).context("scenario [faults]")?;
    let mut sensor_faults = SensorFaults::new(&s.faults).context("scenario [faults]")?;
    let tolerate = s.faults.link_faults_enabled();
    let mut session = Session::new(link, opts.timeout, opts.capture).with_key(opts.key);

    // Handshake and uploads: each must be acked before the run starts.
    let mut mission = uploads::start(&mut session, s, nominal)?;
    let cfg = s.autopilot_config();

    let dt = s.period_s();
    let steps = (s.duration_s / dt).round() as u64;
    let mut speed_steps = s.speed_profile.clone();
    speed_steps.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut next_speed = 0usize;
    let waypoints: Vec<[f64; 3]> = s
        .mission
        .waypoints
        .iter()
        .map(|w| w.position_ned_m)
        .collect();
    let legs: Vec<Option<TruthLeg>> = waypoints
        .windows(2)
        .map(|p| TruthLeg::new(p[0], p[1]))
        .collect();
    let mut samples = Vec::with_capacity(steps as usize + 1);
    let mut last_tel = None;
    let mut last_cmd: Option<protocol::ActuatorCommand> = None;
    let mut held = Vec::new();
    let context = RunContext {
        scenario_name: s.name.clone(),
        scenario_path: s.source_path.as_ref().map(|p| p.display().to_string()),
        speed_steps: s.speed_steps(),
        path: crate::planned_path::planned_path(
            &waypoints,
            &s.mission
                .waypoints
                .iter()
                .map(|w| w.speed_mps)
                .collect::<Vec<_>>(),
            &firmware::guidance::TurnLimits::from_config(&s.autopilot_config()),
        ),
        actuator_limits: ActuatorLimits {
            rpm_max: f64::from(truth.actuation.rpm_max),
            rudder_max_rad: f64::from(truth.actuation.rudder_max_rad),
        },
    };
    observer.start(&context)?;
    session.link_mut().activate();
    for k in 0..steps {
        let t = k as f64 * dt;
        if !mission.complete() {
            let leg = last_tel
                .as_ref()
                .map_or(0, |t: &Telemetry| t.active_leg as usize);
            uploads::send_page(&mut session, &mut mission, leg, tolerate, s)?;
        }
        while let Some(st) = speed_steps.get(next_speed) {
            if st.t_s > t + 1e-9 {
                break;
            }
            match session.command(Command::SetSpeed(st.speed_mps as f32)) {
                // Lost to an injected fault: retry on the next step.
                Err(SessionError::Timeout { .. }) if tolerate => break,
                r => r?.map_err(|reason| {
                    let max = f64::from(cfg.max_speed_mps);
                    let v = st.speed_mps;
                    let why = if v > 0.0 && v <= max {
                        String::new()
                    } else {
                        format!(": speed_profile[{next_speed}].speed_mps = {v} is out of range (0, {max}]")
                    };
                    anyhow!("vehicle refused the speed command at {} s ({reason:?}){why}", st.t_s)
                })?,
            }
            next_speed += 1;
        }
        if reupload_every.is_some_and(|n| k > 0 && k % n == 0) {
            uploads::tuning_again(&mut session, s)?;
        }
        session.link_mut().board_time(time_ms(t))?;
        let seq = u32::try_from(k + 1).context("sequence number overflow")?;
        let mut frame = sensors.measure(seq, t, plant.state(), &plant.current_ned());
        let eta: [f64; 6] = plant.state().eta.into();
        let bottom = match seabed {
            Some(g) => Some(seabed::under(g, t, &eta)?),
            None => None,
        };
        frame.altitude_m = seabed
            .and_then(|g| dvl.measure(t, &eta, g))
            .map(|a| a as f32);
        sensor_faults.apply(&mut frame);
        let (cmd, tel, reply_lost) = match session.exchange(&frame) {
            Ok((cmd, tel)) => (cmd, tel, false),
            Err(SessionError::Timeout { .. }) if tolerate => {
                held.push(t);
                let prev = last_cmd.unwrap_or(protocol::ActuatorCommand {
                    seq: 0,
                    rpm: 0.0,
                    dive_rudder_rad: 0.0,
                    steering_rudder_rad: 0.0,
                    mode: Mode::Armed,
                    status: 0,
                });
                (prev, None, true)
            }
            Err(e) => return Err(e.into()),
        };
        last_cmd = Some(cmd);
        if tel.is_some() {
            last_tel = tel;
        }
        let state = *plant.state();
        // A step whose telemetry was lost or late keeps the last reported leg (not leg 0).
        let leg = last_tel
            .as_ref()
            .map_or(0, |t| usize::try_from(t.active_leg).unwrap_or(usize::MAX));
        let mut step = Sample {
            link: link_step(&mut session, &last_tel, tel.is_some(), reply_lost),
            ..sample(t, &state, &plant, &cmd, tel.as_ref(), leg, &legs)
        };
        step.seabed_down_m = bottom.unwrap_or(f64::NAN);
        step.altitude_m = step.seabed_down_m - step.down_m;
        step.altitude_measured_m = frame.altitude_m.map_or(f64::NAN, f64::from);
        observer.step(&step)?;
        samples.push(step);
        plant.step(&(&cmd).into(), dt)?;
        if k % 50 == 0 {
            progress(t / s.duration_s);
        }
        if cmd.mode == Mode::Complete {
            break;
        }
    }
    // Shut the vehicle down so an emulated board exits (host_sim::link::pty); acked like any
    // command, so the summary is only produced when the vehicle was alive to the end.
    match session.command(Command::Shutdown) {
        // Lost to an injected fault: the run itself is complete.
        Err(SessionError::Timeout { .. }) if tolerate => {}
        r => r?.map_err(|r| anyhow::anyhow!("shutdown refused: {r:?}"))?,
    }
    progress(1.0);
    let summary = summarize(&samples, &context);
    let (up, down) = session.link_mut().stats();
    let fault_stats = FaultStats {
        up,
        down,
        sensor: sensor_faults.stats(),
    };
    Ok(RunOutput {
        fault_stats,
        held_command_times_s: held,
        samples,
        summary,
        context,
        host_counters: session.counters(),
        bytes_up_down: session.byte_counts(),
        capture: session.take_capture(),
        last_telemetry: last_tel,
    })
}
