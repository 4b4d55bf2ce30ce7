//! Every refusal of a scenario value, with its exact message: file, field with index, value
//! and allowed range. The loader refuses before anything is simulated; a request the vehicle
//! refuses at run time is explained by the firmware validator run on the same request.

use host_sim::runner::{run_in_process, RunOptions};
use host_sim::scenario::{scenarios_dir, Scenario};
use std::path::Path;

/// A valid scenario: four way-points (north 1000 m, east 200 m, south 1000 m), two speed
/// steps, the default tuning written out.
const BASE: &str = r#"
name = "refusals"
vehicle = "../../vehicles/hugin-1000.toml"
duration_s = 150.0

[initial]
position_ned_m = [0.0, 50.0, 130.0]

[mission]
lookahead_horizontal_m = 20.0
lookahead_vertical_m = 20.0
acceptance_radius_m = 10.0
waypoints = [
    { position_ned_m = [0.0, 0.0, 100.0], speed_mps = 1.25 },
    { position_ned_m = [1000.0, 0.0, 100.0], speed_mps = 1.25 },
    { position_ned_m = [1000.0, 200.0, 100.0], speed_mps = 1.5 },
    { position_ned_m = [0.0, 200.0, 100.0], speed_mps = 1.5 },
]

[[speed_profile]]
t_s = 0.0
speed_mps = 1.25

[[speed_profile]]
t_s = 70.0
speed_mps = 1.75

[tuning]
surge_pitch_poles = [-0.3, -0.35, -0.6, -0.7]
yaw_poles = [-0.4, -0.6]
k_sigma_pitch = 0.5
k_sigma_yaw = 0.3
reference_bandwidth_radps = 0.3
speed_bandwidth_radps = 0.5
pitch_reference_limit_rad = 0.7
integral_los_gain = 0.0
"#;

const FILE: &str = "missions/x.toml";

fn parse(text: &str) -> Result<Scenario, host_sim::scenario::ScenarioError> {
    Scenario::parse(text, Path::new(FILE), scenarios_dir())
}

/// The base scenario with `from` replaced by `to` (which must occur exactly once).
fn edited(from: &str, to: &str) -> String {
    assert_eq!(BASE.matches(from).count(), 1, "{from}");
    BASE.replace(from, to)
}

/// The refusal of the base scenario with one edit.
fn refusal(from: &str, to: &str) -> String {
    match parse(&edited(from, to)) {
        Ok(_) => panic!("accepted: {from} -> {to}"),
        Err(e) => e.to_string(),
    }
}

fn expect(from: &str, to: &str, message: &str) {
    assert_eq!(refusal(from, to), format!("scenario {FILE}: {message}"));
}

fn waypoints(n: usize) -> String {
    let list: Vec<String> = (0..n)
        .map(|i| {
            format!(
                "{{ position_ned_m = [{}.0, 0.0, 100.0], speed_mps = 1.5 }}",
                100 * i
            )
        })
        .collect();
    format!(
        "waypoints = [\n{}\n]\n\n[[speed_profile]]",
        list.join(",\n")
    )
}

const WAYPOINTS: &str = r#"waypoints = [
    { position_ned_m = [0.0, 0.0, 100.0], speed_mps = 1.25 },
    { position_ned_m = [1000.0, 0.0, 100.0], speed_mps = 1.25 },
    { position_ned_m = [1000.0, 200.0, 100.0], speed_mps = 1.5 },
    { position_ned_m = [0.0, 200.0, 100.0], speed_mps = 1.5 },
]

[[speed_profile]]"#;

#[test]
fn base_scenario_is_valid() {
    let s = parse(BASE).unwrap();
    assert_eq!(s.mission.waypoints.len(), 4);
}

#[test]
fn long_missions_are_kept_whole_and_checked_to_their_last_way_point() {
    // Any length: the mission is streamed to the vehicle in pages, never truncated.
    for n in [40, 1000] {
        let s = parse(&edited(WAYPOINTS, &waypoints(n))).unwrap();
        assert_eq!(s.mission.waypoints.len(), n);
        assert_eq!(s.mission_stream().total(), n);
    }
    // A bad way-point in a page after the first upload is named by its index in the mission
    // (the firmware's page check, run before the run).
    let bad = waypoints(40).replacen(
        "[3500.0, 0.0, 100.0], speed_mps = 1.5",
        "[3500.0, 0.0, 100.0], speed_mps = 5.0",
        1,
    );
    expect(
        WAYPOINTS,
        &bad,
        "mission.waypoints[35].speed_mps = 5 is out of range (0, 3]",
    );
    let repeat = waypoints(40).replacen("[2000.0, 0.0", "[1900.0, 0.0", 1);
    expect(
        WAYPOINTS,
        &repeat,
        "mission.waypoints[20].position_ned_m = [1900, 0, 100] repeats the way-point before it \
         (a leg must be longer than 0.001 m)",
    );
}

#[test]
fn too_few_way_points() {
    expect(
        WAYPOINTS,
        &waypoints(1),
        "mission.waypoints has 1 way-point; at least 2 are needed",
    );
}

#[test]
fn non_finite_coordinate() {
    expect(
        "[1000.0, 200.0, 100.0]",
        "[1000.0, nan, 100.0]",
        "mission.waypoints[2].position_ned_m[1] = NaN is not finite",
    );
    expect(
        "[0.0, 200.0, 100.0]",
        "[0.0, 200.0, inf]",
        "mission.waypoints[3].position_ned_m[2] = inf is not finite",
    );
}

#[test]
fn zero_length_leg() {
    expect(
        "[1000.0, 200.0, 100.0]",
        "[1000.0, 0.0, 100.0]",
        "mission.waypoints[2].position_ned_m = [1000, 0, 100] repeats the way-point before it \
         (a leg must be longer than 0.001 m)",
    );
}

#[test]
fn way_point_speeds() {
    let last = "[0.0, 200.0, 100.0], speed_mps = 1.5";
    expect(
        last,
        "[0.0, 200.0, 100.0], speed_mps = 0.0",
        "mission.waypoints[3].speed_mps = 0 is out of range (0, 3]",
    );
    expect(
        last,
        "[0.0, 200.0, 100.0], speed_mps = -1.0",
        "mission.waypoints[3].speed_mps = -1 is out of range (0, 3]",
    );
    expect(
        last,
        "[0.0, 200.0, 100.0], speed_mps = 3.5",
        "mission.waypoints[3].speed_mps = 3.5 is out of range (0, 3]",
    );
    // The top speed itself is allowed.
    parse(&edited(last, "[0.0, 200.0, 100.0], speed_mps = 3.0")).unwrap();
}

#[test]
fn look_ahead_and_acceptance_radius() {
    expect(
        "lookahead_horizontal_m = 20.0",
        "lookahead_horizontal_m = 0.0",
        "mission.lookahead_horizontal_m = 0 is out of range (0, inf)",
    );
    expect(
        "lookahead_vertical_m = 20.0",
        "lookahead_vertical_m = nan",
        "mission.lookahead_vertical_m = NaN is not finite",
    );
    expect(
        "acceptance_radius_m = 10.0",
        "acceptance_radius_m = -5.0",
        "mission.acceptance_radius_m = -5 is out of range (0, inf)",
    );
}

#[test]
fn tuning_fields() {
    // At 10 Hz a pole, sliding gain or bandwidth must stay below 0.5 / 0.1 s = 5 rad/s.
    expect(
        "surge_pitch_poles = [-0.3, -0.35, -0.6, -0.7]",
        "surge_pitch_poles = [-0.3, -0.35, 0.1, -0.7]",
        "tuning.surge_pitch_poles[2] = 0.1 is out of range (-5, 0)",
    );
    expect(
        "yaw_poles = [-0.4, -0.6]",
        "yaw_poles = [-0.4, -7.0]",
        "tuning.yaw_poles[1] = -7 is out of range (-5, 0)",
    );
    expect(
        "k_sigma_pitch = 0.5",
        "k_sigma_pitch = 0.0",
        "tuning.k_sigma_pitch = 0 is out of range (0, 5)",
    );
    expect(
        "k_sigma_yaw = 0.3",
        "k_sigma_yaw = 5.0",
        "tuning.k_sigma_yaw = 5 is out of range (0, 5)",
    );
    expect(
        "reference_bandwidth_radps = 0.3",
        "reference_bandwidth_radps = -0.3",
        "tuning.reference_bandwidth_radps = -0.3 is out of range (0, 5)",
    );
    expect(
        "speed_bandwidth_radps = 0.5",
        "speed_bandwidth_radps = 6.0",
        "tuning.speed_bandwidth_radps = 6 is out of range (0, 5)",
    );
    expect(
        "pitch_reference_limit_rad = 0.7",
        "pitch_reference_limit_rad = 1.5",
        "tuning.pitch_reference_limit_rad = 1.5 is out of range (0, 1.2]",
    );
    expect(
        "integral_los_gain = 0.0",
        "integral_los_gain = 1.5",
        "tuning.integral_los_gain = 1.5 is out of range [0, 1]",
    );
    expect(
        "k_sigma_yaw = 0.3",
        "k_sigma_yaw = nan",
        "tuning.k_sigma_yaw = NaN is out of range (0, 5)",
    );
}

#[test]
fn tuning_range_follows_the_control_rate() {
    // At 20 Hz the rate limit is 0.5 / 0.05 s = 10 rad/s: k_sigma_yaw = 5 passes, 12 does not.
    let fast = edited(
        "duration_s = 150.0",
        "duration_s = 150.0\ncontrol_rate_hz = 20.0",
    );
    parse(&fast.replace("k_sigma_yaw = 0.3", "k_sigma_yaw = 5.0")).unwrap();
    let e = parse(&fast.replace("k_sigma_yaw = 0.3", "k_sigma_yaw = 12.0")).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("scenario {FILE}: tuning.k_sigma_yaw = 12 is out of range (0, 10)")
    );
}

#[test]
fn repeated_poles_fail_synthesis_before_the_run() {
    let msg = refusal("yaw_poles = [-0.4, -0.6]", "yaw_poles = [-0.4, -0.4]");
    let vehicle = scenarios_dir().join("../../vehicles/hugin-1000.toml");
    assert_eq!(
        msg,
        format!(
            "scenario {FILE}: tuning.yaw_poles = [-0.4, -0.4]: gain synthesis failed for vehicle \
             file {}: poles of `yaw_poles` must be distinct",
            vehicle.display()
        )
    );
}

#[test]
fn speed_profile() {
    expect(
        "t_s = 0.0",
        "t_s = -1.0",
        "speed_profile[0].t_s = -1 is out of range [0, 150)",
    );
    expect(
        "t_s = 70.0",
        "t_s = 0.0",
        "speed_profile[1].t_s = 0 is out of range (0, 150): times must increase",
    );
    expect(
        "t_s = 70.0",
        "t_s = 150.0",
        "speed_profile[1].t_s = 150 is out of range (0, 150): times must increase",
    );
    // 0 is not "clear the override" in a scenario: it is refused.
    expect(
        "speed_mps = 1.75",
        "speed_mps = 0.0",
        "speed_profile[1].speed_mps = 0 is out of range (0, 3]",
    );
    expect(
        "speed_mps = 1.75",
        "speed_mps = 3.5",
        "speed_profile[1].speed_mps = 3.5 is out of range (0, 3]",
    );
}

#[test]
fn initial_state() {
    expect(
        "position_ned_m = [0.0, 50.0, 130.0]",
        "position_ned_m = [0.0, nan, 130.0]",
        "initial.position_ned_m[1] = NaN is not finite",
    );
    expect(
        "position_ned_m = [0.0, 50.0, 130.0]",
        "position_ned_m = [0.0, 50.0, 130.0]\nattitude_rad = [0.0, 1.6, 0.0]",
        "initial.attitude_rad[1] = 1.6 is out of range (-pi/2, pi/2) (Euler kinematics are \
         singular at +-90 deg)",
    );
}

#[test]
fn host_only_sections() {
    let tail = "integral_los_gain = 0.0\n";
    expect(
        tail,
        "integral_los_gain = 0.0\n[integrator]\nsubsteps = 0\n",
        "integrator.substeps = 0 is out of range [1, 1000]",
    );
    expect(
        tail,
        "integral_los_gain = 0.0\n[current]\nvelocity_ned_mps = [0.0, 11.0, 0.0]\n",
        "current.velocity_ned_mps[1] = 11 is out of range (finite, |v| <= 10 m/s)",
    );
    expect(
        tail,
        "integral_los_gain = 0.0\n[sensors]\nposition = { noise_std = [0.5, -0.1, 0.1] }\n",
        "sensors.position.noise_std[1] = -0.1 is out of range (finite, >= 0)",
    );
    expect(
        tail,
        "integral_los_gain = 0.0\n[faults]\noutages_s = [[1.0, 2.0], [5.0, 3.0]]\n",
        "faults.outages_s[1] = [5, 3] is out of range (0 <= t0 < t1, finite)",
    );
    expect(
        tail,
        "integral_los_gain = 0.0\n[faults]\ndown = { drop_rate = 1.5 }\n",
        "faults.down.drop_rate = 1.5 is out of range [0, 1]",
    );
    expect(
        tail,
        "integral_los_gain = 0.0\n[mismatch]\nfin = 0.0\n",
        "mismatch.fin = 0 is out of range (0, inf)",
    );
    expect(
        "duration_s = 150.0",
        "duration_s = 0.0",
        "duration_s = 0 is out of range (0, 1e6]",
    );
}

const SURVEY: &str = r#"
[mission.survey]
origin_ne_m = [0.0, 0.0]
heading_deg = 90.0
line_length_m = 500.0
line_spacing_m = 40.0
lines = 3
depth_m = 60.0
speed_mps = 1.5
first_turn = "left"
"#;

fn survey_scenario() -> String {
    edited(WAYPOINTS, "[[speed_profile]]") + SURVEY
}

#[test]
fn survey_expands_in_a_scenario() {
    // East-going lines, stepping north (left of east): hand-computed.
    let s = parse(&survey_scenario()).unwrap();
    let got: Vec<[f64; 3]> = s
        .mission
        .waypoints
        .iter()
        .map(|w| w.position_ned_m)
        .collect();
    let want = [
        [0.0, 0.0, 60.0],
        [0.0, 500.0, 60.0],
        [40.0, 500.0, 60.0],
        [40.0, 0.0, 60.0],
        [80.0, 0.0, 60.0],
        [80.0, 500.0, 60.0],
    ];
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert!((0..3).all(|k| (g[k] - w[k]).abs() < 1e-9), "{got:?}");
    }
}

#[test]
fn survey_parameters() {
    let msg = |from: &str, to: &str| match parse(&survey_scenario().replace(from, to)) {
        Ok(_) => panic!("accepted {to}"),
        Err(e) => e.to_string(),
    };
    assert_eq!(
        msg("lines = 3", "lines = 10001"),
        format!("scenario {FILE}: mission.survey.lines = 10001 is out of range [1, 10000]")
    );
    assert_eq!(
        msg("line_spacing_m = 40.0", "line_spacing_m = 0.0"),
        format!("scenario {FILE}: mission.survey.line_spacing_m = 0 is out of range (0, inf)")
    );
    assert_eq!(
        msg("heading_deg = 90.0", "heading_deg = -90.0"),
        format!("scenario {FILE}: mission.survey.heading_deg = -90 is out of range [0, 360)")
    );
    assert_eq!(
        msg("speed_mps = 1.5\nfirst", "speed_mps = 4.0\nfirst"),
        format!("scenario {FILE}: mission.survey.speed_mps = 4 is out of range (0, 3]")
    );
    // Both a way-point list and a survey, or neither.
    let both = BASE.to_string() + SURVEY;
    assert_eq!(
        parse(&both).unwrap_err().to_string(),
        format!("scenario {FILE}: mission has both `waypoints` and [mission.survey]; give one")
    );
    let neither = edited(WAYPOINTS, "[[speed_profile]]");
    assert_eq!(
        parse(&neither).unwrap_err().to_string(),
        format!("scenario {FILE}: mission has neither `waypoints` nor [mission.survey]; give one")
    );
}

#[test]
fn shipped_lawnmower_expands_to_six_lines() {
    let s = Scenario::load(scenarios_dir().join("survey-lawnmower.toml")).unwrap();
    let w = &s.mission.waypoints;
    assert_eq!(w.len(), 12);
    for (i, line) in w.chunks(2).enumerate() {
        // Line i is 50 i m east; even lines run north 0 -> 1000 m, odd lines back.
        let east = 50.0 * i as f64;
        let (a, b) = if i % 2 == 0 {
            (0.0, 1000.0)
        } else {
            (1000.0, 0.0)
        };
        assert_eq!(line[0].position_ned_m, [a, east, 50.0], "line {i}");
        assert_eq!(line[1].position_ned_m, [b, east, 50.0], "line {i}");
        assert!(line.iter().all(|p| p.speed_mps == 1.5));
    }
    // The start is near the first line: within 50 m of its first way-point.
    let [n, e, d] = s.initial.position_ned_m;
    assert!((n * n + e * e + (d - 50.0).powi(2)).sqrt() < 50.0);
}

// ---------------------------------------------------------------- refusals at run time

fn refused_at_run_time(s: &Scenario) -> String {
    match run_in_process(s, &RunOptions::default(), &mut |_| {}) {
        Ok(_) => panic!("the vehicle accepted it"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn vehicle_refusal_names_the_field() {
    // Scenario fields are public: a program can change a loaded scenario behind the
    // loader's back. The vehicle refuses; the host says which field and why.
    let mut s = parse(BASE).unwrap();
    s.mission.waypoints[2].speed_mps = 3.5;
    assert_eq!(
        refused_at_run_time(&s),
        "vehicle refused the mission upload (request 2, BadSpeed): \
         mission.waypoints[2].speed_mps = 3.5 is out of range (0, 3]"
    );
    let mut s = parse(BASE).unwrap();
    if let Some(t) = s.tuning.as_mut() {
        t.k_sigma_pitch = 0.0;
    }
    assert_eq!(
        refused_at_run_time(&s),
        "vehicle refused the tuning upload (request 1, BadGain): \
         tuning.k_sigma_pitch = 0 is out of range (0, 5)"
    );
    let mut s = parse(BASE).unwrap();
    s.speed_profile[1].speed_mps = 5.0;
    s.speed_profile[1].t_s = 1.0;
    assert_eq!(
        refused_at_run_time(&s),
        "vehicle refused the speed command at 1 s (BadSpeed): \
         speed_profile[1].speed_mps = 5 is out of range (0, 3]"
    );
}

#[test]
fn a_page_the_vehicle_refuses_names_the_way_point() {
    // Changed behind the loader's back: way-point 35 travels in the third page, sent while
    // the vehicle is on its way; the vehicle refuses it and the host says which field.
    let mut s = parse(BASE).unwrap();
    let w = s.mission.waypoints[1];
    s.mission.waypoints = (0..40)
        .map(|i| host_sim::scenario::WaypointConfig {
            position_ned_m: [20.0 * f64::from(i), 0.0, 100.0],
            ..w
        })
        .collect();
    s.mission.waypoints[35].speed_mps = 3.5;
    assert_eq!(
        refused_at_run_time(&s),
        "vehicle refused the mission page (way-points 32..40) (BadSpeed): \
         mission.waypoints[35].speed_mps = 3.5 is out of range (0, 3]"
    );
}

#[test]
fn out_dir_under_a_file_is_refused() {
    let dir = std::env::temp_dir().join(format!("host-sim-outdir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = file.join("out");
    let e = host_sim::report::prepare_out_dir(&out).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "--out {}: cannot create the directory: Not a directory (os error 20)",
            out.display()
        )
    );
    // A good directory is created, probed and left empty.
    let good = dir.join("good/nested");
    host_sim::report::prepare_out_dir(&good).unwrap();
    assert_eq!(std::fs::read_dir(&good).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}
