//! The seabed in a run: refusals before the run (grid, NODATA and extent under the start and
//! the legs, altitude legs without a seabed, limits), the DVL altitude in the frames, and
//! seabed contact ending the run as a failure.

use host_sim::runner::{run_in_process, RunOptions};
use host_sim::scenario::{scenarios_dir, Scenario};
use std::path::Path;

/// A depth-mode leg north at 90 m over a flat seabed at 120 m (grid -100..1100 m north).
const BASE: &str = r#"
name = "seabed"
vehicle = "../../vehicles/hugin-1000.toml"
plant_form = "realistic"
duration_s = 120.0

[initial]
position_ned_m = [0.0, 0.0, 90.0]
velocity_body_mps = [1.5, 0.0, 0.0]

[mission]
lookahead_horizontal_m = 20.0
lookahead_vertical_m = 20.0
acceptance_radius_m = 10.0
waypoints = [
    { position_ned_m = [0.0, 0.0, 90.0], speed_mps = 1.5 },
    { position_ned_m = [1000.0, 0.0, 90.0], speed_mps = 1.5 },
]

[seabed.synthetic]
base_depth_m = 120.0
north_min_m = -100.0
north_max_m = 1100.0
east_min_m = -100.0
east_max_m = 100.0
cell_size_m = 10.0
"#;

const FILE: &str = "missions/seabed.toml";

fn parse(text: &str) -> Result<Scenario, String> {
    Scenario::parse(text, Path::new(FILE), scenarios_dir()).map_err(|e| e.to_string())
}

fn edited(from: &str, to: &str) -> String {
    assert_eq!(BASE.matches(from).count(), 1, "{from}");
    BASE.replace(from, to)
}

#[test]
fn bad_seabeds_and_positions_are_refused_before_the_run() {
    let cases = [
        (
            edited(
                "position_ned_m = [0.0, 0.0, 90.0]\nvelocity",
                "position_ned_m = [0.0, 0.0, 125.0]\nvelocity",
            ),
            "scenario missions/seabed.toml: initial.position_ned_m[2] = 125 is at or below the \
             seabed (120 m deep there)",
        ),
        (
            edited("[1000.0, 0.0, 90.0]", "[1200.0, 0.0, 90.0]"),
            "scenario missions/seabed.toml: mission.waypoints[1].position_ned_m = [1200, 0, 90]: \
             seabed synthetic: position north 1200 m, east 0 m is outside the grid (north \
             -100..1100 m, east -100..100 m, between the outer cell centres)",
        ),
        (
            edited("cell_size_m = 10.0", "cell_size_m = -1.0"),
            "scenario missions/seabed.toml: seabed: synthetic: `cell_size_m` = -1, expected a number > 0",
        ),
        (
            edited(
                "[seabed.synthetic]",
                "[seabed]\ngrid = \"nowhere.asc\"\n[seabed.synthetic]",
            ),
            "scenario missions/seabed.toml: [seabed] needs exactly one of `grid` and \
             `synthetic`, both are given",
        ),
        (
            edited(
                "[seabed.synthetic]",
                "[dvl]\nmax_range_m = 2000.0\n[seabed.synthetic]",
            ),
            "scenario missions/seabed.toml: dvl.max_range_m = 2000 is out of range (0, 1000]",
        ),
        (
            edited(
                "[seabed.synthetic]",
                "[limits]\nmin_altitude_m = -1.0\n[seabed.synthetic]",
            ),
            "scenario missions/seabed.toml: limits.min_altitude_m = -1 is out of range [0, 500]",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(parse(&text).unwrap_err(), want);
    }
    // An altitude leg needs a seabed.
    let i = BASE.find("[seabed.synthetic]").unwrap();
    let no_seabed = BASE[..i].replace(
        "[1000.0, 0.0, 90.0], speed_mps = 1.5 }",
        "[1000.0, 0.0, 90.0], speed_mps = 1.5, altitude_m = 10.0 }",
    );
    assert_eq!(
        parse(&no_seabed).unwrap_err(),
        "scenario missions/seabed.toml: mission.waypoints[1].altitude_m = 10 needs a [seabed] \
         (the DVL measures the altitude over it)"
    );
}

#[test]
fn a_grid_with_nodata_under_a_leg_is_refused_with_its_cell() {
    let dir = std::env::temp_dir().join(format!("seabed-runs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 4 x 4 cells of 500 m, centres north and east -500 .. 1000; NODATA at row 1, column 2
    // (north 1000 m, east 0 m): it spoils the interpolation for north in (500, 1000] and east
    // in (-500, 500), which the leg from (0, -400) to (900, 900) crosses, but neither end.
    let grid = "ncols 4\nnrows 4\nxllcenter -500\nyllcenter -500\ncellsize 500\n\
                NODATA_value -9999\n-120 -9999 -120 -120\n-120 -120 -120 -120\n\
                -120 -120 -120 -120\n-120 -120 -120 -120\n";
    std::fs::write(dir.join("holed.asc"), grid).unwrap();
    let vehicle = scenarios_dir().join("../../vehicles/hugin-1000.toml");
    let text = BASE
        .replace(
            "\"../../vehicles/hugin-1000.toml\"",
            &format!("{:?}", vehicle.display().to_string()),
        )
        .replace(
            "position_ned_m = [0.0, 0.0, 90.0]\nvelocity",
            "position_ned_m = [0.0, -400.0, 90.0]\nvelocity",
        )
        .replace(
            "[0.0, 0.0, 90.0], speed_mps",
            "[0.0, -400.0, 90.0], speed_mps",
        )
        .replace("[1000.0, 0.0, 90.0]", "[900.0, 900.0, 90.0]");
    let i = text.find("[seabed.synthetic]").unwrap();
    let text = format!("{}[seabed]\ngrid = \"holed.asc\"\n", &text[..i]);
    let err = Scenario::parse(&text, Path::new(FILE), dir.clone())
        .unwrap_err()
        .to_string();
    let file = dir.join("holed.asc");
    assert!(
        err.starts_with("scenario missions/seabed.toml: mission leg 0 (waypoints[0] to [1]) = [")
            && err.contains(&format!(
                "seabed {}: NODATA at row 1, column 2 (cell centre north 1000 m, east 0 m)",
                file.display()
            )),
        "{err}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_dvl_altitude_reaches_the_frames_and_the_csv_columns() {
    let s = parse(&edited("duration_s = 120.0", "duration_s = 30.0")).unwrap();
    let out = run_in_process(&s, &RunOptions::default(), &mut |_| {}).unwrap();
    for row in &out.samples {
        assert_eq!(row.seabed_down_m, 120.0, "flat seabed");
        assert!((row.altitude_m - (120.0 - row.down_m)).abs() < 1e-12);
        // The DVL (no noise) reads the true altitude to its f32 wire precision and the
        // bisection's millimetre, level or pitched by a few degrees.
        assert!(
            (row.altitude_measured_m - row.altitude_m).abs() < 0.01,
            "{row:?}"
        );
    }
}

#[test]
fn seabed_contact_ends_the_run_as_a_failure() {
    // A 40 m ridge (raised cosine, 100 m to its foot) across the 90 m leg at north 500 m: its
    // flank reaches 90 m where 40 (1 + cos(pi x / 100)) / 2 = 30, x = 100 / 3 m before the crest.
    let ridge =
        "base_depth_m = 120.0\nridges = [{ north_m = 500.0, east_m = 0.0, height_m = 40.0, \
                 half_width_m = 100.0, orientation_deg = 90.0 }]";
    let text =
        edited("base_depth_m = 120.0", ridge).replace("duration_s = 120.0", "duration_s = 400.0");
    let s = parse(&text).unwrap();
    let err = run_in_process(&s, &RunOptions::default(), &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("seabed contact at t = "), "{err}");
    let north: f64 = err
        .split("north ")
        .nth(1)
        .and_then(|r| r.split(" m").next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!((north - (500.0 - 100.0 / 3.0)).abs() < 1.0, "{err}");
}
