//! The loop against injected faults (README, "Faults, Monte Carlo, currents"): a lossy, corrupting
//! link, a 2 s outage and bad sensor values, each on the case study flown by the real firmware in
//! lock-step.
//!
//! Longer runs: `host-sim run <scenario with a [faults] section>`.

use host_sim::faults::{DirectionFaults, DirectionStats, FaultConfig, SensorFaultConfig};
use host_sim::link::{InProcessLink, Link, LinkError};
use host_sim::runner::{in_process_link, run, RunOptions, RunOutput};
use host_sim::scenario::Scenario;
use integration_tests::run_captured;
use protocol::{
    status, ActuatorCommand, HostBound, HostDecoder, LinkCounters, Mode, SensorFrame, VehicleBound,
    VehicleDecoder,
};
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Duration;

const CAPTURE: RunOptions = RunOptions {
    capture: true,
    timeout: Duration::ZERO,
    key: None,
};

/// True if `sub` is `full` with some elements left out (order kept).
fn is_subsequence<T: PartialEq>(sub: &[T], full: &[T]) -> bool {
    let mut it = full.iter();
    sub.iter().all(|x| it.any(|y| y == x))
}

fn decode_down(bytes: &[u8]) -> (Vec<HostBound>, LinkCounters) {
    let mut d = HostDecoder::new();
    let msgs = d.feed(bytes).filter_map(Result::ok).collect();
    (msgs, d.counters())
}

fn decode_up(bytes: &[u8]) -> (Vec<VehicleBound>, LinkCounters) {
    let mut d = VehicleDecoder::new();
    let msgs = d.feed(bytes).filter_map(Result::ok).collect();
    (msgs, d.counters())
}

fn errors(c: &LinkCounters) -> u32 {
    c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors
}

fn commands(out: &RunOutput) -> Vec<ActuatorCommand> {
    let cap = out.capture.as_ref().expect("capture on");
    HostDecoder::new()
        .feed(&cap.down)
        .filter_map(|m| match m {
            Ok(HostBound::Actuator(c)) => Some(c),
            _ => None,
        })
        .collect()
}

fn sensor_frames(out: &RunOutput) -> Vec<SensorFrame> {
    let cap = out.capture.as_ref().expect("capture on");
    VehicleDecoder::new()
        .feed(&cap.up)
        .filter_map(|m| match m {
            Ok(VehicleBound::Sensor(f)) => Some(f),
            _ => None,
        })
        .collect()
}

fn assert_in_limits(cmds: &[ActuatorCommand]) {
    let rudder = 20f32.to_radians() + 1e-6;
    for c in cmds {
        assert!(
            c.rpm.is_finite() && c.rpm.abs() <= 230.0,
            "rpm {} at seq {}",
            c.rpm,
            c.seq
        );
        assert!(c.dive_rudder_rad.is_finite() && c.dive_rudder_rad.abs() <= rudder);
        assert!(c.steering_rudder_rad.is_finite() && c.steering_rudder_rad.abs() <= rudder);
    }
}

/// The vehicle's receiver counters in a telemetry must match a prefix of what the fault link
/// delivered (`before` clean frames, then the log): exactly its corrupted frames as errors,
/// and its clean frames plus at most the corrupted ones as accepted (the decoder recovers a
/// message whose own bytes and CRC were intact, see `protocol::decoder`).
fn telemetry_matches_log(tel: &LinkCounters, up: &DirectionStats) {
    let (ok, bad) = (u64::from(tel.frames_ok), u64::from(errors(tel)));
    let mut clean = up.before_faults;
    let mut corrupted = 0u64;
    let fits = |clean: u64, corrupted: u64| corrupted == bad && (clean..=clean + bad).contains(&ok);
    let mut found = fits(clean, corrupted);
    for &c in &up.delivery_log {
        if c {
            corrupted += 1;
        } else {
            clean += 1;
        }
        found |= fits(clean, corrupted);
    }
    assert!(
        found,
        "telemetry counters {tel:?} fit no prefix of the injected log"
    );
}

#[test]
fn case_study_survives_5_percent_frame_loss_and_byte_corruption() {
    let mut s = Scenario::case_study().unwrap();
    let lossy = DirectionFaults {
        drop_rate: 0.05,
        byte_corruption_rate: 1e-3,
        ..Default::default()
    };
    s.faults = FaultConfig {
        seed: 11,
        up: lossy,
        down: lossy,
        ..Default::default()
    };
    let (probe, log) = Probe::new(&s);
    let out = run(&s, probe, &CAPTURE, &mut |_| {}).expect("a lossy link does not abort the run");
    let log = log.borrow();
    let cap = out.capture.as_ref().unwrap();
    let sum = &out.summary;
    let f = &out.fault_stats;
    println!(
        "up {:?}\ndown {:?}\nheld {} steps\ny {:?}\nz {:?}",
        (
            f.up.frames_in,
            f.up.dropped,
            f.up.corrupted,
            f.up.corrupted_bytes
        ),
        (
            f.down.frames_in,
            f.down.dropped,
            f.down.corrupted,
            f.down.corrupted_bytes
        ),
        out.held_command_times_s.len(),
        sum.cross_track,
        sum.vertical_track
    );
    assert_eq!(out.samples.len(), 1500, "ran to the end");
    // Something was injected in each direction, at about the configured rates.
    for d in [&f.up, &f.down] {
        let rate = d.dropped as f64 / d.frames_in as f64;
        assert!((0.03..0.07).contains(&rate), "drop rate {rate}");
        assert!(d.corrupted > 10, "{d:?}");
    }
    // No damaged message is ever accepted: what each receiver accepted is, message for
    // message, what the other side sent, with some left out.
    let (sent_down, _) = decode_down(&log.down);
    let (got_down, host) = decode_down(&cap.down);
    assert!(is_subsequence(&got_down, &sent_down));
    let (sent_up, _) = decode_up(&cap.up);
    let (got_up, vehicle) = decode_up(&log.up);
    assert!(is_subsequence(&got_up, &sent_up));
    // Host side: every delivered corrupted frame was counted as an error; accepted are the
    // clean ones plus the few whose damage missed the message and its CRC.
    assert_eq!(host, out.host_counters);
    let clean_down = f.down.before_faults + f.down.delivered - f.down.corrupted;
    assert_eq!(u64::from(errors(&host)), f.down.corrupted);
    assert!((clean_down..=clean_down + f.down.corrupted).contains(&u64::from(host.frames_ok)));
    let clean_up = f.up.before_faults + f.up.delivered - f.up.corrupted;
    assert_eq!(u64::from(errors(&vehicle)), f.up.corrupted);
    assert!((clean_up..=clean_up + f.up.corrupted).contains(&u64::from(vehicle.frames_ok)));
    println!(
        "recovered intact messages from damaged frames: {} down, {} up",
        u64::from(host.frames_ok) - clean_down,
        u64::from(vehicle.frames_ok) - clean_up
    );
    // Vehicle side, as reported in telemetry.
    let tel = out.last_telemetry.expect("telemetry");
    assert!(errors(&tel.link) > 0);
    telemetry_matches_log(&tel.link, &f.up);
    // A step is held when its frame or its command was lost or damaged.
    assert!(out.held_command_times_s.len() > 100);
    assert_in_limits(&commands(&out));
    drop(log);
    // Converges as the fault-free case study does (y < 0.5 m by 78.4 s, z by 101.4 s).
    let (y, z) = sum.whole_run().expect("one-leg run: whole-run figures");
    assert!(y.time_below_0_5m_s.is_some_and(|t| t <= 85.0), "{y:?}");
    assert!(z.time_below_0_5m_s.is_some_and(|t| t <= 110.0), "{z:?}");
    assert!(y.final_abs_m < 0.1 && z.final_abs_m < 0.1, "{y:?} {z:?}");
    assert!(y.overshoot_m < 1.0 && z.overshoot_m < 1.0);
}

/// What a [`Probe`] saw, under the fault link.
#[derive(Default)]
struct ProbeLog {
    /// (board time ms, firmware mode) after every board tick and every delivered chunk.
    modes: Vec<(u32, Mode)>,
    /// Bytes that reached the vehicle (after the faults).
    up: Vec<u8>,
    /// Bytes the vehicle sent (before the faults).
    down: Vec<u8>,
}

/// Sits between the fault link and the in-process firmware and records what passes.
struct Probe {
    inner: InProcessLink,
    now_ms: u32,
    log: Rc<RefCell<ProbeLog>>,
}

impl Probe {
    fn new(s: &Scenario) -> (Self, Rc<RefCell<ProbeLog>>) {
        let log = Rc::new(RefCell::new(ProbeLog::default()));
        let p = Self {
            inner: in_process_link(s).unwrap(),
            now_ms: 0,
            log: log.clone(),
        };
        (p, log)
    }

    fn record(&mut self) {
        let mode = self.inner.firmware().autopilot.mode();
        self.log.borrow_mut().modes.push((self.now_ms, mode));
    }
}

impl Link for Probe {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.log.borrow_mut().up.extend_from_slice(bytes);
        self.inner.send(bytes)?;
        self.record();
        Ok(())
    }
    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        let before = out.len();
        let n = self.inner.recv(out, timeout)?;
        if let Some(b) = out.get(before..) {
            self.log.borrow_mut().down.extend_from_slice(b);
        }
        Ok(n)
    }
    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        self.now_ms = now_ms;
        self.inner.board_time(now_ms)?;
        self.record();
        Ok(())
    }
    fn vehicle_key(&self) -> Option<host_sim::keys::KeyMaterial> {
        self.inner.vehicle_key()
    }
}

#[test]
fn outage_of_2_s_enters_failsafe_then_recovers_and_converges() {
    let mut s = Scenario::case_study().unwrap();
    s.faults.outages_s = vec![[60.0, 62.0]];
    let (probe, log) = Probe::new(&s);
    let out = run(&s, probe, &CAPTURE, &mut |_| {}).unwrap();
    let log = &log.borrow().modes;

    // The vehicle: tracking until the outage, failsafe no later than 500 ms into it.
    let first_fs = log
        .iter()
        .find(|(_, m)| *m == Mode::Failsafe)
        .expect("failsafe entered")
        .0;
    assert!(log
        .iter()
        .filter(|(t, _)| (1000..60_000).contains(t))
        .all(|(_, m)| *m == Mode::Tracking));
    println!("failsafe at board time {first_fs} ms");
    assert!(
        (60_000..=60_500).contains(&first_fs),
        "failsafe at {first_fs} ms"
    );
    // It stays in failsafe until recovery_frames (10) good frames after the outage, then
    // resumes warm (the failsafe lasted 2.9 s).
    let back = log
        .iter()
        .find(|(t, m)| *t > first_fs && *m == Mode::Tracking)
        .expect("tracking again")
        .0;
    println!("tracking again at board time {back} ms");
    assert_eq!(back, 62_900, "recovered after 10 good frames from 62.0 s");

    // The host: lost every reply of the outage, held the last command for those steps...
    assert_eq!(out.held_command_times_s.len(), 20);
    assert!(out
        .held_command_times_s
        .iter()
        .all(|t| (60.0..62.0).contains(t)));
    // ...then saw the failsafe output for the recovery frames, and tracking again.
    let cmds = commands(&out);
    let fs: Vec<_> = cmds.iter().filter(|c| c.mode == Mode::Failsafe).collect();
    assert_eq!(fs.len(), 9, "failsafe answers to frames 62.0..62.8 s");
    for c in &fs {
        assert_eq!(
            (c.rpm, c.dive_rudder_rad, c.steering_rudder_rad),
            (0.0, 0.0, 0.0)
        );
        assert!((621..=629).contains(&c.seq), "seq {}", c.seq);
    }
    assert_in_limits(&cmds);
    let mode_at = |t: f64| {
        out.samples
            .iter()
            .find(|x| (x.t_s - t).abs() < 1e-6)
            .map(|x| x.mode)
    };
    assert_eq!(mode_at(62.5), Some(4));
    assert_eq!(mode_at(63.0), Some(2));
    assert!(out
        .samples
        .iter()
        .filter(|x| x.t_s > 63.0)
        .all(|x| x.mode == 2));
    let (y, z) = out
        .summary
        .whole_run()
        .expect("one-leg run: whole-run figures");
    println!("y {y:?}\nz {z:?}");
    assert!(y.final_abs_m < 0.05 && z.final_abs_m < 0.05, "{y:?} {z:?}");
    // The outage hits mid-approach; the recovery is warm (docs/design.md, Riding through a
    // bad link): measured y < 0.5 m from 89.6 s (78.4 s without the outage; 93.3 s with a
    // cold restart), overshoot 0.69 m (1.32 m cold); z from 101.4 s (101.4 s).
    assert!(y.time_below_0_5m_s.is_some_and(|t| t <= 92.0), "{y:?}");
    assert!(y.overshoot_m < 0.8, "{y:?}");
    assert!(z.time_below_0_5m_s.is_some_and(|t| t <= 110.0), "{z:?}");
    let u_min = out
        .samples
        .iter()
        .filter(|x| x.t_s > 60.0 && x.t_s < 90.0)
        .map(|x| x.u_mps)
        .fold(f64::INFINITY, f64::min);
    println!("min u after the outage {u_min} m/s");
}

fn frame_is_invalid(f: &SensorFrame, prev_time_ms: Option<u32>) -> bool {
    let vals = [
        f.position_ned_m,
        f.attitude_rad,
        f.velocity_body_mps,
        f.rates_body_radps,
    ];
    let finite = vals.iter().flatten().all(|v| v.is_finite());
    let in_range = f.position_ned_m.iter().all(|x| x.abs() < 1e6)
        && f.attitude_rad[0].abs() <= std::f32::consts::PI
        && f.attitude_rad[1].abs() < std::f32::consts::FRAC_PI_2
        && f.attitude_rad[2].abs() <= 4.0 * std::f32::consts::PI
        && f.velocity_body_mps.iter().all(|x| x.abs() <= 10.0)
        && f.rates_body_radps.iter().all(|x| x.abs() <= 5.0);
    !finite || !in_range || prev_time_ms.is_some_and(|t| f.time_ms <= t)
}

#[test]
fn nan_infinite_and_out_of_range_sensor_values_never_reach_an_actuator() {
    let mut s = Scenario::case_study().unwrap();
    s.faults = FaultConfig {
        seed: 5,
        sensor: SensorFaultConfig {
            nan_rate: 0.02,
            inf_rate: 0.02,
            spike_rate: 0.02,
            spike_magnitude: 1e7,
            time_back_rate: 0.01,
            time_back_ms: 300,
            freeze_rate: 0.005,
            freeze_frames: 5,
        },
        ..Default::default()
    };
    let out = run_captured(&s).unwrap();
    let st = out.fault_stats.sensor;
    println!("{st:?}");
    assert!(st.nan > 10 && st.inf > 10 && st.spikes > 10 && st.time_back > 5 && st.frozen > 5);
    let frames = sensor_frames(&out);
    let cmds = commands(&out);
    assert_eq!(frames.len(), cmds.len());
    assert_in_limits(&cmds);
    let mut prev_time = None;
    let mut prev_cmd: Option<ActuatorCommand> = None;
    let mut rejected = 0u32;
    for (f, c) in frames.iter().zip(&cmds) {
        assert_eq!(f.seq, c.seq);
        if frame_is_invalid(f, prev_time) {
            rejected += 1;
            assert!(
                c.status & status::INPUT_REJECTED != 0,
                "seq {} accepted",
                f.seq
            );
            // Held (tracking, within the grace frames) or neutral: never computed from it.
            let held = prev_cmd.is_some_and(|p| {
                (c.rpm, c.dive_rudder_rad, c.steering_rudder_rad)
                    == (p.rpm, p.dive_rudder_rad, p.steering_rudder_rad)
            });
            let neutral = (c.rpm, c.dive_rudder_rad, c.steering_rudder_rad) == (0.0, 0.0, 0.0);
            assert!(held || neutral, "seq {}: {c:?} after {prev_cmd:?}", f.seq);
        } else {
            assert!(
                c.status & status::INPUT_REJECTED == 0,
                "seq {} rejected",
                f.seq
            );
            prev_time = Some(f.time_ms);
        }
        prev_cmd = Some(*c);
    }
    println!("rejected {rejected} of {} frames", frames.len());
    assert!(u64::from(rejected) >= st.nan + st.inf);
    assert_eq!(
        out.last_telemetry.unwrap().rejected_frames,
        rejected,
        "the vehicle's count"
    );
    let (y, z) = out
        .summary
        .whole_run()
        .expect("one-leg run: whole-run figures");
    println!("y {y:?}\nz {z:?}");
    assert!(y.final_abs_m < 0.1 && z.final_abs_m < 0.1, "{y:?} {z:?}");
}

/// Drops the telemetry of every third step on the way back (the actuator command still
/// arrives): what a late telemetry frame looks like to the runner over a slow link.
struct TelemetryLoss {
    inner: InProcessLink,
    decoder: protocol::HostDecoder,
    replies: u32,
}

impl Link for TelemetryLoss {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.inner.send(bytes)
    }
    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        let mut raw = Vec::new();
        self.inner.recv(&mut raw, timeout)?;
        let before = out.len();
        for m in self.decoder.feed(&raw).flatten() {
            if let protocol::HostBound::Telemetry(_) = m {
                self.replies += 1;
                if self.replies.is_multiple_of(3) {
                    continue;
                }
            }
            let mut buf = [0u8; protocol::MAX_HOST_BOUND_FRAME];
            out.extend_from_slice(protocol::encode_host_bound(&m, &mut buf).expect("fits"));
        }
        Ok(out.len() - before)
    }
    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        self.inner.board_time(now_ms)
    }
    fn vehicle_key(&self) -> Option<host_sim::keys::KeyMaterial> {
        self.inner.vehicle_key()
    }
}

#[test]
fn lost_telemetry_keeps_the_truth_errors_on_the_active_leg() {
    use host_sim::scenario::WaypointConfig;
    // Two legs: north 300 m, then east; the switch happens mid-run.
    let mut s = Scenario::case_study().unwrap();
    s.duration_s = 400.0;
    s.speed_profile.clear();
    s.mission.waypoints = [
        [0.0, 0.0, 100.0],
        [300.0, 0.0, 100.0],
        [300.0, 400.0, 100.0],
    ]
    .into_iter()
    .map(|p| WaypointConfig {
        position_ned_m: p,
        speed_mps: 1.5,
        altitude_m: None,
    })
    .collect();
    let clean = run_captured(&s).expect("runs");
    let link = TelemetryLoss {
        inner: in_process_link(&s).unwrap(),
        decoder: protocol::HostDecoder::new(),
        replies: 0,
    };
    let opts = RunOptions {
        capture: false,
        timeout: Duration::ZERO,
        key: None,
    };
    let lossy = run(&s, link, &opts, &mut |_| {}).expect("runs");
    assert!(
        clean.samples.iter().any(|x| x.active_leg == 1),
        "the leg switch happened"
    );
    assert_eq!(clean.samples.len(), lossy.samples.len());
    // Telemetry does not steer the vehicle: the same truth. Every step's truth errors are the
    // clean run's, but for the steps right at the switch, whose telemetry was lost (their last
    // report is one step old, so still the previous leg).
    let mut differing = 0;
    for (a, b) in clean.samples.iter().zip(&lossy.samples) {
        assert_eq!((a.north_m, a.east_m), (b.north_m, b.east_m));
        if a.cross_track_m != b.cross_track_m {
            differing += 1;
            assert_eq!(b.active_leg + 1, a.active_leg, "{} s", a.t_s);
        }
        assert!(b.active_leg <= a.active_leg);
    }
    println!("steps scored on the previous leg: {differing}");
    assert!(differing <= 1, "{differing}");
}
