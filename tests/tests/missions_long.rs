//! Missions of any length: a 1,000-way-point survey is streamed through the vehicle's
//! 32-way-point window (protocol SPEC.md section 5.3) and flies to "complete" with every leg
//! switched in order, on the same firmware RAM as a two-way-point mission.

use firmware::guidance::Mission;
use host_sim::report::mode_code;
use host_sim::scenario::{Scenario, WaypointConfig};
use integration_tests::run_captured;
use protocol::{status, Mode};

/// Way-point k of a zig-zag north at 100 m depth: 60 m legs, 8 m east on every odd one.
fn zigzag(k: usize) -> [f64; 3] {
    [60.0 * k as f64, 8.0 * (k % 2) as f64, 100.0]
}

fn long_mission(n: usize) -> Scenario {
    let mut s = Scenario::case_study().expect("case study loads");
    s.name = "long-mission".into();
    s.speed_profile.clear();
    s.initial.position_ned_m = [-30.0, 0.0, 100.0];
    s.initial.velocity_body_mps = [2.0, 0.0, 0.0];
    s.mission.waypoints = (0..n)
        .map(|k| WaypointConfig {
            position_ned_m: zigzag(k),
            speed_mps: 2.0,
            altitude_m: None,
        })
        .collect();
    // 60 km at 2 m/s, with margin.
    s.duration_s = 60.0 * n as f64 / 2.0 * 1.2;
    s
}

#[test]
fn a_thousand_way_point_mission_flies_every_leg_in_order() {
    let n = 1000;
    let out = run_captured(&long_mission(n)).expect("run");
    let last = out.samples.last().expect("samples");
    assert_eq!(last.mode, mode_code(Mode::Complete), "mission complete");
    // Legs 0, 1, ..., n - 2, each entered once, in order.
    let mut legs = vec![out.samples[0].active_leg];
    for s in &out.samples {
        if s.active_leg != *legs.last().unwrap() {
            legs.push(s.active_leg);
        }
    }
    assert_eq!(legs, (0..(n as u32 - 1)).collect::<Vec<_>>());
    // The host kept ahead of the vehicle: the mission never ran out of way-points.
    let starved = out
        .samples
        .iter()
        .filter(|s| s.status & status::MISSION_STARVED != 0)
        .count();
    assert_eq!(starved, 0);
    // And it stayed on the path: the lateral offsets of the zig-zag are 8 m.
    let worst = out
        .samples
        .iter()
        .skip(300)
        .map(|s| s.cross_track_m.abs())
        .fold(0.0, f64::max);
    println!(
        "{n} way-points: complete at {:.0} s, {} legs in order, worst |y| {worst:.2} m after 30 s",
        last.t_s,
        legs.len()
    );
    assert!(worst < 8.0, "worst |y| {worst} m");
}

#[test]
fn firmware_memory_does_not_depend_on_the_mission_length() {
    // The mission lives in a fixed window: the types that hold it have one size for any
    // mission (the vehicle-bound decoder holds one page: `protocol::size`, pinned in
    // protocol/tests/sizes.rs).
    let window = core::mem::size_of::<[protocol::Waypoint; protocol::MISSION_WINDOW_WAYPOINTS]>();
    let mission = core::mem::size_of::<Mission>();
    println!("Mission: {mission} B (window {window} B)");
    // The window plus geometry and progress; a thousand way-points would be 16,000 B.
    assert!(mission >= window && mission <= window + 128, "{mission} B");
}
