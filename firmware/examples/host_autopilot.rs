//! The firmware as a library, on the host: `cargo run -p firmware --example host_autopilot`.
//!
//! Part 1 drives [`Autopilot`] with typed requests (`handle`), as a test or a host-side tool
//! would: heartbeat, a 3-way-point mission streamed as an upload plus one page, arm, start,
//! then sensor frames from a tiny kinematic stand-in for the vehicle, and a Shutdown.
//!
//! Part 2 is what a board's main loop does (firmware/boards/mps2-an386/src/main.rs): requests
//! arrive as bytes, [`FirmwareLink::on_bytes`] decodes and handles them and writes the framed
//! replies to an `embedded_io::Write` sink (a UART there, a `Vec` here), and
//! [`FirmwareLink::tick`] runs the board-time watchdog from a timer.
//!
//! Every request is signed (protocol SPEC.md section 9): the vehicle announces its key id and
//! its session (a per-boot nonce) in its heartbeat, and the host signs each request with the
//! shared key, that session and a rising counter ([`Signer`]). The example uses the public
//! development key; a real vehicle's key comes from `host-sim keygen`.
//!
//! The run asserts what it shows (Tracking is reached, every command is within the actuator
//! limits, the watchdog fires when frames stop), so CI can run it as a check.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use firmware::link::FirmwareLink;
use firmware::model::VehicleParams;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use protocol::auth::{LinkKey, Signer};
use protocol::{
    encode_vehicle_bound, valid, ActuatorCommand, Command, CommandRequest, HostBound, HostDecoder,
    MissionPage, MissionUpload, Mode, Request, SensorFrame, Telemetry, VehicleBound, Waypoint,
    HEARTBEAT, MAX_VEHICLE_BOUND_FRAME,
};

/// Loop period, s: the default configuration's 10 Hz.
const DT_S: f32 = 0.1;

/// The shipped vehicle file, compiled in (a board crate can do the same, or generate a
/// `const VehicleParams` in build.rs as mps2-an386 does).
const VEHICLE_TOML: &str = include_str!("../../vehicles/hugin-1000.toml");

fn autopilot() -> Autopilot {
    let params: VehicleParams = toml::from_str(VEHICLE_TOML).expect("vehicle file parses");
    // Validates the vehicle and the tuning and synthesises the gains; an error names the cause.
    let ap = Autopilot::new(params, AutopilotConfig::default(), DEFAULT_TUNING)
        .expect("autopilot builds");
    // A board draws the session from its RNG at boot; any value that differs per boot does.
    ap.with_link_key(LinkKey::development(), 0x2026_1218)
}

/// The host's signer for the session the vehicle's heartbeat announced.
fn signer(heartbeat: &HostBound) -> Signer {
    let HostBound::Heartbeat(hb) = heartbeat else {
        panic!("expected the vehicle's heartbeat, got {heartbeat:?}");
    };
    assert_eq!(
        hb.key_id,
        protocol::auth::DEV_KEY_ID,
        "the vehicle's key id"
    );
    Signer::new(LinkKey::development(), hb.session)
}

/// The mission: 200 m north, then 150 m east, at 20 m depth and 1.5 m/s.
const WAYPOINTS: [[f32; 3]; 3] = [[0.0, 0.0, 20.0], [200.0, 0.0, 20.0], [200.0, 150.0, 20.0]];

fn wp(k: usize) -> Waypoint {
    Waypoint {
        vertical: protocol::VerticalReference::Depth,
        position_ned_m: WAYPOINTS[k],
        speed_mps: 1.5,
    }
}

/// Missions are streamed: the upload names the total and carries the first way-points (at
/// most `MAX_PAGE_WAYPOINTS`), the pages that follow append the rest, in order.
fn mission_upload() -> Request {
    Request::Mission(MissionUpload {
        seq: 1,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: 3,
        waypoints: (0..2).map(wp).collect(),
    })
}

fn mission_page() -> Request {
    Request::MissionPage(MissionPage {
        seq: 2,
        first_index: 2,
        waypoints: (2..3).map(wp).collect(),
    })
}

fn command(seq: u32, command: Command) -> Request {
    Request::Command(CommandRequest { seq, command })
}

/// Not the simulator: a point that moves at its speed along its heading and pitch, and takes
/// the autopilot's filtered references (pitch, yaw, speed in telemetry) as its new attitude
/// and speed. Enough to watch guidance steer it onto the legs.
struct Kinematic {
    pos: [f32; 3],
    pitch: f32,
    yaw: f32,
    speed: f32,
    rates: [f32; 3],
}

impl Kinematic {
    fn frame(&self, k: u32) -> SensorFrame {
        SensorFrame {
            altitude_m: None,
            seq: k,
            time_ms: k * 100,
            position_ned_m: self.pos,
            attitude_rad: [0.0, self.pitch, self.yaw],
            velocity_body_mps: [self.speed, 0.0, 0.0],
            water_velocity_body_mps: None,
            rates_body_radps: self.rates,
            valid: valid::ALL,
        }
    }

    fn advance(&mut self, t: &Telemetry) {
        let [pitch_d, yaw_d, speed_d] = t.reference;
        let dyaw = (yaw_d - self.yaw).sin().atan2((yaw_d - self.yaw).cos());
        self.rates = [0.0, (pitch_d - self.pitch) / DT_S, dyaw / DT_S];
        self.pitch = pitch_d;
        self.yaw = yaw_d.sin().atan2(yaw_d.cos());
        self.speed = speed_d;
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        let v = self.speed * DT_S;
        self.pos[0] += v * cp * cy;
        self.pos[1] += v * cp * sy;
        self.pos[2] -= v * sp; // NED: nose up (pitch > 0) climbs
    }
}

/// Starts 15 m east of the first leg and 5 m deep of it, heading north at 1.5 m/s.
fn start() -> Kinematic {
    Kinematic {
        pos: [0.0, 15.0, 25.0],
        pitch: 0.0,
        yaw: 0.0,
        speed: 1.5,
        rates: [0.0; 3],
    }
}

/// What CI checks of every command: finite and within the vehicle's actuator limits.
fn check_limits(c: &ActuatorCommand, ap: &Autopilot) {
    let a = &ap.params().actuation;
    let ok = c.rpm.is_finite()
        && c.rpm.abs() <= a.rpm_max
        && c.dive_rudder_rad.abs() <= a.rudder_max_rad
        && c.steering_rudder_rad.abs() <= a.rudder_max_rad;
    assert!(ok, "command out of limits: {c:?}");
}

/// One line per printed step: time, leg, mode, cross-track (y) and vertical-track (z) errors,
/// then the command (propeller, dive and steering rudders, status flags `protocol::status`).
fn show(c: &ActuatorCommand, t: &Telemetry) {
    let [_, y, z] = t.path_error_m;
    println!(
        "  t={:5.1} s leg {} {:?}: y={y:6.2} m z={z:5.2} m | rpm {:5.1} dive {:6.2} deg steer {:6.2} deg status {:#04x}",
        c.seq as f32 * DT_S,
        t.active_leg,
        c.mode,
        c.rpm,
        c.dive_rudder_rad.to_degrees(),
        c.steering_rudder_rad.to_degrees(),
        c.status,
    );
}

/// A request gets an ack (or a nack with its reason, which this example treats as fatal).
fn expect_ack(replies: &[HostBound], what: &str) {
    match replies.last() {
        Some(HostBound::Ack(_)) => println!("  {what}: ack"),
        other => panic!("{what}: expected an ack, got {other:?}"),
    }
}

fn part1_requests() {
    println!("part 1: Autopilot::handle with typed requests");
    let mut ap = autopilot();
    // The vehicle refuses to arm until it has seen a compatible heartbeat (same schema).
    let reply = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    let hb = reply.last().expect("a heartbeat reply");
    println!("  heartbeat: {hb:?}");
    let mut host = signer(hb);
    expect_ack(
        &ap.handle(&host.sign(mission_upload())),
        "mission upload (2 of 3 way-points)",
    );
    expect_ack(
        &ap.handle(&host.sign(mission_page())),
        "mission page (way-point 2)",
    );
    expect_ack(&ap.handle(&host.sign(command(3, Command::Arm))), "arm");
    expect_ack(&ap.handle(&host.sign(command(4, Command::Start))), "start");

    let mut vehicle = start();
    let mut tracked = false;
    for k in 1..=4000 {
        // One sensor frame in, [ActuatorCommand, Telemetry] out: the loop body.
        let (cmd, tel) = match ap
            .handle(&VehicleBound::Sensor(vehicle.frame(k)))
            .as_slice()
        {
            [HostBound::Actuator(c), HostBound::Telemetry(t)] => (*c, *t),
            other => panic!("a sensor frame gets actuator + telemetry, got {other:?}"),
        };
        check_limits(&cmd, &ap);
        tracked |= cmd.mode == Mode::Tracking;
        // Every 200 steps (20 s), and the last.
        if k % 200 == 1 || cmd.mode == Mode::Complete {
            show(&cmd, &tel);
        }
        if cmd.mode != Mode::Tracking {
            break;
        }
        vehicle.advance(&tel);
    }
    assert!(tracked, "the autopilot never reached Tracking");
    assert_eq!(ap.mode(), Mode::Complete, "the mission was not completed");

    expect_ack(
        &ap.handle(&host.sign(command(5, Command::Shutdown))),
        "shutdown",
    );
    assert!(ap.shutdown_requested());
}

/// The board's byte sink: `FirmwareLink` writes framed replies to any `embedded_io::Write`
/// (a UART on a board). Here it appends to a `Vec`, which the "host" then decodes.
struct VecSink(Vec<u8>);

impl embedded_io::ErrorType for VecSink {
    type Error = core::convert::Infallible;
}

impl embedded_io::Write for VecSink {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Both ends of the wire: the host side encodes requests and decodes replies, the vehicle side
/// is the `FirmwareLink` a board owns.
struct Wire {
    link: FirmwareLink,
    uart_tx: VecSink,
    host_rx: HostDecoder,
    buf: [u8; MAX_VEHICLE_BOUND_FRAME],
}

impl Wire {
    /// Sends one request as bytes and returns the decoded replies.
    fn send(&mut self, msg: &VehicleBound) -> Vec<HostBound> {
        let frame = encode_vehicle_bound(msg, &mut self.buf).expect("a request always fits");
        // A UART delivers bytes as they come: any chunking works, here 16 bytes at a time.
        for chunk in frame.chunks(16) {
            self.link
                .on_bytes(chunk, &mut self.uart_tx)
                .expect("the Vec sink cannot fail");
        }
        self.receive()
    }

    /// The host decodes whatever the vehicle has written so far.
    fn receive(&mut self) -> Vec<HostBound> {
        let replies = self
            .host_rx
            .feed(&self.uart_tx.0)
            .collect::<Result<Vec<_>, _>>();
        self.uart_tx.0.clear();
        replies.expect("replies decode")
    }
}

fn part2_bytes() {
    println!("part 2: FirmwareLink::on_bytes and tick with bytes, as on a board");
    let mut w = Wire {
        link: FirmwareLink::new(autopilot()),
        uart_tx: VecSink(Vec::new()),
        host_rx: HostDecoder::new(),
        buf: [0; MAX_VEHICLE_BOUND_FRAME],
    };
    let hb = w.send(&VehicleBound::Heartbeat(HEARTBEAT));
    println!("  heartbeat: {hb:?}");
    let mut host = signer(hb.last().expect("a heartbeat reply"));
    expect_ack(&w.send(&host.sign(mission_upload())), "mission upload");
    expect_ack(&w.send(&host.sign(mission_page())), "mission page");
    expect_ack(&w.send(&host.sign(command(3, Command::Arm))), "arm");
    expect_ack(&w.send(&host.sign(command(4, Command::Start))), "start");

    let mut vehicle = start();
    let mut board_ms = 0;
    for k in 1..=20 {
        // The board's timer: FirmwareLink::tick with its monotonic clock in ms. Frames keep
        // coming every 100 ms, so the watchdog stays quiet.
        board_ms += 100;
        assert!(!w.link.tick(board_ms, &mut w.uart_tx).expect("sink"));
        let replies = w.send(&VehicleBound::Sensor(vehicle.frame(k)));
        let [HostBound::Actuator(cmd), HostBound::Telemetry(tel)] = replies.as_slice() else {
            panic!("a sensor frame gets actuator + telemetry, got {replies:?}");
        };
        check_limits(cmd, &w.link.autopilot);
        assert_eq!(cmd.mode, Mode::Tracking, "frame {k}: {cmd:?}");
        if k % 10 == 0 {
            show(cmd, tel);
        }
        vehicle.advance(tel);
    }
    println!("  link counters: {:?}", w.link.counters());

    // Frames stop. Past `stale_timeout_ms` (500 ms) of board time the watchdog fires and the
    // tick itself writes the failsafe command (propeller stopped, rudders neutral).
    board_ms += 600;
    assert!(w.link.tick(board_ms, &mut w.uart_tx).expect("sink"));
    let replies = w.receive();
    println!("  no frame for 600 ms, tick sent: {replies:?}");
    assert!(matches!(
        replies.as_slice(),
        [HostBound::Actuator(ActuatorCommand {
            mode: Mode::Failsafe,
            rpm: 0.0,
            ..
        })]
    ));

    expect_ack(
        &w.send(&host.sign(command(5, Command::Shutdown))),
        "shutdown",
    );
    // A board leaves its loop here (mps2-an386 exits the emulator).
    assert!(w.link.autopilot.shutdown_requested());
}

fn main() {
    part1_requests();
    part2_bytes();
    println!("ok");
}
