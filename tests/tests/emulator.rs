//! The firmware image on QEMU's emulated Cortex-M4F board (mps2-an386), lock-stepped over a
//! pty (`host_sim::link::pty`), against the same firmware in-process.
//!
//! Needs `qemu-system-arm` on PATH and the board image built (`cargo board`), so the tests are
//! `#[ignore]`d in the plain `cargo test --workspace`; CI runs them with
//! `cargo test -p integration-tests --test emulator -- --ignored`, where a missing QEMU or a
//! missing or stale image is a failure with a message saying what to do, never a skip.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use host_sim::link::pty::PtyLink;
use host_sim::runner::{run, run_in_process, RunOptions};
use host_sim::scenario::Scenario;
use integration_tests::images::{assert_fresh, repo_root};
use serde_json::Value;

/// Relative tolerance on every summary metric (docs/hil.md, Emulated board).
const REL_TOL: f64 = 0.01;
/// Absolute floor for metrics that are zero in one of the runs (a share of 0 %, a 0 m
/// overshoot), in the metric's own unit: 1 % of zero is zero.
const ABS_FLOOR: f64 = 1e-6;

/// The board image, checked to exist and to be newer than the sources it is built from; and
/// `qemu-system-arm`, checked to run.
fn board_image() -> PathBuf {
    let root = repo_root();
    let elf = std::env::var_os("MPS2_AN386_ELF").map_or_else(
        || root.join("firmware/boards/mps2-an386/target/thumbv7em-none-eabihf/release/mps2-an386"),
        PathBuf::from,
    );
    match Command::new("qemu-system-arm").arg("--version").output() {
        Ok(o) if o.status.success() => {}
        Ok(o) => panic!("qemu-system-arm --version failed: {}", o.status),
        Err(e) => panic!(
            "qemu-system-arm is not on PATH ({e}): install it with \
             `apt-get install -y qemu-system-arm`"
        ),
    }
    let sources = [
        "firmware/src",
        "firmware/boards/mps2-an386/src",
        "protocol/src",
        "vehicles",
    ];
    assert_fresh(&elf, &sources, "cargo board");
    elf
}

/// Every number in `a` within [`REL_TOL`] of the one at the same place in `b`.
fn compare(path: &str, a: &Value, b: &Value, worst: &mut (f64, String)) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: different fields");
            for (k, v) in x {
                let w = y.get(k).unwrap_or_else(|| panic!("{path}.{k} missing"));
                compare(&format!("{path}.{k}"), v, w, worst);
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: different lengths");
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                compare(&format!("{path}[{i}]"), v, w, worst);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let d = (x - y).abs();
            let scale = x.abs().max(y.abs());
            assert!(
                d <= REL_TOL * scale || d <= ABS_FLOOR,
                "{path}: in-process {x} vs emulated {y} differ by more than 1 %"
            );
            let rel = if scale > 0.0 { d / scale } else { 0.0 };
            if rel > worst.0 {
                *worst = (rel, path.to_string());
            }
        }
        _ => assert_eq!(a, b, "{path}: in-process vs emulated"),
    }
}

#[test]
#[ignore = "needs qemu-system-arm and `cargo board`; CI: cargo test -p integration-tests --test emulator -- --ignored"]
fn emulated_case_study_matches_in_process() {
    let elf = board_image();
    let s = Scenario::case_study().unwrap();
    let reference = run_in_process(&s, &RunOptions::default(), &mut |_| {}).unwrap();

    let link = PtyLink::spawn(&elf).unwrap();
    let started = Instant::now();
    let emulated = run(&s, link, &RunOptions::default(), &mut |_| {}).unwrap();
    let wall_s = started.elapsed().as_secs_f64();

    assert_eq!(emulated.samples.len(), reference.samples.len());
    let sim_s = emulated.samples.last().unwrap().t_s;
    let mut worst = (0.0, String::from("(all identical)"));
    compare(
        "summary",
        &serde_json::to_value(&reference.summary).unwrap(),
        &serde_json::to_value(&emulated.summary).unwrap(),
        &mut worst,
    );
    let first_diff = reference
        .samples
        .iter()
        .zip(&emulated.samples)
        .position(|(a, b)| {
            a.rpm != b.rpm || a.delta_d_rad != b.delta_d_rad || a.delta_s_rad != b.delta_s_rad
        });
    let telemetry_missing = emulated
        .samples
        .iter()
        .filter(|x| x.sigma1.is_nan())
        .count();
    println!(
        "emulated case study: {sim_s:.1} s simulated in {wall_s:.2} s wall, lock-step speed \
         {:.1}x real time; largest relative summary difference {:.2e} at {}; first differing \
         command at step {first_diff:?}; telemetry missed in {telemetry_missing} of {} steps",
        sim_s / wall_s,
        worst.0,
        worst.1,
        emulated.samples.len()
    );
}

#[test]
#[ignore = "needs qemu-system-arm and `cargo board`; CI: cargo test -p integration-tests --test emulator -- --ignored"]
fn killed_qemu_is_a_clear_error_within_the_timeout() {
    let elf = board_image();
    let s = Scenario::case_study().unwrap();
    let link = PtyLink::spawn(&elf).unwrap();
    let pid = link.qemu_pid();
    let opts = RunOptions {
        timeout: Duration::from_secs(2),
        ..RunOptions::default()
    };
    // Kill QEMU once the run is a tenth through: mid-run, after the handshake.
    let mut killed_at = None;
    let result = run(&s, link, &opts, &mut |f| {
        if f >= 0.1 && killed_at.is_none() {
            let st = Command::new("kill")
                .args(["-KILL", &pid.to_string()])
                .status()
                .unwrap();
            assert!(st.success(), "kill -KILL {pid} failed");
            killed_at = Some(Instant::now());
        }
    });
    let killed_at = killed_at.expect("the run got a tenth through before failing");
    let noticed = killed_at.elapsed();
    let e = format!(
        "{:#}",
        result.expect_err("a run whose QEMU was killed must fail")
    );
    println!("noticed after {noticed:?}: {e}");
    assert!(
        noticed <= opts.timeout + Duration::from_millis(500),
        "QEMU's death noticed only after {noticed:?}"
    );
    assert!(e.contains("link closed") && e.contains("QEMU"), "{e}");
    assert!(
        e.contains("signal: 9"),
        "the error names how QEMU ended: {e}"
    );
}

#[test]
#[ignore = "needs qemu-system-arm and `cargo board`; CI: cargo test -p integration-tests --test emulator -- --ignored"]
fn stalled_link_puts_the_board_into_failsafe_in_board_time() {
    use host_sim::link::session::Session;
    use host_sim::link::Link;
    use protocol::{Command as Cmd, HostBound, HostDecoder, Mode, ParamUpload, Request};

    let elf = board_image();
    let s = Scenario::case_study().unwrap();
    let mut session = Session::new(PtyLink::spawn(&elf).unwrap(), Duration::from_secs(2), false);
    session.heartbeat(protocol::HEARTBEAT).unwrap();
    session
        .require(|seq| {
            Request::Params(ParamUpload {
                seq,
                tuning: firmware::DEFAULT_TUNING,
            })
        })
        .unwrap();
    session
        .require(|seq| Request::Mission(s.mission_stream().upload(seq).expect("two way-points")))
        .unwrap();
    session.command(Cmd::Arm).unwrap().unwrap();
    session.command(Cmd::Start).unwrap().unwrap();
    let started = Instant::now();
    // Tracking, and then no sensor frame: the board's own timer must fire the watchdog
    // (AutopilotConfig::default().stale_timeout_ms = 500 ms of board time).
    let stale = Duration::from_millis(u64::from(
        firmware::AutopilotConfig::default().stale_timeout_ms,
    ));
    let mut decoder = HostDecoder::new();
    let mut bytes = Vec::new();
    let failsafe = loop {
        assert!(
            started.elapsed() < stale + Duration::from_secs(2),
            "no failsafe command within {:?} of a stalled link",
            stale + Duration::from_secs(2)
        );
        bytes.clear();
        session
            .link_mut()
            .recv(&mut bytes, Duration::from_millis(100))
            .unwrap();
        let cmd = decoder.feed(&bytes).flatten().find_map(|m| match m {
            HostBound::Actuator(c) => Some(c),
            _ => None,
        });
        if let Some(c) = cmd {
            break (c, started.elapsed());
        }
    };
    let (cmd, after) = failsafe;
    println!("failsafe after {after:?} of stalled link: {cmd:?}");
    assert_eq!(cmd.mode, Mode::Failsafe);
    assert_eq!(
        (cmd.rpm, cmd.dive_rudder_rad, cmd.steering_rudder_rad),
        (0.0, 0.0, 0.0)
    );
    assert!(after >= stale, "watchdog fired after only {after:?}");
    session.command(Cmd::Shutdown).unwrap().unwrap();
}

/// QEMU started by hand on the board image with UART0 on a pty, as an operator would before
/// `host-sim run --link serial:/dev/pts/N`: the child and the pty path, after the board's
/// ready line.
fn qemu_on_a_pty(elf: &Path) -> (std::process::Child, PathBuf) {
    use std::io::BufRead;
    use std::process::Stdio;
    let mut child = Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386", "-display", "none", "-monitor", "none"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-serial", "pty", "-kernel"])
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("qemu-system-arm starts");
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    for stream in [
        Box::new(child.stdout.take().unwrap()) as Box<dyn std::io::Read + Send>,
        Box::new(child.stderr.take().unwrap()),
    ] {
        let tx = tx.clone();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stream)
                .lines()
                .map_while(Result::ok)
            {
                let _ = tx.send(line);
            }
        });
    }
    let (mut pty, mut ready) = (None, false);
    while pty.is_none() || !ready {
        let line = rx
            .recv_timeout(Duration::from_secs(10))
            .expect("QEMU reports its pty and the board its ready line within 10 s");
        if let Some(rest) = line.split("char device redirected to ").nth(1) {
            pty = rest.split_whitespace().next().map(PathBuf::from);
        }
        ready |= line.contains(host_sim::link::pty::READY_LINE);
    }
    (child, pty.unwrap())
}

#[test]
#[ignore = "needs qemu-system-arm and `cargo board`; CI: cargo test -p integration-tests --test emulator -- --ignored"]
fn serial_link_drives_the_board_image_like_the_pty_link() {
    use host_sim::link::serial::{SerialLink, SerialOptions};
    let elf = board_image();
    let s = Scenario::case_study().unwrap();
    let reference = run_in_process(&s, &RunOptions::default(), &mut |_| {}).unwrap();
    let (mut qemu, pty) = qemu_on_a_pty(&elf);
    let (link, _) =
        SerialLink::open_for_rate(&pty, &SerialOptions::default(), s.control_rate_hz).unwrap();
    let serial = run(&s, link, &RunOptions::default(), &mut |_| {});
    // The board exits through semihosting after the Shutdown ack; kill it if the run failed.
    if serial.is_err() {
        let _ = qemu.kill();
    }
    let status = qemu.wait().unwrap();
    let serial = serial.unwrap();
    assert!(status.success(), "board exit after Shutdown: {status}");
    assert_eq!(serial.samples.len(), reference.samples.len());
    let mut worst = (0.0, String::from("(all identical)"));
    compare(
        "summary",
        &serde_json::to_value(&reference.summary).unwrap(),
        &serde_json::to_value(&serial.summary).unwrap(),
        &mut worst,
    );
    println!(
        "case study over the serial link on {}: largest relative summary difference {:.2e} at {}",
        pty.display(),
        worst.0,
        worst.1
    );
}
