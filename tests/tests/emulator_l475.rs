//! The vendor-HAL STM32L475 image (`cargo board-l475`: stm32l4xx-hal, USART1, TIM2 PWM) on
//! QEMU's B-L475E-IOT01A machine (QEMU 9.1 or later), lock-stepped over a pty
//! (`host_sim::link::pty` with `Machine::BL475eIot01a`), against the same firmware
//! in-process.
//!
//! Needs `qemu-system-arm` with the `b-l475e-iot01a` machine and the image built, so the
//! tests are `#[ignore]`d in the plain `cargo test --workspace`; CI runs them with
//! `cargo test -p integration-tests --test emulator_l475 -- --ignored`, where a missing QEMU
//! machine or a missing or stale image is a failure with a message saying what to do.
//!
//! Every request is signed: `cargo board-l475` embeds the public development key, which
//! host-sim signs with when the board announces it, for the session the board drew at boot
//! (on this machine, which models no RNG, the emulated board's fallback: protocol SPEC.md
//! section 9.3).

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use host_sim::link::machine::Machine;
use host_sim::link::pty::{PtyLink, PtyOptions};
use host_sim::link::session::Session;
use host_sim::runner::{run, run_in_process, RunOptions};
use host_sim::scenario::Scenario;
use integration_tests::images::{assert_fresh, repo_root};
use protocol::auth::{LinkKey, Signer, DEV_KEY_ID, MIN_SESSION};
use protocol::{NackReason, ParamUpload, Request};

/// The L475 image, checked to exist and to be newer than its sources; and QEMU, checked to
/// have the machine.
fn l475_image() -> PathBuf {
    let root = repo_root();
    let machine = Machine::BL475eIot01a;
    let elf = root.join(machine.default_firmware());
    let help = Command::new("qemu-system-arm")
        .args(["-machine", "help"])
        .output()
        .unwrap_or_else(|e| {
            panic!("qemu-system-arm is not on PATH ({e}): .ci/run installs QEMU 10 from backports")
        });
    assert!(
        String::from_utf8_lossy(&help.stdout)
            .lines()
            .any(|l| l.starts_with("b-l475e-iot01a ")),
        "qemu-system-arm has no b-l475e-iot01a machine (QEMU 9.1 or later needed; \
         `qemu-system-arm --version`)"
    );
    let sources = [
        "firmware/src",
        "firmware/boards/stm32/src",
        "protocol/src",
        "vehicles",
    ];
    assert_fresh(&elf, &sources, machine.build_command());
    elf
}

#[test]
#[ignore = "needs qemu-system-arm >= 9.1 and `cargo board-l475`; CI: cargo test -p integration-tests --test emulator_l475 -- --ignored"]
fn l475_case_study_commands_are_bit_identical_to_in_process() {
    let elf = l475_image();
    let s = Scenario::case_study().unwrap();
    let reference = run_in_process(&s, &RunOptions::default(), &mut |_| {}).unwrap();

    let opts = PtyOptions {
        machine: Machine::BL475eIot01a,
        ..PtyOptions::default()
    };
    let link = PtyLink::spawn_with(&elf, &opts).unwrap();
    let ready = link.ready_after();
    let started = Instant::now();
    let emulated = run(&s, link, &RunOptions::default(), &mut |_| {}).unwrap();
    let wall_s = started.elapsed().as_secs_f64();

    assert_eq!(emulated.samples.len(), reference.samples.len());
    for (i, (a, b)) in reference.samples.iter().zip(&emulated.samples).enumerate() {
        assert_eq!(
            (
                a.rpm.to_bits(),
                a.delta_d_rad.to_bits(),
                a.delta_s_rad.to_bits(),
                a.mode
            ),
            (
                b.rpm.to_bits(),
                b.delta_d_rad.to_bits(),
                b.delta_s_rad.to_bits(),
                b.mode
            ),
            "step {i} (t = {} s): in-process vs L475 command",
            a.t_s
        );
    }
    assert_eq!(
        serde_json::to_value(&reference.summary).unwrap(),
        serde_json::to_value(&emulated.summary).unwrap(),
        "summary: in-process vs L475"
    );
    let sim_s = emulated.samples.last().unwrap().t_s;
    println!(
        "L475 case study: {} commands bit-identical; first heartbeat answered {:.0} ms (wall) \
         after QEMU started; {sim_s:.1} s simulated in {wall_s:.1} s wall ({:.2}x real time)",
        emulated.samples.len(),
        ready.as_secs_f64() * 1e3,
        sim_s / wall_s
    );
}

#[test]
#[ignore = "needs qemu-system-arm >= 9.1 and `cargo board-l475`; CI: cargo test -p integration-tests --test emulator_l475 -- --ignored"]
fn l475_boot_to_first_heartbeat() {
    // Wall time from starting QEMU to the first answered heartbeat, over a few boots: QEMU's
    // start-up, its pty connect poll (up to 1 s), the board's clock, USART and PWM set-up and
    // the gain synthesis of `Autopilot::new`, then one heartbeat exchange.
    let elf = l475_image();
    let opts = PtyOptions {
        machine: Machine::BL475eIot01a,
        ..PtyOptions::default()
    };
    let (boots, sessions): (Vec<f64>, Vec<u32>) = (0..3)
        .map(|_| {
            let link = PtyLink::spawn_with(&elf, &opts).unwrap();
            let ms = link.ready_after().as_secs_f64() * 1e3;
            // The probe's answer is consumed; the board must now hold a clean session.
            let mut session = Session::new(link, Duration::from_secs(2), false);
            let hb = session.heartbeat(protocol::HEARTBEAT).unwrap();
            assert!(protocol::schema_compatible(&hb.schema), "{hb:?}");
            assert_eq!(hb.key_id, DEV_KEY_ID, "the emulator image's key: {hb:?}");
            assert!(hb.session >= MIN_SESSION, "{hb:?}");
            (ms, hb.session)
        })
        .unzip();
    // The fallback session (no RNG on this machine) must differ per boot.
    for (i, a) in sessions.iter().enumerate() {
        for b in &sessions[i + 1..] {
            assert_ne!(a, b, "two boots drew the same session: {sessions:#010x?}");
        }
    }
    let (min, max) = boots.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &b| {
        (lo.min(b), hi.max(b))
    });
    println!(
        "L475 boot to first heartbeat (wall, from QEMU start): {boots:.0?} ms, min {min:.0} \
         max {max:.0}; sessions {sessions:#010x?}"
    );
}

#[test]
#[ignore = "needs qemu-system-arm >= 9.1 and `cargo board-l475`; CI: cargo test -p integration-tests --test emulator_l475 -- --ignored"]
fn l475_refuses_replays_edits_and_requests_from_an_earlier_boot() {
    let elf = l475_image();
    let opts = PtyOptions {
        machine: Machine::BL475eIot01a,
        ..PtyOptions::default()
    };
    let upload = |seq| {
        Request::Params(ParamUpload {
            seq,
            tuning: firmware::DEFAULT_TUNING,
        })
    };
    let boot = || {
        let mut session = Session::new(
            PtyLink::spawn_with(&elf, &opts).unwrap(),
            Duration::from_secs(2),
            false,
        );
        let hb = session.heartbeat(protocol::HEARTBEAT).unwrap();
        (session, hb)
    };

    let (mut first, hb1) = boot();
    let mut host = Signer::new(LinkKey::development(), hb1.session);
    let recorded = host.sign_request(upload(1));
    assert_eq!(
        first.send_signed(&recorded).unwrap(),
        Ok(()),
        "signed upload"
    );
    assert_eq!(
        first.send_signed(&recorded).unwrap(),
        Err(NackReason::Replayed),
        "the same frame again"
    );
    let mut edited = host.sign_request(upload(2));
    edited.auth.tag[0] ^= 1;
    assert_eq!(first.send_signed(&edited).unwrap(), Err(NackReason::BadTag));
    let mut other = Signer::new(LinkKey::new(DEV_KEY_ID, &[7; 32]), hb1.session);
    assert_eq!(
        first.send_signed(&other.sign_request(upload(3))).unwrap(),
        Err(NackReason::BadTag),
        "another key under the same id"
    );
    drop(first); // kills QEMU: the next spawn is a fresh boot

    let (mut second, hb2) = boot();
    assert_ne!(hb1.session, hb2.session, "a reboot must draw a new session");
    assert_eq!(
        second.send_signed(&recorded).unwrap(),
        Err(NackReason::StaleSession),
        "a frame recorded before the reboot"
    );
    // The vehicle still takes a request signed for this boot.
    second.require(upload).unwrap();
    println!(
        "L475 sessions {:#010x} then {:#010x}: replay, bad tag, other key and pre-reboot frame \
         refused",
        hb1.session, hb2.session
    );
}
